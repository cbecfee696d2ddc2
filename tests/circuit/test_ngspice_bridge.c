/* The ngspice bridge against closed forms and ngspice's own elements: RC charging by a ramp, the
 * motional current V dC/dt of haselsim's charge-conserving fibre capacitor, parse and run errors,
 * callback failures, memory growth per load/run/reset cycle, the shipped netlists, and last (it
 * kills ngspice for the process) a fatal ngspice error. ngspice's state is global: every bridge
 * test lives in this one program and runs in order. */
#include "testutil.h"

#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "circuit/netlist.h"
#include "circuit/ngspice_bridge.h"

#ifndef HASEL_SOURCE_DIR
#define HASEL_SOURCE_DIR "."
#endif

static const double HASEL_PI = 3.14159265358979323846;

/* Each test gets a fresh handle (the previous one freed, even when its test failed). */
static int setup(void **state)
{
    hasel_spice *s = NULL;
    hasel_error err = {0};
    if (hasel_spice_create(&s, &err) != HASEL_OK) {
        print_error("create: %s\n", err.message);
        return -1;
    }
    *state = s;
    return 0;
}

static int teardown(void **state)
{
    hasel_spice_free(*state);
    *state = NULL;
    return 0;
}

static void load_ok(hasel_spice *s, const char *const *lines, size_t n)
{
    hasel_error err = {0};
    int st = hasel_spice_load(s, lines, n, &err);
    if (st != HASEL_OK) print_error("load: %s\n", err.message);
    assert_int_equal(st, HASEL_OK);
}

static void run_ok(hasel_spice *s, const char *analysis, const hasel_spice_callbacks *cb, void *user)
{
    hasel_error err = {0};
    int st = hasel_spice_run(s, analysis, cb, user, &err);
    if (st != HASEL_OK) print_error("run: %s\n", err.message);
    assert_int_equal(st, HASEL_OK);
}

static size_t name_index(hasel_spice *s, const char *name)
{
    const char *const *names = NULL;
    size_t n = 0;
    assert_int_equal(hasel_spice_vector_names(s, &names, &n, NULL), HASEL_OK);
    for (size_t i = 0; i < n; ++i)
        if (strcmp(names[i], name) == 0) return i;
    print_error("no vector %s\n", name);
    fail();
    return 0;
}

/* ---- (1) RC charging by a ramp ---- */

typedef struct rc_check {
    size_t ip; /* index of v(p) among the vectors */
    double k, tau, max_err;
    size_t points;
} rc_check;

static int rc_accepted(void *user, double t, const double *v, size_t n, hasel_error *err)
{
    (void)err;
    rc_check *c = user;
    assert_true(c->ip < n);
    /* v' = (k t - v) / tau, v(0) = 0: v = k (t - tau (1 - exp(-t / tau))) */
    double exact = c->k * (t - c->tau * (1.0 - exp(-t / c->tau)));
    double e = fabs(v[c->ip] - exact);
    if (e > c->max_err) c->max_err = e;
    c->points++;
    return HASEL_OK;
}

