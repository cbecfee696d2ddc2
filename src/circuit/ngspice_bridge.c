/* The ngspice bridge (see ngspice_bridge.h): the one file that includes <ngspice/sharedspice.h>
 * and the one place in haselsim with mutable global state, because ngspice keeps all of its
 * state in globals and calls back through plain function pointers. It must never print, exit or
 * abort, and must leave the caller's working directory and locale as it found them. */
#include "ngspice_bridge.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include <ngspice/sharedspice.h>

#include "../units.h"

#define ERR_LINES_MAX 24  /* stderr lines kept per ngspice call for the error message */
#define ERR_LINE_LEN 240
#define DIR_MAX 4096

typedef struct source_value {
    char *name;
    double value;
    const char *key; /* the name's address in ngspice (its instance's name: fixed while a circuit runs) */
} source_value;

struct hasel_spice {
    char dir[DIR_MAX];      /* private working folder, holds our .spiceinit */
    int have_dir, have_spiceinit;
    locale_t c_locale;
    int loaded;             /* a circuit is (or may be) loaded in ngspice */
    double tran_tstop;      /* tstop of the loaded circuit's first .tran line, NAN if none */

    /* Output of the current ngspice call. */
    char out[HASEL_SPICE_OUTPUT_MAX];
    size_t out_len;
    char err_lines[ERR_LINES_MAX][ERR_LINE_LEN];
    size_t n_err_lines;
    int in_meas;            /* past "Measurements for ...": a failed .meas is not a failed run */
    char *collect;          /* when non-NULL: every stdout line of the call is also appended here */
    size_t collect_len, collect_cap;
    int collect_failed;     /* out of memory while collecting */

    /* The run in progress. */
    int in_run;
    const hasel_spice_callbacks *cb;
    void *user;
    int cb_status;          /* first callback failure; the run goes passive after it */
    hasel_error cb_err;
    double run_tstop;       /* NAN unless a transient with a known tstop */
    hasel_spice_stats stats;

    /* Vectors of the current plot (from SendInitData) and a buffer for one point's values. */
    char **names;
    size_t n_names;
    double *values;
    size_t *perm;           /* perm[i]: position in names of the i-th value SendData sends */
    int perm_ready;

    /* Last value returned for each external source (held after a callback failure). */
    source_value *sources;
    size_t n_sources, cap_sources, source_hint;
};

/* ngspice's global state, mirrored: the one live handle, and whether ngspice is usable. */
static hasel_spice *g_live = NULL;
static int g_initialised = 0;
static int g_dead = 0;
static char g_dead_message[HASEL_ERROR_MESSAGE_MAX];

/* ---- text helpers ---- */

static int ci_prefix(const char *s, const char *prefix)
{
    return strncasecmp(s, prefix, strlen(prefix)) == 0;
}

static int ci_contains(const char *s, const char *needle)
{
    size_t n = strlen(needle);
    for (; *s != '\0'; ++s)
        if (strncasecmp(s, needle, n) == 0) return 1;
    return 0;
}

/* Lines of ngspice's error stream that mean the call failed. Warnings and failed .meas lines
 * (a measurement out of range is not a simulator failure) do not. */
static int is_error_line(const char *l)
{
    if (ci_contains(l, "meas")) return 0;
    return ci_prefix(l, "error") || ci_prefix(l, "doanalyses") || ci_contains(l, "timestep too small") ||
           ci_contains(l, "simulation(s) aborted") || ci_contains(l, "simulation not started") ||
           ci_contains(l, "no circuit loaded") || ci_contains(l, "circuit not parsed") ||
           ci_contains(l, "aren't any circuits loaded") || ci_contains(l, "singular matrix") ||
           ci_contains(l, "undefined parameter") || ci_contains(l, "cannot recover");
}

/* Lines that add nothing to a one-line message. */
static int is_boilerplate(const char *l)
{
    return ci_contains(l, "please check your input netlist") || ci_contains(l, "cannot recover and awaits") ||
           ci_contains(l, "run simulation(s) aborted") || ci_contains(l, "no circuit loaded!") ||
           ci_contains(l, "circuit not parsed") || ci_contains(l, "aren't any circuits loaded");
}

static int any_error_line(const hasel_spice *s)
{
    for (size_t i = 0; i < s->n_err_lines; ++i)
        if (is_error_line(s->err_lines[i])) return 1;
    return 0;
}

