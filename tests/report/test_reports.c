/* The report writers (src/report, the *_report.c files) against the data handed to them: every
 * CSV column of a dimensional quantity names its unit, each row parses back to the values given
 * (within the digits the writer prints), negative zeros and unknown values are written as
 * documented, JSON carries user text escaped (parsed back by cJSON to the very string), and
 * result files appear whole or not at all (outfile). The reference is the input: curves and
 * points built here from closed forms, not from the analyses. The run and co-simulation
 * summaries' key names are being reworked elsewhere and are not tested here. */
#include "testutil.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "analysis/bundle.h"
#include "analysis/curve.h"
#include "analysis/freqresp.h"
#include "analysis/optimize.h"
#include "analysis/severity.h"
#include "analysis/sweep.h"
#include "report/curve_report.h"
#include "report/freqresp_report.h"
#include "report/muscle_report.h"
#include "report/optimize_report.h"
#include "report/outfile.h"
#include "report/severity_report.h"
#include "report/sweep_report.h"
#include "scene/scene.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define MAX_COLUMNS 32
#define MAX_ROWS 64

/* A CSV read back: header names and the rows' fields as text and as numbers (NAN when empty). */
typedef struct {
    size_t columns, rows;
    char name[MAX_COLUMNS][48];
    char field[MAX_ROWS][MAX_COLUMNS][40];
    double value[MAX_ROWS][MAX_COLUMNS];
} csv;

static void csv_parse(const char *text, csv *c)
{
    memset(c, 0, sizeof *c);
    const char *line = text;
    for (size_t row = 0; *line != '\0'; ++row) {
        const size_t len = strcspn(line, "\n");
        assert_true(line[len] == '\n'); /* every line ends */
        size_t col = 0;
        for (const char *f = line; f <= line + len; ++col) {
            const size_t flen = strcspn(f, ",\n");
            assert_true(col < MAX_COLUMNS && flen < 40);
            if (row == 0) {
                memcpy(c->name[col], f, flen);
            } else {
                assert_true(row - 1 < MAX_ROWS);
                char *fld = c->field[row - 1][col];
                memcpy(fld, f, flen);
                char *end = NULL;
                c->value[row - 1][col] = flen == 0 ? NAN : strtod(fld, &end);
                if (flen > 0) assert_true(*end == '\0'); /* a number, nothing else */
            }
            f += flen + 1;
        }
        if (row == 0) c->columns = col;
        else {
            assert_int_equal(col, c->columns); /* as many fields as columns */
            c->rows = row;
        }
        line += len + 1;
    }
}

/* What a writer wrote into a memory stream, NUL-terminated (caller frees). */
typedef int (*writer_fn)(FILE *fp, const void *a, const void *b, hasel_error *err);

static char *written(writer_fn fn, const void *a, const void *b)
{
    char *buf = NULL;
    size_t size = 0;
    FILE *fp = open_memstream(&buf, &size);
    assert_non_null(fp);
    hasel_error err = {0};
    assert_int_equal(fn(fp, a, b, &err), HASEL_OK);
    assert_int_equal(fclose(fp), 0);
    return buf;
}

/* SI units as the column suffixes write them (after the last '_', or the last two for a ratio). */
static int has_unit(const char *name)
{
    static const char *const units[] = {"_N", "_m", "_s", "_Hz", "_J", "_V", "_A", "_W", "_F", "_rad", "_deg",
                                        "_dB", "_var", "_kg", "_Pa", "_m_s", "_F_rad"};
    const size_t n = strlen(name);
    for (size_t i = 0; i < sizeof units / sizeof units[0]; ++i) {
        const size_t u = strlen(units[i]);
        if (n > u && strcmp(name + n - u, units[i]) == 0) return 1;
    }
    return 0;
}

