/* Summary, audit, waveforms and figures of a netlist-driven run (see cosim_report.h). */
#include "cosim_report.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "../fibre/breakdown.h"
#include "../units.h"
#include "plot.h"
#include "run_report.h"
#include "../effects/effect.h"
#include "json.h"

static void nums(cJSON *o, const char *const *keys, const double *values, size_t n)
{
    for (size_t i = 0; i < n; ++i) hasel_json_number(o, keys[i], values[i]);
}

static double rel(double a, double b)
{
    const double big = fmax(fabs(a), fabs(b));
    return big > 0.0 ? fabs(a - b) / big : 0.0;
}

void hasel_cosim_books_get(const hasel_cosim_result *r, hasel_cosim_books *b)
{
    memset(b, 0, sizeof *b);
    const hasel_audit *a = r->audit;
    for (size_t k = 0; k < hasel_audit_count(a); ++k) {
        const hasel_audit_element *e = hasel_audit_get(a, k);
        const double net = e->absorbed - e->delivered;
        if (e->fibre >= 0) {
            if (e->kind == HASEL_AUDIT_FIBRE_CAPACITOR) {
                b->into_fibres += net;
                b->returned_by_fibres += e->delivered;
            } else {
                b->fibre_branches += net;
            }
            continue;
        }
        switch (e->kind) {
        case HASEL_AUDIT_CAPACITOR:
        case HASEL_AUDIT_INDUCTOR: b->driver_stored += net; break;
        case HASEL_AUDIT_SOURCE:
        case HASEL_AUDIT_CONTROLLED:
        case HASEL_AUDIT_CODE_MODEL: /* an XSPICE output port is a controlled source */
            if (net < 0.0) b->supply -= net;
            else b->driver_losses += net;
            break;
        default: b->driver_losses += net; break;
        }
    }
    for (size_t i = 0; i < r->nfibres; ++i) {
        const hasel_transient_result *f = r->fibre[i];
        if (f == NULL || f->n == 0) continue;
        const hasel_energy_books *fb = &f->books;
        b->field += fb->stored;
        b->work += fb->mechanical;
        b->kinetic += fb->kinetic;
        b->elastic += fb->elastic;
        for (size_t j = 0; j < fb->nlosses; ++j) b->fibre_losses += fb->loss[j];
        /* Relative to the energy that flowed in, not to the net: on a full cycle most of it returns. */
        double gross = 0.0;
        const size_t *own = NULL;
        const size_t nown = hasel_audit_fibre_elements(a, (long)i, &own);
        for (size_t j = 0; j < nown; ++j) {
            const hasel_audit_element *e = hasel_audit_get(a, own[j]);
            if (e->kind == HASEL_AUDIT_FIBRE_CAPACITOR) gross += e->absorbed;
        }
        const double e = gross > 0.0 ? fabs(r->charge_energy[i] - fb->supply) / gross : 0.0;
        if (e > b->fibre_closure_rel) b->fibre_closure_rel = e;
    }
    hasel_audit_totals tot;
    hasel_audit_totals_get(a, &tot);
    b->tellegen_rel = hasel_audit_tellegen(a);
    b->circuit_closure_rel = tot.closure_rel;
    const double fibre_side = b->field + b->work + b->kinetic + b->elastic + b->fibre_losses;
    const double went = b->driver_losses + b->driver_stored + b->fibre_branches +
                        (r->fibre != NULL && r->nfibres > 0 && r->fibre[0]->n > 0 ? fibre_side : b->into_fibres);
    b->closure_rel = rel(b->supply, went);
    b->flagged = !(b->closure_rel <= HASEL_BOOKS_FLAG_REL && b->circuit_closure_rel <= HASEL_BOOKS_FLAG_REL &&
                   b->fibre_closure_rel <= HASEL_BOOKS_FLAG_REL) ||
                 hasel_audit_unaudited(a)[0] != '\0';
}

/* The smallest margin over all fibres of one region, and where. */
typedef struct {
    double margin, t, alpha;
    size_t fibre;
} worst;

