/* The fluid pocket (fibre/pocket.c) against two independent solutions of the film as an elastica.
 *
 * 1. The corner: its closed forms (virtual kink, extra length, fillet area) against the FreeFEM
 *    finite-element solution of the clamped elastica (pocket2d.edp, stored in pocket-corners.csv
 *    at N = 6000, within 5e-7 of converged): tolerance 2e-6.
 * 2. The whole cross-section: the half lens as an elastica with the lens pressure, clamped at the
 *    zipping front and symmetric at the lens's top, solved here by finite differences and GSL's
 *    hybrid Newton (its own discretisation, 400 nodes, within 0.5 % of 800; no closed form), for
 *    the film length, liquid area and tension of the model's clamped bound. The model neglects the
 *    pressure within the corners, an error of order lambda / R in its correction, and here it is
 *    large: the model's chord between the clamps carries 75 % of the elastica's correction at
 *    alpha 1.2 and 58 % at 1.4 (docs/model.md 8.4). Asserted: the model's error is below half of
 *    the correction and below the ideal lens's, and with films ten times softer (lambda / R three
 *    times smaller) below 0.15 of it: the error is the model's order, not a mistake.
 *    The same elastica at no load (no axial force at the clamps, the film length set by the
 *    zipping front's energy release D kappa0^2 / 2 = G / 2 per film) gives the stroke end of the
 *    clamped bound without the model's assumptions: 17.03 % against the model's 16.42 % for BOPP
 *    (the ideal 21.06 %); asserted within 0.2 of the stroke loss (0.07 with films ten times softer).
 * 3. Limits: films without bending give back the ideal kinematics (geometry.c) to 1e-9; the
 *    corrected stroke is monotone and the refused inputs are refused.
 * 4. The drainage's closed form t(h) against a Runge-Kutta integration of its ODE,
 *    -dh/dt = q(h) h^3 / (4 mu L^2), from h = g (1e-6).
 * 5. The front's corner in the field (pocket_field.c): with the field off, the clamped closed forms
 *    (5e-6 of lambda); with Kellaris' tension, against the FreeFEM finite-element solution of the
 *    same corner (pocketfield2d.edp, stored in pocket-field-corners.csv), whose front is not told
 *    to carry no moment and carries none (the free boundary: Kellaris' balance); the table the
 *    curve uses against direct solves; the field's stroke between the bounds. */
#include "testutil.h"

#include <stdlib.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_multiroots.h>
#include <gsl/gsl_vector.h>

#include "fibre/elastica.h"
#include "fibre/geometry.h"
#include "fibre/pocket.h"

#define REFERENCE HASEL_SOURCE_DIR "/tests/validation/pocket-corners.csv"
#define FIELD_REFERENCE HASEL_SOURCE_DIR "/tests/validation/pocket-field-corners.csv"
#define CORNER_TOLERANCE 2e-6
#define SECTION_TOLERANCE 0.5        /* of the correction, BOPP */
#define SECTION_TOLERANCE_SOFT 0.15  /* films ten times softer */

static const hasel_pocket_film bopp = {2.5e9, 0.33, NULL};
/* BOPP and films ten times softer (lambda / R three times smaller) */
static const hasel_pocket_film bopp_and_softer[2] = {{2.5e9, 0.33, NULL}, {2.5e8, 0.33, NULL}};

