/* Benchmark: what each refinement of the lumped fibre costs per run and what it changes in the
 * answer (docs/accuracy.md, "What each refinement costs"). One table, one row per refinement: a
 * shipped example scene, the INI lines that give the lumped fibre and those that turn the
 * refinement on, and where in the run's summary the answer it changes is. Each variant runs
 * REPEATS times through the analysis table (as `haselsim run` does); the CPU time of the run
 * (this process plus its confined children: the co-simulation's) is the median, the summary of
 * the last run gives the figure. A refinement without a switch (it is part of an analysis) names
 * instead a function that measures its own share of the run. Prints a table; asserts nothing.
 *
 * Adding a refinement is one row of `rows` below, e.g. for an effect switched by a scene key:
 *     {"lens modes as states", "examples/paper-activation.ini", "", "[effects]\nlens_modes = on\n",
 *      "max strain", "fibres/0/max_strain", NULL, NULL, NULL},
 * Usage: bench_refinements [REPEATS] [NAME-SUBSTRING] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <gsl/gsl_errno.h>

#include "analysis/analysis.h"
#include "effects/effect.h"
#include "fibre/elastica.h"
#include "fibre/force.h"
#include "fibre/geometry.h"
#include "fibre/lens_modes.h"
#include "report/outdir.h"
#include "scene/inifile.h"
#include "scene/scene.h"
#include "solve/model.h"

#define MAX_TEXT 65536

typedef struct refinement {
    const char *name;
    const char *scene;        /* relative to the source tree */
    const char *plain;        /* INI lines giving the lumped fibre; NULL: the refinement has no switch */
    const char *refined;      /* INI lines turning it on ("": the scene as shipped) */
    const char *what;         /* the answer, in words */
    const char *figure;       /* summary path of the answer with it ("a/b/0/c"; "id=x" picks the array element with id x) */
    const char *plain_figure; /* summary path of the lumped answer (NULL: `figure`): in the plain run, or in the
                               * same run for a row without a switch */
    /* No switch: CPU seconds of its own work in one run of the scene (NULL for switched rows). */
    double (*part)(const hasel_scene *s);
    /* Figures that are not in a summary (NULL: read them from it). */
    void (*figures)(const hasel_scene *s, double *plain, double *refined);
} refinement;

static double part_seal(const hasel_scene *s);
static double part_lens_mode(const hasel_scene *s);
static double part_liquid_mass(const hasel_scene *s);
static void figures_liquid_mass(const hasel_scene *s, double *plain, double *refined);

static const refinement rows[] = {
    {"seal elastica (severity)", "examples/severity-paper-optimum.ini", NULL, "", "peak film stress, Pa (membrane; seal)",
     "modes/id=seal_stress/numbers/peak_stress_Pa", "modes/id=film_stress/numbers/peak_stress_Pa", part_seal, NULL},
    {"lens-mode estimate (ring-down)", "examples/ringdown.ini", NULL, "", "ring-down, Hz (simulated; lens mode)",
     "sweep/ringdown_mean/lens_mode_Hz", "sweep/ringdown_mean/frequency_Hz", part_lens_mode, NULL},
    {"potential-flow liquid mass", "examples/paper-activation.ini", NULL, "", "liquid mass at rest, kg (rigid lens; flow)",
     NULL, NULL, part_liquid_mass, figures_liquid_mass},
    {"film compliance", "examples/paper-activation.ini", "", "[effects]\nfilm_compliance = on\n", "max strain",
     "fibres/0/max_strain", NULL, NULL, NULL},
    {"charge retention (netlist)", "examples/netlist-dc-hold-retention.ini", "[drive]\nparameters = cdrift=0\n", "",
     "active-layer voltage at 0.34 s, V", "measurements/va2", NULL, NULL, NULL},
    {"elliptic capacitance", "examples/paper-activation.ini", "[effects]\ncapacitance = parallel-plate\n", "",
     "max strain", "fibres/0/max_strain", NULL, NULL, NULL},
    {"fluid pocket (curve)", "examples/pocket-curve.ini", "[fibre]\npocket = off\n", "",
     "max strain (ideal; pocket, field)", "pocket/field/max_strain", "summary/max_strain", NULL, NULL},
    {"lens modes as states", "examples/ringdown-lens-modes.ini", "[effects]\nlens_modes = off\n", "",
     "ring-down, Hz (mean over sizes)", "sweep/ringdown_mean/frequency_Hz", NULL, NULL, NULL},
};

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    struct rusage ru;
    getrusage(RUSAGE_CHILDREN, &ru);
    return ts.tv_sec + 1e-9 * ts.tv_nsec + ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec +
           1e-6 * ru.ru_stime.tv_usec;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* ---- scene text: the example with the row's lines in place of its own ---- */

