/* The table of analyses (see analysis.h): for each, how it runs, which files it writes and how it
 * reads for a person. Only what the scene's analysis needs runs: a curve never starts an
 * integrator. Every result file goes through the output folder (report/outdir.h), atomically. */
#include "analysis.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "optimize_circuit.h"
#include "../optimize/distribute.h"
#include "../report/cosim_report.h"
#include "../report/curve_report.h"
#include "../report/freqresp_report.h"
#include "../report/muscle_report.h"
#include "../report/optimize_report.h"
#include "../report/outfile.h"
#include "../report/run_report.h"
#include "../report/severity_report.h"
#include "../report/sweep_report.h"
#include "../solve/cosim_scene.h"
#include "bundle.h"
#include "curve.h"
#include "freqresp.h"
#include "muscle_circuit.h"
#include "optimize.h"
#include "severity.h"

static const char *plot_ext(const hasel_scene *s) { return s->plots == HASEL_PLOTS_SVG ? "svg" : "png"; }

/* dir/name[.ext] into out, and name listed as this run's (report/outdir.h). */
static int join(char *out, size_t size, hasel_outdir *dir, const char *name, const char *ext, hasel_error *err)
{
    char file[HASEL_OUTDIR_NAME_MAX];
    int n = ext ? snprintf(file, sizeof file, "%s.%s", name, ext) : snprintf(file, sizeof file, "%s", name);
    if (n < 0 || (size_t)n >= sizeof file) return hasel_error_set(err, HASEL_EINVAL, "output file name '%s' is too long", name);
    return hasel_outdir_file(dir, file, out, size, err);
}

/* A CSV writer bound to what it writes; write_csv puts its output into dir/name atomically. */
typedef struct {
    int (*write)(FILE *fp, const void *a, const void *b, hasel_error *err);
    const void *a, *b;
} csv_job;

static int write_csv(hasel_outdir *dir, const char *name, const csv_job *job, hasel_error *err)
{
    char path[HASEL_PATH_MAX];
    int s = join(path, sizeof path, dir, name, NULL, err);
    hasel_outfile o;
    if (s == HASEL_OK) s = hasel_outfile_open(&o, path, err);
    if (s != HASEL_OK) return s;
    s = job->write(o.fp, job->a, job->b, err);
    if (s == HASEL_OK) return hasel_outfile_commit(&o, err);
    hasel_outfile_abort(&o);
    return s;
}

/* What every summary has (docs/summary.schema.json): the scene, the analysis, the drive and
 * fibres[], the fibres the run simulated one by one (empty where the summary is over many runs or
 * the per-fibre figures are in a CSV file). */
static void envelope(cJSON *root, const hasel_scene *sc)
{
    if (!cJSON_HasObjectItem(root, "scene")) cJSON_AddStringToObject(root, "scene", sc->name);
    if (!cJSON_HasObjectItem(root, "analysis")) cJSON_AddStringToObject(root, "analysis", hasel_analysis_of(sc)->name);
    if (!cJSON_HasObjectItem(root, "drive"))
        cJSON_AddStringToObject(root, "drive", sc->drive_kind == HASEL_DRIVE_NETLIST ? "netlist" : "ideal");
    if (!cJSON_HasObjectItem(root, "fibres")) cJSON_AddArrayToObject(root, "fibres");
}

/* root (with its envelope) as dir/name; its text into *text (malloc'ed) for the caller to print.
 * Deletes root. */
static int write_json_as(hasel_outdir *dir, const char *name, cJSON *root, const hasel_scene *sc, char **text,
                         hasel_error *err)
{
    char path[HASEL_PATH_MAX];
    int s = root != NULL ? join(path, sizeof path, dir, name, NULL, err)
                         : hasel_error_set(err, HASEL_ENOMEM, "cannot build %s", name);
    if (root != NULL) envelope(root, sc);
    *text = root != NULL ? cJSON_Print(root) : NULL;
    cJSON_Delete(root);
    if (s == HASEL_OK && *text == NULL) s = hasel_error_set(err, HASEL_ENOMEM, "cannot build %s", name);
    if (s == HASEL_OK) s = hasel_outfile_write_text(path, *text, err);
    if (s != HASEL_OK) {
        free(*text);
        *text = NULL;
    }
    return s;
}

