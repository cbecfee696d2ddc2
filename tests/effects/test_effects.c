/* The effects one by one (src/effects/): each effect's terms against a closed form worked out here
 * from the physics it models (docs/dynamics.md), not from its own code, and the registry's key
 * tables as the scene loader sees them. */
#include "testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "effects/effect.h"
#include "fibre/breakdown.h"
#include "scene/scene.h"
#include "solve/model.h"
#include "solve/transient.h"

/* The paper's optimum (hasel_scene_defaults) with the effect's parameters set up from s. */
typedef struct {
    hasel_scene s;
    hasel_pouch p;
    hasel_effect_params params;
} fixture;

static void setup_fixture(fixture *f)
{
    hasel_scene_defaults(&f->s);
    hasel_error err = {0};
    assert_int_equal(hasel_pouch_init(&f->p, &f->s.design.fibre, &err), HASEL_OK);
}

static hasel_effect_terms terms_of(fixture *f, const hasel_effect_type *t, const hasel_effect_state *st)
{
    hasel_error err = {0};
    memset(&f->params, 0, sizeof f->params);
    assert_true(t->params_size <= sizeof f->params);
    const int rc = t->setup(&f->params, &f->s, &f->p, &err);
    if (rc != HASEL_OK) print_error("%s setup: %s\n", t->name, err.message);
    assert_int_equal(rc, HASEL_OK);
    hasel_effect_terms out = {0};
    t->terms(&f->params, st, &out);
    return out;
}

static hasel_effect_state state_at(fixture *f, double alpha, hasel_kinematics *k, double x)
{
    hasel_geometry_eval(&f->p, alpha, k);
    return (hasel_effect_state){&f->p, f->s.count, k, x, 0.0, 0.0, 0.0, 0.0, NULL};
}

/* The lubrication wedge's dissipation per unit load speed^2 by quadrature of 12 mu U^2 / h with
 * h = 2 s sin(alpha) over s from t / sin(alpha) to lp/2 (Simpson in ln s, 2000 panels), plus the
 * lens's bulk shear mu w lp / H, H = Rc (1 - cos alpha): docs/dynamics.md section 2. */
static double viscous_by_quadrature(const hasel_pouch *p, double mu, const hasel_kinematics *k)
{
    const hasel_fibre *fb = &p->fibre;
    const double a = k->alpha, Rc = k->free_length / (2.0 * a), H = Rc * (1.0 - cos(a));
    const double bulk = mu * fb->width * k->free_length / H;
    const double s0 = fb->thickness / sin(a), s1 = 0.5 * k->free_length;
    const double U = k->dzipped / k->dcontraction; /* front speed per load speed */
    const int n = 2000;
    const double l0 = log(s0), dl = (log(s1) - l0) / n;
    double sum = 0.0;
    for (int i = 0; i <= n; ++i) {
        const double s = exp(l0 + i * dl);
        const double f = 12.0 * mu * U * U / (2.0 * s * sin(a)) * s; /* per d(ln s) */
        sum += f * (i == 0 || i == n ? 1.0 : (i % 2 ? 4.0 : 2.0));
    }
    return bulk + fb->width * sum * dl / 3.0;
}

static void test_viscous(void **state)
{
    (void)state;
    fixture f;
    setup_fixture(&f);
    f.s.count = 3;
    const double alphas[] = {0.45, 0.7, 1.0};
    for (size_t i = 0; i < 3; ++i) {
        hasel_kinematics k;
        const hasel_effect_state st = state_at(&f, alphas[i], &k, 0.0);
        const hasel_effect_terms t = terms_of(&f, &hasel_effect_viscous, &st);
        const double expect = 3.0 * viscous_by_quadrature(&f.p, f.s.design.liquid.viscosity, &k);
        print_message("  viscous at alpha %.2f: %.6e N s/m (quadrature %.6e)\n", alphas[i], t.pouch_damping, expect);
        assert_close(t.pouch_damping, expect, 1e-8, 0.0);
        assert_true(t.damping == 0.0 && t.mass == 0.0 && t.conductance == 0.0 && t.force == 0.0);
    }
    /* No viscosity: refused at setup. */
    f.s.design.liquid.viscosity = 0.0;
    hasel_error err = {0};
    assert_int_equal(hasel_effect_viscous.setup(&f.params, &f.s, &f.p, &err), HASEL_EINVAL);
    assert_non_null(strstr(err.message, "has no viscosity"));
}