static void section_key(const char *line, char *section, char *key, size_t size)
{
    while (*line == ' ' || *line == '\t') ++line;
    key[0] = '\0';
    if (*line == '[') {
        size_t n = 0;
        for (++line; *line && *line != ']' && n + 1 < size; ++line) section[n++] = *line;
        section[n] = '\0';
        return;
    }
    if (*line == ';' || *line == '#' || strchr(line, '=') == NULL) return;
    size_t n = 0;
    for (; *line && *line != '=' && *line != ' ' && *line != '\t' && n + 1 < size; ++line) key[n++] = *line;
    key[n] = '\0';
}

/* Whether `lines` set section.key. */
static int overridden(const char *lines, const char *section, const char *key)
{
    char sec[64] = "", k[64], line[512];
    for (const char *p = lines; *p;) {
        const char *e = strchr(p, '\n');
        const size_t n = e ? (size_t)(e - p) : strlen(p);
        snprintf(line, sizeof line, "%.*s", (int)n, p);
        section_key(line, sec, k, sizeof k);
        if (k[0] && strcmp(sec, section) == 0 && strcmp(k, key) == 0) return 1;
        p += n + (e != NULL);
    }
    return 0;
}

/* Keys whose value is a file or folder, relative to the scene's folder: made absolute. */
static int path_key(const char *key)
{
    static const char *const keys[] = {"design", "film", "liquid", "netlist", "file", "reference", "compare_design"};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; ++i)
        if (strcmp(key, keys[i]) == 0) return 1;
    return 0;
}

static int write_scene(const char *base, const char *lines, const char *out)
{
    FILE *in = fopen(base, "r"), *fp = fopen(out, "w");
    if (in == NULL || fp == NULL) {
        if (in) fclose(in);
        if (fp) fclose(fp);
        return 1;
    }
    char dir[HASEL_PATH_MAX], line[1024], sec[64] = "", key[64];
    hasel_ini_dirname(base, dir, sizeof dir);
    while (fgets(line, sizeof line, in) != NULL) {
        section_key(line, sec, key, sizeof key);
        if (key[0] && overridden(lines, sec, key)) continue;
        if (key[0] && (path_key(key) || (strcmp(sec, "output") == 0 && strcmp(key, "plots") == 0))) {
            if (strcmp(key, "plots") == 0) continue; /* figures are not what is measured: none */
            const char *v = strchr(line, '=') + 1;
            while (*v == ' ') ++v;
            if (*v != '/') {
                fprintf(fp, "%s = %s/%s", key, dir, v);
                continue;
            }
        }
        fputs(line, fp);
    }
    fprintf(fp, "\n%s\n[output]\nplots = none\n", lines);
    fclose(in);
    return fclose(fp) != 0;
}

/* ---- one variant: load, run REPEATS times, the figure from the last summary ---- */

static double figure_at(const cJSON *j, const char *path)
{
    char seg[128];
    while (j != NULL && *path) {
        const char *e = strchr(path, '/');
        const size_t n = e ? (size_t)(e - path) : strlen(path);
        snprintf(seg, sizeof seg, "%.*s", (int)n, path);
        if (strncmp(seg, "id=", 3) == 0) {
            const cJSON *x = NULL, *found = NULL;
            cJSON_ArrayForEach(x, j) {
                const cJSON *id = cJSON_GetObjectItemCaseSensitive(x, "id");
                if (cJSON_IsString(id) && strcmp(id->valuestring, seg + 3) == 0) found = x;
            }
            j = found;
        } else if (cJSON_IsArray(j)) {
            j = cJSON_GetArrayItem(j, atoi(seg));
        } else {
            j = cJSON_GetObjectItemCaseSensitive(j, seg);
        }
        path += n + (e != NULL);
    }
    return cJSON_IsNumber(j) ? j->valuedouble : NAN;
}

