/* The frequency response of a fibre (see freqresp.h): the nonlinear model over whole periods of a
 * sine drive, and the linearised model's transfer function at the operating point. */
#include "freqresp.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_complex.h>
#include <gsl/gsl_complex_math.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_vector.h>

#include "../fibre/force.h"
#include "../fibre/geometry.h"
#include "../solve/transient.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---- the linearised model ---------------------------------------------------------------- */

/* A constant source for the right-hand side: v and dv/dt. */
typedef struct { double v, dv; } const_input;

static void constant_source(void *user, double t, double *v, double *dvdt)
{
    (void)t;
    const const_input *c = user;
    *v = c->v;
    *dvdt = c->dv;
}

/* The right-hand side, the stroke and the current at (y, v, dv/dt). */
static int model_at(const hasel_model *m, const double *y, double v, double dv, double *ydot, double *x, double *i,
                    hasel_error *err)
{
    hasel_model mm = *m;
    const_input in = {v, dv};
    mm.input = constant_source;
    mm.input_user = &in;
    return hasel_transient_rhs(&mm, 0.0, y, ydot, x, i, err);
}

/* The static force balance along the stroke at V: the electrostatic force minus the load's. */
static int net_force(const hasel_model *m, double alpha, double V, double *net, hasel_error *err)
{
    double F = 0.0;
    int st = hasel_force_energy(&m->pouch, m->capacitance, m->precision, alpha, V, &F, NULL, err);
    hasel_kinematics k;
    hasel_geometry_eval(&m->pouch, alpha, &k);
    *net = m->count * F - m->load_force - m->load_stiffness * k.contraction;
    return st;
}

/* Central-difference steps per state: rad; m; m/s; C. */
static void fd_steps(const hasel_model *m, const double *y, double V0, size_t n, double *h)
{
    const double L = m->pouch.length0;
    size_t k = 0;
    h[k++] = 1e-6 * fmax(1.0, fabs(y[0]));
    if (m->elastic_films) { h[k] = 1e-7 * L; ++k; }
    if (m->inertial) { h[k] = 1e-6 * L; ++k; }
    if (m->series_resistance > 0.0) { h[k] = 1e-7 * fmax(fabs(y[k]), 1e-15 * fabs(V0)); ++k; }
    (void)n;
}

static int jacobian(const hasel_model *m, const double *y, double V0, size_t n, double A[][HASEL_LINEAR_MAX],
                    double *Cx, double *Ci, hasel_error *err)
{
    double h[HASEL_LINEAR_MAX];
    fd_steps(m, y, V0, n, h);
    for (size_t j = 0; j < n; ++j) {
        double yp[HASEL_LINEAR_MAX], ym[HASEL_LINEAR_MAX], fp[HASEL_LINEAR_MAX], fm[HASEL_LINEAR_MAX];
        double xp, xm, ip, im;
        memcpy(yp, y, n * sizeof *y);
        memcpy(ym, y, n * sizeof *y);
        yp[j] += h[j];
        ym[j] -= h[j];
        int st = model_at(m, yp, V0, 0.0, fp, &xp, &ip, err);
        if (st == HASEL_OK) st = model_at(m, ym, V0, 0.0, fm, &xm, &im, err);
        if (st != HASEL_OK) return st;
        for (size_t i = 0; i < n; ++i) A[i][j] = (fp[i] - fm[i]) / (2.0 * h[j]);
        Cx[j] = (xp - xm) / (2.0 * h[j]);
        Ci[j] = (ip - im) / (2.0 * h[j]);
    }
    return HASEL_OK;
}

/* Solves A dy = b (real, n x n) with GSL's LU. */
static int solve_real(size_t n, double A[][HASEL_LINEAR_MAX], const double *b, double *x)
{
    gsl_matrix *M = gsl_matrix_alloc(n, n);
    gsl_vector *bv = gsl_vector_alloc(n), *xv = gsl_vector_alloc(n);
    gsl_permutation *p = gsl_permutation_alloc(n);
    int ok = M && bv && xv && p, sign = 0;
    if (ok) {
        for (size_t i = 0; i < n; ++i) {
            gsl_vector_set(bv, i, b[i]);
            for (size_t j = 0; j < n; ++j) gsl_matrix_set(M, i, j, A[i][j]);
        }
        ok = gsl_linalg_LU_decomp(M, p, &sign) == 0 && fabs(gsl_linalg_LU_det(M, sign)) > 0.0 &&
             gsl_linalg_LU_solve(M, p, bv, xv) == 0;
        for (size_t i = 0; ok && i < n; ++i) x[i] = gsl_vector_get(xv, i);
    }
    gsl_permutation_free(p);
    gsl_vector_free(xv);
    gsl_vector_free(bv);
    gsl_matrix_free(M);
    return ok;
}

