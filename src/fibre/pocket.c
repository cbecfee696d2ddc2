/* The fluid pocket of rounded film corners (see pocket.h and docs/model.md section 8): the ideal
 * lens's arcs become virtual arcs between virtual kinks, the real film is shorter than their path
 * by the corners' extra length, and the liquid fills the arcs plus the corners' fillets. */
#include "pocket.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include "elastica.h"
#include "geometry.h"

void hasel_pocket_corner_eval(double boundary_layer, double alpha, hasel_pocket_corner *out)
{
    /* Elastica D theta'' = T sin(theta - alpha), theta(0) = 0, theta -> alpha: first integral
     * lambda theta' = 2 sin((alpha - theta)/2). The far tangent line lies 2 lambda sin(alpha/2)
     * (= lambda^2 theta'(0)) inside the kinked line from the clamp, so it meets the flat at
     * lambda / cos(alpha/2); the film lags the tangent by int (1 - cos(alpha - theta)) ds =
     * 2 lambda (1 - cos(alpha/2)); the area between film and tangent line is lambda^2 sin alpha,
     * less the triangle under the flat. */
    const double L = boundary_layer, c = cos(0.5 * alpha);
    out->virtual_kink = L / c;
    out->extra_length = 2.0 * L * (1.0 - c) / c;
    out->fillet_area = L * L * tan(0.5 * alpha);
}

static double f_area(double a) { return a - sin(a) * cos(a); }

static int check_film(const hasel_pouch *p, const hasel_pocket_film *film, int bound, hasel_error *err)
{
    if (!(film->youngs_modulus > 0.0) || !isfinite(film->youngs_modulus))
        return hasel_error_set(err, HASEL_EINVAL, "pocket: the film's youngs_modulus = %g Pa must be > 0",
                               film->youngs_modulus);
    if (!(film->poisson_ratio > -1.0 && film->poisson_ratio < 0.5))
        return hasel_error_set(err, HASEL_EINVAL, "pocket: the film's poisson_ratio = %g must be in (-1, 0.5)",
                               film->poisson_ratio);
    if (bound != HASEL_POCKET_CLAMPED && bound != HASEL_POCKET_SEALS && bound != HASEL_POCKET_FIELD)
        return hasel_error_set(err, HASEL_EINTERNAL, "pocket: unknown bound %d", bound);
    if (!(p->fibre.voltage > 0.0))
        return hasel_error_set(err, HASEL_EINVAL,
                               "pocket: voltage = %g V: the pocket needs the zipping tension of a powered fibre",
                               p->fibre.voltage);
    return HASEL_OK;
}

/* Kellaris' zipping balance: both films peel at the front, 2 T (1 - cos alpha) = G, with
 * G = eps0 eps_f V^2 / (4 t) the zipped plate's energy release per unit area. */
static double zipping_release(const hasel_fibre *f)
{
    return HASEL_EPS0 * f->eps_film * f->voltage * f->voltage / (4.0 * f->thickness);
}

static double zipping_tension(const hasel_fibre *f, double alpha)
{
    const double one_minus_cos = 2.0 * sin(0.5 * alpha) * sin(0.5 * alpha);
    return zipping_release(f) / (2.0 * one_minus_cos);
}

/* The FIELD bound's front corner under Kellaris' tension: G / (2T) = 1 - cos alpha, the films'
 * dielectric gap in liquid units. Films so soft that the gap exceeds 1e4 lambda take the corner of
 * 1e4 lambda: in lambda's units it tends to a limit as g / lambda grows (the virtual kink 1.019
 * at 100, 1.0002 at 1e4, the extra length 0.011 and 1e-4), and lambda itself is then below
 * 1e-4 g, where the corner no longer matters. */
#define FIELD_GAP_MAX 1e4
static int field_front(const hasel_fibre *f, double alpha, double lambda, hasel_pocket_corner *c, hasel_error *err)
{
    const double sa = sin(0.5 * alpha);
    double gap = 2.0 * f->thickness * f->eps_liquid / f->eps_film;
    if (gap > FIELD_GAP_MAX * lambda) gap = FIELD_GAP_MAX * lambda;
    return hasel_pocket_corner_field(alpha, gap, 2.0 * sa * sa, lambda, c, NULL, err);
}

