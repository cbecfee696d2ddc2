/* The [optimize] key table and its checks (see scene_optimize.h). Ranges of the bounds are the
 * model's validity, as for the [fibre] keys; the defaults are the paper's Eq. 15-18. */
#include "scene_optimize.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../fibre/fibre.h"
#include "../optimize/cost.h"
#include "../optimize/es.h"
#include "modelfile.h"

const char *const hasel_opt_param_names[HASEL_OPT_NPARAM] = {"width", "alpha0", "thickness", "voltage"};
const char *const hasel_opt_param_units[HASEL_OPT_NPARAM] = {"m", "rad", "m", "V"};

static const char *const selection_names[] = {"plus", "comma", NULL};
static const char *const recombination_names[] = {"discrete", "intermediate", NULL};
static const char *const objective_names[] = {"paper", "max_strain", NULL};
static const char *const driver_tier_names[] = {"auto", "on", "off", NULL};

#define AT(field) .section = "optimize", .offset = offsetof(hasel_optimize_config, field)
#define ONUM(key, field, lo_, open, hi_, hopen) \
    {.name = key, AT(field), .kind = HASEL_INI_NUMBER, .lo = lo_, .lo_open = open, .hi = hi_, .hi_open = hopen}
#define OINT(key, field, lo_, hi_) {.name = key, AT(field), .kind = HASEL_INI_INTEGER, .lo = lo_, .hi = hi_}
#define OCHOICE(key, field, list) {.name = key, AT(field), .kind = HASEL_INI_CHOICE, .names = list}

/* The bounds first, in the order of enum hasel_opt_param, min then max: the checks index them so. */
static const hasel_ini_key optimize_keys[] = {
    ONUM("width_min", lower[HASEL_OPT_WIDTH], 0.0, 1, 10.0, 0),
    ONUM("width_max", upper[HASEL_OPT_WIDTH], 0.0, 1, 10.0, 0),
    ONUM("alpha0_min", lower[HASEL_OPT_ALPHA0], 0.0, 1, HASEL_PI_2, 1),
    ONUM("alpha0_max", upper[HASEL_OPT_ALPHA0], 0.0, 1, HASEL_PI_2, 1),
    ONUM("thickness_min", lower[HASEL_OPT_THICKNESS], 1e-7, 0, 1e-2, 0),
    ONUM("thickness_max", upper[HASEL_OPT_THICKNESS], 1e-7, 0, 1e-2, 0),
    ONUM("voltage_min", lower[HASEL_OPT_VOLTAGE], 0.0, 0, 1e6, 0),
    ONUM("voltage_max", upper[HASEL_OPT_VOLTAGE], 0.0, 0, 1e6, 0),
    {.name = "parameters", AT(parameters_text), .kind = HASEL_INI_STRING,
     .size = sizeof(((hasel_optimize_config *)0)->parameters_text)},
    OINT("mu", mu, 2, 1000000),
    OINT("lambda", lambda, 1, 1000000),
    OINT("generations", generations, 0, 1000000),
    OINT("seed", seed, 0, 2147483647),
    OCHOICE("selection", selection, selection_names),
    OCHOICE("recombination", recombination, recombination_names),
    OCHOICE("objective", objective, objective_names),
    ONUM("tau_global", tau_global, 0.0, 0, 10.0, 0), /* 0: the strategy's 1/sqrt(2n) */
    ONUM("tau_local", tau_local, 0.0, 0, 10.0, 0),   /* 0: 1/sqrt(2 sqrt(n)) */
    ONUM("sigma_init", sigma_init, 0.0, 1, 1.0, 0),
    ONUM("sigma_min", sigma_min, 0.0, 1, 1.0, 0),
    OINT("points", points, 16, 100000),
    OINT("nodes", nodes, 0, 100000),
    {.name = "muscle", AT(muscle_path), .kind = HASEL_INI_PATH, .size = HASEL_PATH_MAX},
    ONUM("strain_fraction", strain_fraction, 0.0, 1, 1.0, 0),
    ONUM("split_strain", split_strain, 0.0, 1, 0.5, 1),
    ONUM("force_target", force_target, 0.0, 1, 1e6, 0),
    ONUM("weight_strain", weight_strain, 0.0, 0, 1e6, 0),
    ONUM("weight_mimicry", weight_mimicry, 0.0, 0, 1e6, 0),
    ONUM("weight_force", weight_force, 0.0, 0, 1e6, 0),
    ONUM("min_efficiency", min_efficiency, 0.0, 0, 0.5, 0),
    ONUM("min_margin", min_margin_removed, 0.0, 0, 1e6, 0),
    ONUM("min_margin_film", min_margin_film, 0.0, 0, 1e6, 0),
    ONUM("min_margin_liquid", min_margin_liquid, 0.0, 0, 1e6, 0),
    ONUM("min_margin_air", min_margin_air, 0.0, 0, 1e6, 0),
    ONUM("min_load_margin", min_load_margin, 0.0, 0, 1e6, 0),
    ONUM("max_voltage", max_voltage, 0.0, 1, 1e6, 0),
    ONUM("max_peak_current", max_peak_current, 0.0, 1, 1e6, 0),
    ONUM("max_peak_power", max_peak_power, 0.0, 1, 1e9, 0),
    ONUM("max_charge_time", max_charge_time, 0.0, 1, 1e6, 0),
    OINT("circuit_top_k", circuit_top_k, 0, 1000000),
    {.name = "circuit_final", AT(circuit_final), .kind = HASEL_INI_SWITCH},
    {.name = "circuit_voltage_param", AT(circuit_voltage_param), .kind = HASEL_INI_STRING,
     .size = sizeof(((hasel_optimize_config *)0)->circuit_voltage_param)},
    ONUM("circuit_voltage_scale", circuit_voltage_scale, 0.0, 1, 1e6, 0),
    OCHOICE("driver_tier", driver_tier, driver_tier_names),
    OINT("driver_levels", driver_levels, 1, 64),
};
#define NOPT (sizeof optimize_keys / sizeof optimize_keys[0])

