/* Discrete Frechet distance: hand-worked cases, metric properties, bounds by the endpoint and
 * Hausdorff distances, and agreement with a separate full-table recursive implementation (to
 * rounding with hypot, bit for bit on squared distances). */
#include "testutil.h"

#include <stdlib.h>
#include <string.h>

#include "muscle/frechet.h"

static double frechet(const double *px, const double *py, size_t n, const double *qx, const double *qy, size_t m)
{
    hasel_frechet_workspace *w = hasel_frechet_alloc(m);
    double d = -1;
    assert_int_equal(hasel_frechet_distance(w, px, py, n, qx, qy, m, &d, NULL), HASEL_OK);
    hasel_frechet_free(w);
    return d;
}

static void test_hand_cases(void **state)
{
    (void)state;
    const double px[] = {0, 1, 2}, py[] = {0, 0, 0};
    const double qx[] = {0, 2}, qy[] = {1, 1};
    /* p1 = (1,0) must couple with (0,1) or (2,1): sqrt(2). */
    assert_close(frechet(px, py, 3, qx, qy, 2), sqrt(2.0), 1e-15, 0.0);
    /* A curve and itself reversed: endpoints couple across, distance = length 1. */
    const double ax[] = {0, 1}, ay[] = {0, 0}, bx[] = {1, 0}, by[] = {0, 0};
    assert_close(frechet(ax, ay, 2, bx, by, 2), 1.0, 1e-15, 0.0);
    /* Parallel lines 0.5 apart with the same sampling. */
    const double cy[] = {0.5, 0.5, 0.5};
    assert_close(frechet(px, py, 3, px, cy, 3), 0.5, 1e-15, 0.0);
    /* Single points: their distance. */
    const double s1x[] = {3}, s1y[] = {4}, s2x[] = {0}, s2y[] = {0};
    assert_close(frechet(s1x, s1y, 1, s2x, s2y, 1), 5.0, 1e-15, 0.0);
}

/* Full-table recursion of Eiter and Mannila's definition, memoised: a separate implementation. */
static double ref_c(double *memo, size_t m, const double *px, const double *py, const double *qx, const double *qy,
                    size_t i, size_t j)
{
    double *slot = &memo[i * m + j];
    if (*slot >= 0) return *slot;
    double d = hypot(px[i] - qx[j], py[i] - qy[j]), r;
    if (i == 0 && j == 0) r = d;
    else if (i == 0) r = fmax(ref_c(memo, m, px, py, qx, qy, 0, j - 1), d);
    else if (j == 0) r = fmax(ref_c(memo, m, px, py, qx, qy, i - 1, 0), d);
    else
        r = fmax(fmin(fmin(ref_c(memo, m, px, py, qx, qy, i - 1, j), ref_c(memo, m, px, py, qx, qy, i - 1, j - 1)),
                      ref_c(memo, m, px, py, qx, qy, i, j - 1)),
                 d);
    return *slot = r;
}

static double hausdorff(const double *px, const double *py, size_t n, const double *qx, const double *qy, size_t m)
{
    double h = 0;
    for (int pass = 0; pass < 2; ++pass)
        for (size_t i = 0; i < (pass ? m : n); ++i) {
            double best = INFINITY;
            for (size_t j = 0; j < (pass ? n : m); ++j) {
                double d = pass ? hypot(qx[i] - px[j], qy[i] - py[j]) : hypot(px[i] - qx[j], py[i] - qy[j]);
                if (d < best) best = d;
            }
            if (best > h) h = best;
        }
    return h;
}

static void random_curve(unsigned *seed, double *x, double *y, size_t n)
{
    double cx = 0, cy = 0;
    for (size_t i = 0; i < n; ++i) {
        cx += (rand_r(seed) / (double)RAND_MAX) - 0.3;
        cy += (rand_r(seed) / (double)RAND_MAX) - 0.5;
        x[i] = cx;
        y[i] = cy;
    }
}

static void test_properties(void **state)
{
    (void)state;
    unsigned seed = 12345u;
    enum { N = 40 };
    double ax[N], ay[N], bx[N], by[N], cx[N], cy[N];
    static double memo[N * N];
    for (int trial = 0; trial < 200; ++trial) {
        size_t na = 1 + rand_r(&seed) % N, nb = 1 + rand_r(&seed) % N, nc = 1 + rand_r(&seed) % N;
        random_curve(&seed, ax, ay, na);
        random_curve(&seed, bx, by, nb);
        random_curve(&seed, cx, cy, nc);
        double dab = frechet(ax, ay, na, bx, by, nb), dba = frechet(bx, by, nb, ax, ay, na);
        double dac = frechet(ax, ay, na, cx, cy, nc), dcb = frechet(cx, cy, nc, bx, by, nb);
        for (size_t k = 0; k < N * N; ++k) memo[k] = -1;
        /* The reference takes hypot at each pair, the code squares and takes one sqrt: rounding apart. */
        assert_close(dab, ref_c(memo, nb, ax, ay, bx, by, na - 1, nb - 1), 4e-16, 0.0);
        assert_close(dab, dba, 0.0, 0.0);                                              /* symmetry */
        assert_true(dab <= dac + dcb + 1e-12);                                         /* triangle inequality */
        assert_close(frechet(ax, ay, na, ax, ay, na), 0.0, 0.0, 0.0);                  /* identity */
        double ends = fmax(hypot(ax[0] - bx[0], ay[0] - by[0]), hypot(ax[na - 1] - bx[nb - 1], ay[na - 1] - by[nb - 1]));
        assert_true(dab >= ends * (1 - 4e-16));                              /* endpoints always couple */
        assert_true(dab >= hausdorff(ax, ay, na, bx, by, nb) * (1 - 4e-16)); /* Frechet >= Hausdorff */
    }
}