/* Inertia: M / (rho w A) at rest of the optimum against FreeFEM's potential flow, 36.6176
 * (docs/dynamics.md section 2, to the 1e-4 the validation asserts), the free films' rho_f 2 t w lp / 3
 * and the load mass, each alone. */
static void test_inertia(void **state)
{
    (void)state;
    fixture f;
    setup_fixture(&f);
    hasel_kinematics k;
    const hasel_effect_state st = state_at(&f, f.p.fibre.alpha0, &k, 0.0);
    assert_close(f.p.fibre.alpha0, 0.4, 1e-12, 0.0);

    f.s.design.film.density = 0.0;
    hasel_effect_set(&f.s, "load", "mass", 0.0, NULL);
    hasel_effect_terms t = terms_of(&f, &hasel_effect_inertia, &st);
    const double rho = f.s.design.liquid.density, w = f.p.fibre.width;
    assert_close(t.mass / (rho * w * f.p.area), 36.6176, 1e-4, 0.0);

    f.s.design.liquid.density = 0.0;
    f.s.design.film.density = 910.0;
    f.s.count = 2;
    t = terms_of(&f, &hasel_effect_inertia, &st);
    assert_close(t.mass, 2 * 910.0 * 2.0 * f.p.fibre.thickness * w * k.free_length / 3.0, 1e-12, 0.0);

    f.s.design.film.density = 0.0;
    hasel_effect_set(&f.s, "load", "mass", 0.25, NULL);
    /* A fibre of no density with a load mass: the load alone. */
    t = terms_of(&f, &hasel_effect_inertia, &st);
    assert_close(t.mass, 0.25, 1e-15, 0.0);
    assert_true(t.dmass == 0.0);
}

/* Inertia's mass table against the Trefftz solve it tabulates (hasel_effect_fibre_mass, itself
 * checked against FreeFEM above), across the stroke of four fills: the mass to 1e-9, its slope
 * against the solve's central difference to 1e-6 of the largest slope; off the stroke (a pouch the
 * table was not made for) the solve itself. */
static void test_inertia_table(void **state)
{
    (void)state;
    const double fills[] = {0.2415, 0.4, 0.7, 1.1};
    for (size_t c = 0; c < 4; ++c) {
        fixture f;
        setup_fixture(&f);
        f.s.design.fibre.alpha0 = fills[c];
        hasel_error err = {0};
        assert_int_equal(hasel_pouch_init(&f.p, &f.s.design.fibre, &err), HASEL_OK);
        const double rho = f.s.design.liquid.density, rf = f.s.design.film.density;
        double worst_m = 0.0, worst_d = 0.0, dmax = 0.0;
        for (int i = 0; i <= 100; ++i) {
            const double a = f.p.fibre.alpha0 + (f.p.alpha_end - f.p.fibre.alpha0) * i / 100.0;
            hasel_kinematics k;
            const hasel_effect_state st = state_at(&f, a, &k, 0.0);
            const hasel_effect_terms tm = terms_of(&f, &hasel_effect_inertia, &st);
            double d_solve = 0.0;
            const double m_solve = hasel_effect_fibre_mass(&f.p, rho, rf, a, &d_solve);
            worst_m = fmax(worst_m, fabs(tm.mass - m_solve) / m_solve);
            worst_d = fmax(worst_d, fabs(tm.dmass - d_solve));
            dmax = fmax(dmax, fabs(d_solve));
        }
        print_message("  inertia table, alpha0 %.4f: mass %.2e, slope %.2e of its largest\n", fills[c], worst_m,
                      worst_d / dmax);
        assert_true(worst_m < 1e-9);
        assert_true(worst_d < 1e-6 * dmax);
    }
    /* A pouch other than the table's: computed directly, equal to the solve. */
    fixture f;
    setup_fixture(&f);
    hasel_kinematics k;
    hasel_effect_state st = state_at(&f, 0.9, &k, 0.0);
    hasel_pouch other = f.p;
    other.fibre.width *= 2.0;
    st.pouch = &other;
    const hasel_effect_terms tm = terms_of(&f, &hasel_effect_inertia, &st);
    assert_close(tm.mass, hasel_effect_fibre_mass(&other, f.s.design.liquid.density, f.s.design.film.density, 0.9, NULL),
                 1e-15, 0.0);
}