/* Joins the captured stderr lines from the first error line on into one line, "a: b: c". */
static void compose_message(const hasel_spice *s, char *buf, size_t cap)
{
    buf[0] = '\0';
    size_t start = 0;
    for (size_t i = 0; i < s->n_err_lines; ++i)
        if (is_error_line(s->err_lines[i]) || ci_prefix(s->err_lines[i], "netlist line")) {
            start = i;
            break;
        }
    size_t len = 0, used = 0;
    const char *taken[6];
    for (size_t i = start; i < s->n_err_lines && used < 6; ++i) {
        const char *l = s->err_lines[i];
        if (is_boilerplate(l) || ci_prefix(l, "warning")) continue;
        int repeat = 0;
        for (size_t k = 0; k < used; ++k)
            if (strcmp(taken[k], l) == 0) repeat = 1;
        if (repeat) continue;
        taken[used++] = l;
        if (len == 0 && strncasecmp(l, "error:", 6) == 0) l += 6;
        while (isspace((unsigned char)*l)) ++l;
        size_t n = strlen(l);
        while (n > 0 && (isspace((unsigned char)l[n - 1]) || l[n - 1] == ':')) --n;
        if (n == 0) continue;
        int w = snprintf(buf + len, cap - len, "%s%.*s", len ? ": " : "", (int)n, l);
        if (w < 0 || (size_t)w >= cap - len) {
            len = cap - 1;
            break;
        }
        len += (size_t)w;
    }
    if (len == 0) snprintf(buf, cap, "no message from ngspice");
}

/* ---- capture of ngspice's output ---- */

static void capture_line(hasel_spice *s, const char *line, int is_err)
{
    const char *tag = is_err ? "stderr: " : "";
    size_t need = strlen(tag) + strlen(line) + 1;
    if (need > sizeof s->out - 1) need = sizeof s->out - 1;
    if (s->out_len + need > sizeof s->out - 1) {
        /* Drop the oldest whole lines until the new one fits. */
        size_t drop = s->out_len + need - (sizeof s->out - 1);
        while (drop < s->out_len && s->out[drop - 1] != '\n') ++drop;
        if (drop > s->out_len) drop = s->out_len;
        memmove(s->out, s->out + drop, s->out_len - drop);
        s->out_len -= drop;
    }
    snprintf(s->out + s->out_len, sizeof s->out - s->out_len, "%s%s\n", tag, line);
    s->out_len += need;
    s->out[s->out_len] = '\0';
    if (!is_err && ci_contains(line, "measurements for")) s->in_meas = 1;
    if (!is_err && s->collect != NULL && !s->collect_failed) {
        size_t n = strlen(line);
        if (s->collect_len + n + 2 > s->collect_cap) {
            size_t cap = 2 * s->collect_cap + n + 2;
            char *grown = realloc(s->collect, cap);
            if (grown == NULL) {
                s->collect_failed = 1;
                return;
            }
            s->collect = grown;
            s->collect_cap = cap;
        }
        memcpy(s->collect + s->collect_len, line, n);
        s->collect_len += n;
        s->collect[s->collect_len++] = '\n';
        s->collect[s->collect_len] = '\0';
    }
    if (is_err && !s->in_meas && s->n_err_lines < ERR_LINES_MAX) {
        snprintf(s->err_lines[s->n_err_lines], ERR_LINE_LEN, "%s", line);
        s->n_err_lines++;
    }
}

/* ---- ngspice callbacks (plain functions: they find the handle through g_live) ---- */

static int ng_send_char(char *text, int ident, void *user)
{
    (void)ident;
    (void)user;
    hasel_spice *s = g_live;
    if (s == NULL || text == NULL) return 0;
    int is_err = 0;
    const char *line = text;
    if (strncmp(text, "stderr ", 7) == 0) {
        is_err = 1;
        line += 7;
    } else if (strncmp(text, "stdout ", 7) == 0) {
        line += 7;
    }
    capture_line(s, line, is_err);
    return 0;
}

static int ng_controlled_exit(int status, NG_BOOL immediate, NG_BOOL quit, int ident, void *user)
{
    (void)immediate;
    (void)ident;
    (void)user;
    g_dead = 1;
    char detail[HASEL_ERROR_MESSAGE_MAX - 128];
    if (g_live != NULL) compose_message(g_live, detail, sizeof detail);
    else snprintf(detail, sizeof detail, "no message from ngspice");
    snprintf(g_dead_message, sizeof g_dead_message, "ngspice stopped (%s, status %d): %s", quit ? "quit" : "fatal error",
             status, detail);
    return 0; /* ngspice then jumps back into the ngSpice_Circ / ngSpice_Command that called it */
}

static void free_names(hasel_spice *s)
{
    for (size_t i = 0; i < s->n_names; ++i) free(s->names[i]);
    free(s->names);
    free(s->values);
    free(s->perm);
    s->names = NULL;
    s->values = NULL;
    s->perm = NULL;
    s->n_names = 0;
    s->perm_ready = 0;
}

static void callback_fail(hasel_spice *s, int status, const char *what, double t)
{
    if (s->cb_status != HASEL_OK) return;
    s->cb_status = status;
    if (s->cb_err.status == HASEL_OK || s->cb_err.message[0] == '\0') {
        hasel_error_clear(&s->cb_err);
        hasel_error_set(&s->cb_err, status, "%s failed at t = %.9g s (%s)", what, t, hasel_status_text(status));
    } else {
        s->cb_err.status = status;
        hasel_error_prefix(&s->cb_err, "%s at t = %.9g s", what, t);
    }
}

