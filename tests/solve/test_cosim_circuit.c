/* The co-simulation against references outside haselsim (issue: HV drive electronics):
 * (0) the shipped ideal-ramp netlist against the same system as one monolithic CVODES integration;
 *     (0b) a fibre without retention in its slim subcircuit against the full one with cdrift = 0;
 * (1) a fibre held at a fixed angle gives the waveforms of a plain capacitor of that value in the
 *     real ngspice program (its own process, its own netlist), to 1e-6 of the peaks;
 * (2) a constant voltage across a fibre moved along a prescribed path draws V dC/dt, with dC/dalpha
 *     from the capacitance model's analytic derivative (ngspice differentiates the charge itself);
 * (3) the energy books close on every shipped netlist: Tellegen's theorem over all elements, the
 *     circuit's charge-based energy into each fibre against the fibre's mechanical books;
 * (4) 80 fibres on one bus, each pulling its load, equal one fibre of count 80 pulling the 80 loads in
 *     the monolithic engine (no ngspice): the peak and final strain, the final voltage;
 * (5) the coupling converges to the monolithic engine as the circuit step shrinks, with the
 *     observed order printed (and bounded: first order expected, docs/cosimulation.md);
 * (6) ngspice options passed as hasel_cosim_options.spice_options act as the same `.options` line
 *     written into the netlist would (ngspice's own parsing is the reference), and anything but
 *     option assignments is refused. */
#include "testutil.h"
#include "testscene.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>

#include "circuit/audit.h"
#include "effects/effect.h"
#include "report/cosim_report.h"
#include "scene/scene.h"
#include "solve/cosim.h"

static char g_dir[64]; /* a private folder for the netlists the tests write */

static void path_in(char *out, size_t n, const char *name) { snprintf(out, n, "%s/%s", g_dir, name); }

static hasel_scene *scene_of(const char *example)
{
    hasel_scene *s = hasel_test_example(example);
    assert_non_null(s);
    return s;
}

static hasel_cosim_options options_of(const hasel_scene *s, double t_end, double max_step)
{
    hasel_cosim_options o;
    hasel_cosim_options_from_scene(&o, s);
    o.mech.t_end = t_end;
    o.max_step = max_step;
    return o;
}

static hasel_cosim_result *run(const hasel_model *m, const char *netlist, const hasel_cosim_options *o)
{
    hasel_cosim_result *r = hasel_cosim_alloc();
    hasel_error err = {0};
    int st = hasel_cosim_run(m, netlist, o, r, &err);
    if (st) print_error("%s: %s\n", netlist, err.message);
    assert_int_equal(st, HASEL_OK);
    return r;
}

/* The monolithic twin of netlists/ideal-ramp.cir (vmax 8k, tramp 40m, thold 60m, tfall 1m,
 * rs 100k): one CVODES system with the series resistance, no ngspice. */
static hasel_transient_result *ideal_ramp_twin(const hasel_scene *s, double *series)
{
    hasel_scene *mono = malloc(sizeof *mono);
    *mono = *s;
    mono->drive_kind = HASEL_DRIVE_IDEAL;
    mono->design.fibre.voltage = 8000.0;
    mono->ramp = 40e-3;
    mono->hold = 60e-3;
    mono->fall = 1e-3;
    mono->series_resistance = 100e3;
    hasel_model mm;
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(&mm, mono, &err), HASEL_OK);
    hasel_transient_result *ref = hasel_transient_alloc();
    const hasel_transient_options to = {s->rtol, s->atol, 0.0, s->t_end, 2001, 0.0};
    assert_int_equal(hasel_transient_run(&mm, &to, ref, &err), HASEL_OK);
    *series = 0.0;
    for (size_t i = 0; i < ref->books.nlosses; ++i)
        if (strcmp(ref->books.loss_name[i], "series_resistance") == 0) *series = ref->books.loss[i];
    free(mono);
    return ref;
}

/* ---- (0) the shipped ideal ramp against its monolithic twin ---- */

