/* Files, figures and text of an optimisation (see optimize_report.h). Figures draw the designs in
 * mm, rad, um and kV; files keep SI units, named in their headers. */
#include "optimize_report.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "outfile.h"
#include "plot.h"
#include "../effects/effect.h"

static const char *const design_columns[HASEL_OPT_NPARAM] = {"width_m", "alpha0_rad", "thickness_m", "voltage_V"};
static const double display_scale[HASEL_OPT_NPARAM] = {1e3, 1.0, 1e6, 1e-3};
static const char *const display_label[HASEL_OPT_NPARAM] = {"width w (mm)", "alpha0 (rad)", "film thickness t (um)",
                                                            "voltage V (kV)"};
/* The paper's optimum [80 mm, 0.40 rad, 20 um, 7600 V], drawn for comparison. */
static const double paper_optimum[HASEL_OPT_NPARAM] = {80e-3, 0.40, 20e-6, 7600.0};

static const char *objective_name(int o) { return o == HASEL_OBJECTIVE_MAX_STRAIN ? "max_strain" : "paper"; }

int hasel_report_optimize_history_csv(FILE *fp, const hasel_optimize_result *r, hasel_error *err)
{
    fprintf(fp, "generation,evaluations,best_cost,median_cost,worst_cost,feasible_parents,best_violation,"
                "best_width_m,best_alpha0_rad,best_thickness_m,best_voltage_V\n");
    for (size_t g = 0; g <= r->generations; ++g) {
        const hasel_optimize_generation *h = &r->history[g];
        fprintf(fp, "%zu,%zu,%.17g,%.17g,%.17g,%zu,%.17g,%.17g,%.17g,%.17g,%.17g\n", h->generation, h->evaluations,
                h->best_cost, h->median_cost, h->worst_cost, h->feasible, h->best.terms.violation,
                h->best.design[0], h->best.design[1], h->best.design[2], h->best.design[3]);
    }
    if (ferror(fp)) return hasel_error_set(err, HASEL_EIO, "writing history.csv failed");
    return HASEL_OK;
}

static const char *tier_name(double tier)
{
    return tier >= HASEL_TIER_CIRCUIT ? "circuit" : tier >= HASEL_TIER_DRIVER ? "driver" : "quasi-static";
}

int hasel_report_optimize_population_csv(FILE *fp, const hasel_scene *s, const hasel_optimize_member *m, size_t n,
                                         hasel_error *err)
{
    fprintf(fp, "rank,width_m,alpha0_rad,thickness_m,voltage_V");
    for (int i = 0; i < s->optimize.nparams; ++i) fprintf(fp, ",sigma_%s", hasel_opt_param_names[s->optimize.param[i]]);
    fprintf(fp, ",cost,violation,feasible,max_strain,strain,strain_term,mimicry,force_N,force_term,force_at_split_N,efficiency,"
                "film_margin,liquid_margin,air_margin,blocked_force_N,load_strain,tier,circuit,peak_current_A,peak_power_W,"
                "supply_energy_J,run_strain,charge_time_s,reached\n");
    for (size_t k = 0; k < n; ++k) {
        const hasel_optimize_member *p = &m[k];
        const hasel_cost_terms *t = &p->terms;
        fprintf(fp, "%zu,%.17g,%.17g,%.17g,%.17g", k + 1, p->design[0], p->design[1], p->design[2], p->design[3]);
        for (int i = 0; i < s->optimize.nparams; ++i) fprintf(fp, ",%.6g", p->sigma[i]);
        fprintf(fp, ",%.17g,%.17g,%d,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.6g,%.6g,%.6g,%.6g,%.6g,%s,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%d\n",
                t->cost, t->violation, t->violation <= 0.0, t->max_strain, t->strain, t->strain_term, t->mimicry, t->force,
                t->force_term, t->force_split, t->efficiency, t->film_margin, t->liquid_margin, t->air_margin,
                t->blocked_force, t->load_strain, tier_name(t->tier), t->circuit > 0.0, t->peak_current, t->peak_power,
                t->supply_energy, t->run_strain, t->charge_time, t->reached > 0.0);
    }
    if (ferror(fp)) return hasel_error_set(err, HASEL_EIO, "writing a population file failed");
    return HASEL_OK;
}

