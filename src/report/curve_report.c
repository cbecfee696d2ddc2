/* CSV, JSON, text and plot of a quasi-static curve (see curve_report.h). */
#include "curve_report.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "plot.h"
#include "json.h"

static const char *stop_name(int stop)
{
    if (stop == (HASEL_STOP_ELECTRODE | HASEL_STOP_CIRCLE)) return "electrode+circle";
    return stop == HASEL_STOP_ELECTRODE ? "electrode" : "circle";
}

int hasel_report_curve_csv(FILE *fp, const hasel_curve *c, hasel_error *err)
{
    fprintf(fp, "alpha_rad,zipped_length_m,strain,force_N,capacitance_F,force_kellaris_N,"
                "actuator_length_m,dcapacitance_dalpha_F_rad\n");
    for (size_t i = 0; i < c->n; ++i)
        /* + 0.0 prints a negative zero as 0 */
        fprintf(fp, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", c->alpha[i], c->zipped_length[i] + 0.0,
                c->strain[i] + 0.0, c->force[i] + 0.0, c->capacitance[i] + 0.0, c->force_kellaris[i] + 0.0,
                c->length[i], c->dcapacitance[i] + 0.0);
    if (ferror(fp)) return hasel_error_set(err, HASEL_EIO, "writing the curve CSV failed");
    return HASEL_OK;
}

/* A number, or null where the figure is unknown (JSON has no infinity). */
/* A margin of 0 is "not known" (no breakdown field given): null, as a value that is not finite. */
static void add_number(cJSON *o, const char *key, double x, int zero_is_unknown)
{
    hasel_json_number(o, key, zero_is_unknown && x == 0.0 ? NAN : x);
}

static void add_array(cJSON *o, const char *key, const double *x, size_t n)
{
    cJSON *a = cJSON_AddArrayToObject(o, key);
    for (size_t i = 0; a != NULL && i < n; ++i) cJSON_AddItemToArray(a, cJSON_CreateNumber(x[i]));
}

int hasel_report_curve_json(const hasel_curve *c, const hasel_curve_summary *s, const hasel_pouch *p,
                            char **text, hasel_error *err)
{
    const hasel_fibre *f = &p->fibre;
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "analysis", "curve");
    cJSON_AddStringToObject(root, "capacitance_model", s->model);
    cJSON *d = cJSON_AddObjectToObject(root, "design");
    add_number(d, "pouch_length_m", f->pouch_length, 0);
    add_number(d, "electrode_length_m", f->electrode_length, 0);
    add_number(d, "width_m", f->width, 0);
    add_number(d, "thickness_m", f->thickness, 0);
    add_number(d, "alpha0_rad", f->alpha0, 0);
    add_number(d, "voltage_V", f->voltage, 0);
    add_number(d, "film_permittivity", f->eps_film, 0);
    add_number(d, "liquid_permittivity", f->eps_liquid, 0);
    add_number(d, "outer_permittivity", f->eps_outer, 0);
    add_number(d, "film_breakdown_field_V_m", f->film_breakdown_field, 1);
    add_number(d, "liquid_breakdown_field_V_m", f->liquid_breakdown_field, 1);

    cJSON *cols = cJSON_AddObjectToObject(root, "curve");
    add_array(cols, "alpha_rad", c->alpha, c->n);
    add_array(cols, "zipped_length_m", c->zipped_length, c->n);
    add_array(cols, "strain", c->strain, c->n);
    add_array(cols, "force_N", c->force, c->n);
    add_array(cols, "capacitance_F", c->capacitance, c->n);
    add_array(cols, "force_kellaris_N", c->force_kellaris, c->n);
    add_array(cols, "actuator_length_m", c->length, c->n);

    cJSON *sm = cJSON_AddObjectToObject(root, "summary");
    add_number(sm, "alpha_end_rad", s->alpha_end, 0);
    cJSON_AddStringToObject(sm, "stop", stop_name(s->stop));
    add_number(sm, "max_strain", s->max_strain, 0);
    add_number(sm, "no_load_strain", s->energy.no_load_strain, 0);
    add_number(sm, "blocked_force_N", s->blocked_force, 0);
    add_number(sm, "blocked_force_kellaris_N", s->blocked_force_kellaris, 0);
    add_number(sm, "capacitance_start_F", s->energy.capacitance_start, 0);
    add_number(sm, "capacitance_end_F", s->energy.capacitance_end, 0);
    cJSON *e = cJSON_AddObjectToObject(sm, "energy");
    add_number(e, "supply_J", s->energy.supply, 0);
    add_number(e, "available_work_J", s->energy.available_work, 0);
    add_number(e, "efficiency_available", s->energy.efficiency_available, 0);
    add_number(e, "best_load_N", s->energy.best_load, 0);
    add_number(e, "best_load_strain", s->energy.best_load_strain, 0);
    add_number(e, "best_load_work_J", s->energy.best_load_work, 0);
    add_number(e, "best_load_supply_J", s->energy.best_load_supply, 0);
    add_number(e, "efficiency_best_load", s->energy.efficiency_best_load, 0);
    add_number(e, "efficiency_best_load_recovering", s->energy.efficiency_best_load_recovering, 0);
    cJSON *b = cJSON_AddObjectToObject(sm, "breakdown");
    add_number(b, "film_field_V_m", s->breakdown.film_field, 0);
    add_number(b, "liquid_field_V_m", s->breakdown.liquid_field, 0);
    add_number(b, "film_margin", s->breakdown.film_margin, 1);
    add_number(b, "liquid_margin", s->breakdown.liquid_margin, 1);
    add_number(b, "breakdown_voltage_V", s->breakdown_voltage, 1);

    *text = cJSON_Print(root);
    cJSON_Delete(root);
    if (*text == NULL) return hasel_error_set(err, HASEL_ENOMEM, "cannot build the JSON summary");
    return HASEL_OK;
}

