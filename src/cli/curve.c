/* `haselsim curve`: argument parsing for the quasi-static curve; the work is in analysis/curve.c
 * and report/curve_report.c. Command-line values override the design file. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../analysis/curve.h"
#include "../report/curve_report.h"
#include "../report/outfile.h"
#include "../scene/modelfile.h"
#include "../units.h"
#include "cli.h"

static const char curve_usage[] =
    "usage: haselsim curve [options]\n"
    "\n"
    "Prints the quasi-static curve of one fibre for N states evenly spaced in alpha from alpha0 to\n"
    "the first stop (electrode fully zipped, or free region a full circle), inclusive.\n"
    "Defaults: the paper's optimum (w 80m, alpha0 0.40, t 20u, V 7.6k, Lp 20m, Le 10m, BOPP/FR3).\n"
    "\n"
    "  --design FILE               design file (models/designs/*.ini); options below override it\n"
    "  --width W                   pouch width, m\n"
    "  --alpha0 A                  initial half-angle, rad, in (0, pi/2)\n"
    "  --thickness T               film thickness, m\n"
    "  --voltage V                 activation voltage, V\n"
    "  --pouch-length L            pouch length Lp, m\n"
    "  --electrode-length L        electrode length Le, m (<= Lp)\n"
    "  --film-permittivity E       relative permittivity of the film\n"
    "  --liquid-permittivity E     relative permittivity of the liquid\n"
    "  --capacitance MODEL         parallel-plate | elliptic (default elliptic)\n"
    "  --precision P               elliptic integrals: double | single | approx (default double)\n"
    "  --points N                  number of states, >= 2 (default 101)\n"
    "  --format csv|json           output format (default csv)\n"
    "  --output FILE               write the curve to FILE (atomically) instead of stdout, and print\n"
    "                              a readable summary on stdout\n"
    "  --plot FILE.png|FILE.svg    draw force and capacitance against strain with gnuplot\n"
    "  -q, --quiet                 no summary on stdout with --output\n"
    "  -h, --help                  this text\n"
    "\n"
    "CSV columns (one header line): alpha_rad,zipped_length_m,strain,force_N,capacitance_F,\n"
    "force_kellaris_N,actuator_length_m,dcapacitance_dalpha_F_rad\n"
    "Exit status: 0 success, 1 the run failed, 2 bad input;\n"
    "130, 143, 153 stopped by SIGINT, SIGTERM, SIGXFSZ (the unfinished output file removed).\n";

enum {
    OPT_DESIGN = 256, OPT_WIDTH, OPT_ALPHA0, OPT_THICKNESS, OPT_VOLTAGE, OPT_LP, OPT_LE, OPT_EPSF, OPT_EPSL,
    OPT_CAP, OPT_PREC, OPT_POINTS, OPT_FORMAT, OPT_OUTPUT, OPT_PLOT
};

static const struct option curve_options[] = {
    {"design", required_argument, NULL, OPT_DESIGN},
    {"width", required_argument, NULL, OPT_WIDTH},
    {"alpha0", required_argument, NULL, OPT_ALPHA0},
    {"thickness", required_argument, NULL, OPT_THICKNESS},
    {"voltage", required_argument, NULL, OPT_VOLTAGE},
    {"pouch-length", required_argument, NULL, OPT_LP},
    {"electrode-length", required_argument, NULL, OPT_LE},
    {"film-permittivity", required_argument, NULL, OPT_EPSF},
    {"liquid-permittivity", required_argument, NULL, OPT_EPSL},
    {"capacitance", required_argument, NULL, OPT_CAP},
    {"precision", required_argument, NULL, OPT_PREC},
    {"points", required_argument, NULL, OPT_POINTS},
    {"format", required_argument, NULL, OPT_FORMAT},
    {"output", required_argument, NULL, OPT_OUTPUT},
    {"plot", required_argument, NULL, OPT_PLOT},
    {"quiet", no_argument, NULL, 'q'},
    {"help", no_argument, NULL, 'h'},
    {NULL, 0, NULL, 0},
};

/* An override given on the command line: which fibre field, and its text (parsed after the design). */
typedef struct {
    const char *text[OPT_EPSL - OPT_WIDTH + 1];
} overrides;

static double *override_field(hasel_fibre *f, int opt)
{
    switch (opt) {
    case OPT_WIDTH: return &f->width;
    case OPT_ALPHA0: return &f->alpha0;
    case OPT_THICKNESS: return &f->thickness;
    case OPT_VOLTAGE: return &f->voltage;
    case OPT_LP: return &f->pouch_length;
    case OPT_LE: return &f->electrode_length;
    case OPT_EPSF: return &f->eps_film;
    default: return &f->eps_liquid;
    }
}

static int usage_error(const char *fmt, const char *arg)
{
    fputs("haselsim: curve: ", stderr);
    fprintf(stderr, fmt, arg);
    fputs(" (try 'haselsim curve --help')\n", stderr);
    return HASEL_EXIT_USAGE;
}

typedef struct {
    const char *design, *output, *plot, *format;
    const hasel_capacitance_type *model;
    int precision, quiet;
    long points;
    overrides ov;
} curve_args;