/* Every column names its unit, or is one of the writer's dimensionless quantities. */
static void check_units(const csv *c, const char *const *dimensionless)
{
    for (size_t k = 0; k < c->columns; ++k) {
        int ok = has_unit(c->name[k]);
        for (size_t j = 0; !ok && dimensionless[j] != NULL; ++j) ok = strcmp(c->name[k], dimensionless[j]) == 0;
        if (!ok) print_error("column '%s' has no unit and is not a known dimensionless quantity\n", c->name[k]);
        assert_true(ok);
    }
}

static size_t column(const csv *c, const char *name)
{
    for (size_t k = 0; k < c->columns; ++k)
        if (strcmp(c->name[k], name) == 0) return k;
    print_error("no column '%s'\n", name);
    fail();
    return 0;
}

/* ---- curve ---- */

static int curve_writer(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    (void)b;
    return hasel_report_curve_csv(fp, a, err);
}

static void test_curve_csv(void **state)
{
    (void)state;
    /* A curve made of closed forms: alpha from 0.4 to 1.4 rad, strain 1 - sin a / a scaled, a force
     * falling through zero (a negative zero at the crossing), capacitance ~ 1 / (1 - a / 2). */
    const size_t n = 11;
    hasel_curve *cv = hasel_curve_alloc(n);
    assert_non_null(cv);
    for (size_t i = 0; i < n; ++i) {
        const double a = 0.4 + 0.1 * (double)i;
        cv->alpha[i] = a;
        cv->zipped_length[i] = 1e-2 * (a - 0.4);
        cv->strain[i] = 1.0 - sin(a) / a * (0.4 / sin(0.4));
        cv->force[i] = i == 5 ? -0.0 : 12.5 * (0.9 - a);
        cv->capacitance[i] = 2.2e-10 / (1.0 - a / 2.0);
        cv->force_kellaris[i] = 14.0 * cos(a) * cos(a);
        cv->length[i] = 0.02 * (1.0 - cv->strain[i]);
        cv->dcapacitance[i] = 1.1e-10 / ((1.0 - a / 2.0) * (1.0 - a / 2.0));
    }
    char *text = written(curve_writer, cv, NULL);
    assert_null(strstr(text, "-0,")); /* the negative zero is written as 0 */
    csv c;
    csv_parse(text, &c);
    static const char *const dimensionless[] = {"strain", NULL};
    check_units(&c, dimensionless);
    assert_int_equal(c.columns, 8);
    assert_int_equal(c.rows, n);
    /* The documented order (curve_report.h: the first six are fixed). */
    static const char *const order[] = {"alpha_rad", "zipped_length_m", "strain", "force_N", "capacitance_F",
                                        "force_kellaris_N"};
    for (size_t k = 0; k < 6; ++k) assert_string_equal(c.name[k], order[k]);
    for (size_t i = 0; i < n; ++i) {
        const double *x[] = {cv->alpha, cv->zipped_length, cv->strain, cv->force, cv->capacitance,
                             cv->force_kellaris, cv->length, cv->dcapacitance};
        for (size_t k = 0; k < 8; ++k) assert_close(c.value[i][k], x[k][i], 1e-9, 1e-300); /* %.10g */
    }
    free(text);
    hasel_curve_free(cv);
}

/* ---- sweep ---- */

static int sweep_writer(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    return hasel_report_sweep_csv(fp, a, b, err);
}