static int ng_send_init_data(pvecinfoall info, int ident, void *user)
{
    (void)ident;
    (void)user;
    hasel_spice *s = g_live;
    if (s == NULL || info == NULL) return 0;
    free_names(s);
    size_t n = info->veccount > 0 ? (size_t)info->veccount : 0;
    s->names = calloc(n ? n : 1, sizeof *s->names);
    s->values = calloc(n ? n : 1, sizeof *s->values);
    s->perm = calloc(n ? n : 1, sizeof *s->perm);
    if (s->names == NULL || s->values == NULL || s->perm == NULL) {
        free_names(s);
        if (s->in_run) callback_fail(s, HASEL_ENOMEM, "storing the vector names", 0.0);
        return 0;
    }
    for (size_t i = 0; i < n; ++i) {
        const char *name = info->vecs[i] && info->vecs[i]->vecname ? info->vecs[i]->vecname : "";
        s->names[i] = strdup(name);
        if (s->names[i] == NULL) {
            s->n_names = i;
            free_names(s);
            if (s->in_run) callback_fail(s, HASEL_ENOMEM, "storing the vector names", 0.0);
            return 0;
        }
    }
    s->n_names = n;
    return 0;
}

static int build_perm(hasel_spice *s, pvecvaluesall all)
{
    for (size_t i = 0; i < s->n_names; ++i) {
        const char *name = all->vecsa[i]->name;
        size_t k = 0;
        if (strcmp(s->names[i], name) == 0) k = i;
        else {
            for (k = 0; k < s->n_names; ++k)
                if (strcmp(s->names[k], name) == 0) break;
            if (k == s->n_names) return HASEL_EINTERNAL;
        }
        s->perm[i] = k;
    }
    s->perm_ready = 1;
    return HASEL_OK;
}

static int ng_send_data(pvecvaluesall all, int count, int ident, void *user)
{
    (void)count;
    (void)ident;
    (void)user;
    hasel_spice *s = g_live;
    if (s == NULL || !s->in_run || all == NULL) return 0;
    s->stats.accepted++;
    double t = NAN;
    for (int i = 0; i < all->veccount; ++i)
        if (all->vecsa[i]->is_scale) {
            t = all->vecsa[i]->creal;
            break;
        }
    s->stats.last_time = t;
    if (s->cb_status != HASEL_OK || s->cb == NULL || s->cb->accepted == NULL) return 0;
    if (s->names == NULL || (size_t)all->veccount != s->n_names) {
        callback_fail(s, HASEL_EINTERNAL, "matching ngspice's vectors to their names", t);
        return 0;
    }
    if (!s->perm_ready && build_perm(s, all) != HASEL_OK) {
        callback_fail(s, HASEL_EINTERNAL, "matching ngspice's vectors to their names", t);
        return 0;
    }
    for (size_t i = 0; i < s->n_names; ++i) s->values[s->perm[i]] = all->vecsa[i]->creal;
    int st = s->cb->accepted(s->user, t, s->values, s->n_names, &s->cb_err);
    if (st != HASEL_OK) callback_fail(s, st, "accepted-point callback", t);
    return 0;
}

static source_value *find_source(hasel_spice *s, const char *name)
{
    /* ngspice asks for the sources in the same order on every iteration, which may run backwards
     * through the list: try the one before the last first, then those after it, so that N sources
     * cost N comparisons per iteration, not N^2 / 2. It passes its instance's own name, the same
     * pointer at every call: the neighbours are tried by address before any name is read (a
     * strcmp with the wrong neighbour read its name's line at every call, docs/performance.md). */
    if (s->n_sources > 0) {
        const size_t n = s->n_sources, near[3] = {(s->source_hint + n - 1) % n, (s->source_hint + 1) % n, s->source_hint};
        for (int k = 0; k < 3; ++k)
            if (s->sources[near[k]].key == name) {
                s->source_hint = near[k];
                return &s->sources[near[k]];
            }
    }
    for (size_t k = 0; k < s->n_sources; ++k) {
        const size_t off = k == 0 ? s->n_sources - 1 : k == s->n_sources - 1 ? 0 : k;
        const size_t i = (s->source_hint + off) % s->n_sources;
        if (s->sources[i].key == name || strcmp(s->sources[i].name, name) == 0) {
            s->sources[i].key = name;
            s->source_hint = i;
            return &s->sources[i];
        }
    }
    if (s->n_sources == s->cap_sources) {
        size_t cap = s->cap_sources ? 2 * s->cap_sources : 8;
        source_value *grown = realloc(s->sources, cap * sizeof *grown);
        if (grown == NULL) return NULL;
        s->sources = grown;
        s->cap_sources = cap;
    }
    char *copy = strdup(name);
    if (copy == NULL) return NULL;
    s->sources[s->n_sources] = (source_value){copy, 0.0, name};
    return &s->sources[s->n_sources++];
}