static void test_ideal_ramp_matches_monolithic(void **state)
{
    (void)state;
    hasel_scene *s = scene_of("netlist-ideal-ramp.ini");
    hasel_model m;
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(&m, s, &err), HASEL_OK);
    hasel_cosim_options o = options_of(s, s->t_end, s->max_step);
    hasel_cosim_result *co = run(&m, s->netlist, &o);
    assert_int_equal(co->nfibres, 1);
    assert_true(co->coupling_error <= s->coupling_tol); /* the a-priori cap held */
    double series;
    hasel_transient_result *r = ideal_ramp_twin(s, &series);
    const hasel_transient_result *f = co->fibre[0];
    assert_close(f->max_strain, r->max_strain, 1e-5, 0.0);
    assert_close(f->final_strain, r->final_strain, 0.0, 1e-9);
    /* Energy into the fibre: the monolithic supply less its resistor. The netlist's fibre has its
     * default 1 Tohm leakage (4.7 uJ of 3.3 mJ here), which the twin lacks: 2e-3. */
    assert_close(co->into_fibres, r->books.supply - series, 1e-4, 0.0);
    assert_close(co->supply, r->books.supply, 3e-3, 0.0);
    assert_close(co->driver, series, 2e-2, 0.0);
    /* Charge conservation: the cycle ends discharged, so all the charge delivered comes back. */
    assert_true(co->charge_delivered > 0.0);
    assert_close(co->charge_recovered, co->charge_delivered, 1e-3, 0.0);
    assert_true(f->books.balance_error_rel < 1e-5);
    print_message("strain %.9g vs %.9g; into fibres %.6g vs %.6g J; supply %.6g vs %.6g J; driver %.6g vs %.6g J\n",
                  f->max_strain, r->max_strain, co->into_fibres, r->books.supply - series, co->supply,
                  r->books.supply, co->driver, series);
    hasel_transient_free(r);
    hasel_cosim_free(co);
    free(s);
}

/* ---- (0b) a fibre without retention, slim (hasel_fibre_slim) against the full subcircuit ----
 * The full subcircuit with cdrift = 0 (an expression, so the front end keeps it) is the fibre as
 * it was before the slim form: its retention branch (1 mohm across 1 F) carries nothing of note,
 * so the two differ only by ngspice's steps (the 1 F capacitor took part in its step control). */
static void test_slim_matches_full(void **state)
{
    (void)state;
    hasel_scene *s = scene_of("netlist-ideal-ramp.ini");
    hasel_model m;
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(&m, s, &err), HASEL_OK);
    static const char *const deck = "* the ideal ramp\n.include hasel_fibre_standin.lib\n.param c=0\n"
                                    "Vdrv drv 0 PWL(0 0 40m 8k 100m 8k 101m 0)\nRs drv fp 100k\nX1 fp 0 hasel_fibre%s\n"
                                    ".tran 20u 150m\n.end\n";
    char slim[600], full[600], text[600];
    path_in(slim, sizeof slim, "ramp-slim.cir");
    path_in(full, sizeof full, "ramp-full.cir");
    snprintf(text, sizeof text, deck, "");
    hasel_test_write_file(slim, text);
    snprintf(text, sizeof text, deck, " cdrift={c}");
    hasel_test_write_file(full, text);
    hasel_cosim_options o = options_of(s, s->t_end, s->max_step);
    hasel_cosim_result *a = run(&m, slim, &o), *b = run(&m, full, &o);
    print_message("slim %zu points, full %zu; strain %.9g vs %.9g; into fibres %.9g vs %.9g J; charge %.9g vs %.9g C\n",
                  a->npoints, b->npoints, a->fibre[0]->max_strain, b->fibre[0]->max_strain, a->into_fibres, b->into_fibres,
                  a->charge_delivered, b->charge_delivered);
    /* The slim fibre is slim: Rdrift, Cdrift and Rdoff are not among its elements. */
    assert_int_equal(hasel_audit_count(a->audit) + 3, hasel_audit_count(b->audit));
    assert_close(a->fibre[0]->max_strain, b->fibre[0]->max_strain, 1e-6, 0.0);
    assert_close(a->fibre[0]->final_strain, b->fibre[0]->final_strain, 0.0, 1e-9);
    assert_close(a->into_fibres, b->into_fibres, 1e-5, 0.0);
    assert_close(a->charge_delivered, b->charge_delivered, 1e-5, 0.0);
    /* The source's energy, a trapezoid over its power at the accepted points, is the least
     * resolved of these (3e-3 against the monolithic twin in (0)): 1.6e-5 apart. */
    assert_close(a->supply, b->supply, 1e-4, 0.0);
    hasel_cosim_free(a);
    hasel_cosim_free(b);
    free(s);
}

/* ---- (1) fixed angle against the ngspice program ---- */

