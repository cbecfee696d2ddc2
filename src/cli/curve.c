/* `haselsim curve`: argument parsing for the quasi-static curve; the work is in analysis/curve.c
 * and report/curve_report.c. Command-line values override the design file. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../analysis/curve.h"
#include "../report/curve_report.h"
#include "../report/outfile.h"
#include "../report/spice_export.h"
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
    "  --points N                  number of states, >= 2 (default 101; 201 table nodes with spice)\n"
    "  --format csv|json|spice     output format (default csv); spice: a subcircuit whose charge\n"
    "                              follows the quasi-static Q(V) under --load, |V| from 0 to\n"
    "                              --voltage, --points nodes along the stroke (docs/spice-export.md)\n"
    "  --load F                    with --format spice: the constant load force, N (> 0; required)\n"
    "  --subckt NAME               with --format spice: subcircuit name (default hasel_fibre)\n"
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
    OPT_CAP, OPT_PREC, OPT_POINTS, OPT_FORMAT, OPT_OUTPUT, OPT_PLOT, OPT_LOAD, OPT_SUBCKT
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
    {"load", required_argument, NULL, OPT_LOAD},
    {"subckt", required_argument, NULL, OPT_SUBCKT},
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
    const char *design, *output, *plot, *format, *load, *subckt;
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
        case OPT_LOAD: a->load = optarg; break;
        case OPT_SUBCKT: a->subckt = optarg; break;
        case OPT_FORMAT:
            if (strcmp(optarg, "csv") != 0 && strcmp(optarg, "json") != 0 && strcmp(optarg, "spice") != 0)
                return usage_error("--format '%s': expected csv, json or spice", optarg);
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
    /* An option that would have no effect is refused, not ignored. */
    const int spice = strcmp(a->format, "spice") == 0;
    if (!spice && a->load != NULL) return usage_error("--load '%s' needs --format spice", a->load);
    if (!spice && a->subckt != NULL) return usage_error("--subckt '%s' needs --format spice", a->subckt);
    /* Beyond this the library only costs load time (10000 nodes: 1.7 MB, 3.4 s in ngspice). */
    if (spice && a->points > 10000) {
        char text[32];
        snprintf(text, sizeof text, "%ld", a->points);
        return usage_error("--points '%s': at most 10000 table nodes with --format spice", text);
    }
    if (spice && a->load == NULL)
        return usage_error("%s needs --load F (the constant load force, N): the quasi-static Q(V) depends on it",
                           "--format spice");
    return HASEL_EXIT_OK;
}

static int build_pouch(const curve_args *a, hasel_pouch *p, char design_name[64], hasel_error *err)
{
    hasel_fibre f = hasel_fibre_default();
    design_name[0] = '\0';
    if (a->design != NULL) {
        hasel_design d;
        int s = hasel_design_load(a->design, &d, err);
        if (s != HASEL_OK) return s;
        f = d.fibre;
        memcpy(design_name, d.name, sizeof d.name);
        design_name[63] = '\0';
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

static const char *precision_name(int precision)
{
    return precision == HASEL_PREC_SINGLE ? "single" : precision == HASEL_PREC_APPROX ? "approx" : "double";
}

/* The command line as one string for the header of a generated file (sanitised there). */
static void join_args(int argc, char **argv, char *buf, size_t size)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < argc && used + 1 < size; ++i) {
        int n = snprintf(buf + used, size - used, "%s%s", i ? " " : "haselsim ", argv[i]);
        if (n < 0) break;
        used += (size_t)n;
    }
    if (used + 1 >= size && size > 4) memcpy(buf + size - 4, "...", 4);
}

/* --format spice, before anything is written: the load, the name and the Q(V) table under the load. */
static int spice_table(const curve_args *a, const hasel_pouch *p, hasel_spice_table **table, hasel_error *err)
{
    double load;
    int st = hasel_units_parse_range(a->load, "--load", 0.0, 1, 1e6, &load, err);
    if (st == HASEL_OK) st = hasel_spice_name_check(a->subckt ? a->subckt : "hasel_fibre", err);
    if (st != HASEL_OK) return st;
    if (!(p->fibre.voltage > 0.0))
        return hasel_error_set(err, HASEL_ERANGE, "--voltage 0: the table's upper end must be positive");
    *table = hasel_spice_table_alloc((size_t)a->points);
    if (*table == NULL)
        return hasel_error_set(err, HASEL_ENOMEM, "cannot allocate a table of %ld points", a->points);
    return hasel_spice_table_compute(*table, p, a->model, a->precision, load, p->fibre.voltage, err);
}

