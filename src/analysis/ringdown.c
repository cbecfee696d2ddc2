/* Ring-down analysis of a sampled free decay (see ringdown.h).
 *
 * Noise: each sample is predicted by the cubic through its four neighbours (non-uniform
 * Lagrange weights); the median of the normalised prediction errors / 0.6745 is the noise RMS
 * sigma_n, blind to the smooth signal when it has >~ 20 samples per period and robust to
 * outliers. Lobes of x - x_eq are separated with hysteresis at +-floor, floor = 5 sigma (noise
 * crosses 5 sigma with probability 3e-7 a sample, so noise makes no lobes; at least 1e-9 of the
 * largest excursion and a few ulps of |x|).
 * Pass 0: x_eq0 = time average of the last 10 % of the record. The maxima give the period; the
 *   log decrement comes from the peak-to-trough heights max_k - min_k, which do not depend on
 *   the offset (a damped sinusoid's successive extrema are in exact geometric ratio), so a biased
 *   x_eq0 (a record that has not settled) does not bias it.
 * Passes 1, 2: the equilibrium is the constant of a least-squares fit of one damped mode,
 *   x_eq + exp(-sigma tau) (B cos w tau + C sin w tau), tau = t - t1, over the samples from the
 *   first peak t1 on (GSL's trust-region Levenberg-Marquardt, gsl_multifit_nlinear, on all five
 *   parameters, started from the previous pass); the
 *   lobes are found again about it, the floor widened by the fit's standard error of x_eq, and
 *   delta is the slope of ln(max_k - x_eq) against k, as the paper defines it.
 * Slopes (delta, and the period from t_k against k) are weighted least squares (gsl_fit_wlinear), weight
 *   1 / variance of ln a_k = 1 / (1e-4^2 + (sigma / a_k)^2): uniform on clean data, and on noisy
 *   data the low peaks, whose sampled maxima are biased up by the noise, count little.
 * A lobe's extremum is the vertex of a least-squares quadratic in t through the original samples
 * within +-T/16 of the sampled extremum (at least its two neighbours). Lobes touching an end of
 * the record count only if the signal moved by more than the floor between that end and the
 * extremum (a release from rest at t[0] is a boundary, not a measured peak). Successive maxima
 * must be one period apart (within 30 %); the first that is not ends the sequence.
 * FFT, last: the record up to two periods after the last peak used (the noise after it would
 * bury a heavily damped mode) is interpolated linearly onto the n_max grid, x_eq removed, Hann
 * window, zero padding to a power of two >= 4 n_max, radix-2 real FFT, largest |X_k| above the
 * window's DC main lobe (2 unpadded bins), parabola through ln |X| at k-1, k, k+1. */
#include "ringdown.h"

#include <float.h>
#include <math.h>
#include <string.h>
#include <stdint.h>
#include <stdlib.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_fft_real.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_math.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_permutation.h>
#include <gsl/gsl_statistics_double.h>

#define RINGDOWN_MIN_SAMPLES 8
#define RINGDOWN_MIN_PEAKS 3
#define RINGDOWN_PAD 4               /* FFT length >= RINGDOWN_PAD x grid points */
#define RINGDOWN_NOISE_FACTOR 5.0    /* lobe floor = this x noise RMS */
#define RINGDOWN_MIN_FLOOR 1e-9      /* lobe floor >= this x largest excursion */
#define RINGDOWN_REL_ERROR 1e-4      /* relative error of a noise-free peak height (weights) */
#define RINGDOWN_SPACING_TOL 0.3     /* successive maxima one period apart within this fraction */
#define RINGDOWN_TAIL 0.1            /* fraction of the record averaged for x_eq0 */
#define RINGDOWN_MIN_POINTS_PER_PERIOD 8.0
#define FIT_PARAMS 5
#define FIT_MAX_ITER 50
#define FIT_XTOL 1e-12               /* trust-region steps: relative parameter change at convergence */
#define FIT_GTOL 1e-12               /* ... and gradient of the normalised residuals */
#define LINES 3                      /* weighted line fits per scan: about_eq, to_trough, times */