/* The RC drive both runs share (the fibre without its 1 Tohm default leakage, which would be
 * 1e-5 of the charging current here): 10 Mohm so that tau = R C ~ 1 ms spans many 2 us steps (linear
 * interpolation between the two runs' own time points then costs < 1e-7 of the peaks). */
static const char rc_body[] = "Vdrv drv 0 PWL(0 0 4m 8k 7m 8k 8m 0)\n"
                              "Rs drv p 10meg\n"
                              "%s\n"
                              ".options reltol=1e-7 abstol=1e-16 vntol=1e-9 chgtol=1e-22\n"
                              ".tran 2u 12m 0 2u\n"
                              "%s"
                              ".end\n";

static double interp(const double *t, const double *y, size_t n, double x)
{
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (t[mid] <= x) lo = mid;
        else hi = mid;
    }
    const double w = t[hi] > t[lo] ? (x - t[lo]) / (t[hi] - t[lo]) : 0.0;
    return y[lo] + w * (y[hi] - y[lo]);
}

static void test_fixed_angle_matches_ngspice_program(void **state)
{
    (void)state;
#ifndef HASEL_NGSPICE_EXE
    skip();
#else
    hasel_scene *s = scene_of("netlist-ideal-ramp.ini");
    hasel_model m;
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(&m, s, &err), HASEL_OK);
    hasel_test_fixed_path fp = {0.9};
    hasel_capacitance_value cv;
    assert_int_equal(m.capacitance->eval(&m.pouch, fp.alpha, m.precision, &cv, &err), HASEL_OK);

    char net[600], cli[600], out[256], text[1200], card[128], ctl[400];
    path_in(net, sizeof net, "fixed.cir");
    snprintf(text, sizeof text, rc_body, ".include hasel_fibre_standin.lib\nX1 p 0 hasel_fibre rleak=1e20", "");
    char body[1300];
    snprintf(body, sizeof body, "* fibre at a fixed angle\n%s", text);
    hasel_test_write_file(net, body);
    /* The reference: the same circuit with a plain capacitor, in the ngspice program. */
    path_in(out, sizeof out, "fixed.txt");
    snprintf(card, sizeof card, "C1 p 0 %.17g", m.count * cv.capacitance);
    snprintf(ctl, sizeof ctl, ".control\nset wr_singlescale\nset numdgt=15\nrun\nwrdata %s v(p) i(vdrv)\nquit\n.endc\n", out);
    snprintf(text, sizeof text, rc_body, card, ctl);
    snprintf(body, sizeof body, "* plain capacitor\n%s", text);
    path_in(cli, sizeof cli, "plain.cir");
    hasel_test_write_file(cli, body);
    char cmd[1400];
    snprintf(cmd, sizeof cmd, "cd %s && %s -b plain.cir > plain.log 2>&1", g_dir, HASEL_NGSPICE_EXE);
    assert_int_equal(system(cmd), 0);
    FILE *f = fopen(out, "r");
    assert_non_null(f);
    size_t n = 0, cap = 1 << 14;
    double *tt = malloc(cap * sizeof *tt), *vv = malloc(cap * sizeof *vv), *ii = malloc(cap * sizeof *ii);
    char line[512];
    while (fgets(line, sizeof line, f) != NULL) {
        double a, b, c;
        if (sscanf(line, "%lf %lf %lf", &a, &b, &c) != 3) continue; /* the header */
        if (n == cap) {
            cap *= 2;
            tt = realloc(tt, cap * sizeof *tt);
            vv = realloc(vv, cap * sizeof *vv);
            ii = realloc(ii, cap * sizeof *ii);
        }
        tt[n] = a, vv[n] = b, ii[n] = c;
        ++n;
    }
    fclose(f);
    assert_true(n > 1000);

    hasel_cosim_options o = options_of(s, 12e-3, 2e-6);
    o.path = hasel_test_hold_path;
    o.path_user = &fp;
    hasel_cosim_result *r = run(&m, net, &o);
    const hasel_cosim_series *sr = &r->series;
    double vpk = 0.0, ipk = 0.0, ev = 0.0, ei = 0.0;
    for (size_t k = 0; k < n; ++k) {
        vpk = fmax(vpk, fabs(vv[k]));
        ipk = fmax(ipk, fabs(ii[k]));
    }
    double tv = 0.0;
    for (size_t k = 0; k < sr->n; ++k) {
        if (fabs(sr->v[k] - interp(tt, vv, n, sr->t[k])) > ev) tv = sr->t[k];
        ev = fmax(ev, fabs(sr->v[k] - interp(tt, vv, n, sr->t[k])));
        /* ngspice's i(vdrv) flows into the source's + node: minus the fibre's current. */
        ei = fmax(ei, fabs(-sr->i[k] - interp(tt, ii, n, sr->t[k])));
    }
    print_message("fixed angle %.2f rad, C = %.6g pF: %zu vs %zu points; max |dv| %.3g of %.4g V (%.2e), "
                  "max |di| %.3g of %.4g A (%.2e); worst v at %.6g s\n",
                  fp.alpha, 1e12 * m.count * cv.capacitance, sr->n, n, ev, vpk, ev / vpk, ei, ipk, ei / ipk, tv);
    assert_close(ev / vpk, 0.0, 0.0, 1e-6);
    assert_close(ei / ipk, 0.0, 0.0, 1e-6);
    hasel_cosim_free(r);
    free(tt);
    free(vv);
    free(ii);
    free(s);