static void test_corner_against_freefem(void **state)
{
    (void)state;
    FILE *fp = hasel_test_table_open(REFERENCE);
    int rows = 0;
    double a, k, e, f;
    while (hasel_test_table_row(fp, 4, "%lf,%lf,%lf,%lf", &a, &k, &e, &f)) {
        /* Any lambda: the corner scales with it (lengths lambda, area lambda^2). */
        const double lambda = 3.7e-4;
        hasel_pocket_corner c;
        hasel_pocket_corner_eval(lambda, a, &c);
        print_message("alpha %.4f: kink %.9f (FE %.9f), extra %.9f (%.9f), fillet %.9f (%.9f)\n", a,
                      c.virtual_kink / lambda, k, c.extra_length / lambda, e, c.fillet_area / (lambda * lambda), f);
        assert_close(c.virtual_kink / lambda, k, CORNER_TOLERANCE, 0.0);
        assert_close(c.extra_length / lambda, e, CORNER_TOLERANCE, 0.0);
        assert_close(c.fillet_area / (lambda * lambda), f, CORNER_TOLERANCE, 0.0);
        ++rows;
    }
    fclose(fp);
    assert_true(rows >= 6);
}

/* ---- the half lens by finite differences ----
 * Unknowns theta_1 .. theta_{n-1} (theta_0 = 0: clamp; theta_n = 0: the lens's top), the force
 * N0 = (Nx, Ny) the film carries at the clamp and the pressure p. With x, y the film's position
 * (trapezoidal sums of cos, sin theta), N(s) = N0 + p (y, -x) and
 *   D theta'' = (Nx + p y) sin theta - (Ny - p x) cos theta     at the inner nodes,
 *   Ny - p x(top) = 0 (symmetry), area under the half film = A / 4, |N0| = T. */
typedef struct {
    size_t n;
    double h, D, T, quarter_area;
    double *x, *y;
    /* no_load: the unknowns are Ny, p and the film length ell (Nx = 0), closed by the front's
     * energy release D kappa0^2 / 2 = G / 2 per film instead of |N0| = T */
    int no_load;
    double G;
} section;

static void section_shape(const section *q, const gsl_vector *u)
{
    q->x[0] = q->y[0] = 0.0;
    double prev = 0.0;
    for (size_t i = 1; i <= q->n; ++i) {
        const double th = i < q->n ? gsl_vector_get(u, i - 1) : 0.0;
        q->x[i] = q->x[i - 1] + 0.5 * q->h * (cos(prev) + cos(th));
        q->y[i] = q->y[i - 1] + 0.5 * q->h * (sin(prev) + sin(th));
        prev = th;
    }
}

static int section_residual(const gsl_vector *u, void *params, gsl_vector *r)
{
    section *q = params;
    const size_t n = q->n;
    double Nx, Ny, p;
    if (q->no_load) {
        Nx = 0.0;
        Ny = gsl_vector_get(u, n - 1);
        p = gsl_vector_get(u, n);
        q->h = 0.5 * gsl_vector_get(u, n + 1) / (double)n;
        q->T = Ny; /* the scale of the residuals */
    } else {
        Nx = gsl_vector_get(u, n - 1);
        Ny = gsl_vector_get(u, n);
        p = gsl_vector_get(u, n + 1);
    }
    section_shape(q, u);
    double area = 0.0, prev = 0.0;
    for (size_t i = 1; i < n; ++i) {
        const double th = gsl_vector_get(u, i - 1);
        const double next = i + 1 < n ? gsl_vector_get(u, i) : 0.0;
        const double bend = q->D * (next - 2.0 * th + prev) / (q->h * q->h);
        gsl_vector_set(r, i - 1, (bend - (Nx + p * q->y[i]) * sin(th) + (Ny - p * q->x[i]) * cos(th)) / q->T);
        prev = th;
    }
    /* area = int y dx along the film: trapezoids of y cos theta */
    prev = 0.0;
    for (size_t i = 1; i <= n; ++i) {
        const double th = i < n ? gsl_vector_get(u, i - 1) : 0.0;
        area += 0.5 * q->h * (q->y[i - 1] * cos(prev) + q->y[i] * cos(th));
        prev = th;
    }
    gsl_vector_set(r, n - 1, (Ny - p * q->x[n]) / q->T);
    gsl_vector_set(r, n, area / q->quarter_area - 1.0);
    if (q->no_load) {
        /* one-sided second-order slope at the clamp (theta_0 = 0) */
        const double kappa0 = (4.0 * gsl_vector_get(u, 0) - gsl_vector_get(u, 1)) / (2.0 * q->h);
        gsl_vector_set(r, n + 1, kappa0 / sqrt(q->G / q->D) - 1.0);
    } else {
        gsl_vector_set(r, n + 1, sqrt(Nx * Nx + Ny * Ny) / q->T - 1.0);
    }
    return GSL_SUCCESS;
}