struct hasel_ringdown_workspace {
    size_t grid;    /* uniform resampling points (n_max) */
    size_t fft_len; /* power of two >= RINGDOWN_PAD grid */
    double *buffer; /* fft_len doubles: windowed grid samples, zeros, then the half-complex FFT */
    size_t line_cap; /* points each line fit can hold (grown to the peaks a record can have) */
    double *lines;   /* LINES x 3 x line_cap: k, y and weight of each line's points */
};

hasel_ringdown_workspace *hasel_ringdown_alloc(size_t n_max)
{
    if (n_max < RINGDOWN_MIN_SAMPLES || n_max > SIZE_MAX / (4 * RINGDOWN_PAD * sizeof(double))) return NULL;
    size_t len = 1;
    while (len < RINGDOWN_PAD * n_max) len *= 2;
    hasel_ringdown_workspace *w = malloc(sizeof *w);
    if (w == NULL) return NULL;
    w->buffer = malloc(len * sizeof *w->buffer);
    if (w->buffer == NULL) { free(w); return NULL; }
    w->grid = n_max;
    w->fft_len = len;
    w->line_cap = 0;
    w->lines = NULL;
    return w;
}

void hasel_ringdown_free(hasel_ringdown_workspace *w)
{
    if (w == NULL) return;
    free(w->lines);
    free(w->buffer);
    free(w);
}

/* Solves the m x m system a z = b (m <= FIT_PARAMS; a row-major, a and b overwritten) by GSL's
 * LU decomposition with partial pivoting. Returns 0, or -1 if a is singular to working precision
 * (a pivot below 1e-13 of the largest entry: gsl_linalg_LU_solve refuses only exact zeros). */
static int solve_small(int m, double *a, double *b, double *z)
{
    double scale = 0.0;
    for (int i = 0; i < m * m; ++i) scale = fmax(scale, fabs(a[i]));
    if (!(scale > 0.0) || !isfinite(scale)) return -1;
    gsl_matrix_view av = gsl_matrix_view_array(a, (size_t)m, (size_t)m);
    gsl_vector_view bv = gsl_vector_view_array(b, (size_t)m), zv = gsl_vector_view_array(z, (size_t)m);
    size_t perm_data[FIT_PARAMS];
    gsl_permutation perm = {(size_t)m, perm_data};
    int signum;
    if (gsl_linalg_LU_decomp(&av.matrix, &perm, &signum) != GSL_SUCCESS) return -1;
    for (int c = 0; c < m; ++c)
        if (!(fabs(a[c * m + c]) > 1e-13 * scale)) return -1;
    return gsl_linalg_LU_solve(&av.matrix, &perm, &bv.vector, &zv.vector) == GSL_SUCCESS ? 0 : -1;
}

/* Solves the normal equations a z = b (m x m) after scaling them to unit diagonal, which makes
 * the pivot test independent of the parameters' units. -1 if singular or a diagonal is 0. */
static int solve_normal(int m, const double *a, const double *b, double *z)
{
    double as[FIT_PARAMS * FIT_PARAMS], bs[FIT_PARAMS], d[FIT_PARAMS];
    for (int r = 0; r < m; ++r) {
        if (!(a[r * m + r] > 0.0)) return -1;
        d[r] = 1.0 / sqrt(a[r * m + r]);
    }
    for (int r = 0; r < m; ++r) {
        for (int q = 0; q < m; ++q) as[r * m + q] = a[r * m + q] * d[r] * d[q];
        bs[r] = b[r] * d[r];
    }
    if (solve_small(m, as, bs, z) != 0) return -1;
    for (int r = 0; r < m; ++r) z[r] *= d[r];
    return 0;
}

/* Vertex of the least-squares quadratic through the samples within +-half_window of t[i]
 * (at least i-1 .. i+1; 1 <= i <= n-2). Falls back to the sample itself if the quadratic does not
 * curve the right way (sign: +1 maximum, -1 minimum) or its vertex leaves the window. */
