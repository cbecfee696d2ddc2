/* The lens_modes effect (src/effects/lens_modes.c, docs/dynamics.md section 13) through the
 * stepper: each mode, ringing while the zipping is held at its stop, against the damped
 * oscillator's closed form; the coupled small-signal frequencies of zipping and modes against the
 * generalised eigenproblem of the Lagrangian's own mass matrix (the kinetic energy with its cross
 * terms, not the stepper's reduced form); the energy books with the modes' store and loss; what it
 * refuses. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_sort_double.h>
#include <gsl/gsl_sort_vector.h>

#include "effects/effect.h"
#include "fibre/force.h"
#include "analysis/freqresp.h"
#include "scene/scene.h"
#include "solve/model.h"
#include "solve/transient.h"

#define PI 3.14159265358979323846
#define NZ (2 * HASEL_LENS_MODES_MAX)

/* The paper's optimum with the lens modes on, inertia only (no other dissipation). */
static void set(hasel_scene *s, const char *section, const char *name, double value)
{
    assert_int_equal(hasel_effect_set(s, section, name, value, NULL), HASEL_OK);
}

static void scene_of(hasel_scene *s, double load_force, double load_mass)
{
    hasel_scene_defaults(s);
    set(s, "effects", "inertia", 1);
    set(s, "effects", "viscous", 0);
    set(s, "effects", "rayleigh", 0);
    set(s, "effects", "lens_modes", 1);
    set(s, "load", "force", load_force);
    set(s, "load", "mass", load_mass);
    s->ramp = 5e-3;
    s->hold = 60e-3;
    s->fall = 5e-3;
    s->t_end = 70e-3;
    s->rtol = 1e-10;
    s->atol = 1e-12;
}

static const hasel_lens_modes_params *params_of(const hasel_model *m)
{
    const hasel_lens_modes_params *p = hasel_model_effect_params(m, &hasel_effect_lens_modes);
    assert_non_null(p);
    assert_true(p->n >= 2);
    return p;
}

/* No load: the zipping runs to its end stop and is held there (v = 0), where each mode, excited by
 * the ramp and the impact, rings on its own: q_i = A exp(-zeta w t) cos(w sqrt(1 - zeta^2) t + phi).
 * Its zero crossings give the damped period, the ratio of its extremes a period apart the decay. */