/* The half lens with film length ell (both halves), liquid area A and tension T (no_load = 0:
 * returns the chord between the two clamps, front and seal), or at no load from ell as the start
 * (no_load = 1: returns the pouch's length Lp - ell + chord, ell found); from the membrane arc of
 * half-angle am with the corner's elastica at the clamp as the start (Newton does not find it from
 * a kink). */
static double section_solve(double ell, double A, double T, double D, double am, int no_load, double G, double Lp)
{
    const double lambda = sqrt(D / T);
    const size_t n = 400;
    section q = {n, 0.5 * ell / (double)n, D, T, 0.25 * A, calloc(n + 1, sizeof(double)), calloc(n + 1, sizeof(double)),
                 no_load, G};
    assert_non_null(q.x);
    assert_non_null(q.y);
    gsl_vector *u = gsl_vector_alloc(n + 2);
    for (size_t i = 1; i < n; ++i) {
        const double si = (double)i * q.h;
        gsl_vector_set(u, i - 1, am * (1.0 - (double)i / (double)n) - 4.0 * atan(tan(0.25 * am) * exp(-si / lambda)));
    }
    const double R = 0.5 * ell / am;
    if (no_load) {
        gsl_vector_set(u, n - 1, T);
        gsl_vector_set(u, n, T / R);
        gsl_vector_set(u, n + 1, ell);
    } else {
        gsl_vector_set(u, n - 1, T * cos(am));
        gsl_vector_set(u, n, T * sin(am));
        gsl_vector_set(u, n + 1, T / R);
    }
    gsl_multiroot_function fn = {section_residual, n + 2, &q};
    gsl_multiroot_fsolver *s = gsl_multiroot_fsolver_alloc(gsl_multiroot_fsolver_hybrids, n + 2);
    assert_non_null(s);
    gsl_multiroot_fsolver_set(s, &fn, u);
    int status = GSL_CONTINUE;
    for (int it = 0; it < 200 && status == GSL_CONTINUE; ++it) {
        const int st = gsl_multiroot_fsolver_iterate(s);
        if (st != GSL_SUCCESS) {
            print_message("  hybrid Newton stopped at iteration %d: %s, |f| %.3g\n", it, gsl_strerror(st),
                          gsl_blas_dnrm2(s->f));
            break;
        }
        status = gsl_multiroot_test_residual(s->f, 1e-10);
    }
    /* The residuals are relative (to T, to the area): converged when their norm is at rounding
     * level, whether or not the solver still reports progress. */
    assert_true(gsl_blas_dnrm2(s->f) < 1e-9);
    section_residual(s->x, &q, s->f); /* the shape (and h) of the solution */
    const double chord = 2.0 * q.x[n];
    const double result = no_load ? Lp - gsl_vector_get(s->x, n + 1) + chord : chord;
    gsl_multiroot_fsolver_free(s);
    gsl_vector_free(u);
    free(q.x);
    free(q.y);
    return result;
}

static double section_chord(double ell, double A, double T, double D, double am)
{
    return section_solve(ell, A, T, D, am, 0, 0.0, 0.0);
}

/* The membrane lens with film ell and area A: half-angle from ell^2 f(a) / (2 a^2) = A (it rises
 * monotonically with a), chord ell sin a / a. */
static double membrane_angle(double ell, double A)
{
    double lo = 1e-6, hi = HASEL_PI_2;
    for (int it = 0; it < 200; ++it) {
        const double m = 0.5 * (lo + hi);
        if (ell * ell * (m - sin(m) * cos(m)) / (2.0 * m * m) < A) lo = m;
        else hi = m;
    }
    return 0.5 * (lo + hi);
}

