/* Benchmark: the cost of one full quasi-static curve per state, for each capacitance model and
 * elliptic-integral precision. Prints figures; asserts nothing (docs/performance.md records them). */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "analysis/curve.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv)
{
    size_t points = argc > 1 ? (size_t)strtoul(argv[1], NULL, 10) : 1001;
    int repeats = argc > 2 ? atoi(argv[2]) : 20;
    if (points < 2 || repeats < 1) {
        fprintf(stderr, "usage: bench_curve [points >= 2] [repeats >= 1]\n");
        return 2;
    }
    hasel_fibre f = hasel_fibre_default();
    hasel_pouch p;
    hasel_error err = {0};
    if (hasel_pouch_init(&p, &f, &err) != HASEL_OK) {
        fprintf(stderr, "bench_curve: %s\n", err.message);
        return 1;
    }
    hasel_curve *c = hasel_curve_alloc(points);
    const struct { const hasel_capacitance_type *m; int prec; const char *label; } runs[] = {
        {&hasel_capacitance_parallel_plate, 0, "parallel-plate"},
        {&hasel_capacitance_elliptic, HASEL_PREC_DOUBLE, "elliptic/double"},
        {&hasel_capacitance_elliptic, HASEL_PREC_SINGLE, "elliptic/single"},
        {&hasel_capacitance_elliptic, HASEL_PREC_APPROX, "elliptic/approx"},
    };
    printf("# design: paper optimum; %zu states per curve; median of %d repeats\n", points, repeats);
    printf("%-16s %14s %14s %16s\n", "model", "curve_s", "per_state_us", "eval_only_ns");
    for (size_t r = 0; r < sizeof runs / sizeof runs[0]; ++r) {
        double *t = malloc(repeats * sizeof *t), *te = malloc(repeats * sizeof *te);
        for (int k = 0; k < repeats; ++k) {
            hasel_curve_summary s;
            double t0 = now();
            if (hasel_curve_compute(c, &s, &p, runs[r].m, runs[r].prec, &err) != HASEL_OK) {
                fprintf(stderr, "bench_curve: %s\n", err.message);
                return 1;
            }
            t[k] = now() - t0;
            /* The model evaluation alone, without the energy search the summary runs. */
            t0 = now();
            volatile double sink = 0;
            for (size_t i = 0; i < points; ++i) {
                hasel_capacitance_value v;
                runs[r].m->eval(&p, f.alpha0 + (p.alpha_end - f.alpha0) * i / (points - 1.0), runs[r].prec, &v, NULL);
                sink += v.dcapacitance;
            }
            te[k] = now() - t0;
        }
        /* median by insertion sort: repeats are few */
        for (int a = 1; a < repeats; ++a)
            for (int b = a; b > 0 && t[b] < t[b - 1]; --b) { double x = t[b]; t[b] = t[b - 1]; t[b - 1] = x; }
        for (int a = 1; a < repeats; ++a)
            for (int b = a; b > 0 && te[b] < te[b - 1]; --b) { double x = te[b]; te[b] = te[b - 1]; te[b - 1] = x; }
        printf("%-16s %14.6f %14.3f %16.1f\n", runs[r].label, t[repeats / 2], 1e6 * t[repeats / 2] / points,
               1e9 * te[repeats / 2] / points);
        free(t);
        free(te);
    }
    hasel_curve_free(c);
    return 0;
}
