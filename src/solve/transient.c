/* CVODES integration of the fibre dynamics (see transient.h and docs/dynamics.md).
 * States: alpha (or, in contact with an elastic stop, the film stretch d), the load velocity v when
 * inertial, the charge q when a series resistance separates source and fibres. Quadratures: the
 * source's energy (net and returned; booked by work, the force's work: supply_of), the series
 * resistance's loss and each effect's loss. The contact mode changes only at events, where the
 * integrator is re-initialised. A stepper integrates one model, or several side by side as lanes
 * of one integrator (hasel_transient_begin_lanes: a co-simulation's fibres). */
#include "transient.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <stddef.h>
#include <string.h>
#include <time.h>

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "../fibre/force.h"

/* The books hold one loss per effect and the series resistance's, one store per effect. */
_Static_assert(HASEL_BOOKS_MAX_LOSSES >= HASEL_MODEL_MAX_EFFECTS + 1 && HASEL_BOOKS_MAX_STORES >= HASEL_MODEL_MAX_EFFECTS,
               "the energy books must hold every effect's entries");

#define MAX_EVENTS 100000 /* contact chatter beyond this is reported, not integrated for ever */

/* Quadrature slots. */
enum { Q_SUPPLY = 0, Q_RETURNED = 1, Q_SERIES = 2, Q_EFFECTS = 3 };

typedef struct {
    const hasel_model *m;
    int mode;
    int iy, iv, iq, n; /* indices of the load coordinate, its velocity and the charge in y (-1 if absent) */
    int iz[HASEL_MODEL_MAX_EFFECTS]; /* index of each effect's first extra state in y, -1 if it has none */
    size_t nq;         /* quadratures */
    int qslot[HASEL_MODEL_MAX_EFFECTS]; /* each effect's loss quadrature in q, -1 if it has none */
    double force_hair; /* N: a force this small does not release a held stop */
    double held_alpha; /* rad: where the event found the stop (within root tolerance of the nominal) */
    int nroots;        /* 2 (the pouch's stops), 4 with elastic films (the films' slack point, the load's stop) */
    int load_held;     /* elastic films: 1 the load rests on its geometric stop (y = x(alpha_end)), v = 0;
                          2 the load is clamped (a force-velocity sweep's isometric phase) */
    double x_end;      /* m, the geometric stroke x(alpha_end): the load's stop with slack films */
    double contact_loss; /* J, booked at the inelastic impacts so far (all contact laws) */
    long impacts;        /* inelastic impacts so far (a stop caught a moving mass) */
    struct eval_cache *cache; /* the last accepted step's evaluation (see evaluate_cached; NULL: none) */
    int work;          /* the supply booked by work (model.h supply_by_work; see supply_of) */
    double clamp_end;  /* s: until then the pouch is clamped isometric at clamp_alpha (0: no clamp) */
    hasel_error *err;
    double deadline;   /* monotonic s after which the run stops (0: none) */
    unsigned long calls; /* right-hand-side evaluations since the clock was read */
    int timed_out;
    double impact_loss[HASEL_MODEL_MAX_EFFECTS]; /* J, of each effect's contact law so far */
    /* The messages last: 1 kB that the right-hand sides never read, where they sat between the
     * fields they read at every call (a co-simulation's lanes, docs/performance.md, tenth round). */
    hasel_error model_failure; /* the last failure of an evaluation (CVODES may recover from it) */
    hasel_error cvode_failure; /* CVODES's own message when it gives up */
} run_ctx;

static double clock_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The wall-clock limit, read every 256 evaluations (a clock read costs about as much as one). */
static int past_deadline(run_ctx *c)
{
    if (c->deadline <= 0.0 || (++c->calls & 255u) != 0) return 0;
    if (clock_s() > c->deadline) c->timed_out = 1;
    return c->timed_out;
}

/* A failed evaluation outside CVODES (setup, events, records) is final: report it. */
static int evaluation_failed(run_ctx *c)
{
    return hasel_error_set(c->err, HASEL_ESOLVER, "%s", c->model_failure.message);
}

/* The quadratures: supply, returned, series resistance, then one per effect whose loss is a
 * dissipation (an effect with a contact law books what it takes at the impacts instead), and one,
 * always zero, for the kinetic store: CVODES's quadrature error norm is a mean over the slots, and
 * this is the set the model has always integrated (one per effect of mass, damping or conductance),
 * so the solver's steps, and the stored answers, stay as they were. */
static size_t quad_slots(const hasel_model *m, int *slot)
{
    size_t n = Q_EFFECTS;
    for (size_t i = 0; i < m->neffects; ++i)
        slot[i] = (m->effect[i]->loss != NULL && m->effect[i]->impact == NULL) ||
                          (m->effect[i]->store_kind == HASEL_STORE_KINETIC && m->effect[i]->store != NULL)
                      ? (int)n++
                      : -1;
    return n;
}

/* The states in y: alpha, then the load coordinate, its velocity, the charge, each present or not,
 * then the effects' extra states. */
static void layout(run_ctx *c)
{
    const hasel_model *m = c->m;
    c->iy = c->iv = c->iq = -1;
    c->n = 1;
    if (m->elastic_films) c->iy = c->n++;
    if (m->inertial) c->iv = c->n++;
    if (m->series_resistance > 0.0) c->iq = c->n++;
    for (size_t i = 0; i < m->neffects; ++i) {
        c->iz[i] = m->effect[i]->nstates > 0 ? c->n : -1;
        c->n += (int)m->effect[i]->nstates;
    }
}

/* Everything the callbacks and the recorder need at one (t, y). */
typedef struct {
    double alpha, x, v, u, vs, dvs, vc, q, C, dC, force, f_cons, f_load, load_accel, current, alpha_rate, tension;
    double rs; /* ohm, the series resistance at t (with a charge state) */
    double damping, pouch_damping, conductance, mass, dmass, stiffness;
    hasel_kinematics k;
    /* Last, so that a copy can stop at the model's effects (eval_copy). */
    double loss_power[HASEL_MODEL_MAX_EFFECTS]; /* W, each effect's dissipation */
    double store[HASEL_MODEL_MAX_EFFECTS];      /* J, each effect's store: potential + 1/2 mass v^2 */
} eval_t;

/* *dst = *src over the first ne effects' entries: the kept evaluation is written at every
 * quadrature call of every lane, and the unused tail of the arrays was half its cache lines
 * (docs/performance.md, tenth round). */
static void eval_copy(eval_t *dst, const eval_t *src, size_t ne)
{
    memcpy(dst, src, offsetof(eval_t, loss_power));
    memcpy(dst->loss_power, src->loss_power, ne * sizeof src->loss_power[0]);
    memcpy(dst->store, src->store, ne * sizeof src->store[0]);
}

static int is_held(const run_ctx *c) { return c->mode != HASEL_MODE_FREE; }

static double stop_alpha(const run_ctx *c) { return c->held_alpha; }

/* The voltage the fibres see: an external input (the circuit, in a co-simulation) or the ideal drive. */
static void drive_eval(const hasel_model *m, double t, double *v, double *dvdt)
{
    if (m->input != NULL) m->input(m->input_user, t, v, dvdt);
    else hasel_drive_eval(&m->drive, t, v, dvdt);
}

/* The last evaluation of the quadrature, at the state a step ended on (t, y; the state of an
 * accepted step, unless the error test then rejected it): the step's tracking, the sample and the
 * state query after it ask for the same point (three evaluations per
 * step and fibre, in a co-simulation one step per circuit point: docs/performance.md). Valid while
 * nothing else changes what an evaluation depends on: the mode and the input (the co-simulation
 * gives the input's next chord between advances), so it is dropped at every advance, event and
 * restart. */
struct eval_cache {
    int valid;
    double t;
    double *y; /* n states */
    eval_t e;
};

static void cache_drop(run_ctx *c)
{
    if (c->cache != NULL) c->cache->valid = 0;
}