static void vertex(const double *t, const double *x, size_t n, size_t i, double half_window, int sign,
                   double *tv, double *xv)
{
    *tv = t[i];
    *xv = x[i];
    size_t lo = i - 1, hi = i + 1;
    while (lo > 0 && t[i] - t[lo - 1] <= half_window) --lo;
    while (hi + 1 < n && t[hi + 1] - t[i] <= half_window) ++hi;
    const double s = fmax(t[i] - t[lo], t[hi] - t[i]);
    double a[9] = {0}, b[3] = {0}, c[3];
    for (size_t j = lo; j <= hi; ++j) {
        const double u = (t[j] - t[i]) / s, y = x[j] - x[i];
        const double p[3] = {1.0, u, u * u};
        for (int r = 0; r < 3; ++r) {
            for (int q = 0; q < 3; ++q) a[r * 3 + q] += p[r] * p[q];
            b[r] += p[r] * y;
        }
    }
    if (solve_small(3, a, b, c) != 0 || !(sign * c[2] < 0.0)) return;
    const double u = -c[1] / (2.0 * c[2]);
    if (!(fabs(u) <= 1.0)) return;
    *tv = t[i] + u * s;
    *xv = x[i] + c[0] + c[1] * u + c[2] * u * u;
}

/* Points (k, y_k, weight) of a weighted least-squares line, in workspace arrays of cap points. */
typedef struct line_points {
    size_t count, cap;
    double *k, *y, *w;
} line_points;

static void line_add(line_points *l, double k, double y, double weight)
{
    if (l->count >= l->cap) return; /* cannot happen: cap bounds the maxima a record can have */
    l->k[l->count] = k;
    l->y[l->count] = y;
    l->w[l->count] = weight;
    l->count++;
}

/* The slope of the weighted least-squares line (NaN with fewer than two points). */
static double line_slope(const line_points *l)
{
    if (l->count < 2) return NAN;
    double c0, c1, cov00, cov01, cov11, chisq;
    if (gsl_fit_wlinear(l->k, 1, l->w, 1, l->y, 1, l->count, &c0, &c1, &cov00, &cov01, &cov11, &chisq) != GSL_SUCCESS)
        return NAN;
    return c1;
}

/* Weight of a peak of height a (noise RMS sigma): 1 / variance of ln a, whose relative error is
 * the larger of RINGDOWN_REL_ERROR (interpolation) and sigma / a (noise). The same weight serves
 * the peak times, whose error also scales as sigma / (a w). */
static double peak_weight(double a, double sigma)
{
    const double r = sigma / a;
    return 1.0 / (RINGDOWN_REL_ERROR * RINGDOWN_REL_ERROR + r * r);
}

/* One pass over the samples: lobes of x - x_eq, maxima and their decrement sums. */
typedef struct scan {
    double x_eq, floor, period; /* period 0: unknown, the first spacing is the reference */
    double noise;               /* RMS of the sample noise (weights) */
    size_t peaks;
    double t_first, t_last, first_gap;
    double last_max;            /* refined value of the last accepted maximum */
    int have_max, stopped;
    line_points about_eq;       /* ln(max_k - x_eq) against k */
    line_points to_trough;      /* ln(max_k - min_k) against k, min_k the minimum after max_k */
    line_points times;          /* t_k against k */
} scan;

static void on_extremum(scan *s, const double *t, const double *x, size_t n, size_t i, int sign)
{
    double tv, xv;
    vertex(t, x, n, i, s->period / 16.0, sign, &tv, &xv);
    if (sign < 0) {
        const double h = s->last_max - xv;
        if (s->have_max && h > 0.0)
            line_add(&s->to_trough, (double)(s->peaks - 1), log(h), peak_weight(h, sqrt(2.0) * s->noise));
        s->have_max = 0;
        return;
    }
    const double amplitude = xv - s->x_eq;
    if (!(amplitude > 0.0)) { s->stopped = 1; return; }
    if (s->peaks > 0) {
        const double gap = tv - s->t_last;
        const double ref = s->period > 0.0 ? s->period : s->first_gap;
        if (s->peaks == 1 && s->period <= 0.0) s->first_gap = gap;
        else if (!(fabs(gap - ref) <= RINGDOWN_SPACING_TOL * ref)) { s->stopped = 1; return; }
    } else {
        s->t_first = tv;
    }
    const double weight = peak_weight(amplitude, s->noise);
    line_add(&s->about_eq, (double)s->peaks, log(amplitude), weight);
    line_add(&s->times, (double)s->peaks, tv, weight);
    s->peaks++;
    s->t_last = tv;
    s->last_max = xv;
    s->have_max = 1;
}

/* Emits the extremum of a finished lobe if it is a measured one: interior, and if the lobe runs
 * into an end of the record, clear of that end by more than the floor. */