#endif
}

/* ---- (2) the motional current ---- */

typedef struct {
    double a0, a1, T;
} sweep_path;

static int cosine_path(void *user, size_t fibre, double t, double *alpha, double *rate)
{
    (void)fibre;
    const sweep_path *p = user;
    const double x = t < p->T ? t / p->T : 1.0;
    *alpha = p->a0 + (p->a1 - p->a0) * 0.5 * (1.0 - cos(HASEL_PI * x));
    *rate = t < p->T ? (p->a1 - p->a0) * 0.5 * HASEL_PI / p->T * sin(HASEL_PI * x) : 0.0;
    return 0;
}

static void test_motional_current(void **state)
{
    (void)state;
    hasel_scene *s = scene_of("netlist-ideal-ramp.ini");
    hasel_model m;
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(&m, s, &err), HASEL_OK);
    char net[600];
    path_in(net, sizeof net, "motional.cir");
    /* rleak 1e20: its current (1e-17 A) is far below the motional one (~1e-5 A). */
    hasel_test_write_file(net, "* constant voltage across a moving fibre\n.include hasel_fibre_standin.lib\n"
                    "Vs p 0 1k\nX1 p 0 hasel_fibre rleak=1e20\n.tran 10u 10m\n.end\n");
    sweep_path p = {m.pouch.fibre.alpha0, m.pouch.alpha_end - 0.05, 10e-3};
    hasel_cosim_options o = options_of(s, 10e-3, 10e-6);
    o.path = cosine_path;
    o.path_user = &p;
    hasel_cosim_result *r = run(&m, net, &o);
    const hasel_cosim_series *sr = &r->series;
    double peak = 0.0, worst = 0.0;
    for (size_t k = 1; k < sr->n; ++k) {
        double a, rate;
        cosine_path(&p, 0, sr->t[k], &a, &rate);
        hasel_capacitance_value cv;
        assert_int_equal(m.capacitance->eval(&m.pouch, a, m.precision, &cv, &err), HASEL_OK);
        const double ref = 1000.0 * m.count * cv.dcapacitance * rate; /* V dC/dt */
        peak = fmax(peak, fabs(ref));
        worst = fmax(worst, fabs(sr->i[k] - ref));
    }
    print_message("motional current: peak V dC/dt %.4g uA, largest deviation %.3g uA (%.2e of the peak), %zu points\n",
                  1e6 * peak, 1e6 * worst, worst / peak, sr->n);
    /* ngspice's trapezoidal derivative of the charge: (omega h)^2 / 12 with omega ~ pi / T on a
     * smooth path; C(alpha) steepens near the stop, so allow 1e-4. */
    assert_close(worst / peak, 0.0, 0.0, 1e-4);
    hasel_cosim_free(r);
    free(s);
}

/* ---- (3) the books on every netlist ---- */

