/* The exported fibre's Q(V) table (report/spice_export.c) against the model's own quasi-static
 * state found a different way: a GSL Brent root of F(alpha, V) = P over the whole stroke, at points
 * BETWEEN the table's nodes (midpoints and quarter points of every segment), where the interpolation
 * error is largest. Stated bound (docs/spice-export.md): for the paper's optimum under 1 N with the
 * default 201 nodes, charge within 5e-5 (relative) and strain within 5e-5 of its end value, and never
 * worse than twice the midpoint error the file's header states. Also: the nodes are equilibria, the
 * odd symmetry Q(-V) = -Q(V), the stop and held-at-rest cases, the snap-through refusal, and the
 * written library (numbers, Q= form, user text kept out of SPICE cards). */
#include "testutil.h"

#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include "fibre/force.h"
#include "fibre/geometry.h"
#include "report/spice_export.h"

typedef struct {
    const hasel_pouch *p;
    double v, load;
} eq_args;

static double net_force(double alpha, void *user)
{
    const eq_args *e = user;
    double f = 0.0;
    assert_int_equal(hasel_force_energy(e->p, &hasel_capacitance_elliptic, 0, alpha, e->v, &f, NULL, NULL), HASEL_OK);
    return f - e->load;
}

/* The reference: the loaded quasi-static angle at |V| by Brent's method on [alpha0, alpha_end]. */
static double reference_alpha(const hasel_pouch *p, double v, double load)
{
    eq_args e = {p, v, load};
    gsl_function fn = {net_force, &e};
    if (net_force(p->fibre.alpha0, &e) <= 0.0) return p->fibre.alpha0; /* held at rest */
    if (net_force(p->alpha_end, &e) >= 0.0) return p->alpha_end;       /* held at the stop */
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    gsl_root_fsolver_set(s, &fn, p->fibre.alpha0, p->alpha_end);
    double a = 0.0;
    for (int it = 0; it < 200; ++it) {
        gsl_root_fsolver_iterate(s);
        a = gsl_root_fsolver_root(s);
        if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), 0.0, 1e-15) == GSL_SUCCESS)
            break;
    }
    gsl_root_fsolver_free(s);
    return a;
}

static void reference_state(const hasel_pouch *p, double v, double load, double *charge, double *strain)
{
    const double a = reference_alpha(p, fabs(v), load);
    hasel_capacitance_value cv;
    assert_int_equal(hasel_capacitance_elliptic.eval(p, a, 0, &cv, NULL), HASEL_OK);
    hasel_kinematics k;
    hasel_geometry_eval(p, a, &k);
    *charge = cv.capacitance * v;
    *strain = k.strain;
}

static hasel_spice_table *paper_table(hasel_pouch *p, size_t points, double load, double vmax)
{
    hasel_fibre f = hasel_fibre_default();
    assert_int_equal(hasel_pouch_init(p, &f, NULL), HASEL_OK);
    hasel_spice_table *t = hasel_spice_table_alloc(points);
    assert_non_null(t);
    assert_int_equal(hasel_spice_table_compute(t, p, &hasel_capacitance_elliptic, 0, load, vmax, NULL), HASEL_OK);
    return t;
}