static void test_rc_ramp(void **state)
{
    hasel_spice *s = *state;
    /* 2 kV/s ramp (10 V at 5 ms) into R = 1k, C = 1u: tau = 1 ms. */
    const char *lines[] = {"rc ramp", "V1 in 0 PWL(0 0 5m 10)", "R1 in p 1k", "C1 p 0 1u", ".tran 10u 5m"};
    load_ok(s, lines, 5);
    /* The accepted callback sees the vector names from its first call on. */
    rc_check c = {0, 2000.0, 1e-3, 0.0, 0};
    hasel_spice_callbacks cb = {NULL, NULL, NULL};
    run_ok(s, NULL, &cb, NULL);
    c.ip = name_index(s, "p");
    cb.accepted = rc_accepted;
    run_ok(s, NULL, &cb, &c);
    /* State tolerance: 1e-4 of full scale (1 mV of 10 V); ngspice's default reltol is 1e-3 of
     * each step's change, the local errors stay far below it on this smooth solution. */
    print_message("RC ramp: %zu points, max |v - closed form| = %.3g V (of 10 V)\n", c.points, c.max_err);
    assert_true(c.points > 100);
    assert_close(c.max_err, 0.0, 0.0, 1e-3);
    /* The copied-out vectors agree with the callback's view and with the closed form at 5 ms. */
    double *t = NULL, *v = NULL;
    size_t nt = 0, nv = 0;
    assert_int_equal(hasel_spice_get_vector(s, "time", &t, &nt, NULL), HASEL_OK);
    assert_int_equal(hasel_spice_get_vector(s, "v(p)", &v, &nv, NULL), HASEL_OK);
    assert_int_equal(nt, nv);
    assert_int_equal(nt, c.points);
    assert_close(t[nt - 1], 5e-3, 1e-9, 0.0);
    assert_close(v[nv - 1], 2000.0 * (5e-3 - 1e-3 * (1.0 - exp(-5.0))), 0.0, 1e-3);
    free(t);
    free(v);
    hasel_spice_stats st;
    hasel_spice_get_stats(s, &st);
    assert_int_equal(st.accepted, c.points);
    assert_int_equal(st.source_calls, 0);
    hasel_error err = {0};
    assert_int_equal(hasel_spice_get_vector(s, "nosuch", &v, &nv, &err), HASEL_EINVAL);
    assert_non_null(strstr(err.message, "nosuch"));
    /* Only one live instance per process. */
    hasel_spice *other = NULL;
    hasel_error_clear(&err);
    assert_int_equal(hasel_spice_create(&other, &err), HASEL_EINVAL);
    assert_null(other);
    assert_string_equal(err.message, "one ngspice instance per process");
}

/* ---- (2) motional current of the charge-conserving capacitor ---- */

typedef struct cap_check {
    double c0, f, volts, rleak;
    size_t ib;
    double max_err, amplitude;
    unsigned long calls, foreign;
    size_t points;
} cap_check;

static double cap_of_t(const cap_check *c, double t)
{
    return c->c0 * (1.0 + 0.5 * sin(2.0 * HASEL_PI * c->f * t));
}

static int cap_source(void *user, const char *name, double t, double *value, hasel_error *err)
{
    (void)err;
    cap_check *c = user;
    c->calls++;
    if (strcmp(name, "v.x1.vcap") != 0) c->foreign++;
    *value = cap_of_t(c, t);
    return HASEL_OK;
}

static int cap_accepted(void *user, double t, const double *v, size_t n, hasel_error *err)
{
    (void)err;
    cap_check *c = user;
    assert_true(c->ib < n);
    /* i = d(C V)/dt + V / Rleak = V C0 0.5 2 pi f cos(2 pi f t) + V / Rleak, drawn from V1 (its
     * branch current is the current into its + terminal, hence the sign). */
    double exact = c->volts * c->c0 * 0.5 * 2.0 * HASEL_PI * c->f * cos(2.0 * HASEL_PI * c->f * t) + c->volts / c->rleak;
    /* the first two points: the operating point has no dC/dt (i = V/Rleak), the first step is
     * backward Euler over an inconsistent start */
    if (c->points++ >= 2) {
        double e = fabs(-v[c->ib] - exact);
        if (e > c->max_err) c->max_err = e;
    }
    return HASEL_OK;
}

static double motional_error(hasel_spice *s, const char *options, const char *tran, cap_check *c)
{
    /* The fibre subcircuit haselsim loads, at a constant 8 kV. */
    const char *lines[32];
    size_t n = 0;
    lines[n++] = "motional current";
    lines[n++] = "V1 p 0 8k";
    lines[n++] = "X1 p 0 hasel_fibre";
    for (const char *const *l = hasel_netlist_fibre_subckt; *l != NULL; ++l) lines[n++] = *l;
    if (options) lines[n++] = options;
    lines[n++] = tran;
    load_ok(s, lines, n);
    hasel_spice_callbacks cb = {cap_source, NULL, NULL};
    run_ok(s, NULL, &cb, c);
    c->ib = name_index(s, "v1#branch");
    c->calls = c->foreign = 0;
    c->points = 0;
    c->max_err = 0.0;
    cb.accepted = cap_accepted;
    run_ok(s, NULL, &cb, c);
    assert_true(c->calls > c->points); /* called on every Newton iteration, not once per point */
    assert_int_equal(c->foreign, 0);    /* ngspice names Vcap in X1 "v.x1.vcap" */
    return c->max_err / c->amplitude;
}

