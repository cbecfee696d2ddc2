/* Ring-down analysis: damping ratio, damped frequency and equilibrium recovered from closed-form
 * free decays x_eq + A exp(-zeta w_n t) cos(w_d t + phi), uniformly and non-uniformly sampled,
 * with and without noise, and from a damped oscillator integrated here by RK4 with random steps
 * (references zeta = c / (2 sqrt(k m)), f_d = sqrt(k/m - (c/2m)^2) / (2 pi), x_eq = F0 / k);
 * the refusals (over-damped, constant, too few samples, non-finite, non-monotonic time). */
#include "testutil.h"

#include <stdlib.h>
#include <string.h>

#include "analysis/ringdown.h"

#define TWO_PI 6.283185307179586476925

typedef struct decay {
    double zeta, fd, x_eq, amplitude, phase;
    double duration, rate; /* s, samples per second */
} decay;

static double uniform01(unsigned *seed) { return rand_r(seed) / ((double)RAND_MAX + 1.0); }

static double gaussian(unsigned *seed)
{
    /* Box-Muller; 1 - u is in (0, 1]. */
    const double u = 1.0 - uniform01(seed), v = uniform01(seed);
    return sqrt(-2.0 * log(u)) * cos(TWO_PI * v);
}

/* Samples d at n = duration * rate + 1 times i / rate + jitter * U(-1/2, 1/2) / rate (strictly
 * increasing for jitter < 1), plus Gaussian noise of RMS noise * amplitude. Returns n. */
static size_t sample(const decay *d, double jitter, double noise, unsigned seed, double **t, double **x)
{
    const size_t n = (size_t)(d->duration * d->rate) + 1;
    *t = malloc(n * sizeof **t);
    *x = malloc(n * sizeof **x);
    assert_non_null(*t);
    assert_non_null(*x);
    const double wd = TWO_PI * d->fd, wn = wd / sqrt(1.0 - d->zeta * d->zeta), sigma = d->zeta * wn;
    for (size_t i = 0; i < n; ++i) {
        double ti = (double)i / d->rate;
        if (i > 0 && i + 1 < n) ti += jitter * (uniform01(&seed) - 0.5) / d->rate;
        (*t)[i] = ti;
        (*x)[i] = d->x_eq + d->amplitude * exp(-sigma * ti) * cos(wd * ti + d->phase);
        if (noise > 0) (*x)[i] += noise * d->amplitude * gaussian(&seed);
    }
    return n;
}

static hasel_ringdown analyse(const double *t, const double *x, size_t n)
{
    hasel_ringdown_workspace *w = hasel_ringdown_alloc(n);
    assert_non_null(w);
    hasel_ringdown r;
    memset(&r, 0, sizeof r);
    hasel_error err = {0};
    const int st = hasel_ringdown_analyse(w, t, x, n, &r, &err);
    if (st != HASEL_OK) print_error("ring-down analysis failed: %s\n", err.message);
    assert_int_equal(st, HASEL_OK);
    hasel_ringdown_free(w);
    return r;
}

/* Three decays: the paper's FE result (zeta 0.07, 425 Hz), a light one and a heavy one. */
static const decay cases[] = {
    {.zeta = 0.07, .fd = 425.0, .x_eq = 2.5e-3, .amplitude = 1e-3, .phase = 0.3, .duration = 0.025, .rate = 50e3},
    {.zeta = 0.01, .fd = 50.0, .x_eq = -0.4, .amplitude = 0.05, .phase = -1.0, .duration = 2.0, .rate = 2e3},
    {.zeta = 0.3, .fd = 1000.0, .x_eq = 1.0, .amplitude = 0.2, .phase = 0.0, .duration = 0.02, .rate = 40e3},
};

/* A response that does not ring: a result with oscillates = 0, every figure 0, the reason in why. */
static void expect_no_ring(const double *t, const double *x, size_t n, const char *needle)
{
    hasel_ringdown_workspace *w = hasel_ringdown_alloc(n);
    assert_non_null(w);
    hasel_ringdown r = {.peaks = 12345, .oscillates = 1};
    hasel_error err = {0};
    assert_int_equal(hasel_ringdown_analyse(w, t, x, n, &r, &err), HASEL_OK);
    assert_int_equal(r.oscillates, 0);
    assert_true(r.peaks == 0 && r.damping_ratio == 0.0 && r.frequency_fft == 0.0);
    if (strstr(r.why, needle) == NULL) print_error("why \"%s\" lacks \"%s\"\n", r.why, needle);
    assert_non_null(strstr(r.why, needle));
    hasel_ringdown_free(w);
}