static void test_nodes_are_equilibria(void **state)
{
    (void)state;
    hasel_pouch p;
    hasel_spice_table *t = paper_table(&p, 201, 1.0, 8000.0);
    assert_int_equal(t->n, 202); /* |V| = 0 and 201 stroke nodes; no stop under 1 N */
    assert_true(t->voltage[0] == 0.0 && t->voltage[t->n - 1] == 8000.0);
    /* The range: 17.7 pF at rest, 289 pF at the stop (the model's C at alpha_end). */
    assert_close(t->capacitance[0], 17.7e-12, 3e-3, 0.0);
    hasel_capacitance_value end;
    assert_int_equal(hasel_capacitance_elliptic.eval(&p, p.alpha_end, 0, &end, NULL), HASEL_OK);
    assert_close(end.capacitance, 289e-12, 3e-3, 0.0);
    for (size_t i = 1; i < t->n; ++i) {
        assert_true(t->voltage[i] > t->voltage[i - 1]);
        assert_true(t->capacitance[i] >= t->capacitance[i - 1] && t->capacitance[i] < end.capacitance);
        /* Each stroke node is where the electrostatic force equals the load. */
        double f = 0.0;
        assert_int_equal(hasel_force_energy(&p, &hasel_capacitance_elliptic, 0, t->alpha[i], t->voltage[i], &f,
                                            NULL, NULL), HASEL_OK);
        assert_close(f, 1.0, 1e-9, 0.0);
    }
    /* The onset against Brent on V: F(alpha0, V) = P (F grows as V^2). */
    eq_args e = {&p, 0.0, 1.0};
    double lo = 100.0, hi = 8000.0;
    for (int it = 0; it < 100; ++it) {
        e.v = 0.5 * (lo + hi);
        if (net_force(p.fibre.alpha0, &e) > 0.0) hi = e.v;
        else lo = e.v;
    }
    assert_close(t->onset, 0.5 * (lo + hi), 1e-12, 0.0);
    assert_close(t->voltage[1], t->onset, 0.0, 0.0);
    hasel_spice_table_free(t);
}

static void test_between_nodes(void **state)
{
    (void)state;
    hasel_pouch p;
    hasel_spice_table *t = paper_table(&p, 201, 1.0, 8000.0);
    const double s_top = t->strain[t->n - 1];
    double worst_q = 0.0, worst_s = 0.0;
    for (size_t i = 1; i + 1 < t->n; ++i) {
        for (int j = 1; j <= 3; ++j) {
            const double v = t->voltage[i] + 0.25 * j * (t->voltage[i + 1] - t->voltage[i]);
            double q, s, q_ref, s_ref;
            hasel_spice_table_eval(t, v, &q, &s);
            reference_state(&p, v, 1.0, &q_ref, &s_ref);
            worst_q = fmax(worst_q, fabs(q - q_ref) / q_ref);
            worst_s = fmax(worst_s, fabs(s - s_ref) / s_top);
        }
    }
    print_message("    between nodes: charge %.3g (header: %.3g), strain %.3g of its end value (header: %.3g)\n",
                  worst_q, t->err_charge, worst_s, t->err_strain);
    assert_true(worst_q <= 5e-5 && worst_q <= 2.0 * t->err_charge);
    assert_true(worst_s <= 5e-5 && worst_s <= 2.0 * t->err_strain);
    /* Held at rest below the onset, held at the table's end above vmax (as the written pwl does). */
    double q, s;
    hasel_spice_table_eval(t, 0.5 * t->onset, &q, &s);
    assert_close(q, t->capacitance[0] * 0.5 * t->onset, 1e-15, 0.0);
    assert_true(s == 0.0);
    hasel_spice_table_eval(t, 12000.0, &q, &s);
    assert_close(q, t->capacitance[t->n - 1] * 12000.0, 1e-15, 0.0);
    assert_close(s, s_top, 1e-15, 0.0);
    hasel_spice_table_free(t);
}

static void test_both_polarities(void **state)
{
    (void)state;
    hasel_pouch p;
    hasel_spice_table *t = paper_table(&p, 51, 1.0, 8000.0);
    for (double v = 500.0; v < 9000.0; v += 733.0) {
        double qp, sp, qn, sn, q_ref, s_ref;
        hasel_spice_table_eval(t, v, &qp, &sp);
        hasel_spice_table_eval(t, -v, &qn, &sn);
        assert_true(qn == -qp && sn == sp);
        if (v <= 8000.0) { /* and the model itself is odd: the reference at -V */
            reference_state(&p, -v, 1.0, &q_ref, &s_ref);
            assert_close(qn, q_ref, 1e-3, 0.0);
        }
    }
    hasel_spice_table_free(t);
}