int hasel_linearise(const hasel_model *m, double V0, hasel_linear_model *lin, hasel_error *err)
{
    memset(lin, 0, sizeof *lin);
    const size_t n = hasel_transient_nstates(m);
    if (n > HASEL_LINEAR_MAX) return hasel_error_set(err, HASEL_EINTERNAL, "linearise: %zu states", n);
    lin->n = n;
    lin->V0 = V0;
    /* A first guess on the static balance (bisection over the stroke), then Newton on the whole model. */
    const double a0 = m->pouch.fibre.alpha0, a1 = m->pouch.alpha_end;
    double lo = a0, hi = a1, f_lo = 0.0, f_hi = 0.0;
    int st = net_force(m, a0 + 1e-9 * (a1 - a0), V0, &f_lo, err);
    if (st == HASEL_OK) st = net_force(m, a1 - 1e-9 * (a1 - a0), V0, &f_hi, err);
    if (st != HASEL_OK) return st;
    if (f_lo <= 0.0 || f_hi >= 0.0)
        return hasel_error_set(err, HASEL_EINVAL,
                               "the operating point at %g V is on the %s stop (net force %g N there): a frequency "
                               "response needs an equilibrium inside the stroke ([load] force or stiffness against the "
                               "fibre's pull)",
                               V0, f_lo <= 0.0 ? "rest" : "end", f_lo <= 0.0 ? f_lo : f_hi);
    for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
        const double mid = 0.5 * (lo + hi);
        double fm = 0.0;
        if ((st = net_force(m, mid, V0, &fm, err))) return st;
        if (fm > 0.0) lo = mid;
        else hi = mid;
    }
    /* Within 1 % of the stroke from a stop, the swing (and the start from rest) reaches the stop. */
    if (hi - a0 < 1e-2 * (a1 - a0) || a1 - lo < 1e-2 * (a1 - a0))
        return hasel_error_set(err, HASEL_EINVAL,
                               "the operating point at %g V is on the %s stop (within 1 %% of the stroke): a frequency "
                               "response needs an equilibrium inside the stroke ([load] force or stiffness against the "
                               "fibre's pull)",
                               V0, hi - a0 < 1e-2 * (a1 - a0) ? "rest" : "end");
    double *y = lin->y0;
    y[0] = 0.5 * (lo + hi);
    hasel_kinematics k;
    hasel_geometry_eval(&m->pouch, y[0], &k);
    size_t j = 1;
    if (m->elastic_films) y[j++] = k.contraction - (m->load_force + m->load_stiffness * k.contraction) / m->film_stiffness;
    if (m->inertial) y[j++] = 0.0;
    if (m->series_resistance > 0.0) {
        hasel_capacitance_value cv;
        if ((st = m->capacitance->eval(&m->pouch, y[0], m->precision, &cv, err))) return st;
        y[j++] = (m->count * cv.capacitance + m->stray_capacitance) * V0;
    }
    double h[HASEL_LINEAR_MAX];
    fd_steps(m, y, V0, n, h);
    int converged = 0;
    for (int it = 0; it < 50 && !converged; ++it) {
        double f[HASEL_LINEAR_MAX], x = 0.0, i = 0.0, dy[HASEL_LINEAR_MAX];
        if ((st = model_at(m, y, V0, 0.0, f, &x, &i, err))) return st;
        if ((st = jacobian(m, y, V0, n, lin->A, lin->Cx, lin->Ci, err))) return st;
        for (size_t q = 0; q < n; ++q) f[q] = -f[q];
        if (!solve_real(n, lin->A, f, dy))
            return hasel_error_set(err, HASEL_ESOLVER, "the linearised model at %g V is singular", V0);
        converged = 1;
        for (size_t q = 0; q < n; ++q) {
            y[q] += dy[q];
            if (fabs(dy[q]) > 1e-6 * h[q]) converged = 0;
        }
    }
    if (!converged)
        return hasel_error_set(err, HASEL_ESOLVER, "no operating point at %g V: Newton on the model did not converge", V0);
    if (!(y[0] > a0 && y[0] < a1))
        return hasel_error_set(err, HASEL_EINVAL, "the operating point at %g V (alpha %g rad) is outside the stroke", V0, y[0]);
    /* The matrices at the operating point; B, Di and Ei by central differences in v and dv/dt. */
    double fp[HASEL_LINEAR_MAX], fm[HASEL_LINEAR_MAX], xp, xm, ip, im;
    if ((st = jacobian(m, y, V0, n, lin->A, lin->Cx, lin->Ci, err))) return st;
    const double hv = 1e-6 * fabs(V0), hd = 1e-6 * fabs(V0) * 1e3;
    if ((st = model_at(m, y, V0 + hv, 0.0, fp, &xp, &ip, err)) || (st = model_at(m, y, V0 - hv, 0.0, fm, &xm, &im, err)))
        return st;
    for (size_t q = 0; q < n; ++q) lin->B[q] = (fp[q] - fm[q]) / (2.0 * hv);
    lin->Di = (ip - im) / (2.0 * hv);
    if ((st = model_at(m, y, V0, hd, fp, &xp, &ip, err)) || (st = model_at(m, y, V0, -hd, fm, &xm, &im, err))) return st;
    lin->Ei = (ip - im) / (2.0 * hd);
    double f0[HASEL_LINEAR_MAX];
    if ((st = model_at(m, y, V0, 0.0, f0, &lin->contraction0, &ip, err))) return st;
    lin->strain0 = lin->contraction0 / m->pouch.length0;
    return HASEL_OK;
}