static void test_sweep_csv(void **state)
{
    (void)state;
    hasel_scene *s = malloc(sizeof *s);
    hasel_sweep_result *r = calloc(1, sizeof *r);
    assert_true(s != NULL && r != NULL);
    hasel_scene_defaults(s);
    s->sweep_parameter = HASEL_SWEEP_LOAD_FORCE;
    s->sweep_record = HASEL_RECORD_RINGDOWN;
    /* Three points: a clean ring, one decaying by impacts (no damping ratio), one that did not ring. */
    r->n = 3;
    for (size_t i = 0; i < r->n; ++i) {
        hasel_sweep_point *p = &r->points[i];
        p->value = 0.5 * (double)(i + 1);
        p->load_force = p->value;
        p->static_strain = 0.1 / (double)(i + 1);
        p->balance_error_rel = 1e-9 * (double)(i + 1);
        p->steps = 1000 + (long)i;
        p->ring_ok = i < 2;
        p->ring = (hasel_ringdown){.frequency_fft = 116.25 + i, .frequency_peaks = 116.5 + i,
                                   .damping_ratio = 0.0125 * (double)(i + 1), .log_decrement = 0.0785 * (double)(i + 1)};
        p->ring_impacts = i == 1 ? 3 : 0;
        p->impact_loss = i == 1 ? 1.5e-3 : 0.0;
        p->damping_loss = 2.5e-3;
    }
    char *text = written(sweep_writer, s, r);
    csv c;
    csv_parse(text, &c);
    static const char *const dimensionless[] = {"static_strain", "reference_reached", "damping_ratio", "ringdown_ok",
                                                "balance_error_rel", "steps", "rhs_evals", "strain_error_l2",
                                                "force_error_l2", "log_decrement", "impacts", "velocity_strain",
                                                "lens_mode_damping_ratio", NULL};
    check_units(&c, dimensionless);
    assert_string_equal(c.name[0], "sweep_load_force_N");
    assert_int_equal(c.rows, 3);
    const size_t zeta = column(&c, "damping_ratio"), ok = column(&c, "ringdown_ok"), ffft = column(&c, "frequency_fft_Hz");
    for (size_t i = 0; i < r->n; ++i) {
        const hasel_sweep_point *p = &r->points[i];
        assert_close(c.value[i][0], p->value, 1e-9, 0.0);
        assert_close(c.value[i][column(&c, "load_force_N")], p->load_force, 1e-9, 0.0);
        assert_close(c.value[i][column(&c, "static_strain")], p->static_strain, 1e-9, 0.0);
        assert_close(c.value[i][column(&c, "steps")], (double)p->steps, 0.0, 0.0);
        assert_close(c.value[i][column(&c, "balance_error_rel")], p->balance_error_rel, 1e-2, 0.0); /* %.3g */
        assert_close(c.value[i][column(&c, "impacts")], (double)p->ring_impacts, 0.0, 0.0);
        assert_close(c.value[i][ok], p->ring_ok, 0.0, 0.0);
    }
    /* Row 1: the ring's figures to the 6 digits printed; row 2: impacts, so no damping ratio (an
     * empty field), its log decrement kept; row 3: no ring, so none of the ring's figures (empty). */
    assert_close(c.value[0][zeta], 0.0125, 1e-5, 0.0);
    assert_close(c.value[0][ffft], 116.25, 1e-5, 0.0);
    assert_close(c.value[0][column(&c, "frequency_peaks_Hz")], 116.5, 1e-5, 0.0);
    assert_close(c.value[0][column(&c, "log_decrement")], 0.0785, 1e-5, 0.0);
    assert_string_equal(c.field[1][zeta], "");
    assert_close(c.value[1][column(&c, "log_decrement")], 0.157, 1e-5, 0.0);
    assert_close(c.value[1][column(&c, "impact_loss_J")], 1.5e-3, 1e-5, 0.0);
    assert_string_equal(c.field[2][zeta], "");
    assert_string_equal(c.field[2][ffft], "");
    assert_string_equal(c.field[2][column(&c, "log_decrement")], "");
    free(text);
    free(r);
    free(s);
}

/* ---- frequency response ---- */

static int freqresp_writer(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    return hasel_report_freqresp_csv(fp, a, b, err);
}

