/* Benchmark: the optimiser. The cost of one evaluation (Eq. 11-14 on the paper optimum, each
 * capacitance model) and a whole search from a scene (default: the paper-scale quasi-static search,
 * tests/bench/optimize-paper-qs.ini; tests/bench/optimize-driver.ini for the driver and circuit
 * tiers), with the time in each tier, on however many ranks it is started with (mpirun -np K).
 * Prints figures; asserts nothing (docs/performance.md records them).
 * Usage: bench_optimize [SCENE] [repeats (0: the search only)] [searches (1)]: with several
 * searches, the smallest CPU time of them is printed too (on a shared machine the figure nearest an
 * idle one). Each rank's CPU time is its own plus that of its finished children: the driver and
 * circuit tiers run every ngspice co-simulation in a child process, which the process clock leaves out. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <time.h>

#include "analysis/optimize.h"
#include "optimize/distribute.h"

#include <gsl/gsl_errno.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* CPU seconds (user + system) of this process and of its finished children. */
static double cpu_self_children(double *children)
{
    struct rusage self, kids;
    getrusage(RUSAGE_SELF, &self);
    getrusage(RUSAGE_CHILDREN, &kids);
    *children = (double)(kids.ru_utime.tv_sec + kids.ru_stime.tv_sec) + 1e-6 * (double)(kids.ru_utime.tv_usec + kids.ru_stime.tv_usec);
    return (double)(self.ru_utime.tv_sec + self.ru_stime.tv_sec) + 1e-6 * (double)(self.ru_utime.tv_usec + self.ru_stime.tv_usec) +
           *children;
}

static int compare(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off();
    hasel_mpi_begin(&argc, &argv);
    const int root = hasel_mpi_rank() == 0;
    const char *scene = argc > 1 ? argv[1] : HASEL_SOURCE_DIR "/tests/bench/optimize-paper-qs.ini";
    const int repeats = argc > 2 ? atoi(argv[2]) : 5;
    hasel_error err = {0};
    if (root && repeats > 0) {
        /* One evaluation, per model: the median of repeats x 1000 evaluations of the paper optimum. */
        const struct { const hasel_capacitance_type *m; int prec; const char *label; } models[] = {
            {&hasel_capacitance_elliptic, HASEL_PREC_DOUBLE, "elliptic/double"},
            {&hasel_capacitance_elliptic, HASEL_PREC_APPROX, "elliptic/approx"},
            {&hasel_capacitance_parallel_plate, 0, "parallel-plate"},
        };
        const hasel_fibre f = hasel_fibre_default();
        printf("# one evaluation of the paper optimum (objective paper, 64 states above 5 %% strain and 64 below, "
               "24 model nodes)\n");
        printf("%-16s %12s\n", "model", "per_eval_us");
        for (size_t k = 0; k < sizeof models / sizeof models[0]; ++k) {
            hasel_cost_options o = hasel_cost_default_options();
            o.capacitance = models[k].m;
            o.precision = models[k].prec;
            hasel_cost_workspace *w = NULL;
            if (hasel_cost_alloc(&w, &o, 0.5, &err) != HASEL_OK) break;
            double t[32];
            hasel_cost_terms terms;
            for (int r = 0; r < repeats && r < 32; ++r) {
                const double t0 = now();
                for (int i = 0; i < 1000; ++i) hasel_cost_eval(w, &f, &terms, &err);
                t[r] = (now() - t0) / 1000;
            }
            qsort(t, (size_t)(repeats < 32 ? repeats : 32), sizeof *t, compare);
            printf("%-16s %12.2f\n", models[k].label, 1e6 * t[(repeats < 32 ? repeats : 32) / 2]);
            hasel_cost_free(w);
        }
    }
    hasel_scene *s = malloc(sizeof *s);
    int st = s ? hasel_scene_load(scene, s, &err) : HASEL_ENOMEM;
    hasel_optimize_result *r = st == HASEL_OK ? hasel_optimize_alloc(s) : NULL;
    if (st == HASEL_OK && r == NULL) st = HASEL_ENOMEM;
    const int searches = argc > 3 && atoi(argv[3]) > 1 ? atoi(argv[3]) : 1;
    double cpu_min = INFINITY, cpu = 0.0, kids = 0.0;
    for (int k = 0; k < searches && st == HASEL_OK; ++k) {
        if (k > 0) {
            hasel_optimize_free(r);
            if ((r = hasel_optimize_alloc(s)) == NULL) st = HASEL_ENOMEM;
        }
        double k0 = 0.0, k1 = 0.0;
        const double c0 = cpu_self_children(&k0);
        if (st == HASEL_OK) st = hasel_optimize_run(s, r, NULL, NULL, &err);
        cpu = cpu_self_children(&k1) - c0;
        kids = k1 - k0;
        if (cpu < cpu_min) cpu_min = cpu;
    }
    if (st == HASEL_OK && root) {
        printf("# whole search: %s\nranks %d, mu %d, lambda %d, generations %d, evaluations %zu, wall %.4f s, "
               "%.2f us per evaluation; best cost %.17g, %s\n",
               scene, r->ranks, s->optimize.mu, s->optimize.lambda, s->optimize.generations, r->evaluations, r->wall_s,
               1e6 * r->wall_s / (double)r->evaluations, r->best.terms.cost,
               r->best.terms.violation <= 0.0 ? "feasible" : "infeasible");
        printf("tiers: quasi-static %.4f s; driver %.4f s (%zu runs, %.2f ms each, characterisation %.4f s of it); "
               "circuit %.4f s (%zu runs, %.1f ms each)\n",
               r->quasistatic_s, r->driver_s, r->driver_evaluations,
               r->driver_evaluations ? 1e3 * (r->driver_s - r->characterise_s) / (double)r->driver_evaluations : 0.0,
               r->characterise_s, r->circuit_s, r->circuit_evaluations,
               r->circuit_evaluations ? 1e3 * r->circuit_s / (double)r->circuit_evaluations : 0.0);
    }
    /* Each rank's CPU time with its children's (the last search): with K dedicated cores the wall
     * time would be near the largest of these. */
    if (st == HASEL_OK)
        printf("rank %d: cpu %.4f s (%.4f s of it in co-simulation children), wall %.4f s\n", hasel_mpi_rank(), cpu, kids,
               r->wall_s);
    if (st == HASEL_OK && searches > 1) printf("rank %d: smallest cpu of %d searches %.4f s\n", hasel_mpi_rank(), searches, cpu_min);
    if (st != HASEL_OK && root) fprintf(stderr, "bench_optimize: %s\n", err.message);
    hasel_optimize_free(r);
    free(s);
    hasel_mpi_end();
    return st == HASEL_OK ? 0 : 1;
}