static void test_cross_section_against_finite_differences(void **state)
{
    (void)state;
    hasel_fibre f = hasel_fibre_default();
    hasel_pouch p;
    hasel_error err = {0};
    assert_int_equal(hasel_pouch_init(&p, &f, &err), HASEL_OK);
    const double angles[] = {1.2, 1.4};
    const hasel_pocket_film *films = bopp_and_softer;
    const double tolerance[] = {SECTION_TOLERANCE, SECTION_TOLERANCE_SOFT};
    for (size_t m = 0; m < 2; ++m)
        for (size_t j = 0; j < sizeof angles / sizeof angles[0]; ++j) {
            hasel_pocket_state st;
            assert_int_equal(hasel_pocket_eval(&p, &films[m], HASEL_POCKET_CLAMPED, angles[j], NULL, 0, &st, &err),
                             HASEL_OK);
            hasel_elastica el;
            hasel_elastica_kink(st.tension, angles[j], f.thickness, films[m].youngs_modulus, films[m].poisson_ratio, &el);
            const double ell = f.pouch_length - st.zipped_length;
            const double chord_model = st.length - st.zipped_length;
            const double am = membrane_angle(ell, p.area);
            const double chord_ideal = ell * sin(am) / am;
            const double chord_fd = section_chord(ell, p.area, st.tension, el.bending_rigidity, am);
            const double dev = (chord_model - chord_fd) / (chord_fd - chord_ideal);
            print_message("E %.3g Pa, alpha %.4f: lambda %.3g mm, lambda/R %.3f; chord: membrane %.6g mm, model %.6g mm, "
                          "elastica (FD) %.6g mm; model's error %+.1f %% of the correction\n",
                          films[m].youngs_modulus, angles[j], st.boundary_layer * 1e3,
                          st.boundary_layer * 2.0 * am / ell, chord_ideal * 1e3, chord_model * 1e3, chord_fd * 1e3,
                          100 * dev);
            assert_true(fabs(dev) <= tolerance[m]);
            assert_true(fabs(chord_model - chord_fd) < fabs(chord_ideal - chord_fd));
        }
}

static void test_no_load_against_finite_differences(void **state)
{
    (void)state;
    hasel_fibre f = hasel_fibre_default();
    hasel_pouch p;
    hasel_error err = {0};
    assert_int_equal(hasel_pouch_init(&p, &f, &err), HASEL_OK);
    hasel_kinematics ideal;
    hasel_geometry_eval(&p, p.alpha_end, &ideal);
    const double G = HASEL_EPS0 * f.eps_film * f.voltage * f.voltage / (4.0 * f.thickness);
    const hasel_pocket_film *films = bopp_and_softer;
    const double tolerance[] = {0.2, 0.07};
    for (size_t m = 0; m < 2; ++m) {
        hasel_pocket_stroke sk;
        assert_int_equal(hasel_pocket_stroke_eval(&p, &films[m], HASEL_POCKET_CLAMPED, NULL, 0, &sk, &err), HASEL_OK);
        hasel_elastica el;
        hasel_elastica_kink(sk.end.tension, sk.end.alpha, f.thickness, films[m].youngs_modulus, films[m].poisson_ratio,
                            &el);
        const double ell = f.pouch_length - sk.end.zipped_length;
        const double length = section_solve(ell, p.area, sk.end.tension, el.bending_rigidity, 1.4, 1, G, f.pouch_length);
        const double strain_fd = 1.0 - length / p.length0;
        const double dev = (sk.end.strain - strain_fd) / (ideal.strain - strain_fd);
        print_message("E %.3g Pa, no load: strain ideal %.4f %%, elastica (FD) %.4f %%, model %.4f %%: model's error "
                      "%+.1f %% of the stroke loss\n",
                      films[m].youngs_modulus, 100 * ideal.strain, 100 * strain_fd, 100 * sk.end.strain, 100 * dev);
        assert_true(fabs(dev) <= tolerance[m]);
        assert_true(strain_fd < ideal.strain);
    }
}