static int join(char *out, size_t size, const char *dir, const char *name, hasel_error *err)
{
    int n = snprintf(out, size, "%s/%s", dir, name);
    if (n < 0 || (size_t)n >= size) return hasel_error_set(err, HASEL_EINVAL, "output path in '%s' is too long", dir);
    return HASEL_OK;
}

/* A material file (docs/models.md) of m; keys the material does not have are left out. */
static int write_material(const char *dir, const char *name, const hasel_material *m, hasel_error *err)
{
    char path[HASEL_PATH_MAX];
    hasel_outfile o;
    int s = join(path, sizeof path, dir, name, err);
    if (s == HASEL_OK) s = hasel_outfile_open(&o, path, err);
    if (s != HASEL_OK) return s;
    fprintf(o.fp, "; Written by haselsim with the optimised design (best-design.ini).\n[material]\n");
    fprintf(o.fp, "name = %s\nrole = %s\nrelative_permittivity = %.17g\n", m->name, m->role, m->relative_permittivity);
    const struct { const char *key; double v; } opt[] = {
        {"breakdown_field", m->breakdown_field}, {"youngs_modulus", m->youngs_modulus}, {"poisson_ratio", m->poisson_ratio},
        {"density", m->density}, {"tensile_strength", m->tensile_strength}, {"viscosity", m->viscosity}};
    for (size_t i = 0; i < sizeof opt / sizeof opt[0]; ++i)
        if (opt[i].v != 0.0) fprintf(o.fp, "%s = %.17g\n", opt[i].key, opt[i].v);
    return hasel_outfile_commit(&o, err);
}

int hasel_report_optimize_design(const char *dir, const hasel_scene *s, const hasel_optimize_result *r,
                                 hasel_error *err)
{
    const hasel_design *d = &s->design;
    const int outer = strcmp(d->outer.name, "air") != 0 || d->outer.relative_permittivity != 1.0;
    int st = write_material(dir, "best-film.ini", &d->film, err);
    if (st == HASEL_OK) st = write_material(dir, "best-liquid.ini", &d->liquid, err);
    if (st == HASEL_OK && outer) st = write_material(dir, "best-outer.ini", &d->outer, err);
    char path[HASEL_PATH_MAX];
    hasel_outfile o;
    if (st == HASEL_OK) st = join(path, sizeof path, dir, "best-design.ini", err);
    if (st == HASEL_OK) st = hasel_outfile_open(&o, path, err);
    if (st != HASEL_OK) return st;
    const hasel_fibre *f = &r->best_fibre;
    fprintf(o.fp, "; The best design of scene '%s' (haselsim, analysis = optimize, objective %s, seed %d):\n"
                  "; cost %.8g, %s. Use it as [fibre] design in any scene.\n[design]\n",
            s->name, objective_name(s->optimize.objective), s->optimize.seed, r->best.terms.cost,
            r->best.terms.violation <= 0.0 ? "feasible" : "NOT feasible");
    fprintf(o.fp, "name = optimum of %.40s\n", s->name);
    fprintf(o.fp, "pouch_length = %.17g\nelectrode_length = %.17g\nwidth = %.17g\nalpha0 = %.17g\nthickness = %.17g\n"
                  "voltage = %.17g\nfilm = best-film.ini\nliquid = best-liquid.ini\n",
            f->pouch_length, f->electrode_length, f->width, f->alpha0, f->thickness, f->voltage);
    if (outer) fprintf(o.fp, "outer = best-outer.ini\n");
    return hasel_outfile_commit(&o, err);
}

