/* The muscle-scale co-simulation (docs/performance.md) against its references:
 * (1) each fibre's capacitance table against the capacitance model it was drawn from (the model
 *     evaluated between the nodes, where a Hermite cubic errs most), its error falling as h^4 in C
 *     and h^3 in dC/dalpha, and its dC/dalpha the derivative of its C (a Simpson quadrature of the
 *     table's dC/dalpha against the difference of its C): what keeps the energy books closed;
 * (2) a muscle of fibres with spread designs, each on its own channel of one bus, through the fast
 *     path (all fibres' mechanics in one integrator, its lanes) against the reference path (the
 *     engine as it was: the model's C, a stepper per fibre, ngspice's default pivot threshold),
 *     fibre by fibre, with both paths' energy books closing, every fibre's own too, and each
 *     fibre's energy from its books against the circuit's own integral of v dq for it;
 * (3) the supply booked by work (the fast path's: the field's change plus the force's work) against
 *     the supply booked as v i, one fibre under a smooth external input that charges, holds and
 *     discharges it: the same energies by two integrands;
 * (4) that fibre as one lane of an integrator of 16 whose other lanes stay at rest, against the
 *     fibre alone at a far tighter tolerance: its error no larger than alone (the lanes' error
 *     norm does not dilute). */
#include "testutil.h"
#include "testscene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>

#include "report/cosim_report.h"
#include "scene/scene.h"
#include "solve/cosim.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static char g_dir[64];

static hasel_scene *scene_of(const char *example)
{
    hasel_scene *s = hasel_test_example(example);
    assert_non_null(s);
    return s;
}

/* ---- (1) the table against the model ---- */

static void table_error(const hasel_capacitance_type *model, const hasel_pouch *p, size_t n, double *ec, double *ed)
{
    hasel_capacitance_table *t = NULL;
    hasel_error err = {0};
    assert_int_equal(hasel_capacitance_table_alloc(model, p, HASEL_PREC_DOUBLE, n, &t, &err), HASEL_OK);
    assert_int_equal(hasel_capacitance_table_error(t, p, ec, ed, &err), HASEL_OK);
    hasel_capacitance_table_free(t);
}

static void test_table_against_model(void **state)
{
    (void)state;
    hasel_scene *s = scene_of("netlist-ideal-ramp.ini");
    hasel_pouch p;
    hasel_error err = {0};
    assert_int_equal(hasel_pouch_init(&p, &s->design.fibre, &err), HASEL_OK);
    const hasel_capacitance_type *models[] = {&hasel_capacitance_elliptic, &hasel_capacitance_parallel_plate};
    for (size_t k = 0; k < 2; ++k) {
        double ec, ed, ec2, ed2;
        table_error(models[k], &p, 256, &ec, &ed);
        table_error(models[k], &p, 128, &ec2, &ed2);
        print_message("%s: 256 intervals: C %.2e, dC/dalpha %.2e; 128: %.2e, %.2e (orders %.2f, %.2f)\n",
                      models[k]->name, ec, ed, ec2, ed2, log2(ec2 / ec), log2(ed2 / ed));
        /* The accuracy docs/performance.md states (elliptic 1.0e-8, parallel-plate 1.1e-7 in C relative
         * to C, which vanishes at rest in the parallel-plate model; 5e-10 in dC/dalpha for both). */
        assert_true(ec < (k == 0 ? 3e-8 : 3e-7));
        assert_true(ed < 2e-9);
        if (ec > 1e-13) assert_true(log2(ec2 / ec) > (k == 0 ? 3.5 : 2.5)); /* 4th order (3rd where C -> 0) */
        if (ed > 1e-13) assert_true(log2(ed2 / ed) > 2.5); /* third order */
    }

    /* dC/dalpha read back is the derivative of C read back: Simpson over the whole stroke. */
    hasel_capacitance_table *t = NULL;
    assert_int_equal(hasel_capacitance_table_alloc(&hasel_capacitance_elliptic, &p, 0, 256, &t, &err), HASEL_OK);
    p.table = t;
    const hasel_capacitance_type *tab = &hasel_capacitance_tabulated;
    enum { M = 20000 };
    const double a0 = p.fibre.alpha0, a1 = p.alpha_end, h = (a1 - a0) / M;
    double sum = 0.0;
    for (int i = 0; i <= M; ++i) {
        hasel_capacitance_value v;
        assert_int_equal(tab->eval(&p, a0 + i * h, 0, &v, &err), HASEL_OK);
        sum += (i == 0 || i == M ? 1.0 : (i % 2 ? 4.0 : 2.0)) * v.dcapacitance;
    }
    hasel_capacitance_value v0, v1;
    assert_int_equal(tab->eval(&p, a0, 0, &v0, &err), HASEL_OK);
    assert_int_equal(tab->eval(&p, a1, 0, &v1, &err), HASEL_OK);
    assert_close(sum * h / 3.0, v1.capacitance - v0.capacitance, 1e-10, 0.0);
    hasel_capacitance_table_free(t);

    /* Without a table the tabulated model refuses, it does not guess. */
    p.table = NULL;
    hasel_capacitance_value v;
    assert_int_not_equal(tab->eval(&p, a0, 0, &v, &err), HASEL_OK);
    free(s);
}