/* Index of a key in the table (every name used below is in it). */
static size_t key(const char *name)
{
    size_t i = 0;
    while (i + 1 < NOPT && strcmp(optimize_keys[i].name, name) != 0) ++i;
    return i;
}

void hasel_optimize_config_defaults(hasel_optimize_config *c)
{
    memset(c, 0, sizeof *c);
    static const double lo[] = {30e-3, 0.29, 18e-6, 3000.0}, hi[] = {200e-3, 1.12, 80e-6, 8000.0}; /* Eq. 15-18 */
    for (int i = 0; i < HASEL_OPT_NPARAM; ++i) {
        c->lower[i] = lo[i];
        c->upper[i] = hi[i];
        c->param[i] = i;
    }
    c->nparams = HASEL_OPT_NPARAM;
    snprintf(c->parameters_text, sizeof c->parameters_text, "width, alpha0, thickness, voltage");
    c->generations = 100;
    /* The strategy's and the cost's own defaults, so that each number is written once. */
    const hasel_es_options e = hasel_es_default_options(HASEL_OPT_NPARAM);
    c->mu = (int)e.mu;
    c->lambda = (int)e.lambda;
    c->seed = (int)e.seed;
    c->selection = e.selection;
    c->recombination = e.recombination;
    c->sigma_init = e.sigma_init;
    c->sigma_min = e.sigma_min;
    const hasel_cost_options o = hasel_cost_default_options();
    c->objective = o.objective;
    c->points = (int)o.points;
    c->nodes = (int)o.nodes;
    c->muscle = o.muscle;
    c->strain_fraction = o.strain_fraction;
    c->split_strain = o.split_strain;
    c->force_target = o.force_target;
    c->weight_strain = o.weight_strain;
    c->weight_mimicry = o.weight_mimicry;
    c->weight_force = o.weight_force;
    c->min_efficiency = o.min_efficiency;
    c->min_margin_film = o.min_margin_film;
    c->min_margin_liquid = o.min_margin_liquid;
    c->min_margin_air = o.min_margin_air;
    c->min_load_margin = o.min_load_margin;
    c->driver_tier = HASEL_DRIVER_TIER_AUTO;
    c->driver_levels = 3;
    c->max_voltage = o.max_voltage;
    c->max_peak_current = o.max_peak_current;
    c->max_peak_power = o.max_peak_power;
    c->max_charge_time = o.max_charge_time;
    c->circuit_voltage_scale = 1.0;
}

