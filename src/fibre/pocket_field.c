/* The zipping front's corner in the electrode's field (pocket.h, docs/model.md 8.2): the film as
 * an elastica under its tension and the Maxwell pull of the local gap, solved by shooting. The
 * pocket's seal corners keep the clamped closed forms; this replaces them at the front. */
#include "pocket.h"

#include <math.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_odeiv2.h>

/* Lengths in lambda = sqrt(D / T), forces in T. One film leaves the flat (the other film, the
 * mid-plane y = 0 of the symmetric pair) at s = 0. The field's co-energy per unit length along the
 * flat, per film, is -(G/2) g / (g + 2y) (two films' dielectric g = 2 t eps_l / eps_f in series
 * with the liquid gap 2y): in these units -phi(y), phi = gamma b / (b + 2y), gamma = G / (2T),
 * b = g / lambda, and its pull q = -phi' = 2 gamma b / (b + 2y)^2 acts along the film's normal.
 * With lambda_x = cos(alpha) (the far tension's horizontal part, conserved: nothing else pulls
 * along the flat) and lambda_y the vertical force the film carries:
 *   theta' = kappa,  kappa' = sin(theta) (cos(alpha) + phi(y)) - lambda_y cos(theta),
 *   y' = sin(theta), lambda_y' = q(y) cos(theta), x' = cos(theta), A' = x sin(theta),
 * the Euler-Lagrange equations of the bending energy plus the field's co-energy (A accumulates the
 * area left of the film, int x dy). They conserve
 *   H = kappa^2 / 2 + phi(y) cos(theta) + cos(alpha) cos(theta) + lambda_y sin(theta) = 1
 * (its value far away), so at the front (theta = 0, y = 0) kappa0^2 / 2 = 1 - cos(alpha) - gamma:
 * the free boundary. Where Kellaris' balance holds (gamma = 1 - cos alpha) the film leaves the flat
 * with kappa0 = 0 and no moment; less adhesion leaves a clamp's moment; more has no equilibrium.
 * lambda_y(0) is the shooting parameter: the film must approach, instead of the straight tangent,
 * the membrane under the same field (the outer solution, D = 0): T kappa = q, whose first integral
 * is cos(theta_m(y)) = cos(alpha) + phi(y). */
enum { NSTATE = 6 };

typedef struct {
    double ca, b, gamma;
    double c0; /* 1 - cos(alpha) - gamma: the membrane's 1 - cos(theta_m) at y = 0 */
} field_problem;

static double field_phi(const field_problem *f, double y) { return f->gamma * f->b / (f->b + 2.0 * y); }

/* sin and cos of the membrane's angle at height y, without the cancellation of 1 - cos near y = 0 */
static void membrane_angle(const field_problem *f, double y, double *s, double *c)
{
    const double one_minus_c = f->c0 + f->gamma * 2.0 * y / (f->b + 2.0 * y);
    const double sh = sqrt(0.5 * one_minus_c), ch = sqrt(1.0 - 0.5 * one_minus_c);
    *s = 2.0 * sh * ch;
    *c = 1.0 - one_minus_c;
}

static int field_rhs(double s, const double u[], double du[], void *params)
{
    (void)s;
    const field_problem *f = params;
    const double st = sin(u[0]), ct = cos(u[0]), y = u[2] > 0.0 ? u[2] : 0.0;
    const double w = f->b + 2.0 * y;
    du[0] = u[1];
    du[1] = st * (f->ca + field_phi(f, y)) - u[3] * ct;
    du[2] = st;
    du[3] = 2.0 * f->gamma * f->b / (w * w) * ct;
    du[4] = ct;
    du[5] = u[4] * st;
    return GSL_SUCCESS;
}

/* The membrane's x, arc length and int x dy up to height y, as functions of u = sqrt(y) (smooth
 * there: theta_m ~ sqrt(y) where the membrane leaves the flat tangentially). */