static const char *const netlist_roots[] = {HASEL_SOURCE_DIR "/netlists", NULL};

static int load(const char *path, hasel_scene *s)
{
    hasel_error err = {0};
    if (hasel_scene_load(path, s, &err) != HASEL_OK) {
        fprintf(stderr, "bench_refinements: %s\n", err.message);
        return 1;
    }
    s->netlist_roots = netlist_roots;
    s->trust_netlist = 1; /* the shipped netlists */
    return 0;
}

static int run_variant(const char *path, const char *work, int repeats, const char *fig, const char *fig2,
                       double *cpu, double *value, double *value2)
{
    hasel_scene *s = malloc(sizeof *s);
    hasel_outdir *dir = malloc(sizeof *dir);
    double t[64];
    int st = s == NULL || dir == NULL || load(path, s);
    const hasel_analysis_type *type = st ? NULL : hasel_analysis_of(s);
    hasel_error err = {0};
    for (int k = 0; type != NULL && st == 0 && k < repeats; ++k) {
        const hasel_run_env env = {NULL, NULL};
        void *result = NULL;
        const double t0 = cpu_now();
        st = type->run(s, &env, &result, &err);
        t[k] = cpu_now() - t0;
        if (st == HASEL_OK && k + 1 == repeats) {
            char *summary = NULL;
            st = hasel_outdir_open(dir, work, 1, &err);
            if (st == HASEL_OK) st = type->write(result, s, dir, &summary, &err);
            cJSON *j = st == HASEL_OK ? cJSON_Parse(summary) : NULL;
            *value = fig ? figure_at(j, fig) : NAN;
            *value2 = fig2 ? figure_at(j, fig2) : NAN;
            cJSON_Delete(j);
            free(summary);
            hasel_outdir_discard(dir);
        }
        type->free(result);
    }
    if (st != 0 && err.message[0]) fprintf(stderr, "bench_refinements: %s: %s\n", path, err.message);
    if (st == 0) {
        qsort(t, (size_t)repeats, sizeof t[0], cmp_double);
        *cpu = t[repeats / 2];
    }
    free(dir);
    free(s);
    return st != 0;
}

/* ---- the refinements without a switch: their own share of a run ---- */

static double per_call(double seconds, long calls) { return calls > 0 ? seconds / (double)calls : 0.0; }

/* The severity scan evaluates the seal's and the front's elastica at each of its 2001 samples. */
static double part_seal(const hasel_scene *s)
{
    const hasel_fibre f = hasel_scene_fibre(s);
    const long n = 2001, loops = 200;
    volatile double sink = 0.0;
    const double t0 = cpu_now();
    for (long l = 0; l < loops; ++l)
        for (long i = 0; i < n; ++i) {
            const double a = f.alpha0 + (1.2 - f.alpha0) * (double)i / (double)n;
            hasel_elastica e, g;
            hasel_elastica_kink(16.0, a, f.thickness, 2.5e9, 0.33, &e);
            hasel_elastica_front(16.0, a, 7.0, f.thickness, 2.5e9, 0.33, &g);
            sink += e.peak_stress + g.peak_stress;
        }
    return per_call(cpu_now() - t0, loops);
}

/* A ring-down sweep solves the lens's lowest mode once per point, at the end of its hold. */
static double part_lens_mode(const hasel_scene *s)
{
    const hasel_fibre f = hasel_scene_fibre(s);
    hasel_pouch p;
    hasel_error err = {0};
    if (hasel_pouch_init(&p, &f, &err) != HASEL_OK) return NAN;
    const double a = 0.5 * (f.alpha0 + p.alpha_end);
    const long loops = 20;
    double total = 0.0;
    for (long l = 0; l < loops; ++l) {
        const double t0 = cpu_now();
        hasel_lens_modes_workspace *w = hasel_lens_modes_alloc(0, 0);
        hasel_lens_mode m;
        int found = 0;
        for (size_t i = 0; w != NULL && i < s->sweep_count; ++i)
            hasel_lens_modes_lowest(w, &p, a, f.voltage, s->design.film.youngs_modulus, s->design.liquid.density,
                                    s->design.liquid.viscosity, &m, &found, &err);
        hasel_lens_modes_free(w);
        total += cpu_now() - t0;
    }
    return per_call(total, loops);
}