/* ---- (2) the fast path against the reference path ---- */

enum { NF = 8 }; /* (from 8 fibres on the fast path differs from the reference: solve/cosim.c) */

static void test_fast_against_reference(void **state)
{
    (void)state;
    hasel_scene *s = scene_of("netlist-ideal-ramp.ini");
    char net[600];
    snprintf(net, sizeof net, "%s/muscle.cir", g_dir);
    FILE *fp = fopen(net, "w");
    assert_non_null(fp);
    fprintf(fp, "* %d fibres, each on its own channel\n.include hasel_fibre_standin.lib\n"
                "Vdrv drv 0 PWL(0 0 10m 8k)\nRbus drv bus 1k\n", NF);
    for (int k = 0; k < NF; ++k) fprintf(fp, "R%d bus f%d 100k\nX%d f%d 0 hasel_fibre\n", k, k, k, k);
    fprintf(fp, ".tran 20u 30m\n.end\n");
    assert_int_equal(fclose(fp), 0);
    /* A spread of designs, two of them identical (they share a table on the fast path). */
    hasel_model models[NF];
    hasel_error err = {0};
    static const double thick[NF] = {0.95, 1.0, 1.0, 1.03, 1.06, 0.97, 1.02, 0.99};
    const double t0 = s->design.fibre.thickness;
    for (int k = 0; k < NF; ++k) {
        s->design.fibre.thickness = t0 * thick[k];
        s->design.fibre.alpha0 *= k == 5 ? 1.04 : 1.0;
        assert_int_equal(hasel_model_assemble(&models[k], s, &err), HASEL_OK);
    }
    /* way 0: fast; 1: reference; 2: fast with the time series of the first two fibres only */
    hasel_cosim_result *r[3];
    hasel_cosim_books b[3];
    for (int way = 0; way < 3; ++way) {
        hasel_cosim_options o;
        hasel_cosim_options_from_scene(&o, s);
        o.mech.t_end = 30e-3;
        o.max_step = 25e-6;
        o.models = models;
        o.nmodels = NF;
        o.reference = way == 1;
        o.sampled_fibres = way == 2 ? 2 : 0;
        r[way] = hasel_cosim_alloc();
        int st = hasel_cosim_run(&models[0], net, &o, r[way], &err);
        if (st) print_error("%s\n", err.message);
        assert_int_equal(st, HASEL_OK);
        hasel_cosim_books_get(r[way], &b[way]);
        print_message("%s path: %zu points, %.3f s, closure %.1e, fibres' books %.1e\n",
                      way == 1 ? "reference" : way == 2 ? "fast, 2 fibres sampled" : "fast",
                      r[way]->npoints, r[way]->wall_s, b[way].closure_rel, b[way].fibre_closure_rel);
    }
    double dmax = 0.0, dfin = 0.0, dsup = 0.0, dv = 0.0, dq[2] = {0.0, 0.0};
    for (int k = 0; k < NF; ++k) {
        const hasel_transient_result *f = r[0]->fibre[k], *g = r[1]->fibre[k];
        dmax = fmax(dmax, fabs(f->max_strain - g->max_strain) / g->max_strain);
        dfin = fmax(dfin, fabs(f->final_strain - g->final_strain) / g->max_strain);
        dsup = fmax(dsup, fabs(f->books.supply - g->books.supply) / g->books.supply);
        /* The circuit's own energy into the fibre, sum of mean v times its capacitor's charge step:
         * independent of the mechanics' books. */
        for (int way = 0; way < 2; ++way)
            dq[way] = fmax(dq[way], fabs(r[way]->fibre[k]->books.supply - r[way]->charge_energy[k]) / r[way]->charge_energy[k]);
        const size_t n0 = r[0]->series.n - 1, n1 = r[1]->series.n - 1;
        dv = fmax(dv, fabs(r[0]->series.v[n0 * NF + k] - r[1]->series.v[n1 * NF + k]) /
                          fabs(r[1]->series.v[n1 * NF + k]));
    }
    print_message("fast vs reference, largest over %d fibres: peak strain %.2e, final strain %.2e, energy in %.2e, "
                  "final voltage %.2e; supply %.2e; energy in against the circuit's: fast %.2e, reference %.2e\n",
                  NF, dmax, dfin, dsup, dv, fabs(r[0]->supply - r[1]->supply) / r[1]->supply, dq[0], dq[1]);
    /* Tolerances (docs/performance.md): the coupling's own error at this step cap is ~1e-4 in
     * strain (test_cosim_circuit, the bus against the monolithic engine); the fast path must stay
     * well inside it. */
    assert_true(dmax < 2e-5);
    assert_true(dfin < 2e-5);
    assert_true(dsup < 3e-5);
    assert_true(dv < 1e-5);
    assert_true(dq[0] < 2e-5);
    assert_true(dq[1] < 2e-5);
    assert_close(r[0]->supply, r[1]->supply, 2e-5, 0.0);
    assert_true(b[0].closure_rel < 1e-3);
    assert_true(b[0].fibre_closure_rel < 1e-3);
    /* Every fibre's own books close on both paths (each lane's quadratures and stores its own),
     * and the fast path is the one integrator: its lanes restart together, at least once per event
     * of any one of them (events of several fibres at one instant share a restart), where each
     * reference stepper restarts at its own events only. */
    long events = 0;
    for (int k = 0; k < NF; ++k) {
        for (int way = 0; way < 2; ++way) assert_true(r[way]->fibre[k]->books.balance_error_rel < 1e-5);
        const hasel_solver_stats *f = &r[0]->fibre[k]->stats, *g = &r[1]->fibre[k]->stats;
        assert_true(f->restarts == r[0]->fibre[0]->stats.restarts);
        assert_true(f->steps == r[0]->fibre[0]->stats.steps);
        assert_true(f->events >= 1 && f->restarts >= f->events);
        assert_true(g->restarts == g->events);
        events += f->events;
    }
    assert_true(r[0]->fibre[0]->stats.restarts <= events);
    print_message("fast path: %ld events of %d fibres, %ld restarts of their integrator, %ld steps\n", events, NF,
                  r[0]->fibre[0]->stats.restarts, r[0]->fibre[0]->stats.steps);
    /* The fibres that keep no time series: the same run (the same bits) but the samples between
     * their first and their latest; the books, extremes and margins tracked at every sample. */
    assert_int_equal(r[2]->npoints, r[0]->npoints);
    for (int k = 0; k < NF; ++k) {
        const hasel_transient_result *f = r[0]->fibre[k], *g = r[2]->fibre[k];
        if (k < 2) assert_int_equal(g->n, f->n);
        else assert_int_equal(g->n, 2);
        assert_true(f->n > 2);
        assert_memory_equal(&g->samples[0], &f->samples[0], sizeof f->samples[0]);
        assert_memory_equal(&g->samples[g->n - 1], &f->samples[f->n - 1], sizeof f->samples[0]);
        assert_memory_equal(&g->books, &f->books, sizeof f->books);
        assert_true(g->max_strain == f->max_strain && g->final_strain == f->final_strain &&
                    g->peak_current == f->peak_current && g->min_film_margin == f->min_film_margin &&
                    g->min_liquid_margin == f->min_liquid_margin && g->min_air_margin == f->min_air_margin);
        assert_true(memcmp(&r[2]->margins[k], &r[0]->margins[k], sizeof r[0]->margins[k]) == 0);
        assert_true(r[2]->charge_energy[k] == r[0]->charge_energy[k]);
    }
    assert_true(b[2].closure_rel == b[0].closure_rel && b[2].fibre_closure_rel == b[0].fibre_closure_rel);
    for (int way = 0; way < 3; ++way) hasel_cosim_free(r[way]);
    free(s);
}