static void test_motional_current(void **state)
{
    hasel_spice *s = *state;
    cap_check c = {100e-12, 100.0, 8000.0, 1e12, 0, 0.0, 0.0, 0, 0, 0};
    c.amplitude = c.volts * c.c0 * 0.5 * 2.0 * HASEL_PI * c.f; /* 251 uA */
    const char *tight = ".options reltol=1e-5 abstol=1e-15 chgtol=1e-18";
    /* The current is the trapezoidal derivative of the charge: its error is about
     * (omega h)^2 / 12 of the amplitude for steps h, and the steps here are set by the maximum
     * step (tstep, or tstop / 50), not by reltol or abstol: the charge is smooth enough for the
     * truncation-error control to accept every step the limit allows. */
    const double w = 2.0 * HASEL_PI * c.f;
    double e_fine = motional_error(s, NULL, ".tran 20u 30m", &c);
    size_t p_fine = c.points;
    double e_fine_tight = motional_error(s, tight, ".tran 20u 30m", &c);
    double e_coarse = motional_error(s, NULL, ".tran 1m 30m", &c);
    size_t p_coarse = c.points;
    double e_coarse_tight = motional_error(s, tight, ".tran 1m 30m", &c);
    print_message("motional current, max error of the amplitude: h <= 20 us: %.3g %% (default tolerances, %zu points), "
                  "%.3g %% (reltol 1e-5, abstol 1e-15); h <= 0.6 ms: %.3g %% (default, %zu points), %.3g %% (tight); "
                  "(omega h)^2/12 = %.3g %% and %.3g %%\n",
                  100 * e_fine, p_fine, 100 * e_fine_tight, 100 * e_coarse, p_coarse, 100 * e_coarse_tight,
                  100 * pow(w * 20e-6, 2) / 12, 100 * pow(w * 0.6e-3, 2) / 12);
    /* Tolerances: within twice the trapezoidal estimate; and, fine, within the 0.005 % that
     * STACK-NOTES measured with tight options (here reached with the default ones). */
    assert_close(e_fine, 0.0, 0.0, 2.0 * pow(w * 20e-6, 2) / 12);
    assert_close(e_fine, 0.0, 0.0, 5e-5);
    assert_close(e_fine_tight, 0.0, 0.0, 5e-5);
    assert_close(e_coarse, 0.0, 0.0, 2.0 * pow(w * 0.6e-3, 2) / 12);
    assert_close(e_coarse_tight, 0.0, 0.0, 2.0 * pow(w * 0.6e-3, 2) / 12);
}

/* ---- (3) parse errors ---- */

static void expect_parse_error(hasel_spice *s, const char *const *lines, size_t n, const char *needle)
{
    hasel_error err = {0};
    int st = hasel_spice_load(s, lines, n, &err);
    print_message("%-16s -> %s\n", lines[0], err.message);
    assert_int_equal(st, HASEL_EPARSE);
    if (strstr(err.message, needle) == NULL) {
        print_error("message '%s' lacks '%s'\n", err.message, needle);
        fail();
    }
    assert_null(strchr(err.message, '\n'));
}

static void test_parse_errors(void **state)
{
    hasel_spice *s = *state;
    const char *syntax[] = {"syntax error", "V1 in 0 1", "R1 in 0 1k", "frobnicate", ".op"};
    expect_parse_error(s, syntax, 5, "bad syntax of line: frobnicate");
    const char *subckt[] = {"missing subckt", "V1 in 0 1", "R1 in p 1k", "X1 p 0 nosuch", ".op"};
    expect_parse_error(s, subckt, 5, "unknown subckt: x1 p 0 nosuch");
    const char *model[] = {"missing model", "V1 in 0 1", "R1 in p 1k", "D1 p 0 nomodel", ".op"};
    expect_parse_error(s, model, 5, "could not find a valid modelname");
    const char *include[] = {"missing include", ".include /nonexistent/haselsim.lib", "V1 in 0 1", "R1 in 0 1k", ".op"};
    expect_parse_error(s, include, 5, "Could not find include file /nonexistent/haselsim.lib");
    /* The handle is usable afterwards. */
    const char *ok[] = {"divider", "V1 in 0 2", "R1 in p 1k", "R2 p 0 1k", ".op"};
    load_ok(s, ok, 5);
    run_ok(s, NULL, NULL, NULL);
    double *v = NULL;
    size_t n = 0;
    assert_int_equal(hasel_spice_get_vector(s, "p", &v, &n, NULL), HASEL_OK);
    assert_int_equal(n, 1);
    assert_close(v[0], 1.0, 1e-9, 0.0);
    free(v);
    /* Refused before ngspice sees them. */
    hasel_error err = {0};
    assert_int_equal(hasel_spice_run(s, "shell ls", NULL, NULL, &err), HASEL_EINVAL);
    hasel_error_clear(&err);
    assert_int_equal(hasel_spice_run(s, "tran 1u 1m; quit", NULL, NULL, &err), HASEL_EINVAL);
    const char *broken[] = {"broken", "V1 in 0 1\nquit"};
    hasel_error_clear(&err);
    assert_int_equal(hasel_spice_load(s, broken, 2, &err), HASEL_EINVAL);
}