static int external_source(double *value, double t, char *name, int ident, void *user)
{
    (void)ident;
    (void)user;
    hasel_spice *s = g_live;
    *value = 0.0;
    if (s == NULL || name == NULL) return 0;
    s->stats.source_calls++;
    source_value *held = find_source(s, name);
    if (held == NULL) {
        callback_fail(s, HASEL_ENOMEM, "remembering an external source", t);
        return 0;
    }
    if (s->cb_status != HASEL_OK || !s->in_run) {
        *value = held->value;
        return 0;
    }
    if (s->cb == NULL || s->cb->source == NULL) {
        hasel_error_set(&s->cb_err, HASEL_EINVAL, "external source '%s' but no source callback", name);
        callback_fail(s, HASEL_EINVAL, "source callback", t);
        return 0;
    }
    double v = held->value;
    int st = s->cb->source(s->user, name, t, &v, &s->cb_err);
    if (st == HASEL_OK && !isfinite(v)) {
        hasel_error_set(&s->cb_err, HASEL_ERANGE, "external source '%s' = %g is not finite", name, v);
        st = HASEL_ERANGE;
    }
    if (st != HASEL_OK) {
        char what[96];
        snprintf(what, sizeof what, "source callback for '%.60s'", name);
        callback_fail(s, st, what, t);
        *value = held->value;
        return 0;
    }
    held->value = v;
    *value = v;
    return 0;
}

static int ng_get_vsrc(double *value, double t, char *name, int ident, void *user)
{
    return external_source(value, t, name, ident, user);
}

static int ng_get_isrc(double *value, double t, char *name, int ident, void *user)
{
    return external_source(value, t, name, ident, user);
}

static int ng_get_sync(double t, double *delta, double olddelta, int redostep, int ident, int location, void *user)
{
    (void)ident;
    (void)user;
    hasel_spice *s = g_live;
    if (s == NULL || !s->in_run) return 0;
    s->stats.sync_calls++;
    if (location == 1 && redostep) s->stats.rejected++;
    if (s->cb_status != HASEL_OK) {
        /* Passive after a failure: stride towards tstop so that the run ends soon (never past
         * it, never backwards; ngspice still cuts the step if Newton or the LTE test fail). */
        if (location == 0 && isfinite(s->run_tstop)) {
            double rest = s->run_tstop - t;
            if (rest > 0 && *delta < 0.5 * rest) *delta = 0.5 * rest;
        }
        return 0;
    }
    if (s->cb == NULL || s->cb->sync == NULL) return 0;
    double d = *delta;
    int reject = 0;
    int st = s->cb->sync(s->user, t, &d, olddelta, redostep, location, &reject, &s->cb_err);
    if (st == HASEL_OK && !(isfinite(d) && d > 0)) {
        hasel_error_set(&s->cb_err, HASEL_EINVAL, "sync callback set delta = %g (must be finite and > 0)", d);
        st = HASEL_EINVAL;
    }
    if (st != HASEL_OK) {
        callback_fail(s, st, "sync callback", t);
        return 0;
    }
    *delta = d;
    if (location == 1 && !redostep && reject) {
        s->stats.rejected++;
        return 1;
    }
    return 0;
}

/* ---- entering and leaving ngspice: private folder, C locale, fresh capture ---- */

typedef struct guard {
    int cwd_fd;
    char cwd[DIR_MAX];
    locale_t old_locale;
} guard;

static int alive(const hasel_spice *s, hasel_error *err)
{
    if (s == NULL) return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: NULL handle");
    if (g_dead) return hasel_error_set(err, HASEL_EEXTERNAL, "%s; ngspice cannot be used again in this process",
                                       g_dead_message);
    if (g_live != s) return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: handle is not the live instance");
    if (s->in_run) return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: call not allowed inside a run callback");
    return HASEL_OK;
}

static int enter(hasel_spice *s, guard *g, hasel_error *err)
{
    g->cwd[0] = '\0';
    g->cwd_fd = open(".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (g->cwd_fd < 0 && getcwd(g->cwd, sizeof g->cwd) == NULL)
        return hasel_error_set(err, HASEL_EIO, "ngspice bridge: cannot remember the working directory: %s",
                               strerror(errno));
    if (chdir(s->dir) != 0) {
        int e = errno;
        if (g->cwd_fd >= 0) close(g->cwd_fd);
        return hasel_error_set(err, HASEL_EIO, "ngspice bridge: cannot enter %s: %s", s->dir, strerror(e));
    }
    g->old_locale = uselocale(s->c_locale);
    s->out_len = 0;
    s->out[0] = '\0';
    s->n_err_lines = 0;
    s->in_meas = 0;
    return HASEL_OK;
}

static int leave(guard *g, hasel_error *err)
{
    uselocale(g->old_locale);
    int failed = 0, e = 0;
    if (g->cwd_fd >= 0) {
        if (fchdir(g->cwd_fd) != 0) failed = 1, e = errno;
        close(g->cwd_fd);
    } else if (chdir(g->cwd) != 0) {
        failed = 1, e = errno;
    }
    if (failed)
        return hasel_error_set(err, HASEL_EIO, "ngspice bridge: cannot return to the working directory: %s",
                               strerror(e));
    return HASEL_OK;
}

/* Runs one ngspice command (a fixed string of ours or a validated analysis). */
static int command(const char *cmd)
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", cmd);
    return ngSpice_Command(buf);
}

