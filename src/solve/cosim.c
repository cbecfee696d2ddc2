/* Lock-step co-simulation of a driver netlist and the fibres' mechanics (see cosim.h and
 * docs/cosimulation.md). The only state the ngspice callbacks read is committed state: the
 * source callback is a pure function of t and of what the last accepted point committed. */
#include "cosim.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <strings.h>
#include <time.h>

#include "../circuit/netlist.h"
#include "../circuit/netlist_policy.h"
#include "../circuit/ngspice_bridge.h"
#include "../circuit/fibre_names.h"
#include "../name_index.h"
#include "../fibre/breakdown.h"
#include "../scene/scene.h"

#define TERMINAL_MAX 8
/* From this many fibres on, the measures that pay at scale: each fibre's C(alpha) tabulated,
 * ngspice's pivot threshold lowered, all fibres' mechanics advanced by one integrator (their lanes,
 * transient.h hasel_transient_begin_lanes). Below it the run is
 * the reference path exactly: the circuit dominates there, and a switching driver's waveforms
 * amplify any change (the flyback's energy moves 4e-3 under a 1e-8 change of C: docs/performance.md). */
#define SCALE_FIBRES 8
#ifndef HASEL_COSIM_PIVREL
#define HASEL_COSIM_PIVREL "1e-11"
#endif /* elements of a fibre's subcircuit at its + node */

/* The voltage a fibre's stepper sees: linear from its committed point to the last accepted point
 * (every fibre is advanced at every accepted point). */
#define HISTORY_MAX 2
typedef struct {
    size_t n; /* accepted points held since (and including) the committed one */
    double t[HISTORY_MAX], v[HISTORY_MAX];
} segment;

static void segment_input(void *user, double t, double *v, double *dvdt)
{
    const segment *s = user;
    const size_t n = s->n;
    if (n < 2 || !(s->t[n - 1] > s->t[0])) {
        *dvdt = 0.0;
        *v = n ? s->v[n - 1] : 0.0;
        return;
    }
    *dvdt = (s->v[n - 1] - s->v[0]) / (s->t[n - 1] - s->t[0]);
    *v = s->v[0] + *dvdt * (t - s->t[0]);
}

/* The history from the committed point t0 (voltage v0) on. */
static void segment_restart(segment *s, double t0, double v0)
{
    s->n = 1;
    s->t[0] = t0;
    s->v[0] = v0;
}

/* What every accepted point reads of every fibre comes first and the model (2.7 kB, read by
 * its stepper) last, so that those fields share a few cache lines (the callback's cache misses at
 * 80 fibres: 7 % fewer, docs/performance.md). Records are aligned to the cache line, the first
 * line what the accepted-point callback reads, the second what ngspice's Newton iterations ask
 * (cb_source), the third the current's terms: unaligned, records of 2.6 kB straddled those lines
 * differently fibre by fibre (eleventh round). */
typedef struct {
    _Alignas(64) long ip;        /* indices of its nodes in the accepted vector (-1: ground) */
    long in;
    long id;                     /* its internal node d, between the active layer and the trapped charge
                                  * (in, without charge retention: hasel_fibre_slim has no d) */
    long iq;                     /* the vector holding its capacitor's charge (-1: none) */
    double v_last, q_last, dvdt; /* at the last accepted point; dv/dt over the last step */
    double vb;                   /* the larger of its terminal and active-layer voltages there, V */
    double t_c, alpha_c, rate_c; /* committed state */
    double alpha_lo, alpha_hi;   /* its pouch's stroke, alpha0 to alpha_end (circuit_alpha, at every
                                  * Newton iteration: the model's lines stay out of the cache) */
    double cache_t, cache_c;     /* the capacitance last answered, and for which t; valid while */
    const char *asked;           /* the address of its source's name as ngspice asks for it (fixed in a run) */
    int cache_ok;                /* the committed state has not changed (Newton asks many times) */
    uint32_t nt;
    int32_t ti[TERMINAL_MAX];    /* currents into its + node, and their signs */
    double ts[TERMINAL_MAX];
    double bkpt;                 /* the stop time last given to ngspice as a breakpoint (0: none) */
    hasel_capacitance_table *table; /* its C(alpha), tabulated once (NULL: the one of the fibre before, or none) */
    hasel_transient_stepper *st;  /* its stepper: its own, or its group's (lead: it advances the group) */
    size_t lane;                  /* its lane in st */
    int lead;
    segment seg;
    hasel_model model;          /* the scene's model, its voltage from `seg` */
} fibre_state;

_Static_assert(offsetof(fibre_state, t_c) == 64 && offsetof(fibre_state, cache_ok) == 128 &&
                   offsetof(fibre_state, ts) + 2 * sizeof(double) <= 192,
               "a fibre record's first three lines: the point's fields, Newton's, the current's terms");

typedef struct {
    const hasel_cosim_options *o;
    hasel_cosim_result *r;
    hasel_netlist *nl;
    hasel_spice *spice;
    fibre_state *f;
    size_t nf;
    int lanes;       /* the fibres' mechanics advanced in groups, a group's lanes by one integrator (0: a stepper each) */
    int indexed;     /* vector indices looked up (at the first accepted point) */
    size_t hint;     /* the fibre ngspice asked for last (it asks in the same order every time) */
    double t_last;   /* last accepted time */
    double i_last;   /* the fibres' total current at t_last, A */
    double i2;       /* integral of its square, A^2 s */
    long *node;      /* vector indices of the circuit's node voltages (the runaway watch) */
    size_t *supply;  /* the audit's elements that are the driver's sources (source_power) */
    size_t nsupply;
    size_t nnode;
    double wall0;    /* s, monotonic clock at the start (progress) */
    double progress_next; /* s, wall clock of the next progress report */
    int progress_shown;
} cosim_ctx;

static double now_s(void);

/* At most four reports a second, none in the first second: short runs stay quiet. */
static void report_progress(cosim_ctx *c, double t)
{
    if (c->o->progress == NULL) return;
    const double w = now_s();
    if (w < c->progress_next) return;
    if (c->progress_next == 0.0) {
        c->progress_next = c->wall0 + 1.0;
        if (w < c->progress_next) return;
    }
    c->progress_next = w + 0.25;
    c->progress_shown = 1;
    c->o->progress(c->o->progress_user, t, c->o->mech.t_end, 0);
}