static void emit(scan *s, const double *t, const double *x, size_t n, size_t best, int sign, int from_start,
                 int to_end)
{
    if (best == 0 || best + 1 >= n) return;
    if (from_start && !(sign * (x[best] - x[0]) > s->floor)) return;
    if (to_end && !(sign * (x[best] - x[n - 1]) > s->floor)) return;
    on_extremum(s, t, x, n, best, sign);
}

static void scan_signal(scan *s, const hasel_ringdown_workspace *w, const double *t, const double *x, size_t n,
                        double x_eq, double lobe_floor, double noise, double period)
{
    *s = (scan){.x_eq = x_eq, .floor = lobe_floor, .noise = noise, .period = period};
    line_points *lines[LINES] = {&s->about_eq, &s->to_trough, &s->times};
    for (int j = 0; j < LINES; ++j) {
        double *base = w->lines + (size_t)(3 * j) * w->line_cap;
        *lines[j] = (line_points){0, w->line_cap, base, base + w->line_cap, base + 2 * w->line_cap};
    }
    int state = 0, from_start = 0; /* state +1 / -1: in a positive / negative lobe */
    size_t best = 0;
    const double y0 = x[0] - x_eq;
    if (y0 > lobe_floor) state = 1, from_start = 1;
    else if (y0 < -lobe_floor) state = -1, from_start = 1;
    for (size_t i = 1; i < n && !s->stopped; ++i) {
        const double y = x[i] - x_eq;
        if (state == 1) {
            if (x[i] > x[best]) best = i;
            if (y < -lobe_floor) { emit(s, t, x, n, best, 1, from_start, 0); state = -1; best = i; from_start = 0; }
        } else if (state == -1) {
            if (x[i] < x[best]) best = i;
            if (y > lobe_floor) { emit(s, t, x, n, best, -1, from_start, 0); state = 1; best = i; from_start = 0; }
        } else if (y > lobe_floor) {
            state = 1, best = i;
        } else if (y < -lobe_floor) {
            state = -1, best = i;
        }
    }
    if (state != 0 && !s->stopped) emit(s, t, x, n, best, state, from_start, 1);
}

/* RMS of the sample noise, model-free: each x_i is predicted by the cubic through its four
 * neighbours x_{i-2}, x_{i-1}, x_{i+1}, x_{i+2}; the prediction error, divided by its noise gain
 * sqrt(1 + sum of squared weights), has the noise RMS for white noise, plus a smooth-signal part
 * of order (2 pi / samples per period)^4 / 6 of the local amplitude. The median absolute value
 * / 0.6745 ignores the few large terms (sharp features) and, where the decay has settled, the
 * signal part. At most len residuals (evenly strided) are kept, in the caller's scratch. */
static double noise_rms(const double *t, const double *x, size_t n, double *scratch, size_t len)
{
    const size_t candidates = n - 4, stride = (candidates + len - 1) / len;
    size_t m = 0;
    for (size_t i = 2; i + 2 < n; i += stride) {
        const size_t idx[4] = {i - 2, i - 1, i + 1, i + 2};
        double pred = 0.0, gain = 1.0;
        for (int j = 0; j < 4; ++j) {
            double wj = 1.0;
            for (int k = 0; k < 4; ++k)
                if (k != j) wj *= (t[i] - t[idx[k]]) / (t[idx[j]] - t[idx[k]]);
            pred += wj * x[idx[j]];
            gain += wj * wj;
        }
        scratch[m++] = fabs(x[i] - pred) / sqrt(gain);
    }
    return gsl_stats_median(scratch, 1, m) / 0.6745;
}

/* The model x_ref + p0 + exp(-p3 u) (p1 cos p4 u + p2 sin p4 u), u = (t - t1) / period, at one
 * sample: value and gradient in p. */
static double fit_model(const double p[FIT_PARAMS], double u, double grad[FIT_PARAMS])
{
    const double e = exp(-p[3] * u), c = cos(p[4] * u), s = sin(p[4] * u), osc = p[1] * c + p[2] * s;
    grad[0] = 1.0;
    grad[1] = e * c;
    grad[2] = e * s;
    grad[3] = -u * e * osc;
    grad[4] = u * e * (p[2] * c - p[1] * s);
    return p[0] + e * osc;
}