struct hasel_pocket_front_table {
    double lo, hi;                              /* alpha range */
    double c[3][HASEL_POCKET_FRONT_NODES];      /* Chebyshev coefficients: kink / lambda, extra / lambda, fillet / lambda^2 */
};

/* The corner in lambda's units depends on alpha and g / lambda(alpha) only: one smooth function
 * of alpha per pouch and film. */
int hasel_pocket_front_table_alloc(const hasel_pouch *p, const hasel_pocket_film *film, hasel_pocket_front_table **out,
                                   hasel_error *err)
{
    *out = NULL;
    const hasel_fibre *f = &p->fibre;
    if (!(f->alpha0 > 0.0 && f->alpha0 < HASEL_PI_2))
        return hasel_error_set(err, HASEL_EINVAL, "pocket: alpha0 = %g rad is outside (0, pi/2)", f->alpha0);
    hasel_pocket_front_table *t = calloc(1, sizeof *t);
    if (t == NULL) return hasel_error_set(err, HASEL_ENOMEM, "pocket: cannot allocate the front's table");
    enum { N = HASEL_POCKET_FRONT_NODES };
    t->lo = f->alpha0;
    t->hi = HASEL_PI_2;
    double v[3][N];
    for (int k = 0; k < N; ++k) {
        const double x = cos((2.0 * HASEL_PI_2) * (k + 0.5) / N), a = 0.5 * (t->lo + t->hi) + 0.5 * (t->hi - t->lo) * x;
        hasel_elastica el;
        hasel_elastica_kink(zipping_tension(f, a), a, f->thickness, film->youngs_modulus, film->poisson_ratio, &el);
        const double L = el.boundary_layer;
        hasel_pocket_corner c;
        const int s = field_front(f, a, L, &c, err);
        if (s != HASEL_OK) {
            free(t);
            return s;
        }
        v[0][k] = c.virtual_kink / L;
        v[1][k] = c.extra_length / L;
        v[2][k] = c.fillet_area / (L * L);
    }
    for (int q = 0; q < 3; ++q)
        for (int j = 0; j < N; ++j) {
            double sum = 0.0;
            for (int k = 0; k < N; ++k) sum += v[q][k] * cos((2.0 * HASEL_PI_2) * j * (k + 0.5) / N);
            t->c[q][j] = 2.0 * sum / N;
        }
    *out = t;
    return HASEL_OK;
}

void hasel_pocket_front_table_free(hasel_pocket_front_table *t) { free(t); }

static double chebyshev(const double *c, double x)
{
    double b1 = 0.0, b2 = 0.0;
    for (int j = HASEL_POCKET_FRONT_NODES - 1; j >= 1; --j) {
        const double b0 = 2.0 * x * b1 - b2 + c[j];
        b2 = b1;
        b1 = b0;
    }
    return x * b1 - b2 + 0.5 * c[0];
}

/* The geometry without the capacitance: what the root solves need. */
static int pocket_geometry(const hasel_pouch *p, const hasel_pocket_film *film, int bound, double alpha,
                           hasel_pocket_state *out, hasel_error *err)
{
    const hasel_fibre *f = &p->fibre;
    if (!(alpha > 0.0 && alpha <= HASEL_PI_2))
        return hasel_error_set(err, HASEL_ERANGE, "pocket: alpha = %g rad is outside (0, pi/2]", alpha);
    const double T = zipping_tension(f, alpha);
    hasel_elastica el;
    hasel_elastica_kink(T, alpha, f->thickness, film->youngs_modulus, film->poisson_ratio, &el);
    const double lambda = el.boundary_layer;
    hasel_pocket_corner seal, front = {0.0, 0.0, 0.0};
    hasel_pocket_corner_eval(lambda, alpha, &seal);
    if (bound == HASEL_POCKET_CLAMPED) front = seal;
    else if (bound == HASEL_POCKET_FIELD) {
        const hasel_pocket_front_table *t = film->front;
        if (t != NULL && alpha >= t->lo && alpha <= t->hi) {
            const double x = (2.0 * alpha - t->lo - t->hi) / (t->hi - t->lo);
            front.virtual_kink = lambda * chebyshev(t->c[0], x);
            front.extra_length = lambda * chebyshev(t->c[1], x);
            front.fillet_area = lambda * lambda * chebyshev(t->c[2], x);
        } else {
            const int s = field_front(f, alpha, lambda, &front, err);
            if (s != HASEL_OK) return s;
        }
    }
    /* Both films (the cross-section is symmetric), a seal and (unless SEALS) a front corner each. */
    const double kinks = seal.virtual_kink + front.virtual_kink, extras = seal.extra_length + front.extra_length;
    const double pocket = 2.0 * (seal.fillet_area + front.fillet_area);
    if (!(pocket < p->area))
        return hasel_error_set(err, HASEL_ERANGE,
                               "pocket: the rounded corners (lambda = %g m) would hold %g m^2, more than the liquid "
                               "%g m^2, at alpha = %g rad: the films are too stiff for the membrane lens",
                               lambda, pocket, p->area, alpha);
    const double lv = alpha * sqrt(2.0 * (p->area - pocket) / f_area(alpha)); /* virtual arc */
    if (!(kinks < 0.5 * lv))
        return hasel_error_set(err, HASEL_ERANGE,
                               "pocket: the corners' boundary layer lambda = %g m does not fit the free film %g m at "
                               "alpha = %g rad: the films are too stiff for the membrane lens",
                               lambda, lv, alpha);
    const double free_real = lv + kinks - extras;
    out->alpha = alpha;
    out->tension = T;
    out->boundary_layer = lambda;
    out->zipped_length = f->pouch_length - free_real;
    out->length = out->zipped_length + lv * sin(alpha) / alpha + kinks;
    out->strain = 1.0 - out->length / p->length0;
    out->pocket_area = pocket;
    out->pocket_fraction = pocket / p->area;
    out->capacitance = 0.0;
    return HASEL_OK;
}

