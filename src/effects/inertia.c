/* Inertia: the load mass plus each fibre's liquid and films (docs/dynamics.md section 2). The
 * liquid's kinetic energy is that of its potential flow inside the moving lens: the lens's
 * translation (exact: phi = U x) plus its change of shape at constant area, computed by a
 * Trefftz-Ritz method on harmonic polynomials (boundary integrals only). Validated against a
 * FreeFEM solve of the same flow (tests/validation/lensflow2d.edp). The mass depends on alpha;
 * kinetic energy is a store, not a loss. */
#include "effect.h"

#include <math.h>
#include <string.h>

#include <gsl/gsl_chebyshev.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_linalg.h>

#include "../scene/scene.h"

#define LENS_BASIS 6        /* harmonic polynomials Re(z^2k), k = 1..6 (8.8e-6 of FreeFEM; 8: 2.1e-6) */
#define LENS_NODES 12      /* Gauss-Legendre nodes on half the arc */

/* Solves the symmetric positive definite system a z = b (m x m, row-major; a and b destroyed) by
 * GSL's Cholesky after scaling to unit diagonal (the harmonic polynomials' scales differ by orders
 * of magnitude). Returns -1 if it is not positive definite. */
static int solve_spd(int m, double *a, double *b, double *z)
{
    double d[LENS_BASIS];
    for (int i = 0; i < m; ++i) {
        if (!(a[i * m + i] > 0.0)) return -1;
        d[i] = 1.0 / sqrt(a[i * m + i]);
    }
    for (int i = 0; i < m; ++i) {
        for (int j = 0; j < m; ++j) a[i * m + j] *= d[i] * d[j];
        b[i] *= d[i];
    }
    gsl_matrix_view A = gsl_matrix_view_array(a, (size_t)m, (size_t)m);
    gsl_vector_view B = gsl_vector_view_array(b, (size_t)m), Z = gsl_vector_view_array(z, (size_t)m);
    if (gsl_linalg_cholesky_decomp1(&A.matrix) != GSL_SUCCESS) return -1;
    if (gsl_linalg_cholesky_solve(&A.matrix, &B.vector, &Z.vector) != GSL_SUCCESS) return -1;
    for (int i = 0; i < m; ++i) z[i] *= d[i];
    return 0;
}

/* The lens at alpha and the rates of its shape, per unit d alpha/dt: the centroid's speed along
 * the axis (le + c/2) and the free end's (le + c), and the kinetic energy of the liquid's
 * change of shape about its centroid, int |grad phi|^2 over the lens (m^4 per rad^2; times
 * rho w (d alpha/dt)^2 / 2 it is the energy). */
typedef struct {
    double centroid_speed, end_speed, shape_energy;
} lens_rates;