static void test_limits(void **state)
{
    (void)state;
    hasel_fibre f = hasel_fibre_default();
    hasel_pouch p;
    hasel_error err = {0};
    assert_int_equal(hasel_pouch_init(&p, &f, &err), HASEL_OK);
    /* No bending (E tiny): the ideal kinematics, all three cases. */
    const hasel_pocket_film soft = {1e-9, 0.33, NULL};
    for (int b = 1; b <= 3; ++b) {
        for (double a = 0.5; a < HASEL_PI_2; a += 0.25) {
            hasel_pocket_state st;
            hasel_kinematics k;
            assert_int_equal(hasel_pocket_eval(&p, &soft, b, a, NULL, 0, &st, &err), HASEL_OK);
            hasel_geometry_eval(&p, a, &k);
            assert_close(st.strain, k.strain, 0.0, 1e-9);
            assert_close(st.zipped_length, k.zipped_length, 0.0, 1e-9 * f.pouch_length);
        }
        hasel_pocket_stroke sk;
        assert_int_equal(hasel_pocket_stroke_eval(&p, &soft, b, NULL, 0, &sk, &err), HASEL_OK);
        assert_close(sk.start.alpha, f.alpha0, 1e-6, 0.0);
        assert_close(sk.end.strain, 0.21056318420194434, 0.0, 1e-8);
    }
    /* BOPP: the stroke is shorter, the more corners round, and strain rises along it. */
    hasel_pocket_stroke c, s;
    assert_int_equal(hasel_pocket_stroke_eval(&p, &bopp, HASEL_POCKET_CLAMPED, NULL, 0, &c, &err), HASEL_OK);
    assert_int_equal(hasel_pocket_stroke_eval(&p, &bopp, HASEL_POCKET_SEALS, NULL, 0, &s, &err), HASEL_OK);
    assert_true(c.end.strain < s.end.strain && s.end.strain < 0.21056318420194434);
    assert_close(c.start.zipped_length, 0.0, 0.0, 1e-12);
    double last = -1.0;
    for (double a = c.start.alpha; a <= c.end.alpha; a += 0.01) {
        hasel_pocket_state st;
        assert_int_equal(hasel_pocket_eval(&p, &bopp, HASEL_POCKET_CLAMPED, a, NULL, 0, &st, &err), HASEL_OK);
        assert_true(st.strain > last);
        last = st.strain;
    }
    /* Less liquid than Kellaris' fill ends at the electrode's end: the real zipped length is Le there. */
    hasel_fibre v = f;
    v.alpha0 = 0.2;
    v.thickness = 18e-6;
    v.voltage = 8e3;
    hasel_pouch pv;
    assert_int_equal(hasel_pouch_init(&pv, &v, &err), HASEL_OK);
    assert_int_equal(pv.stop, HASEL_STOP_ELECTRODE);
    for (int b = 1; b <= 3; ++b) {
        hasel_pocket_stroke e;
        assert_int_equal(hasel_pocket_stroke_eval(&pv, &bopp, b, NULL, 0, &e, &err), HASEL_OK);
        assert_int_equal(e.stop, HASEL_STOP_ELECTRODE);
        /* the field's corner is a shooting solution: its lengths carry 1e-9 of lambda's noise */
        assert_close(e.end.zipped_length, v.electrode_length, 0.0, (b == HASEL_POCKET_FIELD ? 1e-9 : 1e-12) * v.pouch_length);
        assert_true(e.end.alpha > pv.alpha_end && e.end.alpha < HASEL_PI_2);
    }
    /* Refused: no modulus, an unpowered fibre, films too stiff for the lens. */
    const hasel_pocket_film none = {0.0, 0.33, NULL}, steel = {2e11, 0.3, NULL};
    hasel_pocket_stroke x;
    assert_int_equal(hasel_pocket_stroke_eval(&p, &none, HASEL_POCKET_CLAMPED, NULL, 0, &x, &err), HASEL_EINVAL);
    hasel_fibre g = f;
    g.thickness = 200e-6;
    hasel_pouch q;
    assert_int_equal(hasel_pouch_init(&q, &g, &err), HASEL_OK);
    assert_int_equal(hasel_pocket_stroke_eval(&q, &steel, HASEL_POCKET_CLAMPED, NULL, 0, &x, &err), HASEL_ERANGE);
    g = f;
    g.voltage = 0.0;
    assert_int_equal(hasel_pouch_init(&q, &g, &err), HASEL_OK);
    assert_int_equal(hasel_pocket_stroke_eval(&q, &bopp, HASEL_POCKET_CLAMPED, NULL, 0, &x, &err), HASEL_EINVAL);
}