/* Normal equations of the fit over samples first .. n-1 for the first m parameters (the others
 * fixed), and the sum of squared residuals. */
static double fit_normal(const double *t, const double *x, size_t n, size_t first, double t1, double period,
                         double x_ref, const double p[FIT_PARAMS], int m, double *a, double *b)
{
    double ssr = 0.0, g[FIT_PARAMS];
    for (int r = 0; r < m * m; ++r) a[r] = 0.0;
    for (int r = 0; r < m; ++r) b[r] = 0.0;
    for (size_t i = first; i < n; ++i) {
        const double res = x[i] - x_ref - fit_model(p, (t[i] - t1) / period, g);
        ssr += res * res;
        for (int r = 0; r < m; ++r) {
            for (int q = 0; q < m; ++q) a[r * m + q] += g[r] * g[q];
            b[r] += g[r] * res;
        }
    }
    return ssr;
}

static double fit_ssr(const double *t, const double *x, size_t n, size_t first, double t1, double period,
                      double x_ref, const double p[FIT_PARAMS])
{
    double ssr = 0.0, g[FIT_PARAMS];
    for (size_t i = first; i < n; ++i) {
        const double res = x[i] - x_ref - fit_model(p, (t[i] - t1) / period, g);
        ssr += res * res;
    }
    return ssr;
}

/* The samples of the damped-mode fit, normalised: residual (model - (x - x_ref)) / scale, so
 * that GSL's convergence tests, which compare with 1, see residuals and parameters of order 1. */
typedef struct fit_data {
    const double *t, *x;
    size_t first;
    double t1, period, x_ref, scale;
} fit_data;

static int fit_f(const gsl_vector *p, void *data, gsl_vector *f)
{
    const fit_data *d = data;
    double g[FIT_PARAMS];
    for (size_t i = 0; i < f->size; ++i) {
        const size_t j = d->first + i;
        const double model = fit_model(p->data, (d->t[j] - d->t1) / d->period, g);
        gsl_vector_set(f, i, model - (d->x[j] - d->x_ref) / d->scale);
    }
    return GSL_SUCCESS;
}

static int fit_df(const gsl_vector *p, void *data, gsl_matrix *jac)
{
    const fit_data *d = data;
    double g[FIT_PARAMS];
    for (size_t i = 0; i < jac->size1; ++i) {
        fit_model(p->data, (d->t[d->first + i] - d->t1) / d->period, g);
        for (size_t q = 0; q < FIT_PARAMS; ++q) gsl_matrix_set(jac, i, q, g[q]);
    }
    return GSL_SUCCESS;
}

/* Equilibrium by least squares: x = x_eq + exp(-sigma tau) (B cos w tau + C sin w tau),
 * tau = t - t1, over the samples with t >= t1 (t1 the first peak, so that whatever preceded the
 * free decay is left out). Started from sigma = delta / period and w = 2 pi / period with the
 * linear parameters (x_eq, B, C) solved exactly, then GSL's trust-region Levenberg-Marquardt on
 * all five (kept only if it lowers the residual and w stays within a factor 2 of the start). On a
 * single damped mode the fit is exact, so x_eq is known to rounding, not to the accuracy of the
 * peak estimates of sigma and w. *sd is the standard error of x_eq (residual RMS and the
 * covariance of the fit), which bounds the peaks that can be measured about it. */
