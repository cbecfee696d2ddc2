/* The evolution strategy against problems with known optima: a shifted sphere (minimum 0 at a
 * known point), a linear cost whose optimum is a bound, a constrained linear cost whose optimum
 * is the constraint's boundary; the step sizes' self-adaptation (they shrink as a sphere's
 * population converges); the Latin hypercube of the initial population; reproducibility as a
 * property (same seed, same candidates; another seed, others); option and input errors. */
#include "testutil.h"

#include <stdlib.h>
#include <string.h>

#include "optimize/es.h"

typedef double (*cost_fn)(const double *x, size_t n, double *violation);

static double sphere(const double *x, size_t n, double *violation)
{
    double s = 0.0;
    for (size_t i = 0; i < n; ++i) s += (x[i] - 0.3 * (double)(i + 1)) * (x[i] - 0.3 * (double)(i + 1));
    *violation = 0.0;
    return s;
}

/* Minimise x0 subject to x0 >= 0.7: the optimum is x0 = 0.7 exactly. */
static double constrained(const double *x, size_t n, double *violation)
{
    (void)n;
    *violation = x[0] < 0.7 ? 0.7 - x[0] : 0.0;
    return x[0];
}

/* Maximise x0 on [-1, 2]: the optimum is the upper bound. */
static double toward_bound(const double *x, size_t n, double *violation)
{
    (void)n;
    *violation = 0.0;
    return -x[0];
}

/* A flat cost: selection is blind, so where the candidates go is the mutation's and the bounds' doing. */
static double flat(const double *x, size_t n, double *violation)
{
    (void)x;
    (void)n;
    *violation = 0.0;
    return 1.0;
}

/* Runs gens generations; checks every candidate lies inside the bounds. */
static hasel_es *run(const hasel_es_options *o, cost_fn f, size_t gens)
{
    hasel_es *es = NULL;
    assert_int_equal(hasel_es_alloc(&es, o, NULL), HASEL_OK);
    double cost[2048], viol[2048];
    for (size_t g = 0; g <= gens; ++g) {
        const double *x;
        size_t n;
        hasel_es_ask(es, &x, &n);
        assert_true(n <= 2048);
        for (size_t k = 0; k < n; ++k) {
            for (size_t i = 0; i < o->dim; ++i) assert_true(x[k * o->dim + i] >= o->lower[i] && x[k * o->dim + i] <= o->upper[i]);
            cost[k] = f(x + k * o->dim, o->dim, &viol[k]);
        }
        assert_int_equal(hasel_es_tell(es, cost, viol, NULL), HASEL_OK);
    }
    assert_int_equal(hasel_es_generation(es), gens);
    return es;
}

static hasel_es_options options(size_t dim, double lo, double hi, size_t mu, size_t lambda)
{
    hasel_es_options o = hasel_es_default_options(dim);
    for (size_t i = 0; i < dim; ++i) {
        o.lower[i] = lo;
        o.upper[i] = hi;
    }
    o.mu = mu;
    o.lambda = lambda;
    return o;
}

static void test_sphere_converges_and_steps_shrink(void **state)
{
    (void)state;
    const int selections[] = {HASEL_ES_PLUS, HASEL_ES_COMMA};
    const int recombinations[] = {HASEL_ES_DISCRETE, HASEL_ES_INTERMEDIATE};
    for (int s = 0; s < 2; ++s)
        for (int r = 0; r < 2; ++r) {
            hasel_es_options o = options(4, -2.0, 3.0, 15, 60);
            o.selection = selections[s];
            o.recombination = recombinations[r];
            hasel_es *es = run(&o, sphere, 250);
            size_t n;
            const hasel_es_individual *pop = hasel_es_population(es, &n);
            assert_int_equal(n, 15);
            /* Minimum 0 at x_i = 0.3 (i + 1). */
            assert_close(pop[0].cost, 0.0, 0.0, 1e-10);
            for (size_t i = 0; i < 4; ++i) assert_close(pop[0].x[i], 0.3 * (double)(i + 1), 0.0, 1e-5);
            /* Self-adaptation: the step sizes followed the shrinking distance to the optimum. */
            for (size_t i = 0; i < 4; ++i) assert_true(pop[0].sigma[i] < 1e-3 * o.sigma_init);
            for (size_t k = 1; k < n; ++k) assert_true(hasel_es_compare(&pop[k - 1], &pop[k]) <= 0); /* sorted */
            hasel_es_free(es);
        }
}

static void test_bound_and_constraint_optima(void **state)
{
    (void)state;
    hasel_es_options o = options(2, -1.0, 2.0, 10, 30);
    o.sigma_init = 1.0; /* steps of the whole range: reflection must keep every candidate inside */
    hasel_es *es = run(&o, toward_bound, 150);
    size_t n;
    const hasel_es_individual *pop = hasel_es_population(es, &n);
    assert_close(pop[0].x[0], 2.0, 0.0, 1e-6);
    hasel_es_free(es);

    /* Reflection, not clipping: with steps of the whole range no candidate lands exactly on a bound
     * (a clipped one would, about a third of the time for each coordinate). */
    o = options(2, -1.0, 2.0, 10, 50);
    o.sigma_init = 1.0;
    assert_int_equal(hasel_es_alloc(&es, &o, NULL), HASEL_OK);
    double cost[50], viol[50];
    size_t on_bound = 0, total = 0;
    for (int g = 0; g < 20; ++g) {
        const double *x;
        hasel_es_ask(es, &x, &n);
        for (size_t k = 0; k < n; ++k) {
            cost[k] = flat(x + 2 * k, 2, &viol[k]);
            for (size_t i = 0; i < 2; ++i) on_bound += x[2 * k + i] == -1.0 || x[2 * k + i] == 2.0;
            total += 2;
        }
        assert_int_equal(hasel_es_tell(es, cost, viol, NULL), HASEL_OK);
    }
    assert_true(total > 1000);
    assert_int_equal(on_bound, 0);
    hasel_es_free(es);

    o = options(1, 0.0, 1.0, 10, 30);
    es = run(&o, constrained, 150);
    pop = hasel_es_population(es, &n);
    assert_true(pop[0].violation == 0.0);
    assert_close(pop[0].x[0], 0.7, 0.0, 1e-6);
    hasel_es_free(es);
}

