/* Pouch kinematics against independent references: the lens area by numerical quadrature of the
 * arc shape, the paper's Eq. 3 closed form, published optima (MODEL-NOTES section 1: max no-load
 * strain peaks at alpha0 ~ 0.70 rad, ~23.5 %, for Le/Lp = 0.5; Kellaris' fill gives 0.2415 rad),
 * finite differences for the derivatives, and round trips for the inverse maps. */
#include "testutil.h"

#include <string.h>

#include <gsl/gsl_deriv.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_min.h>
#include <gsl/gsl_roots.h>

#include "fibre/geometry.h"

static hasel_pouch make_pouch(double alpha0, double Lp, double Le)
{
    hasel_fibre f = hasel_fibre_default();
    f.alpha0 = alpha0;
    f.pouch_length = Lp;
    f.electrode_length = Le;
    hasel_pouch p;
    hasel_error err = {0};
    int s = hasel_pouch_init(&p, &f, &err);
    if (s != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(s, HASEL_OK);
    return p;
}

typedef struct { double Rc, xc, yc; } arc;

static double lens_height(double x, void *params)
{
    const arc *a = params;
    double dx = x - a->xc;
    return 2.0 * (sqrt(a->Rc * a->Rc - dx * dx) + a->yc); /* both arcs */
}

/* Area between the two free arcs, by quadrature over the chord, plus nothing for the zipped part. */
static double lens_area_quadrature(const hasel_kinematics *k)
{
    double a = k->alpha, Rc = k->free_length / (2.0 * a), chord = k->free_length * sin(a) / a;
    arc ar = {Rc, 0.5 * chord, -Rc * cos(a)};
    gsl_function fn = {lens_height, &ar};
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(200);
    double area = 0, abserr = 0;
    assert_int_equal(gsl_integration_qags(&fn, 0.0, chord, 0.0, 1e-13, 200, w, &area, &abserr), GSL_SUCCESS);
    gsl_integration_workspace_free(w);
    return area;
}

static void test_area_constant_along_stroke(void **state)
{
    (void)state;
    const double alpha0s[] = {0.05, 0.2415, 0.40, 0.70, 1.12, 1.5};
    for (size_t i = 0; i < sizeof alpha0s / sizeof alpha0s[0]; ++i) {
        hasel_pouch p = make_pouch(alpha0s[i], 20e-3, 10e-3);
        for (int j = 0; j <= 10; ++j) {
            double a = p.fibre.alpha0 + (p.alpha_end - p.fibre.alpha0) * j / 10.0;
            hasel_kinematics k;
            hasel_geometry_eval(&p, a, &k);
            /* Quadrature to 1e-13 relative; the model's area is conserved to rounding. */
            assert_close(lens_area_quadrature(&k), p.area, 1e-10, 0.0);
            /* Inextensible films: zipped + free = Lp. */
            assert_close(k.zipped_length + k.free_length, p.fibre.pouch_length, 1e-15, 0.0);
        }
    }
}

static void test_rest_state(void **state)
{
    (void)state;
    hasel_pouch p = make_pouch(0.40, 20e-3, 10e-3);
    hasel_kinematics k;
    hasel_geometry_eval(&p, p.fibre.alpha0, &k);
    assert_true(k.strain == 0.0);
    assert_true(k.zipped_length == 0.0);
    /* h(alpha0) = Lp sin(alpha0) / alpha0: the chord of the whole film. */
    assert_close(k.length, 20e-3 * sin(0.40) / 0.40, 1e-15, 0.0);
}

/* Seed paper Eq. 3, written independently of geometry.c. */
static double strain_eq3(double a0, double Lp, double A, double a)
{
    return 1.0 - (a0 / sin(a0)) * (1.0 + sqrt(2.0 * A) / Lp * (sin(a) - a) / sqrt(a - sin(a) * cos(a)));
}

static void test_strain_matches_eq3(void **state)
{
    (void)state;
    const double alpha0s[] = {0.29, 0.40, 0.70, 1.12};
    for (size_t i = 0; i < 4; ++i) {
        hasel_pouch p = make_pouch(alpha0s[i], 20e-3, 10e-3);
        for (int j = 1; j <= 8; ++j) {
            double a = p.fibre.alpha0 + (p.alpha_end - p.fibre.alpha0) * j / 8.0;
            hasel_kinematics k;
            hasel_geometry_eval(&p, a, &k);
            /* Eq. 3 cancels in 1 - (...): absolute tolerance 1e-13 in strain. */
            assert_close(k.strain, strain_eq3(p.fibre.alpha0, 20e-3, p.area, a), 0.0, 1e-13);
        }
    }
}

static double negative_max_strain(double alpha0, void *params)
{
    (void)params;
    hasel_pouch p = make_pouch(alpha0, 20e-3, 10e-3);
    hasel_kinematics k;
    hasel_geometry_eval(&p, p.alpha_end, &k);
    return -k.strain;
}

static void test_max_strain_peak(void **state)
{
    (void)state;
    gsl_function fn = {negative_max_strain, NULL};
    gsl_min_fminimizer *m = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
    assert_int_equal(gsl_min_fminimizer_set(m, &fn, 0.7, 0.3, 1.2), GSL_SUCCESS);
    for (int i = 0; i < 100; ++i) {
        gsl_min_fminimizer_iterate(m);
        if (gsl_min_test_interval(gsl_min_fminimizer_x_lower(m), gsl_min_fminimizer_x_upper(m), 1e-6, 0) == GSL_SUCCESS)
            break;
    }
    double a_best = gsl_min_fminimizer_x_minimum(m), s_best = -gsl_min_fminimizer_f_minimum(m);
    gsl_min_fminimizer_free(m);
    /* Published: alpha0 = 0.70 +- 0.01 rad, 23.5 +- 0.1 % (paper Fig. 3a; MODEL-NOTES 1). */
    assert_close(a_best, 0.70, 0.0, 0.01);
    assert_close(s_best, 0.235, 0.0, 0.001);
    /* Eq. 15: 0.29 and 1.12 rad keep about 80 % of the peak (the paper's range; 2 % slack). */
    assert_close(-negative_max_strain(0.29, NULL) / s_best, 0.80, 0.0, 0.02);
    assert_close(-negative_max_strain(1.12, NULL) / s_best, 0.80, 0.0, 0.02);
}

static double kellaris_fill_residual(double alpha0, void *params)
{
    (void)params;
    const double Lp = 20e-3, Le = 10e-3;
    return hasel_geometry_area(Lp, alpha0) - (Lp - Le) * (Lp - Le) / HASEL_PI;
}

static void test_kellaris_fill_rule(void **state)
{
    (void)state;
    gsl_function fn = {kellaris_fill_residual, NULL};
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    gsl_root_fsolver_set(s, &fn, 0.05, 1.0);
    for (int i = 0; i < 200; ++i) {
        gsl_root_fsolver_iterate(s);
        if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), 1e-12, 0) == GSL_SUCCESS)
            break;
    }
    double a0 = gsl_root_fsolver_root(s);
    gsl_root_fsolver_free(s);
    assert_close(a0, 0.2415, 0.0, 5e-5); /* Kellaris et al.: 0.2415 rad, 4 digits given */
    /* With that fill both stops coincide: the electrode zips fully exactly as the circle closes. */
    hasel_pouch p = make_pouch(a0, 20e-3, 10e-3);
    assert_int_equal(p.stop, HASEL_STOP_ELECTRODE | HASEL_STOP_CIRCLE);
    assert_close(p.alpha_end, HASEL_PI_2, 1e-9, 0.0);
}