/* With the field off (release 0) the corner in the field is the clamped one: its closed forms, the
 * clamp's curvature 2 sin(alpha/2) / lambda and the clamp's pull T sin(alpha) on the film. */
#define FIELD_OFF_TOLERANCE 5e-6
static void test_field_corner_limits(void **state)
{
    (void)state;
    hasel_error err = {0};
    const double lambda = 3.7e-4;
    for (double a = 0.3; a < HASEL_PI_2 + 1e-9; a += 0.25) {
        const double alpha = a > HASEL_PI_2 ? HASEL_PI_2 : a;
        hasel_pocket_corner c, k;
        hasel_pocket_front fr;
        assert_int_equal(hasel_pocket_corner_field(alpha, 0.3 * lambda, 0.0, lambda, &c, &fr, &err), HASEL_OK);
        hasel_pocket_corner_eval(lambda, alpha, &k);
        assert_close(c.virtual_kink / lambda, k.virtual_kink / lambda, 0.0, FIELD_OFF_TOLERANCE);
        assert_close(c.extra_length / lambda, k.extra_length / lambda, 0.0, FIELD_OFF_TOLERANCE);
        assert_close(c.fillet_area / (lambda * lambda), k.fillet_area / (lambda * lambda), 0.0, FIELD_OFF_TOLERANCE);
        assert_close(fr.curvature * lambda, 2.0 * sin(0.5 * alpha), 1e-12, 0.0);
        assert_close(fr.reaction_ratio, -sin(alpha), 0.0, 1e-8);
    }
    /* More release than 1 - cos(alpha) has no equilibrium front; bad inputs are refused. */
    hasel_pocket_corner c;
    assert_int_equal(hasel_pocket_corner_field(1.2, 1e-4, 1.01 * (1.0 - cos(1.2)), lambda, &c, NULL, &err), HASEL_ERANGE);
    assert_int_equal(hasel_pocket_corner_field(1.2, 0.0, 0.1, lambda, &c, NULL, &err), HASEL_EINVAL);
    assert_int_equal(hasel_pocket_corner_field(2.0, 1e-4, 0.1, lambda, &c, NULL, &err), HASEL_EINVAL);
}

/* pocket-field-corners.csv: FreeFEM's corner at 1000 elements (250 and 500 differ by 6e-8). Found:
 * the front's force within 1.2e-8 relatively, the kink and the extra length within 8.4e-6 lambda,
 * the fillet within 2.9e-5 lambda^2 (the C code's read-off at 16 lambda, where its shots' growing
 * mode is zeroed against the quasi-static curvature, leaves that much; it grows with g / lambda),
 * so 1e-7, 2e-5 lambda and 6e-5 lambda^2. The FE front was left free of moment (the free boundary)
 * and the far tension T not imposed: it must come out as Kellaris' T, 2T (1 - cos alpha) = G, to
 * the FE's own 5e-8 at most, so 1e-6. */