static cJSON *terms_json_fill(cJSON *o, const hasel_cost_terms *t);

static cJSON *terms_json(cJSON *parent, const char *name, const hasel_cost_terms *t)
{
    cJSON *o0 = cJSON_AddObjectToObject(parent, name);
    cJSON_AddStringToObject(o0, "tier", tier_name(t->tier));
    return terms_json_fill(o0, t);
}

static cJSON *terms_json_fill(cJSON *o, const hasel_cost_terms *t)
{
    cJSON_AddNumberToObject(o, "cost", t->cost);
    cJSON_AddNumberToObject(o, "max_strain", t->max_strain);
    cJSON_AddNumberToObject(o, "strain", t->strain);
    cJSON_AddNumberToObject(o, "strain_term", t->strain_term);
    cJSON_AddNumberToObject(o, "mimicry", t->mimicry);
    cJSON_AddNumberToObject(o, "force_below_split_N", t->force);
    cJSON_AddNumberToObject(o, "force_term", t->force_term);
    cJSON_AddNumberToObject(o, "force_at_split_N", t->force_split);
    cJSON_AddNumberToObject(o, "efficiency", t->efficiency);
    cJSON_AddNumberToObject(o, "film_margin", t->film_margin);
    cJSON_AddNumberToObject(o, "liquid_margin", t->liquid_margin);
    cJSON_AddNumberToObject(o, "air_margin", t->air_margin);
    cJSON_AddNumberToObject(o, "blocked_force_N", t->blocked_force);
    cJSON_AddNumberToObject(o, "load_strain", t->load_strain);
    if (t->tier > HASEL_TIER_QUASISTATIC) {
        cJSON_AddNumberToObject(o, "peak_current_A", t->peak_current);
        cJSON_AddNumberToObject(o, "peak_power_W", t->peak_power);
        cJSON_AddNumberToObject(o, "supply_energy_J", t->supply_energy);
        cJSON_AddNumberToObject(o, "run_strain", t->run_strain);
        cJSON_AddNumberToObject(o, "charge_time_s", t->charge_time);
        cJSON_AddBoolToObject(o, "reached", t->reached > 0.0);
    }
    return o;
}

static void limit(cJSON *o, const char *key, double v, int upper)
{
    if ((upper && isfinite(v)) || (!upper && v > 0.0)) cJSON_AddNumberToObject(o, key, v);
    else cJSON_AddNullToObject(o, key);
}

