/* `haselsim run SCENE`: loads a scene and runs its analysis (curve, transient or sweep) into the
 * output folder. Only what the scene's analysis needs runs: a curve never starts an integrator. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "../analysis/bundle.h"
#include "../analysis/curve.h"
#include "../analysis/freqresp.h"
#include "../analysis/muscle_circuit.h"
#include "../analysis/optimize.h"
#include "../analysis/severity.h"
#include "../analysis/sweep.h"
#include "../circuit/netlist_policy.h"
#include "../optimize/circuit_eval.h"
#include "../optimize/distribute.h"
#include "../report/cosim_report.h"
#include "../report/curve_report.h"
#include "../report/freqresp_report.h"
#include "../report/muscle_report.h"
#include "../report/optimize_report.h"
#include "../report/outdir.h"
#include "../report/outfile.h"
#include "../report/run_report.h"
#include "../report/severity_report.h"
#include "../report/sweep_report.h"
#include "../scene/scene.h"
#include "../solve/cosim.h"
#include "../units.h"
#include "cli.h"
#include "../units.h"

static const char run_usage[] =
    "usage: haselsim run SCENE [--out DIR] [--force] [--json] [--quiet] [--trust-netlist]\n"
    "                          [--include-dir DIR]...\n"
    "\n"
    "Runs the analysis a scene file asks for (docs/scenes.md) and writes its results into DIR\n"
    "(default: the scene's [output] dir):\n"
    "  curve      curve.csv, summary.json, curve.png\n"
    "  transient  timeseries.csv, summary.json, waveforms.png, energy.png\n"
    "             with [drive] kind = netlist also circuit.csv, circuit.raw (ngspice raw;\n"
    "             none with [output] raw = off), fibre-<instance>.csv, the electrical audit and\n"
    "             the netlist's .meas results in summary.json (progress on a terminal)\n"
    "  sweep      sweep.csv, summary.json, sweep.png (progress on a terminal); with a netlist\n"
    "             drive over one of its parameters ([sweep] parameter = netlist:NAME)\n"
    "  frequency_response  frequency_response.csv, summary.json, bode.png (progress on a terminal)\n"
    "  severity   severity.json, severity.md, stiffness.png (exit 0 whatever the verdicts)\n"
    "  muscle     force_length.csv, fibres.csv, summary.json, force-length.png, spread.png\n"
    "  optimize   best-design.ini, history.csv, population-{initial,final}.csv, summary.json,\n"
    "             convergence.png, population.png (progress on a terminal); under mpirun the\n"
    "             evaluations are spread over the ranks (docs/optimisation.md)\n"
    "\n"
    "  --out DIR   output folder (created if missing); the previous run's files there are\n"
    "              replaced, anything else in it is refused (docs/cli.md)\n"
    "  --force     write into a folder that holds other files too\n"
    "  --json      print summary.json on stdout\n"
    "  --trust-netlist  run a netlist drive even if it has a .control block or includes files\n"
    "              outside the scene's folder and netlists/ (netlists are code: docs/netlists.md)\n"
    "  --wall-limit S  wall-clock limit of each simulation, seconds (overrides [solver] wall_limit,\n"
    "              default 600): a run that would take longer ends with exit 1\n"
    "  --include-dir DIR  a folder a netlist drive may also include from (repeatable, up to 4;\n"
    "              added to the scene's [drive] include_path)\n"
    "  -q, --quiet no summary text and no progress bar\n"
    "  -h, --help  this text\n"
    "Exit status: 0 success, 1 the run failed, 2 bad input (also: the output folder is in use);\n"
    "130, 143, 153 stopped by SIGINT, SIGTERM, SIGXFSZ (unfinished files removed, docs/cli.md).\n";

#define RUN_INCLUDE_DIRS_MAX 4

typedef struct {
    const char *scene, *out;
    int json, quiet, trust_netlist, force;
    double wall_limit; /* s, 0: the scene's */
    const char *include_dir[RUN_INCLUDE_DIRS_MAX]; /* --include-dir, each an existing folder */
    size_t n_include_dir;
} run_args;