/* Writes the subcircuit library (atomically) and, with --output, a short summary. */
static int write_spice(const curve_args *a, const hasel_spice_table *t, const hasel_pouch *p,
                       const char *design_name, const char *command, hasel_error *err)
{
    const char *name = a->subckt ? a->subckt : "hasel_fibre";
    const hasel_spice_meta m = {.subckt = name, .generator = "haselsim " HASEL_VERSION, .command = command,
                                .design_file = a->design, .design_name = design_name, .model = a->model->name,
                                .precision = precision_name(a->precision)};
    hasel_outfile out;
    int st = hasel_outfile_open(&out, a->output ? a->output : "-", err);
    if (st == HASEL_OK) {
        st = hasel_spice_write(out.fp, t, p, &m, err);
        if (st == HASEL_OK) st = hasel_outfile_commit(&out, err);
        else hasel_outfile_abort(&out);
    }
    if (st == HASEL_OK && a->output != NULL && !a->quiet) {
        const size_t last = t->n - 1;
        printf("%s: %s and %s_strain, |V| 0 to %.6g V under %.6g N, %zu nodes\n", a->output, name, name, t->vmax,
               t->load, t->n);
        printf("  C at rest %.5g pF (to %.6g V), at %.6g V %.5g pF, strain %.4g %%\n", 1e12 * t->capacitance[0],
               fmin(t->onset, t->vmax), t->vmax, 1e12 * t->capacitance[last], 100.0 * t->strain[last]);
        printf("  interpolation error at midpoints: charge %.2g, strain %.2g of its end value\n", t->err_charge,
               t->err_strain);
    }
    return st;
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
    curve_args a = {.format = "csv", .model = &hasel_capacitance_elliptic};
    int done = 0;
    int rc = parse_args(argc, argv, &a, &done);
    if (rc != HASEL_EXIT_OK || done) return rc;
    /* A table's nodes: 201 keep its charge within ~3e-5 of the model (docs/spice-export.md). */
    if (a.points == 0) a.points = strcmp(a.format, "spice") == 0 ? 201 : 101;

    hasel_error err = {0};
    hasel_pouch p;
    char design_name[64];
    if (build_pouch(&a, &p, design_name, &err) != HASEL_OK) return hasel_cli_fail(&err);
    hasel_curve *c = hasel_curve_alloc((size_t)a.points);
    if (c == NULL) {
        hasel_error_set(&err, HASEL_ENOMEM, "cannot allocate a curve of %ld points", a.points);
        return hasel_cli_fail(&err);
    }
    hasel_curve_summary s;
    int st = hasel_curve_compute(c, &s, &p, a.model, a.precision, &err);
    const int spice = strcmp(a.format, "spice") == 0;
    hasel_spice_table *t = NULL;
    if (st == HASEL_OK && spice) st = spice_table(&a, &p, &t, &err);
    /* The plot first: gnuplot is the likelier failure, and then no result file is left behind. */
    if (st == HASEL_OK && a.plot != NULL) st = hasel_report_curve_plot(c, &s, a.plot, &err);
    if (spice) {
        char command[1024];
        join_args(argc, argv, command, sizeof command);
        if (st == HASEL_OK) st = write_spice(&a, t, &p, design_name, command, &err);
        hasel_spice_table_free(t);
    } else {
        if (st == HASEL_OK) st = write_result(&a, c, &s, &p, &err);
        if (st == HASEL_OK && a.output != NULL && !a.quiet) hasel_report_curve_text(stdout, &s, &p);
    }
    hasel_curve_free(c);
    return st == HASEL_OK ? HASEL_EXIT_OK : hasel_cli_fail(&err);
}