/* ---- the API ---- */

static int make_folder(hasel_spice *s, hasel_error *err)
{
    const char *tmp = getenv("TMPDIR");
    if (tmp == NULL || tmp[0] != '/') tmp = "/tmp";
    int w = snprintf(s->dir, sizeof s->dir, "%s/haselsim-ngspice-XXXXXX", tmp);
    if (w < 0 || (size_t)w >= sizeof s->dir)
        return hasel_error_set(err, HASEL_EIO, "ngspice bridge: TMPDIR path too long");
    if (mkdtemp(s->dir) == NULL)
        return hasel_error_set(err, HASEL_EIO, "ngspice bridge: cannot create a private folder under %s: %s", tmp,
                               strerror(errno));
    s->have_dir = 1;
    char path[DIR_MAX + 16];
    snprintf(path, sizeof path, "%s/.spiceinit", s->dir);
    FILE *f = fopen(path, "w");
    if (f == NULL)
        return hasel_error_set(err, HASEL_EIO, "ngspice bridge: cannot write %s: %s", path, strerror(errno));
    s->have_spiceinit = 1;
    int bad = fputs("* haselsim: private start-up file. Its presence stops ngspice from reading the user's\n"
                    "* ~/.spiceinit (ngspice sources ./.spiceinit instead of it). Intentionally empty.\n",
                    f) < 0;
    if (fclose(f) != 0 || bad)
        return hasel_error_set(err, HASEL_EIO, "ngspice bridge: cannot write %s", path);
    return HASEL_OK;
}

static void remove_folder(hasel_spice *s)
{
    if (s->have_dir) {
        char raw[DIR_MAX + 16];
        snprintf(raw, sizeof raw, "%s/haselsim.raw", s->dir);
        (void)unlink(raw);
    }
    if (s->have_spiceinit) {
        char path[DIR_MAX + 16];
        snprintf(path, sizeof path, "%s/.spiceinit", s->dir);
        (void)unlink(path);
        s->have_spiceinit = 0;
    }
    if (s->have_dir) {
        (void)rmdir(s->dir);
        s->have_dir = 0;
    }
}

static void destroy(hasel_spice *s)
{
    if (g_live == s) g_live = NULL;
    remove_folder(s);
    free_names(s);
    for (size_t i = 0; i < s->n_sources; ++i) free(s->sources[i].name);
    free(s->sources);
    if (s->c_locale != (locale_t)0) freelocale(s->c_locale);
    free(s);
}

int hasel_spice_create(hasel_spice **out, hasel_error *err)
{
    if (out == NULL) return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: NULL output handle");
    *out = NULL;
    if (g_dead)
        return hasel_error_set(err, HASEL_EEXTERNAL, "%s; ngspice cannot be used again in this process",
                               g_dead_message);
    if (g_live != NULL) return hasel_error_set(err, HASEL_EINVAL, "one ngspice instance per process");
    hasel_spice *s = calloc(1, sizeof *s);
    if (s == NULL) return hasel_error_set(err, HASEL_ENOMEM, "ngspice bridge: out of memory");
    s->tran_tstop = NAN;
    s->run_tstop = NAN;
    s->stats.last_time = NAN;
    s->c_locale = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    if (s->c_locale == (locale_t)0) {
        destroy(s);
        return hasel_error_set(err, HASEL_ENOMEM, "ngspice bridge: cannot create the C locale");
    }
    int st = make_folder(s, err);
    if (st != HASEL_OK) {
        destroy(s);
        return st;
    }
    g_live = s;
    if (!g_initialised) {
        guard g;
        st = enter(s, &g, err);
        if (st != HASEL_OK) {
            destroy(s);
            return st;
        }
        /* SendStat and BGThreadRunning are not wanted; SendInitData must be non-NULL for SendData. */
        int rc = ngSpice_Init(ng_send_char, NULL, ng_controlled_exit, ng_send_data, ng_send_init_data, NULL, NULL);
        int ident = 0;
        if (rc == 0) rc = ngSpice_Init_Sync(ng_get_vsrc, ng_get_isrc, ng_get_sync, &ident, NULL);
        st = leave(&g, err);
        if (rc != 0 || g_dead) {
            char msg[HASEL_ERROR_MESSAGE_MAX - 64];
            compose_message(s, msg, sizeof msg);
            destroy(s);
            return hasel_error_set(err, HASEL_EEXTERNAL, "ngspice initialisation failed: %s", msg);
        }
        g_initialised = 1;
        if (st != HASEL_OK) {
            destroy(s);
            return st;
        }
    }
    *out = s;
    return HASEL_OK;
}

