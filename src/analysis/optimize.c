/* The optimisation driver (see optimize.h): ask, evaluate (spread over ranks), the circuit tier
 * for the best few, tell, record. Every evaluation is kept (id = order asked), so the history and
 * the populations carry their full cost terms. */
#include "optimize.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "optimize_circuit.h"
#include "../optimize/distribute.h"
#include "optimize_driver.h"
#include "../optimize/es.h"
#include "../effects/effect.h"

typedef struct {
    const hasel_scene *s;
    hasel_cost_workspace *cost;
    const double *x;       /* the batch's rows of searched coordinates */
    size_t dim;
    hasel_optimize_member *archive; /* all evaluations so far, by id */
    size_t first_id;       /* id of the batch's first candidate */
    size_t *circuit;       /* ids of the batch chosen for the circuit tier */
    const hasel_driver *driver; /* the reduced driver (NULL: no driver tier) */
    size_t driver_first;   /* archive id of the first candidate of a driver-tier map */
    size_t driver_refused; /* candidates the driver tier's transient could not integrate */
    char *first_refusal;   /* the result's: the model's reason for the first design it refused here */
} run_context;

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

hasel_cost_options hasel_optimize_cost_options(const hasel_scene *s)
{
    const hasel_optimize_config *c = &s->optimize;
    hasel_cost_options o = hasel_cost_default_options();
    o.objective = c->objective;
    o.capacitance = s->capacitance;
    o.precision = s->precision;
    o.points = (size_t)c->points;
    o.nodes = (size_t)c->nodes;
    o.muscle = c->muscle;
    o.strain_fraction = c->strain_fraction;
    o.split_strain = c->split_strain;
    o.force_target = c->force_target;
    o.weight_strain = c->weight_strain;
    o.weight_mimicry = c->weight_mimicry;
    o.weight_force = c->weight_force;
    o.min_efficiency = c->min_efficiency;
    o.min_margin_film = c->min_margin_film;
    o.min_margin_liquid = c->min_margin_liquid;
    o.min_margin_air = c->min_margin_air;
    o.load_force = hasel_load_force(s);
    o.min_load_margin = c->min_load_margin;
    o.require_lift = c->min_load_margin > 0.0 && hasel_load_force(s) > 0.0;
    o.max_voltage = c->max_voltage;
    o.max_peak_current = c->max_peak_current;
    o.max_peak_power = c->max_peak_power;
    o.max_charge_time = c->max_charge_time;
    return o;
}

hasel_fibre hasel_optimize_fibre(const hasel_scene *s, const double d[HASEL_OPT_NPARAM])
{
    hasel_fibre f = s->design.fibre;
    f.width = d[HASEL_OPT_WIDTH];
    f.alpha0 = d[HASEL_OPT_ALPHA0];
    f.thickness = d[HASEL_OPT_THICKNESS];
    f.voltage = d[HASEL_OPT_VOLTAGE];
    return f;
}

/* The scene's design numbers with the searched ones from x. */
static void expand(const hasel_scene *s, const double *x, double d[HASEL_OPT_NPARAM])
{
    const hasel_fibre *f = &s->design.fibre;
    d[HASEL_OPT_WIDTH] = f->width;
    d[HASEL_OPT_ALPHA0] = f->alpha0;
    d[HASEL_OPT_THICKNESS] = f->thickness;
    d[HASEL_OPT_VOLTAGE] = s->design.fibre.voltage;
    for (int i = 0; i < s->optimize.nparams; ++i) d[s->optimize.param[i]] = x[i];
}

static int eval_quasistatic(void *user, size_t i, hasel_cost_terms *out, hasel_error *err)
{
    run_context *c = user;
    double d[HASEL_OPT_NPARAM];
    expand(c->s, c->x + i * c->dim, d);
    const hasel_fibre f = hasel_optimize_fibre(c->s, d);
    const int st = hasel_cost_eval(c->cost, &f, out, err);
    const char *why = hasel_cost_refusal(c->cost);
    if (st == HASEL_OK && why[0] != '\0' && c->first_refusal != NULL && c->first_refusal[0] == '\0')
        snprintf(c->first_refusal, HASEL_ERROR_MESSAGE_MAX, "%s", why);
    return st;
}