static void test_freqresp_csv(void **state)
{
    (void)state;
    hasel_scene *s = malloc(sizeof *s);
    hasel_freqresp_result *r = calloc(1, sizeof *r);
    assert_true(s != NULL && r != NULL);
    hasel_scene_defaults(s);
    s->amplitude = 100.0;
    r->dc_gain = 2e-7; /* m/V: 20 um of stroke for the 100 V amplitude at DC */
    /* A first-order low pass, |X| = A H0 / sqrt(1 + (f / 10 Hz)^2), phase -atan(f / 10 Hz). */
    r->n = 4;
    const double f[] = {1.0, 10.0, 30.0, 100.0};
    for (size_t k = 0; k < r->n; ++k) {
        hasel_freqresp_point *p = &r->points[k];
        p->frequency = f[k];
        p->stroke_amplitude = 100.0 * 2e-7 / sqrt(1.0 + (f[k] / 10.0) * (f[k] / 10.0));
        p->stroke_phase = -atan(f[k] / 10.0);
        p->current_amplitude = 1e-6 * f[k];
        p->current_phase = M_PI / 2.0;
        p->mean_strain = 0.05;
        p->periods = 3 + (int)k;
    }
    char *text = written(freqresp_writer, s, r);
    csv c;
    csv_parse(text, &c);
    static const char *const dimensionless[] = {"deviation", "mean_strain", "h2", "h3", "h4", "h5", "thd", "periods",
                                                "period_change", NULL};
    check_units(&c, dimensionless);
    for (size_t k = 0; k < r->n; ++k) {
        const double x = f[k] / 10.0;
        assert_close(c.value[k][column(&c, "frequency_Hz")], f[k], 1e-8, 0.0);
        assert_close(c.value[k][column(&c, "stroke_amplitude_m")], r->points[k].stroke_amplitude, 1e-8, 0.0);
        /* The gain in dB against the DC gain, and the phase in degrees: closed forms of the low pass. */
        assert_close(c.value[k][column(&c, "gain_dB")], -10.0 * log10(1.0 + x * x), 1e-5, 1e-5);
        assert_close(c.value[k][column(&c, "stroke_phase_deg")], -atan(x) * 180.0 / M_PI, 1e-5, 0.0);
        assert_close(c.value[k][column(&c, "current_phase_deg")], 90.0, 1e-5, 0.0);
        assert_close(c.value[k][column(&c, "periods")], 3.0 + (double)k, 0.0, 0.0);
    }
    free(text);
    free(r);
    free(s);
}

/* ---- muscle ---- */

static int muscle_writer(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    (void)b;
    return hasel_report_muscle_csv(fp, a, err);
}

static void test_muscle_csv(void **state)
{
    (void)state;
    hasel_muscle_result *r = calloc(1, sizeof *r);
    assert_non_null(r);
    /* A linear force-length, F = 800 N (1 - s / 0.2); the human fit unknown (NaN) below 5 %. */
    r->npoints = 9;
    r->rest_length = 0.16;
    for (size_t k = 0; k < r->npoints; ++k) {
        const double sk = 0.025 * (double)k;
        r->strain[k] = sk;
        r->force[k] = 800.0 * (1.0 - sk / 0.2);
        r->nominal[k] = 820.0 * (1.0 - sk / 0.2);
        r->human[k] = sk < 0.05 ? NAN : 700.0 * (1.0 - sk / 0.25);
    }
    char *text = written(muscle_writer, r, NULL);
    csv c;
    csv_parse(text, &c);
    static const char *const dimensionless[] = {"strain", NULL};
    check_units(&c, dimensionless);
    assert_int_equal(c.rows, r->npoints);
    for (size_t k = 0; k < r->npoints; ++k) {
        assert_close(c.value[k][column(&c, "strain")], r->strain[k], 1e-9, 1e-300);
        /* The displacement is strain x rest length: 0.16 m x s. */
        assert_close(c.value[k][column(&c, "displacement_m")], 0.16 * r->strain[k], 1e-9, 1e-300);
        assert_close(c.value[k][column(&c, "force_N")], r->force[k], 1e-9, 1e-300);
        assert_close(c.value[k][column(&c, "nominal_force_N")], r->nominal[k], 1e-9, 1e-300);
        const size_t h = column(&c, "human_force_N");
        if (isnan(r->human[k])) assert_string_equal(c.field[k][h], ""); /* unknown: an empty field */
        else assert_close(c.value[k][h], r->human[k], 1e-9, 0.0);
    }
    free(text);
    free(r);
}