/* Rayleigh: a M + b K with the M and K it is handed. */
static void test_rayleigh(void **state)
{
    (void)state;
    fixture f;
    setup_fixture(&f);
    hasel_effect_set(&f.s, "effects", "rayleigh_mass", 7.0, NULL);
    hasel_effect_set(&f.s, "effects", "rayleigh_stiffness", 3e-6, NULL);
    hasel_kinematics k;
    hasel_effect_state st = state_at(&f, 0.6, &k, 0.0);
    st.mass = 0.02;
    st.stiffness = 1500.0;
    const hasel_effect_terms t = terms_of(&f, &hasel_effect_rayleigh, &st);
    assert_close(t.damping, 7.0 * 0.02 + 3e-6 * 1500.0, 1e-15, 0.0);
}

/* Rayleigh's M and K are the effects' before it: in a model with inertia, a load spring and elastic
 * films, every effect with a mass or a stiffness comes first in the list. */
static void test_rayleigh_order(void **state)
{
    (void)state;
    fixture f;
    setup_fixture(&f);
    hasel_effect_set(&f.s, "effects", "rayleigh", 1, NULL);
    hasel_effect_set(&f.s, "effects", "film_compliance", 1, NULL);
    hasel_effect_set(&f.s, "load", "stiffness", 1500.0, NULL);
    hasel_effect_set(&f.s, "load", "mass", 0.01, NULL);
    hasel_model m;
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(&m, &f.s, &err), HASEL_OK);
    size_t at = m.neffects;
    for (size_t i = 0; i < m.neffects; ++i)
        if (m.effect[i] == &hasel_effect_rayleigh) at = i;
    assert_true(at < m.neffects);
    for (size_t i = at + 1; i < m.neffects; ++i) {
        hasel_kinematics k;
        const hasel_effect_state st = state_at(&f, 0.6, &k, 0.0);
        hasel_effect_terms t = {0};
        m.effect[i]->terms(hasel_model_params(&m, i), &st, &t);
        assert_true(t.mass == 0.0 && t.stiffness == 0.0);
    }
}

/* Leakage: G = N / R, its loss G V^2. */
static void test_leakage(void **state)
{
    (void)state;
    fixture f;
    setup_fixture(&f);
    f.s.count = 4;
    hasel_effect_set(&f.s, "effects", "leakage_resistance", 2e9, NULL);
    hasel_kinematics k;
    const hasel_effect_state st = state_at(&f, 0.6, &k, 0.0);
    const hasel_effect_terms t = terms_of(&f, &hasel_effect_leakage, &st);
    assert_close(t.conductance, 2e-9, 1e-15, 0.0);
    assert_close(t.conductance * 7600.0 * 7600.0, 4 * 7600.0 * 7600.0 / 2e9, 1e-14, 0.0);
    assert_string_equal(hasel_effect_leakage.circuit, "rleak");
}