/* The angle the circuit uses at t: the prescribed path, or the committed state's linear predictor. */
static int circuit_alpha(const cosim_ctx *c, size_t i, double t, double *alpha, hasel_error *err)
{
    const fibre_state *f = &c->f[i];
    if (c->o->path != NULL) {
        double rate;
        if (c->o->path(c->o->path_user, i, t, alpha, &rate) != 0)
            return hasel_error_set(err, HASEL_EINVAL, "the prescribed path failed at t = %.9g s", t);
        return HASEL_OK;
    }
    double a = f->alpha_c + f->rate_c * (t - f->t_c);
    if (a < f->alpha_lo) a = f->alpha_lo;
    if (a > f->alpha_hi) a = f->alpha_hi;
    *alpha = a;
    return HASEL_OK;
}

/* The fibre whose control source ngspice asks for. It asks in the same order at every iteration,
 * forwards or backwards through the netlist (ngspice keeps its instances in reverse order): the
 * fibres either side of the last one answer almost every call, without a search over all of them. */
static long source_index(cosim_ctx *c, const char *name)
{
    const size_t n = c->nf;
    if (n == 0) return -1;
    /* By address first: ngspice passes its instance's own name, the same pointer at every call. */
    const size_t near[2] = {(c->hint + 1) % n, (c->hint + n - 1) % n};
    for (int k = 0; k < 2; ++k)
        if (c->f[near[k]].asked == name) return (long)(c->hint = near[k]);
    long i = -1;
    for (int k = 0; k < 2 && i < 0; ++k)
        if (strcasecmp(c->nl->fibres[near[k]].source, name) == 0) i = (long)(c->hint = near[k]);
    if (i < 0) i = hasel_netlist_fibre_index(c->nl, name, &c->hint);
    if (i >= 0) c->f[i].asked = name;
    return i;
}

static int cb_source(void *user, const char *name, double t, double *value, hasel_error *err)
{
    cosim_ctx *c = user;
    long i = source_index(c, name);
    if (i < 0) return hasel_error_set(err, HASEL_EINVAL, "ngspice asked for an unknown external source '%s'", name);
    fibre_state *f = &c->f[i];
    if (f->cache_ok && f->cache_t == t) {
        *value = f->cache_c;
        return HASEL_OK;
    }
    double alpha;
    int s = circuit_alpha(c, (size_t)i, t, &alpha, err);
    hasel_capacitance_value cv;
    if (s == HASEL_OK) s = f->model.capacitance->eval(&f->model.pouch, alpha, f->model.precision, &cv, err);
    if (s != HASEL_OK) return s;
    *value = f->model.count * cv.capacitance;
    f->cache_t = t;
    f->cache_c = *value;
    f->cache_ok = 1;
    return HASEL_OK;
}

static int cb_sync(void *user, double t, double *delta, double olddelta, int redostep, int location, int *reject,
                   hasel_error *err)
{
    (void)t;
    (void)olddelta;
    (void)redostep;
    (void)reject;
    (void)err;
    cosim_ctx *c = user;
    if (location != 0) return HASEL_OK;
    /* A priori: no fibre's predicted angle may move more than coupling_tol in one step. */
    double cap = c->o->max_step;
    for (size_t i = 0; c->o->path == NULL && i < c->nf; ++i) {
        const double rate = fabs(c->f[i].rate_c);
        if (rate > 0.0 && c->o->coupling_tol / rate < cap) cap = c->o->coupling_tol / rate;
    }
    /* And no fibre's voltage may move more than voltage_step at the last step's rate: the energy
     * integrals want the fast electrical transients (a switch closing onto a fibre) resolved. */
    for (size_t i = 0; c->o->voltage_step > 0.0 && i < c->nf; ++i) {
        const double rate = fabs(c->f[i].dvdt);
        if (rate > 0.0 && c->o->voltage_step / rate < cap) cap = c->o->voltage_step / rate;
    }
    /* Never below a millionth of the step cap: a runaway circuit (v growing without bound) must end
     * in ngspice's own "timestep too small", not in ever smaller steps of ours. */
    if (cap < 1e-6 * c->o->max_step) cap = 1e-6 * c->o->max_step;
    if (*delta > cap) *delta = cap;
    return HASEL_OK;
}

static int node_index(const hasel_name_index *names, const char *node, long *out, hasel_error *err)
{
    if (strcmp(node, "0") == 0 || strcasecmp(node, "gnd") == 0) {
        *out = -1;
        return HASEL_OK;
    }
    *out = hasel_name_index_find(names, node);
    if (*out < 0) return hasel_error_set(err, HASEL_EINTERNAL, "no vector for node '%s'", node);
    return HASEL_OK;
}

static double vec(const double *values, long i) { return i < 0 ? 0.0 : values[i]; }

static int is_supply(const hasel_audit_element *e)
{
    return e->fibre < 0 &&
           (e->kind == HASEL_AUDIT_SOURCE || e->kind == HASEL_AUDIT_CONTROLLED || e->kind == HASEL_AUDIT_CODE_MODEL);
}

