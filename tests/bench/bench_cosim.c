/* Benchmark: what the circuit costs. N identical fibres (the paper's optimum, 1 N on 10 g each) on
 * one bus behind 10 kohm, ramped 0 -> 8 kV over 10 ms and held to 25 ms: once as a netlist in
 * ngspice with every fibre its own variable capacitor and its own mechanics (solve/cosim.c), once as
 * the ideal-source engine with one fibre of count N behind the same resistor pulling N loads (no
 * ngspice; count fibres pull one load, docs/scenes.md). For N = 1, 10, 80, 320: the median wall
 * time, the accepted circuit points, the set-up's share (a run of two circuit steps) and the agreement
 * of the peak and final strain (strain_diff, end_diff: relative to the peak); then the same bus through the reference path (hasel_cosim_options.reference: the engine
 * before the muscle-scale work), once each, for the ratio. Then the muscle of
 * examples/muscle-netlist.ini (spread, every fibre on its own 100 kohm channel, 60 ms, step cap
 * 25 us) at 1, 10, 80 and 320 fibres. Also each shipped netlist example once. Prints tables; asserts
 * nothing (docs/performance.md records the figures).
 * Usage: bench_cosim [repeats] [all | bus [N ...] | muscle [N ...]] ("all": the reference path at 320
 * fibres too, minutes; "bus", "muscle": those tables only, at the fibre counts given) */
#include <glob.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>

#include "analysis/bundle.h"
#include "analysis/muscle_circuit.h"
#include "effects/effect.h"
#include "scene/scene.h"
#include "solve/cosim.h"
#include "../testscene.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* CPU seconds of the finished children (each co-simulation runs in one): on a shared machine the
 * wall time measures the other builds too, the CPU time the work. */