static void test_free_ring(void **state)
{
    (void)state;
    hasel_scene s;
    scene_of(&s, 0.0, 1e-3);
    /* A shorter electrode: its end, not the circle, is the stop, and the fibre still pulls there. */
    s.design.fibre.electrode_length = 0.3 * s.design.fibre.pouch_length;
    s.hold = 100e-3;
    s.t_end = 110e-3;
    hasel_model m;
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(&m, &s, &err), HASEL_OK);
    const hasel_lens_modes_params *p = params_of(&m);
    assert_close(p->alpha, m.pouch.alpha_end, 1e-12, 0.0);
    hasel_transient_result *r = hasel_transient_alloc();
    const hasel_transient_options o = {s.rtol, s.atol, 0.0, s.t_end, 2, 0.0};
    hasel_transient_stepper *st = NULL;
    int rc = hasel_transient_begin(&m, &o, r, &st, &err);
    /* Sample the hold from 20 ms on (the ramp's transient past), 400 samples per period of the
     * highest mode kept, over 80 ms (the hold lasts 100 ms). */
    const double t0 = 20e-3, t1 = 100e-3, dt = 2.0 * PI / p->omega[p->n - 1] / 400.0;
    const size_t ns = (size_t)((t1 - t0) / dt) + 1;
    double *t = calloc(ns, sizeof *t), *q = calloc(ns * HASEL_LENS_MODES_MAX, sizeof *q);
    assert_non_null(t);
    assert_non_null(q);
    if (rc == HASEL_OK) rc = hasel_transient_advance(st, t0, 0);
    for (size_t k = 0; rc == HASEL_OK && k < ns; ++k) {
        t[k] = t0 + dt * (double)k;
        double z[NZ];
        rc = hasel_transient_advance(st, t[k], 0);
        if (rc == HASEL_OK) rc = hasel_transient_effect_states(st, &hasel_effect_lens_modes, z, NZ);
        double alpha = 0.0, rate = 0.0;
        if (rc == HASEL_OK) rc = hasel_transient_state(st, &alpha, &rate);
        if (rc == HASEL_OK) assert_true(rate == 0.0); /* held at the stop all along */
        for (size_t i = 0; i < HASEL_LENS_MODES_MAX; ++i) q[k * HASEL_LENS_MODES_MAX + i] = z[i];
    }
    if (rc == HASEL_OK) rc = hasel_transient_end(st);
    if (rc != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(rc, HASEL_OK);
    for (size_t i = 0; i < p->n; ++i) {
        /* Upward zero crossings, interpolated; and the maxima (parabola through three samples). */
        double up[64], peak_t[64], peak[64];
        size_t nu = 0, np = 0;
        for (size_t k = 1; k + 1 < ns; ++k) {
            const double a = q[(k - 1) * HASEL_LENS_MODES_MAX + i], b = q[k * HASEL_LENS_MODES_MAX + i],
                         c = q[(k + 1) * HASEL_LENS_MODES_MAX + i];
            if (a < 0.0 && b >= 0.0 && nu < 64) up[nu++] = t[k - 1] + dt * a / (a - b);
            if (b > a && b >= c && np < 64) {
                const double d = 0.5 * (a - c) / (a - 2.0 * b + c);
                peak_t[np] = t[k] + d * dt;
                peak[np++] = b - 0.25 * (a - c) * d;
            }
        }
        if (nu < 4 || np < 4) print_error("mode %zu: %zu crossings, %zu peaks, q %g .. %g\n", i, nu, np, q[i], q[(ns - 1) * HASEL_LENS_MODES_MAX + i]);
        assert_true(nu >= 4 && np >= 4);
        const double wd = 2.0 * PI * (double)(nu - 1) / (up[nu - 1] - up[0]);
        const double zeta = p->zeta[i], expect_wd = p->omega[i] * sqrt(1.0 - zeta * zeta);
        /* Between extremes (n - 1) damped periods apart the amplitude falls by exp(-zeta w T). */
        const double decay = log(peak[0] / peak[np - 1]) / (peak_t[np - 1] - peak_t[0]);
        print_message("  mode %zu: %.6g Hz (closed form %.6g Hz), decay %.6g 1/s (zeta w = %.6g), amplitude %.3g m\n",
                      i, wd / (2.0 * PI), expect_wd / (2.0 * PI), decay, zeta * p->omega[i], peak[0]);
        assert_close(wd, expect_wd, 1e-5, 0.0);
        assert_close(decay, zeta * p->omega[i], 1e-3, 0.0);
        assert_true(peak[0] > 1e-9); /* it rings: the zipping drives it */
    }
    free(t);
    free(q);
    hasel_transient_stepper_free(st);
    hasel_transient_free(r);
}

/* Small oscillations about the hold (2 N: mid-stroke), no damping (an inviscid liquid): the
 * stepper's equations linearised by central differences (hasel_transient_rhs), their eigenvalues
 * +-i w, against the generalised eigenproblem K phi = w^2 M phi in the coordinates (x, q_i) of the
 * Lagrangian itself: M = [[M_x, b_i], [b_i, m_i]] with b_i = beta_i m_i, K = diag(K_z, k_i), K_z the
 * zipping's stiffness -d(net force)/dx by a central difference of the fibre's static force. */