static const char *const pocket_bound_names[HASEL_CURVE_POCKET_CASES] = {"clamped", "seals", "field"};

int hasel_report_pocket_json(cJSON *root, const hasel_curve_pocket *c, const hasel_curve_summary *s, hasel_error *err)
{
    cJSON *pk = cJSON_AddObjectToObject(root, "pocket");
    if (pk == NULL) return hasel_error_set(err, HASEL_ENOMEM, "cannot build the JSON summary");
    for (int b = 0; b < HASEL_CURVE_POCKET_CASES; ++b) {
        const hasel_pocket_stroke *st = &c->stroke[b];
        cJSON *o = cJSON_AddObjectToObject(pk, pocket_bound_names[b]);
        add_number(o, "alpha_start_rad", st->start.alpha, 0);
        add_number(o, "alpha_end_rad", st->end.alpha, 0);
        cJSON_AddStringToObject(o, "stop", stop_name(st->stop));
        add_number(o, "start_strain", st->start.strain, 0);
        add_number(o, "max_strain", st->end.strain, 0);
        add_number(o, "stroke_loss", s->max_strain - st->end.strain, 0);
        add_number(o, "zipped_length_end_m", st->end.zipped_length, 0);
        add_number(o, "tension_end_N_m", st->end.tension, 0);
        add_number(o, "boundary_layer_end_m", st->end.boundary_layer, 0);
        add_number(o, "pocket_fraction_end", st->end.pocket_fraction, 0);
        add_number(o, "capacitance_end_F", st->end.capacitance, 0);
        add_number(o, "capacitance_change_end", st->end.capacitance / s->energy.capacitance_end - 1.0, 0);
        cJSON *cols = cJSON_AddObjectToObject(o, "curve");
        const char *names[] = {"alpha_rad", "strain", "zipped_length_m", "capacitance_F", "pocket_fraction",
                               "boundary_layer_m"};
        for (size_t j = 0; cols != NULL && j < sizeof names / sizeof names[0]; ++j) {
            cJSON *a = cJSON_AddArrayToObject(cols, names[j]);
            for (size_t i = 0; a != NULL && i < c->n; ++i) {
                const hasel_pocket_state *x = &c->state[b][i];
                const double v[] = {x->alpha, x->strain, x->zipped_length, x->capacitance, x->pocket_fraction,
                                    x->boundary_layer};
                if (!isfinite(v[j]))
                    return hasel_error_set(err, HASEL_ESOLVER, "pocket: non-finite %s at alpha = %.17g rad", names[j],
                                           x->alpha);
                cJSON_AddItemToArray(a, cJSON_CreateNumber(v[j]));
            }
        }
    }
    if (c->has_drainage) {
        cJSON *d = cJSON_AddObjectToObject(pk, "drainage");
        add_number(d, "time_scale_s", c->drainage[0].time_scale, 0);
        static const char *const at[2] = {"40ms", "1s"};
        for (int j = 0; d != NULL && j < 2; ++j) {
            char key[64];
            snprintf(key, sizeof key, "film_%s_m", at[j]);
            add_number(d, key, c->drainage[j].film, 0);
            snprintf(key, sizeof key, "trapped_fraction_%s", at[j]);
            add_number(d, key, c->drainage[j].trapped_fraction, 0);
            snprintf(key, sizeof key, "zipped_capacitance_factor_%s", at[j]);
            add_number(d, key, c->drainage[j].capacitance_factor, 0);
        }
    }
    return HASEL_OK;
}