static int parse_args(int argc, char **argv, curve_args *a, int *done)
{
    *done = 0;
    opterr = 0; /* our own one-line messages */
    optind = 1;
    int opt;
    while ((opt = getopt_long(argc, argv, ":hq", curve_options, NULL)) != -1) {
        switch (opt) {
        case 'h': fputs(curve_usage, stdout); *done = 1; return HASEL_EXIT_OK;
        case 'q': a->quiet = 1; break;
        case OPT_DESIGN: a->design = optarg; break;
        case OPT_OUTPUT: a->output = optarg; break;
        case OPT_PLOT: a->plot = optarg; break;
        case OPT_FORMAT:
            if (strcmp(optarg, "csv") != 0 && strcmp(optarg, "json") != 0)
                return usage_error("--format '%s': expected csv or json", optarg);
            a->format = optarg;
            break;
        case OPT_CAP:
            a->model = hasel_capacitance_find(optarg);
            if (a->model == NULL) return usage_error("--capacitance '%s': expected parallel-plate or elliptic", optarg);
            break;
        case OPT_PREC:
            if (strcmp(optarg, "double") == 0) a->precision = HASEL_PREC_DOUBLE;
            else if (strcmp(optarg, "single") == 0) a->precision = HASEL_PREC_SINGLE;
            else if (strcmp(optarg, "approx") == 0) a->precision = HASEL_PREC_APPROX;
            else return usage_error("--precision '%s': expected double, single or approx", optarg);
            break;
        case OPT_POINTS: {
            char *end = NULL;
            long n = strtol(optarg, &end, 10);
            if (end == optarg || *end != '\0' || n < 2 || n > 1000000)
                return usage_error("--points '%s': expected a whole number from 2 to 1000000", optarg);
            a->points = n;
            break;
        }
        case ':': return usage_error("option '%s' needs a value", argv[optind - 1]);
        case '?': return usage_error("unknown option '%s'", argv[optind - 1]);
        default:
            if (opt >= OPT_WIDTH && opt <= OPT_EPSL) a->ov.text[opt - OPT_WIDTH] = optarg;
            break;
        }
    }
    if (optind < argc) return usage_error("unexpected argument '%s'", argv[optind]);
    return HASEL_EXIT_OK;
}

static int build_pouch(const curve_args *a, hasel_pouch *p, hasel_error *err)
{
    hasel_fibre f = hasel_fibre_default();
    if (a->design != NULL) {
        hasel_design d;
        int s = hasel_design_load(a->design, &d, err);
        if (s != HASEL_OK) return s;
        f = d.fibre;
    }
    /* The same ranges as the design and scene keys (scene/modelfile.c): the model's validity. */
    static const struct { const char *name; double lo; int lo_open; double hi; } range[] = {
        {"--width", 0.0, 1, 10.0},           {"--alpha0", 0.0, 1, 1.5707963267948966},
        {"--thickness", 1e-7, 0, 1e-2},       {"--voltage", 0.0, 0, 1e6},
        {"--pouch-length", 0.0, 1, 10.0},    {"--electrode-length", 0.0, 1, 10.0},
        {"--film-permittivity", 1.0, 0, 1e4}, {"--liquid-permittivity", 1.0, 0, 1e4},
    };
    for (int o = OPT_WIDTH; o <= OPT_EPSL; ++o) {
        const char *text = a->ov.text[o - OPT_WIDTH];
        if (text == NULL) continue;
        const int i = o - OPT_WIDTH;
        int s = hasel_units_parse_range(text, range[i].name, range[i].lo, range[i].lo_open, range[i].hi,
                                        override_field(&f, o), err);
        if (s != HASEL_OK) return s;
    }
    return hasel_pouch_init(p, &f, err);
}

static int write_result(const curve_args *a, const hasel_curve *c, const hasel_curve_summary *s,
                        const hasel_pouch *p, hasel_error *err)
{
    char *json = NULL;
    int st = HASEL_OK;
    if (strcmp(a->format, "json") == 0) st = hasel_report_curve_json(c, s, p, &json, err);
    if (st != HASEL_OK) return st;
    hasel_outfile out;
    st = hasel_outfile_open(&out, a->output ? a->output : "-", err);
    if (st == HASEL_OK) {
        if (json != NULL) {
            if (fputs(json, out.fp) < 0 || fputc('\n', out.fp) < 0)
                st = hasel_error_set(err, HASEL_EIO, "writing the JSON failed");
        } else {
            st = hasel_report_curve_csv(out.fp, c, err);
        }
        if (st == HASEL_OK) st = hasel_outfile_commit(&out, err);
        else hasel_outfile_abort(&out);
    }
    free(json);
    return st;
}

int hasel_cli_curve(int argc, char **argv)
{
    curve_args a = {.format = "csv", .model = &hasel_capacitance_elliptic, .points = 101};
    int done = 0;
    int rc = parse_args(argc, argv, &a, &done);
    if (rc != HASEL_EXIT_OK || done) return rc;

    hasel_error err = {0};
    hasel_pouch p;
    if (build_pouch(&a, &p, &err) != HASEL_OK) return hasel_cli_fail(&err);
    hasel_curve *c = hasel_curve_alloc((size_t)a.points);
    if (c == NULL) {
        hasel_error_set(&err, HASEL_ENOMEM, "cannot allocate a curve of %ld points", a.points);
        return hasel_cli_fail(&err);
    }
    hasel_curve_summary s;
    int st = hasel_curve_compute(c, &s, &p, a.model, a.precision, &err);
    /* The plot first: gnuplot is the likelier failure, and then no result file is left behind. */
    if (st == HASEL_OK && a.plot != NULL) st = hasel_report_curve_plot(c, &s, a.plot, &err);
    if (st == HASEL_OK) st = write_result(&a, c, &s, &p, &err);
    if (st == HASEL_OK && a.output != NULL && !a.quiet) hasel_report_curve_text(stdout, &s, &p);
    hasel_curve_free(c);
    return st == HASEL_OK ? HASEL_EXIT_OK : hasel_cli_fail(&err);
}