int hasel_linear_response(const hasel_linear_model *lin, double f, double stroke[2], double current[2])
{
    const size_t n = lin->n;
    const double w = 2.0 * M_PI * f;
    gsl_matrix_complex *M = gsl_matrix_complex_alloc(n, n);
    gsl_vector_complex *b = gsl_vector_complex_alloc(n), *z = gsl_vector_complex_alloc(n);
    gsl_permutation *p = gsl_permutation_alloc(n);
    int ok = M && b && z && p, sign = 0;
    if (ok) {
        for (size_t i = 0; i < n; ++i) {
            gsl_vector_complex_set(b, i, gsl_complex_rect(lin->B[i], 0.0));
            for (size_t j = 0; j < n; ++j)
                gsl_matrix_complex_set(M, i, j, gsl_complex_rect(-lin->A[i][j], i == j ? w : 0.0));
        }
        ok = gsl_linalg_complex_LU_decomp(M, p, &sign) == 0 &&
             gsl_complex_abs(gsl_linalg_complex_LU_det(M, sign)) > 0.0 && gsl_linalg_complex_LU_solve(M, p, b, z) == 0;
    }
    if (ok) {
        gsl_complex X = gsl_complex_rect(0.0, 0.0), I = gsl_complex_rect(lin->Di, w * lin->Ei);
        for (size_t i = 0; i < n; ++i) {
            const gsl_complex zi = gsl_vector_complex_get(z, i);
            X = gsl_complex_add(X, gsl_complex_mul_real(zi, lin->Cx[i]));
            I = gsl_complex_add(I, gsl_complex_mul_real(zi, lin->Ci[i]));
        }
        stroke[0] = GSL_REAL(X), stroke[1] = GSL_IMAG(X);
        current[0] = GSL_REAL(I), current[1] = GSL_IMAG(I);
    }
    gsl_permutation_free(p);
    gsl_vector_complex_free(z);
    gsl_vector_complex_free(b);
    gsl_matrix_complex_free(M);
    return ok ? HASEL_OK : HASEL_ESOLVER;
}

/* ---- the nonlinear model over whole periods -------------------------------------------------- */

/* Harmonic k of N samples over one period (sample j at phase 2 pi j / N): (2/N) sum x e^{-i k phase}. */
static void dft(const double *x, int k, double out[2])
{
    double re = 0.0, im = 0.0;
    for (int j = 0; j < HASEL_FR_SAMPLES; ++j) {
        const double ph = 2.0 * M_PI * k * (double)j / HASEL_FR_SAMPLES;
        re += x[j] * cos(ph);
        im -= x[j] * sin(ph);
    }
    out[0] = 2.0 * re / HASEL_FR_SAMPLES;
    out[1] = 2.0 * im / HASEL_FR_SAMPLES;
}

static double cabs2(const double z[2]) { return hypot(z[0], z[1]); }

/* a / b as complex numbers. */
static void cdiv(const double a[2], const double b[2], double out[2])
{
    const double d = b[0] * b[0] + b[1] * b[1];
    out[0] = (a[0] * b[0] + a[1] * b[1]) / d;
    out[1] = (a[1] * b[0] - a[0] * b[1]) / d;
}