static void test_coupled_frequencies(void **state)
{
    (void)state;
    hasel_scene s;
    scene_of(&s, 2.0, 5e-3);
    s.design.liquid.viscosity = 0.0;
    hasel_model m;
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(&m, &s, &err), HASEL_OK);
    const hasel_lens_modes_params *p = params_of(&m);
    const size_t nm = p->n, n = hasel_transient_nstates(&m);
    assert_int_equal(n, 2 + NZ); /* alpha, v, the modes' states */
    for (size_t i = 0; i < nm; ++i) assert_true(p->damping[i] == 0.0);
    double y0[2 + NZ] = {p->alpha}, J[(2 + NZ) * (2 + NZ)];
    const double V = s.design.fibre.voltage;
    for (size_t j = 0; j < n; ++j) {
        double yp[2 + NZ], ym[2 + NZ], fp[2 + NZ], fm[2 + NZ], x, i;
        memcpy(yp, y0, sizeof yp);
        memcpy(ym, y0, sizeof ym);
        const double h = j == 0 ? 1e-7 : 1e-6;
        yp[j] += h;
        ym[j] -= h;
        /* at a time in the hold, where the source is at V */
        assert_int_equal(hasel_transient_rhs(&m, 0.5 * (s.ramp + s.hold), yp, fp, &x, &i, &err), HASEL_OK);
        assert_int_equal(hasel_transient_rhs(&m, 0.5 * (s.ramp + s.hold), ym, fm, &x, &i, &err), HASEL_OK);
        for (size_t r = 0; r < n; ++r) J[r * n + j] = (fp[r] - fm[r]) / (2.0 * h);
    }
    /* The unused modes' states are inert: their eigenvalues are 0; keep the oscillating ones. */
    gsl_matrix_view A = gsl_matrix_view_array(J, n, n);
    gsl_vector_complex *ev = gsl_vector_complex_alloc(n);
    gsl_eigen_nonsymm_workspace *ws = gsl_eigen_nonsymm_alloc(n);
    assert_int_equal(gsl_eigen_nonsymm(&A.matrix, ev, ws), 0);
    double w_step[2 + NZ];
    size_t nw = 0;
    for (size_t k = 0; k < n; ++k) {
        const double im = GSL_IMAG(gsl_vector_complex_get(ev, k)), re = GSL_REAL(gsl_vector_complex_get(ev, k));
        if (im > 1.0) {
            w_step[nw++] = im;
            assert_true(fabs(re) < 1e-4 * im); /* undamped */
        }
    }
    gsl_eigen_nonsymm_free(ws);
    gsl_vector_complex_free(ev);
    gsl_sort(w_step, 1, nw);
    assert_int_equal(nw, nm + 1);

    /* The Lagrangian's side. */
    const hasel_pouch *pouch = &m.pouch;
    hasel_kinematics k;
    hasel_geometry_eval(pouch, p->alpha, &k);
    const double Mx = hasel_effect_value(&s, "load", "mass") + s.count * hasel_effect_fibre_mass(pouch, s.design.liquid.density,
                                                                      s.design.film.density, p->alpha, NULL);
    const double ha = 1e-6;
    double fp = 0.0, fm = 0.0;
    assert_int_equal(hasel_force_energy(pouch, s.capacitance, s.precision, p->alpha + ha, V, &fp, NULL, &err), HASEL_OK);
    assert_int_equal(hasel_force_energy(pouch, s.capacitance, s.precision, p->alpha - ha, V, &fm, NULL, &err), HASEL_OK);
    const double Kz = -s.count * (fp - fm) / (2.0 * ha) / k.dcontraction; /* the load is constant */
    const size_t nl = nm + 1;
    gsl_matrix *Mm = gsl_matrix_calloc(nl, nl), *Km = gsl_matrix_calloc(nl, nl), *vec = gsl_matrix_alloc(nl, nl);
    gsl_vector *w2 = gsl_vector_alloc(nl);
    gsl_matrix_set(Mm, 0, 0, Mx);
    gsl_matrix_set(Km, 0, 0, Kz);
    for (size_t i = 0; i < nm; ++i) {
        gsl_matrix_set(Mm, 0, i + 1, p->beta[i] * p->mass[i]);
        gsl_matrix_set(Mm, i + 1, 0, p->beta[i] * p->mass[i]);
        gsl_matrix_set(Mm, i + 1, i + 1, p->mass[i]);
        gsl_matrix_set(Km, i + 1, i + 1, p->stiffness[i]);
    }
    gsl_eigen_gensymmv_workspace *gw = gsl_eigen_gensymmv_alloc(nl);
    assert_int_equal(gsl_eigen_gensymmv(Km, Mm, w2, vec, gw), 0);
    gsl_eigen_gensymmv_free(gw);
    gsl_sort_vector(w2);
    for (size_t i = 0; i < nl; ++i) {
        const double w = sqrt(gsl_vector_get(w2, i));
        const double lumped = i == 0 ? sqrt(Kz / Mx) : p->omega[i - 1];
        print_message("  coupled %zu: stepper %.7g Hz, Lagrangian %.7g Hz (uncoupled %.5g Hz)\n", i,
                      w_step[i] / (2.0 * PI), w / (2.0 * PI), lumped / (2.0 * PI));
        assert_close(w_step[i], w, 2e-5, 0.0);
    }
    /* The coupling matters here: the zipping's frequency moves by more than 1 % from sqrt(K_z / M_x). */
    assert_true(fabs(sqrt(gsl_vector_get(w2, 0)) / sqrt(Kz / Mx) - 1.0) > 1e-2);
    gsl_matrix_free(Mm);
    gsl_matrix_free(Km);
    gsl_matrix_free(vec);
    gsl_vector_free(w2);
}