static void test_stops(void **state)
{
    (void)state;
    /* Less liquid than Kellaris' rule: the electrode stop comes first, at le = Le. */
    hasel_pouch p = make_pouch(0.20, 20e-3, 10e-3);
    assert_int_equal(p.stop, HASEL_STOP_ELECTRODE);
    hasel_kinematics k;
    hasel_geometry_eval(&p, p.alpha_end, &k);
    assert_close(k.zipped_length, 10e-3, 1e-14, 0.0);
    assert_true(p.alpha_end < HASEL_PI_2);
    /* More liquid: the free region closes into a circle first, circumference lp = sqrt(4 pi A). */
    p = make_pouch(0.40, 20e-3, 10e-3);
    assert_int_equal(p.stop, HASEL_STOP_CIRCLE);
    hasel_geometry_eval(&p, p.alpha_end, &k);
    assert_close(k.free_length, sqrt(HASEL_PI * p.area), 1e-14, 0.0); /* half-circle arcs: lp = pi R, A = pi R^2 */
    assert_true(k.zipped_length < 10e-3);
}

typedef struct { hasel_pouch *p; int which; } deriv_ctx;

static double kin_component(double a, void *params)
{
    deriv_ctx *c = params;
    hasel_kinematics k;
    hasel_geometry_eval(c->p, a, &k);
    return c->which == 0 ? k.zipped_length : c->which == 1 ? k.contraction : k.free_length;
}

