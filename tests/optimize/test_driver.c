/* The driver tier (analysis/optimize_driver.h). The reduced driver of netlists/ideal-ramp.cir against the
 * netlist's own parameters: its Thevenin resistance is the 100 kohm of Rs (1e-6) and its
 * waveform the PWL source (0 -> vmax over 40 ms, 60 ms hold, 1 ms fall, to 1e-4 of vmax). Then a
 * candidate on the reduced driver against the same candidate through the full netlist (ngspice
 * co-simulation): the accuracy the docs state for the driver tier; and the same on a driver that
 * limits its current (netlists/hv-dcdc-optocoupler.cir). */
#include "testutil.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "analysis/optimize.h"
#include "analysis/optimize_circuit.h"
#include "analysis/optimize_driver.h"

#define SCENE HASEL_SOURCE_DIR "/tests/scenes/optimize-driver.ini"

static hasel_scene *load(void)
{
    hasel_scene *s = malloc(sizeof *s);
    hasel_error err = {0};
    int st = hasel_scene_load(SCENE, s, &err);
    if (st != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(st, HASEL_OK);
    return s;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void test_reduced_driver_of_ideal_ramp(void **state)
{
    (void)state;
    hasel_scene *s = load();
    hasel_driver *d = NULL;
    hasel_error err = {0};
    int st = hasel_driver_alloc(&d, s, 2, 4000.0, 6000.0, &err);
    if (st != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(st, HASEL_OK);
    size_t n = 0;
    const hasel_driver_level *L = hasel_driver_levels(d, &n);
    assert_int_equal(n, 2);
    for (size_t i = 0; i < n; ++i) {
        assert_close(L[i].resistance, 100e3, 1e-6, 0.0);
        assert_true(L[i].c_high > 2.0 * L[i].c_low); /* two loads far enough apart to separate R */
        /* No limit where the driver has none (a found one would hold a candidate that draws more
         * than the loads to their largest current), and the plain fit replays the loads to within
         * its own integration's error (implicit Euler at 1/8 of the grid step). */
        assert_true(L[i].current_limit[0] == 0.0 && L[i].current_limit[1] == 0.0);
        assert_true(L[i].fit_error < 1e-3);
        assert_close(L[i].return_share, 1.0, 1e-6, 0.0); /* the fibre's charge returns into Vdrv */
        assert_close(L[i].quiescent_energy, 0.0, 0.0, 1e-9); /* and Vdrv feeds nothing else */
        const double dt = s->t_end / (HASEL_DRIVER_GRID - 1);
        for (size_t k = 0; k < HASEL_DRIVER_GRID; ++k) {
            const double t = (double)k * dt;
            /* The netlist's PWL source: 0 -> V over 40 ms, hold to 100 ms, 0 at 101 ms. */
            const double v = t <= 40e-3 ? L[i].voltage * t / 40e-3
                             : t <= 100e-3 ? L[i].voltage
                             : t <= 101e-3 ? L[i].voltage * (101e-3 - t) / 1e-3 : 0.0;
            assert_close(L[i].vth[k], v, 0.0, 1e-4 * L[i].voltage);
        }
    }
    /* Between the levels: the waveform scaled to the candidate's voltage, found to be a trapezoid. */
    hasel_driver_input *in = malloc(sizeof *in);
    hasel_driver_input_at(d, 5000.0, in);
    assert_true(in->trapezoid);
    assert_close(in->shape.voltage, 5000.0, 1e-6, 0.0);
    assert_close(in->shape.ramp, 40e-3, 1e-4, 0.0);
    assert_close(in->shape.ramp + in->shape.hold, 100e-3, 1e-4, 0.0);
    assert_close(in->shape.fall, 1e-3, 2e-2, 0.0);
    free(in);
    hasel_driver_free(d);
    free(s);
}

/* A candidate (the paper's design at 6 kV, 1 N on 10 g) on the reduced driver and through the
 * netlist: peak current and supply energy to 1 %, largest strain to 1 %, charge time to 2 %,
 * margins to 1 %. The reduced driver is exact for this netlist (an ideal source behind Rs); what
 * differs is the engines: the transient's samples against the co-simulation's accepted points. */
static void test_candidate_against_netlist(void **state)
{
    (void)state;
    hasel_scene *s = load();
    hasel_driver *d = NULL;
    assert_int_equal(hasel_driver_alloc(&d, s, 1, 6000.0, 6000.0, NULL), HASEL_OK);
    hasel_fibre f = s->design.fibre;
    f.voltage = 6000.0;
    const hasel_cost_options co = hasel_optimize_cost_options(s);
    hasel_cost_workspace *w = NULL;
    assert_int_equal(hasel_cost_alloc(&w, &co, 0.5, NULL), HASEL_OK);
    hasel_cost_terms t;
    assert_int_equal(hasel_cost_eval(w, &f, &t, NULL), HASEL_OK);
    assert_true(t.load_strain > 0.05);
    hasel_dynamic_figures a, b;
    hasel_error err = {0};
    const double t0 = now();
    int st = hasel_driver_eval(d, s, &f, t.load_strain, &a, &err);
    const double t1 = now();
    if (st != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(st, HASEL_OK);
    st = hasel_circuit_eval(s, &f, t.load_strain, &b, &err);
    const double t2 = now();
    if (st != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(st, HASEL_OK);
    print_message("driver tier %.1f ms, netlist %.1f ms; peak current %.6g / %.6g A, charge time %.6g / %.6g s, "
                  "supply %.6g / %.6g J, strain %.6g / %.6g\n",
                  1e3 * (t1 - t0), 1e3 * (t2 - t1), a.peak_current, b.peak_current, a.charge_time, b.charge_time,
                  a.supply_energy, b.supply_energy, a.run_strain, b.run_strain);
    assert_close(a.peak_current, b.peak_current, 1e-2, 0.0);
    assert_close(a.peak_power, b.peak_power, 2e-2, 0.0);
    assert_close(a.supply_energy, b.supply_energy, 1e-2, 0.0);
    assert_close(a.run_strain, b.run_strain, 1e-2, 0.0);
    assert_close(a.charge_time, b.charge_time, 2e-2, 0.0);
    assert_close(a.film_margin, b.film_margin, 1e-2, 0.0);
    assert_close(a.air_margin, b.air_margin, 1e-2, 0.0);
    hasel_cost_free(w);
    hasel_driver_free(d);
    free(s);
}

#define SCENE_HV HASEL_SOURCE_DIR "/tests/scenes/optimize-driver-hv.ini"

/* A current-limited driver, netlists/hv-dcdc-optocoupler.cir at 7.6 kV: its module and its
 * optocouplers hold the fibre's current to about 100 uA charging and discharging, and its charge
 * optocoupler opens at 100 ms. The reduced driver must find both limits and fit to 5 % (the
 * warning's threshold); then three widths (the charge a candidate draws, 0.6-1.4 times the
 * scene's) on the reduced driver against the same designs through the netlist: peak current to
 * 5 % (the saturating source's limit is the fit's, within a few % of the largest current a load drew),
 * charge time to 90 % of the stroke under load to 10 %, supply energy to 10 % (the driver's own
 * consumption, about half of its supply here, booked from the loads), peak power into the fibre
 * to 15 % (docs/optimisation.md). */
static void test_current_limited_driver(void **state)
{
    (void)state;
    hasel_scene *s = malloc(sizeof *s);
    hasel_error err = {0};
    int st = hasel_scene_load(SCENE_HV, s, &err);
    if (st != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(st, HASEL_OK);
    hasel_driver *d = NULL;
    st = hasel_driver_alloc(&d, s, 1, 7600.0, 7600.0, &err);
    if (st != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(st, HASEL_OK);
    size_t n = 0;
    const hasel_driver_level *L = hasel_driver_levels(d, &n);
    print_message("fit: R %.4g ohm, limits %.4g / %.4g A, fit error %.4g, quiescent %.4g J, share %.3g\n", L->resistance,
                  L->current_limit[0], L->current_limit[1], L->fit_error, L->quiescent_energy, L->return_share);
    assert_true(L->fit_error < HASEL_DRIVER_FIT_WARN);
    /* The netlist's ilim and ion are 100 uA. */
    assert_close(L->current_limit[0], 100e-6, 0.1, 0.0);
    assert_close(L->current_limit[1], 100e-6, 0.1, 0.0);
    const hasel_cost_options co = hasel_optimize_cost_options(s);
    hasel_cost_workspace *w = NULL;
    assert_int_equal(hasel_cost_alloc(&w, &co, 0.5, NULL), HASEL_OK);
    static const double widths[] = {50e-3, 80e-3, 110e-3};
    for (size_t j = 0; j < sizeof widths / sizeof widths[0]; ++j) {
        hasel_fibre f = s->design.fibre;
        f.width = widths[j];
        hasel_cost_terms t;
        assert_int_equal(hasel_cost_eval(w, &f, &t, NULL), HASEL_OK);
        hasel_dynamic_figures a, b;
        st = hasel_driver_eval(d, s, &f, t.load_strain, &a, &err);
        if (st == HASEL_OK) st = hasel_circuit_eval(s, &f, t.load_strain, &b, &err);
        if (st != HASEL_OK) print_error("%s\n", err.message);
        assert_int_equal(st, HASEL_OK);
        print_message("width %.0f mm: peak current %.6g / %.6g A, charge time %.6g / %.6g s, supply %.6g / %.6g J, "
                      "peak power %.6g / %.6g W\n",
                      1e3 * widths[j], a.peak_current, b.peak_current, a.charge_time, b.charge_time, a.supply_energy,
                      b.supply_energy, a.peak_power, b.peak_power);
        assert_close(a.peak_current, b.peak_current, 5e-2, 0.0);
        assert_close(a.charge_time, b.charge_time, 0.1, 0.0);
        assert_close(a.supply_energy, b.supply_energy, 0.1, 0.0);
        assert_close(a.peak_power, b.peak_power, 0.15, 0.0);
    }
    hasel_cost_free(w);
    hasel_driver_free(d);
    free(s);
}

HASEL_TEST_MAIN(cmocka_unit_test(test_reduced_driver_of_ideal_ramp), cmocka_unit_test(test_candidate_against_netlist),
                cmocka_unit_test(test_current_limited_driver))