/* ---- optimisation history ---- */

static int history_writer(FILE *fp, const void *a, const void *b, hasel_error *err)
{
    (void)b;
    return hasel_report_optimize_history_csv(fp, a, err);
}

static void test_optimize_history_csv(void **state)
{
    (void)state;
    /* Four generations of a search whose costs halve each generation: %.17g gives them back bit for bit. */
    hasel_optimize_generation h[4];
    memset(h, 0, sizeof h);
    for (size_t g = 0; g < 4; ++g) {
        h[g].generation = g;
        h[g].evaluations = 12 + 24 * g;
        h[g].best_cost = -0.1 / (double)(1u << g);
        h[g].median_cost = 0.3 / 3.0 / (double)(g + 1);
        h[g].worst_cost = 1.0 / 7.0;
        h[g].feasible = g;
        h[g].best.terms.violation = g == 0 ? 0.25 : 0.0;
        const double d[4] = {80e-3, 0.4 + 0.01 * (double)g, 20e-6, 7600.0 - 100.0 * (double)g};
        memcpy(h[g].best.design, d, sizeof d);
    }
    hasel_optimize_result r = {.mu = 12, .generations = 3, .history = h};
    char *text = written(history_writer, &r, NULL);
    csv c;
    csv_parse(text, &c);
    static const char *const dimensionless[] = {"generation", "evaluations", "best_cost", "median_cost", "worst_cost",
                                                "feasible_parents", "best_violation", NULL};
    check_units(&c, dimensionless);
    assert_int_equal(c.rows, 4);
    for (size_t g = 0; g < 4; ++g) {
        const double want[] = {(double)g, (double)h[g].evaluations, h[g].best_cost, h[g].median_cost, h[g].worst_cost,
                               (double)g, h[g].best.terms.violation, h[g].best.design[0], h[g].best.design[1],
                               h[g].best.design[2], h[g].best.design[3]};
        assert_int_equal(c.columns, sizeof want / sizeof want[0]);
        for (size_t k = 0; k < c.columns; ++k) assert_true(c.value[g][k] == want[k]);
    }
    free(text);
}

/* ---- severity: user text in JSON ---- */

static void test_severity_json_escapes(void **state)
{
    (void)state;
    hasel_scene *s = malloc(sizeof *s);
    hasel_severity_result *r = calloc(1, sizeof *r);
    assert_true(s != NULL && r != NULL);
    hasel_scene_defaults(s);
    /* Quotes, a backslash, a tab, JSON's own punctuation and UTF-8 in the user's names. */
    const char *const name = "pouch \"A\\B\"\t{x: [1]} \xce\xb1 = 0.4";
    const char *const design = "design </script> 'q' \\n";
    snprintf(s->name, sizeof s->name, "%s", name);
    snprintf(s->design.name, sizeof s->design.name, "%s", design);
    r->nmodes = 1;
    r->modes[0] = (hasel_severity_mode){.category = "geometry", .id = "excess_liquid", .title = "t", .status = 0,
                                        .rank = 1, .effect = "e", .cause = "c", .action = "a"};
    snprintf(r->modes[0].finding, sizeof r->modes[0].finding, "found \"%s\"", name);
    r->blocked_force = 12.5;
    r->balance_error_rel = NAN; /* unknown: null */
    char *text = NULL;
    hasel_error err = {0};
    assert_int_equal(hasel_report_severity_json(s, r, &text, &err), HASEL_OK);
    cJSON *root = cJSON_Parse(text);
    assert_non_null(root);
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(root, "scene")->valuestring, name);
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(root, "design")->valuestring, design);
    const cJSON *mode = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(root, "modes"), 0);
    char want[400];
    snprintf(want, sizeof want, "found \"%s\"", name);
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(mode, "finding")->valuestring, want);
    const cJSON *sim = cJSON_GetObjectItemCaseSensitive(root, "simulated");
    assert_close(cJSON_GetObjectItemCaseSensitive(sim, "blocked_force_N")->valuedouble, 12.5, 0.0, 0.0);
    assert_true(cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(sim, "balance_error_rel")));
    cJSON_Delete(root);
    free(text);
    free(r);
    free(s);
}