/* The books with the modes: supply = field + load + kinetic (the modes' store is in it) + losses
 * (the modes' c (qdot)^2 among them), at the ring-down example's scene. The modes' loss must be
 * far above the balance's error, so that a loss left out (state_loss) would show. */
static void test_books(void **state)
{
    (void)state;
    hasel_scene s;
    scene_of(&s, 2.0, 5e-3);
    set(&s, "effects", "rayleigh", 1);
    s.rtol = 1e-9;
    hasel_model m;
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(&m, &s, &err), HASEL_OK);
    hasel_transient_result *r = hasel_transient_alloc();
    const hasel_transient_options o = {s.rtol, s.atol, 0.0, s.t_end, 201, 0.0};
    const int rc = hasel_transient_run(&m, &o, r, &err);
    if (rc != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(rc, HASEL_OK);
    const hasel_energy_books *b = &r->books;
    double loss = -1.0, store = -1.0;
    for (size_t i = 0; i < b->nlosses; ++i)
        if (strcmp(b->loss_name[i], "lens_modes") == 0) loss = b->loss[i];
    for (size_t i = 0; i < b->nstores; ++i)
        if (strcmp(b->store_name[i], "lens_modes") == 0) store = b->store[i];
    const double scale = fabs(b->supply) + b->returned;
    print_message("  supply %.6g J, lens modes: loss %.4g J, store %.4g J; balance %.3g\n", b->supply, loss, store,
                  b->balance_error_rel);
    assert_true(loss > 0.0);
    assert_true(b->balance_error_rel < 1e-7);
    assert_true(loss / scale > 1e3 * b->balance_error_rel);
    hasel_transient_free(r);
}

static void test_refusals(void **state)
{
    (void)state;
    hasel_scene s;
    hasel_model m;
    hasel_error err = {0};
    scene_of(&s, 2.0, 5e-3);
    set(&s, "effects", "film_compliance", 1);
    set(&s, "effects", "viscous", 1);
    assert_int_not_equal(hasel_model_assemble(&m, &s, &err), HASEL_OK);
    assert_non_null(strstr(err.message, "lens_modes needs inertia on and film_compliance off"));
    /* Frozen at the hold, the modes may not take the whole moving mass elsewhere on the stroke. */
    scene_of(&s, 2.0, 0.0);
    hasel_error_clear(&err);
    assert_int_not_equal(hasel_model_assemble(&m, &s, &err), HASEL_OK);
    assert_non_null(strstr(err.message, "cannot be frozen"));
    /* A load above the blocked force (12.5 N at 7.6 kV, docs/model.md): no hold to freeze at, and
     * the message says so rather than asking for mass. */
    scene_of(&s, 20.0, 5e-3);
    hasel_error_clear(&err);
    assert_int_not_equal(hasel_model_assemble(&m, &s, &err), HASEL_OK);
    assert_non_null(strstr(err.message, "the fibre does not leave its rest angle"));
    /* The frequency response's linearisation holds the zipping's states only: the analysis refuses
     * any effect with states of its own, by its count, naming it. */
    scene_of(&s, 2.0, 5e-3);
    s.analysis = HASEL_ANALYSIS_FREQUENCY_RESPONSE;
    hasel_error_clear(&err);
    hasel_freqresp_result *fr = malloc(sizeof *fr);
    assert_non_null(fr);
    assert_int_equal(hasel_freqresp_run(&s, fr, NULL, NULL, &err), HASEL_EINVAL);
    char want[96];
    snprintf(want, sizeof want, "[effects] lens_modes adds %zu states", hasel_effect_lens_modes.nstates);
    assert_non_null(strstr(err.message, want));
    free(fr);
}

HASEL_TEST_MAIN(cmocka_unit_test(test_free_ring), cmocka_unit_test(test_coupled_frequencies),
                cmocka_unit_test(test_books), cmocka_unit_test(test_refusals))