#define FIELD_FORCE_TOLERANCE 1e-7
#define FIELD_LENGTH_TOLERANCE 2e-5
#define FIELD_AREA_TOLERANCE 6e-5
#define FIELD_KELLARIS 1e-6
static void test_field_corner_against_freefem(void **state)
{
    (void)state;
    FILE *fp = hasel_test_table_open(FIELD_REFERENCE);
    int rows = 0;
    double a, b, k, e, f, far_tension, reaction;
    hasel_error err = {0};
    while (hasel_test_table_row(fp, 7, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &a, &b, &far_tension, &reaction, &k, &e, &f)) {
        const double lambda = 3.7e-4, release = 1.0 - cos(a);
        hasel_pocket_corner c;
        hasel_pocket_front fr;
        assert_int_equal(hasel_pocket_corner_field(a, b * lambda, release, lambda, &c, &fr, &err), HASEL_OK);
        print_message("alpha %.4f g/lambda %.3f: kink %.7f (FE %.7f), extra %.7f (%.7f), fillet %.7f (%.7f), "
                      "front force %.9f T (%.9f), FE far tension %.9f T\n",
                      a, b, c.virtual_kink / lambda, k, c.extra_length / lambda, e, c.fillet_area / (lambda * lambda), f,
                      fr.reaction_ratio, reaction, far_tension);
        assert_close(c.virtual_kink / lambda, k, 0.0, FIELD_LENGTH_TOLERANCE);
        assert_close(c.extra_length / lambda, e, 0.0, FIELD_LENGTH_TOLERANCE);
        assert_close(c.fillet_area / (lambda * lambda), f, 0.0, FIELD_AREA_TOLERANCE);
        assert_close(fr.reaction_ratio, reaction, FIELD_FORCE_TOLERANCE, 0.0);
        /* The free boundary: the moment-free front sits where Kellaris' tension pulls. */
        assert_close(far_tension, 1.0, 0.0, FIELD_KELLARIS);
        assert_true(fr.reaction_ratio > 0.0); /* the flat pushes: a contact, no adhesion needed */
        ++rows;
    }
    fclose(fp);
    assert_true(rows >= 4);
}

/* The curve's table against direct solves between its nodes, and the field's stroke between the
 * two bounds (BOPP, the paper's optimum; and films ten times softer). */
#define FIELD_TABLE_TOLERANCE 1e-6 /* of the corner's lengths, relative to lambda */
static void test_field_stroke(void **state)
{
    (void)state;
    hasel_fibre f = hasel_fibre_default();
    hasel_pouch p;
    hasel_error err = {0};
    assert_int_equal(hasel_pouch_init(&p, &f, &err), HASEL_OK);
    const hasel_pocket_film *films = bopp_and_softer;
    for (int m = 0; m < 2; ++m) {
        hasel_pocket_front_table *t = NULL;
        assert_int_equal(hasel_pocket_front_table_alloc(&p, &films[m], &t, &err), HASEL_OK);
        hasel_pocket_film tabulated = films[m];
        tabulated.front = t;
        for (double a = f.alpha0 + 0.013; a < HASEL_PI_2; a += 0.117) {
            hasel_pocket_state direct, table;
            assert_int_equal(hasel_pocket_eval(&p, &films[m], HASEL_POCKET_FIELD, a, NULL, 0, &direct, &err), HASEL_OK);
            assert_int_equal(hasel_pocket_eval(&p, &tabulated, HASEL_POCKET_FIELD, a, NULL, 0, &table, &err), HASEL_OK);
            assert_close(table.zipped_length, direct.zipped_length, 0.0, FIELD_TABLE_TOLERANCE * direct.boundary_layer);
            assert_close(table.length, direct.length, 0.0, FIELD_TABLE_TOLERANCE * direct.boundary_layer);
            assert_close(table.pocket_area, direct.pocket_area, 0.0,
                         FIELD_TABLE_TOLERANCE * direct.boundary_layer * direct.boundary_layer);
        }
        hasel_pocket_stroke c, s, x;
        assert_int_equal(hasel_pocket_stroke_eval(&p, &tabulated, HASEL_POCKET_CLAMPED, NULL, 0, &c, &err), HASEL_OK);
        assert_int_equal(hasel_pocket_stroke_eval(&p, &tabulated, HASEL_POCKET_SEALS, NULL, 0, &s, &err), HASEL_OK);
        assert_int_equal(hasel_pocket_stroke_eval(&p, &tabulated, HASEL_POCKET_FIELD, NULL, 0, &x, &err), HASEL_OK);
        print_message("E %.3g Pa: stroke end clamped %.4f %%, field %.4f %%, seals %.4f %%\n", films[m].youngs_modulus,
                      100 * c.end.strain, 100 * x.end.strain, 100 * s.end.strain);
        assert_true(c.end.strain < x.end.strain && x.end.strain < s.end.strain);
        hasel_pocket_front_table_free(t);
    }
}