/* The liquid's potential-flow mass is tabulated (a Chebyshev series) when the model is set up;
 * the rigid lens is a closed form. Its share: the set-up. */
static double part_liquid_mass(const hasel_scene *s)
{
    const long loops = 20;
    hasel_model m;
    hasel_error err = {0};
    const double t0 = cpu_now();
    for (long l = 0; l < loops; ++l)
        if (hasel_model_assemble(&m, s, &err) != HASEL_OK) return NAN;
    return per_call(cpu_now() - t0, loops);
}

static void figures_liquid_mass(const hasel_scene *s, double *plain, double *refined)
{
    const hasel_fibre f = hasel_scene_fibre(s);
    hasel_pouch p;
    hasel_error err = {0};
    *plain = *refined = NAN;
    if (hasel_pouch_init(&p, &f, &err) != HASEL_OK) return;
    *plain = hasel_effect_liquid_mass_rigid(&p, s->design.liquid.density, f.alpha0);
    *refined = hasel_effect_fibre_mass(&p, s->design.liquid.density, 0.0, f.alpha0, NULL);
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off();
    const int repeats = argc > 1 ? atoi(argv[1]) : 5;
    const char *only = argc > 2 ? argv[2] : NULL;
    if (repeats < 1 || repeats > 64) {
        fprintf(stderr, "usage: bench_refinements [REPEATS 1-64] [NAME-SUBSTRING]\n");
        return 2;
    }
    char work[] = "/tmp/bench_refinements.XXXXXX";
    if (mkdtemp(work) == NULL) return 1;
    char plain_path[HASEL_PATH_MAX], refined_path[HASEL_PATH_MAX], out[HASEL_PATH_MAX];
    snprintf(plain_path, sizeof plain_path, "%s/plain.ini", work);
    snprintf(refined_path, sizeof refined_path, "%s/refined.ini", work);
    snprintf(out, sizeof out, "%s/out", work);
    char host[128] = "?";
    gethostname(host, sizeof host - 1);
    printf("# CPU seconds per run (this process + its children), median of %d; lumped = the scene without the "
           "refinement\n", repeats);
    printf("%-32s %11s %11s %8s  %-44s %13s %13s\n", "refinement", "lumped_s", "refined_s", "ratio", "answer",
           "lumped", "refined");
    int fails = 0;
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; ++i) {
        const refinement *r = &rows[i];
        if (only != NULL && strstr(r->name, only) == NULL) continue;
        char base[HASEL_PATH_MAX];
        snprintf(base, sizeof base, "%s/%s", HASEL_SOURCE_DIR, r->scene);
        double cpu_plain = NAN, cpu_refined = NAN, fig_plain = NAN, fig_refined = NAN, unused = NAN;
        int st = write_scene(base, r->refined, refined_path);
        if (st == 0 && r->plain != NULL) {
            st = write_scene(base, r->plain, plain_path) ||
                 run_variant(plain_path, out, repeats, r->plain_figure != NULL ? r->plain_figure : r->figure, NULL,
                             &cpu_plain, &fig_plain, &unused) ||
                 run_variant(refined_path, out, repeats, r->figure, NULL, &cpu_refined, &fig_refined, &unused);
        } else if (st == 0) {
            /* No switch: the run with it, less its own share, is the lumped run. */
            st = run_variant(refined_path, out, repeats, r->figure, r->plain_figure, &cpu_refined, &fig_refined,
                             &fig_plain);
            hasel_scene *s = malloc(sizeof *s);
            if (st == 0 && s != NULL && load(refined_path, s) == 0) {
                cpu_plain = cpu_refined - r->part(s);
                if (r->figures != NULL) r->figures(s, &fig_plain, &fig_refined);
            }
            free(s);
        }
        if (st) {
            ++fails;
            continue;
        }
        printf("%-32s %11.4g %11.4g %8.4g  %-44s %13.6g %13.6g\n", r->name, cpu_plain, cpu_refined,
               cpu_refined / cpu_plain, r->what, fig_plain, fig_refined);
        fflush(stdout);
    }
    remove(plain_path);
    remove(refined_path);
    rmdir(out);
    rmdir(work);
    return fails ? 1 : 0;
}