static void check_books(const char *example, double t_end)
{
    hasel_scene *s = scene_of(example);
    hasel_model m;
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(&m, s, &err), HASEL_OK);
    hasel_cosim_options o = options_of(s, t_end, 0.0);
    hasel_cosim_result *r = run(&m, s->netlist, &o);
    hasel_cosim_books b;
    hasel_cosim_books_get(r, &b);
    print_message("%-34s %6zu points: Tellegen %.1e (worst instant %.1e), circuit vs mechanics %.1e, all %.1e; "
                  "supply %.4g mJ\n",
                  example, r->npoints, b.circuit_closure_rel, b.tellegen_rel, b.fibre_closure_rel, b.closure_rel,
                  1e3 * b.supply);
    assert_string_equal(hasel_audit_unaudited(r->audit), "");
    /* Tellegen: the element powers sum to zero to the solver's tolerance (the integral, 1e-4;
     * single instants right after a breakpoint can show ngspice's stale capacitor currents). */
    assert_close(b.circuit_closure_rel, 0.0, 0.0, 1e-4);
    /* The bar: 1e-3 relative, circuit against mechanics and for the whole system. */
    assert_close(b.fibre_closure_rel, 0.0, 0.0, 1e-3);
    assert_close(b.closure_rel, 0.0, 0.0, 1e-3);
    assert_true(b.supply > 0.0);
    hasel_cosim_free(r);
    free(s);
}

/* Every shipped example with a netlist drive (examples/netlist-*.ini, read from the folder so that
 * a new netlist is covered without editing this list), over its scene's t_end; the switching
 * converter only to the end of its charge phase (its full cycle takes seconds). */
static void test_books_every_netlist(void **state)
{
    (void)state;
    char dir[600];
    snprintf(dir, sizeof dir, "%s/examples", HASEL_SOURCE_DIR);
    DIR *d = opendir(dir);
    assert_non_null(d);
    size_t n = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL;) {
        const size_t len = strlen(e->d_name);
        if (strncmp(e->d_name, "netlist-", 8) != 0 || len < 4 || strcmp(e->d_name + len - 4, ".ini") != 0) continue;
        hasel_scene *s = scene_of(e->d_name);
        const double t_end = strstr(e->d_name, "switching") != NULL ? 60e-3 : s->t_end;
        free(s);
        check_books(e->d_name, t_end);
        ++n;
    }
    closedir(d);
    assert_true(n >= 6); /* the four original netlists and the two datasheet ones */
}

/* ---- (4) 80 fibres on one bus ---- */

static void test_eighty_fibres_on_a_bus(void **state)
{
    (void)state;
    enum { N = 80 };
    hasel_scene *s = scene_of("netlist-ideal-ramp.ini");
    char net[600];
    path_in(net, sizeof net, "bus.cir");
    size_t cap = 4096 + 40 * N, len = 0;
    char *text = malloc(cap);
    len += (size_t)snprintf(text + len, cap - len, "* 80 fibres on one bus\n.include hasel_fibre_standin.lib\n"
                                                     "Vdrv drv 0 PWL(0 0 10m 8k)\nRs drv bus 10k\n");
    for (int k = 0; k < N; ++k) len += (size_t)snprintf(text + len, cap - len, "Xf%02d bus 0 hasel_fibre\n", k);
    snprintf(text + len, cap - len, ".tran 20u 25m\n.end\n");
    hasel_test_write_file(net, text);
    free(text);
    hasel_model m;
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(&m, s, &err), HASEL_OK);
    hasel_cosim_options o = options_of(s, 25e-3, 25e-6);
    hasel_cosim_result *r = run(&m, net, &o);
    assert_int_equal(r->nfibres, N);

    /* The reference: one fibre of count 80 behind the same 10 kohm pulling the 80 fibres' loads (count
     * fibres pull one load, docs/scenes.md), no ngspice. With one load between them the peak strain
     * still agreed (both reach the stop) and the rest of the run did not: the final strain then
     * differs threefold. */
    hasel_scene *mono = malloc(sizeof *mono);
    assert_non_null(mono);
    *mono = *s;
    mono->drive_kind = HASEL_DRIVE_IDEAL;
    mono->design.fibre.voltage = 8000.0;
    mono->ramp = 10e-3;
    mono->hold = 1.0;
    mono->fall = 0.0;
    mono->series_resistance = 10e3;
    mono->count = N;
    assert_int_equal(hasel_effect_set(mono, "load", "force", N * hasel_effect_value(s, "load", "force"), &err), HASEL_OK);
    assert_int_equal(hasel_effect_set(mono, "load", "mass", N * hasel_effect_value(s, "load", "mass"), &err), HASEL_OK);
    hasel_model mm;
    assert_int_equal(hasel_model_assemble(&mm, mono, &err), HASEL_OK);
    hasel_transient_result *ref = hasel_transient_alloc();
    const hasel_transient_options to = {s->rtol, s->atol, 0.0, 25e-3, 11, 0.0};
    assert_int_equal(hasel_transient_run(&mm, &to, ref, &err), HASEL_OK);
    double lo = 1.0, hi = 0.0, dfin = 0.0, dv = 0.0;
    for (size_t i = 0; i < N; ++i) {
        const hasel_transient_result *f = r->fibre[i];
        lo = fmin(lo, f->max_strain);
        hi = fmax(hi, f->max_strain);
        dfin = fmax(dfin, fabs(f->final_strain - ref->final_strain) / ref->max_strain);
        dv = fmax(dv, fabs(f->samples[f->n - 1].voltage - ref->samples[ref->n - 1].voltage) / 8000.0);
    }
    /* The bus's lag at the end of the ramp: what makes the count matter. */
    const hasel_transient_result *f0 = r->fibre[0];
    double v_ramp = 0.0;
    for (size_t j = 0; j < f0->n && f0->samples[j].time <= 10e-3; ++j) v_ramp = f0->samples[j].voltage;
    hasel_cosim_books b;
    hasel_cosim_books_get(r, &b);
    print_message("80 fibres: max strain %.9g .. %.9g (monolithic count 80: %.9g), final strain %.6g (%.6g; %.1e of "
                  "the peak), final voltage %.1e of 8 kV apart; the bus %.0f V at the ramp's end; %zu points, %.2f s; "
                  "closure %.1e\n",
                  lo, hi, ref->max_strain, f0->final_strain, ref->final_strain, dfin, dv, v_ramp, r->npoints, r->wall_s,
                  b.closure_rel);
    assert_true(8000.0 - v_ramp > 100.0);
    assert_close(hi, lo, 1e-9, 0.0); /* identical fibres stay identical */
    assert_close(lo, ref->max_strain, 1e-4, 0.0);
    /* measured 2.2e-6 and 1.1e-6: the solvers' tolerances (rtol 1e-8, the coupling's 1 mrad) */
    assert_true(dfin < 1e-4);
    assert_true(dv < 1e-5);
    assert_close(b.closure_rel, 0.0, 0.0, 1e-3);
    hasel_transient_free(ref);
    hasel_cosim_free(r);
    free(mono);
    free(s);
}