static int eval_reference(void *user, size_t i, hasel_cost_terms *out, hasel_error *err)
{
    const run_context *c = user;
    (void)i;
    const hasel_fibre f = hasel_scene_fibre(c->s);
    return hasel_cost_eval(c->cost, &f, out, err);
}

static int eval_circuit(void *user, size_t i, hasel_cost_terms *out, hasel_error *err)
{
    run_context *c = user;
    const hasel_optimize_member *m = &c->archive[c->circuit[i]];
    const hasel_fibre f = hasel_optimize_fibre(c->s, m->design);
    *out = m->terms;
    if (out->violation_of[HASEL_CONSTRAINT_MODEL] > 0.0) return HASEL_OK; /* nothing to run */
    hasel_dynamic_figures fig;
    int st = hasel_circuit_eval(c->s, &f, out->load_strain, &fig, err);
    if (st == HASEL_OK) hasel_cost_add_dynamic(c->cost, out, &fig, HASEL_TIER_CIRCUIT, c->s->t_end);
    return st;
}

/* Candidate i of a driver-tier map: archive id driver_first + i. */
static int eval_driver(void *user, size_t i, hasel_cost_terms *out, hasel_error *err)
{
    run_context *c = user;
    const hasel_optimize_member *m = &c->archive[c->driver_first + i];
    *out = m->terms;
    if (out->violation_of[HASEL_CONSTRAINT_MODEL] > 0.0) return HASEL_OK;
    const hasel_fibre f = hasel_optimize_fibre(c->s, m->design);
    hasel_dynamic_figures fig;
    hasel_error local = {0};
    int st = hasel_driver_eval(c->driver, c->s, &f, out->load_strain, &fig, &local);
    if (st == HASEL_OK) hasel_cost_add_dynamic(c->cost, out, &fig, HASEL_TIER_DRIVER, c->s->t_end);
    else if (st == HASEL_ESOLVER || st == HASEL_ERANGE) {
        /* A design the transient cannot integrate (an extreme corner of the box) is refused, as the
         * model refuses one: one such candidate must not end a long search. Counted in the result. */
        hasel_cost_refuse(out);
        out->tier = HASEL_TIER_DRIVER;
        st = HASEL_OK;
    } else
        hasel_error_set(err, local.status, "%s", local.message);
    return st;
}

/* The driver tier for n archive members from id first; terms stored back. */
static int driver_tier(run_context *c, size_t first, size_t n, hasel_cost_terms *t, size_t *count, hasel_error *err)
{
    if (c->driver == NULL || n == 0) return HASEL_OK;
    c->driver_first = first;
    int st = hasel_mpi_map(n, eval_driver, c, t, err);
    for (size_t i = 0; st == HASEL_OK && i < n; ++i) {
        hasel_cost_terms *a = &c->archive[first + i].terms;
        c->driver_refused += a->violation_of[HASEL_CONSTRAINT_MODEL] == 0.0 && t[i].violation_of[HASEL_CONSTRAINT_MODEL] > 0.0;
        *a = t[i];
    }
    *count += n;
    return st;
}

static int by_rank(const void *pa, const void *pb, const hasel_optimize_member *archive)
{
    const hasel_optimize_member *a = &archive[*(const size_t *)pa], *b = &archive[*(const size_t *)pb];
    hasel_es_individual ia = {.cost = a->terms.cost, .violation = a->terms.violation};
    hasel_es_individual ib = {.cost = b->terms.cost, .violation = b->terms.violation};
    int k = hasel_es_compare(&ia, &ib);
    if (k != 0) return k;
    return *(const size_t *)pa < *(const size_t *)pb ? -1 : 1;
}