static void expect_einval(const double *t, const double *x, size_t n, size_t n_max, const char *needle)
{
    hasel_ringdown_workspace *w = hasel_ringdown_alloc(n_max);
    assert_non_null(w);
    hasel_ringdown r = {.peaks = 12345};
    hasel_error err = {0};
    assert_int_equal(hasel_ringdown_analyse(w, t, x, n, &r, &err), HASEL_EINVAL);
    assert_int_equal(err.status, HASEL_EINVAL);
    if (strstr(err.message, needle) == NULL) print_error("message \"%s\" lacks \"%s\"\n", err.message, needle);
    assert_non_null(strstr(err.message, needle));
    assert_int_equal(r.peaks, 12345); /* out untouched on failure */
    hasel_ringdown_free(w);
}

/* Tolerances, relative: f_peaks, f_fft, zeta (and delta); absolute in units of A: x_eq. */
typedef struct tolerances {
    double peaks, fft, zeta, eq;
} tolerances;

static void check_decay(const decay *d, double jitter, double noise, unsigned seed, tolerances tol)
{
    double *t, *x;
    const size_t n = sample(d, jitter, noise, seed, &t, &x);
    const hasel_ringdown r = analyse(t, x, n);
    /* References: the closed form's own parameters; delta = 2 pi zeta / sqrt(1 - zeta^2). */
    assert_close(r.frequency_peaks, d->fd, tol.peaks, 0.0);
    assert_close(r.frequency_fft, d->fd, tol.fft, 0.0);
    assert_close(r.damping_ratio, d->zeta, tol.zeta, 0.0);
    assert_close(r.log_decrement, TWO_PI * d->zeta / sqrt(1.0 - d->zeta * d->zeta), tol.zeta, 0.0);
    assert_close(r.equilibrium, d->x_eq, 0.0, tol.eq * d->amplitude);
    assert_true(r.peaks >= 3);
    free(t);
    free(x);
}

/* Noise-free data. Measured worst errors over the cases (uniform and jittered): f_peaks 1.3e-4
 * (zeta 0.3, jittered; 1e-6 uniform), zeta 5e-5, x_eq 2e-11 A (the fit is exact on one mode, so
 * only rounding is left), f_fft 1.1e-3 at zeta 0.3 and 2.3e-5 at zeta 0.07: the FFT peak of a
 * real decay is pulled by its negative-frequency image, by about (zeta w_n / w_d)^4 / 8 = 1.2e-3
 * at zeta 0.3 under the Hann window's t^2 weighting of the start. Tolerances a few times those. */
static const tolerances exact_tol = {.peaks = 5e-4, .fft = 2e-3, .zeta = 1e-3, .eq = 1e-9};

static void test_uniform(void **state)
{
    (void)state;
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; ++c) check_decay(&cases[c], 0.0, 0.0, 1u, exact_tol);
}

static void test_jittered(void **state)
{
    (void)state;
    /* Sample times jittered by up to +-0.4 of the mean spacing, five draws per case. */
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; ++c)
        for (unsigned seed = 1; seed <= 5; ++seed) check_decay(&cases[c], 0.8, 0.0, seed, exact_tol);
}

static void test_noisy(void **state)
{
    (void)state;
    /* Gaussian noise of RMS 1e-3 A (1e-4 A for zeta 0.3, whose fourth peak is 4e-4 A) on jittered
     * samples; the 5-sigma floor keeps noise lobes out and the 1 / variance weights (peak / sigma)^2
     * keep the low peaks from biasing delta. Measured worst errors over five draws: f_peaks 3.3e-4
     * (2.7e-3 at zeta 0.3, 3 or 4 peaks), f_fft 8e-5 (2.0e-3), zeta 1.9e-3 (3.0e-3), x_eq 4.9e-5 A
     * (about 1.5 sigma / sqrt(N)). Tolerances: 0.5 % (f), 2 % (zeta), x_eq 3e-4 A. */
    const tolerances tol = {.peaks = 5e-3, .fft = 5e-3, .zeta = 2e-2, .eq = 3e-4};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; ++c)
        for (unsigned seed = 1; seed <= 5; ++seed) check_decay(&cases[c], 0.8, c == 2 ? 1e-4 : 1e-3, seed, tol);
    /* At 1e-3 A the zeta 0.3 decay has only two peaks above 5 sigma (0.139 A and 0.019 A; the
     * third is 0.0027 A): refused, not measured from noise. */
    double *t, *x;
    const size_t n = sample(&cases[2], 0.8, 1e-3, 1u, &t, &x);
    expect_no_ring(t, x, n, "above the noise floor");
    free(t);
    free(x);
}

