/* analysis = optimize end to end on a small search: every [optimize] key of tests/scenes/
 * optimize.ini reaches the configuration; the run keeps its invariants (evaluations = mu +
 * generations x lambda, every member inside the bounds, the parameters not searched equal to the
 * scene's design, the best ranks first among the final parents, comma selection may lose the best
 * while plus selection never does); the best's recorded terms match closed forms of its design. */
#include "testutil.h"

#include <stdlib.h>
#include <string.h>

#include "analysis/optimize.h"
#include "optimize/es.h"

#define SCENES HASEL_SOURCE_DIR "/tests/scenes"

static hasel_scene *load(void)
{
    hasel_scene *s = malloc(sizeof *s);
    hasel_error err = {0};
    int st = hasel_scene_load(SCENES "/optimize.ini", s, &err);
    if (st != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(st, HASEL_OK);
    return s;
}

static void test_every_key(void **state)
{
    (void)state;
    hasel_scene *s = load();
    const hasel_optimize_config *c = &s->optimize;
    assert_int_equal(s->analysis, HASEL_ANALYSIS_OPTIMIZE);
    assert_int_equal(c->nparams, 4);
    assert_int_equal(c->param[0], HASEL_OPT_VOLTAGE);
    assert_int_equal(c->param[1], HASEL_OPT_ALPHA0);
    assert_int_equal(c->param[2], HASEL_OPT_THICKNESS);
    assert_int_equal(c->param[3], HASEL_OPT_WIDTH);
    const double lo[] = {40e-3, 0.3, 20e-6, 4e3}, hi[] = {150e-3, 1.0, 60e-6, 7e3};
    for (int k = 0; k < HASEL_OPT_NPARAM; ++k) {
        assert_close(c->lower[k], lo[k], 1e-15, 0.0);
        assert_close(c->upper[k], hi[k], 1e-15, 0.0);
    }
    assert_int_equal(c->mu, 12);
    assert_int_equal(c->lambda, 24);
    assert_int_equal(c->generations, 15);
    assert_int_equal(c->seed, 42);
    assert_int_equal(c->selection, HASEL_ES_COMMA);
    assert_int_equal(c->recombination, HASEL_ES_INTERMEDIATE);
    assert_int_equal(c->objective, HASEL_OBJECTIVE_PAPER);
    const double got[] = {c->tau_global, c->tau_local, c->sigma_init, c->sigma_min, c->strain_fraction, c->split_strain,
                          c->force_target, c->weight_strain, c->weight_mimicry, c->weight_force, c->min_efficiency,
                          c->min_margin_film, c->min_margin_liquid, c->min_margin_air, c->max_voltage};
    const double want[] = {0.3, 0.4, 0.2, 1e-5, 0.75, 0.04, 8, 2, 0.5, 1.5, 0.15, 0.1, 0.05, 0.2, 6.5e3};
    for (size_t i = 0; i < sizeof got / sizeof got[0]; ++i) assert_close(got[i], want[i], 1e-15, 0.0);
    assert_int_equal(c->points, 32);
    assert_int_equal(c->nodes, 16);
    assert_string_equal(c->muscle.name, "human triceps surae");
    assert_true(!isfinite(c->max_peak_current) && c->circuit_top_k == 0 && !c->circuit_final && !c->driver_tier);
    assert_true(c->min_load_margin == 0.0); /* no [load] force in this scene */
    free(s);
}

static void run_and_check(hasel_scene *s, int plus)
{
    const hasel_optimize_config *c = &s->optimize;
    hasel_optimize_result *r = hasel_optimize_alloc(s);
    hasel_error err = {0};
    assert_int_equal(hasel_optimize_run(s, r, NULL, NULL, &err), HASEL_OK);
    assert_int_equal(r->evaluations, (size_t)(c->mu + c->generations * c->lambda));
    assert_int_equal(r->ranks, 1);
    const hasel_optimize_member *sets[] = {r->initial, r->final};
    for (int k = 0; k < 2; ++k)
        for (size_t m = 0; m < r->mu; ++m) {
            const double *d = sets[k][m].design;
            const double fixed[HASEL_OPT_NPARAM] = {s->design.fibre.width, s->design.fibre.alpha0,
                                                    s->design.fibre.thickness, s->design.fibre.voltage};
            int searched[HASEL_OPT_NPARAM] = {0};
            for (int i = 0; i < c->nparams; ++i) {
                const int p = c->param[i];
                searched[p] = 1;
                assert_true(d[p] >= c->lower[p] && d[p] <= c->upper[p]);
            }
            /* Not searched: the scene's design (paper optimum, 80 mm, 20 um). */
            for (int p = 0; p < HASEL_OPT_NPARAM; ++p)
                if (!searched[p]) assert_true(d[p] == fixed[p]);
        }
    /* The best ranks first among the final parents by the rule (feasible before infeasible, then
     * the cost, or the violation among infeasible ones), checked against each member here rather
     * than taken from the code's own sort. */
    for (size_t m = 0; m < r->mu; ++m) {
        const hasel_cost_terms *b = &r->best.terms, *o = &r->final[m].terms;
        const int fb = b->violation <= 0.0, fo = o->violation <= 0.0;
        assert_true(fb >= fo);
        if (fb == fo) assert_true(fb ? b->cost <= o->cost : b->violation <= o->violation);
    }
    for (size_t g = 1; g <= r->generations; ++g) {
        assert_int_equal(r->history[g].generation, g);
        assert_true(r->history[g].best_cost <= r->history[g].median_cost && r->history[g].median_cost <= r->history[g].worst_cost);
        /* Elitism: with plus selection the best never gets worse (all feasible here). */
        if (plus && r->history[g].feasible == r->mu && r->history[g - 1].feasible == r->mu)
            assert_true(r->history[g].best_cost <= r->history[g - 1].best_cost);
    }
    /* The recorded terms of the best against closed forms of its design: the voltage cap's
     * excess (V - Vmax) / Vmax and the film margin E_film / (V / 2t) (the field across the two
     * films in series at the stop). */
    const hasel_fibre f = hasel_optimize_fibre(s, r->best.design);
    const hasel_cost_terms *t = &r->best.terms;
    const double v = r->best.design[HASEL_OPT_VOLTAGE], vmax = c->max_voltage;
    assert_close(t->violation_of[HASEL_CONSTRAINT_VOLTAGE], v > vmax ? (v - vmax) / vmax : 0.0, 1e-12, 0.0);
    assert_close(t->film_margin, f.film_breakdown_field / (v / (2.0 * f.thickness)), 1e-12, 0.0);
    /* The margin violations likewise: the shortfall below each floor, relative to the floor. */
    const double floor = c->min_margin_film;
    const double film_short = t->film_margin < floor ? (floor - t->film_margin) / floor : 0.0;
    assert_close(t->violation_of[HASEL_CONSTRAINT_MARGIN_FILM], film_short, 1e-12, 1e-300);
    hasel_optimize_free(r);
}

static void test_run_invariants(void **state)
{
    (void)state;
    hasel_scene *s = load();
    run_and_check(s, 0);
    s->optimize.selection = HASEL_ES_PLUS;
    s->optimize.recombination = HASEL_ES_DISCRETE;
    s->optimize.nparams = 2; /* voltage and alpha0 only: width and thickness stay the design's */
    run_and_check(s, 1);
    /* The scene caps the voltage at 6.5 kV, inside the 7 kV bound: the best respects the cap. */
    hasel_optimize_result *r = hasel_optimize_alloc(s);
    assert_int_equal(hasel_optimize_run(s, r, NULL, NULL, NULL), HASEL_OK);
    assert_true(r->best.design[HASEL_OPT_VOLTAGE] <= 6.5e3);
    hasel_optimize_free(r);
    free(s);
}

HASEL_TEST_MAIN(
    cmocka_unit_test(test_every_key), cmocka_unit_test(test_run_invariants))