static worst worst_of(const hasel_cosim_result *r, int region)
{
    worst w = {0.0, 0.0, NAN, 0};
    for (size_t i = 0; i < r->nfibres; ++i) {
        const hasel_cosim_margins *m = &r->margins[i];
        const double x = region == 0 ? m->film : region == 1 ? m->liquid : m->air;
        if (hasel_margin_lower(&w.margin, x)) {
            w.fibre = i;
            w.t = region == 0 ? m->film_t : region == 1 ? m->liquid_t : m->air_t;
            w.alpha = region == 0 ? m->film_alpha : region == 1 ? m->liquid_alpha : NAN;
        }
    }
    return w;
}

static const char *const region_names[] = {"film (zipped region)", "liquid (zipping front)", "air (electrode edge)"};

static void breakdown_json(cJSON *root, const hasel_scene *s, const hasel_cosim_result *r)
{
    cJSON *bd = cJSON_AddObjectToObject(root, "breakdown");
    static const char *const keys[] = {"min_margin_film", "min_margin_liquid", "min_margin_air"};
    worst lowest = {0.0, 0.0, NAN, 0};
    int region = -1;
    for (int k = 0; k < 3; ++k) {
        const worst w = worst_of(r, k);
        hasel_json_number(bd, keys[k], hasel_margin_known(w.margin) ? w.margin : NAN);
        double least = lowest.margin;
        if (hasel_margin_lower(&least, w.margin)) {
            lowest = w;
            region = k;
        }
    }
    hasel_json_number(bd, "at_time_s", region >= 0 ? lowest.t : NAN);
    if (region >= 0) {
        cJSON_AddStringToObject(bd, "region", region_names[region]);
        cJSON_AddStringToObject(bd, "fibre", r->fibre_name[lowest.fibre]);
    }
    const double threshold = hasel_effect_value(s, "effects", "breakdown_threshold");
    hasel_json_number(bd, "threshold", threshold);
    cJSON_AddBoolToObject(bd, "flagged", region >= 0 && lowest.margin < fmax(1.0, threshold));
    hasel_json_number(bd, "peak_fibre_voltage_V", r->peak_fibre_voltage);
}

static void elements_json(cJSON *root, const hasel_cosim_result *r, double duration)
{
    cJSON *arr = cJSON_AddArrayToObject(root, "elements");
    for (size_t k = 0; k < hasel_audit_count(r->audit); ++k) {
        const hasel_audit_element *e = hasel_audit_get(r->audit, k);
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "name", e->name);
        cJSON_AddStringToObject(o, "kind", hasel_audit_kind_name(e->kind));
        if (e->fibre >= 0) cJSON_AddStringToObject(o, "fibre", r->fibre_name[e->fibre]);
        else cJSON_AddNullToObject(o, "fibre");
        hasel_json_number(o, "absorbed_J", e->absorbed);
        hasel_json_number(o, "delivered_J", e->delivered);
        hasel_json_number(o, "net_J", e->absorbed - e->delivered);
        hasel_json_number(o, "peak_current_A", e->peak_current);
        hasel_json_number(o, "rms_current_A", duration > 0.0 ? sqrt(e->i2 / duration) : 0.0);
        cJSON_AddItemToArray(arr, o);
    }
}