int hasel_pocket_eval(const hasel_pouch *p, const hasel_pocket_film *film, int bound, double alpha,
                      const hasel_capacitance_type *model, int precision, hasel_pocket_state *out, hasel_error *err)
{
    int s = check_film(p, film, bound, err);
    if (s == HASEL_OK) s = pocket_geometry(p, film, bound, alpha, out, err);
    if (s != HASEL_OK || model == NULL) return s;
    /* The model's fields ahead of the front stay as they are; the zipped plate ends where the real
     * film leaves the flat, short of the ideal front by the pocket's corner. */
    hasel_capacitance_value cv;
    s = model->eval(p, alpha, precision, &cv, err);
    if (s != HASEL_OK) return s;
    hasel_kinematics k;
    hasel_geometry_eval(p, alpha, &k);
    const hasel_fibre *f = &p->fibre;
    const double per_length = HASEL_EPS0 * f->eps_film * f->width / (2.0 * f->thickness);
    out->capacitance = cv.capacitance - per_length * (k.zipped_length - out->zipped_length);
    return HASEL_OK;
}

typedef struct {
    const hasel_pouch *p;
    const hasel_pocket_film *film;
    int bound;
    double target; /* zipped length */
    int failed;
    hasel_error *err;
} zipped_problem;

static double zipped_residual(double alpha, void *params)
{
    zipped_problem *q = params;
    hasel_pocket_state st;
    if (pocket_geometry(q->p, q->film, q->bound, alpha, &st, q->err) != HASEL_OK) {
        q->failed = 1;
        return GSL_NAN;
    }
    return st.zipped_length - q->target;
}

/* alpha in [lo, hi] where the real zipped length is q->target (the real zipped length rises with
 * alpha along the stroke: the ideal one does, and the corners' share falls with lambda). */
static int solve_zipped(zipped_problem *q, double lo, double hi, double *alpha)
{
    const double flo = zipped_residual(lo, q), fhi = zipped_residual(hi, q);
    if (q->failed) return HASEL_ERANGE;
    if (flo >= 0.0) { *alpha = lo; return HASEL_OK; }
    if (fhi <= 0.0) { *alpha = hi; return HASEL_OK; }
    gsl_function fn = {zipped_residual, q};
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (s == NULL) return hasel_error_set(q->err, HASEL_ENOMEM, "pocket: cannot allocate the root solver");
    int status = gsl_root_fsolver_set(s, &fn, lo, hi);
    for (int it = 0; status == GSL_SUCCESS && it < 200; ++it) {
        status = gsl_root_fsolver_iterate(s);
        if (status != GSL_SUCCESS || q->failed) break;
        status = gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), 0.0,
                                        4.0 * DBL_EPSILON);
        if (status == GSL_SUCCESS) break;
        if (status == GSL_CONTINUE) status = GSL_SUCCESS;
    }
    *alpha = gsl_root_fsolver_root(s);
    gsl_root_fsolver_free(s);
    if (q->failed) return HASEL_ERANGE;
    if (status != GSL_SUCCESS)
        return hasel_error_set(q->err, HASEL_ESOLVER, "pocket: root solver failed: %s", gsl_strerror(status));
    return HASEL_OK;
}