static int evaluate(run_ctx *c, double t, const double *y, eval_t *e)
{
    const hasel_model *m = c->m;
    const int held = is_held(c);
    e->alpha = held ? stop_alpha(c) : y[0];
    hasel_geometry_eval(&m->pouch, e->alpha, &e->k);
    e->x = m->elastic_films ? y[c->iy] : e->k.contraction;
    hasel_capacitance_value cv;
    hasel_error local = {0};
    int s = m->capacitance->eval(&m->pouch, e->alpha, m->precision, &cv, &local);
    if (s != HASEL_OK) {
        /* Recoverable for CVODES: a trial step may leave the model's range; a smaller one may not. */
        hasel_error_clear(&c->model_failure);
        hasel_error_set(&c->model_failure, s, "at t = %.9g s, alpha = %.9g rad: %s", t, e->alpha, local.message);
        return 1;
    }
    e->C = m->count * cv.capacitance + m->stray_capacitance;
    e->dC = m->count * cv.dcapacitance;
    drive_eval(m, t, &e->vs, &e->dvs);
    e->q = (c->iq >= 0) ? y[c->iq] : e->C * e->vs;
    e->vc = (c->iq >= 0) ? e->q / e->C : e->vs;
    e->force = 0.5 * e->vc * e->vc * e->dC / e->k.dcontraction;

    /* The effects' terms, summed. Damping coefficients and conductances do not depend on the
     * velocities. Mass and stiffness accumulate as the list goes (inertia, the load and the films
     * come first), so Rayleigh's a M + b K sees all of them. */
    hasel_effect_state es = {&m->pouch, m->count, &e->k, e->x, 0.0, e->vc, 0.0, 0.0, NULL};
    hasel_effect_terms terms[HASEL_MODEL_MAX_EFFECTS];
    double f_load = 0.0, f_pouch = 0.0;
    e->damping = e->pouch_damping = e->conductance = e->mass = e->dmass = e->stiffness = 0.0;
    for (size_t i = 0; i < m->neffects; ++i) {
        terms[i] = (hasel_effect_terms){0};
        es.z = c->iz[i] >= 0 ? y + c->iz[i] : NULL;
        m->effect[i]->terms(hasel_model_params(m, i), &es, &terms[i]);
        e->mass += terms[i].mass;
        e->dmass += terms[i].dmass;
        e->stiffness += terms[i].stiffness;
        es.mass = e->mass;
        es.stiffness = e->stiffness;
        e->damping += terms[i].damping;
        e->pouch_damping += terms[i].pouch_damping;
        e->conductance += terms[i].conductance;
        f_load += terms[i].force;
        f_pouch += terms[i].pouch_force;
    }
    if (m->elastic_films) {
        /* Pouch and load are separate, joined by the films: the pouch zips viscously against the
         * film tension, the load moves under the tension and its own forces. */
        e->tension = -f_pouch;
        e->f_cons = e->force + f_pouch;
        e->f_load = f_load;
        e->v = c->load_held ? 0.0 : y[c->iv];
        e->u = held ? 0.0 : e->f_cons / e->pouch_damping;
        const double mass_rate = held ? 0.0 : e->dmass * e->u / e->k.dcontraction; /* dM/dt */
        e->load_accel = c->load_held ? 0.0
                                     : (e->f_load - e->damping * e->v - 0.5 * mass_rate * e->v) / e->mass;
    } else {
        e->tension = 0.0;
        e->f_cons = e->force + f_pouch + f_load;
        e->f_load = e->f_cons;
        const double c_all = e->damping + e->pouch_damping;
        if (held) e->v = 0.0;
        else if (m->inertial) e->v = y[c->iv];
        else e->v = e->f_cons / c_all; /* assembly guarantees dissipation without inertia */
        e->u = e->v;
        /* Lagrange with M(alpha): M dv/dt = F - c v - 1/2 (dM/dt) v, so that d(1/2 M v^2)/dt = (F - c v) v. */
        const double mass_rate = e->dmass * e->v / e->k.dcontraction;
        e->load_accel = held ? 0.0 : (m->inertial ? (e->f_cons - c_all * e->v - 0.5 * mass_rate * e->v) / e->mass : 0.0);
    }
    e->alpha_rate = held ? 0.0 : e->u / e->k.dcontraction;
    for (size_t i = 0; i < m->neffects; ++i) {
        e->loss_power[i] = terms[i].damping * e->v * e->v + terms[i].pouch_damping * e->u * e->u +
                           terms[i].conductance * e->vc * e->vc;
        e->store[i] = terms[i].potential + 0.5 * terms[i].mass * e->v * e->v;
        if (m->effect[i]->state_loss != NULL) {
            const hasel_effect_state ls = {&m->pouch, m->count, &e->k, e->x, e->v, e->vc, e->mass, e->stiffness,
                                           c->iz[i] >= 0 ? y + c->iz[i] : NULL};
            e->loss_power[i] += m->effect[i]->state_loss(hasel_model_params(m, i), &ls);
        }
    }
    if (c->iq >= 0) {
        const double d = e->vs - e->vc, lim = d > 0.0 ? m->current_limit[0] : m->current_limit[1];
        double unused;
        e->rs = m->series_resistance;
        if (m->resistance_input != NULL) m->resistance_input(m->resistance_user, t, &e->rs, &unused);
        if (lim > 0.0) {
            /* A limited driver (model.h): a saturating source whose output falls to what its
             * current needs, so that what it delivers (vs i, the books' supply) is the fibre's
             * v i plus R's loss and the books still close. */
            e->current = lim * tanh(d / (e->rs * lim));
            e->vs = e->vc + e->current * e->rs;
        } else e->current = d / e->rs;
    }
    else e->current = e->dC * e->alpha_rate * e->vs + e->C * e->dvs + e->conductance * e->vs;
    if (isfinite(e->force) && isfinite(e->v) && isfinite(e->u) && isfinite(e->current) && isfinite(e->load_accel)) return 0;
    hasel_error_clear(&c->model_failure);
    hasel_error_set(&c->model_failure, HASEL_ESOLVER,
                                    "non-finite state at t = %.9g s (alpha %g rad, force %g N, velocity %g m/s, current %g A)",
                                    t, e->alpha, e->force, e->v, e->current);
    return 1; /* recoverable for CVODES: it retries with a smaller step */
}

static void rates(const run_ctx *c, const double *y, const eval_t *e, double *yd)
{
    const hasel_model *m = c->m;
    yd[0] = e->alpha_rate;
    if (c->iy >= 0) yd[c->iy] = e->v;
    if (c->iv >= 0) yd[c->iv] = e->load_accel;
    if (c->iq >= 0) yd[c->iq] = e->current - e->conductance * e->vc;
    for (size_t i = 0; i < m->neffects; ++i) {
        if (c->iz[i] < 0) continue;
        const hasel_effect_state es = {&m->pouch, m->count, &e->k, e->x, e->v, e->vc, e->mass, e->stiffness, y + c->iz[i]};
        m->effect[i]->rates(hasel_model_params(m, i), &es, yd + c->iz[i]);
    }
}

/* The integrator and what it owns, freed together. */
typedef struct {
    SUNContext ctx;
    void *mem;
    N_Vector y, q, atol, w; /* w: the state interpolated inside a step (track_step) */
    N_Vector root_y, root_q; /* an event found past the target (hasel_transient_advance) */
    SUNMatrix A;
    SUNLinearSolver LS;
} integrator;

/* One lane of a stepper: a model whose states are one block of the integrator's y, its quadratures
 * one block of q, its root functions one block of the roots. A stepper of one lane is the
 * single-model stepper; a co-simulation's fibres are the lanes of one (hasel_transient_begin_lanes). */
typedef struct {
    sunindextype oy, oq;   /* its first state in y, its first quadrature in q */
    int oroot;             /* its first root function */
    const hasel_model *m;
    hasel_transient_result *r;
    run_ctx c;
    double h0;
    double last_t, last_v; /* the last point track_step saw: time and load velocity */
    double supply_seen, returned; /* booked by work: the supply at the last advance's end, J, and what
                                     the source took back, the falls of the supply from advance to advance */
    double store_init[HASEL_MODEL_MAX_EFFECTS]; /* J, each effect's store at the start */
    struct eval_cache cache;
} lane_t;

/* Where each lane's block starts in a vector (start[nlanes] = the length): the lanes' error norm. */
typedef struct {
    size_t n;
    sunindextype *start;
} lane_blocks;

struct hasel_transient_stepper {
    hasel_transient_options o;
    integrator in;
    hasel_error *err;
    double t, t0_wall;
    int pending; /* an event at root_t (state root_y, root_q) beyond the last target */
    double root_t;
    int nroots;  /* all lanes' */
    int *found, *root_found, *dir; /* per root function: of the event being handled, of the pending one; directions */
    size_t nlanes;
    lane_t *lane;
    lane_blocks yb, qb;
};

/* ---- The lanes' vectors: serial vectors whose weighted RMS norm is the largest of the lanes'
 * own. CVODES's error test, its Newton convergence test and its step and order choices all read
 * that norm; over N lanes at once the plain norm would be the RMS of the lanes' norms, which lets
 * one lane's error reach sqrt(N) times its tolerance while the others are quiet, and scaling the
 * tolerances by 1/sqrt(N) instead would hold every lane sqrt(N) times tighter than it is alone when
 * they err alike (identical fibres on a bus). With the largest, a step passes where every lane's
 * step would pass alone (docs/performance.md). The content is the serial vector's, then the blocks,
 * so that every serial operation works on it unchanged. */
typedef struct {
    struct _N_VectorContent_Serial s;
    const lane_blocks *b;
} lanes_content;