static int write_json(hasel_outdir *dir, cJSON *root, const hasel_scene *sc, char **text, hasel_error *err)
{
    return write_json_as(dir, "summary.json", root, sc, text, err);
}

/* ---- curve: the quasi-static force, strain and capacitance of one pouch ---- */

typedef struct {
    hasel_curve *c;
    hasel_curve_summary sum;
    hasel_pouch p;
    hasel_curve_pocket *pocket; /* [fibre] pocket = on, else NULL */
} curve_result;

static void curve_free(void *result)
{
    curve_result *r = result;
    if (r != NULL) {
        hasel_curve_free(r->c);
        hasel_curve_pocket_free(r->pocket);
    }
    free(r);
}

static int curve_pouch(const hasel_scene *sc, hasel_pouch *p, hasel_error *err)
{
    const hasel_fibre f = hasel_scene_fibre(sc);
    return hasel_pouch_init(p, &f, err);
}

static int curve_run(const hasel_scene *sc, const hasel_run_env *env, void **result, hasel_error *err)
{
    (void)env;
    curve_result *r = calloc(1, sizeof *r);
    *result = r;
    if (r == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    int s = curve_pouch(sc, &r->p, err);
    if (s != HASEL_OK) return s;
    r->c = hasel_curve_alloc(201);
    if (r->c == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    s = hasel_curve_compute(r->c, &r->sum, &r->p, sc->capacitance, sc->precision, err);
    if (s != HASEL_OK || !sc->pocket) return s;
    r->pocket = hasel_curve_pocket_alloc(201);
    if (r->pocket == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    const hasel_pocket_film film = {sc->design.film.youngs_modulus, sc->design.film.poisson_ratio, NULL};
    return hasel_curve_pocket_compute(r->pocket, &r->p, &film, sc->design.liquid.viscosity, sc->capacitance,
                                      sc->precision, err);
}

static int curve_csv(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    (void)b;
    return hasel_report_curve_csv(fp, a, err);
}

static int curve_write(const void *result, const hasel_scene *sc, hasel_outdir *dir, char **summary, hasel_error *err)
{
    const curve_result *r = result;
    char path[HASEL_PATH_MAX];
    int s = HASEL_OK;
    if (sc->plots != HASEL_PLOTS_NONE && (s = join(path, sizeof path, dir, "curve", plot_ext(sc), err)) == HASEL_OK)
        s = hasel_report_curve_plot(r->c, &r->sum, path, err);
    const csv_job job = {curve_csv, r->c, NULL};
    if (s == HASEL_OK) s = write_csv(dir, "curve.csv", &job, err);
    char *text = NULL;
    if (s == HASEL_OK) s = hasel_report_curve_json(r->c, &r->sum, &r->p, &text, err);
    if (s == HASEL_OK) {
        cJSON *root = cJSON_Parse(text);
        if (root != NULL) cJSON_AddStringToObject(root, "scene", sc->name);
        if (root != NULL && r->pocket != NULL) s = hasel_report_pocket_json(root, r->pocket, &r->sum, err);
        if (s == HASEL_OK) s = write_json(dir, root, sc, summary, err);
        else cJSON_Delete(root);
    }
    free(text);
    return s;
}

static void curve_text(FILE *fp, const void *result, const hasel_scene *sc, const char *dir)
{
    (void)sc;
    (void)dir;
    const curve_result *r = result;
    hasel_report_curve_text(fp, &r->sum, &r->p);
    if (r->pocket != NULL) hasel_report_pocket_text(fp, r->pocket, &r->sum);
}

/* ---- transient: one activation cycle, from an ideal source or through a driver netlist ---- */

typedef struct {
    hasel_model m;
    hasel_transient_result *ideal; /* [drive] kind = ideal */
    hasel_cosim_result *co;        /* kind = netlist */
} transient_result;

static void transient_free(void *result)
{
    transient_result *r = result;
    if (r != NULL) {
        hasel_transient_free(r->ideal);
        hasel_cosim_free(r->co);
    }
    free(r);
}

static int transient_run(const hasel_scene *sc, const hasel_run_env *env, void **result, hasel_error *err)
{
    transient_result *r = calloc(1, sizeof *r);
    *result = r;
    if (r == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    int s = HASEL_OK;
    if (sc->drive_kind == HASEL_DRIVE_NETLIST) {
        /* The circuit in ngspice, each fibre's mechanics in lock-step (solve/cosim.c); ngspice
         * writes circuit.raw into the output folder while it runs. */
        char raw[HASEL_PATH_MAX];
        const int with_raw = sc->raw && env->dir != NULL;
        if (with_raw) s = join(raw, sizeof raw, env->dir, "circuit.raw", NULL, err);
        const hasel_cosim_scene_extra x = {NULL, 0, with_raw ? raw : NULL, NULL, NULL, NULL, 0};
        r->co = hasel_cosim_alloc();
        if (s == HASEL_OK && r->co == NULL) s = hasel_error_set(err, HASEL_ENOMEM, "out of memory");
        if (s == HASEL_OK) s = hasel_cosim_scene_run(sc, &x, &r->m, r->co, err);
        return s;
    }
    if ((s = hasel_model_assemble(&r->m, sc, err)) != HASEL_OK) return s;
    r->ideal = hasel_transient_alloc();
    if (r->ideal == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    const hasel_transient_options o = {sc->rtol, sc->atol, sc->max_step, sc->t_end, 2001, sc->wall_limit};
    return hasel_transient_run(&r->m, &o, r->ideal, err);
}

static int timeseries_csv(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    (void)b;
    return hasel_report_timeseries_csv(fp, a, err);
}

static int circuit_csv(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    return hasel_report_cosim_csv(fp, a, *(const double *)b, err);
}

/* A fibre's samples at least interval apart (the first and the last always), for its CSV: the
 * rows are solved points, not interpolated ones. thin->samples is malloc'ed (NULL: r itself). */
static int thin_samples(const hasel_transient_result *r, double interval, hasel_transient_result *thin, hasel_error *err)
{
    *thin = *r;
    thin->samples = NULL;
    if (!(interval > 0.0) || r->n < 3) return HASEL_OK;
    thin->samples = malloc(r->n * sizeof *thin->samples);
    if (thin->samples == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    size_t n = 0;
    double next = -HUGE_VAL;
    for (size_t k = 0; k < r->n; ++k)
        if (r->samples[k].time >= next || k + 1 == r->n) {
            thin->samples[n++] = r->samples[k];
            next = r->samples[k].time + interval;
        }
    thin->n = n;
    return HASEL_OK;
}

/* A co-simulation's files: circuit.csv, per fibre fibre-<instance>.csv (per_fibre), the figures. */
static int cosim_outputs(const hasel_scene *sc, hasel_outdir *dir, const hasel_cosim_result *r, int per_fibre,
                         hasel_error *err)
{
    char path[HASEL_PATH_MAX];
    const csv_job circuit = {circuit_csv, r, &sc->csv_interval};
    int s = write_csv(dir, "circuit.csv", &circuit, err);
    for (size_t i = 0; s == HASEL_OK && per_fibre && i < r->nfibres; ++i) {
        char name[HASEL_OUTDIR_NAME_MAX];
        const int n = snprintf(name, sizeof name, "fibre-%s.csv", r->fibre_name[i]);
        if (n < 0 || (size_t)n >= sizeof name)
            return hasel_error_set(err, HASEL_EINVAL, "fibre instance '%s': name too long for a file name", r->fibre_name[i]);
        hasel_transient_result thin;
        s = thin_samples(r->fibre[i], sc->csv_interval, &thin, err);
        const csv_job job = {timeseries_csv, thin.samples != NULL ? &thin : r->fibre[i], NULL};
        if (s == HASEL_OK) s = write_csv(dir, name, &job, err);
        free(thin.samples);
    }
    if (s == HASEL_OK && sc->plots != HASEL_PLOTS_NONE) {
        char title[160];
        snprintf(title, sizeof title, "%s (netlist drive)", sc->name);
        if ((s = join(path, sizeof path, dir, "waveforms", plot_ext(sc), err)) == HASEL_OK)
            s = hasel_report_cosim_plot(r, title, path, err);
        if (s == HASEL_OK && (s = join(path, sizeof path, dir, "energy", plot_ext(sc), err)) == HASEL_OK)
            s = hasel_report_cosim_energy_plot(r, sc->name, path, err);
    }
    return s;
}

static int transient_write(const void *result, const hasel_scene *sc, hasel_outdir *dir, char **summary, hasel_error *err)
{
    const transient_result *r = result;
    int s = HASEL_OK;
    if (r->co != NULL) {
        s = cosim_outputs(sc, dir, r->co, 1, err);
        if (s != HASEL_OK) return s;
        cJSON *root = cJSON_CreateObject();
        if (root != NULL) hasel_report_cosim_json_fill(root, sc, &r->m, r->co);
        return write_json(dir, root, sc, summary, err);
    }
    char path[HASEL_PATH_MAX];
    if (sc->plots != HASEL_PLOTS_NONE) {
        if ((s = join(path, sizeof path, dir, "waveforms", plot_ext(sc), err)) == HASEL_OK)
            s = hasel_report_run_plot(r->ideal, sc->name, path, err);
        if (s == HASEL_OK && (s = join(path, sizeof path, dir, "energy", plot_ext(sc), err)) == HASEL_OK)
            s = hasel_report_energy_plot(r->ideal, sc->name, path, err);
    }
    const csv_job job = {timeseries_csv, r->ideal, NULL};
    if (s == HASEL_OK) s = write_csv(dir, "timeseries.csv", &job, err);
    if (s != HASEL_OK) return s;
    cJSON *root = cJSON_CreateObject();
    if (root != NULL) hasel_report_run_json_fill(root, sc, &r->m, r->ideal);
    return write_json(dir, root, sc, summary, err);
}

static void transient_text(FILE *fp, const void *result, const hasel_scene *sc, const char *dir)
{
    (void)dir;
    const transient_result *r = result;
    if (r->co != NULL) hasel_report_cosim_text(fp, sc, r->co);
    else hasel_report_run_text(fp, sc, r->ideal);
}

/* Every .meas that gave no value: one warning line each (summary.json has null). */
static void cosim_warn(FILE *fp, const hasel_cosim_result *r, const hasel_scene *sc)
{
    for (size_t k = 0; r != NULL && k < r->nmeasurements; ++k)
        if (!r->measurements[k].ok)
            fprintf(fp, "haselsim: warning: %s: .meas %s gave no value (ngspice could not measure it in this run, "
                        "or it measures another analysis than tran); null in summary.json\n",
                    sc->netlist, r->measurements[k].name);
}

static void transient_warn(FILE *fp, const void *result, const hasel_scene *sc)
{
    cosim_warn(fp, ((const transient_result *)result)->co, sc);
}

/* ---- sweep: one transient (or co-simulation) per value ---- */

static void plain_free(void *result) { free(result); }

static int sweep_run(const hasel_scene *sc, const hasel_run_env *env, void **result, hasel_error *err)
{
    hasel_sweep_result *r = malloc(sizeof *r);
    *result = r;
    if (r == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    r->n = 0;
    if (sc->sweep_parameter == HASEL_SWEEP_NETLIST) return hasel_sweep_netlist_run(sc, r, env->progress, NULL, err);
    return hasel_sweep_run(sc, r, env->progress, NULL, err);
}

static int sweep_csv(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    return hasel_report_sweep_csv(fp, a, b, err);
}

static int sweep_write(const void *result, const hasel_scene *sc, hasel_outdir *dir, char **summary, hasel_error *err)
{
    const hasel_sweep_result *r = result;
    char path[HASEL_PATH_MAX];
    int s = HASEL_OK;
    if (sc->plots != HASEL_PLOTS_NONE && (s = join(path, sizeof path, dir, "sweep", plot_ext(sc), err)) == HASEL_OK) {
        hasel_muscle mu = hasel_muscle_default();
        s = hasel_report_sweep_plot(sc, r, &mu, path, err);
    }
    const csv_job job = {sweep_csv, sc, r};
    if (s == HASEL_OK) s = write_csv(dir, "sweep.csv", &job, err);
    if (s != HASEL_OK) return s;
    cJSON *root = cJSON_CreateObject();
    if (root != NULL) {
        cJSON_AddStringToObject(root, "scene", sc->name);
        cJSON_AddStringToObject(root, "analysis", "sweep");
        hasel_report_sweep_json_fill(root, sc, r);
    }
    return write_json(dir, root, sc, summary, err);
}

static void sweep_text(FILE *fp, const void *result, const hasel_scene *sc, const char *dir)
{
    hasel_report_sweep_text(fp, sc, result, dir);
}

/* ---- frequency_response: a sine drive over the scene's frequencies, against the linearised model ---- */

static int freqresp_run(const hasel_scene *sc, const hasel_run_env *env, void **result, hasel_error *err)
{
    hasel_freqresp_result *r = malloc(sizeof *r);
    *result = r;
    if (r == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    return hasel_freqresp_run(sc, r, env->progress, (void *)"frequency", err);
}

static int freqresp_csv(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    return hasel_report_freqresp_csv(fp, a, b, err);
}

static int freqresp_write(const void *result, const hasel_scene *sc, hasel_outdir *dir, char **summary, hasel_error *err)
{
    const hasel_freqresp_result *r = result;
    char path[HASEL_PATH_MAX];
    int s = HASEL_OK;
    if (sc->plots != HASEL_PLOTS_NONE && (s = join(path, sizeof path, dir, "bode", plot_ext(sc), err)) == HASEL_OK)
        s = hasel_report_freqresp_plot(sc, r, path, err);
    const csv_job job = {freqresp_csv, sc, r};
    if (s == HASEL_OK) s = write_csv(dir, "frequency_response.csv", &job, err);
    if (s != HASEL_OK) return s;
    cJSON *root = cJSON_CreateObject();
    if (root != NULL) hasel_report_freqresp_json_fill(root, sc, r);
    return write_json(dir, root, sc, summary, err);
}

static void freqresp_text(FILE *fp, const void *result, const hasel_scene *sc, const char *dir)
{
    hasel_report_freqresp_text(fp, sc, result, dir);
}

/* ---- severity: the failure modes of the design; any verdict is a successful run ---- */

static int severity_run(const hasel_scene *sc, const hasel_run_env *env, void **result, hasel_error *err)
{
    (void)env;
    hasel_severity_result *r = malloc(sizeof *r);
    *result = r;
    if (r == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    return hasel_severity_run(sc, r, err);
}

static int severity_md(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    return hasel_report_severity_md(fp, a, b, err);
}

static int severity_write(const void *result, const hasel_scene *sc, hasel_outdir *dir, char **summary, hasel_error *err)
{
    const hasel_severity_result *r = result;
    char path[HASEL_PATH_MAX];
    int s = HASEL_OK;
    if (sc->plots != HASEL_PLOTS_NONE && (s = join(path, sizeof path, dir, "stiffness", plot_ext(sc), err)) == HASEL_OK)
        s = hasel_report_severity_plot(sc, r, path, err);
    const csv_job job = {severity_md, sc, r};
    if (s == HASEL_OK) s = write_csv(dir, "severity.md", &job, err);
    char *text = NULL;
    if (s == HASEL_OK) s = hasel_report_severity_json(sc, r, &text, err);
    if (s == HASEL_OK) s = write_json_as(dir, "severity.json", cJSON_Parse(text), sc, summary, err);
    free(text);
    return s;
}

static void severity_text(FILE *fp, const void *result, const hasel_scene *sc, const char *dir)
{
    (void)dir;
    hasel_report_severity_text(fp, sc, result);
}

/* ---- muscle: N fibres of M pouches on a rigid tendon bar, with the scene's manufacturing spread ---- */

typedef struct {
    hasel_bundle *b;
    hasel_muscle_result *r;
    hasel_cosim_result *co; /* through a driver netlist */
    hasel_model m;          /* the scene's model (its effects, for the circuit's summary) */
} muscle_result;

static void muscle_free(void *result)
{
    muscle_result *r = result;
    if (r != NULL) {
        hasel_cosim_free(r->co);
        free(r->r);
        hasel_bundle_free(r->b);
    }
    free(r);
}

static int muscle_run(const hasel_scene *sc, const hasel_run_env *env, void **result, hasel_error *err)
{
    muscle_result *r = calloc(1, sizeof *r);
    *result = r;
    if (r == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    r->b = hasel_bundle_alloc((size_t)sc->muscle_fibres, sc->muscle_pouches, sc->capacitance, sc->precision);
    r->r = malloc(sizeof *r->r);
    int s = (r->b == NULL || r->r == NULL) ? hasel_error_set(err, HASEL_ENOMEM, "out of memory") : HASEL_OK;
    if (s == HASEL_OK) s = hasel_bundle_draw(r->b, sc, err);
    /* Through a driver: every fibre its own element in the circuit; its held voltage sets its pull. */
    if (s == HASEL_OK && sc->drive_kind == HASEL_DRIVE_NETLIST) {
        r->co = hasel_cosim_alloc();
        s = r->co != NULL ? hasel_muscle_circuit(r->b, sc, r->co, err) : hasel_error_set(err, HASEL_ENOMEM, "out of memory");
        if (s == HASEL_OK) s = hasel_model_assemble(&r->m, sc, err);
    }
    /* Worth a bar only for large muscles: each point sums every fibre. */
    hasel_progress_fn show = sc->muscle_fibres >= 500 ? env->progress : NULL;
    if (s == HASEL_OK) s = hasel_muscle_analysis(sc, r->b, r->r, show, (void *)"muscle", err);
    return s;
}

static int muscle_csv(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    (void)b;
    return hasel_report_muscle_csv(fp, a, err);
}

static int fibres_csv(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    (void)b;
    return hasel_report_fibres_csv(fp, a, err);
}

static int muscle_write(const void *result, const hasel_scene *sc, hasel_outdir *dir, char **summary, hasel_error *err)
{
    const muscle_result *mr = result;
    int s = mr->co != NULL ? cosim_outputs(sc, dir, mr->co, 0, err) : HASEL_OK;
    char path[HASEL_PATH_MAX];
    if (s == HASEL_OK && sc->plots != HASEL_PLOTS_NONE) {
        if ((s = join(path, sizeof path, dir, "force-length", plot_ext(sc), err)) == HASEL_OK)
            s = hasel_report_muscle_plot(sc, mr->r, path, err);
        if (s == HASEL_OK && (s = join(path, sizeof path, dir, "spread", plot_ext(sc), err)) == HASEL_OK)
            s = hasel_report_spread_plot(sc, mr->b, path, err);
    }
    const csv_job fl = {muscle_csv, mr->r, NULL}, fib = {fibres_csv, mr->b, NULL};
    if (s == HASEL_OK) s = write_csv(dir, "force_length.csv", &fl, err);
    if (s == HASEL_OK) s = write_csv(dir, "fibres.csv", &fib, err);
    if (s != HASEL_OK) return s;
    cJSON *root = cJSON_CreateObject();
    if (root != NULL) {
        cJSON_AddStringToObject(root, "scene", sc->name);
        cJSON_AddStringToObject(root, "analysis", "muscle");
        hasel_report_muscle_json_fill(root, sc, mr->b, mr->r);
        if (mr->co != NULL) {
            cJSON *circuit = cJSON_AddObjectToObject(root, "circuit");
            hasel_report_cosim_json_fill(circuit, sc, &mr->m, mr->co);
            cJSON_DeleteItemFromObject(circuit, "fibres"); /* per fibre: fibres.csv */
            cJSON_DeleteItemFromObject(circuit, "elements");
        }
    }
    return write_json(dir, root, sc, summary, err);
}

static void muscle_text(FILE *fp, const void *result, const hasel_scene *sc, const char *dir)
{
    (void)dir;
    const muscle_result *mr = result;
    if (mr->co != NULL) hasel_report_cosim_text(fp, sc, mr->co);
    hasel_report_muscle_text(fp, sc, mr->b, mr->r);
}

static void muscle_warn(FILE *fp, const void *result, const hasel_scene *sc)
{
    cosim_warn(fp, ((const muscle_result *)result)->co, sc);
}

/* ---- optimize: every rank searches, rank 0 writes (analysis/optimize.c) ---- */

typedef struct {
    hasel_optimize_result *r;
    /* [optimize] circuit_final: the best through the driver netlist once more, as a transient of
     * its own scene, with the full run's files and audit in the subfolder best-circuit/ */
    hasel_scene *best;
    hasel_outdir *subdir;
    int subdir_open;
    void *circuit; /* transient_result */
} optimize_result;

static void optimize_free(void *result)
{
    optimize_result *r = result;
    if (r == NULL) return;
    transient_free(r->circuit);
    if (r->subdir_open) hasel_outdir_discard(r->subdir); /* after a failure; nothing after the commit */
    free(r->subdir);
    free(r->best);
    hasel_optimize_free(r->r);
    free(r);
}

static int optimize_run(const hasel_scene *sc, const hasel_run_env *env, void **result, hasel_error *err)
{
    optimize_result *or = calloc(1, sizeof *or);
    *result = or;
    if (or == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    or->r = hasel_optimize_alloc(sc);
    if (or->r == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    const int root = hasel_mpi_rank() == 0;
    int s = hasel_optimize_run(sc, or->r, root ? env->progress : NULL, "generation", err);
    if (s != HASEL_OK || !root || !sc->optimize.circuit_final || env->dir == NULL) return s;
    /* The best design's circuit run: the same co-simulation as a transient of a netlist scene,
     * in a subfolder that holds one run like any output folder (listed here as a whole). */
    char sub[HASEL_PATH_MAX];
    or->best = malloc(sizeof *or->best);
    or->subdir = malloc(sizeof *or->subdir);
    s = or->best && or->subdir ? hasel_outdir_subdir(env->dir, "best-circuit", sub, sizeof sub, err)
                               : hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    if (s == HASEL_OK && (s = hasel_outdir_open(or->subdir, sub, 0, err)) == HASEL_OK) or->subdir_open = 1;
    if (s == HASEL_OK) s = hasel_circuit_scene(sc, &or->r->best_fibre, or->best, err);
    const hasel_run_env sub_env = {NULL, or->subdir};
    if (s == HASEL_OK) s = transient_run(or->best, &sub_env, &or->circuit, err);
    return s;
}

/* The files hasel_report_optimize_write puts into the folder, listed as this run's first. */
static int list_optimize_files(hasel_outdir *dir, const hasel_scene *sc, hasel_error *err)
{
    static const char *const files[] = {"best-design.ini",       "best-film.ini",        "best-liquid.ini", "history.csv",
                                        "population-initial.csv", "population-final.csv", NULL};
    char path[HASEL_PATH_MAX];
    int s = HASEL_OK;
    for (const char *const *f = files; s == HASEL_OK && *f != NULL; ++f) s = join(path, sizeof path, dir, *f, NULL, err);
    if (s == HASEL_OK && sc->plots != HASEL_PLOTS_NONE) s = join(path, sizeof path, dir, "convergence", plot_ext(sc), err);
    if (s == HASEL_OK && sc->plots != HASEL_PLOTS_NONE) s = join(path, sizeof path, dir, "population", plot_ext(sc), err);
    return s;
}

static int optimize_write(const void *result, const hasel_scene *sc, hasel_outdir *dir, char **summary, hasel_error *err)
{
    const optimize_result *or = result;
    int s = list_optimize_files(dir, sc, err);
    if (s == HASEL_OK) s = hasel_report_optimize_write(dir->stage, sc->plots == HASEL_PLOTS_NONE ? NULL : plot_ext(sc), sc, or->r, err);
    if (s != HASEL_OK) return s;
    cJSON *root = cJSON_CreateObject();
    if (root != NULL) hasel_report_optimize_json_fill(root, sc, or->r);
    s = write_json(dir, root, sc, summary, err);
    if (s == HASEL_OK && or->circuit != NULL) {
        char *sub_summary = NULL;
        s = transient_write(or->circuit, or->best, or->subdir, &sub_summary, err);
        free(sub_summary);
        if (s == HASEL_OK) s = hasel_outdir_commit(or->subdir, err);
    }
    return s;
}

static void optimize_text(FILE *fp, const void *result, const hasel_scene *sc, const char *dir)
{
    (void)dir;
    hasel_report_optimize_text(fp, sc, ((const optimize_result *)result)->r);
}

static void optimize_warn(FILE *fp, const void *result, const hasel_scene *sc)
{
    const optimize_result *or = result;
    if (or->circuit != NULL) transient_warn(fp, or->circuit, or->best);
    /* One line for the worst level: the driver tier's figures are then a screen, the circuit tier decides. */
    const hasel_driver_level *worst = NULL;
    for (size_t i = 0; i < or->r->ndriver_levels; ++i)
        if (worst == NULL || or->r->driver_levels[i].fit_error > worst->fit_error) worst = &or->r->driver_levels[i];
    if (worst != NULL && worst->fit_error > HASEL_DRIVER_FIT_WARN)
        fprintf(fp,
                "haselsim: warning: %s: the driver tier's reduced model of the netlist misses its voltage by %.3g of "
                "the level (%.6g V; more than %g): its candidates' current, time and energy are a rough screen, the "
                "circuit tier's are the figures (docs/optimisation.md)\n",
                sc->netlist, worst->fit_error, worst->voltage, HASEL_DRIVER_FIT_WARN);
}

/* An infeasible search keeps its results (and exits 1). */
static int optimize_verdict(const void *result, const hasel_scene *sc, const char *dir, hasel_error *err)
{
    const hasel_optimize_result *r = ((const optimize_result *)result)->r;
    if (r->best.terms.violation > 0.0)
        return hasel_error_set(err, HASEL_ESOLVER, "%s: no feasible design in %zu evaluations (results written to %s)",
                               sc->path, r->evaluations, dir);
    return HASEL_OK;
}

/* Indexed by enum hasel_analysis. */
static const hasel_analysis_type analyses[] = {
    [HASEL_ANALYSIS_CURVE] = {"curve", 0, curve_run, curve_write, curve_text, NULL, NULL, curve_free},
    [HASEL_ANALYSIS_TRANSIENT] = {"transient", 0, transient_run, transient_write, transient_text, transient_warn, NULL,
                                  transient_free},
    [HASEL_ANALYSIS_SWEEP] = {"sweep", 0, sweep_run, sweep_write, sweep_text, NULL, NULL, plain_free},
    [HASEL_ANALYSIS_SEVERITY] = {"severity", 0, severity_run, severity_write, severity_text, NULL, NULL, plain_free},
    [HASEL_ANALYSIS_MUSCLE] = {"muscle", 0, muscle_run, muscle_write, muscle_text, muscle_warn, NULL, muscle_free},
    [HASEL_ANALYSIS_OPTIMIZE] = {"optimize", 1, optimize_run, optimize_write, optimize_text, optimize_warn,
                                 optimize_verdict, optimize_free},
    [HASEL_ANALYSIS_FREQUENCY_RESPONSE] = {"frequency_response", 0, freqresp_run, freqresp_write, freqresp_text, NULL,
                                           NULL, plain_free},
};

const hasel_analysis_type *hasel_analysis_of(const hasel_scene *s)
{
    if (s->analysis < 0 || (size_t)s->analysis >= sizeof analyses / sizeof analyses[0]) return NULL;
    return analyses[s->analysis].run != NULL ? &analyses[s->analysis] : NULL;
}

int hasel_analysis_check(const hasel_scene *s, hasel_error *err)
{
    if (hasel_analysis_of(s) == NULL) return hasel_error_set(err, HASEL_EINVAL, "%s: unknown analysis %d", s->path, s->analysis);
    if (s->analysis == HASEL_ANALYSIS_CURVE) {
        hasel_pouch p;
        return curve_pouch(s, &p, err);
    }
    hasel_model m;
    return hasel_model_assemble(&m, s, err);
}