/* The load: U = P x + 1/2 K x^2, the force its -dU/dx, the stiffness its d^2U/dx^2. The closed form
 * first, then the consistency by central differences. */
static void test_load(void **state)
{
    (void)state;
    fixture f;
    setup_fixture(&f);
    hasel_effect_set(&f.s, "load", "force", 1.5, NULL);
    hasel_effect_set(&f.s, "load", "stiffness", 2000.0, NULL);
    hasel_kinematics k;
    const double xs[] = {-1e-3, 0.0, 2e-3, 4.4e-3};
    for (size_t i = 0; i < 4; ++i) {
        const double x = xs[i], h = 1e-6;
        hasel_effect_state st = state_at(&f, 0.6, &k, x);
        const hasel_effect_terms t = terms_of(&f, &hasel_effect_load, &st);
        assert_close(t.potential, 1.5 * x + 0.5 * 2000.0 * x * x, 1e-14, 1e-18);
        assert_close(t.force, -1.5 - 2000.0 * x, 1e-14, 0.0);
        assert_close(t.stiffness, 2000.0, 0.0, 0.0);
        st.x = x + h;
        const double up = terms_of(&f, &hasel_effect_load, &st).potential;
        st.x = x - h;
        const double down = terms_of(&f, &hasel_effect_load, &st).potential;
        assert_close(-(up - down) / (2 * h), t.force, 1e-7, 1e-9);
        assert_true(t.pouch_force == 0.0 && t.damping == 0.0);
    }
    assert_int_equal(hasel_effect_load.store_kind, HASEL_STORE_MECHANICAL);
}

/* Film compliance: k = N E 2 t w / Lp by hand (BOPP's E = 2.5 GPa, the default fibre's t, w, Lp),
 * tension k (x(alpha) - x) when taut, nothing when slack. */
static void test_film_compliance(void **state)
{
    (void)state;
    fixture f;
    setup_fixture(&f);
    f.s.count = 2;
    const hasel_fibre *fb = &f.p.fibre;
    const double k_hand = 2 * 2.5e9 * (2.0 * fb->thickness * fb->width) / fb->pouch_length;
    assert_close(f.s.design.film.youngs_modulus, 2.5e9, 0.0, 0.0);
    assert_close(hasel_effect_film_stiffness(&f.p, 2.5e9) * 2, k_hand, 1e-15, 0.0);

    hasel_kinematics k;
    hasel_geometry_eval(&f.p, 0.7, &k);
    const double stretch = 1e-6;
    hasel_effect_state st = state_at(&f, 0.7, &k, k.contraction - stretch);
    hasel_effect_terms t = terms_of(&f, &hasel_effect_film_compliance, &st);
    const hasel_film_params *p = (const hasel_film_params *)(const void *)&f.params;
    assert_close(p->stiffness, k_hand, 1e-15, 0.0);
    assert_close(t.force, k_hand * stretch, 1e-9, 0.0);
    assert_close(t.pouch_force, -k_hand * stretch, 1e-9, 0.0);
    assert_close(t.potential, 0.5 * k_hand * stretch * stretch, 1e-8, 0.0);
    assert_close(t.stiffness, k_hand, 0.0, 0.0);
    st.x = k.contraction + stretch; /* slack */
    t = terms_of(&f, &hasel_effect_film_compliance, &st);
    assert_true(t.force == 0.0 && t.pouch_force == 0.0 && t.potential == 0.0 && t.stiffness == 0.0);
    assert_true(hasel_effect_film_compliance.flags & HASEL_EFFECT_SPLITS_LOAD);

    /* A load beyond the films' tensile strength, N sigma 2 t w, is refused. */
    hasel_effect_set(&f.s, "load", "force", 1.01 * 2 * f.s.design.film.tensile_strength * 2.0 * fb->thickness * fb->width, NULL);
    hasel_error err = {0};
    assert_int_equal(hasel_effect_film_compliance.setup(&f.params, &f.s, &f.p, &err), HASEL_ERANGE);
    assert_non_null(strstr(err.message, "exceeds what the films can carry"));
}