static void test_feasibility_rules(void **state)
{
    (void)state;
    const hasel_es_individual feasible_bad = {.cost = 5.0}, feasible_good = {.cost = 1.0};
    const hasel_es_individual slightly = {.cost = -10.0, .violation = 0.1}, badly = {.cost = -20.0, .violation = 2.0};
    assert_true(hasel_es_compare(&feasible_good, &feasible_bad) < 0);
    assert_true(hasel_es_compare(&feasible_bad, &slightly) < 0); /* any feasible beats any infeasible */
    assert_true(hasel_es_compare(&slightly, &badly) < 0);        /* then the violation decides */
    assert_true(hasel_es_compare(&feasible_good, &feasible_good) == 0);
}

static void test_latin_hypercube(void **state)
{
    (void)state;
    hasel_es_options o = options(3, 10.0, 20.0, 50, 10);
    o.lower[2] = -1.0;
    o.upper[2] = 0.0;
    hasel_es *es = NULL;
    assert_int_equal(hasel_es_alloc(&es, &o, NULL), HASEL_OK);
    const double *x;
    size_t n;
    hasel_es_ask(es, &x, &n);
    assert_int_equal(n, 50);
    for (size_t i = 0; i < 3; ++i) {
        int count[50] = {0};
        for (size_t k = 0; k < n; ++k) {
            const double u = (x[k * 3 + i] - o.lower[i]) / (o.upper[i] - o.lower[i]);
            int stratum = (int)(u * 50);
            assert_true(stratum >= 0 && stratum < 50);
            ++count[stratum];
        }
        for (int j = 0; j < 50; ++j) assert_int_equal(count[j], 1); /* one member in each stratum */
    }
    hasel_es_free(es);
}

static void test_reproducible_by_seed(void **state)
{
    (void)state;
    hasel_es_options o = options(2, 0.0, 1.0, 8, 16);
    hasel_es *a = run(&o, sphere, 20), *b = run(&o, sphere, 20);
    o.seed = 2;
    hasel_es *c = run(&o, sphere, 20);
    const double *xa, *xb, *xc;
    size_t na, nb, nc;
    hasel_es_ask(a, &xa, &na);
    hasel_es_ask(b, &xb, &nb);
    hasel_es_ask(c, &xc, &nc);
    assert_int_equal(na, nb);
    assert_memory_equal(xa, xb, na * 2 * sizeof(double));
    assert_memory_not_equal(xa, xc, na * 2 * sizeof(double));
    /* Asking twice without a tell gives the same candidates. */
    const double *again;
    hasel_es_ask(a, &again, &na);
    assert_ptr_equal(again, xa);
    hasel_es_free(a);
    hasel_es_free(b);
    hasel_es_free(c);
}

static void test_errors(void **state)
{
    (void)state;
    hasel_es *es = NULL;
    hasel_error err = {0};
    hasel_es_options o = options(2, 0.0, 1.0, 10, 5);
    o.selection = HASEL_ES_COMMA;
    assert_int_equal(hasel_es_alloc(&es, &o, &err), HASEL_EINVAL);
    assert_non_null(strstr(err.message, "lambda >= mu"));
    assert_null(es);
    o = options(2, 1.0, 1.0, 10, 5);
    assert_int_equal(hasel_es_alloc(&es, &o, NULL), HASEL_EINVAL);
    o = options(0, 0.0, 1.0, 10, 5);
    assert_int_equal(hasel_es_alloc(&es, &o, NULL), HASEL_EINVAL);
    o = options(2, 0.0, 1.0, 1, 5);
    assert_int_equal(hasel_es_alloc(&es, &o, NULL), HASEL_EINVAL);
    o = options(2, 0.0, 1.0, 3, 5);
    o.sigma_min = 0.5;
    o.sigma_init = 0.1;
    assert_int_equal(hasel_es_alloc(&es, &o, NULL), HASEL_EINVAL);
    o.sigma_min = 1e-6;
    assert_int_equal(hasel_es_alloc(&es, &o, NULL), HASEL_OK);
    double cost[3] = {1, NAN, 2}, viol[3] = {0, 0, 0};
    hasel_error_clear(&err);
    assert_int_equal(hasel_es_tell(es, cost, viol, &err), HASEL_EINVAL);
    assert_non_null(strstr(err.message, "candidate 1"));
    hasel_es_free(es);
}

HASEL_TEST_MAIN(
    cmocka_unit_test(test_sphere_converges_and_steps_shrink), cmocka_unit_test(test_bound_and_constraint_optima),
    cmocka_unit_test(test_feasibility_rules), cmocka_unit_test(test_latin_hypercube),
    cmocka_unit_test(test_reproducible_by_seed), cmocka_unit_test(test_errors))