/* ---- (4) run failures and recovery ---- */

static int failing_accepted(void *user, double t, const double *v, size_t n, hasel_error *err)
{
    (void)v;
    (void)n;
    double *when = user;
    if (t > *when) return hasel_error_set(err, HASEL_ERANGE, "test stop at %.3g s", t);
    return HASEL_OK;
}

static int nan_source(void *user, const char *name, double t, double *value, hasel_error *err)
{
    (void)user;
    (void)name;
    (void)err;
    *value = t > 1e-3 ? NAN : 1e-10;
    return HASEL_OK;
}

static void test_run_failures(void **state)
{
    hasel_spice *s = *state;
    /* A negative resistance across a capacitor: v grows as exp(t / 1 ns) until ngspice gives up. */
    const char *absurd[] = {"absurd", "C1 p 0 1n ic=1", "R1 p 0 -1", ".tran 1u 1m uic"};
    load_ok(s, absurd, 4);
    hasel_error err = {0};
    int st = hasel_spice_run(s, NULL, NULL, NULL, &err);
    print_message("absurd circuit -> %s\n", err.message);
    assert_int_equal(st, HASEL_ESOLVER);
    assert_non_null(strstr(err.message, "Timestep too small"));
    /* Usable afterwards: the next load and run work and give the right answer. */
    const char *rc[] = {"rc", "V1 in 0 1", "R1 in p 1k", "C1 p 0 1u", ".tran 10u 10m"};
    load_ok(s, rc, 5);
    run_ok(s, NULL, NULL, NULL);
    double *v = NULL;
    size_t n = 0;
    assert_int_equal(hasel_spice_get_vector(s, "p", &v, &n, NULL), HASEL_OK);
    assert_close(v[n - 1], 1.0 - exp(-10.0), 0.0, 1e-4); /* v = 1 - exp(-t / 1 ms) */
    free(v);

    /* A callback failure stops the callbacks; the run ends soon and returns the callback's error. */
    double when = 2e-3;
    hasel_spice_callbacks cb = {NULL, NULL, failing_accepted};
    hasel_error_clear(&err);
    st = hasel_spice_run(s, "tran 10u 100m", &cb, &when, &err);
    hasel_spice_stats stats;
    hasel_spice_get_stats(s, &stats);
    print_message("callback failure -> %s (%lu points, last at %.3g s)\n", err.message, stats.accepted, stats.last_time);
    assert_int_equal(st, HASEL_ERANGE);
    assert_non_null(strstr(err.message, "test stop"));
    assert_true(stats.accepted < 500); /* passive after the failure: far fewer than 100 ms / 10 us */
    run_ok(s, "tran 10u 10m", NULL, NULL);

    /* A non-finite source value is refused. */
    const char *ext[] = {"external", "V1 in 0 1", "R1 in p 1k", "X1 p 0 hasel_fibre", hasel_netlist_fibre_subckt[1],
                         "Vcap c 0 external", "Cf p n Q='v(c)*v(p,n)'", ".ends", ".tran 10u 5m"};
    load_ok(s, ext, 9);
    cb = (hasel_spice_callbacks){nan_source, NULL, NULL};
    hasel_error_clear(&err);
    st = hasel_spice_run(s, NULL, &cb, NULL, &err);
    print_message("NaN source -> %s\n", err.message);
    assert_int_equal(st, HASEL_ERANGE);
    assert_non_null(strstr(err.message, "v.x1.vcap"));
    /* A netlist without an analysis, run without one. */
    const char *nojob[] = {"no job", "V1 in 0 1", "R1 in 0 1k"};
    load_ok(s, nojob, 3);
    hasel_error_clear(&err);
    assert_int_equal(hasel_spice_run(s, NULL, NULL, NULL, &err), HASEL_EINVAL);
    run_ok(s, "op", NULL, NULL);
}