static int fit_equilibrium(const double *t, const double *x, size_t n, double t1, double period, double delta,
                           double x_ref, double *x_eq, double *sd, hasel_error *err)
{
    *x_eq = x_ref;
    *sd = 0.0;
    size_t first = 0;
    while (first < n && t[first] < t1) ++first;
    const size_t m = n - first;
    if (m < 2 * FIT_PARAMS) return HASEL_OK;
    double p[FIT_PARAMS] = {0.0, 0.0, 0.0, fmax(delta, 0.0), 2.0 * M_PI}, a[FIT_PARAMS * FIT_PARAMS], b[FIT_PARAMS],
           step[FIT_PARAMS];
    fit_normal(t, x, n, first, t1, period, x_ref, p, 3, a, b);
    if (solve_normal(3, a, b, step) != 0) { /* the envelope has vanished: the mean */
        *x_eq = x_ref + b[0] / a[0];
        return HASEL_OK;
    }
    for (int r = 0; r < 3; ++r) p[r] += step[r];
    const double ssr0 = fit_ssr(t, x, n, first, t1, period, x_ref, p);
    const double scale = hypot(p[1], p[2]); /* the mode's amplitude at the first peak */
    *x_eq = x_ref + p[0];
    if (!(scale > 0.0) || !(ssr0 > 0.0)) return HASEL_OK; /* exact already (or no oscillation to fit) */

    fit_data d = {t, x, first, t1, period, x_ref, scale};
    gsl_multifit_nlinear_fdf fdf = {.f = fit_f, .df = fit_df, .fvv = NULL, .n = m, .p = FIT_PARAMS, .params = &d};
    const gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
    gsl_multifit_nlinear_workspace *ws = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, m, FIT_PARAMS);
    gsl_matrix *covar = gsl_matrix_alloc(FIT_PARAMS, FIT_PARAMS);
    if (ws == NULL || covar == NULL) {
        if (ws != NULL) gsl_multifit_nlinear_free(ws);
        if (covar != NULL) gsl_matrix_free(covar);
        return hasel_error_set(err, HASEL_ENOMEM, "ring-down fit: out of memory for %zu samples", m);
    }
    double p_start[FIT_PARAMS] = {p[0] / scale, p[1] / scale, p[2] / scale, p[3], p[4]};
    gsl_vector_view pv = gsl_vector_view_array(p_start, FIT_PARAMS);
    int info = 0, fitted = 0;
    int st = gsl_multifit_nlinear_init(&pv.vector, &fdf, ws);
    /* GSL_EMAXITER and GSL_ENOPROG leave the best point found so far: judged below like any other. */
    if (st == GSL_SUCCESS) st = gsl_multifit_nlinear_driver(FIT_MAX_ITER, FIT_XTOL, FIT_GTOL, 0.0, NULL, NULL, &info, ws);
    if (st == GSL_SUCCESS || st == GSL_EMAXITER || st == GSL_ENOPROG) {
        const gsl_vector *q = gsl_multifit_nlinear_position(ws);
        double fit[FIT_PARAMS] = {gsl_vector_get(q, 0) * scale, gsl_vector_get(q, 1) * scale,
                                  gsl_vector_get(q, 2) * scale, gsl_vector_get(q, 3), gsl_vector_get(q, 4)};
        const double ssr = fit_ssr(t, x, n, first, t1, period, x_ref, fit);
        if (isfinite(ssr) && ssr < ssr0 && fit[4] > 0.5 * p[4] && fit[4] < 2.0 * p[4]) {
            fitted = 1;
            *x_eq = x_ref + fit[0];
            /* Var(x_eq) = s^2 (J^T J)^-1_00, s^2 = ssr / (N - 5); J of the normalised model, whose
             * first parameter is x_eq / scale. */
            if (gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(ws), 0.0, covar) == GSL_SUCCESS) {
                const double c00 = gsl_matrix_get(covar, 0, 0); /* the scaling leaves entry 00 as it is */
                if (c00 > 0.0) *sd = sqrt(ssr / (double)(m - FIT_PARAMS) * c00);
            }
        }
    }
    gsl_matrix_free(covar);
    gsl_multifit_nlinear_free(ws);
    if (!fitted) {
        /* The start stands: its standard error from the normal equations of all five parameters. */
        fit_normal(t, x, n, first, t1, period, x_ref, p, FIT_PARAMS, a, b);
        double e0[FIT_PARAMS] = {1.0, 0.0, 0.0, 0.0, 0.0}, z[FIT_PARAMS];
        if (solve_normal(FIT_PARAMS, a, e0, z) == 0 && z[0] > 0.0) *sd = sqrt(ssr0 / (double)(m - FIT_PARAMS) * z[0]);
    }
    return HASEL_OK;
}

/* Time average (trapezoid rule) of x over the last `fraction` of the record. */
static double tail_mean(const double *t, const double *x, size_t n, double fraction)
{
    const double start = t[n - 1] - fraction * (t[n - 1] - t[0]);
    size_t i = n - 2;
    while (i > 0 && t[i - 1] >= start) --i;
    double area = 0.0;
    for (size_t j = i; j + 1 < n; ++j) area += 0.5 * (x[j] + x[j + 1]) * (t[j + 1] - t[j]);
    return area / (t[n - 1] - t[i]);
}

