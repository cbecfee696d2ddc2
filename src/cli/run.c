/* `haselsim run SCENE`: parses the arguments, loads the scene and runs its analysis into the output
 * folder through the library's table of analyses (analysis/analysis.h); what is decided here is
 * only what the command line and the terminal decide (folders, trust, progress, what is printed). */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../analysis/analysis.h"
#include "../circuit/netlist_policy.h"
#include "../optimize/distribute.h"
#include "../report/outdir.h"
#include "../scene/scene.h"
#include "../units.h"
#include "cli.h"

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

static void progress_bar(size_t done, size_t total, void *user)
{
    const char *what = user != NULL ? user : "sweep";
    const int width = 40, filled = (int)(width * done / (total ? total : 1));
    fprintf(stderr, "\r  %s [%.*s%*s] %zu/%zu", what, filled, "########################################", width - filled,
            "", done, total);
    if (done == total) fputc('\n', stderr);
    fflush(stderr);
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
    if (s == HASEL_OK) s = hasel_analysis_check(sc, &err);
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
    const hasel_analysis_type *type = s == HASEL_OK ? hasel_analysis_of(sc) : NULL;
    const hasel_run_env env = {!a.quiet && isatty(STDERR_FILENO) ? progress_bar : NULL, opened ? dir : NULL};
    void *result = NULL;
    int keep = 0; /* a finished run whose verdict is a failure keeps its files (and exits 1) */
    if (type != NULL && (root || type->all_ranks)) {
        s = type->run(sc, &env, &result, &err);
        if (s == HASEL_OK && root && type->warn != NULL) type->warn(stderr, result, sc);
        char *summary = NULL;
        if (s == HASEL_OK && root) s = type->write(result, sc, dir, &summary, &err);
        if (s == HASEL_OK && root && a.json) printf("%s\n", summary);
        if (s == HASEL_OK && root && !a.quiet && !a.json) type->text(stdout, result, sc, dir->dir);
        free(summary);
        if (s == HASEL_OK && root) keep = 1;
        if (s == HASEL_OK && type->verdict != NULL) s = type->verdict(result, sc, opened ? dir->dir : sc->output_dir, &err);
    }
    if (type != NULL) type->free(result);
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