void hasel_report_cosim_json_fill(void *object, const hasel_scene *s, const hasel_model *m,
                                  const hasel_cosim_result *r)
{
    cJSON *root = object;
    hasel_cosim_books b;
    hasel_cosim_books_get(r, &b);
    hasel_audit_totals tot;
    hasel_audit_totals_get(r->audit, &tot);
    cJSON_AddStringToObject(root, "scene", s->name);
    cJSON_AddStringToObject(root, "analysis", "transient");
    cJSON_AddStringToObject(root, "drive", "netlist");
    hasel_report_model_json_fill(root, m, 0); /* the model's drive is not used: the netlist drives */
    cJSON *dr = cJSON_AddObjectToObject(root, "driver");
    cJSON_AddStringToObject(dr, "netlist", s->netlist);
    hasel_json_number(dr, "elements", (double)hasel_audit_count(r->audit));
    cJSON_AddStringToObject(dr, "unaudited", hasel_audit_unaudited(r->audit));
    static const char *const dkeys[] = {"supply_J",          "losses_J",
                                        "stored_J",          "into_fibres_J",
                                        "fibre_branches_J",  "returned_by_fibres_J",
                                        "efficiency_work_over_supply", "efficiency_fibres_over_supply"};
    const double dvals[] = {b.supply,         b.driver_losses,      b.driver_stored,
                            b.into_fibres,    b.fibre_branches,     b.returned_by_fibres,
                            b.supply > 0.0 ? b.work / b.supply : NAN, b.supply > 0.0 ? b.into_fibres / b.supply : NAN};
    nums(dr, dkeys, dvals, sizeof dvals / sizeof dvals[0]);
    static const char *const bkeys[] = {"field_J",     "work_J",           "kinetic_J",
                                        "elastic_J",   "fibre_losses_J",   "tellegen_rel",
                                        "circuit_closure_rel", "fibre_closure_rel", "closure_rel"};
    const double bvals[] = {b.field,        b.work,     b.kinetic,          b.elastic,          b.fibre_losses,
                            b.tellegen_rel, b.circuit_closure_rel, b.fibre_closure_rel, b.closure_rel};
    cJSON *bo = cJSON_AddObjectToObject(root, "books");
    nums(bo, bkeys, bvals, sizeof bvals / sizeof bvals[0]);
    cJSON_AddBoolToObject(bo, "flagged", b.flagged);
    elements_json(root, r, tot.duration);
    cJSON *ch = cJSON_AddObjectToObject(root, "charge");
    hasel_json_number(ch, "delivered_C", r->charge_delivered);
    hasel_json_number(ch, "recovered_C", r->charge_recovered);
    cJSON *cu = cJSON_AddObjectToObject(root, "current");
    hasel_json_number(cu, "peak_fibres_A", r->peak_fibre_current);
    hasel_json_number(cu, "rms_fibres_A", r->rms_fibre_current);
    hasel_json_number(cu, "peak_source_A", r->peak_source_current);
    hasel_json_number(cu, "rms_main_source_A", r->rms_source_current);
    breakdown_json(root, s, r);
    cJSON *cp = cJSON_AddObjectToObject(root, "coupling");
    hasel_json_number(cp, "error_rad", r->coupling_error);
    hasel_json_number(cp, "tol_rad", s->coupling_tol);
    cJSON *ng = cJSON_AddObjectToObject(root, "ngspice");
    hasel_json_number(ng, "accepted", (double)r->npoints);
    hasel_json_number(ng, "rejected", (double)r->rejected);
    hasel_json_number(ng, "source_calls", (double)r->source_calls);
    hasel_json_number(ng, "wall_s", r->wall_s);
    /* The netlist's .meas results, SI; null where ngspice could not measure. */
    cJSON *me = cJSON_AddObjectToObject(root, "measurements");
    for (size_t k = 0; k < r->nmeasurements; ++k)
        hasel_json_number(me, r->measurements[k].name, r->measurements[k].ok ? r->measurements[k].value : NAN);
    cJSON *fa = cJSON_AddArrayToObject(root, "fibres");
    for (size_t i = 0; i < r->nfibres; ++i) {
        cJSON *fo = cJSON_CreateObject();
        const hasel_cosim_margins *mg = &r->margins[i];
        const double margins[3] = {mg->film, mg->liquid, mg->air};
        hasel_report_fibre_json_fill(fo, s, m, r->fibre[i], r->fibre_name[i], margins);
        double cap, branches;
        hasel_cosim_fibre_energy(r, i, &cap, &branches);
        hasel_json_number(fo, "circuit_energy_J", cap);
        hasel_json_number(fo, "circuit_charge_energy_J", r->charge_energy[i]);
        cJSON_AddItemToArray(fa, fo);
    }
}

/* Rounding noise far below the scale prints as 0, not as -7e-14 (or -0.000). */
static double tidy(double x, double scale) { return fabs(x) < 1e-9 * scale ? 0.0 : x; }