void hasel_report_optimize_json_fill(void *object, const hasel_scene *s, const hasel_optimize_result *r)
{
    cJSON *root = object;
    const hasel_optimize_config *c = &s->optimize;
    cJSON_AddStringToObject(root, "scene", s->name);
    cJSON_AddStringToObject(root, "analysis", "optimize");
    cJSON_AddStringToObject(root, "objective", objective_name(c->objective));
    cJSON *params = cJSON_AddArrayToObject(root, "parameters");
    for (int i = 0; i < c->nparams; ++i) cJSON_AddItemToArray(params, cJSON_CreateString(hasel_opt_param_names[c->param[i]]));
    cJSON *best = cJSON_AddObjectToObject(root, "best");
    for (int k = 0; k < HASEL_OPT_NPARAM; ++k) cJSON_AddNumberToObject(best, design_columns[k], r->best.design[k]);
    cJSON_AddNumberToObject(root, "cost", r->best.terms.cost);
    cJSON_AddBoolToObject(root, "feasible", r->best.terms.violation <= 0.0);
    cJSON_AddNumberToObject(root, "violation", r->best.terms.violation);
    terms_json(root, "terms", &r->best.terms);
    /* The scene's own design by the same cost: what the search is compared with. */
    cJSON *ref = cJSON_AddObjectToObject(root, "scene_design");
    for (int k = 0; k < HASEL_OPT_NPARAM; ++k) cJSON_AddNumberToObject(ref, design_columns[k], r->reference.design[k]);
    cJSON_AddBoolToObject(ref, "feasible", r->reference.terms.violation <= 0.0);
    terms_json(ref, "terms", &r->reference.terms);
    cJSON *cons = cJSON_AddObjectToObject(root, "constraints");
    cJSON *lim = cJSON_AddObjectToObject(cons, "limits");
    limit(lim, "min_efficiency", c->min_efficiency, 0);
    limit(lim, "min_margin_film", c->min_margin_film, 0);
    limit(lim, "min_margin_liquid", c->min_margin_liquid, 0);
    limit(lim, "min_margin_air", c->min_margin_air, 0);
    limit(lim, "min_load_margin", c->min_load_margin, 0);
    limit(lim, "load_force_N", hasel_load_force(s), 0);
    limit(lim, "max_voltage_V", c->max_voltage, 1);
    limit(lim, "max_peak_current_A", c->max_peak_current, 1);
    limit(lim, "max_peak_power_W", c->max_peak_power, 1);
    limit(lim, "max_charge_time_s", c->max_charge_time, 1);
    cJSON *viol = cJSON_AddObjectToObject(cons, "violation");
    for (int i = 0; i < HASEL_CONSTRAINT_COUNT; ++i)
        cJSON_AddNumberToObject(viol, hasel_constraint_names[i], r->best.terms.violation_of[i]);
    cJSON_AddStringToObject(cons, "handling", "feasibility rules (Deb 2000): feasible beats infeasible, then cost, "
                                              "then the sum of normalised violations");
    cJSON_AddNumberToObject(root, "generations", (double)r->generations);
    cJSON_AddNumberToObject(root, "evaluations", (double)r->evaluations);
    cJSON_AddNumberToObject(root, "circuit_evaluations", (double)r->circuit_evaluations);
    cJSON_AddNumberToObject(root, "driver_evaluations", (double)r->driver_evaluations);
    cJSON_AddNumberToObject(root, "driver_refused", (double)r->driver_refused);
    if (r->ndriver_levels > 0) {
        cJSON *dl = cJSON_AddArrayToObject(root, "driver_levels");
        for (size_t i = 0; i < r->ndriver_levels; ++i) {
            cJSON *l = cJSON_CreateObject();
            cJSON_AddNumberToObject(l, "voltage_V", r->driver_levels[i].voltage);
            cJSON_AddNumberToObject(l, "resistance_ohm", r->driver_levels[i].resistance);
            const hasel_driver_level *L = &r->driver_levels[i];
            cJSON_AddNumberToObject(l, "fit_error", L->fit_error);
            cJSON_AddBoolToObject(l, "fit_warning", L->fit_error > HASEL_DRIVER_FIT_WARN);
            cJSON_AddNumberToObject(l, "charge_current_limit_A", L->current_limit[0]);
            cJSON_AddNumberToObject(l, "discharge_current_limit_A", L->current_limit[1]);
            cJSON_AddNumberToObject(l, "quiescent_energy_J", L->quiescent_energy);
            cJSON_AddNumberToObject(l, "return_share", L->return_share);
            cJSON_AddItemToArray(dl, l);
        }
    }
    cJSON *tiers = cJSON_AddObjectToObject(root, "tier_wall_s");
    cJSON_AddNumberToObject(tiers, "quasi_static", r->quasistatic_s);
    cJSON_AddNumberToObject(tiers, "driver", r->driver_s);
    cJSON_AddNumberToObject(tiers, "driver_characterisation", r->characterise_s);
    cJSON_AddNumberToObject(tiers, "circuit", r->circuit_s);
    cJSON_AddNumberToObject(root, "refused", (double)r->refused);
    if (r->first_refusal[0] != '\0') cJSON_AddStringToObject(root, "first_refusal", r->first_refusal);
    else cJSON_AddNullToObject(root, "first_refusal");
    cJSON_AddNumberToObject(root, "mu", c->mu);
    cJSON_AddNumberToObject(root, "lambda", c->lambda);
    cJSON_AddNumberToObject(root, "seed", c->seed);
    cJSON_AddNumberToObject(root, "ranks", r->ranks);
    cJSON_AddNumberToObject(root, "peak_max_strain", r->peak_strain);
    cJSON_AddNumberToObject(root, "peak_max_strain_alpha0_rad", r->peak_alpha0);
    cJSON_AddNumberToObject(root, "wall_s", r->wall_s);
}