/* The same recursion on squared distances, the full table: what the code's bound, bitset test
 * and banded table must give bit for bit (they only leave out cells no optimal coupling uses). */
static double ref_full2(const double *px, const double *py, size_t n, const double *qx, const double *qy, size_t m,
                        double *table)
{
    for (size_t i = 0; i < n; ++i)
        for (size_t j = 0; j < m; ++j) {
            const double dx = px[i] - qx[j], dy = py[i] - qy[j], d = dx * dx + dy * dy;
            double r;
            if (i == 0 && j == 0) r = d;
            else if (i == 0) r = fmax(table[j - 1], d);
            else if (j == 0) r = fmax(table[(i - 1) * m], d);
            else r = fmax(fmin(fmin(table[(i - 1) * m + j], table[(i - 1) * m + j - 1]), table[i * m + j - 1]), d);
            table[i * m + j] = r;
        }
    return sqrt(table[n * m - 1]);
}

static void test_exact_against_full_table(void **state)
{
    (void)state;
    /* Curves like the optimiser's (ascending in x: force-length curves over strain), near each
     * other and far apart, with noise so that the greedy coupling is sometimes beaten, equal and
     * unequal lengths, up to past the 64 points of one bitset; and curves that turn back in x. */
    unsigned seed = 777u;
    enum { N = 100 };
    double ax[N], ay[N], bx[N], by[N];
    static double table[N * N];
    int greedy_beaten = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        const size_t na = 2 + (size_t)rand_r(&seed) % (N - 1), nb = trial % 3 == 0 ? na : 2 + (size_t)rand_r(&seed) % (N - 1);
        const double noise = (trial % 4) * 0.02, shift = (rand_r(&seed) / (double)RAND_MAX) * 0.5;
        const int turns = trial % 7 == 6;
        for (size_t i = 0; i < na; ++i) {
            ax[i] = 0.2 + 0.8 * (double)i / (double)(na - 1) + (turns ? noise * rand_r(&seed) / RAND_MAX : 0.0);
            ay[i] = 1.0 - ax[i] * ax[i] + noise * (rand_r(&seed) / (double)RAND_MAX - 0.5);
        }
        for (size_t j = 0; j < nb; ++j) {
            bx[j] = 0.2 + (0.8 - shift) * (double)j / (double)(nb - 1);
            by[j] = 1.0 - 1.3 * bx[j] + noise * (rand_r(&seed) / (double)RAND_MAX - 0.5);
        }
        const double d = frechet(ax, ay, na, bx, by, nb), ref = ref_full2(ax, ay, na, bx, by, nb, table);
        assert_true(d == ref); /* bit for bit */
        /* The greedy coupling's largest pair is the answer unless a better coupling exists: count
         * the trials where it does, so that the table path is seen to run. */
        double g = 0.0;
        for (size_t i = 0, j = 0;;) {
            const double dx = ax[i] - bx[j], dy = ay[i] - by[j];
            g = fmax(g, dx * dx + dy * dy);
            if (i + 1 == na && j + 1 == nb) break;
            const double di = i + 1 < na ? hypot(ax[i + 1] - bx[j], ay[i + 1] - by[j]) : INFINITY;
            const double dj = j + 1 < nb ? hypot(ax[i] - bx[j + 1], ay[i] - by[j + 1]) : INFINITY;
            const double dd = i + 1 < na && j + 1 < nb ? hypot(ax[i + 1] - bx[j + 1], ay[i + 1] - by[j + 1]) : INFINITY;
            if (dd <= di && dd <= dj) { ++i; ++j; }
            else if (di <= dj) ++i;
            else ++j;
        }
        greedy_beaten += sqrt(g) > ref * (1 + 1e-12);
    }
    assert_true(greedy_beaten > 100); /* the table path ran often, not just the shortcut */
}

static void test_errors(void **state)
{
    (void)state;
    hasel_frechet_workspace *w = hasel_frechet_alloc(2);
    const double x[] = {0, 1, 2};
    double d;
    hasel_error err = {0};
    assert_int_equal(hasel_frechet_distance(w, x, x, 3, x, x, 3, &d, &err), HASEL_EINVAL); /* too small */
    assert_int_equal(hasel_frechet_distance(w, x, x, 0, x, x, 2, &d, NULL), HASEL_EINVAL);
    const double bad[] = {0, NAN};
    assert_int_equal(hasel_frechet_distance(w, x, x, 2, bad, bad, 2, &d, NULL), HASEL_ERANGE);
    hasel_frechet_free(w);
    assert_null(hasel_frechet_alloc(0));
}

HASEL_TEST_MAIN(
    cmocka_unit_test(test_hand_cases), cmocka_unit_test(test_properties),
    cmocka_unit_test(test_exact_against_full_table), cmocka_unit_test(test_errors))