static int parse(int argc, char **argv, run_args *a, int *done)
{
    static const struct option opts[] = {{"out", required_argument, NULL, 'o'}, {"json", no_argument, NULL, 'j'},
                                         {"quiet", no_argument, NULL, 'q'},     {"help", no_argument, NULL, 'h'},
                                         {"trust-netlist", no_argument, NULL, 't'}, {"force", no_argument, NULL, 'f'},
                                         {"wall-limit", required_argument, NULL, 'w'},
                                         {"include-dir", required_argument, NULL, 'I'}, {NULL, 0, NULL, 0}};
    *done = 0;
    opterr = 0;
    optind = 1;
    int opt;
    while ((opt = getopt_long(argc, argv, ":hq", opts, NULL)) != -1) {
        switch (opt) {
        case 'h': fputs(run_usage, stdout); *done = 1; return HASEL_EXIT_OK;
        case 'o': a->out = optarg; break;
        case 'j': a->json = 1; break;
        case 'q': a->quiet = 1; break;
        case 't': a->trust_netlist = 1; break;
        case 'f': a->force = 1; break;
        case 'w': {
            hasel_error e = {0};
            if (hasel_units_parse_range(optarg, "--wall-limit", 1e-3, 0, 1e7, &a->wall_limit, &e) != HASEL_OK) {
                fprintf(stderr, "haselsim: run: %s\n", e.message);
                return HASEL_EXIT_USAGE;
            }
            break;
        }
        case 'I': {
            struct stat st;
            if (a->n_include_dir == RUN_INCLUDE_DIRS_MAX) {
                fprintf(stderr, "haselsim: run: --include-dir: more than %d folders\n", RUN_INCLUDE_DIRS_MAX);
                return HASEL_EXIT_USAGE;
            }
            const int found = stat(optarg, &st) == 0;
            if (!found || !S_ISDIR(st.st_mode)) {
                fprintf(stderr, "haselsim: run: --include-dir %s: %s\n", optarg, found ? "not a folder" : strerror(errno));
                return HASEL_EXIT_USAGE;
            }
            a->include_dir[a->n_include_dir++] = optarg;
            break;
        }
        case ':': fprintf(stderr, "haselsim: run: option '%s' needs a value\n", argv[optind - 1]); return HASEL_EXIT_USAGE;
        default: fprintf(stderr, "haselsim: run: unknown option '%s' (try 'haselsim run --help')\n", argv[optind - 1]);
            return HASEL_EXIT_USAGE;
        }
    }
    if (optind + 1 != argc) {
        fprintf(stderr, "haselsim: run: expected exactly one scene file (try 'haselsim run --help')\n");
        return HASEL_EXIT_USAGE;
    }
    a->scene = argv[optind];
    return HASEL_EXIT_OK;
}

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

static int curve_csv(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    (void)b;
    return hasel_report_curve_csv(fp, a, err);
}

static int timeseries_csv(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    (void)b;
    return hasel_report_timeseries_csv(fp, a, err);
}

static int sweep_csv(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    return hasel_report_sweep_csv(fp, a, b, err);
}

static int write_json(hasel_outdir *dir, cJSON *root, int print, hasel_error *err)
{
    char path[HASEL_PATH_MAX];
    int s = join(path, sizeof path, dir, "summary.json", NULL, err);
    char *text = cJSON_Print(root);
    if (text == NULL) return hasel_error_set(err, HASEL_ENOMEM, "cannot build summary.json");
    if (s == HASEL_OK) s = hasel_outfile_write_text(path, text, err);
    if (s == HASEL_OK && print) printf("%s\n", text);
    free(text);
    return s;
}