size_t hasel_optimize_keys(hasel_ini_key *keys, size_t max, size_t base)
{
    if (NOPT > max) return 0; /* the caller's table is too small: it refuses to go on */
    for (size_t i = 0; i < NOPT; ++i) {
        keys[i] = optimize_keys[i];
        keys[i].offset += base;
    }
    return NOPT;
}

typedef struct { char text[HASEL_PATH_MAX + 16]; } where_t;

static where_t at(const char *path, const unsigned *seen, size_t key)
{
    where_t w;
    if (seen[key]) snprintf(w.text, sizeof w.text, "%s:%u", path, seen[key]);
    else snprintf(w.text, sizeof w.text, "%s", path);
    return w;
}

/* "thickness, alpha0" into c->param; names checked, none twice. */
static int parse_parameters(hasel_optimize_config *c, const unsigned *seen, const char *path, hasel_error *err)
{
    char buf[sizeof c->parameters_text];
    memcpy(buf, c->parameters_text, sizeof buf);
    c->nparams = 0;
    int used[HASEL_OPT_NPARAM] = {0};
    for (char *save = NULL, *tok = strtok_r(buf, ", \t", &save); tok != NULL; tok = strtok_r(NULL, ", \t", &save)) {
        int k = 0;
        while (k < HASEL_OPT_NPARAM && strcmp(tok, hasel_opt_param_names[k]) != 0) ++k;
        if (k == HASEL_OPT_NPARAM)
            return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] parameters: '%s' is not width, alpha0, thickness or voltage",
                                   at(path, seen, key("parameters")).text, tok);
        if (used[k])
            return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] parameters: '%s' is given twice",
                                   at(path, seen, key("parameters")).text, tok);
        used[k] = 1;
        c->param[c->nparams++] = k;
    }
    if (c->nparams == 0)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] parameters is empty: name some of width, alpha0, thickness, voltage",
                               at(path, seen, key("parameters")).text);
    return HASEL_OK;
}

/* A key that changes nothing is refused, never ignored (docs/scenes.md, "[optimize] keys that have
 * no effect"): the bounds of a parameter the search does not vary, the keys only the paper's cost
 * reads under objective = max_strain, the strategy's mutation keys without a generation, a voltage
 * cap no candidate can exceed or meet. design: the scene's width, alpha0, thickness and voltage. */