/* The dashpot: its coefficient as given. */
static void test_load_damper(void **state)
{
    (void)state;
    fixture f;
    setup_fixture(&f);
    hasel_effect_set(&f.s, "load", "damping", 3.25, NULL);
    hasel_kinematics k;
    const hasel_effect_state st = state_at(&f, 0.6, &k, 0.0);
    assert_close(terms_of(&f, &hasel_effect_load_damper, &st).damping, 3.25, 0.0, 0.0);
}

/* Breakdown: the film's margin E_bd / (V / 2 t), lowest over the voltages it was shown, and when. */
static void test_breakdown_monitor(void **state)
{
    (void)state;
    fixture f;
    setup_fixture(&f);
    hasel_kinematics k;
    hasel_effect_state st = state_at(&f, 0.6, &k, 0.0);
    hasel_transient_result r;
    memset(&r, 0, sizeof r);
    const double volts[] = {4000.0, 7600.0, 5000.0}, times[] = {1.0, 2.0, 3.0};
    for (size_t i = 0; i < 3; ++i) {
        st.voltage = volts[i];
        hasel_effect_breakdown.monitor(NULL, &st, times[i], &r);
    }
    const double Ebd = f.p.fibre.film_breakdown_field;
    assert_true(Ebd > 0.0);
    assert_close(r.min_film_margin, Ebd * 2.0 * f.p.fibre.thickness / 7600.0, 1e-14, 0.0);
    assert_close(r.min_margin_time, 2.0, 0.0, 0.0);
    /* It adds nothing to the dynamics. */
    const hasel_effect_terms t = terms_of(&f, &hasel_effect_breakdown, &st);
    assert_true(t.mass == 0.0 && t.damping == 0.0 && t.conductance == 0.0 && t.force == 0.0);
}

/* The contact law: perfectly inelastic, 1/2 m v^2 lost, at rest after. */
static void test_contact(void **state)
{
    (void)state;
    double v = 0.3;
    const double lost = hasel_effect_contact.impact(NULL, 0.02, &v);
    assert_close(lost, 0.5 * 0.02 * 0.09, 1e-15, 0.0);
    assert_true(v == 0.0);
    assert_string_equal(hasel_effect_contact.loss, "contact");
}

/* The registry: names unique, parameters fit the model's storage, every effect is reached by some
 * scene (the model's list holds at most the table), its keys are in the scene loader. */
static void test_registry(void **state)
{
    (void)state;
    size_t n = 0;
    for (const hasel_effect_type *const *t = hasel_effect_table; *t != NULL; ++t, ++n) {
        assert_true((*t)->params_size <= HASEL_EFFECT_PARAMS_MAX);
        assert_non_null((*t)->setup);
        assert_non_null((*t)->terms);
        assert_non_null((*t)->wanted);
        for (const hasel_effect_type *const *u = hasel_effect_table; u != t; ++u)
            assert_string_not_equal((*t)->name, (*u)->name);
    }
    assert_true(n <= HASEL_MODEL_MAX_EFFECTS);
    assert_true(HASEL_BOOKS_MAX_LOSSES >= HASEL_MODEL_MAX_EFFECTS + 1);
}

/* An extra state through the stepper: a meter whose state integrates G V^2 (the leakage's power).
 * With an ideal source the fibres see V_s, so at the end it holds the closed form
 * G V^2 (ramp/3 + hold + fall/3) whatever the fibre does (docs/dynamics.md). */
typedef struct {
    double conductance; /* S */
} meter_params;

static int meter_setup(void *pv, const hasel_scene *s, const hasel_pouch *pouch, hasel_error *err)
{
    (void)pouch;
    (void)err;
    ((meter_params *)pv)->conductance = s->count / hasel_effect_value(s, "effects", "leakage_resistance");
    return HASEL_OK;
}