/* ---- sync callback: rejection and breakpoints ---- */

typedef struct sync_check {
    hasel_spice *s;
    int rejects_left, breakpoint_set;
    unsigned long loc0, loc1;
    double bp;
    int hit_bp;
} sync_check;

static int sync_cb(void *user, double t, double *delta, double olddelta, int redostep, int location, int *reject,
                   hasel_error *err)
{
    (void)olddelta;
    (void)redostep;
    sync_check *c = user;
    if (location == 0) {
        c->loc0++;
        if (!c->breakpoint_set && t > 0) {
            c->breakpoint_set = 1;
            return hasel_spice_breakpoint(c->s, c->bp, err);
        }
    } else {
        c->loc1++;
        if (c->rejects_left > 0 && t > 1e-3) {
            c->rejects_left--;
            *delta *= 0.5;
            *reject = 1;
        }
    }
    return HASEL_OK;
}

static int bp_accepted(void *user, double t, const double *v, size_t n, hasel_error *err)
{
    (void)v;
    (void)n;
    (void)err;
    sync_check *c = user;
    if (t == c->bp) c->hit_bp = 1;
    return HASEL_OK;
}

static void test_sync_and_breakpoint(void **state)
{
    hasel_spice *s = *state;
    const char *rc[] = {"rc", "V1 in 0 1", "R1 in p 1k", "C1 p 0 1u", ".tran 10u 10m"};
    load_ok(s, rc, 5);
    sync_check c = {s, 3, 0, 0, 0, 3.3333e-3, 0};
    hasel_spice_callbacks cb = {NULL, sync_cb, bp_accepted};
    run_ok(s, NULL, &cb, &c);
    hasel_spice_stats st;
    hasel_spice_get_stats(s, &st);
    assert_true(c.loc0 > 0 && c.loc1 > 0);
    assert_true(st.rejected >= 3);
    assert_int_equal(c.rejects_left, 0);
    assert_true(c.hit_bp); /* ngspice landed exactly on the breakpoint */
    hasel_error err = {0};
    assert_int_equal(hasel_spice_breakpoint(s, 1e-3, &err), HASEL_EINVAL); /* not during a run */
}

/* ---- (5) memory growth per load/run/reset cycle ---- */