static double magnitude2(const double *h, size_t len, size_t k)
{
    if (k == 0 || k == len / 2) return h[k] * h[k];
    return h[k] * h[k] + h[len - k] * h[len - k];
}

/* FFT peak frequency (Hz) of x - x_eq over [t[0], t_end], resampled onto the workspace grid. */
static int fft_frequency(hasel_ringdown_workspace *w, const double *t, const double *x, size_t n, double t_end,
                         double x_eq, double *frequency, hasel_error *err)
{
    const size_t m = w->grid, len = w->fft_len;
    double *h = w->buffer;
    const double t0 = t[0], dt = (t_end - t0) / (double)(m - 1);
    size_t j = 0;
    for (size_t g = 0; g < m; ++g) {
        const double tg = (g + 1 == m) ? t_end : t0 + dt * (double)g;
        while (j + 2 < n && t[j + 1] < tg) ++j;
        const double u = (tg - t[j]) / (t[j + 1] - t[j]);
        const double v = x[j] + u * (x[j + 1] - x[j]);
        const double hann = 0.5 - 0.5 * cos(2.0 * M_PI * (double)g / (double)(m - 1));
        h[g] = (v - x_eq) * hann;
    }
    for (size_t g = m; g < len; ++g) h[g] = 0.0;
    const int status = gsl_fft_real_radix2_transform(h, 1, len);
    if (status != GSL_SUCCESS)
        return hasel_error_set(err, HASEL_ESOLVER, "ring-down FFT failed: %s", gsl_strerror(status));
    /* Above the Hann main lobe of the DC component (2 unpadded bins). */
    size_t k = (size_t)ceil(2.0 * (double)len / (double)m), best = k;
    double top = -1.0;
    for (; k < len / 2; ++k) {
        const double a = magnitude2(h, len, k);
        if (a > top) top = a, best = k;
    }
    const double a = magnitude2(h, len, best - 1), b = top, c = magnitude2(h, len, best + 1);
    double p = 0.0;
    if (a > 0.0 && b > 0.0 && c > 0.0) {
        /* Half the log of |X|^2 is ln |X|; the factor cancels in the vertex. */
        const double la = log(a), lb = log(b), lc = log(c), den = la - 2.0 * lb + lc;
        if (den < 0.0) p = 0.5 * (la - lc) / den;
    }
    *frequency = ((double)best + p) / ((double)len * dt);
    return HASEL_OK;
}

/* The verdict "does not ring", a result: every figure 0, the reason in why. */
static int no_ringdown(hasel_ringdown *out, size_t peaks, double lobe_floor)
{
    memset(out, 0, sizeof *out);
    if (lobe_floor > 0.0)
        snprintf(out->why, sizeof out->why,
                 "no ring-down: the response does not oscillate (over-damped?): %zu peak%s found above the noise floor "
                 "%.3g, %d needed", peaks, peaks == 1 ? "" : "s", lobe_floor, RINGDOWN_MIN_PEAKS);
    else
        snprintf(out->why, sizeof out->why, "no ring-down: the response is constant");
    return HASEL_OK;
}