static N_Vector lanes_clone_empty(N_Vector w)
{
    N_Vector v = N_VNewEmpty(w->sunctx);
    lanes_content *c = v != NULL ? calloc(1, sizeof *c) : NULL;
    if (c == NULL || N_VCopyOps(w, v) != 0) {
        free(c);
        if (v != NULL) N_VFreeEmpty(v);
        return NULL;
    }
    const lanes_content *cw = w->content;
    c->s.length = cw->s.length;
    c->b = cw->b;
    v->content = c;
    return v;
}

static void lanes_destroy(N_Vector v)
{
    if (v == NULL) return;
    lanes_content *c = v->content;
    if (c != NULL && c->s.own_data) free(c->s.data);
    free(c);
    v->content = NULL;
    N_VFreeEmpty(v);
}

static N_Vector lanes_clone(N_Vector w)
{
    N_Vector v = lanes_clone_empty(w);
    if (v == NULL) return NULL;
    lanes_content *c = v->content;
    c->s.data = calloc((size_t)c->s.length, sizeof *c->s.data);
    if (c->s.data == NULL) {
        lanes_destroy(v);
        return NULL;
    }
    c->s.own_data = SUNTRUE;
    return v;
}

static realtype lanes_wrmsnorm(N_Vector x, N_Vector w)
{
    const lanes_content *c = x->content;
    const realtype *xd = c->s.data, *wd = NV_DATA_S(w);
    realtype worst = 0.0;
    for (size_t l = 0; l < c->b->n; ++l) {
        const sunindextype a = c->b->start[l], z = c->b->start[l + 1];
        realtype sum = 0.0;
        for (sunindextype i = a; i < z; ++i) sum += (xd[i] * wd[i]) * (xd[i] * wd[i]);
        if (z > a && sum / (realtype)(z - a) > worst) worst = sum / (realtype)(z - a);
    }
    return sqrt(worst);
}

/* A new vector over blocks b (one lane: a plain serial vector, the single-model arithmetic). */
static N_Vector lanes_vector(const lane_blocks *b, SUNContext ctx)
{
    const sunindextype n = b->start[b->n];
    if (b->n == 1) return N_VNew_Serial(n, ctx);
    N_Vector proto = N_VNewEmpty_Serial(n, ctx);
    if (proto == NULL) return NULL;
    proto->ops->nvclone = lanes_clone;
    proto->ops->nvcloneempty = lanes_clone_empty;
    proto->ops->nvdestroy = lanes_destroy;
    proto->ops->nvwrmsnorm = lanes_wrmsnorm;
    lanes_content *c = calloc(1, sizeof *c);
    if (c == NULL) {
        N_VDestroy_Serial(proto);
        return NULL;
    }
    free(proto->content);
    c->s.length = n;
    c->b = b;
    proto->content = c;
    N_Vector v = lanes_clone(proto);
    lanes_destroy(proto);
    return v;
}

/* ---- CVODES's callbacks: each lane on its own block ---- */

static int rhs(double t, N_Vector yv, N_Vector ydotv, void *user)
{
    hasel_transient_stepper *st = user;
    const double *y = N_VGetArrayPointer(yv);
    double *yd = N_VGetArrayPointer(ydotv);
    if (past_deadline(&st->lane[0].c)) return -1; /* fatal for CVODES: the advance loop reports it */
    for (size_t l = 0; l < st->nlanes; ++l) {
        run_ctx *c = &st->lane[l].c;
        const sunindextype o = st->lane[l].oy;
        eval_t e;
        int s = evaluate(c, t, y + o, &e);
        if (s != 0) return s;
        rates(c, y + o, &e, yd + o);
    }
    return 0;
}

static int quad_rhs_lane(run_ctx *c, double t, const double *y, double *qd)
{
    eval_t e;
    int s = evaluate(c, t, y, &e);
    if (s != 0) return s;
    if (c->cache != NULL) {
        c->cache->valid = 1;
        c->cache->t = t;
        memcpy(c->cache->y, y, (size_t)c->n * sizeof *y);
        eval_copy(&c->cache->e, &e, c->m->neffects);
    }
    const double p = e.vs * e.current;
    if (c->work) {
        /* v i = d/dt(1/2 C v^2) + 1/2 v^2 dC/dt + G v^2: the field's change is a function of the
         * state (supply_of adds it), the rest has no jump where the input's slope does. */
        qd[Q_SUPPLY] = (0.5 * e.dC * e.alpha_rate + e.conductance) * e.vs * e.vs;
        qd[Q_RETURNED] = 0.0; /* per advance instead (hasel_transient_advance) */
    } else {
        qd[Q_SUPPLY] = p;
        qd[Q_RETURNED] = p < 0.0 ? -p : 0.0;
    }
    qd[Q_SERIES] = (c->iq >= 0) ? e.current * e.current * e.rs : 0.0;
    for (size_t i = 0; i < c->m->neffects; ++i)
        if (c->qslot[i] >= 0) qd[c->qslot[i]] = e.loss_power[i];
    return 0;
}

static int quad_rhs(double t, N_Vector yv, N_Vector qdot, void *user)
{
    hasel_transient_stepper *st = user;
    const double *y = N_VGetArrayPointer(yv);
    double *qd = N_VGetArrayPointer(qdot);
    for (size_t l = 0; l < st->nlanes; ++l) {
        int s = quad_rhs_lane(&st->lane[l].c, t, y + st->lane[l].oy, qd + st->lane[l].oq);
        if (s != 0) return s;
    }
    return 0;
}

static int roots_lane(run_ctx *c, double t, const double *y, double *g)
{
    eval_t e;
    if (c->mode != HASEL_MODE_FREE || c->nroots > 2) {
        int s = evaluate(c, t, y, &e);
        if (s != 0) return s;
    }
    if (c->mode == HASEL_MODE_FREE) {
        g[0] = y[0] - c->m->pouch.fibre.alpha0;
        g[1] = c->m->pouch.alpha_end - y[0];
    } else if (c->mode == HASEL_MODE_CLAMPED) {
        g[0] = g[1] = 1.0; /* the clamp ends at a drive-like breakpoint, not at an event */
    } else {
        /* Held: release when the net force turns away from the stop by more than a hair. The shift
         * keeps g strictly signed at the restart, where CVODES ignores a root at the initial time. */
        g[0] = c->mode == HASEL_MODE_HELD_REST ? e.f_cons - c->force_hair : e.f_cons + c->force_hair;
        g[1] = 1.0;
    }
    if (c->nroots > 2) {
        /* The films' slack point (a kink of the tension), and the load's own stop: reached from
         * inside, or left when the net force on the held load turns away from it. */
        g[2] = e.k.contraction - e.x;
        g[3] = c->load_held == 2 ? 1.0 : c->load_held ? e.f_load + c->force_hair : c->x_end - y[c->iy];
    }
    return 0;
}

static int roots(double t, N_Vector yv, double *g, void *user)
{
    hasel_transient_stepper *st = user;
    const double *y = N_VGetArrayPointer(yv);
    for (size_t l = 0; l < st->nlanes; ++l) {
        int s = roots_lane(&st->lane[l].c, t, y + st->lane[l].oy, g + st->lane[l].oroot);
        if (s != 0) return s;
    }
    return 0;
}

static void error_handler(int code, const char *module, const char *function, char *msg, void *user)
{
    run_ctx *c = user;
    if (code < 0) {
        hasel_error_clear(&c->cvode_failure);
        hasel_error_set(&c->cvode_failure, HASEL_ESOLVER, "%s %s: %s", module, function, msg);
    }
}