/* ---- (3) the supply by work against the supply as v i ---- */

/* 0 -> V over T (sin^2), held to 2T, back to 0 over T (cos^2), 0 after: smooth, so that v i has
 * no jump either. */
static void smooth_input(void *user, double t, double *v, double *dvdt)
{
    const double V = 8000.0, T = 10e-3, w = M_PI / (2.0 * T);
    (void)user;
    if (t < T) {
        *v = V * sin(w * t) * sin(w * t);
        *dvdt = V * w * sin(2.0 * w * t);
    } else if (t < 2.0 * T) {
        *v = V;
        *dvdt = 0.0;
    } else if (t < 3.0 * T) {
        *v = V * cos(w * (t - 2.0 * T)) * cos(w * (t - 2.0 * T));
        *dvdt = -V * w * sin(2.0 * w * (t - 2.0 * T));
    } else {
        *v = *dvdt = 0.0;
    }
}

/* The ideal ramp's fibre under smooth_input, no series resistance: one fibre as a circuit would
 * drive it, without a circuit. */
static void smooth_model(const hasel_scene *s, hasel_model *m)
{
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(m, s, &err), HASEL_OK);
    m->input = smooth_input;
    m->input_user = NULL;
    m->series_resistance = 0.0;
}

static void test_supply_by_work(void **state)
{
    (void)state;
    hasel_scene *s = scene_of("netlist-ideal-ramp.ini");
    hasel_model m;
    hasel_error err = {0};
    smooth_model(s, &m);
    const hasel_transient_options o = {s->rtol, s->atol, 0.0, 35e-3, 2, 0.0};
    hasel_transient_result *r[2];
    for (int way = 0; way < 2; ++way) {
        m.supply_by_work = way;
        r[way] = hasel_transient_alloc();
        hasel_transient_stepper *st = NULL;
        assert_int_equal(hasel_transient_begin(&m, &o, r[way], &st, &err), HASEL_OK);
        /* advanced point by point like a co-simulation's fibre: 25 us apart */
        for (int k = 1; k <= 1400; ++k) assert_int_equal(hasel_transient_advance(st, 35e-3 * k / 1400.0, 1), HASEL_OK);
        assert_int_equal(hasel_transient_end(st), HASEL_OK);
        hasel_transient_stepper_free(st);
    }
    const hasel_energy_books *a = &r[0]->books, *b = &r[1]->books;
    const double flow = a->supply + a->returned;
    print_message("supply as v i %.9e J (returned %.6e J, balance %.1e), by work %.9e J (returned %.6e J, balance "
                  "%.1e): %.2e, returned %.2e of the energy that flowed; peak strain %.2e\n",
                  a->supply, a->returned, a->balance_error_rel, b->supply, b->returned, b->balance_error_rel,
                  fabs(a->supply - b->supply) / flow, fabs(a->returned - b->returned) / flow,
                  fabs(r[0]->max_strain - r[1]->max_strain) / r[0]->max_strain);
    assert_true(a->returned > 0.1 * a->supply); /* (it discharged: the returned energy is tested) */
    assert_true(fabs(a->supply - b->supply) < 1e-6 * flow);
    assert_true(fabs(a->returned - b->returned) < 1e-6 * flow);
    assert_true(fabs(r[0]->max_strain - r[1]->max_strain) < 1e-6 * r[0]->max_strain);
    assert_true(b->balance_error_rel < 1e-6);
    for (int way = 0; way < 2; ++way) hasel_transient_free(r[way]);
    free(s);
}