static int run_curve(const hasel_scene *sc, hasel_outdir *dir, const run_args *a, hasel_error *err)
{
    hasel_fibre f = sc->design.fibre;
    f.voltage = sc->voltage;
    hasel_pouch p;
    int s = hasel_pouch_init(&p, &f, err);
    if (s != HASEL_OK) return s;
    hasel_curve *c = hasel_curve_alloc(201);
    if (c == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    hasel_curve_summary sum;
    s = hasel_curve_compute(c, &sum, &p, sc->capacitance, sc->precision, err);
    char path[HASEL_PATH_MAX];
    if (s == HASEL_OK && sc->plots != HASEL_PLOTS_NONE && (s = join(path, sizeof path, dir, "curve", plot_ext(sc), err)) == HASEL_OK)
        s = hasel_report_curve_plot(c, &sum, path, err);
    const csv_job job = {curve_csv, c, NULL};
    if (s == HASEL_OK) s = write_csv(dir, "curve.csv", &job, err);
    char *text = NULL;
    if (s == HASEL_OK) s = hasel_report_curve_json(c, &sum, &p, &text, err);
    if (s == HASEL_OK) {
        cJSON *root = cJSON_Parse(text);
        cJSON_AddStringToObject(root, "scene", sc->name);
        s = write_json(dir, root, a->json, err);
        cJSON_Delete(root);
    }
    if (s == HASEL_OK && !a->quiet && !a->json) hasel_report_curve_text(stdout, &sum, &p);
    free(text);
    hasel_curve_free(c);
    return s;
}

static int run_transient(const hasel_scene *sc, hasel_outdir *dir, const run_args *a, hasel_error *err)
{
    hasel_model m;
    int s = hasel_model_assemble(&m, sc, err);
    if (s != HASEL_OK) return s;
    hasel_transient_result *r = hasel_transient_alloc();
    if (r == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    const hasel_transient_options o = {sc->rtol, sc->atol, sc->max_step, sc->t_end, 2001, sc->wall_limit};
    s = hasel_transient_run(&m, &o, r, err);
    char path[HASEL_PATH_MAX];
    if (s == HASEL_OK && sc->plots != HASEL_PLOTS_NONE) {
        if ((s = join(path, sizeof path, dir, "waveforms", plot_ext(sc), err)) == HASEL_OK)
            s = hasel_report_run_plot(r, sc->name, path, err);
        if (s == HASEL_OK && (s = join(path, sizeof path, dir, "energy", plot_ext(sc), err)) == HASEL_OK)
            s = hasel_report_energy_plot(r, sc->name, path, err);
    }
    const csv_job job = {timeseries_csv, r, NULL};
    if (s == HASEL_OK) s = write_csv(dir, "timeseries.csv", &job, err);
    if (s == HASEL_OK) {
        cJSON *root = cJSON_CreateObject();
        hasel_report_run_json_fill(root, sc, &m, r);
        s = write_json(dir, root, a->json, err);
        cJSON_Delete(root);
    }
    if (s == HASEL_OK && !a->quiet && !a->json) hasel_report_run_text(stdout, sc, r);
    hasel_transient_free(r);
    return s;
}

/* Netlists are code (circuit/netlist_policy.h): without --trust-netlist, only the scene's folder,
 * its [drive] include_path, the --include-dir folders and the shipped netlists/ (in the source
 * tree and where installed) may be included. The same list goes to the co-simulation as its
 * policy_roots (what its confinement allows to be read). */
#define NETLIST_ROOTS_MAX (3 + HASEL_SCENE_INCLUDE_MAX + RUN_INCLUDE_DIRS_MAX + 1)

/* The allowed folders, NULL-terminated, into roots (scene_dir holds the first). */
static void netlist_roots(const hasel_scene *sc, const run_args *a, char *scene_dir, size_t size,
                          const char *roots[NETLIST_ROOTS_MAX])
{
    size_t n = 0;
    hasel_ini_dirname(sc->path, scene_dir, size);
    roots[n++] = scene_dir;
    roots[n++] = HASEL_NETLISTS_DIR;
    roots[n++] = HASEL_INSTALLED_NETLISTS_DIR;
    for (size_t i = 0; i < sc->include_path_count; ++i) roots[n++] = sc->include_path[i];
    for (size_t i = 0; i < a->n_include_dir; ++i) roots[n++] = a->include_dir[i];
    roots[n] = NULL;
}

/* A netlist drive: the circuit in ngspice, each fibre's mechanics in lock-step (solve/cosim.c). */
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

/* The CLI's display of a long co-simulation: simulated time over the run's end on one line. */
static void cosim_progress(void *user, double t, double t_end, int done)
{
    (void)user;
    if (done) {
        fputs("\r\033[K", stderr);
    } else {
        double ts;
        const char *p = hasel_units_prefix(t_end, &ts);
        fprintf(stderr, "\r  circuit %.4g / %.4g %ss (%3.0f %%)", ts * t, ts * t_end, p, t_end > 0.0 ? 100 * t / t_end : 0.0);
    }
    fflush(stderr);
}

/* Every .meas that gave no value: one warning line each (summary.json has null). */
static void measurement_warnings(const hasel_scene *sc, const hasel_cosim_result *r)
{
    for (size_t k = 0; k < r->nmeasurements; ++k)
        if (!r->measurements[k].ok)
            fprintf(stderr, "haselsim: warning: %s: .meas %s gave no value (ngspice could not measure it in this run, "
                            "or it measures another analysis than tran); null in summary.json\n",
                    sc->netlist, r->measurements[k].name);
}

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

static int run_cosim(const hasel_scene *sc, hasel_outdir *dir, const run_args *a, hasel_error *err)
{
    hasel_model m;
    int s = hasel_model_assemble(&m, sc, err);
    if (s != HASEL_OK) return s;
    hasel_cosim_result *r = hasel_cosim_alloc();
    if (r == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    char raw[HASEL_PATH_MAX];
    if (sc->raw) s = join(raw, sizeof raw, dir, "circuit.raw", NULL, err);
    hasel_cosim_options o;
    hasel_cosim_options_from_scene(&o, sc);
    o.raw_path = sc->raw ? raw : NULL;
    /* The policy is checked again on the very netlist object that runs, against the scene's
     * netlist_roots (the check before the output folder was opened read the file once already). */
    if (s == HASEL_OK) s = hasel_cosim_run(&m, sc->netlist, &o, r, err);
    if (s == HASEL_OK) measurement_warnings(sc, r);
    if (s == HASEL_OK) s = cosim_outputs(sc, dir, r, 1, err);
    if (s == HASEL_OK) {
        cJSON *root = cJSON_CreateObject();
        hasel_report_cosim_json_fill(root, sc, &m, r);
        s = write_json(dir, root, a->json, err);
        cJSON_Delete(root);
    }
    if (s == HASEL_OK && !a->quiet && !a->json) hasel_report_cosim_text(stdout, sc, r);
    hasel_cosim_free(r);
    return s;
}

static void progress_bar(size_t done, size_t total, void *user)
{
    const char *what = user != NULL ? user : "sweep";
    const int width = 40, filled = (int)(width * done / (total ? total : 1));
    fprintf(stderr, "\r  %s [%.*s%*s] %zu/%zu", what, filled, "########################################", width - filled,
            "", done, total);
    if (done == total) fputc('\n', stderr);
    fflush(stderr);
}

static int run_sweep(const hasel_scene *sc, hasel_outdir *dir, const run_args *a, hasel_error *err)
{
    hasel_sweep_result *r = malloc(sizeof *r);
    if (r == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    const int show = !a->quiet && isatty(STDERR_FILENO);
    int s;
    if (sc->sweep_parameter == HASEL_SWEEP_NETLIST) {
        hasel_cosim_options base;
        hasel_cosim_options_from_scene(&base, sc); /* the scene's allowed folders and trust */
        s = hasel_sweep_netlist_run(sc, &base, r, show ? progress_bar : NULL, NULL, err);
    } else {
        s = hasel_sweep_run(sc, r, show ? progress_bar : NULL, NULL, err);
    }
    char path[HASEL_PATH_MAX];
    if (s == HASEL_OK && sc->plots != HASEL_PLOTS_NONE && (s = join(path, sizeof path, dir, "sweep", plot_ext(sc), err)) == HASEL_OK) {
        hasel_muscle mu = hasel_muscle_default();
        s = hasel_report_sweep_plot(sc, r, &mu, path, err);
    }
    const csv_job job = {sweep_csv, sc, r};
    if (s == HASEL_OK) s = write_csv(dir, "sweep.csv", &job, err);
    if (s == HASEL_OK) {
        cJSON *root = cJSON_CreateObject();
        cJSON_AddStringToObject(root, "scene", sc->name);
        cJSON_AddStringToObject(root, "analysis", "sweep");
        hasel_report_sweep_json_fill(root, sc, r);
        s = write_json(dir, root, a->json, err);
        cJSON_Delete(root);
    }
    if (s == HASEL_OK && !a->quiet && !a->json) {
        printf("scene %s: sweep of %zu values written to %s/sweep.csv\n", sc->name, r->n, dir->dir);
        for (size_t i = 0; i < r->n; ++i) {
            const hasel_sweep_point *p = &r->points[i];
            if (sc->sweep_parameter == HASEL_SWEEP_NETLIST)
                printf("  %s = %-10.4g stroke %.3f %%, supply %.4g mJ, driver losses %.4g mJ, fibre losses %.4g mJ, "
                       "margins film %.3g liquid %.3g air %.3g, charge time %.4g ms\n",
                       sc->sweep_netlist_param, p->value, 100 * p->stroke, 1e3 * p->supply_J, 1e3 * p->driver_losses_J,
                       1e3 * p->fibre_losses_J, p->margin_film, p->margin_liquid, p->margin_air, 1e3 * p->charge_time);
            else if (sc->sweep_record == HASEL_RECORD_ACCURACY)
                printf("  %10.4g: strain error %.3g, force error %.3g (relative L2 against rtol 1e-11), %ld steps, %.4g s\n",
                       p->value, p->error_l2, p->error_force, p->steps, p->wall_s);
            else if (sc->sweep_record == HASEL_RECORD_RINGDOWN)
                if (p->ring_ok && p->ring_impacts == 0)
                    printf("  %10.4g: damping ratio %.4g, frequency %.4g Hz (FFT), %.4g Hz (peaks)\n", p->value,
                           p->ring.damping_ratio, p->ring.frequency_fft, p->ring.frequency_peaks);
                else if (p->ring_ok)
                    printf("  %10.4g: decay by %ld impacts on a stop (no damping ratio): impact loss %.4g J, damping "
                           "loss %.4g J, log decrement %.4g, frequency %.4g Hz (FFT)\n",
                           p->value, p->ring_impacts, p->impact_loss, p->damping_loss, p->ring.log_decrement,
                           p->ring.frequency_fft);
                else
                    printf("  %10.4g: no ring-down (the response does not oscillate during the hold)\n", p->value);
            else if (sc->sweep_record == HASEL_RECORD_SHORTENING_VELOCITY)
                printf("  %10.4g: load %.4g N, released from %.3g %% strain (isometric %.4g N): %s%.4g m/s at %.3g %% "
                       "strain\n",
                       p->value, p->load_force, 100 * sc->reference_strain, p->isometric_force,
                       p->reached ? "" : "(not measured) ", p->velocity, 100 * p->velocity_strain);
            else
                printf("  %10.4g: load %.4g N, static strain %.3f %%\n", p->value, p->load_force, 100 * p->static_strain);
        }
    }
    free(r);
    return s;
}

static int freqresp_csv(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    return hasel_report_freqresp_csv(fp, a, b, err);
}

/* A sine drive over the scene's frequencies, against the linearised model (analysis/freqresp.h). */
static int run_freqresp(const hasel_scene *sc, hasel_outdir *dir, const run_args *a, hasel_error *err)
{
    hasel_freqresp_result *r = malloc(sizeof *r);
    if (r == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    const int show = !a->quiet && isatty(STDERR_FILENO);
    int s = hasel_freqresp_run(sc, r, show ? progress_bar : NULL, (void *)"frequency", err);
    char path[HASEL_PATH_MAX];
    if (s == HASEL_OK && sc->plots != HASEL_PLOTS_NONE && (s = join(path, sizeof path, dir, "bode", plot_ext(sc), err)) == HASEL_OK)
        s = hasel_report_freqresp_plot(sc, r, path, err);
    const csv_job job = {freqresp_csv, sc, r};
    if (s == HASEL_OK) s = write_csv(dir, "frequency_response.csv", &job, err);
    if (s == HASEL_OK) {
        cJSON *root = cJSON_CreateObject();
        hasel_report_freqresp_json_fill(root, sc, r);
        s = write_json(dir, root, a->json, err);
        cJSON_Delete(root);
    }
    if (s == HASEL_OK && !a->quiet && !a->json) hasel_report_freqresp_text(stdout, sc, r, dir->dir);
    free(r);
    return s;
}

static int severity_md(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    return hasel_report_severity_md(fp, a, b, err);
}

/* The failure modes of the design: the verdicts are results, so any verdict is a successful run. */
static int run_severity(const hasel_scene *sc, hasel_outdir *dir, const run_args *a, hasel_error *err)
{
    hasel_severity_result *r = malloc(sizeof *r);
    if (r == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    int s = hasel_severity_run(sc, r, err);
    char path[HASEL_PATH_MAX];
    if (s == HASEL_OK && sc->plots != HASEL_PLOTS_NONE && (s = join(path, sizeof path, dir, "stiffness", plot_ext(sc), err)) == HASEL_OK)
        s = hasel_report_severity_plot(sc, r, path, err);
    const csv_job job = {severity_md, sc, r};
    if (s == HASEL_OK) s = write_csv(dir, "severity.md", &job, err);
    char *text = NULL;
    if (s == HASEL_OK) s = hasel_report_severity_json(sc, r, &text, err);
    if (s == HASEL_OK) s = join(path, sizeof path, dir, "severity.json", NULL, err);
    if (s == HASEL_OK) s = hasel_outfile_write_text(path, text, err);
    if (s == HASEL_OK && a->json) printf("%s\n", text);
    if (s == HASEL_OK && !a->quiet && !a->json) hasel_report_severity_text(stdout, sc, r);
    free(text);
    free(r);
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

/* N fibres of M pouches on a rigid tendon bar, with the scene's manufacturing spread. */
static int run_muscle(const hasel_scene *sc, hasel_outdir *dir, const run_args *a, hasel_error *err)
{
    hasel_bundle *b = hasel_bundle_alloc((size_t)sc->muscle_fibres, sc->muscle_pouches, sc->capacitance, sc->precision);
    hasel_muscle_result *r = malloc(sizeof *r);
    int s = (b == NULL || r == NULL) ? hasel_error_set(err, HASEL_ENOMEM, "out of memory") : HASEL_OK;
    if (s == HASEL_OK) s = hasel_bundle_draw(b, sc, err);
    /* Through a driver: every fibre its own element in the circuit; its held voltage sets its pull. */
    hasel_cosim_result *co = NULL;
    if (s == HASEL_OK && sc->drive_kind == HASEL_DRIVE_NETLIST) {
        co = hasel_cosim_alloc();
        s = co != NULL ? hasel_muscle_circuit(b, sc, co, err) : hasel_error_set(err, HASEL_ENOMEM, "out of memory");
        if (s == HASEL_OK) s = cosim_outputs(sc, dir, co, 0, err);
    }
    /* Worth a bar only for large muscles: each point sums every fibre. */
    const int show = !a->quiet && isatty(STDERR_FILENO) && sc->muscle_fibres >= 500;
    if (s == HASEL_OK) s = hasel_muscle_analysis(sc, b, r, show ? progress_bar : NULL, (void *)"muscle", err);
    char path[HASEL_PATH_MAX];
    if (s == HASEL_OK && sc->plots != HASEL_PLOTS_NONE) {
        if ((s = join(path, sizeof path, dir, "force-length", plot_ext(sc), err)) == HASEL_OK)
            s = hasel_report_muscle_plot(sc, r, path, err);
        if (s == HASEL_OK && (s = join(path, sizeof path, dir, "spread", plot_ext(sc), err)) == HASEL_OK)
            s = hasel_report_spread_plot(sc, b, path, err);
    }
    const csv_job fl = {muscle_csv, r, NULL}, fib = {fibres_csv, b, NULL};
    if (s == HASEL_OK) s = write_csv(dir, "force_length.csv", &fl, err);
    if (s == HASEL_OK) s = write_csv(dir, "fibres.csv", &fib, err);
    if (s == HASEL_OK) {
        cJSON *root = cJSON_CreateObject();
        cJSON_AddStringToObject(root, "scene", sc->name);
        cJSON_AddStringToObject(root, "analysis", "muscle");
        hasel_report_muscle_json_fill(root, sc, b, r);
        if (co != NULL) {
            cJSON *circuit = cJSON_AddObjectToObject(root, "circuit");
            hasel_model m0;
            if ((s = hasel_model_assemble(&m0, sc, err)) == HASEL_OK) hasel_report_cosim_json_fill(circuit, sc, &m0, co);
            cJSON_DeleteItemFromObject(circuit, "fibres"); /* per fibre: fibres.csv */
            cJSON_DeleteItemFromObject(circuit, "elements");
        }
        if (s == HASEL_OK) s = write_json(dir, root, a->json, err);
        cJSON_Delete(root);
    }
    if (s == HASEL_OK && !a->quiet && !a->json) {
        if (co != NULL) hasel_report_cosim_text(stdout, sc, co);
        hasel_report_muscle_text(stdout, sc, b, r);
    }
    hasel_cosim_free(co);
    free(r);
    hasel_bundle_free(b);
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

/* analysis = optimize: every rank searches, rank 0 writes (analysis/optimize.c). *keep is set once
 * results are written: an infeasible search keeps them (and exits 1). */
static int run_optimize(const hasel_scene *sc, hasel_outdir *dir, const run_args *a, int *keep, hasel_error *err)
{
    hasel_optimize_result *r = hasel_optimize_alloc(sc);
    if (r == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    const int root = hasel_mpi_rank() == 0, show = root && !a->quiet && isatty(STDERR_FILENO);
    int s = hasel_optimize_run(sc, r, show ? progress_bar : NULL, "generation", err);
    if (s == HASEL_OK && root && (s = list_optimize_files(dir, sc, err)) == HASEL_OK)
        s = hasel_report_optimize_write(dir->stage, sc->plots == HASEL_PLOTS_NONE ? NULL : plot_ext(sc), sc, r, err);
    if (s == HASEL_OK && root) {
        cJSON *root_json = cJSON_CreateObject();
        hasel_report_optimize_json_fill(root_json, sc, r);
        s = write_json(dir, root_json, a->json, err);
        cJSON_Delete(root_json);
    }
    if (s == HASEL_OK && root && !a->quiet && !a->json) hasel_report_optimize_text(stdout, sc, r);
    if (s == HASEL_OK && root && sc->optimize.circuit_final) {
        /* The best through the driver netlist once more, with the full run's files and audit, in a
         * subfolder that holds one run like any output folder (listed here as a whole). */
        char sub[HASEL_PATH_MAX];
        hasel_scene *best = malloc(sizeof *best);
        hasel_outdir *subdir = malloc(sizeof *subdir);
        run_args quiet = *a; /* the same netlist flags and include folders, no output of its own */
        quiet.out = NULL;
        quiet.json = 0;
        quiet.quiet = 1;
        quiet.force = 0;
        s = best && subdir ? hasel_outdir_subdir(dir, "best-circuit", sub, sizeof sub, err)
                           : hasel_error_set(err, HASEL_ENOMEM, "out of memory");
        if (s == HASEL_OK && (s = hasel_outdir_open(subdir, sub, 0, err)) == HASEL_OK) {
            if ((s = hasel_circuit_scene(sc, &r->best_fibre, best, err)) == HASEL_OK) {
                s = run_cosim(best, subdir, &quiet, err);
                hasel_circuit_scene_done(sc, best);
            }
            if (s == HASEL_OK) s = hasel_outdir_commit(subdir, err);
            hasel_outdir_discard(subdir); /* after a failure; nothing after the commit */
        }
        free(subdir);
        free(best);
    }
    if (s == HASEL_OK && root) *keep = 1;
    if (s == HASEL_OK && r->best.terms.violation > 0.0)
        s = hasel_error_set(err, HASEL_ESOLVER, "%s: no feasible design in %zu evaluations (results written to %s)",
                            sc->path, r->evaluations, dir->dir);
    hasel_optimize_free(r);
    return s;
}

int hasel_cli_run(int argc, char **argv)
{
    run_args a = {0};
    int done = 0;
    int rc = parse(argc, argv, &a, &done);
    if (rc != HASEL_EXIT_OK || done) return rc;
    hasel_scene *sc = malloc(sizeof *sc);
    hasel_error err = {0};
    if (sc == NULL) {
        hasel_error_set(&err, HASEL_ENOMEM, "out of memory");
        return hasel_cli_fail(&err);
    }
    int s = hasel_scene_load(a.scene, sc, &err);
    if (s == HASEL_OK && a.wall_limit > 0.0) sc->wall_limit = a.wall_limit;
    /* Input first, so that bad input (a design the model refuses, a refused netlist) leaves the
     * output folder as it was: the same checks the run makes, before the folder is touched. */
    if (s == HASEL_OK && sc->analysis == HASEL_ANALYSIS_CURVE) {
        hasel_fibre f = sc->design.fibre;
        f.voltage = sc->voltage;
        hasel_pouch p;
        s = hasel_pouch_init(&p, &f, &err);
    } else if (s == HASEL_OK) {
        hasel_model m;
        s = hasel_model_assemble(&m, sc, &err);
    }
    if (s == HASEL_OK && a.n_include_dir > 0 && sc->drive_kind != HASEL_DRIVE_NETLIST)
        s = hasel_error_set(&err, HASEL_EINVAL, "--include-dir %s: the scene %s has no netlist drive to include into",
                            a.include_dir[0], a.scene);
    /* One list of allowed folders for the whole run: every co-simulation of the scene takes it
     * (and --trust-netlist) from the scene. */
    char scene_dir[HASEL_PATH_MAX];
    const char *roots[NETLIST_ROOTS_MAX];
    if (s == HASEL_OK) {
        netlist_roots(sc, &a, scene_dir, sizeof scene_dir, roots);
        sc->netlist_roots = roots;
        sc->trust_netlist = a.trust_netlist;
        /* The terminal decides; the co-simulations only call back (in their child processes). A
         * sweep or an optimisation shows its own progress over many short runs instead. */
        if (!a.quiet && !a.json && isatty(STDERR_FILENO) && sc->analysis != HASEL_ANALYSIS_SWEEP &&
            sc->analysis != HASEL_ANALYSIS_OPTIMIZE)
            sc->cosim_progress = cosim_progress;
    }
    if (s == HASEL_OK && sc->drive_kind == HASEL_DRIVE_NETLIST && !a.trust_netlist)
        s = hasel_netlist_policy_check_file(sc->netlist, roots, &err);
    hasel_outdir *dir = malloc(sizeof *dir);
    if (s == HASEL_OK && dir == NULL) s = hasel_error_set(&err, HASEL_ENOMEM, "out of memory");
    /* Only rank 0 writes (an optimisation runs on every rank; the other analyses on rank 0 alone). */
    const int root = hasel_mpi_rank() == 0;
    if (s == HASEL_OK && root) s = hasel_outdir_open(dir, a.out ? a.out : sc->output_dir, a.force, &err);
    const int opened = s == HASEL_OK && root;
    int keep = 0; /* an infeasible optimisation keeps its files (and exits 1) */
    if (s == HASEL_OK && sc->analysis == HASEL_ANALYSIS_OPTIMIZE) {
        s = run_optimize(sc, dir, &a, &keep, &err);
    } else if (s == HASEL_OK && root) {
        switch (sc->analysis) {
        case HASEL_ANALYSIS_CURVE: s = run_curve(sc, dir, &a, &err); break;
        case HASEL_ANALYSIS_TRANSIENT:
            s = sc->drive_kind == HASEL_DRIVE_NETLIST ? run_cosim(sc, dir, &a, &err) : run_transient(sc, dir, &a, &err);
            break;
        case HASEL_ANALYSIS_SEVERITY: s = run_severity(sc, dir, &a, &err); break;
        case HASEL_ANALYSIS_MUSCLE: s = run_muscle(sc, dir, &a, &err); break;
        case HASEL_ANALYSIS_FREQUENCY_RESPONSE: s = run_freqresp(sc, dir, &a, &err); break;
        default: s = run_sweep(sc, dir, &a, &err); break;
        }
    }
    /* The new set goes into place whole, or the previous one stays (report/outdir.h). */
    if (opened && (s == HASEL_OK || keep)) {
        hasel_error cerr = {0};
        const int c = hasel_outdir_commit(dir, &cerr);
        if (c != HASEL_OK && s == HASEL_OK) {
            s = c;
            err = cerr;
        }
    }
    if (opened) hasel_outdir_discard(dir);
    free(dir);
    free(sc);
    if (s != HASEL_OK && hasel_mpi_rank() != 0) return hasel_status_is_input_error(err.status) ? HASEL_EXIT_USAGE : HASEL_EXIT_FAILURE;
    return s == HASEL_OK ? HASEL_EXIT_OK : hasel_cli_fail(&err);
}