static double drain_rate(double h, double K, double g, double mu, double L)
{
    return -K / ((g + h) * (g + h)) * h * h * h / (4.0 * mu * L * L);
}

static void test_drainage_against_ode(void **state)
{
    (void)state;
    hasel_fibre f = hasel_fibre_default();
    hasel_pouch p;
    hasel_error err = {0};
    assert_int_equal(hasel_pouch_init(&p, &f, &err), HASEL_OK);
    const double mu = 0.06, L = 7.26e-3;
    const double g = 2.0 * f.thickness * f.eps_liquid / f.eps_film;
    const double K = HASEL_EPS0 * f.eps_liquid * f.voltage * f.voltage / 2.0; /* q(h) = K / (g + h)^2 */
    /* Classical RK4 in time, steps of 2 us (the rate is fastest at the start, where h = g). */
    double h = g, t = 0.0;
    const double dt = 2e-6, checks[] = {0.0, 1e-3, 40e-3, 1.0};
    size_t next = 0;
    while (next < sizeof checks / sizeof checks[0]) {
        if (t >= checks[next] - 0.5 * dt) {
            hasel_pocket_drainage d;
            assert_int_equal(hasel_pocket_drainage_eval(&p, mu, L, checks[next], &d, &err), HASEL_OK);
            print_message("t %g s: film %.6g um (RK4 %.6g um), trapped %.3g %% of the liquid, zipped C x %.4f\n",
                          checks[next], d.film * 1e6, h * 1e6, 100 * d.trapped_fraction, d.capacitance_factor);
            assert_close(d.film, h, 1e-6, 0.0);
            assert_close(d.capacitance_factor, 1.0 / (1.0 + d.film * f.eps_film / (2.0 * f.thickness * f.eps_liquid)), 1e-14, 0.0);
            ++next;
            continue;
        }
        const double k1 = drain_rate(h, K, g, mu, L), k2 = drain_rate(h + 0.5 * dt * k1, K, g, mu, L);
        const double k3 = drain_rate(h + 0.5 * dt * k2, K, g, mu, L), k4 = drain_rate(h + dt * k3, K, g, mu, L);
        h += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        t += dt;
    }
    hasel_pocket_drainage d;
    assert_int_equal(hasel_pocket_drainage_eval(&p, 0.0, L, 1.0, &d, &err), HASEL_EINVAL);
}

HASEL_TEST_MAIN(cmocka_unit_test(test_drainage_against_ode), cmocka_unit_test(test_corner_against_freefem), cmocka_unit_test(test_cross_section_against_finite_differences),
                cmocka_unit_test(test_no_load_against_finite_differences),
                cmocka_unit_test(test_limits), cmocka_unit_test(test_field_corner_limits),
                cmocka_unit_test(test_field_corner_against_freefem), cmocka_unit_test(test_field_stroke))
