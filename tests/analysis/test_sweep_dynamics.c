/* The dynamics sweeps (analysis/sweep.c) against independent references:
 *  - Hill's quick release: the velocity after the release from the isometric clamp at the
 *    reference strain, against a separate integrator (GSL rk8pd on the rigid-film equations of
 *    motion, written out here from the constitutive laws: the quasi-static force of fibre/force.h,
 *    the moving mass and the viscous coefficient of effects/); loads above the isometric force at
 *    that strain (fibre/force.h at the clamp) lengthen the fibre, loads below shorten it;
 *  - the driver-limited curve behind a series resistance R against the closed form of the
 *    electrical quasi-static limit, F = F0 / (1 + R C' v)^2 (C' = dC/dx), and its convexity;
 *  - the ring-down of a free decay with every dissipation off: its loss is the impacts', booked
 *    apart (and equal to the books' contact loss in that window), never a damping ratio;
 *  - the lens's lowest mode beside a ring-down across sizes against its scaling law: under geometric
 *    similarity (same load, voltage, materials) the hold's angle is the same, the films' tension
 *    goes as 1/L and omega^2 ~ T / (rho R^3), so f ~ L^-2 and the damping ratio does not change
 *    (docs/dynamics.md section 12), whatever phase the ring is in when the hold ends. */
#include "testutil.h"
#include "testscene.h"

#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include "analysis/sweep.h"
#include "effects/effect.h"
#include "fibre/force.h"
#include "fibre/geometry.h"
#include "scene/scene.h"

static hasel_sweep_result *sweep_ok(const hasel_scene *s)
{
    hasel_sweep_result *r = malloc(sizeof *r);
    assert_non_null(r);
    hasel_error err = {0};
    const int st = hasel_sweep_run(s, r, NULL, NULL, &err);
    if (st != HASEL_OK) print_error("hasel_sweep_run: %s\n", err.message);
    assert_int_equal(st, HASEL_OK);
    assert_int_equal(r->n, s->sweep_count);
    return r;
}

static double force_all(const hasel_pouch *p, const hasel_scene *s, double alpha)
{
    double F = 0.0;
    assert_int_equal(hasel_force_energy(p, s->capacitance, s->precision, alpha, s->design.fibre.voltage, &F, NULL, NULL), HASEL_OK);
    return s->count * F;
}

/* The rigid-film equations after the release, at the plateau voltage: state (alpha, v),
 * d alpha/dt = v / x'(alpha), M dv/dt = F_e - P - c v - 1/2 (dM/dalpha) (d alpha/dt) v. */
typedef struct {
    const hasel_pouch *p;
    const hasel_scene *s;
} release_ctx;

static int release_rhs(double t, const double y[], double dydt[], void *params)
{
    (void)t;
    const release_ctx *c = params;
    hasel_kinematics k;
    hasel_geometry_eval(c->p, y[0], &k);
    double dm = 0.0;
    const double m = hasel_effect_value(c->s, "load", "mass") + c->s->count * hasel_effect_fibre_mass(c->p, c->s->design.liquid.density,
                                                                           c->s->design.film.density, y[0], &dm);
    const double cv = c->s->count * hasel_effect_viscous_coefficient(c->p, c->s->design.liquid.viscosity, &k);
    const double rate = y[1] / k.dcontraction;
    dydt[0] = rate;
    dydt[1] = (force_all(c->p, c->s, y[0]) - hasel_load_force(c->s) - cv * y[1] - 0.5 * c->s->count * dm * rate * y[1]) / m;
    return GSL_SUCCESS;
}

/* The velocity at the first extremum after the release from rest at alpha_ref (where the
 * acceleration changes sign), located by bisection of the step where it does. */
static double reference_release_velocity(const hasel_pouch *p, const hasel_scene *s, double alpha_ref)
{
    release_ctx c = {p, s};
    gsl_odeiv2_system sys = {release_rhs, NULL, 2, &c};
    double y[2] = {alpha_ref, 0.0}, t = 0.0, dydt[2];
    release_rhs(0.0, y, dydt, &c);
    const double sign = dydt[1] >= 0.0 ? 1.0 : -1.0;
    const double h = 1e-5;
    for (int n = 0; n < 200000; ++n) {
        gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-8, 1e-12, 1e-12);
        double y1[2] = {y[0], y[1]}, t1 = t;
        assert_int_equal(gsl_odeiv2_driver_apply(d, &t1, t + h, y1), GSL_SUCCESS);
        gsl_odeiv2_driver_free(d);
        release_rhs(t1, y1, dydt, &c);
        if (sign * dydt[1] <= 0.0) {
            /* Inside [t, t + h]: bisect on the acceleration's sign. */
            double lo = 0.0, hi = h, best = y1[1];
            for (int b = 0; b < 40; ++b) {
                const double mid = 0.5 * (lo + hi);
                double ym[2] = {y[0], y[1]}, tm = t;
                gsl_odeiv2_driver *e = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-9, 1e-13, 1e-13);
                assert_int_equal(gsl_odeiv2_driver_apply(e, &tm, t + mid, ym), GSL_SUCCESS);
                gsl_odeiv2_driver_free(e);
                release_rhs(tm, ym, dydt, &c);
                best = ym[1];
                if (sign * dydt[1] > 0.0) lo = mid;
                else hi = mid;
            }
            return best;
        }
        y[0] = y1[0];
        y[1] = y1[1];
        t = t1;
    }
    fail_msg("no velocity extremum after the release");
    return 0.0;
}