void hasel_report_pocket_text(FILE *fp, const hasel_curve_pocket *c, const hasel_curve_summary *s)
{
    static const char *const what[HASEL_CURVE_POCKET_CASES] = {
        "all four corners round (the field ignored in the front's corner)",
        "the seal's corners only (the field pulls the front's corner sharp)",
        "the seal's corners as clamps, the front's as the elastica in the electrode's field"};
    for (int b = 0; b < HASEL_CURVE_POCKET_CASES; ++b) {
        const hasel_pocket_stroke *st = &c->stroke[b];
        fprintf(fp, "pocket, %s: %s\n", pocket_bound_names[b], what[b]);
        fprintf(fp, "  max strain %.2f %% (ideal %.2f %%, %s stop at alpha %.4f rad); pocket %.2f %% of the liquid, "
                    "boundary layer %.3g mm under %.3g N/m; C at the stop %.4g pF (%+.1f %%)\n",
                100 * st->end.strain, 100 * s->max_strain, stop_name(st->stop), st->end.alpha,
                100 * st->end.pocket_fraction, st->end.boundary_layer * 1e3, st->end.tension,
                st->end.capacitance * 1e12, 100 * (st->end.capacitance / s->energy.capacitance_end - 1.0));
        if (st->stop & HASEL_STOP_ELECTRODE)
            fprintf(fp, "  (at the electrode stop: under the load that just holds the front at the electrode's end; "
                        "with less load the films slacken there, beyond this model)\n");
        if ((st->stop & HASEL_STOP_ELECTRODE) && st->bound == HASEL_POCKET_FIELD)
            fprintf(fp, "  (the field ends at the electrode's end, where the front's corner is held like a clamp: "
                        "'clamped' is the case that applies there)\n");
    }
    if (c->has_drainage)
        fprintf(fp, "pocket, drainage of the zipped region (time scale %.3g ms): a film of %.3g um after 40 ms, %.3g um "
                    "after 1 s (%.2f %% of the liquid; the zipped plate's C %.1f %% low)\n",
                c->drainage[0].time_scale * 1e3, c->drainage[0].film * 1e6, c->drainage[1].film * 1e6,
                100 * c->drainage[1].trapped_fraction, 100 * (1.0 - c->drainage[1].capacitance_factor));
}

void hasel_report_curve_text(FILE *fp, const hasel_curve_summary *s, const hasel_pouch *p)
{
    const hasel_fibre *f = &p->fibre;
    fprintf(fp, "design: Lp %.4g mm, Le %.4g mm, w %.4g mm, t %.4g um, alpha0 %.4g rad, V %.5g V\n",
            f->pouch_length * 1e3, f->electrode_length * 1e3, f->width * 1e3, f->thickness * 1e6, f->alpha0,
            f->voltage);
    fprintf(fp, "capacitance model: %s\n", s->model);
    fprintf(fp, "stroke end: alpha %.4f rad (%s stop), max strain %.2f %%, no-load strain %.2f %%\n", s->alpha_end,
            stop_name(s->stop), 100 * s->max_strain, 100 * s->energy.no_load_strain);
    fprintf(fp, "blocked force: %.4g N (Kellaris closed form %.4g N)\n", s->blocked_force, s->blocked_force_kellaris);
    fprintf(fp, "capacitance: %.4g pF at rest, %.4g pF at the stop\n", s->energy.capacitance_start * 1e12,
            s->energy.capacitance_end * 1e12);
    fprintf(fp, "energy per stroke: supply %.4g mJ, available work %.4g mJ (efficiency %.1f %%)\n",
            s->energy.supply * 1e3, s->energy.available_work * 1e3, 100 * s->energy.efficiency_available);
    fprintf(fp, "best constant load: %.4g N over %.2f %% strain, work %.4g mJ, efficiency %.1f %% (%.1f %% if the "
                "field energy is recovered)\n",
            s->energy.best_load, 100 * s->energy.best_load_strain, s->energy.best_load_work * 1e3,
            100 * s->energy.efficiency_best_load, 100 * s->energy.efficiency_best_load_recovering);
    fprintf(fp, "fields: film %.4g V/um, liquid at the front <= %.4g V/um; margins film %.3g, liquid %.3g "
                "(strength/field; 0 = strength unknown)\n",
            s->breakdown.film_field * 1e-6, s->breakdown.liquid_field * 1e-6, s->breakdown.film_margin,
            s->breakdown.liquid_margin);
}

int hasel_report_curve_plot(const hasel_curve *c, const hasel_curve_summary *s, const char *path, hasel_error *err)
{
    hasel_plot *pl = NULL;
    int st = hasel_plot_open(&pl, path, err);
    if (st != HASEL_OK) return st;
    FILE *g = hasel_plot_stream(pl);
    fprintf(g, "$curve << EOD\n");
    for (size_t i = 0; i < c->n; ++i)
        fprintf(g, "%.10g %.10g %.10g %.10g\n", 100 * c->strain[i], c->force[i], c->force_kellaris[i],
                c->capacitance[i] * 1e12);
    fprintf(g, "EOD\n");
    fputs("set title ", g);
    hasel_plot_put_textf(g, "Quasi-static curve (%s capacitance)", s->model);
    fputs(" noenhanced\n", g);
    fprintf(g, "set xlabel 'strain (%%)'\nset ylabel 'force (N)'\nset y2label 'capacitance (pF)'\n");
    fprintf(g, "set ytics nomirror\nset y2tics\nset y2range [0:*]\nset grid\nset key center right\n");
    fputs("plot $curve using 1:2 with lines lw 2 title ", g);
    hasel_plot_put_textf(g, "force, energy-consistent (%s)", s->model);
    fputs(" noenhanced, \\\n"
          "     $curve using 1:3 with lines lw 1 dt 2 title 'force, Kellaris closed form', \\\n"
          "     $curve using 1:4 axes x1y2 with lines lw 2 title 'capacitance'\n", g);
    return hasel_plot_close(pl, err);
}