static void test_short_record(void **state)
{
    (void)state;
    /* Five periods of a light decay: the record has not settled, so the tail mean is off by a
     * fraction of the amplitude; the fitted equilibrium and the offset-free first pass recover. */
    const decay d = {.zeta = 0.01, .fd = 50.0, .x_eq = 0.3, .amplitude = 0.05, .phase = 2.0, .duration = 0.1,
                     .rate = 2e3};
    /* Measured: f_peaks 1e-5, f_fft 9e-5, zeta 1e-4, x_eq 2e-10 A. */
    check_decay(&d, 0.8, 0.0, 11u, exact_tol);
}

/* m x'' + c x' + k x = F0 from rest at x = 0 (a step load), classical RK4 with random steps in
 * [0.5, 1.5] h, h = 1/200 of a period; RK4's phase and amplitude errors per period are
 * O((w h)^4) ~ 1e-8, far below the tolerances. */
static void test_rk4_oscillator(void **state)
{
    (void)state;
    const double m = 1e-3, k = 8000.0, c = 0.3, F0 = 4.0;
    const double zeta = c / (2.0 * sqrt(k * m));                       /* 0.0530 */
    const double fd = sqrt(k / m - (c / (2.0 * m)) * (c / (2.0 * m))) / TWO_PI; /* 449.5 Hz */
    const double h = 1.0 / (200.0 * fd), duration = 30.0 / fd;
    const size_t cap = (size_t)(2.0 * duration / h) + 2;
    double *t = malloc(cap * sizeof *t), *x = malloc(cap * sizeof *x);
    assert_non_null(t);
    assert_non_null(x);
    unsigned seed = 7u;
    double ti = 0.0, xi = 0.0, vi = 0.0;
    size_t n = 0;
    while (ti < duration && n < cap) {
        t[n] = ti;
        x[n++] = xi;
        const double dt = h * (0.5 + uniform01(&seed));
#define ACC(xx, vv) ((F0 - c * (vv) - k * (xx)) / m)
        const double k1x = vi, k1v = ACC(xi, vi);
        const double k2x = vi + 0.5 * dt * k1v, k2v = ACC(xi + 0.5 * dt * k1x, vi + 0.5 * dt * k1v);
        const double k3x = vi + 0.5 * dt * k2v, k3v = ACC(xi + 0.5 * dt * k2x, vi + 0.5 * dt * k2v);
        const double k4x = vi + dt * k3v, k4v = ACC(xi + dt * k3x, vi + dt * k3v);
#undef ACC
        xi += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        vi += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        ti += dt;
    }
    const hasel_ringdown r = analyse(t, x, n);
    /* Measured: zeta 8e-7, f_peaks 3e-7, f_fft 1.1e-6 relative, x_eq 2.5e-11 F0/k. */
    assert_close(r.damping_ratio, zeta, 1e-4, 0.0);
    assert_close(r.frequency_peaks, fd, 1e-4, 0.0);
    assert_close(r.frequency_fft, fd, 1e-4, 0.0);
    assert_close(r.equilibrium, F0 / k, 0.0, 1e-8 * F0 / k);
    assert_int_equal(r.peaks, 30); /* 30 periods; the release at t = 0 is a boundary, not a peak */
    free(t);
    free(x);
}