static void fv_scene(hasel_scene *s)
{
    hasel_test_sweep_scene(s, 1e-3, 100e-3, 40e-3);
    hasel_effect_set(s, "load", "mass", 10e-3, NULL);
    hasel_effect_set(s, "effects", "inertia", 1, NULL);
    hasel_effect_set(s, "effects", "viscous", 1, NULL);
    s->rtol = 1e-7;
    s->sweep_parameter = HASEL_SWEEP_LOAD_FORCE;
    s->sweep_record = HASEL_RECORD_SHORTENING_VELOCITY;
    s->reference_strain = 0.05;
}

static void test_hill_release(void **state)
{
    (void)state;
    hasel_scene s;
    fv_scene(&s);
    static const double loads[] = {0.5, 3.0};
    s.sweep_count = sizeof loads / sizeof loads[0];
    for (size_t i = 0; i < s.sweep_count; ++i) s.sweep_values[i] = loads[i];
    hasel_sweep_result *r = sweep_ok(&s);
    hasel_pouch p;
    assert_int_equal(hasel_pouch_init(&p, &s.design.fibre, NULL), HASEL_OK);
    double alpha_ref = 0.0;
    assert_int_equal(hasel_geometry_alpha_from_strain(&p, s.reference_strain, &alpha_ref, NULL), HASEL_OK);
    const double f_iso = force_all(&p, &s, alpha_ref);
    /* The clamp holds the quasi-static force at the plateau (the ideal source has settled). */
    for (size_t i = 0; i < r->n; ++i) assert_close(r->points[i].isometric_force, f_iso, 1e-6, 0.0);
    for (size_t i = 0; i < r->n; ++i) {
        const hasel_sweep_point *pt = &r->points[i];
        assert_true(pt->reached);
        hasel_scene si = s;
        hasel_effect_set(&si, "load", "force", loads[i], NULL);
        const double v_ref = reference_release_velocity(&p, &si, alpha_ref);
        print_message("  load %.3g N (isometric %.4g N): v %.6g m/s at %.4f %% strain, rk8pd %.6g m/s\n", loads[i],
                      f_iso, pt->velocity, 100 * pt->velocity_strain, v_ref);
        /* Above the isometric force the fibre lengthens: a negative velocity. */
        assert_true((loads[i] > f_iso) == (pt->velocity < 0.0));
        /* The sampled extremum (parabola through the samples, 70 us apart) against the separate
         * integrator: 1e-3 relative. */
        assert_close(pt->velocity, v_ref, 1e-3, 1e-5);
    }
    free(r);
}

/* Behind a series resistance, without mechanical damping. The closed form F = F0 / (1 + R C' v)^2
 * of the electrical quasi-static limit drops the charge's own rate C dV/dt: the voltage relaxes
 * in RC / (1 + R C' v), over which the fibre moves (C / C') R C' v / (1 + R C' v), and C / C' is
 * 6.5 mm here, longer than the 4.3 mm stroke, and the velocity is taken at the end of the release
 * transient, where the voltage still lags. So the form holds as R -> 0: the force at the measured
 * velocity is checked against it to 1.5 % at 2.5 Mohm (R C' v <= 0.03; measured 0.8 % at most, loads 1-2 N)
 * and 6 % at 10 Mohm (R C' v <= 0.12; measured 4.4 %). */
static double closed_form_error(double R, double *velocities, size_t *n)
{
    hasel_scene s;
    fv_scene(&s);
    hasel_effect_set(&s, "effects", "viscous", 0, NULL);
    s.series_resistance = R;
    s.hold = 40e-3; /* released at 21 ms: RC is below 1 ms */
    s.t_end = s.ramp + s.hold + s.fall;
    static const double loads[] = {1.0, 1.5, 2.0};
    s.sweep_count = sizeof loads / sizeof loads[0];
    for (size_t i = 0; i < s.sweep_count; ++i) s.sweep_values[i] = loads[i];
    hasel_sweep_result *r = sweep_ok(&s);
    hasel_pouch p;
    assert_int_equal(hasel_pouch_init(&p, &s.design.fibre, NULL), HASEL_OK);
    double worst = 0.0;
    for (size_t i = 0; i < r->n; ++i) {
        const hasel_sweep_point *pt = &r->points[i];
        assert_true(pt->reached && pt->velocity > 0.0);
        double a = 0.0;
        assert_int_equal(hasel_geometry_alpha_from_strain(&p, pt->velocity_strain, &a, NULL), HASEL_OK);
        hasel_kinematics k;
        hasel_geometry_eval(&p, a, &k);
        hasel_capacitance_value cv;
        assert_int_equal(s.capacitance->eval(&p, a, s.precision, &cv, NULL), HASEL_OK);
        const double dCdx = s.count * cv.dcapacitance / k.dcontraction;
        const double F0 = 0.5 * s.design.fibre.voltage * s.design.fibre.voltage * dCdx;
        const double F_cf = F0 / pow(1.0 + R * dCdx * pt->velocity, 2);
        const double err = fabs(pt->velocity_force - F_cf) / F_cf;
        print_message("  R %.3g ohm, load %.3g N: v %.5g m/s at %.3f %%, force %.5g N, closed form %.5g N (F0 %.5g N, "
                      "R C' v %.3g): rel %.3g\n",
                      R, loads[i], pt->velocity, 100 * pt->velocity_strain, pt->velocity_force, F_cf, F0,
                      R * dCdx * pt->velocity, err);
        worst = fmax(worst, err);
        velocities[i] = pt->velocity;
    }
    *n = r->n;
    free(r);
    return worst;
}