/* ---- (5) convergence against the monolithic engine ---- */

static void test_convergence_order(void **state)
{
    (void)state;
    hasel_scene *s = scene_of("netlist-ideal-ramp.ini");
    hasel_model m;
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(&m, s, &err), HASEL_OK);
    double series;
    hasel_transient_result *ref = ideal_ramp_twin(s, &series);

    /* On a fixed grid: ngspice's truncation-error control is switched off (trtol 1e9) and its
     * Newton tolerances tightened, so the circuit step is the maximum step h and what remains is
     * the scheme's own error: the predictor, the linear voltage seen by the mechanics, the
     * trapezoids. The metric is the peak strain against the monolithic solution. */
    char net[600];
    path_in(net, sizeof net, "ramp-fixed-grid.cir");
    hasel_test_write_file(net, "* the ideal ramp on a fixed grid\n.include hasel_fibre_standin.lib\n"
                    "Vdrv drv 0 PWL(0 0 40m 8k 100m 8k 101m 0)\nRs drv fp 100k\nX1 fp 0 hasel_fibre rleak=1e20\n"
                    ".options reltol=1e-7 abstol=1e-15 vntol=1e-9 trtol=1e9\n.tran 20u 150m\n.end\n");
    const double steps[] = {200e-6, 100e-6, 50e-6};
    double e[3];
    for (int k = 0; k < 3; ++k) {
        hasel_cosim_options o = options_of(s, s->t_end, steps[k]);
        o.voltage_step = 0.0;
        hasel_cosim_result *r = run(&m, net, &o);
        e[k] = fabs(r->fibre[0]->max_strain - ref->max_strain) / ref->max_strain;
        print_message("max step %5.0f us: %6zu points, peak strain %.9g vs %.9g (%.2e), energy into the fibre %.2e, "
                      "coupling error %.2e rad\n",
                      1e6 * steps[k], r->npoints, r->fibre[0]->max_strain, ref->max_strain, e[k],
                      fabs(r->into_fibres - (ref->books.supply - series)) / (ref->books.supply - series),
                      r->coupling_error);
        hasel_cosim_free(r);
    }
    const double p1 = log2(e[0] / e[1]), p2 = log2(e[1] / e[2]);
    print_message("observed order of the peak strain in the step: %.2f, %.2f (docs/cosimulation.md)\n", p1, p2);
    /* The order is seen only above the floor the mechanics' rtol (1e-8) sets on the peak strain,
     * a few 1e-8: with the potential-flow liquid mass (heavier, so a smoother activation) the
     * scheme's error fell to that floor at every step here (9.8e-8, 4.3e-8, 4.7e-8), so the order
     * is asserted where the error is well above it and the accuracy everywhere. */
    const double floor_rel = 1e-7;
    if (e[1] > 3.0 * floor_rel) {
        assert_true(e[2] < e[1] && e[1] < e[0]);
        assert_true(p1 > 0.7 && p2 > 0.7);
    } else if (e[0] > 3.0 * floor_rel) {
        assert_true(e[1] < e[0] && p1 > 0.7);
    }
    for (int k = 0; k < 3; ++k) assert_close(e[k], 0.0, 0.0, 1e-5);
    hasel_transient_free(ref);
    free(s);
}