static void lens_eval(const hasel_pouch *p, double a, lens_rates *out)
{
    hasel_kinematics k;
    hasel_geometry_eval(p, a, &k);
    const double lp = k.free_length, dlp = k.dfree, dle = k.dzipped;
    const double Rc = lp / (2.0 * a), dRc = (dlp * a - lp) / (2.0 * a * a);
    const double sa = sin(a), ca = cos(a);
    const double dchord = 2.0 * (dRc * sa + Rc * ca);
    out->centroid_speed = dle + 0.5 * dchord;
    out->end_speed = dle + dchord;
    /* Upper arc, theta = a tau, tau in [-1, 1]; the lower one is its mirror (the flow of the
     * change of shape is even in both axes about the centroid, so the basis is Re(z^2k)).
     * GSL's fixed Gauss-Legendre rule (tabulated nodes for this order) on tau in [0, 1]: the
     * integrands are even in tau (the change of shape is symmetric about the centroid), so the
     * half arc, doubled, is the whole. */
    gsl_integration_glfixed_table *gl = gsl_integration_glfixed_table_alloc(LENS_NODES);
    double tau[LENS_NODES], wq[LENS_NODES];
    int ok = gl != NULL;
    for (int q = 0; ok && q < LENS_NODES; ++q)
        ok = gsl_integration_glfixed_point(0.0, 1.0, (size_t)q, &tau[q], &wq[q], gl) == GSL_SUCCESS;
    if (gl != NULL) gsl_integration_glfixed_table_free(gl);
    if (!ok) {
        out->shape_energy = 0.0; /* out of memory: the translation stays */
        return;
    }
    const double b = Rc * sa; /* half chord: the basis's scale */
    double K[LENS_BASIS * LENS_BASIS], f[LENS_BASIS], c[LENS_BASIS];
    memset(K, 0, sizeof K);
    memset(f, 0, sizeof f);
    for (int q = 0; q < LENS_NODES; ++q) {
        const double th = a * tau[q], st = sin(th), ct = cos(th), ds = 2.0 * Rc * a * wq[q]; /* both halves */
        /* Velocity of the arc's point at fixed tau, less the centroid's translation. */
        const double vx = dle + dRc * sa + Rc * ca + dRc * st + Rc * tau[q] * ct - out->centroid_speed;
        const double vy = -dRc * ca + Rc * sa + dRc * ct - Rc * tau[q] * st;
        const double g = vx * st + vy * ct; /* normal velocity, outward normal (sin th, cos th) */
        const double X = Rc * st / b, Y = Rc * (ct - ca) / b;
        double psi[LENS_BASIS], dn[LENS_BASIS];
        /* z^(2k-1) and z^(2k) by repeated products: Re z^2k and d/dn of it. */
        double zr = X, zi = Y; /* z^1 */
        const double z2r = X * X - Y * Y, z2i = 2.0 * X * Y;
        for (int j = 0; j < LENS_BASIS; ++j) {
            const int n2 = 2 * (j + 1);
            /* derivative of z^n2 is n2 z^(n2-1) = (dpsi/dx - i dpsi/dy) b */
            const double gx = n2 * zr / b, gy = -n2 * zi / b;
            const double pr = zr * X - zi * Y; /* Re z^n2 */
            psi[j] = pr;
            dn[j] = gx * st + gy * ct;
            const double nr = zr * z2r - zi * z2i, ni = zr * z2i + zi * z2r;
            zr = nr;
            zi = ni;
        }
        for (int i = 0; i < LENS_BASIS; ++i) {
            f[i] += psi[i] * g * ds;
            for (int j = 0; j <= i; ++j) K[i * LENS_BASIS + j] += 0.5 * (psi[i] * dn[j] + psi[j] * dn[i]) * ds;
        }
    }
    for (int i = 0; i < LENS_BASIS; ++i)
        for (int j = i + 1; j < LENS_BASIS; ++j) K[i * LENS_BASIS + j] = K[j * LENS_BASIS + i];
    double f_copy[LENS_BASIS];
    memcpy(f_copy, f, sizeof f);
    if (solve_spd(LENS_BASIS, K, f_copy, c) != 0) {
        out->shape_energy = 0.0; /* cannot happen for a lens of positive area; the translation stays */
        return;
    }
    double e = 0.0;
    for (int i = 0; i < LENS_BASIS; ++i) e += c[i] * f[i];
    out->shape_energy = 2.0 * e; /* both arcs */
}

/* Liquid mass referred to the free end, over rho w: A (U_c / v)^2 + shape energy / v^2. */
static double liquid_mass_per_density_width(const hasel_pouch *p, double a)
{
    lens_rates r;
    lens_eval(p, a, &r);
    const double ratio = r.centroid_speed / r.end_speed;
    return p->area * ratio * ratio + r.shape_energy / (r.end_speed * r.end_speed);
}

double hasel_effect_liquid_mass_rigid(const hasel_pouch *p, double liquid_density, double alpha)
{
    lens_rates r;
    lens_eval(p, alpha, &r);
    const double ratio = r.centroid_speed / r.end_speed;
    return liquid_density * p->fibre.width * p->area * ratio * ratio;
}