static void test_driver_limited(void **state)
{
    (void)state;
    double v[3], vw[3];
    size_t n = 0, nw = 0;
    const double near = closed_form_error(2.5e6, v, &n), far = closed_form_error(10e6, vw, &nw);
    assert_true(near < 0.015);
    assert_true(far < 0.06);
    /* Convex, as muscle: v(P) on equally spaced loads has positive second differences. */
    for (size_t i = 1; i + 1 < nw; ++i) assert_true(vw[i + 1] - 2 * vw[i] + vw[i - 1] > 0.0);
    for (size_t i = 1; i + 1 < n; ++i) assert_true(v[i + 1] - 2 * v[i] + v[i - 1] > 0.0);
}

/* A ring-down sweep over scale of the paper's optimum: a 5 ms ramp, a 100 ms hold, rigid films,
 * inertia without viscous flow, the load's force and mass; the caller gives the scales. */
static void ringdown_scene(hasel_scene *s, double force, double mass)
{
    hasel_test_sweep_scene(s, 5e-3, 100e-3, 5e-3);
    hasel_effect_set(s, "load", "force", force, NULL);
    hasel_effect_set(s, "load", "mass", mass, NULL);
    hasel_effect_set(s, "effects", "inertia", 1, NULL);
    hasel_effect_set(s, "effects", "viscous", 0, NULL);
    s->rtol = 1e-8;
    s->sweep_parameter = HASEL_SWEEP_SCALE;
    s->sweep_record = HASEL_RECORD_RINGDOWN;
}

/* Rigid films, inertia alone (no dissipation at all): the loaded fibre rings against its circle
 * stop; its decay is the impacts', booked as contact, never a damping ratio. */
static void test_ringdown_impacts(void **state)
{
    (void)state;
    hasel_scene s;
    ringdown_scene(&s, 0.5, 1e-3);
    s.sweep_count = 1;
    s.sweep_values[0] = 1.0;
    hasel_sweep_result *r = sweep_ok(&s);
    const hasel_sweep_point *pt = &r->points[0];
    print_message("  impacts %ld, impact loss %.4g J, damping loss %.4g J, ring_ok %d\n", pt->ring_impacts,
                  pt->impact_loss, pt->damping_loss, pt->ring_ok);
    assert_true(pt->ring_impacts > 0);
    assert_true(pt->impact_loss > 0.0);
    assert_true(pt->damping_loss == 0.0); /* nothing dissipates but the impacts */
    free(r);
}

/* The paper's 5 ms ramp rings from 0.47 to 1.29 rad about 0.87 (2 N on 5 g, rigid films, Rayleigh):
 * the lens's estimate at scales 0.75 and 1.5 (a factor 2 in size, 4 in frequency). At the static
 * equilibrium the scaling is exact up to the bisection's rounding: 1e-6. (The angle of the hold's
 * last sample gave 213.2 / 50.4 = 4.23 and damping 0.051 / 0.040; the ring's mean angle 3.97 and
 * 0.0418 / 0.0434.) */
static void test_lens_mode_scaling(void **state)
{
    (void)state;
    hasel_scene s;
    ringdown_scene(&s, 2.0, 5e-3);
    hasel_effect_set(&s, "effects", "rayleigh", 1, NULL);
    s.sweep_count = 2;
    s.sweep_values[0] = 0.75;
    s.sweep_values[1] = 1.5;
    hasel_sweep_result *r = sweep_ok(&s);
    const hasel_sweep_point *a = &r->points[0], *b = &r->points[1];
    assert_true(a->lens_found && b->lens_found);
    print_message("  lens: %.2f Hz, %.4f at 0.75; %.2f Hz, %.4f at 1.5: ratio %.4f (L^-2: 4)\n", a->lens_frequency,
                  a->lens_damping, b->lens_frequency, b->lens_damping, a->lens_frequency / b->lens_frequency);
    assert_close(a->lens_frequency / b->lens_frequency, 4.0, 1e-6, 0.0);
    assert_close(a->lens_damping / b->lens_damping, 1.0, 1e-6, 0.0);
    free(r);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hill_release),
        cmocka_unit_test(test_driver_limited),
        cmocka_unit_test(test_ringdown_impacts),
        cmocka_unit_test(test_lens_mode_scaling),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