static void test_workspace_reuse(void **state)
{
    (void)state;
    /* One workspace, three different signals, the first again: identical results (no state). */
    double *t[3], *x[3];
    size_t n[3], n_max = 0;
    for (size_t c = 0; c < 3; ++c) {
        n[c] = sample(&cases[c], 0.8, 0.0, 3u, &t[c], &x[c]);
        if (n[c] > n_max) n_max = n[c];
    }
    hasel_ringdown_workspace *w = hasel_ringdown_alloc(n_max);
    assert_non_null(w);
    hasel_ringdown first, again, other;
    assert_int_equal(hasel_ringdown_analyse(w, t[0], x[0], n[0], &first, NULL), HASEL_OK);
    assert_int_equal(hasel_ringdown_analyse(w, t[1], x[1], n[1], &other, NULL), HASEL_OK);
    assert_int_equal(hasel_ringdown_analyse(w, t[2], x[2], n[2], &other, NULL), HASEL_OK);
    assert_int_equal(hasel_ringdown_analyse(w, t[0], x[0], n[0], &again, NULL), HASEL_OK);
    assert_memory_equal(&first, &again, sizeof first);
    /* A grid of n_max points (here 1.6 x the samples of case 0) gives the same peaks estimate
     * (peaks use the original samples) and an FFT estimate within the same 0.5 %. */
    assert_close(first.frequency_fft, cases[0].fd, 5e-3, 0.0);
    hasel_ringdown_free(w);
    for (size_t c = 0; c < 3; ++c) { free(t[c]); free(x[c]); }
}

static void test_errors(void **state)
{
    (void)state;
    enum { N = 400 };
    double t[N], x[N];
    for (size_t i = 0; i < N; ++i) t[i] = 1e-4 * (double)i;
    /* Over-damped: exponential approach to an offset, and a critically damped step response. */
    for (size_t i = 0; i < N; ++i) x[i] = 1.0 + 0.5 * exp(-t[i] / 5e-3);
    expect_no_ring(t, x, N, "does not oscillate (over-damped?)");
    for (size_t i = 0; i < N; ++i) x[i] = 2.0 - (1.0 + 1e3 * t[i]) * exp(-1e3 * t[i]);
    expect_no_ring(t, x, N, "does not oscillate (over-damped?)");
    /* Under-damped but too short: 0.8 of a period of a 20 Hz mode (zeta 0.6) in 40 ms has no
     * interior maximum at all. */
    for (size_t i = 0; i < N; ++i) x[i] = exp(-0.6 * TWO_PI * 25.0 * t[i]) * cos(TWO_PI * 20.0 * t[i]);
    expect_no_ring(t, x, N, "does not oscillate");
    /* Constant. */
    for (size_t i = 0; i < N; ++i) x[i] = 3.25;
    expect_no_ring(t, x, N, "constant");
    /* A clean decay for the remaining cases. */
    for (size_t i = 0; i < N; ++i) x[i] = 0.1 + exp(-300.0 * t[i]) * cos(TWO_PI * 500.0 * t[i]);
    expect_einval(t, x, 7, N, "at least 8 samples");
    double xb[N], tb[N];
    memcpy(xb, x, sizeof xb);
    xb[100] = NAN;
    expect_einval(t, xb, N, N, "not finite");
    memcpy(xb, x, sizeof xb);
    xb[N - 1] = INFINITY;
    expect_einval(t, xb, N, N, "not finite");
    memcpy(tb, t, sizeof tb);
    tb[50] = NAN;
    expect_einval(tb, x, N, N, "not finite");
    memcpy(tb, t, sizeof tb);
    tb[200] = tb[199];
    expect_einval(tb, x, N, N, "increase strictly");
    memcpy(tb, t, sizeof tb);
    tb[10] = tb[12];
    expect_einval(tb, x, N, N, "increase strictly");
    /* 500 Hz over 40 ms = 20 periods on a 64-point grid: 3.2 points per period. */
    expect_einval(t, x, N, 64, "grid too coarse");
    /* The workspace, the result and the data must exist; the grid needs 8 points. */
    hasel_ringdown r;
    hasel_error err = {0};
    assert_int_equal(hasel_ringdown_analyse(NULL, t, x, N, &r, &err), HASEL_EINVAL);
    assert_null(hasel_ringdown_alloc(7));
    assert_null(hasel_ringdown_alloc(0));
    hasel_ringdown_free(NULL);
}

HASEL_TEST_MAIN(
    cmocka_unit_test(test_uniform), cmocka_unit_test(test_jittered), cmocka_unit_test(test_noisy),
    cmocka_unit_test(test_short_record), cmocka_unit_test(test_rk4_oscillator),
    cmocka_unit_test(test_workspace_reuse), cmocka_unit_test(test_errors))