int hasel_report_optimize_convergence_plot(const hasel_scene *s, const hasel_optimize_result *r, const char *path,
                                           hasel_error *err)
{
    hasel_plot *pl = NULL;
    int st = hasel_plot_open(&pl, path, err);
    if (st != HASEL_OK) return st;
    FILE *g = hasel_plot_stream(pl);
    const int strain = s->optimize.objective == HASEL_OBJECTIVE_MAX_STRAIN;
    int positive = 1;
    fprintf(g, "$h << EOD\n");
    for (size_t k = 0; k <= r->generations; ++k) {
        const hasel_optimize_generation *h = &r->history[k];
        if (strain) fprintf(g, "%zu %.10g %.10g %.10g\n", h->generation, -100 * h->best_cost, -100 * h->median_cost,
                            -100 * h->worst_cost);
        else fprintf(g, "%zu %.10g %.10g %.10g\n", h->generation, h->best_cost, h->median_cost, h->worst_cost);
        positive &= h->best_cost > 0.0;
    }
    fprintf(g, "EOD\n");
    fputs("set title ", g);
    hasel_plot_put_textf(g, "Convergence: %s, mu %d, lambda %d, seed %d", s->name, s->optimize.mu, s->optimize.lambda,
                         s->optimize.seed);
    fputs(" noenhanced\n", g);
    fprintf(g, "set xlabel 'generation'\nset grid\nset key top right\n");
    if (strain) fprintf(g, "set ylabel 'maximum strain of the parents (%%)'\nset key bottom right\n");
    else fprintf(g, "set ylabel 'cost of the parents (Eq. 11-13)'\n%s", positive ? "set logscale y\n" : "");
    fprintf(g, "plot $h using 1:2 with lines lw 2 title 'best', $h using 1:3 with lines lw 2 title 'median', "
               "$h using 1:4 with lines lw 1 dt 2 title 'worst'\n");
    return hasel_plot_close(pl, err);
}

static void population_block(FILE *g, const char *name, const hasel_optimize_member *m, size_t n)
{
    fprintf(g, "$%s << EOD\n", name);
    for (size_t k = 0; k < n; ++k) {
        for (int i = 0; i < HASEL_OPT_NPARAM; ++i) fprintf(g, "%.10g ", m[k].design[i] * display_scale[i]);
        fprintf(g, "%.10g\n", m[k].terms.cost);
    }
    fprintf(g, "EOD\n");
}