/* Removes the loaded circuit and every plot; ignores ngspice's complaints (they are captured). */
static void cleanup_ngspice(hasel_spice *s)
{
    command("destroy all");
    if (s->loaded) command("remcirc");
    ngSpice_Command(NULL); /* clears ngspice's command memory */
    s->loaded = 0;
    free_names(s);
}

int hasel_spice_reset(hasel_spice *s, hasel_error *err)
{
    int st = alive(s, err);
    if (st != HASEL_OK) return st;
    guard g;
    st = enter(s, &g, err);
    if (st != HASEL_OK) return st;
    cleanup_ngspice(s);
    st = leave(&g, err);
    if (g_dead) return hasel_error_set(err, HASEL_EEXTERNAL, "%s", g_dead_message);
    s->tran_tstop = NAN;
    return st;
}

/* tstop of ".tran tstep tstop ..." (or "tran tstep tstop ..."), NAN if absent or not a plain number. */
static double parse_tstop(const char *line)
{
    while (isspace((unsigned char)*line)) ++line;
    if (*line == '.') ++line;
    if (strncasecmp(line, "tran", 4) != 0 || !(isspace((unsigned char)line[4]))) return NAN;
    char tok[2][64];
    int n = sscanf(line + 4, "%63s %63s", tok[0], tok[1]);
    if (n != 2) return NAN;
    double v = NAN;
    if (hasel_units_parse(tok[1], "tstop", &v, NULL) != HASEL_OK || !(v > 0)) return NAN;
    return v;
}

int hasel_spice_load(hasel_spice *s, const char *const *lines, size_t n, hasel_error *err)
{
    int st = alive(s, err);
    if (st != HASEL_OK) return st;
    if (lines == NULL || n == 0) return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: no netlist lines");
    for (size_t i = 0; i < n; ++i) {
        if (lines[i] == NULL) return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: netlist line %zu is NULL", i + 1);
        if (strpbrk(lines[i], "\r\n") != NULL)
            return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: netlist line %zu contains a line break", i + 1);
    }
    const char *last = lines[n - 1];
    while (isspace((unsigned char)*last)) ++last;
    int has_end = n > 1 && strncasecmp(last, ".end", 4) == 0 && (last[4] == '\0' || isspace((unsigned char)last[4]));
    size_t total = n + (has_end ? 0 : 1);
    char **copy = calloc(total + 1, sizeof *copy);
    if (copy == NULL) return hasel_error_set(err, HASEL_ENOMEM, "ngspice bridge: out of memory");
    for (size_t i = 0; i < total && st == HASEL_OK; ++i) {
        copy[i] = strdup(i < n ? lines[i] : ".end");
        if (copy[i] == NULL) st = hasel_error_set(err, HASEL_ENOMEM, "ngspice bridge: out of memory");
    }
    guard g;
    if (st == HASEL_OK) st = enter(s, &g, err);
    if (st == HASEL_OK) {
        if (s->loaded) cleanup_ngspice(s);
        s->tran_tstop = NAN;
        for (size_t i = 1; i < n && !isfinite(s->tran_tstop); ++i)
            if (lines[i][strspn(lines[i], " \t")] == '.') s->tran_tstop = parse_tstop(lines[i]);
        s->out_len = 0;
        s->n_err_lines = 0;
        int rc = ngSpice_Circ(copy);
        s->loaded = 1;
        int failed = rc != 0 || g_dead || any_error_line(s);
        char msg[HASEL_ERROR_MESSAGE_MAX - 64];
        if (failed) {
            compose_message(s, msg, sizeof msg);
            if (!g_dead) {
                /* Leave nothing half-loaded behind; keep the failing call's output for the caller. */
                char keep_out[HASEL_SPICE_OUTPUT_MAX];
                size_t keep_len = s->out_len;
                memcpy(keep_out, s->out, keep_len + 1);
                cleanup_ngspice(s);
                memcpy(s->out, keep_out, keep_len + 1);
                s->out_len = keep_len;
            }
        }
        int st2 = leave(&g, err);
        if (failed) {
            if (g_dead)
                st = hasel_error_set(err, HASEL_EPARSE,
                                     "ngspice: %s (fatal in ngspice 39: the instance is dead, restart the process)", msg);
            else
                st = hasel_error_set(err, HASEL_EPARSE, "ngspice: %s", msg);
        } else {
            st = st2;
        }
    }
    for (size_t i = 0; i < total; ++i) free(copy[i]);
    free(copy);
    return st;
}

/* An analysis command: a known analysis word and harmless characters only, so that nothing but an
 * analysis can reach ngspice's command interpreter through it. */