static int check_effect(const hasel_optimize_config *c, const unsigned *seen, const char *path,
                        const double design[HASEL_OPT_NPARAM], hasel_error *err)
{
    int searched[HASEL_OPT_NPARAM] = {0};
    for (int i = 0; i < c->nparams; ++i) searched[c->param[i]] = 1;
    for (int k = 0; k < HASEL_OPT_NPARAM; ++k) {
        if (searched[k]) continue;
        for (size_t b = 2 * (size_t)k; b <= 2 * (size_t)k + 1; ++b) {
            if (!seen[b]) continue;
            const double lo = seen[2 * k] ? c->lower[k] : -HUGE_VAL, hi = seen[2 * k + 1] ? c->upper[k] : HUGE_VAL;
            char outside[160] = "";
            if (!(design[k] >= lo && design[k] <= hi))
                snprintf(outside, sizeof outside, ", and the design's %s %g %s, which every candidate has, lies outside them",
                         hasel_opt_param_names[k], design[k], hasel_opt_param_units[k]);
            return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] %s has no effect: %s is not searched (parameters = %s)%s",
                                   at(path, seen, b).text, optimize_keys[b].name, hasel_opt_param_names[k],
                                   c->parameters_text, outside);
        }
    }
    if (c->objective == HASEL_OBJECTIVE_MAX_STRAIN) {
        /* The geometric stroke alone: no force curve, so none of the paper cost's terms and limits. */
        static const char *const paper_only[] = {"points", "nodes", "muscle", "strain_fraction", "split_strain",
                                                 "force_target", "weight_strain", "weight_mimicry", "weight_force",
                                                 "min_efficiency", "min_load_margin"};
        for (size_t i = 0; i < sizeof paper_only / sizeof paper_only[0]; ++i)
            if (seen[key(paper_only[i])])
                return hasel_error_set(err, HASEL_EINVAL,
                                       "%s: [optimize] %s has no effect with objective = max_strain: it is read by the paper's "
                                       "cost (Eq. 11-14), which this objective does not compute",
                                       at(path, seen, key(paper_only[i])).text, paper_only[i]);
    }
    if (c->generations == 0) {
        static const char *const mutation[] = {"lambda", "selection", "recombination", "tau_global", "tau_local", "sigma_min"};
        for (size_t i = 0; i < sizeof mutation / sizeof mutation[0]; ++i)
            if (seen[key(mutation[i])])
                return hasel_error_set(err, HASEL_EINVAL,
                                       "%s: [optimize] %s has no effect with generations = 0: only the initial population is evaluated",
                                       at(path, seen, key(mutation[i])).text, mutation[i]);
    }
    const size_t vmax = key("max_voltage");
    if (seen[vmax]) {
        const int v = HASEL_OPT_VOLTAGE;
        if (!searched[v])
            return hasel_error_set(err, HASEL_EINVAL,
                                   "%s: [optimize] max_voltage has no effect: voltage is not searched (parameters = %s), every "
                                   "candidate has the design's %g V%s",
                                   at(path, seen, vmax).text, c->parameters_text, design[v],
                                   design[v] > c->max_voltage ? ", above it: none could meet it" : "");
        if (c->max_voltage < c->lower[v])
            return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] max_voltage = %g V is below voltage_min = %g V%s: no candidate can meet it",
                                   at(path, seen, vmax).text, c->max_voltage, c->lower[v],
                                   seen[2 * v] ? "" : " (the default)");
        if (c->max_voltage >= c->upper[v])
            return hasel_error_set(err, HASEL_EINVAL,
                                   "%s: [optimize] max_voltage = %g V has no effect: it is not below voltage_max = %g V%s, so no candidate exceeds it",
                                   at(path, seen, vmax).text, c->max_voltage, c->upper[v], seen[2 * v + 1] ? "" : " (the default)");
    }
    if (seen[key("circuit_voltage_scale")] && c->circuit_voltage_param[0] == '\0')
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [optimize] circuit_voltage_scale has no effect without circuit_voltage_param (it scales that .param)",
                               at(path, seen, key("circuit_voltage_scale")).text);
    return HASEL_OK;
}