int hasel_report_optimize_population_plot(const hasel_scene *s, const hasel_optimize_result *r, const char *path,
                                          hasel_error *err)
{
    const hasel_optimize_config *c = &s->optimize;
    hasel_plot *pl = NULL;
    int st = hasel_plot_open(&pl, path, err);
    if (st != HASEL_OK) return st;
    FILE *g = hasel_plot_stream(pl);
    population_block(g, "initial", r->initial, r->mu);
    population_block(g, "final", r->final, r->mu);
    /* Panels: consecutive pairs of the searched parameters (x, y), as the paper's Fig. 3a draws
     * thickness against alpha0; one parameter is drawn against the cost. */
    int pairs[2][2] = {{0, 1}, {2, 3}}, npanels = c->nparams >= 4 ? 2 : 1;
    if (c->nparams == 3) pairs[0][1] = 1;
    fprintf(g, "set multiplot layout 1,%d title ", npanels);
    hasel_plot_put_textf(g, "Population over the search space: %s (initial grey, after %zu generations red)", s->name,
                         r->generations);
    fputs(" noenhanced\nset grid\n", g);
    for (int p = 0; p < npanels; ++p) {
        const int xi = c->param[pairs[p][0]];
        const int yi = c->nparams > 1 ? c->param[pairs[p][1]] : -1;
        fprintf(g, "set xlabel '%s'\nset xrange [%.10g:%.10g]\n", display_label[xi], c->lower[xi] * display_scale[xi],
                c->upper[xi] * display_scale[xi]);
        if (yi >= 0) {
            fprintf(g, "set ylabel '%s'\nset yrange [%.10g:%.10g]\n", display_label[yi],
                    c->lower[yi] * display_scale[yi], c->upper[yi] * display_scale[yi]);
            fprintf(g, "plot $initial using %d:%d with points pt 7 ps 0.4 lc rgb '#b0b0b0' title 'initial', "
                       "$final using %d:%d with points pt 7 ps 0.5 lc rgb '#d62728' title 'final', "
                       "'-' using 1:2 with points pt 3 ps 2.5 lw 2 lc rgb '#1f77b4' title 'paper optimum'",
                    xi + 1, yi + 1, xi + 1, yi + 1);
            if (c->objective == HASEL_OBJECTIVE_MAX_STRAIN && yi == HASEL_OPT_ALPHA0)
                fprintf(g, ", %.10g with lines dt 2 lc rgb 'black' title 'peak of the maximum strain'", r->peak_alpha0);
            fprintf(g, "\n%.10g %.10g\ne\n", paper_optimum[xi] * display_scale[xi], paper_optimum[yi] * display_scale[yi]);
        } else {
            fprintf(g, "set ylabel 'cost'\nset autoscale y\n");
            fprintf(g, "plot $initial using %d:5 with points pt 7 ps 0.4 lc rgb '#b0b0b0' title 'initial', "
                       "$final using %d:5 with points pt 7 ps 0.5 lc rgb '#d62728' title 'final'\n",
                    xi + 1, xi + 1);
        }
    }
    fprintf(g, "unset multiplot\n");
    return hasel_plot_close(pl, err);
}

static void member_text(FILE *fp, const char *label, const hasel_scene *s, const hasel_optimize_result *r,
                        const hasel_optimize_member *b)
{
    const hasel_cost_terms *t = &b->terms;
    fprintf(fp, "%s: w %.4g mm, alpha0 %.4f rad, t %.4g um, V %.5g V; cost %.6g, %s\n", label, b->design[0] * 1e3,
            b->design[1], b->design[2] * 1e6, b->design[3], t->cost, t->violation <= 0.0 ? "feasible" : "NOT feasible");
    if (s->optimize.objective == HASEL_OBJECTIVE_MAX_STRAIN)
        fprintf(fp, "  max strain %.3f %% (peak over alpha0: %.3f %% at %.4f rad)\n", 100 * t->max_strain,
                100 * r->peak_strain, r->peak_alpha0);
    else
        fprintf(fp, "  strain %.2f %% (target %.2f %%), mimicry %.4g, force below %.3g %% strain %.4g N (%.4g N at it), "
                    "efficiency %.1f %%\n",
                100 * t->strain, 100 * s->optimize.strain_fraction * r->peak_strain, t->mimicry,
                100 * s->optimize.split_strain, t->force, t->force_split, 100 * t->efficiency);
    fprintf(fp, "  margins film %.3g, liquid %.3g, air %.3g; blocked force %.4g N, stroke under load %.2f %%",
            t->film_margin, t->liquid_margin, t->air_margin, t->blocked_force, 100 * t->load_strain);
    if (t->tier > HASEL_TIER_QUASISTATIC) {
        fprintf(fp, "\n  %s: peak current %.4g uA, peak power %.4g W, supply %.4g mJ, largest strain %.2f %%, ",
                tier_name(t->tier), 1e6 * t->peak_current, t->peak_power, 1e3 * t->supply_energy, 100 * t->run_strain);
        if (t->reached > 0.0) fprintf(fp, "90 %% of the stroke under load at %.4g ms", 1e3 * t->charge_time);
        else fprintf(fp, "never reaches 90 %% of the stroke under load");
    }
    fputc('\n', fp);
}