static int membrane_rhs(double u, const double v[], double dv[], void *params)
{
    const field_problem *f = params;
    double s, c;
    membrane_angle(f, u * u, &s, &c);
    /* 2u / sin(theta_m) -> finite as u -> 0 (sin(theta_m) ~ u); at u = 0 exactly, its limit */
    double r;
    if (s > 0.0) r = 2.0 * u / s;
    else r = sqrt(f->b / f->gamma);
    dv[0] = r * c;
    dv[1] = r;
    dv[2] = 2.0 * u * v[0];
    return GSL_SUCCESS;
}

/* Where the corner is read off and the shots' growing mode is zeroed, in lambda: e^-16 of the
 * corner's own layer is left, and the far part's approach to the membrane (of order q, 1/y^2) is
 * added by quadrature. Read off at 14 and 18 instead, the figures move by 2e-5 (kink, extra
 * length) and 4e-4 (fillet) relative at g / lambda = 0.4 (docs/model.md 8.2). */
#define MATCH_LENGTH 16.0

typedef struct {
    gsl_odeiv2_system sys;
    gsl_odeiv2_step *step;
    gsl_odeiv2_control *control;
    gsl_odeiv2_evolve *evolve;
    int failed;
} integrator;

static int integrator_alloc(integrator *in, gsl_odeiv2_system sys, size_t dim)
{
    in->sys = sys;
    in->step = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk8pd, dim);
    in->control = gsl_odeiv2_control_y_new(1e-13, 1e-12);
    in->evolve = gsl_odeiv2_evolve_alloc(dim);
    in->failed = 0;
    return in->step != NULL && in->control != NULL && in->evolve != NULL;
}

static void integrator_free(integrator *in)
{
    if (in->step) gsl_odeiv2_step_free(in->step);
    if (in->control) gsl_odeiv2_control_free(in->control);
    if (in->evolve) gsl_odeiv2_evolve_free(in->evolve);
}

typedef struct {
    const field_problem *f;
    int moment; /* 0: g, 1: (1 - cos theta_m) g, 2: y g */
} tail_problem;

static double tail_integrand(double y, void *params)
{
    const tail_problem *t = params;
    const field_problem *f = t->f;
    double sm, cm;
    membrane_angle(f, y, &sm, &cm);
    const double w = f->b + 2.0 * y, gb = f->gamma * f->b, q = 2.0 * gb / (w * w), qy = -8.0 * gb / (w * w * w);
    const double g = -qy / sm + cm * q * q / (2.0 * sm * sm * sm);
    return t->moment == 0 ? g : t->moment == 1 ? (1.0 - cm) * g : y * g;
}

static int field_tail(const field_problem *f, double yf, double tail[3], hasel_error *err)
{
    gsl_integration_workspace *ws = gsl_integration_workspace_alloc(200);
    if (ws == NULL) return hasel_error_set(err, HASEL_ENOMEM, "pocket field corner: cannot allocate the quadrature");
    int status = HASEL_OK;
    for (int m = 0; m < 3 && status == HASEL_OK; ++m) {
        tail_problem t = {f, m};
        gsl_function fn = {tail_integrand, &t};
        double abserr;
        const int s = gsl_integration_qagiu(&fn, yf, 1e-14, 1e-10, 200, ws, &tail[m], &abserr);
        /* GSL_EROUND: the tolerance is below what the arithmetic gives; the estimate stands */
        if ((s != GSL_SUCCESS && s != GSL_EROUND) || !isfinite(tail[m]))
            status = hasel_error_set(err, HASEL_ESOLVER, "pocket field corner: the far part's quadrature failed (%s)",
                                     gsl_strerror(s));
    }
    gsl_integration_workspace_free(ws);
    return status;
}

/* The film's curvature obeys kappa'' = kappa (1 - kappa^2 / 2) - q(y) (the normal force balance
 * with N_t = H - kappa^2 / 2, N_n = -kappa'): far from the front it follows the quasi-static
 * kappa_qs = q + q^3 / 2 + q'' (derivatives along s) and departs from it by e^{+s} and e^{-s}.
 * The growing mode's amplitude is (kappa - kappa_qs) + (kappa' - q'). */