void hasel_report_cosim_text(FILE *fp, const hasel_scene *s, const hasel_cosim_result *r)
{
    hasel_cosim_books b;
    hasel_cosim_books_get(r, &b);
    hasel_audit_totals tot;
    hasel_audit_totals_get(r->audit, &tot);
    fprintf(fp, "scene %s: netlist %s, %zu fibre(s), %zu accepted circuit points (%lu rejected), %.3f s\n", s->name,
            s->netlist, r->nfibres, r->npoints, r->rejected, r->wall_s);
    fprintf(fp, "audit (mJ)            absorbed   delivered   peak current (uA)\n");
    const size_t n = hasel_audit_count(r->audit);
    size_t shown = 0;
    for (size_t k = 0; k < n; ++k) {
        const hasel_audit_element *e = hasel_audit_get(r->audit, k);
        if (e->fibre >= 0 && (e->kind == HASEL_AUDIT_FIBRE_CAPACITOR || r->nfibres > 4)) continue;
        if (shown++ >= 40) continue;
        fprintf(fp, "  %-18s %10.5g  %10.5g   %10.4g   %s\n", e->name, 1e3 * e->absorbed, 1e3 * e->delivered,
                1e6 * e->peak_current, hasel_audit_kind_name(e->kind));
    }
    if (shown > 40) fprintf(fp, "  ... %zu more (summary.json)\n", shown - 40);
    fprintf(fp, "  %-18s %10.5g  %10.5g   (variable capacitors of %zu fibre(s))\n", "fibres", 1e3 * (b.into_fibres + b.returned_by_fibres),
            1e3 * b.returned_by_fibres, r->nfibres);
    fprintf(fp, "books (mJ): supply %.5g = driver losses %.5g + driver stores %.5g + fibre branches %.4g + fibres %.5g\n",
            1e3 * b.supply, 1e3 * b.driver_losses, 1e3 * b.driver_stored, 1e3 * b.fibre_branches, 1e3 * b.into_fibres);
    const double sc = fmax(b.supply, 1e-30);
    fprintf(fp, "  fibres (mJ): field %.5g, work on the load %.5g, kinetic %.4g, films %.4g, losses %.5g\n",
            1e3 * tidy(b.field, sc), 1e3 * tidy(b.work, sc), 1e3 * tidy(b.kinetic, sc), 1e3 * tidy(b.elastic, sc),
            1e3 * b.fibre_losses);
    fprintf(fp, "  closure %.1e (circuit %.1e by Tellegen, %.1e worst instant; circuit vs mechanics %.1e)\n",
            b.closure_rel, b.circuit_closure_rel, b.tellegen_rel, b.fibre_closure_rel);
    if (hasel_audit_unaudited(r->audit)[0] != '\0')
        fprintf(fp, "  not in the audit: %s\n", hasel_audit_unaudited(r->audit));
    if (b.flagged)
        fprintf(fp, "  << BOOKS FLAGGED: %s (bar %.0e; docs/cosimulation.md, \"The audit\")\n",
                hasel_audit_unaudited(r->audit)[0] != '\0' ? "elements left out of the audit"
                                                           : "a closure worse than the bar",
                HASEL_BOOKS_FLAG_REL);
    fprintf(fp, "charge: delivered %.4g uC, recovered %.4g uC; fibre current peak %.4g uA, rms %.4g uA\n",
            1e6 * r->charge_delivered, 1e6 * r->charge_recovered, 1e6 * r->peak_fibre_current,
            1e6 * r->rms_fibre_current);
    for (int k = 0; k < 3; ++k) {
        const worst w = worst_of(r, k);
        if (!hasel_margin_known(w.margin)) continue;
        const int flag = w.margin < fmax(1.0, hasel_effect_value(s, "effects", "breakdown_threshold"));
        fprintf(fp, "breakdown margin, %-22s %.3g at t = %.4g ms, fibre %s%s\n", region_names[k], w.margin, 1e3 * w.t,
                r->fibre_name[w.fibre], flag ? "  << BELOW THRESHOLD" : "");
    }
    for (size_t i = 0; i < r->nfibres && i < 8; ++i)
        if (r->fibre[i]->n > 0)
            fprintf(fp, "fibre %s: max strain %.3f %%, final %.3f %%\n", r->fibre_name[i], 100 * r->fibre[i]->max_strain,
                    100 * tidy(r->fibre[i]->final_strain, 1e-3));
    fprintf(fp, "coupling: largest predicted-angle error %.3g rad (tolerance %.3g rad per step)\n", r->coupling_error,
            s->coupling_tol);
    for (size_t k = 0; k < r->nmeasurements; ++k) {
        char v[32] = "failed (null in summary.json)";
        if (r->measurements[k].ok) hasel_units_format(r->measurements[k].value, v, sizeof v);
        fprintf(fp, "%s .meas %-12s %s\n", k == 0 ? "netlist:" : "        ", r->measurements[k].name, v);
    }
}