void hasel_report_optimize_text(FILE *fp, const hasel_scene *s, const hasel_optimize_result *r)
{
    fprintf(fp, "scene %s: optimize (%s) over %s; mu %d, lambda %d, %zu generations, %zu evaluations (%zu on the "
                "driver tier, %zu in the circuit, %zu refused by the model), %d rank%s, %.3g s\n",
            s->name, objective_name(s->optimize.objective), s->optimize.parameters_text, s->optimize.mu,
            s->optimize.lambda, r->generations, r->evaluations, r->driver_evaluations, r->circuit_evaluations, r->refused, r->ranks,
            r->ranks == 1 ? "" : "s", r->wall_s);
    if (r->first_refusal[0] != '\0') fprintf(fp, "  the model refused, first: %s\n", r->first_refusal);
    member_text(fp, "best", s, r, &r->best);
    member_text(fp, "scene's design", s, r, &r->reference);
    const hasel_cost_terms *t = &r->best.terms;
    if (t->violation > 0.0) {
        fprintf(fp, "  no feasible design found; the best violates:");
        for (int i = 0; i < HASEL_CONSTRAINT_COUNT; ++i)
            if (t->violation_of[i] > 0.0) fprintf(fp, " %s (%.3g)", hasel_constraint_names[i], t->violation_of[i]);
        fputc('\n', fp);
    }
}

typedef struct {
    const hasel_scene *s;
    const hasel_optimize_result *r;
    const hasel_optimize_member *m;
} csv_args;

static int write_file(const char *dir, const char *name, const csv_args *a, hasel_error *err)
{
    char path[HASEL_PATH_MAX];
    hasel_outfile o;
    int s = join(path, sizeof path, dir, name, err);
    if (s == HASEL_OK) s = hasel_outfile_open(&o, path, err);
    if (s != HASEL_OK) return s;
    s = a->m ? hasel_report_optimize_population_csv(o.fp, a->s, a->m, a->r->mu, err)
             : hasel_report_optimize_history_csv(o.fp, a->r, err);
    if (s == HASEL_OK) return hasel_outfile_commit(&o, err);
    hasel_outfile_abort(&o);
    return s;
}

int hasel_report_optimize_write(const char *dir, const char *ext, const hasel_scene *s,
                                const hasel_optimize_result *r, hasel_error *err)
{
    char path[HASEL_PATH_MAX], name[64];
    int st = HASEL_OK;
    if (ext != NULL) {
        snprintf(name, sizeof name, "convergence.%s", ext);
        if ((st = join(path, sizeof path, dir, name, err)) == HASEL_OK)
            st = hasel_report_optimize_convergence_plot(s, r, path, err);
        snprintf(name, sizeof name, "population.%s", ext);
        if (st == HASEL_OK && (st = join(path, sizeof path, dir, name, err)) == HASEL_OK)
            st = hasel_report_optimize_population_plot(s, r, path, err);
    }
    const csv_args history = {s, r, NULL}, initial = {s, r, r->initial}, final = {s, r, r->final};
    if (st == HASEL_OK) st = write_file(dir, "history.csv", &history, err);
    if (st == HASEL_OK) st = write_file(dir, "population-initial.csv", &initial, err);
    if (st == HASEL_OK) st = write_file(dir, "population-final.csv", &final, err);
    if (st == HASEL_OK) st = hasel_report_optimize_design(dir, s, r, err);
    return st;
}