static long rss_bytes(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    long size = 0, resident = 0;
    if (f == NULL) return -1;
    if (fscanf(f, "%ld %ld", &size, &resident) != 2) resident = -1;
    fclose(f);
    return resident * sysconf(_SC_PAGESIZE);
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void cycle(hasel_spice *s)
{
    static const char *rc[] = {"cycle", "V1 in 0 PWL(0 0 1m 10)", "R1 in p 1k", "C1 p 0 1n", ".tran 1u 1m"};
    load_ok(s, rc, 5);
    run_ok(s, NULL, NULL, NULL);
    assert_int_equal(hasel_spice_reset(s, NULL), HASEL_OK);
}

static void test_memory_growth(void **state)
{
    hasel_spice *s = *state;
#if defined(__SANITIZE_ADDRESS__)
    skip(); /* AddressSanitizer's quarantine keeps freed memory resident: RSS means nothing here */
#endif
    for (int i = 0; i < 50; ++i) cycle(s); /* warm the allocator up */
    const int runs = 1000;
    long before = rss_bytes();
    double t0 = now();
    for (int i = 0; i < runs; ++i) cycle(s);
    double seconds = now() - t0;
    long after = rss_bytes();
    double per_run = (double)(after - before) / runs;
    print_message("memory: RSS %ld -> %ld bytes over %d load/run/reset cycles: %.1f bytes per run (%.1f s)\n",
                  before, after, runs, per_run, seconds);
    assert_true(before > 0);
    assert_true(per_run < 2048.0);
}

/* ---- (6) the shipped netlists through netlist.c and the bridge ---- */

typedef struct fixed_cap {
    const hasel_netlist *nl;
    unsigned long *calls; /* per fibre */
    unsigned long unknown;
} fixed_cap;

static int fixed_source(void *user, const char *name, double t, double *value, hasel_error *err)
{
    (void)t;
    fixed_cap *f = user;
    long i = hasel_netlist_fibre_index(f->nl, name, NULL);
    if (i < 0) {
        f->unknown++;
        return hasel_error_set(err, HASEL_EINVAL, "unknown external source %s", name);
    }
    f->calls[i]++;
    *value = 100e-12; /* the stand-in's c0 */
    return HASEL_OK;
}

static double at_time(const double *t, const double *v, size_t n, double when)
{
    for (size_t i = 1; i < n; ++i)
        if (t[i] >= when) {
            double w = (when - t[i - 1]) / (t[i] - t[i - 1]);
            return v[i - 1] + w * (v[i] - v[i - 1]);
        }
    return v[n - 1];
}

/* Trapezoidal mean of v over [a, b] (points inside, interpolated ends). */
static double mean_over(const double *t, const double *v, size_t n, double a, double b)
{
    double sum = 0.0, tp = a, vp = at_time(t, v, n, a);
    for (size_t i = 0; i < n; ++i)
        if (t[i] > a && t[i] < b) {
            sum += 0.5 * (v[i] + vp) * (t[i] - tp);
            tp = t[i];
            vp = v[i];
        }
    sum += 0.5 * (at_time(t, v, n, b) + vp) * (b - tp);
    return sum / (b - a);
}

static double vec_at(hasel_spice *s, const char *name, double when, double window)
{
    double *t = NULL, *v = NULL;
    size_t nt = 0, nv = 0;
    assert_int_equal(hasel_spice_get_vector(s, "time", &t, &nt, NULL), HASEL_OK);
    assert_int_equal(hasel_spice_get_vector(s, name, &v, &nv, NULL), HASEL_OK);
    assert_int_equal(nt, nv);
    double x = window > 0 ? mean_over(t, v, nt, when - window, when) : at_time(t, v, nt, when);
    free(t);
    free(v);
    return x;
}

/* The file as written, with the stand-in include made absolute: ngspice's own fixed capacitor;
 * its .tran replaced by tran when not NULL. */
static void load_standin(hasel_spice *s, const char *path, const char *tran)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char *lines[512];
    size_t n = 0;
    char buf[1024];
    while (n < 512 && fgets(buf, sizeof buf, f) != NULL) {
        buf[strcspn(buf, "\r\n")] = '\0';
        if (strncmp(buf, ".include hasel_fibre_standin.lib", 32) == 0)
            snprintf(buf, sizeof buf, ".include %s/netlists/hasel_fibre_standin.lib", HASEL_SOURCE_DIR);
        if (tran != NULL && strncmp(buf, ".tran", 5) == 0) snprintf(buf, sizeof buf, "%s", tran);
        lines[n] = strdup(buf);
        assert_non_null(lines[n]);
        n++;
    }
    fclose(f);
    load_ok(s, (const char *const *)lines, n);
    for (size_t i = 0; i < n; ++i) free(lines[i]);
}

typedef struct probe {
    const char *vec_a, *vec_b; /* value = a - b (b may be NULL) */
    double when, tol_rel;
    double window; /* > 0: the mean over [when - window, when] instead of the value at when */
} probe;