int hasel_report_cosim_csv(FILE *fp, const hasel_cosim_result *r, double interval, hasel_error *err)
{
    const hasel_cosim_series *sr = &r->series;
    fprintf(fp, "time_s,supply_power_W");
    for (size_t i = 0; i < sr->nfibres; ++i) fprintf(fp, ",v_%s_V,i_%s_A", r->fibre_name[i], r->fibre_name[i]);
    fputc('\n', fp);
    double next = -HUGE_VAL;
    for (size_t k = 0; k < sr->n; ++k) {
        /* Solved points at least interval apart (the first and the last always), not interpolated ones. */
        if (interval > 0.0 && sr->t[k] < next && k + 1 < sr->n) continue;
        next = sr->t[k] + interval;
        fprintf(fp, "%.12g,%.10g", sr->t[k], sr->supply[k]);
        for (size_t i = 0; i < sr->nfibres; ++i)
            fprintf(fp, ",%.10g,%.10g", sr->v[k * sr->nfibres + i], sr->i[k * sr->nfibres + i]);
        fputc('\n', fp);
    }
    if (ferror(fp)) return hasel_error_set(err, HASEL_EIO, "writing the circuit waveforms failed");
    return HASEL_OK;
}

int hasel_report_cosim_plot(const hasel_cosim_result *r, const char *title, const char *path, hasel_error *err)
{
    hasel_plot *pl = NULL;
    int st = hasel_plot_open(&pl, path, err);
    if (st != HASEL_OK) return st;
    FILE *g = hasel_plot_stream(pl);
    const hasel_cosim_series *sr = &r->series;
    const size_t shown = sr->nfibres < HASEL_REPORT_COSIM_PLOTTED ? sr->nfibres : HASEL_REPORT_COSIM_PLOTTED;
    /* At most ~4000 buckets: gnuplot is slow on 100k-point inline data. Each bucket keeps its
     * first point and the extremes of the first fibre's voltage and of the total current, so a
     * converter's ripple envelope survives the thinning. */
    const size_t stride = sr->n / 4000 + 1;
    /* Each axis in the SI prefix its data calls for (no "250000 uA", no "0.00002 kV"). */
    double tmax = 0.0, vpeak = 0.0, imax_all = 0.0, pmax = 0.0;
    for (size_t k = 0; k < sr->n; ++k) {
        double itot = 0.0;
        for (size_t i = 0; i < sr->nfibres; ++i) itot += sr->i[k * sr->nfibres + i];
        for (size_t i = 0; i < shown; ++i) vpeak = fmax(vpeak, fabs(sr->v[k * sr->nfibres + i]));
        tmax = fmax(tmax, fabs(sr->t[k]));
        imax_all = fmax(imax_all, fabs(itot));
        pmax = fmax(pmax, fabs(sr->supply[k]));
    }
    double ts, vs, is, ps;
    const char *tp = hasel_units_prefix(tmax, &ts), *vp = hasel_units_prefix(vpeak, &vs),
               *ip = hasel_units_prefix(imax_all, &is), *pp = hasel_units_prefix(pmax, &ps);
    fprintf(g, "$c << EOD\n");
    for (size_t b0 = 0; b0 < sr->n; b0 += stride) {
        const size_t b1 = b0 + stride < sr->n ? b0 + stride : sr->n;
        size_t keep[5] = {b0, b0, b0, b0, b1 - 1};
        double vmin = HUGE_VAL, vmax = -HUGE_VAL, imin = HUGE_VAL, imax = -HUGE_VAL;
        for (size_t k = b0; k < b1; ++k) {
            double itot = 0.0;
            for (size_t i = 0; i < sr->nfibres; ++i) itot += sr->i[k * sr->nfibres + i];
            const double v = sr->v[k * sr->nfibres];
            if (v < vmin) vmin = v, keep[0] = k;
            if (v > vmax) vmax = v, keep[1] = k;
            if (itot < imin) imin = itot, keep[2] = k;
            if (itot > imax) imax = itot, keep[3] = k;
        }
        for (size_t k = b0; k < b1; ++k) {
            int wanted = k == b0;
            for (int j = 0; j < 5; ++j) wanted |= keep[j] == k;
            if (!wanted) continue;
            double itot = 0.0;
            for (size_t i = 0; i < sr->nfibres; ++i) itot += sr->i[k * sr->nfibres + i];
            fprintf(g, "%.9g %.9g %.9g", ts * sr->t[k], is * itot, ps * sr->supply[k]);
            for (size_t i = 0; i < shown; ++i) fprintf(g, " %.9g", vs * sr->v[k * sr->nfibres + i]);
            fputc('\n', g);
        }
    }
    fprintf(g, "EOD\n");
    for (size_t i = 0; i < shown; ++i) {
        const hasel_transient_result *f = r->fibre[i];
        const size_t fs = f != NULL ? f->n / 4000 + 1 : 1;
        fprintf(g, "$m%zu << EOD\n", i);
        for (size_t k = 0; f != NULL && k < f->n; k += fs)
            fprintf(g, "%.9g %.9g %.9g\n", ts * f->samples[k].time, 100 * f->samples[k].strain, vs * f->samples[k].voltage);
        fprintf(g, "EOD\n");
    }
    /* A fibre with charge retention: its active layer's voltage (what its mechanics see) beside the
     * terminal voltage, when the two part by more than 1 % of the peak (docs/dynamics.md). */
    int active[4] = {0, 0, 0, 0};
    for (size_t i = 0; i < shown; ++i) {
        const hasel_transient_result *f = r->fibre[i];
        for (size_t k = 0, j = 0; f != NULL && k < f->n && !active[i]; ++k) {
            while (j + 1 < sr->n && sr->t[j + 1] <= f->samples[k].time) ++j;
            active[i] = sr->n > 0 && sr->t[j] == f->samples[k].time &&
                        fabs(f->samples[k].voltage - sr->v[j * sr->nfibres + i]) > 1e-2 * vpeak;
        }
    }
    fputs("set multiplot layout 3,1 title ", g);
    hasel_plot_put_text(g, title);
    fputs(" noenhanced\nset grid\nset key outside right noenhanced\n", g);
    fprintf(g, "set ylabel 'fibre voltage (%sV)'\nplot ", vp);
    for (size_t i = 0; i < shown; ++i) {
        fprintf(g, "%s$c u 1:%zu w l lw 2 t ", i ? ", " : "", 4 + i);
        hasel_plot_put_text(g, r->fibre_name[i]);
    }
    for (size_t i = 0; i < shown; ++i) {
        if (!active[i]) continue;
        fprintf(g, ", $m%zu u 1:3 w l lw 1 dt 2 t ", i);
        hasel_plot_put_textf(g, "%s active layer", r->fibre_name[i]);
    }
    fprintf(g, "\nset ylabel 'current (%sA)'\nset y2label 'source power (%sW)'\nset ytics nomirror\nset y2tics\n"
               "plot $c u 1:2 w l lw 2 t 'into the fibres', $c u 1:3 axes x1y2 w l t 'sources'\n",
            ip, pp);
    fprintf(g, "unset y2tics\nunset y2label\nset ytics mirror\nset xlabel 'time (%ss)'\nset ylabel 'strain (%%)'\nplot ", tp);
    for (size_t i = 0; i < shown; ++i) {
        fprintf(g, "%s$m%zu u 1:2 w l lw 2 t ", i ? ", " : "", i);
        hasel_plot_put_text(g, r->fibre_name[i]);
    }
    fprintf(g, "\nunset multiplot\n");
    return hasel_plot_close(pl, err);
}