static int index_vectors(cosim_ctx *c, hasel_error *err)
{
    const char *const *names = NULL;
    size_t n = 0;
    int s = hasel_spice_vector_names(c->spice, &names, &n, err);
    if (s == HASEL_OK) s = hasel_audit_index(c->r->audit, names, n, err);
    hasel_name_index *ix = s == HASEL_OK ? hasel_name_index_of(names, n) : NULL;
    if (s == HASEL_OK && ix == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    const size_t ne = hasel_audit_count(c->r->audit);
    if (s == HASEL_OK && (c->supply = malloc((ne > 0 ? ne : 1) * sizeof *c->supply)) == NULL)
        s = hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    for (size_t k = 0; s == HASEL_OK && k < ne; ++k)
        if (is_supply(hasel_audit_get(c->r->audit, k))) c->supply[c->nsupply++] = k;
    for (size_t i = 0; s == HASEL_OK && i < c->nf; ++i) {
        fibre_state *f = &c->f[i];
        s = node_index(ix, c->nl->fibres[i].node_p, &f->ip, err);
        if (s == HASEL_OK) s = node_index(ix, c->nl->fibres[i].node_n, &f->in, err);
        if (s != HASEL_OK) break;
        /* The mechanics see the active layer, p to d (docs/dynamics.md, "Charge retention"). */
        char dname[300];
        snprintf(dname, sizeof dname, "%s.d", c->nl->fibres[i].instance);
        const int retention = c->nl->fibres[i].retention;
        f->id = retention ? hasel_name_index_find(ix, dname) : f->in;
        /* A hasel_fibre defined in an included file (an exported table fibre, docs/spice-export.md)
         * would stand in for haselsim's own: its control source would be missing. */
        char vname[300]; /* instance names of any length (the audit's test: 70 characters) */
        snprintf(vname, sizeof vname, "%s#branch", c->nl->fibres[i].source);
        if (hasel_name_index_find(ix, vname) < 0 || (retention && f->id < 0)) {
            s = hasel_error_set(err, HASEL_EINVAL,
                                "%s: fibre %s is not haselsim's hasel_fibre (an included file defines a subcircuit "
                                "of that name, e.g. an exported table fibre: include it only in netlists for "
                                "plain ngspice)",
                                c->nl->path, c->nl->fibres[i].instance);
            break;
        }
        /* ngspice builds `Cf ... Q=` from a G, an L and a B; the L's current is the charge. */
        char qname[300];
        snprintf(qname, sizeof qname, "l.%s.l" HASEL_FIBRE_CAPACITOR "#branch", c->nl->fibres[i].instance);
        f->iq = hasel_name_index_find(ix, qname);
        long ti[TERMINAL_MAX];
        f->nt = (uint32_t)hasel_audit_terminal(c->r->audit, (long)i, c->nl->fibres[i].node_p, ti, f->ts, TERMINAL_MAX);
        for (uint32_t k = 0; k < f->nt; ++k) f->ti[k] = (int32_t)ti[k];
        if (f->nt == 0)
            s = hasel_error_set(err, HASEL_EINTERNAL, "fibre %s: no element at its + node", c->nl->fibres[i].instance);
    }
    if (s == HASEL_OK && c->o->node_limit > 0.0) {
        c->node = malloc((n > 0 ? n : 1) * sizeof *c->node);
        if (c->node == NULL) s = hasel_error_set(err, HASEL_ENOMEM, "out of memory");
        for (size_t k = 0; c->node != NULL && k < n; ++k)
            if (strchr(names[k], '#') == NULL && names[k][0] != '@' && strcmp(names[k], "time") != 0 &&
                strncmp(names[k], "i(", 2) != 0)
                c->node[c->nnode++] = (long)k;
    }
    hasel_name_index_free(ix);
    c->indexed = 1;
    return s;
}

/* A circuit that runs away (a negative resistance, an unbounded source, a floating node) would
 * shrink ngspice's step for ever or overflow: a node beyond the scene's bound ends the run. */
static int runaway_check(const cosim_ctx *c, double t, const double *values, hasel_error *err)
{
    const char *const *names = NULL;
    size_t n = 0;
    for (size_t k = 0; k < c->nnode; ++k) {
        const double v = values[c->node[k]];
        if (isfinite(v) && fabs(v) <= c->o->node_limit) continue;
        hasel_spice_vector_names(c->spice, &names, &n, err);
        return hasel_error_set(err, HASEL_ESOLVER,
                               "%s: node %s reached %.4g V at t = %.6g s, beyond the runaway bound of %.4g V "
                               "([solver] node_limit): the circuit runs away",
                               c->nl->path, (size_t)c->node[k] < n ? names[c->node[k]] : "?", v, t, c->o->node_limit);
    }
    return HASEL_OK;
}

/* Makes room for one more accepted point. */
static int series_grow(hasel_cosim_series *sr, hasel_error *err)
{
    if (sr->n < sr->capacity) return HASEL_OK;
    const size_t cap = sr->capacity ? 2 * sr->capacity : 1024, nf = sr->nfibres;
    double *t = realloc(sr->t, cap * sizeof *t);
    if (t != NULL) sr->t = t;
    double *v = t ? realloc(sr->v, cap * nf * sizeof *v) : NULL;
    if (v != NULL) sr->v = v;
    double *i = v ? realloc(sr->i, cap * nf * sizeof *i) : NULL;
    if (i != NULL) sr->i = i;
    double *p = i ? realloc(sr->supply, cap * sizeof *p) : NULL;
    if (p == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the circuit waveforms");
    sr->supply = p;
    sr->capacity = cap;
    return HASEL_OK;
}

static void lowest(double margin, double t, double alpha, double *min, double *min_t, double *min_alpha)
{
    if (hasel_margin_lower(min, margin)) {
        *min_t = t;
        if (min_alpha != NULL) *min_alpha = alpha;
    }
}

/* Breakdown margins of fibre i at an accepted point: the circuit's voltage, the committed angle. */
static void track_margins(cosim_ctx *c, size_t i, double t, double v, double alpha)
{
    if (v == 0.0) return;
    hasel_breakdown b;
    hasel_breakdown_eval(&c->f[i].model.pouch, fabs(v), &b);
    hasel_cosim_margins *m = &c->r->margins[i];
    lowest(b.film_margin, t, alpha, &m->film, &m->film_t, &m->film_alpha);
    lowest(b.liquid_margin, t, alpha, &m->liquid, &m->liquid_t, &m->liquid_alpha);
    lowest(b.air_margin, t, alpha, &m->air, &m->air_t, NULL);
}

/* Power the driver's sources deliver at the last accepted point, W. Only their entries are read:
 * a pass over every element's at every point cost two cache lines per element (at 320 fibres on
 * a bus, a tenth of the accepted-point callback's misses; docs/performance.md, tenth round). */
static double source_power(const cosim_ctx *c)
{
    double p = 0.0;
    for (size_t k = 0; k < c->nsupply; ++k) p -= hasel_audit_power(c->r->audit, c->supply[k]);
    return p;
}

/* When fibre i is predicted to reach a stop at its present rate, from t (0: not moving towards one). */
static double predicted_hit(const cosim_ctx *c, size_t i, double t)
{
    const fibre_state *f = &c->f[i];
    const hasel_pouch *p = &f->model.pouch;
    double a = f->alpha_c;
    circuit_alpha(c, i, t, &a, NULL); /* (without a prescribed path it cannot fail) */
    if (f->rate_c > 0.0 && a < p->alpha_end) return t + (p->alpha_end - a) / f->rate_c;
    if (f->rate_c < 0.0 && a > p->fibre.alpha0) return t + (p->fibre.alpha0 - a) / f->rate_c;
    return 0.0;
}

/* A breakpoint where the fibre is predicted to reach a stop at its present rate, once that is
 * near (within ten steps of the cap): the circuit then lands on the impact instead of stepping
 * over it with the old capacitance. Set again only when the prediction moves. */
static int stop_breakpoint(cosim_ctx *c, size_t i, double t, hasel_error *err)
{
    fibre_state *f = &c->f[i];
    const double t_hit = predicted_hit(c, i, t);
    if (!(t_hit > t) || t_hit >= c->o->mech.t_end || t_hit - t > 10.0 * c->o->max_step) return HASEL_OK;
    if (f->bkpt > 0.0 && fabs(t_hit - f->bkpt) < 0.01 * c->o->max_step) return HASEL_OK;
    f->bkpt = t_hit;
    return hasel_spice_breakpoint(c->spice, t_hit, err);
}

/* Commits fibre i at the last point of its history, its mechanics advanced there (by its own
 * stepper, or with its group before: lanes_commit). */
static int fibre_commit(cosim_ctx *c, size_t i, hasel_error *err)
{
    fibre_state *f = &c->f[i];
    const double t = f->seg.t[f->seg.n - 1], v = f->seg.v[f->seg.n - 1];
    double used;
    int s = circuit_alpha(c, i, t, &used, err);
    if (s == HASEL_OK && !c->lanes) s = hasel_transient_advance(f->st, t, 1);
    if (s == HASEL_OK) s = hasel_transient_lane_state(f->st, f->lane, &f->alpha_c, &f->rate_c);
    if (s != HASEL_OK) {
        hasel_error_prefix(err, "fibre %s at t = %.9g s", c->nl->fibres[i].instance, t);
        return s;
    }
    f->t_c = t;
    f->cache_ok = 0; /* the committed state moves on */
    segment_restart(&f->seg, t, v);
    const double e = fabs(f->alpha_c - used);
    if (e > c->r->coupling_error) c->r->coupling_error = e;
    return HASEL_OK;
}

/* The group of fibres g .. g1-1 (lanes of one integrator, g its lead) advanced to the last
 * accepted point t, each fibre committed there. */
static int group_commit(cosim_ctx *c, size_t g, size_t g1, double t, hasel_error *err)
{
    int s = hasel_transient_advance(c->f[g].st, t, 1);
    if (s != HASEL_OK)
        hasel_error_prefix(err, "the mechanics of fibre %s's group at t = %.9g s", c->nl->fibres[g].instance, t);
    for (size_t i = g; s == HASEL_OK && i < g1; ++i) s = fibre_commit(c, i, err);
    return s;
}

/* Every group advanced to t, each fibre committed there (the end of a run). */
static int lanes_commit(cosim_ctx *c, double t, hasel_error *err)
{
    int s = HASEL_OK;
    for (size_t g = 0, g1; s == HASEL_OK && g < c->nf; g = g1) {
        for (g1 = g + 1; g1 < c->nf && !c->f[g1].lead; ++g1) {}
        s = group_commit(c, g, g1, t, err);
    }
    return s;
}

/* One fibre at an accepted point: its active layer's voltage v joins its history (and its own
 * stepper, if it has one, advances to t), or it follows the prescribed path. */
static int fibre_take(cosim_ctx *c, size_t i, double t, double v, hasel_error *err)
{
    fibre_state *f = &c->f[i];
    if (c->o->path != NULL) {
        f->cache_ok = 0;
        return HASEL_OK;
    }
    if (c->r->npoints == 0) {
        segment_restart(&f->seg, t, v); /* the steppers began at t = 0 with this voltage */
        return HASEL_OK;
    }
    f->seg.t[f->seg.n] = t;
    f->seg.v[f->seg.n] = v;
    f->seg.n++;
    return c->lanes ? HASEL_OK : fibre_commit(c, i, err);
}

/* Then, its mechanics committed at t: its margins at the angle the circuit used, for the larger of
 * the terminal and active-layer voltages, vb (docs/dynamics.md), and its stop's breakpoint. */
static int fibre_settle(cosim_ctx *c, size_t i, double t, double vb, hasel_error *err)
{
    double alpha = c->f[i].alpha_c;
    int s = c->o->path != NULL || c->r->npoints > 0 ? circuit_alpha(c, i, t, &alpha, err) : HASEL_OK;
    if (s == HASEL_OK) track_margins(c, i, t, vb, alpha);
    if (s == HASEL_OK && c->o->path == NULL) s = stop_breakpoint(c, i, t, err);
    return s;
}

static int cb_accepted(void *user, double t, const double *values, size_t nvalues, hasel_error *err)
{
    (void)nvalues;
    cosim_ctx *c = user;
    hasel_cosim_result *r = c->r;
    int s = HASEL_OK;
    if (!c->indexed && (s = index_vectors(c, err)) != HASEL_OK) return s;
    if ((s = runaway_check(c, t, values, err)) != HASEL_OK) return s;
    if ((s = series_grow(&r->series, err)) != HASEL_OK) return s;
    hasel_audit_accept(r->audit, t, values);
    hasel_cosim_series *sr = &r->series;
    double total = 0.0;
    /* Group by group (a fibre alone without lanes): its fibres' voltages taken, its integrator
     * advanced, its fibres committed and settled, while what they touch is still in the cache; all
     * fibres' taking, then all groups' advancing, then all settling walked every fibre's records
     * three times a point (docs/performance.md, tenth round). The sums run in fibre order as before. */
    for (size_t g = 0, g1; s == HASEL_OK && g < c->nf; g = g1) {
        for (g1 = g + 1; g1 < c->nf && !c->f[g1].lead; ++g1) {}
        for (size_t i = g; s == HASEL_OK && i < g1; ++i) {
            fibre_state *f = &c->f[i];
            /* v across the terminals (the circuit's view, with the fibre's current), va across the
             * active layer (the variable capacitor: what makes the force and takes the charge q). */
            const double v = vec(values, f->ip) - vec(values, f->in), va = vec(values, f->ip) - vec(values, f->id);
            if (!isfinite(v) || fabs(v) > 1e9 || !isfinite(va) || fabs(va) > 1e9)
                return hasel_error_set(err, HASEL_ESOLVER, "fibre %s: the circuit ran away (%.3g V across the fibre) at t = %.9g s",
                                       c->nl->fibres[i].instance, isfinite(v) && fabs(v) <= 1e9 ? va : v, t);
            double cur = 0.0;
            for (uint32_t k = 0; k < f->nt; ++k) cur += f->ts[k] * vec(values, f->ti[k]);
            total += cur;
            if (fabs(v) > r->peak_fibre_voltage) r->peak_fibre_voltage = fabs(v);
            sr->v[sr->n * c->nf + i] = v;
            sr->i[sr->n * c->nf + i] = cur;
            const double q = f->iq >= 0 ? values[f->iq] : 0.0;
            if (r->npoints > 0) {
                r->charge_energy[i] += 0.5 * (va + f->v_last) * (q - f->q_last);
                if (t > c->t_last) f->dvdt = (va - f->v_last) / (t - c->t_last);
            }
            f->v_last = va;
            f->q_last = q;
            f->vb = fmax(fabs(v), fabs(va));
            s = fibre_take(c, i, t, va, err);
        }
        if (s == HASEL_OK && c->lanes && r->npoints > 0) s = group_commit(c, g, g1, t, err);
        for (size_t i = g; s == HASEL_OK && i < g1; ++i) s = fibre_settle(c, i, t, c->f[i].vb, err);
    }
    if (s != HASEL_OK) return s;
    if (r->npoints > 0) {
        /* Trapezoids of the fibres' total current, split by sign for delivered and recovered charge. */
        const double dt = t - c->t_last, q = 0.5 * (total + c->i_last) * dt;
        if (q > 0.0) r->charge_delivered += q;
        else r->charge_recovered -= q;
        c->i2 += 0.5 * (total * total + c->i_last * c->i_last) * dt;
    }
    c->i_last = total;
    if (fabs(total) > r->peak_fibre_current) r->peak_fibre_current = fabs(total);
    sr->t[sr->n] = t;
    sr->supply[sr->n] = source_power(c);
    sr->n++;
    c->t_last = t;
    r->npoints++;
    report_progress(c, t);
    return HASEL_OK;
}

/* The driver's books from the audit: what its sources delivered net, their largest currents. */
static void driver_totals(hasel_cosim_result *r)
{
    const hasel_audit *a = r->audit;
    hasel_audit_totals tot;
    hasel_audit_totals_get(a, &tot);
    double best = -1.0;
    r->supply = 0.0;
    for (size_t k = 0; k < hasel_audit_count(a); ++k) {
        const hasel_audit_element *e = hasel_audit_get(a, k);
        if (!is_supply(e)) continue;
        const double net = e->delivered - e->absorbed;
        if (net > 0.0) r->supply += net;
        if (e->peak_current > r->peak_source_current) r->peak_source_current = e->peak_current;
        if (net > best && tot.duration > 0.0) {
            best = net;
            r->rms_source_current = sqrt(e->i2 / tot.duration);
        }
    }
    r->driver = r->supply - r->into_fibres;
}

void hasel_cosim_fibre_energy(const hasel_cosim_result *r, size_t i, double *capacitor, double *branches)
{
    *capacitor = *branches = 0.0;
    const size_t *own = NULL;
    const size_t n = r != NULL ? hasel_audit_fibre_elements(r->audit, (long)i, &own) : 0;
    for (size_t j = 0; j < n; ++j) {
        const hasel_audit_element *e = hasel_audit_get(r->audit, own[j]);
        const double net = e->absorbed - e->delivered;
        if (e->kind == HASEL_AUDIT_FIBRE_CAPACITOR) *capacitor += net;
        else *branches += net;
    }
}

void hasel_cosim_options_from_scene(hasel_cosim_options *o, const hasel_scene *s)
{
    memset(o, 0, sizeof *o);
    o->mech = (hasel_transient_options){s->rtol, s->atol, 0.0, s->t_end, 2, s->wall_limit};
    o->coupling_tol = s->coupling_tol;
    o->max_step = s->max_step;
    o->voltage_step = s->voltage_step > 0.0 ? s->voltage_step : 5e-3 * s->design.fibre.voltage;
    o->params = s->netlist_params[0] != '\0' ? s->netlist_params : NULL;
    o->spice_options = s->spice_options[0] != '\0' ? s->spice_options : NULL;
    o->policy_roots = s->netlist_roots;
    o->trust_netlist = s->trust_netlist;
    o->progress = s->cosim_progress;
    o->wall_limit = s->wall_limit;
    o->memory_limit = s->memory_limit;
    o->node_limit = s->node_limit;
}

hasel_cosim_result *hasel_cosim_alloc(void) { return calloc(1, sizeof(hasel_cosim_result)); }

void hasel_cosim_free(hasel_cosim_result *r)
{
    if (r == NULL) return;
    for (size_t i = 0; r->fibre != NULL && i < r->nfibres; ++i) hasel_transient_free(r->fibre[i]);
    free(r->fibre);
    free(r->fibre_name);
    free(r->margins);
    free(r->charge_energy);
    hasel_audit_free(r->audit);
    free(r->series.t);
    free(r->series.v);
    free(r->series.i);
    free(r->series.supply);
    free(r->measurements);
    free(r);
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Intervals of each fibre's capacitance table: the Hermite cubic's error falls as h^4 in C and h^3 in
 * dC/dalpha; 256 give 1e-8 of the model in C and 5e-10 of its largest dC/dalpha (docs/performance.md), for 257 model
 * evaluations per fibre (~0.3 ms) against thousands per fibre and run asked by the circuit alone. */
#define TABLE_INTERVALS 256

/* Fibre i reads its C(alpha) from a table: its own, or the table of an earlier fibre with the same
 * pouch and model (identical fibres on a bus share one). */
static int tabulate(cosim_ctx *c, size_t i, hasel_error *err)
{
    fibre_state *f = &c->f[i];
    const hasel_model *mi = c->o->models != NULL ? &c->o->models[i] : NULL, *mk = mi != NULL && i > 0 ? mi - 1 : NULL;
    const int same = i > 0 && (mi == NULL || (mk->capacitance == mi->capacitance && mk->precision == mi->precision &&
                                              memcmp(&mk->pouch.fibre, &mi->pouch.fibre, sizeof mi->pouch.fibre) == 0));
    const hasel_capacitance_table *t = same ? c->f[i - 1].model.pouch.table : NULL;
    if (t == NULL) {
        int s = hasel_capacitance_table_alloc(f->model.capacitance, &f->model.pouch, f->model.precision,
                                              TABLE_INTERVALS, &f->table, err);
        if (s != HASEL_OK) return s;
        t = f->table;
    }
    f->model.pouch.table = t;
    f->model.capacitance = &hasel_capacitance_tabulated;
    return HASEL_OK;
}

/* The largest group of fibres one integrator advances. One integrator takes all its lanes' steps
 * and restarts for every lane at any lane's event (its order back to 1, a dozen short steps to
 * climb again: docs/performance.md), against its fixed cost per step shared by its lanes. */
#ifndef HASEL_COSIM_LANES
#define HASEL_COSIM_LANES 16
#endif

/* The fibres in groups of consecutive fibres, as even as they go, each group's mechanics one
 * stepper of lanes. */
static int setup_groups(cosim_ctx *c, hasel_error *err)
{
    const size_t nf = c->nf, ng = (nf + HASEL_COSIM_LANES - 1) / HASEL_COSIM_LANES, size = (nf + ng - 1) / ng;
    const hasel_model **mm = malloc(size * sizeof *mm);
    if (mm == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for %zu fibres", nf);
    hasel_transient_options mo = c->o->mech;
    mo.samples = 2;
    int s = HASEL_OK;
    for (size_t g = 0; s == HASEL_OK && g < nf; g += size) {
        const size_t n = nf - g < size ? nf - g : size;
        for (size_t k = 0; k < n; ++k) mm[k] = &c->f[g + k].model;
        hasel_transient_stepper *st = NULL;
        s = hasel_transient_begin_lanes(mm, c->r->fibre + g, n, &mo, &st, err);
        for (size_t k = 0; k < n; ++k) {
            c->f[g + k].st = st;
            c->f[g + k].lane = k;
            c->f[g + k].lead = k == 0;
        }
    }
    free(mm);
    return s;
}

/* Per-fibre state and results, sized by the netlist. */
static int setup_fibres(cosim_ctx *c, const hasel_model *m, hasel_error *err)
{
    hasel_cosim_result *r = c->r;
    const size_t nf = c->nl->n_fibres;
    c->f = aligned_alloc(_Alignof(fibre_state), (nf > 0 ? nf : 1) * sizeof *c->f);
    if (c->f != NULL) memset(c->f, 0, (nf > 0 ? nf : 1) * sizeof *c->f);
    r->fibre = calloc(nf, sizeof *r->fibre);
    r->fibre_name = calloc(nf, sizeof *r->fibre_name);
    r->margins = calloc(nf, sizeof *r->margins);
    r->charge_energy = calloc(nf, sizeof *r->charge_energy);
    if (c->f == NULL || r->fibre == NULL || r->fibre_name == NULL || r->margins == NULL || r->charge_energy == NULL)
        return hasel_error_set(err, HASEL_ENOMEM, "out of memory for %zu fibres", nf);
    c->nf = nf;
    r->series.nfibres = nf;
    if (c->o->models != NULL && c->o->nmodels != nf)
        return hasel_error_set(err, HASEL_EINVAL, "%s: %zu fibres in the netlist for %zu fibre designs", c->nl->path, nf,
                               c->o->nmodels);
    /* An effect with a circuit counterpart is the circuit's in a netlist (a per-fibre model comes
     * from the same scene): in the mechanics as well, it would count twice. */
    for (size_t k = 0; k < m->neffects; ++k)
        if (m->effect[k]->circuit != NULL)
            return hasel_error_set(err, HASEL_EINVAL,
                                   "[effects] %s: with a netlist drive it belongs to the circuit: set %s on the fibre "
                                   "instance (docs/netlists.md)",
                                   m->effect[k]->name, m->effect[k]->circuit);
    int s = HASEL_OK;
    c->lanes = !c->o->reference && nf >= SCALE_FIBRES && c->o->path == NULL;
    for (size_t i = 0; s == HASEL_OK && i < nf; ++i) {
        fibre_state *f = &c->f[i];
        f->model = c->o->models != NULL ? c->o->models[i] : *m;
        f->model.series_resistance = 0.0; /* the circuit carries the charge */
        f->model.stray_capacitance = 0.0;
        if (!c->o->reference && nf >= SCALE_FIBRES) {
            if ((s = tabulate(c, i, err)) != HASEL_OK) return s;
            f->model.supply_by_work = 1; /* (the chord's slope jumps at every point: transient.c supply_of) */
        }
        f->model.input = segment_input;
        f->model.input_user = &f->seg;
        f->alpha_c = f->alpha_lo = f->model.pouch.fibre.alpha0;
        f->alpha_hi = f->model.pouch.alpha_end;
        const hasel_netlist_fibre *nf_i = &c->nl->fibres[i];
        if (strlen(nf_i->instance) >= sizeof r->fibre_name[i])
            return hasel_error_set(err, HASEL_EINVAL,
                                   "%s:%u: fibre instance '%.32s...' has %zu characters: at most %d (its results go "
                                   "to fibre-<instance>.csv, a file name of at most 244 bytes)",
                                   c->nl->path, nf_i->line, nf_i->instance, strlen(nf_i->instance), HASEL_COSIM_NAME_MAX - 1);
        memcpy(r->fibre_name[i], nf_i->instance, strlen(nf_i->instance) + 1);
        r->fibre[i] = hasel_transient_alloc();
        if (r->fibre[i] == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
        r->fibre[i]->latest_only = c->o->sampled_fibres > 0 && i >= c->o->sampled_fibres;
        r->nfibres = i + 1;
        hasel_transient_options mo = c->o->mech;
        mo.samples = 2;
        f->lead = 1;
        if (c->o->path == NULL && !c->lanes) s = hasel_transient_begin(&f->model, &mo, r->fibre[i], &f->st, err);
    }
    return s == HASEL_OK && c->lanes ? setup_groups(c, err) : s;
}

/* The prepared netlist with the parameter overrides, the audit's `.save` cards and the caller's
 * ngspice options before its .end: later .param and .options lines win in ngspice. */
static int load_lines(cosim_ctx *c, char **params, size_t np, const char *const *cards, size_t nc,
                      const char *options, hasel_error *err)
{
    const size_t n = c->nl->n_lines, extra = 1 + nc + (options[0] != '\0' ? 1 : 0);
    const char **lines = malloc((n + np + extra) * sizeof *lines);
    if (lines == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    size_t k = 0;
    lines[k++] = c->nl->lines[0];
    /* Right after the title, so that the netlist's own .options and the caller's win: Sparse's
     * default pivot threshold (pivrel 1e-3, relative to the largest entry of the column) turns
     * down the natural pivots of the fibres' charge branches (dQ/dv is the fibre's capacitance,
     * 1e-12 to 1e-9 F, beside unit entries) and factors with fill-in that grows with the fibres:
     * 80 fibres on one bus, 4.1 of 4.7 s in the factorisation; at 1e-11, 0.005 s, the same
     * waveforms (docs/performance.md). */
    lines[k++] = c->o->reference || c->nl->n_fibres < SCALE_FIBRES ? "* (ngspice's default pivot threshold)"
                                                                    : ".options pivrel=" HASEL_COSIM_PIVREL;
    for (size_t i = 1; i + 1 < n; ++i) lines[k++] = c->nl->lines[i];
    for (size_t i = 0; i < np; ++i) lines[k++] = params[i];
    for (size_t i = 0; i < nc; ++i) lines[k++] = cards[i];
    if (options[0] != '\0') lines[k++] = options;
    lines[k++] = c->nl->lines[n - 1];
    int s = hasel_spice_load(c->spice, lines, k, err);
    free(lines);
    return s;
}

/* Loads the circuit so that every element's current reaches the audit without `.options
 * savecurrents` (which had ngspice look every device's current up by name at every point, most of
 * its memory traffic at 320 fibres: docs/performance.md): first with `.save all` to read the
 * expanded listing, then, where the audit or a .meas card needs device currents (`@c1[i]`), again
 * with those named (hasel_audit_save_lines, hasel_netlist_meas_saves). */
static int load_circuit(cosim_ctx *c, hasel_error *err)
{
    char **params = NULL;
    size_t np = 0;
    char options[HASEL_NETLIST_OPTIONS_LINE] = "";
    int s = c->o->spice_options != NULL ? hasel_netlist_options_card(c->o->spice_options, options, sizeof options, err) : HASEL_OK;
    /* The .meas cards are checked before ngspice sees them: some truncated ones crash it. */
    hasel_netlist_measure *cards = NULL;
    size_t ncards = 0;
    if (s == HASEL_OK) s = hasel_netlist_measures(c->nl, &cards, &ncards, err);
    free(cards);
    char **meas = NULL;
    size_t nmeas = 0;
    if (s == HASEL_OK) s = hasel_netlist_meas_saves(c->nl, &meas, &nmeas, err);
    if (s == HASEL_OK) s = hasel_netlist_fibre_check(c->nl, err);
    /* ngspice's .probe puts a 0 V source into every probed terminal, on nodes of its own that
     * .save all does not give: the audit would miss them, and what .probe asks for (each
     * terminal's current and power) is the audit's own output. */
    char pfile[512];
    unsigned pline = 0;
    if (s == HASEL_OK) s = hasel_netlist_card_given(c->nl, ".probe", pfile, sizeof pfile, &pline, err);
    if (s == HASEL_OK && pline > 0)
        s = hasel_error_set(err, HASEL_EINVAL,
                            "%s:%u: .probe is not supported in a co-simulation: remove it, and .save the currents "
                            "you want in circuit.raw (.save @r1[i]; every element's energy is in the audit, "
                            "summary.json; docs/netlists.md)",
                            pfile, pline);
    if (s == HASEL_OK && c->o->params != NULL) s = hasel_netlist_params_lines(c->nl, c->o->params, &params, &np, err);
    static const char *const save_all[] = {".save all"};
    if (s == HASEL_OK) s = load_lines(c, params, np, save_all, 1, options, err);
    char *listing = NULL;
    if (s == HASEL_OK) s = hasel_spice_listing(c->spice, &listing, err);
    if (s == HASEL_OK) s = hasel_audit_alloc(listing, c->nl, &c->r->audit, err);
    free(listing);
    /* The netlist's own savecurrents asks every M, Q and J for its family's currents: with a model
     * that answers fewer, libngspice crashes at the first point (docs/cosimulation.md). */
    char ofile[512];
    unsigned oline = 0;
    if (s == HASEL_OK) s = hasel_netlist_option_given(c->nl, "savecurrents", ofile, sizeof ofile, &oline, err);
    const char *unsafe = s == HASEL_OK && oline > 0 ? hasel_audit_savecurrents_unsafe(c->r->audit) : NULL;
    if (unsafe != NULL)
        s = hasel_error_set(err, HASEL_EINVAL,
                            "%s:%u: .options savecurrents: %s's model answers fewer currents than savecurrents asks "
                            "for, and libngspice 39 then crashes; remove it (haselsim saves the currents its audit "
                            "and the .meas cards need, docs/cosimulation.md)",
                            ofile, oline, unsafe);
    /* A .meas card's @device[param] is saved where ngspice answers it: a .save of a vector it
     * cannot make (a misspelt device, the stand-in library's own capacitor, a parameter the model
     * does not answer) stops its transient before it starts; unsaved, the .meas fails alone, with
     * ngspice's warning, as it did under savecurrents. */
    size_t kept = 0;
    for (size_t i = 0; s == HASEL_OK && i < nmeas; ++i) {
        char dev[224], par[224];
        if (sscanf(meas[i], ".save @%223[^[][%223[^]]", dev, par) == 2 && hasel_audit_answers(c->r->audit, dev, par))
            meas[kept++] = meas[i];
        else free(meas[i]);
    }
    if (s == HASEL_OK) nmeas = kept;
    char **saves = NULL;
    size_t ns = 0;
    if (s == HASEL_OK) s = hasel_audit_save_lines(c->r->audit, &saves, &ns, err);
    if (s == HASEL_OK && (ns > 1 || nmeas > 0)) { /* (saves[0] is `.save all`) */
        char **all = realloc(saves, (ns + nmeas) * sizeof *all);
        if (all == NULL) s = hasel_error_set(err, HASEL_ENOMEM, "out of memory for the save list");
        else {
            saves = all;
            for (size_t i = 0; i < nmeas; ++i) saves[ns++] = meas[i];
            nmeas = 0;
            s = load_lines(c, params, np, (const char *const *)saves, ns, options, err);
        }
    }
    for (size_t i = 0; i < ns; ++i) free(saves[i]);
    free(saves);
    for (size_t i = 0; i < nmeas; ++i) free(meas[i]);
    free(meas);
    for (size_t i = 0; i < np; ++i) free(params[i]);
    free(params);
    return s;
}

/* The netlist's .meas results, from what ngspice printed after the transient ("Measurements for
 * Transient Analysis", then "name = value ..." per measurement that succeeded; a failed one prints
 * an error line instead). The shared library keeps no vector of them, so the printed line is the
 * interface (docs/netlists.md). */
static int collect_measurements(cosim_ctx *c, hasel_error *err)
{
    hasel_netlist_measure *cards = NULL;
    size_t n = 0;
    int s = hasel_netlist_measures(c->nl, &cards, &n, err);
    if (s != HASEL_OK || n == 0) {
        free(cards);
        return s;
    }
    hasel_cosim_result *r = c->r;
    r->measurements = calloc(n, sizeof *r->measurements);
    if (r->measurements == NULL) {
        free(cards);
        return hasel_error_set(err, HASEL_ENOMEM, "out of memory for %zu measurements", n);
    }
    r->nmeasurements = n;
    for (size_t k = 0; k < n; ++k) {
        snprintf(r->measurements[k].name, sizeof r->measurements[k].name, "%s", cards[k].name);
        r->measurements[k].value = NAN;
    }
    const char *out = hasel_spice_output(c->spice);
    const char *p = out != NULL ? strstr(out, "Measurements for") : NULL;
    while (p != NULL && *p != '\0') {
        const char *eol = strchr(p, '\n');
        char line[256];
        const size_t len = eol != NULL ? (size_t)(eol - p) : strlen(p);
        snprintf(line, sizeof line, "%.*s", (int)(len < sizeof line ? len : sizeof line - 1), p);
        p = eol != NULL ? eol + 1 : p + len;
        char name[64];
        double v;
        if (strncmp(line, "stderr:", 7) == 0 || sscanf(line, "%63s = %lf", name, &v) != 2 || !isfinite(v)) continue;
        for (size_t k = 0; k < n; ++k)
            if (cards[k].transient && !r->measurements[k].ok && strcasecmp(r->measurements[k].name, name) == 0) {
                r->measurements[k].value = v;
                r->measurements[k].ok = 1;
                break;
            }
    }
    free(cards);
    return HASEL_OK;
}

/* Without a t_end of its own the run takes the netlist's .tran (tstop, and tmax as the step cap);
 * its `uic` always carries over. A .tran haselsim cannot read matters only where it is needed. */
static int netlist_timing(const hasel_netlist *nl, hasel_cosim_options *oo, int *uic, hasel_error *err)
{
    hasel_netlist_tran tr;
    int s = hasel_netlist_tran_find(nl, &tr, err);
    *uic = s == HASEL_OK && tr.present && tr.uic;
    if (s != HASEL_OK && oo->mech.t_end > 0.0 && oo->max_step > 0.0) {
        hasel_error_clear(err);
        return HASEL_OK;
    }
    if (s != HASEL_OK) return s;
    if (oo->mech.t_end > 0.0) {
        if (!(oo->max_step > 0.0) && tr.present && tr.has_tmax) oo->max_step = tr.tmax;
        return HASEL_OK;
    }
    if (!tr.present)
        return hasel_error_set(err, HASEL_EINVAL, "%s: no .tran and no t_end: the run's length is unknown", nl->path);
    oo->mech.t_end = tr.tstop;
    if (!(oo->max_step > 0.0) && tr.has_tmax) oo->max_step = tr.tmax;
    return HASEL_OK;
}

int hasel_cosim_run_here(const hasel_model *m, const char *netlist_path, const hasel_cosim_options *o,
                         hasel_cosim_result *r, hasel_error *err)
{
    const double t0 = now_s();
    cosim_ctx *c = calloc(1, sizeof *c);
    if (c == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the co-simulation");
    hasel_cosim_options oo = *o;
    c->o = &oo;
    c->r = r;
    c->wall0 = t0;
    int s = hasel_netlist_read(netlist_path, &c->nl, err);
    int uic = 0;
    if (s == HASEL_OK) s = netlist_timing(c->nl, &oo, &uic, err);
    /* The default step cap: the audit's trapezoids and the coupling both want a fine grid. */
    if (!(oo.max_step > 0.0)) oo.max_step = oo.mech.t_end / 10000.0;
    if (s == HASEL_OK && o->policy_roots != NULL && !o->trust_netlist)
        s = hasel_netlist_policy_check(c->nl, NULL, o->policy_roots, err);
    if (s == HASEL_OK && c->nl->has_control && !o->trust_netlist)
        s = hasel_error_set(err, HASEL_EINVAL,
                            "%s: the netlist has a .control block, which ngspice would execute on loading; "
                            "haselsim refuses it (netlists are code)",
                            netlist_path);
    if (s == HASEL_OK) s = setup_fibres(c, m, err);
    if (s == HASEL_OK) s = hasel_spice_create(&c->spice, err);
    if (s == HASEL_OK) s = load_circuit(c, err);
    if (s == HASEL_OK) {
        char analysis[96];
        snprintf(analysis, sizeof analysis, "tran %.6g %.9g 0 %.6g%s", oo.mech.t_end / 2000.0, oo.mech.t_end,
                 oo.max_step, uic ? " uic" : "");
        const hasel_spice_callbacks cb = {cb_source, cb_sync, cb_accepted};
        s = hasel_spice_run(c->spice, analysis, &cb, c, err);
        if (c->progress_shown) oo.progress(oo.progress_user, c->t_last, oo.mech.t_end, 1);
        if (s == HASEL_OK) s = collect_measurements(c, err);
        hasel_spice_stats stats;
        hasel_spice_get_stats(c->spice, &stats);
        r->source_calls = stats.source_calls;
        r->rejected = stats.rejected;
    }
    if (s == HASEL_OK && o->raw_path != NULL) s = hasel_spice_write_raw(c->spice, o->raw_path, err);
    /* (a run that ends before t_end leaves the fibres' last points uncommitted) */
    if (s == HASEL_OK && c->lanes && c->nf > 0 && c->f[0].seg.n > 1)
        s = lanes_commit(c, c->f[0].seg.t[c->f[0].seg.n - 1], err);
    for (size_t i = 0; s == HASEL_OK && !c->lanes && i < c->nf; ++i)
        if (c->f[i].st != NULL && c->f[i].seg.n > 1) s = fibre_commit(c, i, err);
    const int mechanics = c->nf > 0 && c->f[0].st != NULL;
    for (size_t i = 0; i < c->nf; ++i) {
        if (!c->f[i].lead || c->f[i].st == NULL) continue;
        if (s == HASEL_OK) s = hasel_transient_end(c->f[i].st);
        hasel_transient_stepper_free(c->f[i].st);
    }
    for (size_t i = 0; s == HASEL_OK && mechanics && i < c->nf; ++i) r->into_fibres += r->fibre[i]->books.supply;
    if (c->t_last > 0.0) r->rms_fibre_current = sqrt(c->i2 / c->t_last);
    driver_totals(r);
    hasel_spice_free(c->spice);
    hasel_netlist_free(c->nl);
    for (size_t i = 0; i < c->nf; ++i) hasel_capacitance_table_free(c->f[i].table);
    free(c->f);
    free(c->node);
    free(c->supply);
    free(c);
    r->wall_s = now_s() - t0;
    return s;
}