static void test_derivatives(void **state)
{
    (void)state;
    const double alpha0s[] = {0.01, 0.29, 0.70, 1.12};
    for (size_t i = 0; i < 4; ++i) {
        hasel_pouch p = make_pouch(alpha0s[i], 20e-3, 10e-3);
        for (int j = 0; j <= 4; ++j) {
            double a = p.fibre.alpha0 + (p.alpha_end - p.fibre.alpha0) * (0.05 + 0.9 * j / 4.0);
            hasel_kinematics k;
            hasel_geometry_eval(&p, a, &k);
            for (int w = 0; w < 3; ++w) {
                deriv_ctx c = {&p, w};
                gsl_function fn = {kin_component, &c};
                double d = 0, e = 0;
                gsl_deriv_central(&fn, a, 1e-4 * a, &d, &e);
                double analytic = w == 0 ? k.dzipped : w == 1 ? k.dcontraction : k.dfree;
                /* Central difference accuracy ~1e-9 of the scale Lp; relative 1e-6 plus that. */
                assert_close(analytic, d, 1e-6, 10 * e + 1e-12);
            }
            assert_true(k.dcontraction > 0.0); /* strain rises monotonically along the stroke */
        }
    }
}

static void test_inverse_maps(void **state)
{
    (void)state;
    const double alpha0s[] = {0.20, 0.2415, 0.40, 1.12};
    for (size_t i = 0; i < 4; ++i) {
        hasel_pouch p = make_pouch(alpha0s[i], 20e-3, 10e-3);
        hasel_error err = {0};
        for (int j = 0; j <= 20; ++j) {
            double a = (j == 20) ? p.alpha_end : p.fibre.alpha0 + (p.alpha_end - p.fibre.alpha0) * j / 20.0;
            hasel_kinematics k;
            hasel_geometry_eval(&p, a, &k);
            double back = 0;
            assert_int_equal(hasel_geometry_alpha_from_strain(&p, k.strain, &back, &err), HASEL_OK);
            assert_close(back, a, 1e-12, 0.0); /* strain is well conditioned in alpha over the stroke */
            assert_int_equal(hasel_geometry_alpha_from_zipped_length(&p, k.zipped_length, &back, &err), HASEL_OK);
            /* le has zero slope at a circle stop (dle/da -> 0): accuracy there is sqrt(eps)-limited. */
            assert_close(back, a, (j >= 19 && (p.stop & HASEL_STOP_CIRCLE)) ? 1e-7 : 1e-11, 0.0);
        }
        double back = 0;
        assert_int_equal(hasel_geometry_alpha_from_strain(&p, -0.01, &back, &err), HASEL_ERANGE);
        hasel_error_clear(&err);
        assert_int_equal(hasel_geometry_alpha_from_strain(&p, 0.9, &back, &err), HASEL_ERANGE);
        hasel_error_clear(&err);
        assert_int_equal(hasel_geometry_alpha_from_zipped_length(&p, 0.011, &back, &err), HASEL_ERANGE);
    }
}

static void test_invalid_designs(void **state)
{
    (void)state;
    struct { double alpha0, Lp, Le, t; const char *key; } bad[] = {
        {0.0, 20e-3, 10e-3, 20e-6, "alpha0"},   {1.5708, 20e-3, 10e-3, 20e-6, "alpha0"},
        {0.4, 20e-3, 21e-3, 20e-6, "electrode_length"}, {0.4, 20e-3, 10e-3, -1e-6, "thickness"},
        {0.4, 20e-3, 10e-3, 2e-3, "thickness"}, {NAN, 20e-3, 10e-3, 20e-6, "alpha0"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        hasel_fibre f = hasel_fibre_default();
        f.alpha0 = bad[i].alpha0;
        f.pouch_length = bad[i].Lp;
        f.electrode_length = bad[i].Le;
        f.thickness = bad[i].t;
        hasel_pouch p;
        hasel_error err = {0};
        assert_int_equal(hasel_pouch_init(&p, &f, &err), HASEL_ERANGE);
        assert_non_null(strstr(err.message, bad[i].key));
    }
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_area_constant_along_stroke),
        cmocka_unit_test(test_rest_state),
        cmocka_unit_test(test_strain_matches_eq3),
        cmocka_unit_test(test_max_strain_peak),
        cmocka_unit_test(test_kellaris_fill_rule),
        cmocka_unit_test(test_stops),
        cmocka_unit_test(test_derivatives),
        cmocka_unit_test(test_inverse_maps),
        cmocka_unit_test(test_invalid_designs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