static void test_stop_and_rest(void **state)
{
    (void)state;
    /* The FE validation geometry reaches its electrode stop under a small load. */
    hasel_fibre f = hasel_fibre_default();
    f.width = 120e-3;
    f.alpha0 = 0.2415;
    f.thickness = 18e-6;
    hasel_pouch p;
    assert_int_equal(hasel_pouch_init(&p, &f, NULL), HASEL_OK);
    hasel_spice_table *t = hasel_spice_table_alloc(101);
    assert_int_equal(hasel_spice_table_compute(t, &p, &hasel_capacitance_elliptic, 0, 0.01, 8000.0, NULL), HASEL_OK);
    assert_int_equal(t->n, 103); /* 0, the stroke, and vmax past the stop */
    hasel_capacitance_value end;
    assert_int_equal(hasel_capacitance_elliptic.eval(&p, p.alpha_end, 0, &end, NULL), HASEL_OK);
    assert_close(t->capacitance[t->n - 1], end.capacitance, 1e-12, 0.0);
    /* The stop voltage: F(alpha_end, V) = P, bisected in V. */
    eq_args e = {&p, 0.0, 0.01};
    double lo = 100.0, hi = 8000.0;
    for (int it = 0; it < 100; ++it) {
        e.v = 0.5 * (lo + hi);
        double fe = 0.0;
        assert_int_equal(hasel_force_energy(&p, &hasel_capacitance_elliptic, 0, p.alpha_end, e.v, &fe, NULL, NULL),
                         HASEL_OK);
        if (fe > 0.01) hi = e.v;
        else lo = e.v;
    }
    assert_close(t->stop_voltage, 0.5 * (lo + hi), 1e-9, 0.0);
    double q, s, q_ref, s_ref;
    hasel_spice_table_eval(t, 6000.0, &q, &s);
    reference_state(&p, 6000.0, 0.01, &q_ref, &s_ref);
    assert_close(q, q_ref, 1e-12, 0.0);
    assert_close(s, s_ref, 1e-12, 0.0);
    /* A load the table's voltage cannot lift: held at rest throughout. */
    assert_int_equal(hasel_spice_table_compute(t, &p, &hasel_capacitance_elliptic, 0, 50.0, 1000.0, NULL), HASEL_OK);
    assert_int_equal(t->n, 2);
    assert_true(t->capacitance[1] == t->capacitance[0] && t->strain[1] == 0.0 && t->onset > 1000.0);
    hasel_error err = {0};
    assert_int_equal(hasel_spice_table_compute(t, &p, &hasel_capacitance_elliptic, 0, 0.0, 8000.0, &err), HASEL_ERANGE);
    assert_non_null(strstr(err.message, "load 0 N"));
    hasel_spice_table_free(t);
}

static void test_snap_through_refused(void **state)
{
    (void)state;
    /* With alpha0 = 0.2 the elliptic model's F / V^2 has a local minimum near alpha 0.9445 rad (seen
     * directly below): past it the loaded fibre jumps, and Q(V) would be hysteretic. */
    hasel_fibre f = hasel_fibre_default();
    f.alpha0 = 0.2;
    hasel_pouch p;
    assert_int_equal(hasel_pouch_init(&p, &f, NULL), HASEL_OK);
    double f1 = 0.0, f2 = 0.0;
    assert_int_equal(hasel_force_energy(&p, &hasel_capacitance_elliptic, 0, 0.9445, 1.0, &f1, NULL, NULL), HASEL_OK);
    assert_int_equal(hasel_force_energy(&p, &hasel_capacitance_elliptic, 0, 0.9460, 1.0, &f2, NULL, NULL), HASEL_OK);
    assert_true(f2 > f1);
    hasel_spice_table *t = hasel_spice_table_alloc(51);
    hasel_error err = {0};
    assert_int_equal(hasel_spice_table_compute(t, &p, &hasel_capacitance_elliptic, 0, 1.0, 20000.0, &err),
                     HASEL_EINVAL);
    assert_non_null(strstr(err.message, "snaps through"));
    assert_int_equal(t->n, 0);
    /* Below the voltage that reaches the minimum the table is single-valued and is written. */
    assert_int_equal(hasel_spice_table_compute(t, &p, &hasel_capacitance_elliptic, 0, 1.0, 3000.0, NULL), HASEL_OK);
    assert_true(t->n > 2);
    hasel_spice_table_free(t);
}