static void check_netlist(hasel_spice *s, const char *file, const char *tran, const probe *probes, size_t nprobes,
                          double *got)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/netlists/%s", HASEL_SOURCE_DIR, file);
    hasel_netlist *nl = NULL;
    hasel_error err = {0};
    int st = hasel_netlist_read(path, &nl, &err);
    if (st != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(st, HASEL_OK);
    assert_true(nl->standin_included);
    assert_false(nl->has_control);
    unsigned long calls[128] = {0};
    assert_true(nl->n_fibres >= 1 && nl->n_fibres <= 128);
    fixed_cap fc = {nl, calls, 0};
    /* stand-in reference first: the same circuit with ngspice's fixed capacitor */
    double ref[8];
    load_standin(s, path, tran);
    double t0 = now();
    run_ok(s, NULL, NULL, NULL);
    double t_ref = now() - t0;
    for (size_t k = 0; k < nprobes; ++k)
        ref[k] = vec_at(s, probes[k].vec_a, probes[k].when, probes[k].window) -
                 (probes[k].vec_b ? vec_at(s, probes[k].vec_b, probes[k].when, probes[k].window) : 0.0);
    /* haselsim's fibre with a fixed external capacitance */
    const char **lines = malloc(nl->n_lines * sizeof *lines);
    assert_non_null(lines);
    for (size_t i = 0; i < nl->n_lines; ++i)
        lines[i] = tran != NULL && strncmp(nl->lines[i], ".tran", 5) == 0 ? tran : nl->lines[i];
    load_ok(s, lines, nl->n_lines);
    free(lines);
    hasel_spice_callbacks cb = {fixed_source, NULL, NULL};
    t0 = now();
    run_ok(s, NULL, &cb, &fc);
    double t_ext = now() - t0;
    hasel_spice_stats stats;
    hasel_spice_get_stats(s, &stats);
    assert_int_equal(fc.unknown, 0);
    for (size_t i = 0; i < nl->n_fibres; ++i) assert_true(calls[i] > 0);
    for (size_t k = 0; k < nprobes; ++k) {
        double x = vec_at(s, probes[k].vec_a, probes[k].when, probes[k].window) -
                   (probes[k].vec_b ? vec_at(s, probes[k].vec_b, probes[k].when, probes[k].window) : 0.0);
        print_message("%s: %s%s%s %s %g s = %.6g (stand-in %.6g, rel diff %.2g); %lu points, %.2f s (stand-in %.2f s)\n",
                      file, probes[k].vec_a, probes[k].vec_b ? " - " : "", probes[k].vec_b ? probes[k].vec_b : "",
                      probes[k].window > 0 ? "mean to" : "at", probes[k].when, x, ref[k], fabs(x / ref[k] - 1),
                      stats.accepted, t_ext, t_ref);
        assert_close(x, ref[k], probes[k].tol_rel, 1e-3);
        if (got != NULL) got[k] = x;
    }
    assert_int_equal(hasel_spice_reset(s, NULL), HASEL_OK);
    hasel_netlist_free(nl);
}

/* Same circuit, same element equations (Q = c0 v with c0 a parameter, or the voltage of an
 * external source): ngspice takes the same steps and the runs agree to round-off, 1e-9.
 * Probes on the ramp and at the hold (for the bridge: each polarity and the drift branch). */
static const probe ramp_probes[] = {{"fp", NULL, 90e-3, 1e-9, 0}, {"fp", NULL, 20e-3, 1e-9, 0}};
static const probe dcdc_probes[] = {{"fp", NULL, 90e-3, 1e-9, 0}, {"fp", NULL, 30e-3, 1e-9, 0}};
static const probe bridge_probes[] = {
    {"fa", "fb", 40e-3, 1e-9, 0}, {"fa", "fb", 90e-3, 1e-9, 0}, {"x1.d", "fb", 41e-3, 1e-9, 0}};
/* The switching converter's pulse skipping is chaotic: the two runs' pulses drift apart, so
 * compare the mean over the last 10 ms of the hold (20 pulses; the ripple is ~1 % peak to
 * peak) to 0.3 %, and the value at one instant only to the ripple, 2 %. */
static const probe boost_probes[] = {{"fp", NULL, 90e-3, 3e-3, 10e-3}, {"fp", NULL, 90e-3, 2e-2, 0}};
/* The first and the last fibre of the 80 on the bus, on the ramp (the first 12 ms only: 80
 * fibres cost ngspice 10 s for the whole 60 ms). */
static const probe bus_probes[] = {{"f00", NULL, 10e-3, 1e-9, 0}, {"f79", NULL, 10e-3, 1e-9, 0}};

typedef struct shipped {
    const char *file;
    const char *tran; /* NULL: the netlist's own */
    const probe *probes;
    size_t nprobes;
} shipped;

#define SHIPPED(file, tran, probes) {file, tran, probes, sizeof probes / sizeof probes[0]}
static const shipped shipped_netlists[] = {
    SHIPPED("ideal-ramp.cir", NULL, ramp_probes),
    SHIPPED("hv-dcdc-optocoupler.cir", NULL, dcdc_probes),
    SHIPPED("opto-4n25-control.cir", NULL, dcdc_probes),
    SHIPPED("hv-mosfet-stack.cir", NULL, dcdc_probes),
    SHIPPED("polarity-reversal.cir", NULL, bridge_probes),
    SHIPPED("switching-boost.cir", NULL, boost_probes),
    SHIPPED("muscle-bus-80.cir", ".tran 20u 12m", bus_probes),
};
#define NSHIPPED (sizeof shipped_netlists / sizeof shipped_netlists[0])