/* ---- (4) one lane among quiet lanes errs no more than alone ---- */

static void zero_input(void *user, double t, double *v, double *dvdt)
{
    (void)user;
    (void)t;
    *v = *dvdt = 0.0;
}

enum { POINTS = 1400 };

/* The fibre under the smooth input, advanced point by point (POINTS points, 25 us apart) as lane 0
 * of nl lanes whose others stay at rest (no input: no error of their own), at rtol: its largest
 * strain error against truth (if given) over the points; its strains at the points into out. */
static double lane_error(const hasel_model *m, double rtol, size_t nl, const double *truth, double *out)
{
    hasel_model quiet = *m;
    quiet.input = zero_input;
    const hasel_model *ms[16];
    hasel_transient_result *rs[16];
    for (size_t l = 0; l < nl; ++l) {
        ms[l] = l == 0 ? m : &quiet;
        rs[l] = hasel_transient_alloc();
        assert_non_null(rs[l]);
    }
    const hasel_transient_options o = {rtol, rtol * 1e-2, 0.0, 35e-3, 2, 0.0};
    hasel_transient_stepper *st = NULL;
    hasel_error err = {0};
    assert_int_equal(hasel_transient_begin_lanes(ms, rs, nl, &o, &st, &err), HASEL_OK);
    for (int k = 1; k <= POINTS; ++k) assert_int_equal(hasel_transient_advance(st, 35e-3 * k / POINTS, 1), HASEL_OK);
    assert_int_equal(hasel_transient_end(st), HASEL_OK);
    hasel_transient_stepper_free(st);
    double worst = 0.0;
    int k = 0; /* (the samples hold the points and the events between them) */
    for (size_t j = 0; j < rs[0]->n && k <= POINTS; ++j) {
        if (rs[0]->samples[j].time != 35e-3 * k / POINTS) continue;
        if (truth != NULL) worst = fmax(worst, fabs(rs[0]->samples[j].strain - truth[k]));
        if (out != NULL) out[k] = rs[0]->samples[j].strain;
        ++k;
    }
    assert_int_equal(k, POINTS + 1);
    assert_true(rs[0]->books.balance_error_rel < 1e-6);
    for (size_t l = 1; l < nl; ++l) assert_true(rs[l]->max_strain <= 0.0); /* (they stayed at rest) */
    for (size_t l = 0; l < nl; ++l) hasel_transient_free(rs[l]);
    return worst;
}