/* The numbers of `.func NAME(u) {pwl(u, ...)}` in the first subcircuit, into xs/ys. */
static size_t read_func(const char *text, const char *name, double *xs, double *ys, size_t cap)
{
    char key[64];
    snprintf(key, sizeof key, ".func %s(u) {pwl(u", name);
    const char *s = strstr(text, key);
    assert_non_null(s);
    s += strlen(key);
    size_t n = 0;
    while (n < cap) {
        while (*s == '\n' || *s == '+' || *s == ' ' || *s == ',') ++s;
        if (*s == ')') break;
        char *end;
        xs[n] = strtod(s, &end);
        assert_true(end != s && *end == ',');
        ys[n] = strtod(end + 1, &end);
        s = end;
        ++n;
    }
    return n;
}

static void test_written_library(void **state)
{
    (void)state;
    hasel_pouch p;
    hasel_spice_table *t = paper_table(&p, 21, 1.0, 8000.0);
    char *text = NULL;
    size_t size = 0;
    FILE *fp = open_memstream(&text, &size);
    assert_non_null(fp);
    const hasel_spice_meta m = {.subckt = "hasel_fibre", .generator = "haselsim test",
                                .command = "haselsim curve\n.control\nshell touch pwned\n.endc",
                                .design_file = "x.ini\r\nV1 a 0 1", .design_name = "name\n.include /etc/passwd",
                                .model = "elliptic", .precision = "double"};
    assert_int_equal(hasel_spice_write(fp, t, &p, &m, NULL), HASEL_OK);
    fclose(fp);
    /* Every line is a comment, a continuation, a dot card or one of the subcircuit's elements. */
    int subckts = 0, ends = 0, charge_form = 0;
    for (char *line = text; *line != '\0';) {
        char *nl = strchr(line, '\n');
        assert_non_null(nl);
        *nl = '\0';
        assert_true(strncmp(line, ".control", 8) != 0 && strncmp(line, ".include", 8) != 0 &&
                    strncmp(line, "shell", 5) != 0 && strncmp(line, "V1", 2) != 0);
        assert_true(strchr("*+.CBRX", line[0]) != NULL || line[0] == '\0');
        subckts += strncmp(line, ".subckt ", 8) == 0;
        ends += strncmp(line, ".ends ", 6) == 0;
        charge_form += strcmp(line, "Cf p d Q='v(p,d)*tab_c(abs(v(p,d)))'") == 0;
        *nl = '\n';
        line = nl + 1;
    }
    assert_int_equal(subckts, 2);
    assert_int_equal(ends, 2);
    assert_int_equal(charge_form, 2);
    assert_null(strstr(text, "C='"));
    /* The written nodes are the table's, and a flat guard node holds them beyond vmax. */
    double xs[64], ys[64];
    size_t n = read_func(text, "tab_c", xs, ys, 64);
    assert_int_equal(n, t->n + 1);
    for (size_t i = 0; i < t->n; ++i) {
        assert_close(xs[i], t->voltage[i], 1e-9, 0.0);
        assert_close(ys[i], t->capacitance[i], 1e-9, 0.0);
    }
    assert_close(xs[t->n], 2.0 * t->vmax, 1e-12, 0.0);
    assert_true(ys[t->n] == ys[t->n - 1]);
    n = read_func(text, "tab_s", xs, ys, 64);
    assert_int_equal(n, t->n + 1);
    assert_close(ys[t->n - 1], t->strain[t->n - 1], 1e-9, 0.0);
    free(text);
    hasel_error err = {0};
    assert_int_equal(hasel_spice_name_check("1x", &err), HASEL_EINVAL);
    assert_int_equal(hasel_spice_name_check("a b", NULL), HASEL_EINVAL);
    assert_int_equal(hasel_spice_name_check("x\n.control", NULL), HASEL_EINVAL);
    assert_int_equal(hasel_spice_name_check("hasel_fibre_2", NULL), HASEL_OK);
    hasel_spice_table_free(t);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_nodes_are_equilibria),
        cmocka_unit_test(test_between_nodes),
        cmocka_unit_test(test_both_polarities),
        cmocka_unit_test(test_stop_and_rest),
        cmocka_unit_test(test_snap_through_refused),
        cmocka_unit_test(test_written_library),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