static int push_sample(hasel_transient_result *r, const hasel_sample *s, hasel_error *err)
{
    if (r->latest_only && r->n == 2) { /* (no time series wanted: 80 fibres' would be ~40 MB) */
        r->samples[1] = *s;
        return HASEL_OK;
    }
    if (r->n == r->capacity) {
        size_t cap = r->capacity ? 2 * r->capacity : 1024;
        hasel_sample *p = realloc(r->samples, cap * sizeof *p);
        if (p == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for %zu samples", cap);
        r->samples = p;
        r->capacity = cap;
    }
    r->samples[r->n++] = *s;
    return HASEL_OK;
}

hasel_transient_result *hasel_transient_alloc(void)
{
    return calloc(1, sizeof(hasel_transient_result));
}

void hasel_transient_free(hasel_transient_result *r)
{
    if (r == NULL) return;
    free(r->samples);
    free(r);
}

static void integrator_free(integrator *in)
{
    if (in->mem) CVodeFree(&in->mem);
    if (in->LS) SUNLinSolFree(in->LS);
    if (in->A) SUNMatDestroy(in->A);
    if (in->y) N_VDestroy(in->y);
    if (in->q) N_VDestroy(in->q);
    if (in->atol) N_VDestroy(in->atol);
    if (in->w) N_VDestroy(in->w);
    if (in->root_y) N_VDestroy(in->root_y);
    if (in->root_q) N_VDestroy(in->root_q);
    if (in->ctx) SUNContext_Free(&in->ctx);
}

/* The integrator's counts since its last (re)start, into every lane's statistics: each lane took
 * every step of the one integrator. */
static void accumulate_stats(hasel_transient_stepper *st)
{
    long n = 0, f = 0, e = 0, cf = 0;
    CVodeGetNumSteps(st->in.mem, &n);
    CVodeGetNumRhsEvals(st->in.mem, &f);
    CVodeGetNumErrTestFails(st->in.mem, &e);
    CVodeGetNumNonlinSolvConvFails(st->in.mem, &cf);
    for (size_t l = 0; l < st->nlanes; ++l) {
        hasel_solver_stats *s = &st->lane[l].r->stats;
        s->steps += n;
        s->rhs_evals += f;
        s->rejected += e + cf;
    }
}

/* The run's extremes (largest strain and current, smallest margins) with the state e at t. */
static void track(const run_ctx *c, double t, const eval_t *e, hasel_transient_result *r, double h0)
{
    if (!(isfinite(e->x) && isfinite(e->current) && isfinite(e->vc))) return;
    if (e->x / h0 > r->max_strain) r->max_strain = e->x / h0;
    if (fabs(e->current) > r->peak_current) r->peak_current = fabs(e->current);
    const hasel_model *m = c->m;
    const hasel_effect_state es = {&m->pouch, m->count, &e->k, e->x, e->v, e->vc, e->mass, e->stiffness, NULL};
    int breakdown_seen = 0;
    for (size_t i = 0; i < m->neffects; ++i) {
        if (m->effect[i]->monitor == NULL) continue;
        m->effect[i]->monitor(hasel_model_params(m, i), &es, t, r);
        breakdown_seen |= m->effect[i] == &hasel_effect_breakdown;
    }
    /* Switched on after assembly (model.h monitor_breakdown): the same monitor. */
    if (m->monitor_breakdown && !breakdown_seen) hasel_effect_breakdown.monitor(NULL, &es, t, r);
}

/* evaluate, or the cached evaluation if it was at this very (t, y). */
/* The kept evaluation if it is the one at (t, y), else NULL. */
static const eval_t *cached(const run_ctx *c, double t, const double *y)
{
    const struct eval_cache *k = c->cache;
    return k != NULL && k->valid && k->t == t && memcmp(k->y, y, (size_t)c->n * sizeof *y) == 0 ? &k->e : NULL;
}

static int evaluate_cached(run_ctx *c, double t, const double *y, eval_t *e)
{
    const eval_t *k = cached(c, t, y);
    if (k != NULL) {
        eval_copy(e, k, c->m->neffects);
        return 0;
    }
    return evaluate(c, t, y, e);
}

/* The source's net energy since t = 0 at the state e: its quadrature, and with the supply booked by
 * work (an external input whose slope jumps at every point it is given: a co-simulation's chord
 * between accepted circuit points) the field's energy too. Booked as v i, the supply's integrand
 * C v dv/dt jumps with the slope, and CVODES's error test on it cut every step after a jump to a few
 * microseconds (six steps per circuit point, measured: docs/performance.md); as work the integrand
 * is continuous, and the books' balance then checks the force's work against the mechanics. */
static double supply_of(const run_ctx *c, const eval_t *e, const double *q)
{
    return q[Q_SUPPLY] + (c->work ? 0.5 * e->C * e->vs * e->vs : 0.0);
}

static int record(run_ctx *c, double t, const double *y, const double *q, hasel_transient_result *r, double h0)
{
    eval_t e;
    if (evaluate_cached(c, t, y, &e) != 0) return evaluation_failed(c);
    hasel_sample s = {
        .time = t,
        .source_voltage = e.vs,
        .voltage = e.vc,
        .charge = e.q,
        .current = e.current,
        .alpha = e.alpha,
        .strain = e.x / h0,
        .contraction = e.x,
        .velocity = e.v,
        .force = e.force,
        .capacitance = e.C,
        .supply_energy = supply_of(c, &e, q),
        .field_energy = 0.5 * e.C * e.vc * e.vc,
        .kinetic_energy = 0.5 * e.mass * e.v * e.v,
        .mode = c->mode,
        .tension = e.tension,
        .contact_loss = c->contact_loss,
        .impacts = c->impacts,
    };
    s.dissipated = q[Q_SERIES];
    for (size_t i = 0; i < c->m->neffects; ++i)
        if (c->qslot[i] >= 0) s.dissipated += q[c->qslot[i]];
    const double vals[] = {s.voltage,  s.charge,      s.current,       s.alpha,          s.velocity,
                           s.force,    s.strain,      s.contraction,   s.supply_energy,  s.field_energy,
                           s.kinetic_energy};
    for (size_t i = 0; i < sizeof vals / sizeof vals[0]; ++i)
        if (!isfinite(vals[i]))
            return hasel_error_set(c->err, HASEL_ESOLVER, "non-finite state at t = %.9g s", t);
    track(c, t, &e, r, h0);
    return push_sample(r, &s, c->err);
}

/* Sets up CVODES for the lanes' current modes at (t, y, q). */
static int start_integrator(hasel_transient_stepper *st, double t, int first)
{
    integrator *in = &st->in;
    const hasel_transient_options *o = &st->o;
    run_ctx *c = &st->lane[0].c; /* (CVODES's own messages go to the first lane's context) */
    int flag;
    for (size_t l = 0; l < st->nlanes; ++l) cache_drop(&st->lane[l].c);
    if (first) {
        flag = CVodeInit(in->mem, rhs, t, in->y);
        if (flag == CV_SUCCESS) flag = CVodeSVtolerances(in->mem, o->rtol, in->atol);
        if (flag == CV_SUCCESS) flag = CVodeSetUserData(in->mem, st);
        if (flag == CV_SUCCESS) flag = CVodeSetErrHandlerFn(in->mem, error_handler, c);
        if (flag == CV_SUCCESS) flag = CVodeSetLinearSolver(in->mem, in->LS, in->A);
        if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(in->mem, 1000000);
        if (flag == CV_SUCCESS) flag = CVodeSetMaxErrTestFails(in->mem, 20);
        if (flag == CV_SUCCESS && o->max_step > 0.0) flag = CVodeSetMaxStep(in->mem, o->max_step);
        if (flag == CV_SUCCESS) flag = CVodeRootInit(in->mem, st->nroots, roots);
        if (flag == CV_SUCCESS) flag = CVodeSetNoInactiveRootWarn(in->mem);
        if (flag == CV_SUCCESS) flag = CVodeQuadInit(in->mem, quad_rhs, in->q);
        if (flag == CV_SUCCESS) flag = CVodeQuadSStolerances(in->mem, 1e-2 * o->rtol, o->atol * 1e-3);
        if (flag == CV_SUCCESS) flag = CVodeSetQuadErrCon(in->mem, SUNTRUE);
    } else {
        flag = CVodeReInit(in->mem, t, in->y);
        if (flag == CV_SUCCESS) flag = CVodeQuadReInit(in->mem, in->q);
    }
    /* Stops are approached from inside, and a held state is released in one direction only. */
    static const int dir[4] = {-1, -1, 0, -1};
    for (size_t l = 0; l < st->nlanes; ++l) {
        const lane_t *L = &st->lane[l];
        for (int k = 0; k < L->c.nroots; ++k) st->dir[L->oroot + k] = dir[k];
        if (L->c.mode == HASEL_MODE_HELD_REST) st->dir[L->oroot] = +1;
    }
    if (flag == CV_SUCCESS) flag = CVodeSetRootDirection(in->mem, st->dir);
    if (flag != CV_SUCCESS) return hasel_error_set(c->err, HASEL_ESOLVER, "CVODES set-up failed (flag %d)", flag);
    return HASEL_OK;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* A jump of the ideal source with no series resistance moves charge C dV at once: the supply gives
 * V+ C dV and a vanishing resistance takes 1/2 C dV^2 (the limit of any small resistance). */
static void source_jump(const run_ctx *c, double C, double v_before, double v_after, double *q)
{
    const hasel_model *m = c->m;
    const double dv = v_after - v_before;
    /* A kink evaluated an ulp apart is no jump. */
    if (fabs(dv) <= 1e-9 * fabs(m->drive.voltage) || m->series_resistance > 0.0) return;
    const double e = v_after * C * dv;
    /* (booked by work, the field's part of it is in supply_of already) */
    q[Q_SUPPLY] += c->work ? e - 0.5 * C * (v_after * v_after - v_before * v_before) : e;
    if (e < 0.0) q[Q_RETURNED] -= e;
    q[Q_SERIES] += 0.5 * C * dv * dv;
}

static double contraction_at(const hasel_model *m, double alpha)
{
    hasel_kinematics k;
    hasel_geometry_eval(&m->pouch, alpha, &k);
    return k.contraction;
}

/* The end of Hill's isometric phase: the clamp lets go and the fibre meets its load. */
static void release_clamp(run_ctx *c)
{
    cache_drop(c);
    c->clamp_end = 0.0;
    if (c->load_held == 2) c->load_held = 0;
    if (c->mode == HASEL_MODE_CLAMPED) c->mode = HASEL_MODE_FREE;
}

/* A stop catches the mass moving at *v: the model's contact law (the first effect with an impact
 * law; assembly always adds the contact effect) sets the velocity after and books what it takes. */
static void impact(run_ctx *c, double mass, double *v)
{
    const hasel_model *m = c->m;
    if (*v != 0.0) c->impacts++;
    for (size_t i = 0; i < m->neffects; ++i) {
        if (m->effect[i]->impact == NULL) continue;
        const double lost = m->effect[i]->impact(hasel_model_params(m, i), mass, v);
        c->impact_loss[i] += lost;
        c->contact_loss += lost;
        return;
    }
    *v = 0.0; /* no law in the list (a model built by hand): perfectly inelastic, unbooked */
}

/* The load meets its geometric stop (elastic films gone slack): perfectly inelastic, like a rigid
 * stop; held there while the net force on it pushes into the stop. */
static int load_stop(run_ctx *c, double t, double *y)
{
    eval_t hit;
    if (evaluate(c, t, y, &hit) != 0) return evaluation_failed(c);
    impact(c, hit.mass, &y[c->iv]);
    c->load_held = 1;
    eval_t h;
    if (evaluate(c, t, y, &h) != 0) return evaluation_failed(c);
    if (h.f_load < -c->force_hair) c->load_held = 0;
    return HASEL_OK;
}

/* Handles a root (found: CVODES's root information, one entry per root function): the new mode
 * and state. */
static int handle_event(run_ctx *c, double t, double *y, const int *found)
{
    const hasel_model *m = c->m;
    cache_drop(c);
    if (c->nroots > 2) {
        int st = HASEL_OK;
        /* The load's stop coincides with the films' slack point when the pouch is at its end
         * stop (x(alpha_end) = x_end): a load that reaches it moving inwards meets the stop,
         * whichever of the two roots was found first. */
        const int at_stop = y[c->iy] >= c->x_end - 1e-9 * c->x_end && y[c->iv] > 0.0;
        if (c->load_held == 1 && found[3] != 0) c->load_held = 0;
        else if (!c->load_held && (found[3] != 0 || at_stop)) st = load_stop(c, t, y);
        if (st != HASEL_OK || (found[0] == 0 && found[1] == 0)) return st;
    }
    if (c->mode != HASEL_MODE_FREE) {
        y[0] = stop_alpha(c); /* released: free again from the stop */
        c->mode = HASEL_MODE_FREE;
        return HASEL_OK;
    }
    const int at_end = y[0] >= 0.5 * (m->pouch.fibre.alpha0 + m->pouch.alpha_end);
    /* Hold where the root was found, not at the nominal stop: moving alpha by the root tolerance
     * would change C at fixed charge and unbalance the books. */
    c->held_alpha = y[0];
    if (m->inertial && !m->elastic_films) {
        /* Rigid films: the stop catches the moving mass, perfectly inelastically. */
        eval_t hit;
        if (evaluate(c, t, y, &hit) != 0) return evaluation_failed(c);
        impact(c, hit.mass, &y[c->iv]);
    }
    c->mode = at_end ? HASEL_MODE_HELD_END : HASEL_MODE_HELD_REST;
    /* Held only if the net force keeps it there; else it leaves at once. */
    eval_t h;
    if (evaluate(c, t, y, &h) != 0) return evaluation_failed(c);
    if ((at_end && h.f_cons < -c->force_hair) || (!at_end && h.f_cons > c->force_hair)) c->mode = HASEL_MODE_FREE;
    return HASEL_OK;
}

/* After a (re)start of the integrator at st->t: the point each lane's next step's tracking starts from. */
static void mark(hasel_transient_stepper *st)
{
    const double *y = N_VGetArrayPointer(st->in.y);
    for (size_t l = 0; l < st->nlanes; ++l) {
        lane_t *L = &st->lane[l];
        eval_t e;
        run_ctx c = L->c;
        L->last_t = st->t;
        L->last_v = evaluate(&c, st->t, y + L->oy, &e) == 0 ? e.v : 0.0;
    }
}

/* The extremes of lane L over the integrator's last step, from L->last_t to t (<= the step's end; y
 * its state at t): at t itself, and, where the load velocity turns from lengthening the contraction
 * to shortening it inside the step, at the strain peak, located on the integrator's own
 * interpolating polynomial (CVodeGetDky) by bisection on the velocity. docs/dynamics.md. */
static void track_lane(hasel_transient_stepper *st, lane_t *L, double t, const double *y)
{
    eval_t e;
    const eval_t *kept = cached(&L->c, t, y);
    if (kept != NULL) {
        e = *kept;
    } else {
        run_ctx c = L->c; /* evaluations here only read: failures stay out of the run's messages */
        if (evaluate(&c, t, y, &e) != 0) return;
    }
    track(&L->c, t, &e, L->r, L->h0);
    if (L->last_v > 0.0 && e.v < 0.0 && t > L->last_t) {
        run_ctx c = L->c; /* (the copy of the run's context, ~1 kB, only where it evaluates) */
        double lo = L->last_t, hi = t;
        eval_t ei = e;
        const double *w = N_VGetArrayPointer(st->in.w) + L->oy;
        for (int k = 0; k < 60 && hi - lo > 4.0 * DBL_EPSILON * hi; ++k) {
            const double mid = 0.5 * (lo + hi);
            if (CVodeGetDky(st->in.mem, mid, 0, st->in.w) != CV_SUCCESS || evaluate(&c, mid, w, &ei) != 0) break;
            if (ei.v > 0.0) lo = mid;
            else hi = mid;
        }
        if (CVodeGetDky(st->in.mem, lo, 0, st->in.w) == CV_SUCCESS && evaluate(&c, lo, w, &ei) == 0)
            track(&c, lo, &ei, L->r, L->h0);
    }
    L->last_t = t;
    L->last_v = e.v;
}

static void track_step(hasel_transient_stepper *st, double t, N_Vector yv)
{
    const double *y = N_VGetArrayPointer(yv);
    for (size_t l = 0; l < st->nlanes; ++l) track_lane(st, &st->lane[l], t, y + st->lane[l].oy);
}

void hasel_transient_stepper_free(hasel_transient_stepper *st)
{
    if (st == NULL) return;
    integrator_free(&st->in);
    for (size_t l = 0; st->lane != NULL && l < st->nlanes; ++l) free(st->lane[l].cache.y);
    free(st->lane);
    free(st->found);
    free(st->root_found);
    free(st->dir);
    free(st->yb.start);
    free(st->qb.start);
    free(st);
}

/* A lane's context and results before the integrator exists: its layout, from rest. */
static int lane_init(lane_t *L, const hasel_model *m, hasel_transient_result *r, const hasel_transient_options *o,
                     hasel_error *err)
{
    L->m = m;
    L->r = r;
    r->n = 0;
    memset(&r->books, 0, sizeof r->books);
    memset(&r->stats, 0, sizeof r->stats);
    r->max_strain = -INFINITY;
    r->final_strain = r->peak_current = r->min_film_margin = r->min_liquid_margin = r->min_margin_time = 0.0;
    r->min_air_margin = 0.0;

    run_ctx *c = &L->c;
    *c = (run_ctx){.m = m, .mode = HASEL_MODE_FREE, .nroots = m->elastic_films ? 4 : 2, .err = err};
    layout(c);
    c->work = m->supply_by_work && m->input != NULL && c->iq < 0;
    L->cache.y = malloc((size_t)c->n * sizeof *L->cache.y);
    if (L->cache.y == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the integrator");
    c->cache = &L->cache;
    c->nq = quad_slots(m, c->qslot);
    if (o->wall_limit > 0.0) c->deadline = clock_s() + o->wall_limit;
    c->force_hair = 1e-12 * (1.0 + m->load_force + m->count * hasel_force_kellaris(&m->pouch, m->pouch.fibre.alpha0,
                                                                                      m->drive.voltage));
    L->h0 = m->pouch.length0;
    return HASEL_OK;
}

/* A lane's tolerances and initial state in its blocks of y, q and the absolute tolerances. */
static int lane_start(lane_t *L, const hasel_transient_options *o, double *y, double *q, double *at, hasel_error *err)
{
    const hasel_model *m = L->m;
    run_ctx *c = &L->c;
    hasel_capacitance_value cend;
    int status = m->capacitance->eval(&m->pouch, m->pouch.alpha_end, m->precision, &cend, err);
    if (status != HASEL_OK) return status;
    const double q_ref = (m->count * cend.capacitance + m->stray_capacitance) * (m->drive.voltage > 0 ? m->drive.voltage : 1.0);
    hasel_kinematics kend;
    hasel_geometry_eval(&m->pouch, m->pouch.alpha_end, &kend);
    c->x_end = kend.contraction;
    /* With elastic films the tension K (x(alpha) - y) is a small difference of two states times a
     * stiff spring: a state error d becomes a force error K d, whose work enters the books. The
     * mechanical states are then held to the film stretch's scale (the stretch at the blocked
     * force, F / K) instead of the stroke's. */
    double film_scale = 1.0;
    if (c->iy >= 0) {
        const double stretch = hasel_force_kellaris(&m->pouch, m->pouch.fibre.alpha0, m->drive.voltage) *
                               m->count / m->film_stiffness;
        film_scale = fmin(1.0, stretch / kend.contraction);
        at[c->iy] = o->atol * kend.contraction * film_scale;
    }
    at[0] = o->atol * film_scale;
    if (c->iv >= 0) at[c->iv] = o->atol * film_scale;
    if (c->iq >= 0) at[c->iq] = o->atol * q_ref;
    for (size_t i = 0; i < m->neffects; ++i)
        for (size_t j = 0; c->iz[i] >= 0 && j < m->effect[i]->nstates; ++j) {
            const double scale = m->effect[i]->state_scale > 0.0 ? m->effect[i]->state_scale : 1.0;
            at[c->iz[i] + (int)j] = o->atol * scale;
            y[c->iz[i] + (int)j] = 0.0;
        }
    for (size_t i = 0; i < c->nq; ++i) q[i] = 0.0;

    /* Initial state: at rest; on the rest stop unless the source's first value already pulls. */
    y[0] = m->pouch.fibre.alpha0;
    if (c->iv >= 0) y[c->iv] = 0.0;
    double v_start, dv_start;
    drive_eval(m, 0.0, &v_start, &dv_start);
    hasel_capacitance_value c0;
    status = m->capacitance->eval(&m->pouch, m->pouch.fibre.alpha0, m->precision, &c0, err);
    const double C0 = m->count * c0.capacitance + m->stray_capacitance;
    if (c->iq >= 0) y[c->iq] = 0.0;
    else source_jump(c, C0, 0.0, v_start, q);
    /* The films carry the load at rest: stretched to T = F (K / (K + k)) with y = -F / (K + k). */
    if (c->iy >= 0) y[c->iy] = -m->load_force / (m->load_stiffness + m->film_stiffness);
    c->mode = HASEL_MODE_HELD_REST;
    c->held_alpha = m->pouch.fibre.alpha0;
    if (m->clamp_release > 0.0) {
        /* Hill's isometric phase: clamped at the reference strain until the release. */
        c->clamp_end = m->clamp_release;
        y[0] = c->held_alpha = m->clamp_alpha;
        if (c->iy >= 0) {
            y[c->iy] = contraction_at(m, m->clamp_alpha); /* the films unstretched: the clamp takes the load */
            c->load_held = 2;
            c->mode = HASEL_MODE_FREE;
        } else {
            c->mode = HASEL_MODE_CLAMPED;
        }
    }
    eval_t e_init;
    if (status == HASEL_OK && evaluate(c, 0.0, y, &e_init) != 0) status = evaluation_failed(c);
    if (status == HASEL_OK && c->mode == HASEL_MODE_HELD_REST && e_init.f_cons > c->force_hair) c->mode = HASEL_MODE_FREE;
    /* Books start from the state before t = 0: no field (a first jump of the source is booked by
     * source_jump), the load where it hangs. */
    if (status == HASEL_OK) memcpy(L->store_init, e_init.store, sizeof L->store_init);
    if (status == HASEL_OK) L->supply_seen = supply_of(c, &e_init, q);
    return status;
}

int hasel_transient_begin_lanes(const hasel_model *const *m, hasel_transient_result *const *r, size_t nlanes,
                                const hasel_transient_options *o, hasel_transient_stepper **out, hasel_error *err)
{
    *out = NULL;
    if (!(o->t_end > 0.0) || o->samples < 2 || !(o->rtol > 0.0) || !(o->atol > 0.0))
        return hasel_error_set(err, HASEL_EINVAL, "transient options: need t_end > 0, samples >= 2, rtol, atol > 0");
    if (nlanes == 0) return hasel_error_set(err, HASEL_EINVAL, "transient: no model to integrate");
    /* The drive's breakpoints and the clamp's release restart the integrator at times of one
     * model's own: lanes follow external inputs, which have none. */
    for (size_t l = 0; nlanes > 1 && l < nlanes; ++l)
        if (m[l]->input == NULL || m[l]->clamp_release > 0.0)
            return hasel_error_set(err, HASEL_EINVAL, "transient: model %zu of %zu integrated together has %s", l,
                                   nlanes, m[l]->input == NULL ? "an ideal drive" : "an isometric clamp");
    hasel_transient_stepper *st = calloc(1, sizeof *st);
    if (st == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the integrator");
    st->t0_wall = now_s();
    st->o = *o;
    st->err = err;
    st->nlanes = nlanes;
    st->lane = calloc(nlanes, sizeof *st->lane);
    st->yb.start = calloc(nlanes + 1, sizeof *st->yb.start);
    st->qb.start = calloc(nlanes + 1, sizeof *st->qb.start);
    st->yb.n = st->qb.n = nlanes;
    int status = st->lane != NULL && st->yb.start != NULL && st->qb.start != NULL
                     ? HASEL_OK
                     : hasel_error_set(err, HASEL_ENOMEM, "out of memory for %zu integrated models", nlanes);
    int widest = 0;
    for (size_t l = 0; status == HASEL_OK && l < nlanes; ++l) {
        lane_t *L = &st->lane[l];
        status = lane_init(L, m[l], r[l], o, err);
        if (status != HASEL_OK) break;
        L->oy = st->yb.start[l];
        L->oq = st->qb.start[l];
        L->oroot = st->nroots;
        st->yb.start[l + 1] = L->oy + L->c.n;
        st->qb.start[l + 1] = L->oq + (sunindextype)L->c.nq;
        st->nroots += L->c.nroots;
        if (L->c.n > widest) widest = L->c.n;
    }
    if (status == HASEL_OK) {
        st->found = calloc((size_t)st->nroots, sizeof *st->found);
        st->root_found = calloc((size_t)st->nroots, sizeof *st->root_found);
        st->dir = calloc((size_t)st->nroots, sizeof *st->dir);
        if (st->found == NULL || st->root_found == NULL || st->dir == NULL)
            status = hasel_error_set(err, HASEL_ENOMEM, "out of memory for the integrator");
    }
    integrator *in = &st->in;
    if (status == HASEL_OK && SUNContext_Create(NULL, &in->ctx) != 0) {
        in->ctx = NULL;
        status = hasel_error_set(err, HASEL_ENOMEM, "cannot create SUNContext");
    }
    if (status != HASEL_OK) {
        hasel_transient_stepper_free(st);
        return status;
    }
    in->y = lanes_vector(&st->yb, in->ctx);
    in->atol = lanes_vector(&st->yb, in->ctx);
    in->q = lanes_vector(&st->qb, in->ctx);
    in->w = lanes_vector(&st->yb, in->ctx);
    in->root_y = lanes_vector(&st->yb, in->ctx);
    in->root_q = lanes_vector(&st->qb, in->ctx);
    /* One lane: dense. More: block-diagonal, as a band as wide as the widest lane (the lanes do not
     * couple; CVODES's difference quotients then perturb 2 n - 1 columns at a time). */
    const sunindextype ny = st->yb.start[nlanes];
    if (nlanes == 1) {
        in->A = in->y ? SUNDenseMatrix(ny, ny, in->ctx) : NULL;
        in->LS = in->A ? SUNLinSol_Dense(in->y, in->A, in->ctx) : NULL;
    } else {
        in->A = in->y ? SUNBandMatrix(ny, widest - 1, widest - 1, in->ctx) : NULL;
        in->LS = in->A ? SUNLinSol_Band(in->y, in->A, in->ctx) : NULL;
    }
    in->mem = CVodeCreate(CV_BDF, in->ctx);
    if (!in->y || !in->atol || !in->q || !in->w || !in->root_y || !in->root_q || !in->A || !in->LS || !in->mem) {
        hasel_transient_stepper_free(st);
        return hasel_error_set(err, HASEL_ENOMEM, "cannot allocate the integrator");
    }
    double *y = N_VGetArrayPointer(in->y), *q = N_VGetArrayPointer(in->q), *at = N_VGetArrayPointer(in->atol);
    for (size_t l = 0; status == HASEL_OK && l < nlanes; ++l) {
        lane_t *L = &st->lane[l];
        status = lane_start(L, o, y + L->oy, q + L->oq, at + L->oy, err);
    }
    if (status == HASEL_OK) status = start_integrator(st, 0.0, 1);
    for (size_t l = 0; status == HASEL_OK && l < nlanes; ++l) {
        lane_t *L = &st->lane[l];
        status = record(&L->c, 0.0, y + L->oy, q + L->oq, L->r, L->h0);
    }
    if (status == HASEL_OK) mark(st);
    if (status != HASEL_OK) {
        hasel_transient_stepper_free(st);
        return status;
    }
    *out = st;
    return HASEL_OK;
}

int hasel_transient_begin(const hasel_model *m, const hasel_transient_options *o, hasel_transient_result *r,
                          hasel_transient_stepper **out, hasel_error *err)
{
    return hasel_transient_begin_lanes(&m, &r, 1, o, out, err);
}

/* The last model failure of any lane (CVODES may have recovered from others before giving up). */
static const char *model_failure(const hasel_transient_stepper *st)
{
    for (size_t l = 0; l < st->nlanes; ++l)
        if (st->lane[l].c.model_failure.message[0]) return st->lane[l].c.model_failure.message;
    return "";
}

/* The roots CVODES found at st->t (st->found): each lane with one of its own changes mode and records
 * the event; then the one integrator restarts there, for every lane. */
static int lanes_event(hasel_transient_stepper *st, double *y, double *q)
{
    int status = HASEL_OK;
    for (size_t l = 0; status == HASEL_OK && l < st->nlanes; ++l) {
        lane_t *L = &st->lane[l];
        const int *found = st->found + L->oroot;
        int own = st->nlanes == 1;
        for (int k = 0; k < L->c.nroots; ++k) own |= found[k] != 0;
        if (!own) continue;
        if (++L->r->stats.events > MAX_EVENTS)
            return hasel_error_set(st->err, HASEL_ESOLVER, "more than %d contact events by t = %.9g s (chatter)",
                                   MAX_EVENTS, st->t);
        status = handle_event(&L->c, st->t, y + L->oy, found);
        if (status == HASEL_OK) status = record(&L->c, st->t, y + L->oy, q + L->oq, L->r, L->h0);
    }
    accumulate_stats(st);
    if (status == HASEL_OK) status = start_integrator(st, st->t, 0);
    if (status == HASEL_OK) mark(st);
    for (size_t l = 0; l < st->nlanes; ++l) st->lane[l].r->stats.restarts++;
    return status;
}

/* A kink (or jump) of the drive at st->t (only a lane with the ideal drive has one, and then it is
 * the only lane): book the jump, release a held fibre it pulls off, restart the integrator there. */
static int lanes_breakpoint(hasel_transient_stepper *st, double *y, double *q, int clamp_next, int record_now)
{
    for (size_t l = 0; l < st->nlanes; ++l) {
        lane_t *L = &st->lane[l];
        run_ctx *c = &L->c;
        double *yl = y + L->oy;
        double vb, va, dummy;
        drive_eval(L->m, st->t * (1 - 1e-14), &vb, &dummy);
        drive_eval(L->m, st->t, &va, &dummy);
        eval_t e;
        if (evaluate(c, st->t, yl, &e) != 0) return evaluation_failed(c);
        source_jump(c, e.C, vb, va, q + L->oq);
        /* A step of the source can pull a held fibre off its stop at once: the release root
         * needs a sign change, and there is none at a restart. */
        if ((c->mode == HASEL_MODE_HELD_REST && e.f_cons > c->force_hair) ||
            (c->mode == HASEL_MODE_HELD_END && e.f_cons < -c->force_hair)) {
            yl[0] = stop_alpha(c);
            c->mode = HASEL_MODE_FREE;
        }
    }
    accumulate_stats(st);
    for (size_t l = 0; clamp_next && l < st->nlanes; ++l) release_clamp(&st->lane[l].c);
    int status = start_integrator(st, st->t, 0);
    if (status == HASEL_OK) mark(st);
    for (size_t l = 0; l < st->nlanes; ++l) st->lane[l].r->stats.restarts++;
    for (size_t l = 0; status == HASEL_OK && record_now && l < st->nlanes; ++l) {
        lane_t *L = &st->lane[l];
        status = record(&L->c, st->t, y + L->oy, q + L->oq, L->r, L->h0);
    }
    return status;
}

int hasel_transient_advance(hasel_transient_stepper *st, double t_target, int record_end)
{
    /* The drive's breakpoints and the clamp are the first lane's (lanes have neither: begin_lanes). */
    const hasel_model *m = st->lane[0].m;
    run_ctx *c = &st->lane[0].c;
    integrator *in = &st->in;
    hasel_error *err = st->err;
    const size_t nroots = (size_t)st->nroots;
    double *y = N_VGetArrayPointer(in->y), *q = N_VGetArrayPointer(in->q);
    int status = HASEL_OK;
    if (!(t_target >= st->t) || !(t_target <= st->o.t_end * (1 + 1e-12)))
        return hasel_error_set(err, HASEL_EINVAL, "transient: cannot advance from t = %.9g s to %.9g s", st->t, t_target);
    for (size_t l = 0; l < st->nlanes; ++l) cache_drop(&st->lane[l].c); /* (the input may have moved on since the last advance) */
    while (status == HASEL_OK && st->t < t_target) {
        /* A target within rounding of the current time (a sample time that falls on a drive
         * breakpoint just passed, in floating point a few ulps after it): CVODES refuses to step
         * that little ("tout too close to t0"), and the state there is the current one. */
        if (t_target - st->t <= 4.0 * DBL_EPSILON * fmax(fabs(t_target), fabs(st->t))) {
            st->t = t_target;
            break;
        }
        const double bp = m->input != NULL ? INFINITY : hasel_drive_next_breakpoint(&m->drive, st->t);
        double t_next_bp = bp < st->o.t_end ? bp : st->o.t_end;
        /* The clamp's release (force-velocity sweeps) is a breakpoint like the drive's. */
        const int clamp_next = c->clamp_end > st->t && c->clamp_end < st->o.t_end && c->clamp_end <= t_next_bp;
        if (clamp_next) t_next_bp = c->clamp_end;
        const double t_bp = fmin(t_next_bp, t_target);
        /* The integrator may step past t_target and interpolate back (cheap), but never past a
         * drive breakpoint, nor past t_target when the input is external: beyond it the
         * circuit's voltage is not known yet. */
        CVodeSetStopTime(in->mem, m->input != NULL ? t_target : t_next_bp);
        /* One internal step at a time (what CV_NORMAL does inside, with the steps seen): the
         * extremes come from every step, not from the output samples. A step that has already
         * gone past t_bp is interpolated back, as CV_NORMAL would. */
        double tret = st->t, tcur = st->t;
        int flag = CV_SUCCESS, interpolated = 0;
        CVodeGetCurrentTime(in->mem, &tcur);
        for (;;) {
            if (st->pending && t_bp >= st->root_t) { /* the event found beyond an earlier target */
                N_VScale(1.0, st->in.root_y, in->y);
                N_VScale(1.0, st->in.root_q, in->q);
                tret = st->root_t;
                memcpy(st->found, st->root_found, nroots * sizeof *st->found);
                st->pending = 0;
                flag = CV_ROOT_RETURN;
                break;
            }
            if (tcur > st->t && tcur >= t_bp) { /* in->y may hold an earlier interpolated point */
                flag = CVodeGetDky(in->mem, t_bp, 0, in->y);
                interpolated = 1;
                tret = t_bp;
                break;
            }
            flag = CVode(in->mem, t_bp, in->y, &tret, CV_ONE_STEP);
            if (flag < 0 && c->timed_out)
                return hasel_error_set(err, HASEL_ESOLVER,
                                       "transient: stopped at the wall-clock limit of %.4g s at t = %.9g s of %.9g s "
                                       "([solver] wall_limit, --wall-limit)",
                                       st->o.wall_limit, tret, st->o.t_end);
            if (flag < 0) break;
            if (flag == CV_ROOT_RETURN) {
                track_step(st, tret, in->y);
                memset(st->found, 0, nroots * sizeof *st->found);
                CVodeGetRootInfo(in->mem, st->found);
                if (tret <= t_bp) {
                    CVodeGetQuad(in->mem, &tret, in->q);
                    break;
                }
                /* In one-step mode an event inside the step is reported even past t_bp: keep it
                 * for the advance that reaches it, and interpolate to t_bp now. */
                N_VScale(1.0, in->y, st->in.root_y);
                CVodeGetQuad(in->mem, &st->root_t, st->in.root_q);
                memcpy(st->root_found, st->found, nroots * sizeof *st->found);
                st->pending = 1;
                flag = CV_SUCCESS;
                tcur = tret;
                continue;
            }
            track_step(st, tret, in->y);
            tcur = tret;
            /* At the stop time CVODES has interpolated y there itself (CVodeGetDky at tstop), and
             * CVodeGetQuad below reads the quadratures there: the same values, one call fewer. */
            if (flag == CV_TSTOP_RETURN && tret == t_bp) break;
        }
        if (flag < 0) {
            const char *mf = model_failure(st);
            return hasel_error_set(err, HASEL_ESOLVER, "the integrator failed at t = %.9g s: %s%s%s", tret,
                                   c->cvode_failure.message[0] ? c->cvode_failure.message : "CVODES error",
                                   mf[0] ? "; last model failure " : "", mf);
        }
        if (interpolated) CVodeGetQuadDky(in->mem, tret, 0, in->q);
        else if (flag != CV_ROOT_RETURN) CVodeGetQuad(in->mem, &tret, in->q);
        if (flag == CV_ROOT_RETURN && m->input == NULL && t_next_bp <= t_target && tret <= t_next_bp &&
            t_next_bp - tret <= 1e-9 * t_next_bp && CVodeGetDky(in->mem, t_next_bp, 0, in->y) == CV_SUCCESS &&
            CVodeGetQuadDky(in->mem, t_next_bp, 0, in->q) == CV_SUCCESS) {
            /* A root within rounding of a drive breakpoint is the source's step, seen by the root
             * function at the step's end: the breakpoint handles it (the jump booked, a held fibre
             * released) rather than an event a hair before the step. */
            tret = t_next_bp;
            flag = CV_SUCCESS;
        }
        st->t = tret;
        if (flag == CV_ROOT_RETURN) {
            status = lanes_event(st, y, q);
            continue;
        }
        if (st->t < t_bp) continue; /* not there yet (cannot happen in CV_NORMAL; kept for safety) */
        if (t_next_bp <= t_target && st->t >= t_next_bp && t_next_bp < st->o.t_end)
            /* A kink (or jump) of the drive: restart the integrator there rather than step across it. */
            status = lanes_breakpoint(st, y, q, clamp_next, !(record_end && st->t >= t_target));
    }
    for (size_t l = 0; status == HASEL_OK && l < st->nlanes; ++l) {
        lane_t *L = &st->lane[l];
        const double *yl = y + L->oy, *ql = q + L->oq;
        if (L->c.work) {
            eval_t e;
            if (evaluate_cached(&L->c, st->t, yl, &e) != 0) return evaluation_failed(&L->c);
            const double s = supply_of(&L->c, &e, ql);
            if (s < L->supply_seen) L->returned += L->supply_seen - s;
            L->supply_seen = s;
        }
        if (record_end) status = record(&L->c, st->t, yl, ql, L->r, L->h0);
    }
    return status;
}

int hasel_transient_lane_state(const hasel_transient_stepper *st, size_t lane, double *alpha, double *alpha_rate)
{
    eval_t e;
    const lane_t *L = &st->lane[lane];
    const double *y = N_VGetArrayPointer(st->in.y) + L->oy;
    const eval_t *k = cached(&L->c, st->t, y);
    if (k != NULL) {
        e = *k;
    } else {
        run_ctx c = L->c; /* evaluate may record a failure: on a copy (~1 kB), this is a query */
        if (evaluate(&c, st->t, y, &e) != 0) return HASEL_ESOLVER;
    }
    *alpha = e.alpha;
    *alpha_rate = e.alpha_rate;
    return HASEL_OK;
}

int hasel_transient_state(const hasel_transient_stepper *st, double *alpha, double *alpha_rate)
{
    return hasel_transient_lane_state(st, 0, alpha, alpha_rate);
}

double hasel_transient_time(const hasel_transient_stepper *st) { return st->t; }

/* A lane's books and final figures at the end. */
static int lane_end(const hasel_transient_stepper *st, lane_t *L)
{
    const hasel_model *m = L->m;
    run_ctx *c = &L->c;
    hasel_transient_result *r = L->r;
    const double *y = N_VGetArrayPointer(st->in.y) + L->oy, *q = N_VGetArrayPointer(st->in.q) + L->oq;
    eval_t e;
    int status = HASEL_OK;
    if (evaluate(c, st->t, y, &e) != 0) status = evaluation_failed(c);
    if (status == HASEL_OK) {
        hasel_energy_books *b = &r->books;
        b->supply = supply_of(c, &e, q);
        b->returned = q[Q_RETURNED] + L->returned;
        b->stored = 0.5 * e.C * e.vc * e.vc;
        /* Each effect books its own store (change since the start) and loss (its quadrature and
         * what its contact law took); the stores add up by kind into the fixed totals. */
        b->mechanical = b->kinetic = b->elastic = 0.0;
        b->nlosses = b->nstores = 0;
        b->loss_name[b->nlosses] = "series_resistance";
        b->loss[b->nlosses++] = q[Q_SERIES];
        for (size_t i = 0; i < m->neffects; ++i) {
            const hasel_effect_type *t = m->effect[i];
            if (t->loss != NULL) {
                b->loss_name[b->nlosses] = t->loss;
                b->loss[b->nlosses++] = (c->qslot[i] >= 0 ? q[c->qslot[i]] : 0.0) + c->impact_loss[i];
            }
            if (t->store != NULL) {
                const double d = e.store[i] - L->store_init[i];
                b->store_name[b->nstores] = t->store;
                b->store[b->nstores++] = d;
                if (t->store_kind == HASEL_STORE_KINETIC) b->kinetic += d;
                else if (t->store_kind == HASEL_STORE_ELASTIC) b->elastic += d;
                else b->mechanical += d;
            }
        }
        /* Relative to the energy that flowed: the net supply can be a small difference of large
         * flows (charging, then discharge back into the source). */
        double rest = b->stored + b->mechanical + b->kinetic + b->elastic, scale = fabs(b->supply) + b->returned;
        const double parts[] = {b->stored, b->mechanical, b->kinetic, b->elastic};
        for (size_t i = 0; i < 4; ++i) scale = fmax(scale, fabs(parts[i]));
        for (size_t i = 0; i < b->nlosses; ++i) {
            rest += b->loss[i];
            scale = fmax(scale, fabs(b->loss[i]));
        }
        b->balance_error_rel = scale > 0.0 ? fabs(b->supply - rest) / scale : 0.0;
        r->final_strain = e.x / L->h0;
        double all = b->supply + b->returned + rest + b->balance_error_rel + r->final_strain + r->max_strain;
        if (!isfinite(all))
            status = hasel_error_set(st->err, HASEL_ESOLVER,
                                     "the energy books are not finite (supply %g J, load %g J, films %g J): the "
                                     "inputs are beyond what the model can represent",
                                     b->supply, b->mechanical, b->elastic);
    }
    r->stats.wall_s = now_s() - st->t0_wall;
    return status;
}

int hasel_transient_end(hasel_transient_stepper *st)
{
    accumulate_stats(st);
    int status = HASEL_OK;
    for (size_t l = 0; l < st->nlanes; ++l) {
        const int s = lane_end(st, &st->lane[l]);
        if (status == HASEL_OK) status = s;
    }
    return status;
}

int hasel_transient_run(const hasel_model *m, const hasel_transient_options *o, hasel_transient_result *r,
                        hasel_error *err)
{
    hasel_transient_stepper *st = NULL;
    int status = hasel_transient_begin(m, o, r, &st, err);
    for (size_t k = 1; status == HASEL_OK && k < o->samples; ++k) {
        const double t = (k + 1 == o->samples) ? o->t_end : o->t_end * (double)k / (double)(o->samples - 1);
        status = hasel_transient_advance(st, t, 1);
    }
    if (status == HASEL_OK) status = hasel_transient_end(st);
    hasel_transient_stepper_free(st);
    return status;
}

size_t hasel_transient_nstates(const hasel_model *m)
{
    size_t n = 1u + (m->elastic_films != 0) + (m->inertial != 0) + (m->series_resistance > 0.0);
    for (size_t i = 0; i < m->neffects; ++i) n += m->effect[i]->nstates;
    return n;
}

int hasel_transient_effect_states(const hasel_transient_stepper *st, const hasel_effect_type *t, double *z, size_t n)
{
    const double *y = N_VGetArrayPointer(st->in.y);
    const lane_t *L = &st->lane[0];
    for (size_t i = 0; i < L->m->neffects; ++i) {
        if (L->m->effect[i] != t || L->c.iz[i] < 0) continue;
        if (n != t->nstates)
            return hasel_error_set(st->err, HASEL_EINVAL, "effect %s has %zu states, not %zu", t->name, t->nstates, n);
        memcpy(z, y + L->c.iz[i], n * sizeof *z);
        return HASEL_OK;
    }
    return hasel_error_set(st->err, HASEL_EINVAL, "effect %s has no states in this model", t->name);
}

int hasel_transient_rhs(const hasel_model *m, double t, const double *y, double *ydot, double *contraction,
                        double *current, hasel_error *err)
{
    run_ctx c = {.m = m, .mode = HASEL_MODE_FREE, .nroots = m->elastic_films ? 4 : 2, .err = err};
    c.nq = quad_slots(m, c.qslot);
    layout(&c);
    eval_t e;
    if (evaluate(&c, t, y, &e) != 0) return evaluation_failed(&c);
    rates(&c, y, &e, ydot);
    *contraction = e.x;
    *current = e.current;
    return HASEL_OK;
}