static int check_analysis(const char *a, hasel_error *err)
{
    static const char *const words[] = {"tran", "op", "dc", "ac", NULL};
    size_t len = strlen(a);
    if (len == 0 || len > 200) return hasel_error_set(err, HASEL_EINVAL, "analysis '%.40s': empty or too long", a);
    for (const char *p = a; *p != '\0'; ++p)
        if (!(isalnum((unsigned char)*p) || *p == ' ' || *p == '.' || *p == '+' || *p == '-' || *p == '_' || *p == '='))
            return hasel_error_set(err, HASEL_EINVAL, "analysis '%.60s': character '%c' not allowed", a, *p);
    for (const char *const *w = words; *w != NULL; ++w) {
        size_t n = strlen(*w);
        if (strncasecmp(a, *w, n) == 0 && (a[n] == '\0' || a[n] == ' ')) return HASEL_OK;
    }
    return hasel_error_set(err, HASEL_EINVAL, "analysis '%.60s': must start with tran, op, dc or ac", a);
}

int hasel_spice_run(hasel_spice *s, const char *analysis, const hasel_spice_callbacks *cb, void *user,
                    hasel_error *err)
{
    int st = alive(s, err);
    if (st != HASEL_OK) return st;
    if (!s->loaded) return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: no circuit loaded");
    if (analysis != NULL && (st = check_analysis(analysis, err)) != HASEL_OK) return st;
    guard g;
    st = enter(s, &g, err);
    if (st != HASEL_OK) return st;
    free_names(s);
    for (size_t i = 0; i < s->n_sources; ++i) free(s->sources[i].name);
    s->n_sources = 0;
    s->cb = cb;
    s->user = user;
    s->cb_status = HASEL_OK;
    hasel_error_clear(&s->cb_err);
    memset(&s->stats, 0, sizeof s->stats);
    s->stats.last_time = NAN;
    s->run_tstop = analysis != NULL ? parse_tstop(analysis) : s->tran_tstop;
    s->in_run = 1;
    int rc = command(analysis != NULL ? analysis : "run");
    s->in_run = 0;
    s->cb = NULL;
    s->user = NULL;
    st = leave(&g, err);
    if (g_dead) return hasel_error_set(err, HASEL_EEXTERNAL, "%s", g_dead_message);
    if (s->cb_status != HASEL_OK) return hasel_error_set(err, s->cb_status, "%s", s->cb_err.message);
    if (rc != 0 || any_error_line(s)) {
        char msg[HASEL_ERROR_MESSAGE_MAX - 64];
        compose_message(s, msg, sizeof msg);
        if (analysis == NULL && ci_contains(msg, "simulation not started"))
            return hasel_error_set(err, HASEL_EINVAL, "ngspice: %s: the netlist has no analysis line (.tran, .op ...)",
                                   msg);
        return hasel_error_set(err, HASEL_ESOLVER, "ngspice: %s", msg);
    }
    if (isfinite(s->run_tstop)) {
        double t = s->stats.last_time;
        if (!(t >= s->run_tstop * (1 - 1e-6)))
            return hasel_error_set(err, HASEL_ESOLVER, "ngspice: transient stopped at t = %.9g s before tstop = %.9g s",
                                   t, s->run_tstop);
    }
    return st;
}

int hasel_spice_vector_names(hasel_spice *s, const char *const **names, size_t *n, hasel_error *err)
{
    if (s == NULL || names == NULL || n == NULL)
        return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: NULL argument");
    if (s->names == NULL) return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: no plot yet (run first)");
    *names = (const char *const *)s->names;
    *n = s->n_names;
    return HASEL_OK;
}

int hasel_spice_get_vector(hasel_spice *s, const char *name, double **copy, size_t *n, hasel_error *err)
{
    if (copy == NULL || n == NULL || name == NULL)
        return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: NULL argument");
    *copy = NULL;
    *n = 0;
    int st = alive(s, err);
    if (st != HASEL_OK) return st;
    char buf[256];
    if (strlen(name) >= sizeof buf) return hasel_error_set(err, HASEL_EINVAL, "vector name too long");
    snprintf(buf, sizeof buf, "%s", name);
    guard g;
    st = enter(s, &g, err);
    if (st != HASEL_OK) return st;
    /* ngGet_Vec_Info returns one static struct that the next call overwrites: copy out at once. */
    pvector_info vi = ngGet_Vec_Info(buf);
    if (vi == NULL) {
        st = hasel_error_set(err, HASEL_EINVAL, "ngspice: no vector '%s' in the current plot", name);
    } else if (vi->v_realdata == NULL || vi->v_length < 0) {
        st = hasel_error_set(err, HASEL_EINVAL, "ngspice: vector '%s' is not real", name);
    } else {
        size_t len = (size_t)vi->v_length;
        double *data = malloc((len ? len : 1) * sizeof *data);
        if (data == NULL) {
            st = hasel_error_set(err, HASEL_ENOMEM, "ngspice bridge: out of memory");
        } else {
            if (len) memcpy(data, vi->v_realdata, len * sizeof *data);
            *copy = data;
            *n = len;
        }
    }
    int st2 = leave(&g, err);
    if (st == HASEL_OK && st2 != HASEL_OK) {
        free(*copy);
        *copy = NULL;
        *n = 0;
        st = st2;
    }
    return st;
}