static void meter_terms(const void *pv, const hasel_effect_state *st, hasel_effect_terms *out)
{
    (void)pv;
    (void)st;
    (void)out;
}

static void meter_rates(const void *pv, const hasel_effect_state *st, double *zdot)
{
    zdot[0] = ((const meter_params *)pv)->conductance * st->voltage * st->voltage;
}

static int meter_wanted(const hasel_scene *s)
{
    (void)s;
    return 0;
}

static const hasel_effect_type meter = {
    .name = "meter", .params_size = sizeof(meter_params), .wanted = meter_wanted, .setup = meter_setup,
    .terms = meter_terms, .nstates = 1, .state_scale = 1e-3, .rates = meter_rates,
};

static void test_extra_state(void **state)
{
    (void)state;
    fixture f;
    setup_fixture(&f);
    hasel_effect_set(&f.s, "load", "force", 1.0, NULL);
    hasel_effect_set(&f.s, "load", "mass", 10e-3, NULL);
    hasel_effect_set(&f.s, "effects", "leakage_resistance", 1e9, NULL);
    f.s.rtol = 1e-8;
    hasel_model m;
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(&m, &f.s, &err), HASEL_OK);
    const size_t n0 = hasel_transient_nstates(&m);
    assert_int_equal(hasel_model_add_effect(&m, &meter, &f.s, &err), HASEL_OK);
    assert_int_equal(hasel_transient_nstates(&m), n0 + 1);
    hasel_transient_result *r = hasel_transient_alloc();
    const hasel_transient_options o = {f.s.rtol, f.s.atol, 0.0, f.s.t_end, 201, 0.0};
    hasel_transient_stepper *st = NULL;
    int rc = hasel_transient_begin(&m, &o, r, &st, &err);
    if (rc == HASEL_OK) rc = hasel_transient_advance(st, o.t_end, 1);
    double z = 0.0;
    if (rc == HASEL_OK) rc = hasel_transient_effect_states(st, &meter, &z, 1);
    if (rc == HASEL_OK) rc = hasel_transient_end(st);
    if (rc != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(rc, HASEL_OK);
    const double V = f.s.design.fibre.voltage, G = 1.0 / 1e9;
    const double expect = G * V * V * (f.s.ramp / 3.0 + f.s.hold + f.s.fall / 3.0);
    print_message("  meter %.10e J, G V^2 (ramp/3 + hold + fall/3) = %.10e J\n", z, expect);
    assert_close(z, expect, 1e-6, 0.0);
    /* The meter is no physics: the books close without it. */
    assert_true(r->books.balance_error_rel < 1e-6);
    hasel_transient_stepper_free(st);
    hasel_transient_free(r);
}

static void write_scene(char *path, size_t size, const char *text)
{
    hasel_test_write_temp(path, size, "hasel-test-effects", text, strlen(text));
}

static void expect_refused(const char *text, const char *line_tag, const char *words)
{
    char path[64];
    write_scene(path, sizeof path, text);
    hasel_scene s;
    hasel_error err = {0};
    const int rc = hasel_scene_load(path, &s, &err);
    char where[96];
    snprintf(where, sizeof where, "%s:%s", path, line_tag);
    remove(path);
    if (rc == HASEL_OK || strstr(err.message, where) == NULL || strstr(err.message, words) == NULL)
        print_error("expected '%s' ... '%s', got: %s\n", where, words, err.message);
    assert_int_not_equal(rc, HASEL_OK);
    assert_non_null(strstr(err.message, where));
    assert_non_null(strstr(err.message, words));
}

/* An effect's key table as the scene loader applies it: out of range and given-but-off refused with
 * file:line; the values and defaults land in the scene. */