static double growing_mode(const field_problem *f, const double u[NSTATE])
{
    const double st = sin(u[0]), ct = cos(u[0]), w = f->b + 2.0 * u[2], gb = f->gamma * f->b;
    const double q = 2.0 * gb / (w * w), qy = -8.0 * gb / (w * w * w), qyy = 48.0 * gb / (w * w * w * w);
    const double qs = qy * st, qss = qyy * st * st + qy * ct * u[1];
    const double dkappa = st * (f->ca + field_phi(f, u[2])) - u[3] * ct;
    return (u[1] - q - 0.5 * q * q * q - qss) + (dkappa - qs);
}

/* One shot with lambda_y(0) = p, to `length`: the growing mode's amplitude there (its sign: which
 * side of the membrane the shot leaves to), or -+DIVERGED where the shot has left the membrane
 * before, by more than 0.3 rad past 6 lambda or back through the flat (u then holds the state
 * reached). */
#define DIVERGED 10.0
static double shoot(integrator *in, const field_problem *f, double kappa0, double p, double length, double u[NSTATE])
{
    gsl_odeiv2_evolve_reset(in->evolve);
    u[0] = 0.0;
    u[1] = kappa0;
    u[2] = 0.0;
    u[3] = p;
    u[4] = 0.0;
    u[5] = 0.0;
    double s = 0.0, h = 1e-3, sm, cm;
    for (int it = 0; s < length; ++it) {
        if (it > 100000 || gsl_odeiv2_evolve_apply(in->evolve, in->control, in->step, &in->sys, &s, length, &h, u) !=
                               GSL_SUCCESS) {
            in->failed = 1;
            return -DIVERGED;
        }
        if (u[2] < 0.0 || u[0] < 0.0) return -DIVERGED; /* back through the flat */
        if (u[0] > 3.0) return DIVERGED;
        if (s > 6.0) {
            membrane_angle(f, u[2], &sm, &cm);
            const double d = u[0] - atan2(sm, cm);
            if (d > 0.3) return DIVERGED;
            if (d < -0.3) return -DIVERGED;
        }
    }
    return growing_mode(f, u);
}