static int one_frequency(const hasel_scene *s, hasel_model *m, const hasel_linear_model *lin, double f,
                         hasel_freqresp_point *pt, hasel_error *err)
{
    m->drive.frequency = f;
    const double T = 1.0 / f;
    hasel_transient_options o = {s->rtol, s->atol, s->max_step, s->fr_max_periods * T, 2, s->wall_limit};
    if (!(o.max_step > 0.0) || o.max_step > T / 16.0) o.max_step = T / 16.0; /* the sine resolved */
    hasel_transient_result *r = hasel_transient_alloc();
    if (r == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    hasel_transient_stepper *st = NULL;
    int status = hasel_transient_begin(m, &o, r, &st, err);
    double x[HASEL_FR_SAMPLES], cur[HASEL_FR_SAMPLES], v[HASEL_FR_SAMPLES], prev[2] = {0.0, 0.0}, prev_mean = 0.0;
    double change = INFINITY;
    int p = 0;
    for (; status == HASEL_OK && p < s->fr_max_periods; ++p) {
        double mean = 0.0;
        for (int j = 1; j <= HASEL_FR_SAMPLES && status == HASEL_OK; ++j) {
            const double t = ((double)p + (double)j / HASEL_FR_SAMPLES) * T;
            status = hasel_transient_advance(st, fmin(t, o.t_end), 1);
            if (status != HASEL_OK) break;
            const hasel_sample *sm = &r->samples[r->n - 1];
            x[j % HASEL_FR_SAMPLES] = sm->contraction;
            cur[j % HASEL_FR_SAMPLES] = sm->current;
            v[j % HASEL_FR_SAMPLES] = sm->source_voltage;
            mean += sm->contraction / HASEL_FR_SAMPLES;
        }
        if (status != HASEL_OK) break;
        r->n = 0; /* only the last period is needed */
        double X1[2];
        dft(x, 1, X1);
        const double a = cabs2(X1);
        change = p == 0 ? INFINITY : fmax(hypot(X1[0] - prev[0], X1[1] - prev[1]), fabs(mean - prev_mean)) / a;
        prev[0] = X1[0], prev[1] = X1[1];
        prev_mean = mean;
        pt->mean_strain = mean / m->pouch.length0;
        if (p >= 2 && change < s->fr_tolerance) break;
    }
    if (status == HASEL_OK && !(change < s->fr_tolerance))
        status = hasel_error_set(err, HASEL_ESOLVER,
                                 "%g Hz: not steady after %d periods (the fundamental changed by %.3g of itself over the "
                                 "last, tolerance %.3g): raise [frequency_response] max_periods or tolerance",
                                 f, s->fr_max_periods, change, s->fr_tolerance);
    hasel_transient_stepper_free(st);
    hasel_transient_free(r);
    if (status != HASEL_OK) return status;
    double X[HASEL_FR_HARMONICS][2], V1[2], I1[2], G[2], Y[2];
    for (int k = 0; k < HASEL_FR_HARMONICS; ++k) dft(x, k + 1, X[k]);
    dft(v, 1, V1);
    dft(cur, 1, I1);
    double P = 0.0, h2 = 0.0;
    for (int j = 0; j < HASEL_FR_SAMPLES; ++j) P += v[j] * cur[j] / HASEL_FR_SAMPLES;
    const double a1 = cabs2(X[0]);
    for (int k = 0; k < HASEL_FR_HARMONICS; ++k) {
        pt->harmonic[k] = cabs2(X[k]) / a1;
        if (k > 0) h2 += pt->harmonic[k] * pt->harmonic[k];
    }
    cdiv(X[0], V1, G);
    cdiv(I1, V1, Y);
    pt->frequency = f;
    pt->stroke_amplitude = a1;
    pt->stroke_phase = atan2(G[1], G[0]);
    pt->current_amplitude = cabs2(I1);
    pt->current_phase = atan2(Y[1], Y[0]);
    pt->real_power = P;
    pt->reactive_power = 0.5 * (V1[1] * I1[0] - V1[0] * I1[1]); /* Im(V conj I) / 2 */
    pt->thd = sqrt(h2);
    pt->periods = p + 1;
    pt->change = change;
    double H[2], Hi[2];
    if (hasel_linear_response(lin, f, H, Hi) != HASEL_OK)
        return hasel_error_set(err, HASEL_ESOLVER, "%g Hz: the linearised model is singular", f);
    pt->linear_amplitude = cabs2(H) * s->amplitude;
    pt->linear_phase = atan2(H[1], H[0]);
    pt->linear_current = cabs2(Hi) * s->amplitude;
    pt->deviation = hypot(G[0] - H[0], G[1] - H[1]) / cabs2(H);
    return HASEL_OK;
}

/* The first frequency in [lo, hi] (log scan, then bisection) where |H| falls below level; NAN if none. */
static double linear_crossing(const hasel_linear_model *lin, double lo, double hi, double level)
{
    const int n = 400;
    double prev_f = lo;
    for (int k = 0; k <= n; ++k) {
        const double f = lo * pow(hi / lo, (double)k / n);
        double H[2], I[2];
        if (hasel_linear_response(lin, f, H, I) != HASEL_OK) return NAN;
        if (cabs2(H) < level) {
            if (k == 0) return NAN;
            double a = prev_f, b = f;
            for (int it = 0; it < 60; ++it) {
                const double mid = sqrt(a * b);
                if (hasel_linear_response(lin, mid, H, I) != HASEL_OK) return NAN;
                if (cabs2(H) < level) b = mid;
                else a = mid;
            }
            return sqrt(a * b);
        }
        prev_f = f;
    }
    return NAN;
}

int hasel_freqresp_run(const hasel_scene *s, hasel_freqresp_result *r, hasel_progress_fn progress, void *user,
                       hasel_error *err)
{
    memset(r, 0, sizeof *r);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    hasel_model m;
    int st = hasel_model_assemble(&m, s, err);
    /* The linear model holds the zipping's own states; an effect's extra states it would leave at 0. */
    for (size_t k = 0; st == HASEL_OK && k < m.neffects; ++k)
        if (m.effect[k]->nstates > 0) {
            char where[HASEL_PATH_MAX + 16];
            const unsigned line = hasel_effect_given(s, "effects", m.effect[k]->name);
            if (line > 0) snprintf(where, sizeof where, "%s:%u", s->path, line);
            else snprintf(where, sizeof where, "%s", s->path);
            st = hasel_error_set(err, HASEL_EINVAL,
                                 "%s: [effects] %s adds %zu states that the frequency response's linearisation does "
                                 "not carry (a sine drive with analysis = transient simulates it)",
                                 where, m.effect[k]->name, m.effect[k]->nstates);
        }
    if (st == HASEL_OK && (st = hasel_linearise(&m, s->offset, &r->lin, err)) != HASEL_OK)
        hasel_error_prefix(err, "%s: frequency response", s->path);
    if (st != HASEL_OK) return st;
    double H0[2], I0[2];
    if (hasel_linear_response(&r->lin, 0.0, H0, I0) != HASEL_OK)
        return hasel_error_set(err, HASEL_ESOLVER, "%s: the linearised model has no static gain", s->path);
    r->dc_gain = cabs2(H0);
    const double f_lo = s->fr_frequencies[0], f_hi = s->fr_frequencies[s->fr_count - 1];
    r->bandwidth_linear = linear_crossing(&r->lin, 0.1 * f_lo, 10.0 * f_hi, r->dc_gain / sqrt(2.0));
    r->bandwidth = NAN;
    for (size_t k = 0; k < s->fr_count; ++k) {
        hasel_freqresp_point *pt = &r->points[k];
        if ((st = one_frequency(s, &m, &r->lin, s->fr_frequencies[k], pt, err)) != HASEL_OK) {
            hasel_error_prefix(err, "%s: frequency response", s->path);
            return st;
        }
        r->n = k + 1;
        r->max_deviation = fmax(r->max_deviation, pt->deviation);
        if (progress) progress(k + 1, s->fr_count, user);
    }
    /* The measured -3 dB point: against the lowest frequency's gain, log-linear between the two
     * frequencies that bracket it. */
    const double g0 = r->points[0].stroke_amplitude, level = g0 / sqrt(2.0);
    for (size_t k = 1; k < r->n && isnan(r->bandwidth); ++k) {
        const double ga = r->points[k - 1].stroke_amplitude, gb = r->points[k].stroke_amplitude;
        if (gb < level) {
            const double u = (log(level) - log(ga)) / (log(gb) - log(ga));
            r->bandwidth = exp(log(r->points[k - 1].frequency) + u * (log(r->points[k].frequency) -
                                                                      log(r->points[k - 1].frequency)));
        }
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    r->wall_s = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    return HASEL_OK;
}