int hasel_pocket_stroke_eval(const hasel_pouch *p, const hasel_pocket_film *film, int bound,
                             const hasel_capacitance_type *model, int precision, hasel_pocket_stroke *out,
                             hasel_error *err)
{
    int s = check_film(p, film, bound, err);
    if (s != HASEL_OK) return s;
    out->bound = bound;
    zipped_problem q = {p, film, bound, 0.0, 0, err};
    double a_start, a_end;
    hasel_pocket_state circle;
    s = pocket_geometry(p, film, bound, HASEL_PI_2, &circle, err);
    if (s != HASEL_OK) return s;
    if (!(circle.zipped_length > 0.0))
        return hasel_error_set(err, HASEL_ERANGE,
                               "pocket: the rounded corners (lambda = %g m at pi/2) take all the film the lens could "
                               "zip: the films are too stiff for the membrane lens",
                               circle.boundary_layer);
    s = solve_zipped(&q, p->fibre.alpha0, HASEL_PI_2, &a_start);
    if (s != HASEL_OK) return s;
    const double Le = p->fibre.electrode_length;
    if (circle.zipped_length > Le) {
        q.target = Le;
        s = solve_zipped(&q, a_start, HASEL_PI_2, &a_end);
        if (s != HASEL_OK) return s;
        out->stop = HASEL_STOP_ELECTRODE;
    } else {
        a_end = HASEL_PI_2;
        out->stop = HASEL_STOP_CIRCLE;
    }
    s = hasel_pocket_eval(p, film, bound, a_start, model, precision, &out->start, err);
    if (s == HASEL_OK) s = hasel_pocket_eval(p, film, bound, a_end, model, precision, &out->end, err);
    return s;
}

/* The bracket [g 1e-12, g] holds h(t) for any t >= 0 the closed form reaches (t grows without
 * bound as h -> 0); bisection in ln h, to a relative 1e-13. */
int hasel_pocket_drainage_eval(const hasel_pouch *p, double viscosity, double zipped_length, double time,
                               hasel_pocket_drainage *out, hasel_error *err)
{
    const hasel_fibre *f = &p->fibre;
    if (!(viscosity > 0.0) || !isfinite(viscosity))
        return hasel_error_set(err, HASEL_EINVAL, "pocket drainage: the liquid's viscosity = %g Pa s must be > 0", viscosity);
    if (!(zipped_length > 0.0) || !(time >= 0.0) || !isfinite(time) || !(f->voltage > 0.0))
        return hasel_error_set(err, HASEL_EINVAL,
                               "pocket drainage: needs a zipped length (%g m) > 0, a time (%g s) >= 0 and a voltage (%g V)",
                               zipped_length, time, f->voltage);
    const double gf = 2.0 * f->thickness / f->eps_film, g = gf * f->eps_liquid;
    const double q0 = HASEL_EPS0 * f->eps_liquid * f->voltage * f->voltage / (2.0 * g * g);
    const double scale = 4.0 * viscosity * zipped_length * zipped_length / (q0 * g * g); /* 4 mu L^2 / K */
    double lo = log(1e-12), hi = 0.0; /* ln(h / g) */
    for (int it = 0; it < 200 && hi - lo > 1e-13; ++it) {
        const double m = 0.5 * (lo + hi), r = exp(-m); /* r = g / h */
        const double t = scale * (0.5 * (r * r - 1.0) + 2.0 * (r - 1.0) + log(r));
        if (t > time) lo = m;
        else hi = m;
    }
    const double h = g * exp(0.5 * (lo + hi));
    if (!(h > g * 1.1e-12))
        return hasel_error_set(err, HASEL_ERANGE, "pocket drainage: time %g s is beyond the closed form's range", time);
    out->time_scale = 0.5 * scale;
    out->film = h;
    out->trapped_fraction = h * zipped_length / p->area;
    out->capacitance_factor = gf / (gf + h / f->eps_liquid);
    return HASEL_OK;
}