int hasel_spice_breakpoint(hasel_spice *s, double t, hasel_error *err)
{
    if (s == NULL || g_live != s || !s->in_run)
        return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: breakpoints only during a run (from a callback)");
    if (!isfinite(t) || t < 0) return hasel_error_set(err, HASEL_EINVAL, "breakpoint at t = %g s", t);
    if (!ngSpice_SetBkpt(t)) return hasel_error_set(err, HASEL_EINVAL, "ngspice refused a breakpoint at t = %g s", t);
    return HASEL_OK;
}

int hasel_spice_listing(hasel_spice *s, char **text, hasel_error *err)
{
    if (text == NULL) return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: NULL argument");
    *text = NULL;
    int st = alive(s, err);
    if (st != HASEL_OK) return st;
    if (!s->loaded) return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: no circuit loaded");
    guard g;
    st = enter(s, &g, err);
    if (st != HASEL_OK) return st;
    s->collect_cap = 4096;
    s->collect_len = 0;
    s->collect_failed = 0;
    s->collect = malloc(s->collect_cap);
    if (s->collect != NULL) {
        s->collect[0] = '\0';
        command("listing e");
    }
    char *got = s->collect;
    int failed = got == NULL || s->collect_failed;
    s->collect = NULL;
    st = leave(&g, err);
    if (g_dead) st = hasel_error_set(err, HASEL_EEXTERNAL, "%s", g_dead_message);
    else if (failed) st = hasel_error_set(err, HASEL_ENOMEM, "ngspice bridge: out of memory for the listing");
    if (st != HASEL_OK) {
        free(got);
        return st;
    }
    *text = got;
    return HASEL_OK;
}

/* Copies src to dest through a temporary name in dest's folder, renamed at the end: a failed copy
 * leaves no partial dest. */
static int copy_file_atomic(const char *src, const char *dest, hasel_error *err)
{
    char tmp[DIR_MAX + 32];
    if (snprintf(tmp, sizeof tmp, "%s.tmp%ld", dest, (long)getpid()) >= (int)sizeof tmp)
        return hasel_error_set(err, HASEL_EINVAL, "path too long: %s", dest);
    FILE *in = fopen(src, "rb");
    if (in == NULL) return hasel_error_set(err, HASEL_EIO, "ngspice wrote no raw file (%s): %s", src, strerror(errno));
    FILE *out = fopen(tmp, "wb");
    if (out == NULL) {
        int e = errno;
        fclose(in);
        return hasel_error_set(err, HASEL_EIO, "%s: %s", dest, strerror(e));
    }
    char buf[65536];
    size_t n;
    int bad = 0;
    while ((n = fread(buf, 1, sizeof buf, in)) > 0)
        if (fwrite(buf, 1, n, out) != n) bad = 1;
    if (ferror(in)) bad = 1;
    fclose(in);
    if (fclose(out) != 0) bad = 1;
    if (bad || rename(tmp, dest) != 0) {
        int e = errno;
        remove(tmp);
        return hasel_error_set(err, HASEL_EIO, "%s: cannot write: %s", dest, strerror(e));
    }
    return HASEL_OK;
}

int hasel_spice_write_raw(hasel_spice *s, const char *dest, hasel_error *err)
{
    if (dest == NULL || dest[0] == '\0') return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: no raw file name");
    int st = alive(s, err);
    if (st != HASEL_OK) return st;
    if (s->names == NULL) return hasel_error_set(err, HASEL_EINVAL, "ngspice bridge: no plot to write (run first)");
    /* ngspice writes into the private folder under a fixed name (no user path reaches its command
     * line); then the file is copied to dest. */
    guard g;
    st = enter(s, &g, err);
    if (st != HASEL_OK) return st;
    remove("haselsim.raw");
    command("write haselsim.raw");
    st = leave(&g, err);
    if (g_dead) return hasel_error_set(err, HASEL_EEXTERNAL, "%s", g_dead_message);
    if (st != HASEL_OK) return st;
    char src[DIR_MAX + 16];
    snprintf(src, sizeof src, "%s/haselsim.raw", s->dir);
    st = copy_file_atomic(src, dest, err);
    remove(src);
    return st;
}

const char *hasel_spice_output(const hasel_spice *s)
{
    return s != NULL ? s->out : "";
}

void hasel_spice_get_stats(const hasel_spice *s, hasel_spice_stats *stats)
{
    if (stats == NULL) return;
    if (s == NULL) {
        memset(stats, 0, sizeof *stats);
        stats->last_time = NAN;
        return;
    }
    *stats = s->stats;
}

int hasel_spice_is_dead(void)
{
    return g_dead;
}

void hasel_spice_free(hasel_spice *s)
{
    if (s == NULL || s->in_run) return; /* never from inside a run: ngspice still uses the handle */
    if (g_live == s && !g_dead) {
        guard g;
        if (enter(s, &g, NULL) == HASEL_OK) {
            cleanup_ngspice(s);
            (void)leave(&g, NULL);
        }
    }
    destroy(s);
}