/* CVODES's weighted RMS norm over 16 lanes would let the moving lane's error grow by sqrt(16) = 4
 * while the quiet ones contribute nothing; the lanes' norm is the largest lane's (transient.c), so
 * its error stays what it is alone. The truth: the fibre alone at a tolerance 1e-4 times tighter. */
static void test_lanes_error_control(void **state)
{
    (void)state;
    hasel_scene *s = scene_of("netlist-ideal-ramp.ini");
    hasel_model m;
    smooth_model(s, &m);
    m.supply_by_work = 1;
    const double rtol = 1e-5; /* (looser than the scene's, so that the errors stand above the truth's) */
    double *truth = malloc((POINTS + 1) * sizeof *truth);
    assert_non_null(truth);
    lane_error(&m, rtol * 1e-4, 1, NULL, truth);
    const double alone = lane_error(&m, rtol, 1, truth, NULL), among = lane_error(&m, rtol, 16, truth, NULL);
    print_message("largest strain error over %d points, alone %.2e, lane 0 of 16 (15 at rest) %.2e\n", POINTS,
                  alone, among);
    assert_true(alone > 0.0 && alone < 1e-4);
    assert_true(among <= 1.5 * alone);
    free(truth);
    free(s);
}

HASEL_TEST_SCRATCH_MAIN(g_dir, "hasel-scale-test",
                        cmocka_unit_test(test_table_against_model),
                        cmocka_unit_test(test_fast_against_reference),
                        cmocka_unit_test(test_supply_by_work),
                        cmocka_unit_test(test_lanes_error_control))