int hasel_optimize_config_finish(hasel_optimize_config *c, const unsigned *seen, const char *path, int active,
                                 int netlist, double load_force, const double design[HASEL_OPT_NPARAM], hasel_error *err)
{
    if (!active) {
        for (size_t i = 0; i < NOPT; ++i)
            if (seen[i])
                return hasel_error_set(err, HASEL_EINVAL,
                                       "%s: [optimize] %s is given but [scene] analysis is not optimize",
                                       at(path, seen, i).text, optimize_keys[i].name);
        return HASEL_OK;
    }
    int s = parse_parameters(c, seen, path, err);
    if (s != HASEL_OK) return s;
    for (int k = 0; k < HASEL_OPT_NPARAM; ++k)
        if (!(c->lower[k] < c->upper[k])) {
            const size_t key = seen[2 * k + 1] ? 2 * (size_t)k + 1 : 2 * (size_t)k;
            return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] %s_min = %g must be below %s_max = %g",
                                   at(path, seen, key).text, hasel_opt_param_names[k], c->lower[k],
                                   hasel_opt_param_names[k], c->upper[k]);
        }
    if ((s = check_effect(c, seen, path, design, err)) != HASEL_OK) return s;
    if (c->selection == HASEL_ES_COMMA && c->lambda < c->mu)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] selection = comma needs lambda >= mu (lambda %d, mu %d)",
                               at(path, seen, seen[key("selection")] ? key("selection") : key("lambda")).text, c->lambda, c->mu);
    if (!(c->sigma_min <= c->sigma_init))
        return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] sigma_min = %g exceeds sigma_init = %g",
                               at(path, seen, key("sigma_min")).text, c->sigma_min, c->sigma_init);
    if ((c->circuit_top_k > 0 || c->circuit_final) && !netlist)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] %s needs a driver netlist ([drive] kind = netlist)",
                               at(path, seen, key(c->circuit_top_k > 0 ? "circuit_top_k" : "circuit_final")).text,
                               c->circuit_top_k > 0 ? "circuit_top_k" : "circuit_final");
    if (seen[key("min_margin")])
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [optimize] min_margin is gone: give min_margin_film, min_margin_liquid and/or min_margin_air "
                               "(the liquid's is a conservative bulk bound, docs/optimisation.md)",
                               at(path, seen, key("min_margin")).text);
    if (seen[key("min_load_margin")] && !(load_force > 0.0))
        return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] min_load_margin needs a [load] force > 0",
                               at(path, seen, key("min_load_margin")).text);
    if (!seen[key("min_load_margin")] && load_force > 0.0) c->min_load_margin = 1.0;
    /* The dynamic limits: measured by the driver tier on every candidate, by the circuit on a few. */
    static const char *const dynamic[] = {"max_peak_current", "max_peak_power", "max_charge_time"};
    int any_dynamic = 0;
    for (size_t i = 0; i < 3; ++i) any_dynamic |= seen[key(dynamic[i])] != 0;
    const size_t tier_key = key("driver_tier");
    if (c->driver_tier == HASEL_DRIVER_TIER_ON && !netlist)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] driver_tier = on needs a driver netlist ([drive] kind = netlist)",
                               at(path, seen, tier_key).text);
    if (c->driver_tier == HASEL_DRIVER_TIER_OFF && seen[tier_key] && !(netlist && any_dynamic))
        return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] driver_tier = off has no effect: %s, so the tier is off anyway",
                               at(path, seen, tier_key).text,
                               netlist ? "no max_peak_current, max_peak_power or max_charge_time is given" : "there is no driver netlist");
    c->driver_tier = c->driver_tier == HASEL_DRIVER_TIER_ON || (c->driver_tier == HASEL_DRIVER_TIER_AUTO && netlist && any_dynamic);
    if (seen[key("driver_levels")] && !c->driver_tier)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] driver_levels is for the driver tier (driver_tier = on)",
                               at(path, seen, key("driver_levels")).text);
    int voltage_searched = 0;
    for (int i = 0; i < c->nparams; ++i) voltage_searched |= c->param[i] == HASEL_OPT_VOLTAGE;
    if (seen[key("driver_levels")] && !voltage_searched)
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [optimize] driver_levels has no effect: voltage is not searched (parameters = %s), so the "
                               "driver is characterised at the design's one voltage",
                               at(path, seen, key("driver_levels")).text, c->parameters_text);
    for (size_t i = 0; i < 3; ++i)
        if (seen[key(dynamic[i])] && c->circuit_top_k == 0 && !c->circuit_final && !c->driver_tier)
            return hasel_error_set(err, HASEL_EINVAL,
                                   "%s: [optimize] %s is measured in a dynamic run: it needs the driver tier (a driver netlist), "
                                   "circuit_top_k > 0 or circuit_final = on",
                                   at(path, seen, key(dynamic[i])).text, dynamic[i]);
    if (c->nodes > 0 && c->nodes < 8)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] nodes = %d: 0 (the model at every state) or at least 8",
                               at(path, seen, key("nodes")).text, c->nodes);
    const int circuit = c->circuit_top_k > 0 || c->circuit_final || c->driver_tier;
    if (circuit && voltage_searched && c->circuit_voltage_param[0] == '\0')
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: [optimize] voltage is searched and the driver or circuit tier is on: give circuit_voltage_param "
                               "(the netlist's .param that sets the drive voltage), or every candidate would run at the netlist's own",
                               at(path, seen, key(c->circuit_top_k > 0 ? "circuit_top_k" : c->circuit_final ? "circuit_final" : "driver_tier")).text);
    static const char *const with_circuit[] = {"circuit_voltage_param", "circuit_voltage_scale"};
    for (size_t i = 0; i < 2; ++i)
        if (seen[key(with_circuit[i])] && !circuit)
            return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] %s is for the driver and circuit tiers (a driver netlist with circuit_top_k > 0, circuit_final = on or driver_tier = on)",
                                   at(path, seen, key(with_circuit[i])).text, with_circuit[i]);
    if (c->circuit_top_k > c->lambda)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [optimize] circuit_top_k = %d exceeds lambda = %d",
                               at(path, seen, key("circuit_top_k")).text, c->circuit_top_k, c->lambda);
    if (seen[key("muscle")]) {
        s = hasel_muscle_load(c->muscle_path, &c->muscle, err);
        if (s != HASEL_OK) hasel_error_prefix(err, "%s: [optimize] muscle", at(path, seen, key("muscle")).text);
    }
    return s;
}