double hasel_effect_fibre_mass(const hasel_pouch *p, double liquid_density, double film_density, double alpha,
                               double *dmass)
{
    const hasel_fibre *f = &p->fibre;
    /* Free films: their speed grows from zero at the zipping front to v at the free end, so on
     * average (1/3) v^2 in the kinetic energy. The zipped films do not move. */
    const double rho_w = liquid_density * f->width;
    const double film_per_length = film_density * 2.0 * f->thickness * f->width;
    hasel_kinematics k;
    hasel_geometry_eval(p, alpha, &k);
    if (dmass != NULL) {
        /* The liquid's slope by a central difference of the (smooth) Trefftz mass. */
        const double h = 1e-5 * (1.0 + alpha);
        const double dm = (liquid_mass_per_density_width(p, alpha + h) - liquid_mass_per_density_width(p, alpha - h)) /
                          (2.0 * h);
        *dmass = rho_w * dm + film_per_length * k.dfree / 3.0;
    }
    return rho_w * liquid_mass_per_density_width(p, alpha) + film_per_length * k.free_length / 3.0;
}

/* The liquid's mass over rho w is a smooth function of alpha on the stroke: a Chebyshev series,
 * made once at setup (its error against the Trefftz solve below 1e-9 relative at alpha0 from 0.24
 * to 1.1 rad, tests/effects/test_effects.c), replaces three Trefftz solves per right-hand side.
 * Its slope is the series' own derivative, summed from the same coefficients, so the kinetic
 * energy's books stay exact. The series is cut where its coefficients reach the noise of the
 * Trefftz values they interpolate (MASS_FLOOR of the largest: beyond it they are rounding, about
 * 1e-18 against 6e-4 at the paper's pouch, from the 38th term on): some 37 of MASS_ORDER terms,
 * 300 bytes that every fibre's right-hand side reads at every circuit point, where the full
 * series and a second one for the slope were 1 kB (docs/performance.md, tenth round). */
#define MASS_ORDER 64
#define MASS_FLOOR 1e-14

typedef struct {
    double load_mass;      /* kg, [load] mass */
    double count;          /* fibres in parallel */
    double liquid_density; /* kg/m^3 */
    double film_density;   /* kg/m^3 */
    /* the table: over [lo, hi] = [alpha0, alpha_end] of the pouch it was made for (width, lengths,
     * area: any other pouch, or an alpha outside, is computed directly) */
    double lo, hi, width, pouch_length, electrode_length, area;
    int nterms;              /* terms of the series kept (<= MASS_ORDER) */
    double mass[MASS_ORDER]; /* Chebyshev coefficients of m / (rho w), GSL's convention (c0 halved) */
} inertia_params;

static double table_mass(double a, void *pouch) { return liquid_mass_per_density_width(pouch, a); }

/* The series and its derivative at a, in one pass over the coefficients: the mass by Clenshaw's
 * recurrence for sum' c_j T_j(y) (GSL's gsl_cheb_eval, operation for operation), the slope by the
 * same recurrence for sum j c_j U_{j-1}(y) (T_j' = j U_{j-1}), times dy/dalpha. */
static void series2(const inertia_params *p, double a, double *m, double *dm)
{
    const double y = (2.0 * a - p->lo - p->hi) / (p->hi - p->lo), y2 = 2.0 * y;
    double b1 = 0.0, b2 = 0.0, e1 = 0.0, e2 = 0.0;
    for (int j = p->nterms - 1; j >= 1; --j) {
        const double tb = b1, te = e1, c = p->mass[j];
        b1 = y2 * b1 - b2 + c;
        b2 = tb;
        e1 = y2 * e1 - e2 + j * c;
        e2 = te;
    }
    *m = y * b1 - b2 + 0.5 * p->mass[0];
    *dm = e1 * 2.0 / (p->hi - p->lo);
}

static int same_pouch(const inertia_params *p, const hasel_pouch *q)
{
    return p->width == q->fibre.width && p->pouch_length == q->fibre.pouch_length &&
           p->electrode_length == q->fibre.electrode_length && p->area == q->area && p->lo == q->fibre.alpha0 &&
           p->hi == q->alpha_end;
}

