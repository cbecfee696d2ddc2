/* The cards haselsim reads from a driver netlist (circuit/netlist_cards.c): `.tran` values, `.meas`
 * names, `.param` definitions and `*@range` bounds, found in the netlist, in files it includes
 * (nested includes resolved against the including file's folder) and in the `.lib` section it
 * selects, never in a section it does not; the `.save` cards for the device parameters `.meas`
 * cards read. Text only: the expected values are the numbers written
 * into the test files. */
#include "testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "circuit/netlist.h"

static char dir[64];

static void write_file(const char *name, const char *text)
{
    char path[256];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static hasel_netlist *read_netlist(const char *name)
{
    char path[256];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    hasel_netlist *nl = NULL;
    hasel_error err = {0};
    int st = hasel_netlist_read(path, &nl, &err);
    if (st != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(st, HASEL_OK);
    return nl;
}

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/hasel-cards-XXXXXX");
    if (mkdtemp(dir) == NULL) return -1;
    char sub[96];
    snprintf(sub, sizeof sub, "%s/lib", dir);
    mkdir(sub, 0755);
    /* Outside any section: ngspice reads none of it for `.lib vendor.lib typ`. */
    write_file("lib/vendor.lib", "* vendor library\n.param cout=1\n"
                                 ".lib typ\n.include nested.inc\n" /* next to vendor.lib, not the netlist */
                                 ".param cch=1u\n*@range cch 100n 10u\n.endl typ\n"
                                 ".lib fast\n.param cfast=1n\n.endl fast\n");
    write_file("lib/nested.inc", ".param rch = 2k, rdis=1meg\n"
                                 ".subckt inner a b\n.param rlocal=1\nR1 a b {rlocal}\n.ends inner\n");
    write_file("main.cir", "* title\n"
                           ".include hasel_fibre_standin.lib\n"
                           ".lib lib/vendor.lib typ\n"
                           "*@range rch 1k 10meg\n"
                           "V1 a 0 1\nX1 a 0 hasel_fibre\n"
                           ".tran 10u 150m 0 5u uic\n"
                           ".meas tran Vpeak MAX v(a)\n"
                           ".MEASURE ac gain FIND vdb(a) AT=1k\n"
                           ".end\n");
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    const char *files[] = {"lib/vendor.lib", "lib/nested.inc", "main.cir", "two.cir", "expr.cir", "range.cir", NULL};
    char path[256];
    for (const char **f = files; *f != NULL; ++f) {
        snprintf(path, sizeof path, "%s/%s", dir, *f);
        unlink(path);
    }
    snprintf(path, sizeof path, "%s/lib", dir);
    rmdir(path);
    rmdir(dir);
    return 0;
}

static void test_tran(void **state)
{
    (void)state;
    hasel_netlist *nl = read_netlist("main.cir");
    hasel_netlist_tran t;
    hasel_error err = {0};
    assert_int_equal(hasel_netlist_tran_find(nl, &t, &err), HASEL_OK);
    assert_true(t.present && t.has_tmax);
    assert_close(t.tstep, 10e-6, 1e-15, 0);
    assert_close(t.tstop, 0.150, 1e-15, 0);
    assert_close(t.tmax, 5e-6, 1e-15, 0);
    assert_int_equal(t.line, 7);
    hasel_netlist_free(nl);

    write_file("two.cir", "* t\nX1 a 0 hasel_fibre\n.tran 1u 1m\n.tran 1u 2m\n.end\n");
    nl = read_netlist("two.cir");
    hasel_error_clear(&err);
    assert_int_equal(hasel_netlist_tran_find(nl, &t, &err), HASEL_EINVAL);
    assert_non_null(strstr(err.message, "two.cir:4: a second .tran"));
    hasel_netlist_free(nl);

    write_file("expr.cir", "* t\nX1 a 0 hasel_fibre\n.tran 1u {tend}\n.end\n");
    nl = read_netlist("expr.cir");
    hasel_error_clear(&err);
    assert_int_not_equal(hasel_netlist_tran_find(nl, &t, &err), HASEL_OK);
    assert_non_null(strstr(err.message, "expr.cir:3: .tran tstop"));
    hasel_netlist_free(nl);
}

static void test_measures(void **state)
{
    (void)state;
    hasel_netlist *nl = read_netlist("main.cir");
    hasel_netlist_measure *m = NULL;
    size_t n = 0;
    hasel_error err = {0};
    assert_int_equal(hasel_netlist_measures(nl, &m, &n, &err), HASEL_OK);
    assert_int_equal(n, 2);
    assert_string_equal(m[0].name, "vpeak"); /* lower case, as ngspice prints it */
    assert_true(m[0].transient);
    assert_string_equal(m[1].name, "gain");
    assert_false(m[1].transient);
    free(m);
    hasel_netlist_free(nl);

    /* Truncated cards that crash ngspice 39 are refused with their line. */
    static const char *const bad[][2] = {{".meas tran vx", "nothing to measure"},
                                         {".meas tran vx FIND v(a)", "FIND without AT= or WHEN"},
                                         {".meas tran vx FIND v(a) WHEN", "WHEN without a condition"}};
    for (size_t k = 0; k < 3; ++k) {
        char text[256];
        snprintf(text, sizeof text, "* t\nX1 a 0 hasel_fibre\n%s\n.end\n", bad[k][0]);
        write_file("expr.cir", text);
        nl = read_netlist("expr.cir");
        hasel_error_clear(&err);
        assert_int_equal(hasel_netlist_measures(nl, &m, &n, &err), HASEL_EPARSE);
        assert_null(m);
        assert_non_null(strstr(err.message, "expr.cir:3: .meas vx"));
        if (strstr(err.message, bad[k][1]) == NULL) print_error("%s\n", err.message);
        assert_non_null(strstr(err.message, bad[k][1]));
        hasel_netlist_free(nl);
    }
    write_file("expr.cir", "* t\nX1 a 0 hasel_fibre\n.meas tran vx FIND v(a) WHEN v(a) = 1\n.end\n");
    nl = read_netlist("expr.cir");
    hasel_error_clear(&err);
    assert_int_equal(hasel_netlist_measures(nl, &m, &n, &err), HASEL_OK);
    free(m);
    hasel_netlist_free(nl);
}

/* The device parameters .meas cards read, as .save cards: lower case, each once, from included
 * files too, none from an inline comment (a continuation's too); an '@' that is not
 * @device[param] refused with its line. */
static void test_meas_saves(void **state)
{
    (void)state;
    write_file("lib/meas.inc", ".meas tran i3 MAX par('@R.X1.Rleak[i]*2')\n");
    write_file("saves.cir", "* t\nX1 a 0 hasel_fibre\n.include lib/meas.inc\n.meas tran i1 MAX @R1[i]\n"
                            ".meas tran i2 FIND @r1[i] AT=1m\n.meas tran v1 MAX v(a) $ peak @ a\n"
                            ".meas tran v2 MAX v(a) ; me@lab\n+ // @x[i]\n.end\n");
    hasel_netlist *nl = read_netlist("saves.cir");
    char **lines = NULL;
    size_t n = 0;
    hasel_error err = {0};
    assert_int_equal(hasel_netlist_meas_saves(nl, &lines, &n, &err), HASEL_OK);
    assert_int_equal(n, 2);
    assert_string_equal(lines[0], ".save @r.x1.rleak[i]");
    assert_string_equal(lines[1], ".save @r1[i]");
    for (size_t k = 0; k < n; ++k) free(lines[k]);
    free(lines);
    hasel_netlist_free(nl);
    write_file("saves.cir", "* t\nX1 a 0 hasel_fibre\n.meas tran i1 MAX @r1[i]\n.meas tran i2 MAX @r1 [i]\n.end\n");
    nl = read_netlist("saves.cir");
    assert_int_equal(hasel_netlist_meas_saves(nl, &lines, &n, &err), HASEL_EPARSE);
    assert_null(lines);
    assert_non_null(strstr(err.message, "saves.cir:4: @r1 [i]"));
    hasel_netlist_free(nl);
}

/* lines of the overrides, or the status and a fragment of the message */
static void overrides(const char *params, int status, const char *fragment)
{
    hasel_netlist *nl = read_netlist("main.cir");
    char **lines = NULL;
    size_t n = 0;
    hasel_error err = {0};
    int st = hasel_netlist_params_lines(nl, params, &lines, &n, &err);
    if (st != status || (fragment != NULL && strstr(err.message, fragment) == NULL)) {
        print_error("%s: status %d '%s', wanted %d '%s'\n", params, st, err.message, status, fragment ? fragment : "");
        fail();
    }
    for (size_t i = 0; i < n; ++i) free(lines[i]);
    free(lines);
    hasel_netlist_free(nl);
}

static void test_params(void **state)
{
    (void)state;
    overrides("rch=120k", HASEL_OK, NULL);              /* in an include of an include */
    overrides("rdis=2meg cch=2u", HASEL_OK, NULL);      /* the second name on a card; the selected section */
    overrides("cfast=2n", HASEL_EINVAL, "no .param cfast to override"); /* a section not selected */
    overrides("cout=2", HASEL_EINVAL, "no .param cout to override");    /* outside the sections */
    overrides("rlocal=2", HASEL_EINVAL, "no .param rlocal");            /* inside a subcircuit */
    overrides("rch=999", HASEL_ERANGE, "rch = 999 is outside the range [1000, 1e+07]");
    overrides("rch=10meg", HASEL_OK, NULL);                              /* the range is inclusive */
    overrides("cch=20u", HASEL_ERANGE, "lib/vendor.lib:6)");            /* the range inside the section */
    overrides("rch=2k RCH=3k", HASEL_EINVAL, "'RCH' is given twice");
    overrides("rch=nan", HASEL_EPARSE, "not a number"); /* finite always */
    overrides("rch=inf", HASEL_EPARSE, "not a number");

    write_file("range.cir", "* t\n*@range rch 10k 1k\n.param rch=1k\nX1 a 0 hasel_fibre\n.end\n");
    char path[256];
    snprintf(path, sizeof path, "%s/range.cir", dir);
    hasel_netlist *nl = read_netlist("range.cir");
    char **lines = NULL;
    size_t n = 0;
    hasel_error err = {0};
    assert_int_equal(hasel_netlist_params_lines(nl, "rch=2k", &lines, &n, &err), HASEL_ERANGE);
    assert_non_null(strstr(err.message, "range.cir:2: *@range rch"));
    hasel_netlist_free(nl);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_tran), cmocka_unit_test(test_measures),
                                       cmocka_unit_test(test_meas_saves),
                                       cmocka_unit_test(test_params)};
    return cmocka_run_group_tests(tests, setup, teardown);
}
