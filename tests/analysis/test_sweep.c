/* The load sweep (analysis/sweep.c) against the quasi-static equilibrium, and its errors:
 *  - record = static_strain over load_force: the strain at the end of the hold against the
 *    equilibrium N F_e(alpha) = P of the quasi-static force (fibre/force.h, found here by GSL's
 *    Brent solver on a bracket of its own, then the geometry's strain), independent of the
 *    transient engine that the sweep runs;
 *  - record = ringdown of a response that does not oscillate (a heavy dashpot): the sweep fails
 *    with the ring-down's reason and the value at fault, instead of a silent 0 in its table. */
#include "testutil.h"
#include "testscene.h"

#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include "analysis/sweep.h"
#include "fibre/force.h"
#include "fibre/geometry.h"
#include "fibre/lens_modes.h"
#include "scene/scene.h"
#include "../../src/effects/effect.h"

/* The paper's optimum, loaded, with a bench dashpot so that the hold settles (as
 * examples/validation-load-sweep.ini). */
static void load_sweep_scene(hasel_scene *s)
{
    hasel_test_sweep_scene(s, 20e-3, 150e-3, 20e-3);
    hasel_effect_set(s, "load", "mass", 10e-3, NULL);
    hasel_effect_set(s, "load", "damping", 2.0, NULL);
    hasel_effect_set(s, "effects", "inertia", 1, NULL);
    hasel_effect_set(s, "effects", "viscous", 1, NULL);
    s->rtol = 1e-8;
    s->sweep_parameter = HASEL_SWEEP_LOAD_FORCE;
    s->sweep_record = HASEL_RECORD_STATIC_STRAIN;
}

typedef struct {
    const hasel_pouch *p;
    const hasel_scene *s;
    double load;
} qs_ctx;

static double net_force(double alpha, void *params)
{
    const qs_ctx *c = params;
    double F = 0.0;
    assert_int_equal(hasel_force_energy(c->p, c->s->capacitance, c->s->precision, alpha, c->s->design.fibre.voltage, &F, NULL, NULL),
                     HASEL_OK);
    return c->s->count * F - c->load;
}

/* The quasi-static strain under load P: the first angle where N F_e falls to P (a 200-point scan,
 * then Brent to 1e-13 rad), 0 when P exceeds the force at rest, the stroke when the force still
 * exceeds P at the stop. */
static double quasi_static_strain(const hasel_scene *s, double load)
{
    hasel_pouch p;
    assert_int_equal(hasel_pouch_init(&p, &s->design.fibre, NULL), HASEL_OK);
    qs_ctx c = {&p, s, load};
    const double a0 = p.fibre.alpha0, a1 = p.alpha_end;
    if (!(net_force(a0, &c) > 0.0)) return 0.0;
    double lo = a0, hi = a1, alpha = a1;
    for (int i = 1; i <= 200; ++i) {
        const double a = a0 + (a1 - a0) * i / 200.0;
        if (net_force(a, &c) <= 0.0) {
            hi = a;
            break;
        }
        lo = a;
        if (i == 200) hi = lo = a1;
    }
    if (hi > lo) {
        gsl_root_fsolver *rs = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
        assert_non_null(rs);
        gsl_function fn = {net_force, &c};
        assert_int_equal(gsl_root_fsolver_set(rs, &fn, lo, hi), GSL_SUCCESS);
        int status = GSL_CONTINUE;
        for (int it = 0; it < 100 && status == GSL_CONTINUE; ++it) {
            assert_int_equal(gsl_root_fsolver_iterate(rs), GSL_SUCCESS);
            status = gsl_root_test_interval(gsl_root_fsolver_x_lower(rs), gsl_root_fsolver_x_upper(rs), 1e-13, 0.0);
        }
        assert_int_equal(status, GSL_SUCCESS);
        alpha = gsl_root_fsolver_root(rs);
        gsl_root_fsolver_free(rs);
    }
    hasel_kinematics k;
    hasel_geometry_eval(&p, alpha, &k);
    return k.strain;
}