static void check_shipped(hasel_spice *s, const char *file)
{
    for (size_t i = 0; i < NSHIPPED; ++i)
        if (strcmp(shipped_netlists[i].file, file) == 0) {
            double got[3];
            check_netlist(s, file, shipped_netlists[i].tran, shipped_netlists[i].probes, shipped_netlists[i].nprobes, got);
            if (strcmp(file, "ideal-ramp.cir") == 0) {
                /* The ideal ramp against its closed form too: at the hold the fibre sits at 8 kV less the
                 * leakage divider, 8 kV rleak / (rs + rleak); on the ramp it lags by tau = rs C0 = 10 us. */
                assert_close(got[0], 8000.0 * 1e12 / (1e12 + 1e5), 1e-6, 0.0);
                assert_close(got[1], 2e5 * (20e-3 - 1e-5), 1e-5, 0.0);
            } else if (strcmp(file, "polarity-reversal.cir") == 0) {
                /* drift branch after the first positive phase (40 ms, then the fibre holds its charge over
                 * the 0.5 ms dead time): 8 kV (1 - exp(-40.5 ms / 0.3 s)), to 1 % (the fibre's own voltage
                 * sags a little while it feeds the drift branch across the dead time) */
                assert_close(got[2], 8000.0 * (1.0 - exp(-40.5e-3 / 0.3)), 1e-2, 0.0);
            }
            return;
        }
    print_error("netlists/%s is shipped but has no probes here: add it to shipped_netlists\n", file);
    fail();
}

/* Every .cir of netlists/ (read from the folder, so that a new netlist cannot be left out). */
static void test_netlists(void **state)
{
    hasel_spice *s = *state;
    DIR *d = opendir(HASEL_SOURCE_DIR "/netlists");
    assert_non_null(d);
    size_t seen = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL;) {
        const size_t len = strlen(e->d_name);
        if (len < 5 || strcmp(e->d_name + len - 4, ".cir") != 0) continue;
        check_shipped(s, e->d_name);
        ++seen;
    }
    closedir(d);
    /* And no probes for a netlist that is no longer shipped. */
    assert_int_equal(seen, NSHIPPED);
}

/* ---- last: a fatal ngspice error kills ngspice for the process, cleanly ---- */

static void test_fatal_error_last(void **state)
{
    hasel_spice *s = *state;
    const char *undefined[] = {"undefined parameter", "V1 in 0 1", "R1 in p {nosuch}", "R2 p 0 1k", ".op"};
    hasel_error err = {0};
    int st = hasel_spice_load(s, undefined, 5, &err);
    print_message("undefined parameter -> %s\n", err.message);
    assert_int_equal(st, HASEL_EPARSE);
    assert_non_null(strstr(err.message, "Undefined parameter [nosuch]"));
    assert_true(hasel_spice_is_dead());
    const char *ok[] = {"divider", "V1 in 0 2", "R1 in p 1k", "R2 p 0 1k", ".op"};
    hasel_error_clear(&err);
    assert_int_equal(hasel_spice_load(s, ok, 5, &err), HASEL_EEXTERNAL);
    assert_non_null(strstr(err.message, "cannot be used again"));
    hasel_error_clear(&err);
    assert_int_equal(hasel_spice_run(s, NULL, NULL, NULL, &err), HASEL_EEXTERNAL);
    hasel_error_clear(&err);
    assert_int_equal(hasel_spice_reset(s, &err), HASEL_EEXTERNAL);
    hasel_spice_free(s);
    *state = NULL;
    hasel_spice *again = NULL;
    hasel_error_clear(&err);
    assert_int_equal(hasel_spice_create(&again, &err), HASEL_EEXTERNAL);
    assert_null(again);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_rc_ramp, setup, teardown),
        cmocka_unit_test_setup_teardown(test_motional_current, setup, teardown),
        cmocka_unit_test_setup_teardown(test_parse_errors, setup, teardown),
        cmocka_unit_test_setup_teardown(test_run_failures, setup, teardown),
        cmocka_unit_test_setup_teardown(test_sync_and_breakpoint, setup, teardown),
        cmocka_unit_test_setup_teardown(test_memory_growth, setup, teardown),
        cmocka_unit_test_setup_teardown(test_netlists, setup, teardown),
        cmocka_unit_test_setup_teardown(test_fatal_error_last, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