static const hasel_effect_key inertia_keys[] = {
    HASEL_EFFECT_SWITCH("inertia", 1),
    HASEL_EFFECT_NUM("load", "mass", 0.0, 0, 1e4, 0, 0.0, NULL),
};

static int inertia_wanted(const hasel_scene *s) { return hasel_effect_switch_on(s, "inertia"); }

static int inertia_setup(void *pv, const hasel_scene *s, const hasel_pouch *pouch, hasel_error *err)
{
    inertia_params *p = pv;
    const double per_fibre = hasel_effect_fibre_mass(pouch, s->design.liquid.density, s->design.film.density,
                                                     pouch->fibre.alpha0, NULL);
    if (!(hasel_effect_value(s, "load", "mass") + per_fibre > 0.0))
        return hasel_error_set(err, HASEL_EINVAL, "%s: inertia is on but the moving mass is zero", s->path);
    p->load_mass = hasel_effect_value(s, "load", "mass");
    p->count = s->count;
    p->liquid_density = s->design.liquid.density;
    p->film_density = s->design.film.density;
    p->lo = pouch->fibre.alpha0;
    p->hi = pouch->alpha_end;
    p->width = pouch->fibre.width;
    p->pouch_length = pouch->fibre.pouch_length;
    p->electrode_length = pouch->fibre.electrode_length;
    p->area = pouch->area;
    p->hi = p->hi > p->lo ? p->hi : p->lo; /* a stroke of zero length: never tabulated (same_pouch fails below) */
    gsl_cheb_series *cs = gsl_cheb_alloc(MASS_ORDER - 1);
    int st = HASEL_OK;
    if (cs == NULL) st = hasel_error_set(err, HASEL_ENOMEM, "inertia: out of memory for the mass table");
    else if (!(p->hi > p->lo)) p->lo = p->hi = NAN; /* computed directly */
    else {
        gsl_function fn = {table_mass, (void *)pouch};
        if (gsl_cheb_init(cs, &fn, p->lo, p->hi) != GSL_SUCCESS)
            st = hasel_error_set(err, HASEL_ESOLVER, "%s: inertia: the liquid's mass table failed", s->path);
        else {
            memcpy(p->mass, gsl_cheb_coeffs(cs), sizeof p->mass);
            double top = 0.0;
            for (int j = 0; j < MASS_ORDER; ++j) top = fmax(top, fabs(p->mass[j]));
            p->nterms = MASS_ORDER;
            while (p->nterms > 8 && !(fabs(p->mass[p->nterms - 1]) > MASS_FLOOR * top)) --p->nterms;
        }
    }
    if (cs != NULL) gsl_cheb_free(cs);
    return st;
}

static void inertia_terms(const void *pv, const hasel_effect_state *st, hasel_effect_terms *out)
{
    const inertia_params *p = pv;
    const double a = st->k->alpha;
    double m, dm = 0.0;
    if (a >= p->lo && a <= p->hi && same_pouch(p, st->pouch)) {
        const hasel_fibre *f = &st->pouch->fibre;
        const double rho_w = p->liquid_density * f->width, film = p->film_density * 2.0 * f->thickness * f->width;
        double ml, dml;
        series2(p, a, &ml, &dml);
        m = rho_w * ml + film * st->k->free_length / 3.0;
        dm = rho_w * dml + film * st->k->dfree / 3.0;
    } else {
        m = hasel_effect_fibre_mass(st->pouch, p->liquid_density, p->film_density, a, &dm);
    }
    out->mass = p->load_mass + p->count * m;
    out->dmass = p->count * dm;
}

/* Kinetic energy is a store, not a loss. */
const hasel_effect_type hasel_effect_inertia = {
    .name = "inertia", .keys = inertia_keys, .nkeys = sizeof inertia_keys / sizeof inertia_keys[0],
    .params_size = sizeof(inertia_params), .wanted = inertia_wanted, .setup = inertia_setup,
    .terms = inertia_terms, .store = "kinetic", .store_kind = HASEL_STORE_KINETIC,
};