int hasel_report_cosim_energy_plot(const hasel_cosim_result *r, const char *title, const char *path,
                                   hasel_error *err)
{
    hasel_cosim_books b;
    hasel_cosim_books_get(r, &b);
    hasel_plot *pl = NULL;
    int st = hasel_plot_open(&pl, path, err);
    if (st != HASEL_OK) return st;
    FILE *g = hasel_plot_stream(pl);
    /* Two stacked bars in mJ: the sources (one segment per delivering element) and where it went. */
    const hasel_audit *a = r->audit;
    double es;
    const char *ep = hasel_units_prefix(b.supply, &es);
    fprintf(g, "$d << EOD\nbar");
    size_t nsrc = 0;
    for (size_t k = 0; k < hasel_audit_count(a); ++k) {
        const hasel_audit_element *e = hasel_audit_get(a, k);
        if (e->fibre < 0 && (e->kind == HASEL_AUDIT_SOURCE || e->kind == HASEL_AUDIT_CONTROLLED || e->kind == HASEL_AUDIT_CODE_MODEL) &&
            e->delivered - e->absorbed > 1e-6 * b.supply) {
            fputc(' ', g);
            hasel_plot_put_column(g, e->name);
            ++nsrc;
        }
    }
    static const char *const sinks[] = {"driver losses", "driver stores", "fibre leakage+drift", "field (end)",
                                        "work on the load", "kinetic (end)", "films", "fibre losses"};
    const double sv[] = {b.driver_losses, b.driver_stored, b.fibre_branches, b.field,
                         b.work,          b.kinetic,       b.elastic,        b.fibre_losses};
    for (size_t j = 0; j < 8; ++j) fprintf(g, " \"%s\"", sinks[j]);
    fprintf(g, "\n\"from the sources\"");
    for (size_t k = 0; k < hasel_audit_count(a); ++k) {
        const hasel_audit_element *e = hasel_audit_get(a, k);
        if (e->fibre < 0 && (e->kind == HASEL_AUDIT_SOURCE || e->kind == HASEL_AUDIT_CONTROLLED || e->kind == HASEL_AUDIT_CODE_MODEL) &&
            e->delivered - e->absorbed > 1e-6 * b.supply)
            fprintf(g, " %.9g", es * (e->delivered - e->absorbed));
    }
    for (size_t j = 0; j < 8; ++j) fprintf(g, " 0");
    fprintf(g, "\n\"where it went\"");
    for (size_t k = 0; k < nsrc; ++k) fprintf(g, " 0");
    for (size_t j = 0; j < 8; ++j) fprintf(g, " %.9g", es * fmax(sv[j], 0.0));
    fputs("\nEOD\nset title ", g);
    hasel_plot_put_textf(g, "%s: where the energy went (closure %.1e)", title, b.closure_rel);
    fputs(" noenhanced\n", g);
    fprintf(g, "set style data histograms\nset style histogram rowstacked\nset style fill solid 0.8 border -1\n"
               "set boxwidth 0.5\nset grid ytics\nset ylabel 'energy (%sJ)'\nset key outside right noenhanced\n"
               "colors = '#7a1fa2 #1f77b4 #ff7f0e #2ca02c #d62728 #9467bd #8c564b #e377c2 #17becf #bcbd22 "
               "#393b79 #637939 #8c6d31 #843c39 #7b4173 #3182bd #e6550d #31a354'\n"
               "plot for [c=2:%zu] $d using c:xtic(1) title columnheader(c) lc rgb word(colors, (c - 2) %% 18 + 1)\n",
            ep, nsrc + 9);
    return hasel_plot_close(pl, err);
}