static void test_scene_keys(void **state)
{
    (void)state;
    expect_refused("[scene]\nname = k\n[effects]\nrayleigh = on\nrayleigh_mass = -1\n", "5", "[effects] rayleigh_mass");
    expect_refused("[scene]\nname = k\n[effects]\nrayleigh = on\nrayleigh_stiffness = 2\n", "5", "must be");
    expect_refused("[scene]\nname = k\n[load]\nforce = 2M\n", "4", "[load] force");
    expect_refused("[scene]\nname = k\n[effects]\nleakage_resistance = 1G\n", "4",
                   "[effects] leakage_resistance is given but [effects] leakage is off");

    char path[64];
    write_scene(path, sizeof path, "[scene]\nname = k\n[load]\nstiffness = 1.5k\n[effects]\nleakage = on\n");
    hasel_scene s;
    hasel_error err = {0};
    const int rc = hasel_scene_load(path, &s, &err);
    remove(path);
    if (rc != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(rc, HASEL_OK);
    assert_close(hasel_effect_value(&s, "load", "stiffness"), 1500.0, 0.0, 0.0);
    assert_true(hasel_effect_switch_on(&s, "leakage") == 1 && hasel_effect_switch_on(&s, "rayleigh") == 0);
    assert_close(hasel_effect_value(&s, "effects", "leakage_resistance"), 1e12, 0.0, 0.0); /* docs/scenes.md's default */
    assert_close(hasel_effect_value(&s, "effects", "rayleigh_mass"), 10.0, 0.0, 0.0);      /* the paper's */
    assert_close(hasel_effect_value(&s, "effects", "rayleigh_stiffness"), 1e-7, 0.0, 0.0);
    /* The file's lines reach the scene: the keys it named, and only those. */
    assert_int_equal(hasel_effect_given(&s, "load", "stiffness"), 4);
    assert_int_equal(hasel_effect_given(&s, "effects", "leakage"), 6);
    assert_int_equal(hasel_effect_given(&s, "load", "force"), 0);

    /* Set from code as the file would be: the same ranges (docs/scenes.md: [load] force in
     * [0, 1e6] N, rayleigh_stiffness in [0, 1] s), an unknown key refused, read back as NaN. */
    assert_int_equal(hasel_effect_set(&s, "load", "force", 2.5, &err), HASEL_OK);
    assert_close(hasel_load_force(&s), 2.5, 0.0, 0.0);
    assert_int_equal(hasel_effect_set(&s, "load", "force", 2e6, NULL), HASEL_ERANGE);
    assert_int_equal(hasel_effect_set(&s, "load", "force", -1.0, NULL), HASEL_ERANGE);
    assert_int_equal(hasel_effect_set(&s, "effects", "rayleigh_stiffness", 1.5, NULL), HASEL_ERANGE);
    assert_close(hasel_load_force(&s), 2.5, 0.0, 0.0); /* a refused value leaves the key as it was */
    assert_int_equal(hasel_effect_set(&s, "effects", "air_drag", 1.0, NULL), HASEL_EINVAL);
    assert_true(isnan(hasel_effect_value(&s, "effects", "air_drag")));
    assert_int_equal(hasel_effect_set(&s, "effects", "rayleigh", 1.0, NULL), HASEL_OK);
    assert_true(hasel_effect_switch_on(&s, "rayleigh") == 1);
    assert_false(hasel_effect_switch_on(&s, "rayleigh_mass")); /* a number is no switch */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_viscous),        cmocka_unit_test(test_inertia),
        cmocka_unit_test(test_inertia_table),
        cmocka_unit_test(test_rayleigh),       cmocka_unit_test(test_rayleigh_order),
        cmocka_unit_test(test_leakage),        cmocka_unit_test(test_load),
        cmocka_unit_test(test_film_compliance), cmocka_unit_test(test_load_damper),
        cmocka_unit_test(test_breakdown_monitor), cmocka_unit_test(test_contact),
        cmocka_unit_test(test_registry),       cmocka_unit_test(test_scene_keys),
        cmocka_unit_test(test_extra_state),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