int hasel_pocket_corner_field(double alpha, double gap, double release, double boundary_layer,
                              hasel_pocket_corner *out, hasel_pocket_front *front, hasel_error *err)
{
    if (!(alpha > 0.0 && alpha <= HASEL_PI_2) || !(gap > 0.0) || !(release >= 0.0) || !(boundary_layer > 0.0) ||
        !isfinite(gap) || !isfinite(boundary_layer))
        return hasel_error_set(err, HASEL_EINVAL,
                               "pocket field corner: needs alpha = %g in (0, pi/2], a gap %g m > 0, a release %g >= 0 "
                               "and a boundary layer %g m > 0",
                               alpha, gap, release, boundary_layer);
    const double sa2 = sin(0.5 * alpha);
    field_problem f = {cos(alpha), gap / boundary_layer, release, 2.0 * sa2 * sa2 - release};
    if (f.c0 < -1e-12 * (1.0 - f.ca))
        return hasel_error_set(err, HASEL_ERANGE,
                               "pocket field corner: the field's release G/(2T) = %g exceeds 1 - cos(alpha) = %g at "
                               "alpha = %g rad: no equilibrium front (the film would zip on)",
                               release, 1.0 - f.ca, alpha);
    if (f.c0 < 0.0) f.c0 = 0.0;
    const double kappa0 = sqrt(2.0 * f.c0);
    integrator in = {0};
    if (!integrator_alloc(&in, (gsl_odeiv2_system){field_rhs, NULL, NSTATE, &f}, NSTATE)) {
        integrator_free(&in);
        return hasel_error_set(err, HASEL_ENOMEM, "pocket field corner: cannot allocate the integrator");
    }
    double u[NSTATE];
    /* The bracket: lambda_y(0) = sin(alpha) leaves all the vertical pull to the flat (the clamp's
     * value: the field then makes the shot fall back); a pull the field cannot give makes it rise.
     * Then the Illinois variant of regula falsi on the growing mode's amplitude (continuous where
     * the shots reach MATCH_LENGTH; a shot that leaves the membrane earlier counts as +-DIVERGED,
     * which makes the steps bisections until the bracket is narrow). */
    double hi = sin(alpha) + 0.25, lo = hi - 1.0;
    double fhi = shoot(&in, &f, kappa0, hi, MATCH_LENGTH, u), flo = shoot(&in, &f, kappa0, lo, MATCH_LENGTH, u);
    for (double step = 2.0; flo <= 0.0 && step < 1e6 && !in.failed; step *= 2.0) {
        hi = lo;
        fhi = flo;
        lo = hi - step;
        flo = shoot(&in, &f, kappa0, lo, MATCH_LENGTH, u);
    }
    int status = HASEL_OK;
    if (!(flo > 0.0 && fhi <= 0.0) || in.failed)
        status = hasel_error_set(err, HASEL_ESOLVER, "pocket field corner: no bracket for the front's force at alpha = %g",
                                 alpha);
    int last = 0;
    for (int it = 0; status == HASEL_OK && it < 200 && hi - lo > 1e-15 * (1.0 + fabs(hi)); ++it) {
        double mid = 0.5 * (lo + hi);
        if (fabs(flo) < DIVERGED && fabs(fhi) < DIVERGED) mid = lo - flo * (hi - lo) / (fhi - flo);
        if (!(mid > lo && mid < hi)) mid = 0.5 * (lo + hi);
        const double fm = shoot(&in, &f, kappa0, mid, MATCH_LENGTH, u);
        if (in.failed) break;
        if (fm == 0.0) { lo = hi = mid; break; }
        if (fm > 0.0) {
            lo = mid;
            flo = fm;
            if (last > 0) fhi *= 0.5;
            last = 1;
        } else {
            hi = mid;
            fhi = fm;
            if (last < 0) flo *= 0.5;
            last = -1;
        }
        if (fabs(fm) < 1e-14) { lo = hi = mid; break; }
    }
    const double p = 0.5 * (lo + hi);
    if (status == HASEL_OK && (fabs(shoot(&in, &f, kappa0, p, MATCH_LENGTH, u)) >= DIVERGED || in.failed))
        status = hasel_error_set(err, HASEL_ESOLVER,
                                 "pocket field corner: the front's shot leaves the membrane before %g lambda at alpha = %g",
                                 MATCH_LENGTH, alpha);
    integrator_free(&in);
    if (status != HASEL_OK) return status;
    /* The membrane to the same height. */
    double v[3] = {0.0, 0.0, 0.0};
    if (!integrator_alloc(&in, (gsl_odeiv2_system){membrane_rhs, NULL, 3, &f}, 3)) {
        integrator_free(&in);
        return hasel_error_set(err, HASEL_ENOMEM, "pocket field corner: cannot allocate the integrator");
    }
    double w = 0.0, h = 1e-3;
    const double wend = sqrt(u[2]);
    for (int it = 0; w < wend && status == HASEL_OK; ++it)
        if (it > 100000 || gsl_odeiv2_evolve_apply(in.evolve, in.control, in.step, &in.sys, &w, wend, &h, v) != GSL_SUCCESS)
            status = hasel_error_set(err, HASEL_ESOLVER, "pocket field corner: the membrane's quadrature failed");
    integrator_free(&in);
    if (status != HASEL_OK) return status;
    /* What the film's far part still does beyond the read-off y_f: it lies off the membrane's
     * angle by dtheta = kappa' - cot(theta) kappa^2 / 2 (N's own angle differs from the film's by
     * the shear -kappa', its magnitude is 1 - kappa^2 / 2), kappa ~ q there, so with
     * g = -dtheta / sin^2(theta_m): kink + int g dy, extra + int (1 - cos theta_m) g dy,
     * fillet + int y g dy, over (y_f, inf) (GSL's QAGIU). */
    double tail[3];
    status = field_tail(&f, u[2], tail, err);
    if (status != HASEL_OK) return status;
    const double L = boundary_layer, xv = u[4] - v[0];
    out->virtual_kink = L * (xv + tail[0]);
    out->extra_length = L * (xv + v[1] - MATCH_LENGTH + tail[1]);
    out->fillet_area = L * L * (u[2] * xv + v[2] - u[5] + tail[2]);
    if (front != NULL) {
        front->curvature = kappa0 / L;
        front->reaction_ratio = -p;
    }
    return HASEL_OK;
}