/* ---- (6) ngspice options from the caller ---- */

static void test_spice_options(void **state)
{
    (void)state;
    hasel_scene *s = scene_of("netlist-ideal-ramp.ini");
    hasel_model m;
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(&m, s, &err), HASEL_OK);
    static const char *const deck = "* the ideal ramp\n.include hasel_fibre_standin.lib\n"
                                    "Vdrv drv 0 PWL(0 0 40m 8k 100m 8k 101m 0)\nRs drv fp 100k\nX1 fp 0 hasel_fibre\n%s"
                                    ".tran 20u 150m\n.end\n";
    static const char *const opts = "reltol=1e-7 abstol=1e-15 vntol=1e-9 trtol=1e9";
    char inside[600], plain[600], text[600], line[128];
    path_in(inside, sizeof inside, "ramp-options-inside.cir");
    path_in(plain, sizeof plain, "ramp-plain.cir");
    snprintf(line, sizeof line, ".options %s\n", opts);
    snprintf(text, sizeof text, deck, line);
    hasel_test_write_file(inside, text);
    snprintf(text, sizeof text, deck, "");
    hasel_test_write_file(plain, text);
    hasel_cosim_options o = options_of(s, s->t_end, 100e-6);
    o.voltage_step = 0.0;
    hasel_cosim_result *a = run(&m, inside, &o), *c = run(&m, plain, &o);
    o.spice_options = opts;
    hasel_cosim_result *b = run(&m, plain, &o);
    print_message("accepted points: options in the netlist %zu, from the caller %zu, none %zu\n", a->npoints, b->npoints,
                  c->npoints);
    /* trtol 1e9 puts ngspice on the grid of the step cap: the same points, the same solution. */
    assert_int_equal(b->npoints, a->npoints);
    assert_true(c->npoints != a->npoints);
    assert_close(b->fibre[0]->max_strain, a->fibre[0]->max_strain, 1e-12, 0.0);
    assert_close(b->charge_delivered, a->charge_delivered, 1e-12, 0.0);
    hasel_cosim_free(a);
    hasel_cosim_free(b);
    hasel_cosim_free(c);
    /* Not an option assignment: a second card, a comment, an expression, nothing at all. */
    static const char *const bad[] = {"reltol=1e-3\n.control", "reltol=1e-3 ; x", "reltol={1e-3}", "reltol='1m'", ""};
    for (size_t k = 0; k < sizeof bad / sizeof *bad; ++k) {
        hasel_cosim_result *r = hasel_cosim_alloc();
        o.spice_options = bad[k];
        memset(&err, 0, sizeof err);
        assert_int_equal(hasel_cosim_run(&m, plain, &o, r, &err), HASEL_EINVAL);
        assert_non_null(strstr(err.message, "ngspice options"));
        hasel_cosim_free(r);
    }
    free(s);
}

HASEL_TEST_SCRATCH_MAIN(g_dir, "hasel-cosim-test",
                        cmocka_unit_test(test_ideal_ramp_matches_monolithic),
                        cmocka_unit_test(test_slim_matches_full),
                        cmocka_unit_test(test_fixed_angle_matches_ngspice_program),
                        cmocka_unit_test(test_motional_current),
                        cmocka_unit_test(test_books_every_netlist),
                        cmocka_unit_test(test_eighty_fibres_on_a_bus),
                        cmocka_unit_test(test_convergence_order),
                        cmocka_unit_test(test_spice_options))