static void test_static_strain_against_equilibrium(void **state)
{
    (void)state;
    hasel_scene s;
    load_sweep_scene(&s);
    /* A light load (near the stroke's end), a middle one and one past the blocked force. */
    static const double loads[] = {0.5, 4.0, 30.0};
    s.sweep_count = sizeof loads / sizeof loads[0];
    for (size_t i = 0; i < s.sweep_count; ++i) s.sweep_values[i] = loads[i];
    hasel_sweep_result *r = malloc(sizeof *r);
    assert_non_null(r);
    hasel_error err = {0};
    const int st = hasel_sweep_run(&s, r, NULL, NULL, &err);
    if (st != HASEL_OK) print_error("hasel_sweep_run: %s\n", err.message);
    assert_int_equal(st, HASEL_OK);
    assert_int_equal(r->n, s.sweep_count);
    for (size_t i = 0; i < r->n; ++i) {
        const hasel_sweep_point *pt = &r->points[i];
        const double ref = quasi_static_strain(&s, loads[i]);
        print_message("  load %5.2f N: static strain %.9f, quasi-static equilibrium %.9f\n", loads[i],
                      pt->static_strain, ref);
        assert_close(pt->load_force, loads[i], 0.0, 0.0);
        /* The hold's last quarter is ~6 time constants of the dashpot past the ramp: settled to
         * 1e-5 of the stroke (rtol 1e-8); a load above the blocked force does not move it. */
        assert_close(pt->static_strain, ref, 0.0, 1e-5 * r->max_strain);
    }
    assert_true(r->points[0].static_strain > r->points[1].static_strain && r->points[1].static_strain > 0.0);
    free(r);
}

/* A point that does not ring is a result of the sweep (ring_ok 0 with the reason), not a failure;
 * a ring-down that cannot be analysed at all is a failure that names the value at fault. */
static void test_failed_ringdown_is_reported(void **state)
{
    (void)state;
    hasel_scene s;
    load_sweep_scene(&s);
    /* A dashpot of 200 N s/m: the loaded fibre creeps to its equilibrium, it does not ring. With
     * the fibre's ~0.15 kg moving mass on the electrostatic spring (~2e4 N/m), zeta = c / (2 sqrt(k m))
     * is about 2: over-damped, so no second peak can exist. */
    hasel_effect_set(&s, "load", "damping", 200.0, NULL);
    s.sweep_record = HASEL_RECORD_RINGDOWN;
    s.sweep_count = 1;
    s.sweep_values[0] = 2.5;
    hasel_sweep_result *r = malloc(sizeof *r);
    assert_non_null(r);
    hasel_error err = {0};
    int st = hasel_sweep_run(&s, r, NULL, NULL, &err);
    if (st != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(st, HASEL_OK);
    assert_int_equal(r->n, 1);
    assert_int_equal(r->points[0].ring_ok, 0);
    print_message("  %s\n", r->points[0].ring.why);
    assert_non_null(strstr(r->points[0].ring.why, "does not oscillate"));
    /* Beside it, the lens's own lowest mode at the hold's state: tensioned films, so one is found,
     * and it is the pouch's at that strain (the creep's last quarter against its end: 2 %). */
    assert_true(r->points[0].lens_found);
    {
        hasel_pouch p;
        assert_int_equal(hasel_pouch_init(&p, &s.design.fibre, &err), HASEL_OK);
        double a = 0.0;
        assert_int_equal(hasel_geometry_alpha_from_strain(&p, r->points[0].static_strain, &a, &err), HASEL_OK);
        hasel_lens_modes_workspace *lw = hasel_lens_modes_alloc(0, 0);
        hasel_lens_mode m;
        int found = 0;
        assert_int_equal(hasel_lens_modes_lowest(lw, &p, a, s.design.fibre.voltage, s.design.film.youngs_modulus,
                                                 s.design.liquid.density, s.design.liquid.viscosity, &m, &found, &err),
                         HASEL_OK);
        assert_true(found);
        print_message("  lens mode %.4g Hz (at the static strain: %.4g Hz)\n", r->points[0].lens_frequency,
                      m.omega / (2.0 * 3.14159265358979323846));
        assert_close(r->points[0].lens_frequency, m.omega / (2.0 * 3.14159265358979323846), 2e-2, 0.0);
        hasel_lens_modes_free(lw);
    }

    /* A hold too short to hold 8 samples: refused, naming the value. */
    load_sweep_scene(&s);
    s.sweep_record = HASEL_RECORD_RINGDOWN;
    s.sweep_count = 1;
    s.sweep_values[0] = 2.5;
    s.hold = 1e-7;
    st = hasel_sweep_run(&s, r, NULL, NULL, &err);
    print_message("  %s\n", err.message);
    assert_int_equal(st, HASEL_EINVAL);
    assert_non_null(strstr(err.message, "sweep value 2.5"));
    assert_non_null(strstr(err.message, "samples"));
    free(r);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_static_strain_against_equilibrium),
        cmocka_unit_test(test_failed_ringdown_is_reported),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