/* ---- atomic result files ---- */

static int exists(const char *path)
{
    struct stat st;
    return lstat(path, &st) == 0;
}

static size_t entries(const char *dir)
{
    char cmd[256];
    snprintf(cmd, sizeof cmd, "ls -A '%s' | wc -l", dir);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t n = 0;
    assert_int_equal(fscanf(p, "%zu", &n), 1);
    pclose(p);
    return n;
}

static void test_outfile_atomic(void **state)
{
    (void)state;
    char dir[] = "/tmp/hasel-reports-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[128];
    snprintf(path, sizeof path, "%s/curve.csv", dir);
    hasel_curve *cv = hasel_curve_alloc(3);
    assert_non_null(cv);
    for (size_t i = 0; i < 3; ++i) {
        cv->alpha[i] = 0.5 + 0.1 * (double)i;
        cv->zipped_length[i] = cv->strain[i] = cv->force[i] = cv->capacitance[i] = 0.0;
        cv->force_kellaris[i] = cv->length[i] = cv->dcapacitance[i] = 0.0;
    }
    hasel_error err = {0};
    /* Written, then abandoned (a writer's error): nothing at the path, no temporary left. */
    hasel_outfile o;
    assert_int_equal(hasel_outfile_open(&o, path, &err), HASEL_OK);
    assert_int_equal(hasel_report_curve_csv(o.fp, cv, &err), HASEL_OK);
    assert_true(exists(o.tmp) && !exists(path));
    hasel_outfile_abort(&o);
    assert_false(exists(path));
    assert_int_equal(entries(dir), 0);
    /* An old result stays whole until the new one is complete, then is replaced at once. */
    assert_int_equal(hasel_outfile_write_text(path, "old\n", &err), HASEL_OK);
    assert_int_equal(hasel_outfile_open(&o, path, &err), HASEL_OK);
    assert_int_equal(hasel_report_curve_csv(o.fp, cv, &err), HASEL_OK);
    FILE *fp = fopen(path, "r");
    char line[64] = "";
    assert_non_null(fgets(line, sizeof line, fp));
    fclose(fp);
    assert_string_equal(line, "old\n");
    assert_int_equal(hasel_outfile_commit(&o, &err), HASEL_OK);
    fp = fopen(path, "r");
    assert_non_null(fgets(line, sizeof line, fp));
    fclose(fp);
    assert_non_null(strstr(line, "alpha_rad,"));
    assert_int_equal(entries(dir), 1);
    /* A commit that cannot rename (the target is a folder): refused, the folder untouched, no
     * temporary left behind. */
    char sub[160];
    snprintf(sub, sizeof sub, "%s/taken", dir);
    assert_int_equal(mkdir(sub, 0700), 0);
    assert_int_equal(hasel_outfile_open(&o, sub, &err), HASEL_OK);
    fputs("x\n", o.fp);
    assert_int_not_equal(hasel_outfile_commit(&o, &err), HASEL_OK);
    struct stat st;
    assert_int_equal(stat(sub, &st), 0);
    assert_true(S_ISDIR(st.st_mode));
    assert_int_equal(entries(dir), 2); /* curve.csv and the folder */
    assert_int_equal(rmdir(sub), 0);
    assert_int_equal(unlink(path), 0);
    assert_int_equal(rmdir(dir), 0);
    hasel_curve_free(cv);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_curve_csv),         cmocka_unit_test(test_sweep_csv),
        cmocka_unit_test(test_freqresp_csv),      cmocka_unit_test(test_muscle_csv),
        cmocka_unit_test(test_optimize_history_csv),
        cmocka_unit_test(test_severity_json_escapes), cmocka_unit_test(test_outfile_atomic),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