int hasel_ringdown_analyse(hasel_ringdown_workspace *w, const double *t, const double *x, size_t n,
                           hasel_ringdown *out, hasel_error *err)
{
    if (w == NULL || t == NULL || x == NULL || out == NULL)
        return hasel_error_set(err, HASEL_EINVAL, "ring-down analysis: NULL argument");
    if (n < RINGDOWN_MIN_SAMPLES)
        return hasel_error_set(err, HASEL_EINVAL, "ring-down analysis needs at least %d samples, got %zu",
                               RINGDOWN_MIN_SAMPLES, n);
    double x_abs = 0.0;
    for (size_t i = 0; i < n; ++i) {
        if (!isfinite(t[i]) || !isfinite(x[i]))
            return hasel_error_set(err, HASEL_EINVAL, "ring-down sample %zu is not finite (t = %g, x = %g)", i,
                                   t[i], x[i]);
        if (i > 0 && !(t[i] > t[i - 1]))
            return hasel_error_set(err, HASEL_EINVAL,
                                   "ring-down time must increase strictly: t[%zu] = %.17g follows t[%zu] = %.17g", i,
                                   t[i], i - 1, t[i - 1]);
        x_abs = fmax(x_abs, fabs(x[i]));
    }

    /* Pass 0: offset-free decrement from peak-to-trough heights about the tail mean. */
    double x_eq = tail_mean(t, x, n, RINGDOWN_TAIL), excursion = 0.0;
    for (size_t i = 0; i < n; ++i) excursion = fmax(excursion, fabs(x[i] - x_eq));
    const double roundoff = 256.0 * DBL_EPSILON * x_abs;
    if (!(excursion > roundoff)) return no_ringdown(out, 0, 0.0);
    const double noise = noise_rms(t, x, n, w->buffer, w->fft_len);
    const double lobe_floor = fmax(RINGDOWN_NOISE_FACTOR * noise, fmax(RINGDOWN_MIN_FLOOR * excursion, roundoff));
    scan s;
    /* A record of n samples has at most n / 2 + 1 maxima: room for every line point. */
    const size_t cap = n / 2 + 2;
    if (w->line_cap < cap) {
        if (cap > SIZE_MAX / (3 * LINES * sizeof *w->lines))
            return hasel_error_set(err, HASEL_ENOMEM, "ring-down analysis: %zu samples are too many", n);
        double *lines = realloc(w->lines, 3 * LINES * cap * sizeof *lines);
        if (lines == NULL) return hasel_error_set(err, HASEL_ENOMEM, "ring-down analysis: out of memory");
        w->lines = lines;
        w->line_cap = cap;
    }
    scan_signal(&s, w, t, x, n, x_eq, lobe_floor, noise, 0.0);
    if (s.peaks < 2) return no_ringdown(out, s.peaks, lobe_floor);
    double period = line_slope(&s.times);
    double delta = -line_slope(s.to_trough.count >= 2 ? &s.to_trough : &s.about_eq);

    /* Passes 1, 2: fitted equilibrium, decrement about it; the floor also covers the
     * equilibrium's standard error. */
    for (int pass = 1; pass <= 2; ++pass) {
        double eq_sd;
        const int st = fit_equilibrium(t, x, n, s.t_first, period, delta, x_eq, &x_eq, &eq_sd, err);
        if (st != HASEL_OK) return st;
        const double sigma = hypot(noise, eq_sd);
        const double pass_floor = fmax(RINGDOWN_NOISE_FACTOR * sigma, lobe_floor);
        scan_signal(&s, w, t, x, n, x_eq, pass_floor, sigma, period);
        if (s.peaks < RINGDOWN_MIN_PEAKS) return no_ringdown(out, s.peaks, pass_floor);
        period = line_slope(&s.times);
        delta = -line_slope(&s.about_eq);
    }

    /* The FFT sees the decay down to its last measurable peak (and two periods more), not the
     * noise after it, which would bury a heavily damped mode that the Hann window weights ~ t^2. */
    const double t_end = fmin(t[n - 1], s.t_last + 2.0 * period);
    const double grid_dt = (t_end - t[0]) / (double)(w->grid - 1);
    if (period < RINGDOWN_MIN_POINTS_PER_PERIOD * grid_dt)
        return hasel_error_set(err, HASEL_EINVAL,
                               "ring-down grid too coarse: %zu points give %.3g per period, %g needed "
                               "(allocate the workspace with n_max >= %.0f)",
                               w->grid, period / grid_dt, RINGDOWN_MIN_POINTS_PER_PERIOD,
                               ceil(RINGDOWN_MIN_POINTS_PER_PERIOD * (t_end - t[0]) / period) + 1.0);
    double f_fft = 0.0;
    const int status = fft_frequency(w, t, x, n, t_end, x_eq, &f_fft, err);
    if (status != HASEL_OK) return status;

    memset(out, 0, sizeof *out); /* padding and why too: a result compares bytewise */
    out->frequency_fft = f_fft;
    out->frequency_peaks = 1.0 / period;
    out->log_decrement = delta;
    out->damping_ratio = delta / sqrt(4.0 * M_PI * M_PI + delta * delta);
    out->equilibrium = x_eq;
    out->peaks = s.peaks;
    out->oscillates = 1;
    return HASEL_OK;
}