/* The batch's best k by the quasi-static ranking, by selection (k is small): ids into c->circuit. */
static void choose_circuit(run_context *c, size_t n, size_t k)
{
    for (size_t j = 0; j < k; ++j) {
        size_t best = SIZE_MAX;
        for (size_t i = 0; i < n; ++i) {
            size_t id = c->first_id + i;
            int taken = 0;
            for (size_t q = 0; q < j; ++q) taken |= c->circuit[q] == id;
            if (!taken && (best == SIZE_MAX || by_rank(&id, &best, c->archive) < 0)) best = id;
        }
        c->circuit[j] = best;
    }
}

/* Runs the circuit tier for n archive ids in c->circuit and stores the terms back. */
static int circuit_tier(run_context *c, size_t n, size_t *circuit_evaluations, hasel_error *err)
{
    if (n == 0) return HASEL_OK;
    hasel_cost_terms *t = malloc(n * sizeof *t);
    if (t == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    int st = hasel_mpi_map(n, eval_circuit, c, t, err);
    for (size_t i = 0; st == HASEL_OK && i < n; ++i) c->archive[c->circuit[i]].terms = t[i];
    *circuit_evaluations += n;
    free(t);
    return st;
}

/* The k-th smallest of x[0..n) (Hoare's selection; x is reordered): the median without a sort. */
static double kth_smallest(double *x, size_t n, size_t k)
{
    size_t lo = 0, hi = n - 1;
    while (lo < hi) {
        const double pivot = x[lo + (hi - lo) / 2];
        size_t i = lo, j = hi;
        while (i <= j) {
            while (x[i] < pivot) ++i;
            while (x[j] > pivot) --j;
            if (i <= j) {
                const double t = x[i];
                x[i] = x[j];
                x[j] = t;
                ++i;
                if (j == 0) break;
                --j;
            }
        }
        if (k <= j) hi = j;
        else if (k >= i) lo = i;
        else break;
    }
    return x[k];
}

static void record(const hasel_es *es, const hasel_optimize_member *archive, size_t evaluations, double *scratch,
                   hasel_optimize_generation *g)
{
    size_t n = 0;
    const hasel_es_individual *pop = hasel_es_population(es, &n);
    g->generation = hasel_es_generation(es);
    g->evaluations = evaluations;
    g->feasible = 0;
    double worst = -INFINITY;
    for (size_t k = 0; k < n; ++k) {
        scratch[k] = pop[k].cost;
        worst = fmax(worst, pop[k].cost);
        g->feasible += pop[k].violation <= 0.0;
    }
    g->best_cost = pop[0].cost;
    const double upper = kth_smallest(scratch, n, n / 2);
    double lower = upper;
    if (n % 2 == 0) { /* the largest of the lower half, which the selection left below n / 2 */
        lower = scratch[0];
        for (size_t k = 1; k < n / 2; ++k) lower = fmax(lower, scratch[k]);
    }
    g->median_cost = 0.5 * (lower + upper);
    g->worst_cost = worst;
    g->best = archive[pop[0].id];
}

hasel_optimize_result *hasel_optimize_alloc(const hasel_scene *s)
{
    const hasel_optimize_config *c = &s->optimize;
    hasel_optimize_result *r = calloc(1, sizeof *r);
    if (r == NULL) return NULL;
    r->mu = (size_t)c->mu;
    r->generations = (size_t)c->generations;
    r->history = calloc(r->generations + 1, sizeof *r->history);
    r->initial = calloc(r->mu, sizeof *r->initial);
    r->final = calloc(r->mu, sizeof *r->final);
    if (!r->history || !r->initial || !r->final) {
        hasel_optimize_free(r);
        return NULL;
    }
    return r;
}

void hasel_optimize_free(hasel_optimize_result *r)
{
    if (r == NULL) return;
    free(r->driver_levels);
    free(r->history);
    free(r->initial);
    free(r->final);
    free(r);
}

static hasel_es_options strategy_options(const hasel_scene *s)
{
    const hasel_optimize_config *c = &s->optimize;
    hasel_es_options o = hasel_es_default_options((size_t)c->nparams);
    o.mu = (size_t)c->mu;
    o.lambda = (size_t)c->lambda;
    for (int i = 0; i < c->nparams; ++i) {
        o.lower[i] = c->lower[c->param[i]];
        o.upper[i] = c->upper[c->param[i]];
    }
    o.selection = c->selection;
    o.recombination = c->recombination;
    o.tau_global = c->tau_global;
    o.tau_local = c->tau_local;
    o.sigma_init = c->sigma_init;
    o.sigma_min = c->sigma_min;
    o.seed = (unsigned long)c->seed;
    return o;
}

int hasel_optimize_run(const hasel_scene *s, hasel_optimize_result *r, hasel_progress_fn progress, void *user,
                       hasel_error *err)
{
    const double t0 = now();
    const hasel_optimize_config *cfg = &s->optimize;
    const hasel_es_options eo = strategy_options(s);
    const hasel_cost_options co = hasel_optimize_cost_options(s);
    const size_t total = eo.mu + r->generations * eo.lambda;
    const size_t k = (size_t)cfg->circuit_top_k;
    run_context c = {s, NULL, NULL, eo.dim, NULL, 0, NULL, NULL, 0, 0, r->first_refusal};
    r->first_refusal[0] = '\0';
    hasel_driver *driver = NULL;
    hasel_es *es = NULL;
    hasel_cost_terms *terms = calloc(eo.mu > eo.lambda ? eo.mu : eo.lambda, sizeof *terms);
    double *cost = calloc(2 * (eo.mu + eo.lambda), sizeof *cost), *violation = cost + eo.mu + eo.lambda;
    c.archive = calloc(total + 1, sizeof *c.archive);
    c.circuit = calloc(k + 2, sizeof *c.circuit); /* the top k, or the final best and the reference */
    int st = terms && cost && c.archive && c.circuit ? HASEL_OK : hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    if (st == HASEL_OK)
        st = hasel_cost_alloc(&c.cost, &co, s->design.fibre.electrode_length / s->design.fibre.pouch_length, err);
    if (st == HASEL_OK) st = hasel_es_alloc(&es, &eo, err);
    if (st == HASEL_OK) r->peak_strain = hasel_cost_peak_strain(c.cost, &r->peak_alpha0);
    r->ranks = hasel_mpi_size();
    double tick = now();
    if (st == HASEL_OK && cfg->driver_tier) {
        /* Searched voltage: levels over its range; else the one voltage every candidate has. */
        int searched = 0;
        for (int i = 0; i < cfg->nparams; ++i) searched |= cfg->param[i] == HASEL_OPT_VOLTAGE;
        const double vmin = searched ? cfg->lower[HASEL_OPT_VOLTAGE] : s->design.fibre.voltage;
        const double vmax = searched ? cfg->upper[HASEL_OPT_VOLTAGE] : s->design.fibre.voltage;
        st = hasel_driver_alloc(&driver, s, searched ? (size_t)cfg->driver_levels : 1, vmin, vmax, err);
        c.driver = driver;
        if (st == HASEL_OK) {
            const hasel_driver_level *lv = hasel_driver_levels(driver, &r->ndriver_levels);
            r->driver_levels = malloc(r->ndriver_levels * sizeof *lv);
            if (r->driver_levels == NULL) st = hasel_error_set(err, HASEL_ENOMEM, "out of memory");
            else memcpy(r->driver_levels, lv, r->ndriver_levels * sizeof *lv);
        }
    }
    r->driver_s += now() - tick;
    r->characterise_s = r->driver_s;
    size_t evaluations = 0;
    for (size_t gen = 0; st == HASEL_OK && gen <= r->generations; ++gen) {
        size_t n = 0;
        hasel_es_ask(es, &c.x, &n);
        c.first_id = evaluations;
        tick = now();
        st = hasel_mpi_map(n, eval_quasistatic, &c, terms, err);
        for (size_t i = 0; st == HASEL_OK && i < n; ++i) {
            hasel_optimize_member *m = &c.archive[evaluations + i];
            expand(s, c.x + i * eo.dim, m->design);
            m->terms = terms[i];
            r->refused += terms[i].violation_of[HASEL_CONSTRAINT_MODEL] > 0.0;
        }
        r->quasistatic_s += now() - tick;
        tick = now();
        if (st == HASEL_OK) st = driver_tier(&c, evaluations, n, terms, &r->driver_evaluations, err);
        r->driver_s += now() - tick;
        tick = now();
        if (st == HASEL_OK && k > 0) {
            choose_circuit(&c, n, k < n ? k : n);
            st = circuit_tier(&c, k < n ? k : n, &r->circuit_evaluations, err);
        }
        r->circuit_s += now() - tick;
        for (size_t i = 0; st == HASEL_OK && i < n; ++i) {
            cost[i] = c.archive[evaluations + i].terms.cost;
            violation[i] = c.archive[evaluations + i].terms.violation;
        }
        evaluations += n;
        if (st == HASEL_OK) st = hasel_es_tell(es, cost, violation, err);
        if (st == HASEL_OK) {
            /* The step sizes of the archive's members are those they were made with. */
            size_t np = 0;
            const hasel_es_individual *pop = hasel_es_population(es, &np);
            for (size_t q = 0; q < np; ++q)
                memcpy(c.archive[pop[q].id].sigma, pop[q].sigma, eo.dim * sizeof(double));
            record(es, c.archive, evaluations, cost, &r->history[gen]);
            if (progress != NULL) progress(gen, r->generations, user);
        }
    }
    if (st == HASEL_OK) {
        size_t np = 0;
        const hasel_es_individual *pop = hasel_es_population(es, &np);
        for (size_t q = 0; q < np; ++q) {
            r->initial[q] = c.archive[q];
            r->final[q] = c.archive[pop[q].id];
        }
        r->best = r->final[0];
        r->evaluations = evaluations;
        /* The scene's own design, evaluated the same way, outside the search (in the archive's
         * spare last slot). */
        hasel_optimize_member *ref = &c.archive[total];
        const hasel_fibre f = hasel_scene_fibre(s);
        ref->design[HASEL_OPT_WIDTH] = f.width;
        ref->design[HASEL_OPT_ALPHA0] = f.alpha0;
        ref->design[HASEL_OPT_THICKNESS] = f.thickness;
        ref->design[HASEL_OPT_VOLTAGE] = f.voltage;
        st = hasel_mpi_map(1, eval_reference, &c, &ref->terms, err);
        if (st == HASEL_OK) st = driver_tier(&c, total, 1, &ref->terms, &r->driver_evaluations, err);
        if (st == HASEL_OK && cfg->circuit_final) {
            /* The final best (unless a generation's top k ran it) and the reference in one batch:
             * on two ranks they run side by side instead of one after the other. */
            tick = now();
            size_t n = 0;
            if (!r->best.terms.circuit) c.circuit[n++] = pop[0].id;
            c.circuit[n++] = total;
            st = circuit_tier(&c, n, &r->circuit_evaluations, err);
            r->best = r->final[0] = c.archive[pop[0].id];
            r->circuit_s += now() - tick;
        }
        r->best_fibre = hasel_optimize_fibre(s, r->best.design);
        r->reference = *ref;
    }
    r->driver_refused = c.driver_refused;
    hasel_es_free(es);
    hasel_driver_free(driver);
    hasel_cost_free(c.cost);
    free(terms);
    free(cost);
    free(c.archive);
    free(c.circuit);
    r->wall_s = now() - t0;
    return st;
}