static double cpu_children(void)
{
    struct rusage ru;
    getrusage(RUSAGE_CHILDREN, &ru);
    return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + 1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int write_bus(const char *path, int n)
{
    FILE *fp = fopen(path, "w");
    if (fp == NULL) return 1;
    fprintf(fp, "* %d fibres on one bus\n.include hasel_fibre_standin.lib\nVdrv drv 0 PWL(0 0 10m 8k)\n"
                "Rs drv bus 10k\n",
            n);
    for (int k = 0; k < n; ++k) fprintf(fp, "Xf%02d bus 0 hasel_fibre\n", k);
    fprintf(fp, ".tran 20u 25m\n.end\n");
    return fclose(fp) != 0;
}

static int load_scene(const char *name, hasel_scene *s)
{
    hasel_scene *loaded = hasel_test_example(name);
    if (loaded == NULL) return 1;
    *s = *loaded;
    free(loaded);
    return 0;
}

static int bus(int n, int repeats, int reference, const char *dir)
{
    hasel_scene *s = malloc(sizeof *s);
    if (s == NULL || load_scene("netlist-ideal-ramp.ini", s)) return 1;
    char net[600];
    snprintf(net, sizeof net, "%s/bus%d.cir", dir, n);
    if (write_bus(net, n)) return 1;
    hasel_model m, mm;
    hasel_error err = {0};
    hasel_scene mono = *s;
    mono.drive_kind = HASEL_DRIVE_IDEAL;
    mono.design.fibre.voltage = 8000.0;
    mono.ramp = 10e-3;
    mono.hold = 1.0;
    mono.fall = 0.0;
    mono.series_resistance = 10e3;
    mono.count = n;
    /* count fibres in parallel pull one load (docs/scenes.md): the netlist's fibres pull one each,
     * so the reference's load is n of them. */
    const double force = hasel_effect_value(s, "load", "force"), mass = hasel_effect_value(s, "load", "mass");
    if (hasel_effect_set(&mono, "load", "force", n * force, &err) || hasel_effect_set(&mono, "load", "mass", n * mass, &err) ||
        hasel_model_assemble(&m, s, &err) || hasel_model_assemble(&mm, &mono, &err)) {
        fprintf(stderr, "bench_cosim: %s\n", err.message);
        return 1;
    }
    double *tc = calloc((size_t)repeats, sizeof *tc), *ti = calloc((size_t)repeats, sizeof *ti);
    double *cpu = calloc((size_t)repeats, sizeof *cpu), *setup = calloc((size_t)repeats, sizeof *setup);
    double *marginal = calloc((size_t)repeats, sizeof *marginal);
    double strain_c = 0.0, strain_i = 0.0, end_c = 0.0, end_i = 0.0;
    size_t points = 0, setup_points = 0;
    long steps = 0;
    int fail = tc == NULL || ti == NULL || cpu == NULL || setup == NULL || marginal == NULL;
    for (int k = 0; k < repeats && !fail; ++k) {
        hasel_cosim_options o;
        hasel_cosim_options_from_scene(&o, s);
        o.max_step = 25e-6;
        o.reference = reference;
        o.sampled_fibres = 1; /* (fibre 0's peak strain is all this reads) */
        /* The set-up alone (netlist, child, load, index, the fibres' tables) and two circuit steps:
         * what every run pays once, whatever its length. */
        o.mech.t_end = 2 * o.max_step;
        hasel_cosim_result *r = hasel_cosim_alloc();
        double c0 = cpu_children();
        fail = r == NULL || hasel_cosim_run(&m, net, &o, r, &err) != HASEL_OK;
        setup[k] = cpu_children() - c0;
        if (!fail) setup_points = r->npoints;
        hasel_cosim_free(r);
        if (fail) break;
        o.mech.t_end = 25e-3;
        r = hasel_cosim_alloc();
        double t0 = now();
        c0 = cpu_children();
        fail = r == NULL || hasel_cosim_run(&m, net, &o, r, &err) != HASEL_OK;
        tc[k] = now() - t0;
        cpu[k] = cpu_children() - c0;
        if (!fail) {
            strain_c = r->fibre[0]->max_strain;
            end_c = r->fibre[0]->samples[r->fibre[0]->n - 1].strain;
            points = r->npoints;
            marginal[k] = (cpu[k] - setup[k]) / (double)(points - setup_points) / n;
        }
        hasel_cosim_free(r);
        const hasel_transient_options to = {s->rtol, s->atol, 0.0, 25e-3, 251, 0.0};
        hasel_transient_result *tr = hasel_transient_alloc();
        t0 = now();
        fail = fail || tr == NULL || hasel_transient_run(&mm, &to, tr, &err) != HASEL_OK;
        ti[k] = now() - t0;
        if (!fail) {
            strain_i = tr->max_strain;
            end_i = tr->samples[tr->n - 1].strain;
            steps = tr->stats.steps;
        }
        hasel_transient_free(tr);
    }
    if (fail) fprintf(stderr, "bench_cosim: %d fibres: %s\n", n, err.message);
    else {
        qsort(tc, (size_t)repeats, sizeof *tc, cmp_double);
        qsort(ti, (size_t)repeats, sizeof *ti, cmp_double);
        qsort(cpu, (size_t)repeats, sizeof *cpu, cmp_double);
        qsort(setup, (size_t)repeats, sizeof *setup, cmp_double);
        qsort(marginal, (size_t)repeats, sizeof *marginal, cmp_double);
        printf("%6d%s %12.3f %9.3f %9zu %12.1f %9.3f %12.2f %12.3f %8ld %10.1f %12.2e %12.2e\n", n, reference ? "ref" : "   ",
               tc[repeats / 2], cpu[repeats / 2], points, 1e6 * cpu[repeats / 2] / (double)points / n,
               setup[repeats / 2], 1e6 * marginal[repeats / 2], 1e3 * ti[repeats / 2], steps,
               tc[repeats / 2] / ti[repeats / 2], fabs(strain_c - strain_i) / strain_i, fabs(end_c - end_i) / strain_i);
    }
    free(tc);
    free(ti);
    free(cpu);
    free(setup);
    free(marginal);
    free(s);
    return fail;
}

/* What the confined child costs: the 1-fibre bus through hasel_cosim_run (fork, Landlock,
 * seccomp, the result as a blob) against hasel_cosim_run_here (the same work in this process). */
static int confinement(int repeats, const char *dir)
{
    hasel_scene *s = malloc(sizeof *s);
    if (s == NULL || load_scene("netlist-ideal-ramp.ini", s)) return 1;
    char net[600];
    snprintf(net, sizeof net, "%s/bus1.cir", dir);
    hasel_model m;
    hasel_error err = {0};
    int fail = write_bus(net, 1) || hasel_model_assemble(&m, s, &err) != HASEL_OK;
    const int n = 2 * repeats + 1;
    double *tc = calloc((size_t)n, sizeof *tc), *th = calloc((size_t)n, sizeof *th);
    fail = fail || tc == NULL || th == NULL;
    for (int k = 0; k < n && !fail; ++k) {
        hasel_cosim_options o;
        hasel_cosim_options_from_scene(&o, s);
        o.mech.t_end = 25e-3;
        o.max_step = 25e-6;
        for (int way = 0; way < 2 && !fail; ++way) {
            hasel_cosim_result *r = hasel_cosim_alloc();
            const double t0 = now();
            fail = r == NULL || (way == 0 ? hasel_cosim_run(&m, net, &o, r, &err) : hasel_cosim_run_here(&m, net, &o, r, &err)) != HASEL_OK;
            (way == 0 ? tc : th)[k] = now() - t0;
            hasel_cosim_free(r);
        }
    }
    if (fail) fprintf(stderr, "bench_cosim: confinement: %s\n", err.message);
    else {
        qsort(tc, (size_t)n, sizeof *tc, cmp_double);
        qsort(th, (size_t)n, sizeof *th, cmp_double);
        printf("%12.1f %12.1f %12.1f\n", 1e3 * tc[n / 2], 1e3 * th[n / 2], 1e3 * (tc[n / 2] - th[n / 2]));
    }
    free(tc);
    free(th);
    free(s);
    return fail;
}

/* The muscle of examples/muscle-netlist.ini with n fibres, each on its own channel of its bus. */
static int muscle(int n, const char *dir)
{
    char net[600];
    snprintf(net, sizeof net, "%s/muscle%d.cir", dir, n);
    FILE *fp = fopen(net, "w");
    if (fp == NULL) return 1;
    fprintf(fp, "* %d fibres, each on its own channel\n.include hasel_fibre_standin.lib\n"
                "Vdrv drv 0 PWL(0 0 20m 7.6k)\nRbus drv bus 1k\n", n);
    for (int k = 0; k < n; ++k) fprintf(fp, "R%03d bus f%03d 100k\nX%03d f%03d 0 hasel_fibre\n", k, k, k, k);
    fprintf(fp, ".tran 20u 60m\n.end\n");
    if (fclose(fp) != 0) return 1;
    hasel_scene *s = malloc(sizeof *s);
    if (s == NULL || load_scene("muscle-netlist.ini", s)) return 1;
    snprintf(s->netlist, sizeof s->netlist, "%s", net);
    s->trust_netlist = 1; /* (a folder of its own, outside the policy's roots) */
    s->muscle_fibres = n;
    hasel_error err = {0};
    hasel_bundle *b = hasel_bundle_alloc((size_t)n, s->muscle_pouches, s->capacitance, s->precision);
    hasel_cosim_result *r = hasel_cosim_alloc();
    const double c0 = cpu_children();
    int fail = b == NULL || r == NULL || hasel_bundle_draw(b, s, &err) != HASEL_OK ||
               hasel_muscle_circuit(b, s, r, &err) != HASEL_OK;
    const double cpu = cpu_children() - c0;
    if (fail) fprintf(stderr, "bench_cosim: muscle of %d fibres: %s\n", n, err.message);
    else {
        long steps = 0, rhs = 0, events = 0, restarts = 0;
        for (size_t i = 0; i < r->nfibres; ++i) {
            steps += r->fibre[i]->stats.steps;
            rhs += r->fibre[i]->stats.rhs_evals;
            events += r->fibre[i]->stats.events;
            /* (fibres integrated together count their group's restarts each: the most is a group's) */
            if (r->fibre[i]->stats.restarts > restarts) restarts = r->fibre[i]->stats.restarts;
        }
        printf("%6d %10.3f %9.3f %9zu %12lu %12.1f %10.2f %10.2f %8ld %9ld\n", n, r->wall_s, cpu, r->npoints,
               r->source_calls, 1e6 * cpu / (double)r->npoints / n, (double)steps / (double)r->npoints / n,
               (double)rhs / (double)r->npoints / n, events, restarts);
    }
    hasel_cosim_free(r);
    hasel_bundle_free(b);
    free(s);
    return fail;
}

static int example(const char *name)
{
    hasel_scene *s = malloc(sizeof *s);
    if (s == NULL || load_scene(name, s)) return 1;
    hasel_model m;
    hasel_error err = {0};
    int fail = hasel_model_assemble(&m, s, &err) != HASEL_OK;
    hasel_cosim_result *r = hasel_cosim_alloc();
    hasel_cosim_options o;
    hasel_cosim_options_from_scene(&o, s);
    fail = fail || r == NULL || hasel_cosim_run(&m, s->netlist, &o, r, &err) != HASEL_OK;
    if (fail) fprintf(stderr, "bench_cosim: %s: %s\n", name, err.message);
    else
        printf("%-34s %10.3f %9zu %9lu %12.1f %10.5f\n", name, r->wall_s, r->npoints, r->rejected,
               1e6 * r->wall_s / (double)r->npoints, r->fibre[0]->max_strain);
    hasel_cosim_free(r);
    free(s);
    return fail;
}

/* Usage: bench_cosim [repeats] [all | bus [N ...] | muscle [N ...]]: "bus" the bus tables only,
 * "muscle" the muscle rows only; with fibre counts, only those (default 1 10 80 320, and the bus's
 * reference path at 1, 10, 80). */
int main(int argc, char **argv)
{
    gsl_set_error_handler_off();
    const int repeats = argc > 1 ? atoi(argv[1]) : 3;
    const char *what = argc > 2 ? argv[2] : "";
    const int all = strcmp(what, "all") == 0, only_bus = strcmp(what, "bus") == 0,
              only_muscle = strcmp(what, "muscle") == 0;
    if (repeats < 1 || (what[0] != '\0' && !all && !only_bus && !only_muscle)) {
        fprintf(stderr, "usage: bench_cosim [repeats >= 1] [all | bus [fibres ...] | muscle [fibres ...]]\n");
        return 2;
    }
    char dir[] = "/tmp/hasel-bench-XXXXXX";
    if (mkdtemp(dir) == NULL) return 1;
    char cmd[700];
    snprintf(cmd, sizeof cmd, "cp '%s/netlists/hasel_fibre_standin.lib' '%s/'", HASEL_SOURCE_DIR, dir);
    if (system(cmd) != 0) return 1;
    int fails = 0;
    const int ns[] = {1, 10, 80, 320};
    if (!only_muscle) {
        printf("# N fibres on a bus, 10 ms ramp to 8 kV, 25 ms; circuit step cap 25 us; median of %d\n", repeats);
        printf("# us/pt/fibre from the child's CPU time (the wall time on a shared machine carries the others' load);\n"
               "# setup_s: the CPU time of the same run stopped after two circuit steps; marginal: us/pt/fibre without it\n");
        printf("%9s %12s %9s %9s %12s %9s %12s %12s %8s %10s %12s %12s\n", "fibres", "cosim_s", "cpu_s", "points",
               "us/pt/fibre", "setup_s", "marginal", "ideal_ms", "steps", "ratio", "strain_diff", "end_diff");
        if (only_bus && argc > 3)
            for (int k = 3; k < argc; ++k) fails += bus(atoi(argv[k]), repeats, 0, dir);
        else {
            for (size_t i = 0; i < 4; ++i) fails += bus(ns[i], repeats, 0, dir);
            for (size_t i = 0; i < (all ? 4u : 3u); ++i) fails += bus(ns[i], 1, 1, dir);
        }
    }
    if (!only_bus) {
        printf("\n# the muscle of examples/muscle-netlist.ini, 60 ms, step cap 25 us, one run each\n");
        printf("%6s %10s %9s %9s %12s %12s %10s %10s %8s %9s\n", "fibres", "cosim_s", "cpu_s", "points", "source_calls",
               "us/pt/fibre", "steps/pt/f", "rhs/pt/f", "events", "restarts");
        if (only_muscle && argc > 3)
            for (int k = 3; k < argc; ++k) fails += muscle(atoi(argv[k]), dir);
        else
            for (size_t i = 0; i < 4; ++i) fails += muscle(ns[i], dir);
    }
    if (!only_bus && !only_muscle) {
        printf("\n# the confined child: 1 fibre, 25 ms, median of %d\n", 2 * repeats + 1);
        printf("%12s %12s %12s\n", "confined_ms", "in_proc_ms", "cost_ms");
        fails += confinement(repeats, dir);
        printf("\n# shipped examples, one run each (defaults: circuit step cap t_end / 10000)\n");
        printf("%-34s %10s %9s %9s %12s %10s\n", "example", "wall_s", "points", "rejected", "us/point", "max_strain");
        /* Every examples/netlist-*.ini, found in the folder (a new one is benchmarked too). */
        glob_t g;
        if (glob(HASEL_SOURCE_DIR "/examples/netlist-*.ini", 0, NULL, &g) != 0) fails++;
        else {
            for (size_t i = 0; i < g.gl_pathc; ++i) fails += example(strrchr(g.gl_pathv[i], '/') + 1);
            globfree(&g);
        }
    }
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0) fails++;
    return fails ? 1 : 0;
}
