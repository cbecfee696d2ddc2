/* Netlist front end: fibre instances found and checked with file:line, the stand-in include
 * replaced by haselsim's hasel_fibre, relative includes made absolute, the shipped netlists read.
 * Text only: no ngspice here (tests/circuit/test_ngspice_bridge.c runs the netlists). */
#include "testutil.h"

#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "circuit/fibre_names.h"
#include "circuit/netlist.h"

#ifndef HASEL_SOURCE_DIR
#define HASEL_SOURCE_DIR "."
#endif

static hasel_netlist *parse_ok(const char *text)
{
    hasel_netlist *nl = NULL;
    hasel_error err = {0};
    int st = hasel_netlist_parse(text, "t.cir", "/some/dir", &nl, &err);
    if (st != HASEL_OK) print_error("%s\n", err.message);
    assert_int_equal(st, HASEL_OK);
    return nl;
}

static void parse_fails(const char *text, int status, const char *message)
{
    hasel_netlist *nl = NULL;
    hasel_error err = {0};
    assert_int_equal(hasel_netlist_parse(text, "t.cir", "/some/dir", &nl, &err), status);
    assert_null(nl);
    if (strstr(err.message, message) == NULL) {
        print_error("message '%s' lacks '%s'\n", err.message, message);
        fail();
    }
}

static size_t count_lines(const hasel_netlist *nl, const char *text)
{
    size_t n = 0;
    for (size_t i = 0; i < nl->n_lines; ++i)
        if (strcmp(nl->lines[i], text) == 0) n++;
    return n;
}

/* The subcircuit's text and fibre_names.h (what the audit and the co-simulation look for) agree:
 * a card of each name, and the subcircuit under its name. */
static int subckt_has_card(const char *name)
{
    for (const char *const *l = hasel_netlist_fibre_subckt; *l != NULL; ++l)
        if (strncasecmp(*l, name, strlen(name)) == 0 && ((*l)[strlen(name)] == ' ' || (*l)[strlen(name)] == '\0')) return 1;
    return 0;
}

static void test_fibre_names(void **state)
{
    (void)state;
    assert_true(subckt_has_card(".subckt " HASEL_FIBRE_SUBCKT));
    assert_true(subckt_has_card(".ends " HASEL_FIBRE_SUBCKT));
    assert_true(subckt_has_card(".subckt " HASEL_FIBRE_SLIM_SUBCKT));
    assert_true(subckt_has_card(".ends " HASEL_FIBRE_SLIM_SUBCKT));
    assert_true(subckt_has_card(HASEL_FIBRE_CAP_SOURCE));
    assert_true(subckt_has_card(HASEL_FIBRE_CAPACITOR));
    assert_true(subckt_has_card(HASEL_FIBRE_LEAK));
    assert_true(subckt_has_card(HASEL_FIBRE_DRIFT_R));
    assert_true(subckt_has_card(HASEL_FIBRE_DRIFT_C));
    assert_false(subckt_has_card("x" HASEL_FIBRE_CAPACITOR)); /* the check can fail */
}

static void test_fibres_and_replacement(void **state)
{
    (void)state;
    hasel_netlist *nl = parse_ok("* title line\n"
                                 ".include hasel_fibre_standin.lib\n"
                                 ".include models/diodes.lib\n"
                                 ".lib \"/abs/lib file.lib\" tt\n"
                                 "V1 bus 0 PWL(0 0 40m 8k)\r\n"
                                 "* a comment with X9 a b hasel_fibre in it\n"
                                 "Xf1 bus 0 hasel_fibre\n"
                                 "XF2 bus\n"
                                 "+ 0 HASEL_FIBRE rleak = 2t ; leakier\n"
                                 "Xch3 ch3 0 hasel_fibre params: cdrift=20p rdrift=10g\n"
                                 "Xother a b mysub\n"
                                 ".tran 10u 100m\n"
                                 ".end\n"
                                 "anything after .end is ignored\n");
    assert_int_equal(nl->n_fibres, 3);
    assert_string_equal(nl->fibres[0].instance, "Xf1");
    assert_string_equal(nl->fibres[0].source, "v.xf1.vcap");
    assert_string_equal(nl->fibres[0].node_p, "bus");
    assert_string_equal(nl->fibres[0].node_n, "0");
    assert_string_equal(nl->fibres[0].params, "");
    assert_int_equal(nl->fibres[0].line, 7);
    assert_string_equal(nl->fibres[1].source, "v.xf2.vcap");
    assert_string_equal(nl->fibres[1].params, "rleak=2t");
    assert_int_equal(nl->fibres[1].line, 8);
    assert_string_equal(nl->fibres[2].node_p, "ch3");
    assert_string_equal(nl->fibres[2].params, "cdrift=20p rdrift=10g");
    /* Retention on only where cdrift is given other than as a plain 0. */
    assert_false(nl->fibres[0].retention);
    assert_false(nl->fibres[1].retention);
    assert_true(nl->fibres[2].retention);
    assert_true(nl->standin_included);
    assert_false(nl->has_control);
    assert_int_equal(hasel_netlist_fibre_index(nl, "v.xf2.vcap", NULL), 1);
    assert_int_equal(hasel_netlist_fibre_index(nl, "v.xother.vcap", NULL), -1);
    /* The stand-in include is gone, haselsim's subcircuit is in its place, exactly once. */
    assert_int_equal(count_lines(nl, ".include hasel_fibre_standin.lib"), 0);
    assert_int_equal(count_lines(nl, "Vcap c 0 external"), 2); /* hasel_fibre and hasel_fibre_slim */
    assert_int_equal(count_lines(nl, hasel_netlist_fibre_subckt[1]), 1);
    assert_string_equal(nl->lines[0], "* title line");
    assert_string_equal(nl->lines[nl->n_lines - 1], ".end");
    /* Relative includes now point into the netlist's folder; absolute ones are untouched. */
    assert_int_equal(count_lines(nl, ".include \"/some/dir/models/diodes.lib\""), 1);
    assert_int_equal(count_lines(nl, ".lib \"/abs/lib file.lib\" tt"), 1);
    /* Lines kept as written (CR stripped), continuations included; file lines recorded. A fibre
     * without retention is one card, the instance with hasel_fibre_slim and its parameters. */
    assert_int_equal(count_lines(nl, "V1 bus 0 PWL(0 0 40m 8k)"), 1);
    assert_int_equal(count_lines(nl, "Xf1 bus 0 hasel_fibre"), 0);
    assert_int_equal(count_lines(nl, "Xf1 bus 0 " HASEL_FIBRE_SLIM_SUBCKT), 1);
    assert_int_equal(count_lines(nl, "XF2 bus 0 " HASEL_FIBRE_SLIM_SUBCKT " rleak=2t"), 1);
    assert_int_equal(count_lines(nl, "+ 0 HASEL_FIBRE rleak = 2t ; leakier"), 0);
    for (size_t i = 0; i < nl->n_lines; ++i)
        if (strcmp(nl->lines[i], "XF2 bus 0 " HASEL_FIBRE_SLIM_SUBCKT " rleak=2t") == 0)
            assert_int_equal(nl->file_line[i], 8);
    assert_int_equal(count_lines(nl, "anything after .end is ignored"), 0);
    for (size_t i = 0; i < nl->n_lines; ++i)
        if (strcmp(nl->lines[i], "Xch3 ch3 0 hasel_fibre params: cdrift=20p rdrift=10g") == 0)
            assert_int_equal(nl->file_line[i], 10);
    hasel_netlist_free(nl);
}

static void test_no_include_and_control(void **state)
{
    (void)state;
    /* Without the stand-in include haselsim's subcircuit goes just before .end. */
    hasel_netlist *nl = parse_ok("title\nX1 p 0 hasel_fibre\nV1 p 0 1\n.control\nX2 a b hasel_fibre\n.endc\n");
    assert_int_equal(nl->n_fibres, 1); /* lines inside .control are commands, not instances */
    assert_true(nl->has_control);
    assert_false(nl->standin_included);
    assert_string_equal(nl->lines[nl->n_lines - 2], ".ends " HASEL_FIBRE_SLIM_SUBCKT);
    assert_int_equal(count_lines(nl, ".ends " HASEL_FIBRE_SUBCKT), 1);
    assert_string_equal(nl->lines[nl->n_lines - 1], ".end");
    assert_int_equal(nl->file_line[nl->n_lines - 1], 0);
    hasel_netlist_free(nl);
}

/* Nothing is evaluated: a plain 0 (with or without a scale) is off, anything else, an expression
 * included, keeps the full subcircuit. */
static void test_retention_choice(void **state)
{
    (void)state;
    hasel_netlist *nl = parse_ok("title\n.param c=0\nX1 a 0 hasel_fibre cdrift=0\nX2 b 0 hasel_fibre cdrift=0p rleak=1g\n"
                                 "X3 c 0 hasel_fibre cdrift={c}\nX4 d 0 hasel_fibre cdrift=1n\nX5 e 0 hasel_fibre cdrift=0x\n.end\n");
    assert_int_equal(nl->n_fibres, 5);
    const int want[] = {0, 0, 1, 1, 1};
    for (size_t i = 0; i < 5; ++i) assert_int_equal(nl->fibres[i].retention, want[i]);
    assert_int_equal(count_lines(nl, "X1 a 0 " HASEL_FIBRE_SLIM_SUBCKT " cdrift=0"), 1);
    assert_int_equal(count_lines(nl, "X2 b 0 " HASEL_FIBRE_SLIM_SUBCKT " cdrift=0p rleak=1g"), 1);
    assert_int_equal(count_lines(nl, "X3 c 0 hasel_fibre cdrift={c}"), 1);
    assert_int_equal(count_lines(nl, "X4 d 0 hasel_fibre cdrift=1n"), 1);
    hasel_netlist_free(nl);
}

static void test_long_continuation(void **state)
{
    (void)state;
    /* A 200-point PWL over 201 physical lines: every line kept, in order. */
    char text[16384];
    size_t len = (size_t)snprintf(text, sizeof text, "title\nV1 p 0 PWL(0 0\n");
    for (int i = 1; i <= 200; ++i) len += (size_t)snprintf(text + len, sizeof text - len, "+ %dm %d\n", i, i);
    len += (size_t)snprintf(text + len, sizeof text - len, "+ )\nX1 p 0 hasel_fibre\n.tran 1m 200m\n.end\n");
    hasel_netlist *nl = parse_ok(text);
    assert_int_equal(nl->n_fibres, 1);
    assert_int_equal(nl->fibres[0].line, 204);
    assert_string_equal(nl->lines[2], "+ 1m 1");
    assert_string_equal(nl->lines[201], "+ 200m 200");
    assert_int_equal(nl->file_line[201], 202);
    hasel_netlist_free(nl);
}

static void test_refusals(void **state)
{
    (void)state;
    parse_fails("title\nV1 p 0 1\nR1 p 0 1k\n.end\n", HASEL_EINVAL, "t.cir: no fibre");
    parse_fails("title\n.subckt bank a b\nX1 a b hasel_fibre\n.ends\nXb p 0 bank\n", HASEL_EINVAL,
                "t.cir:3: fibre X1 is inside .subckt bank");
    parse_fails("title\nX1 p q 0 hasel_fibre\n", HASEL_EPARSE, "t.cir:2: X1: hasel_fibre takes two nodes");
    parse_fails("title\nX1 p 0 hasel_fibre cap=1p\n", HASEL_EPARSE, "t.cir:2: X1: unknown hasel_fibre parameter 'cap'");
    parse_fails("title\nX1 p 0 hasel_fibre\nx1 q 0 hasel_fibre\n", HASEL_EINVAL,
                "t.cir:3: fibre x1 is already placed on line 2");
    parse_fails("title\n.subckt hasel_fibre p n\nC1 p n 1n\n.ends\nX1 p 0 hasel_fibre\n", HASEL_EINVAL,
                "t.cir:2: the netlist defines hasel_fibre itself");
    parse_fails("title\n.subckt hasel_fibre_slim p n\nC1 p n 1n\n.ends\nX1 p 0 hasel_fibre\n", HASEL_EINVAL,
                "t.cir:2: the netlist defines hasel_fibre_slim itself");
    parse_fails("title\n.include\nX1 p 0 hasel_fibre\n", HASEL_EPARSE, "t.cir:2: .include without a file name");
    parse_fails("", HASEL_EPARSE, "empty netlist");
    hasel_netlist *nl = NULL;
    hasel_error err = {0};
    assert_int_equal(hasel_netlist_read("/nonexistent/x.cir", &nl, &err), HASEL_ENOENT);
    assert_non_null(strstr(err.message, "/nonexistent/x.cir"));
}

/* The fibre instances of a netlist file read from its text here, independently of netlist.c:
 * lines "X<name> <node+> <node-> hasel_fibre ..." (one line each in the shipped netlists). */
typedef struct {
    char instance[32], source[48], node_p[32], node_n[32];
    unsigned line;
} raw_fibre;

static void lower_case(char *s)
{
    for (; *s; ++s) *s = (char)(*s >= 'A' && *s <= 'Z' ? *s - 'A' + 'a' : *s);
}

static size_t raw_fibres(const char *path, raw_fibre *out, size_t max)
{
    FILE *fp = fopen(path, "r");
    assert_non_null(fp);
    char buf[1024];
    size_t n = 0;
    for (unsigned line = 1; fgets(buf, sizeof buf, fp) != NULL; ++line) {
        char name[32], np[32], nn[32], sub[32];
        if ((buf[0] == 'X' || buf[0] == 'x') && sscanf(buf, "%31s %31s %31s %31s", name, np, nn, sub) == 4 &&
            strcmp(sub, "hasel_fibre") == 0) {
            assert_true(n < max);
            snprintf(out[n].instance, sizeof out[n].instance, "%s", name);
            lower_case(name);
            lower_case(np);
            lower_case(nn);
            snprintf(out[n].source, sizeof out[n].source, "v.%s.vcap", name); /* as ngspice names it */
            snprintf(out[n].node_p, sizeof out[n].node_p, "%s", np);
            snprintf(out[n].node_n, sizeof out[n].node_n, "%s", nn);
            out[n].line = line;
            ++n;
        }
    }
    fclose(fp);
    return n;
}

/* Every .cir of netlists/ (read from the folder, so that a new netlist is covered): its fibres are
 * the X ... hasel_fibre lines of its text, in order, with their nodes and lines; the stand-in
 * was included (and replaced), no .control block, .end last. */
static void test_shipped_netlists(void **state)
{
    (void)state;
    DIR *d = opendir(HASEL_SOURCE_DIR "/netlists");
    assert_non_null(d);
    size_t files = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL;) {
        const size_t len = strlen(e->d_name);
        if (len < 5 || strcmp(e->d_name + len - 4, ".cir") != 0) continue;
        char path[1024];
        snprintf(path, sizeof path, "%s/netlists/%s", HASEL_SOURCE_DIR, e->d_name);
        static raw_fibre raw[256];
        const size_t nraw = raw_fibres(path, raw, 256);
        hasel_netlist *nl = NULL;
        hasel_error err = {0};
        int st = hasel_netlist_read(path, &nl, &err);
        if (st != HASEL_OK) print_error("%s\n", err.message);
        assert_int_equal(st, HASEL_OK);
        print_message("  %s: %zu fibre%s\n", e->d_name, nl->n_fibres, nl->n_fibres == 1 ? "" : "s");
        assert_true(nraw >= 1);
        assert_int_equal(nl->n_fibres, nraw);
        for (size_t i = 0; i < nraw; ++i) {
            assert_string_equal(nl->fibres[i].instance, raw[i].instance);
            assert_string_equal(nl->fibres[i].source, raw[i].source);
            assert_string_equal(nl->fibres[i].node_p, raw[i].node_p);
            assert_string_equal(nl->fibres[i].node_n, raw[i].node_n);
            assert_int_equal(nl->fibres[i].line, raw[i].line);
        }
        assert_true(nl->standin_included);
        assert_false(nl->has_control);
        assert_string_equal(nl->lines[nl->n_lines - 1], ".end");
        hasel_netlist_free(nl);
        ++files;
    }
    closedir(d);
    assert_true(files >= 1);
}

HASEL_TEST_MAIN(
    cmocka_unit_test(test_fibre_names), cmocka_unit_test(test_fibres_and_replacement),
    cmocka_unit_test(test_no_include_and_control), cmocka_unit_test(test_long_continuation),
    cmocka_unit_test(test_retention_choice),
    cmocka_unit_test(test_refusals), cmocka_unit_test(test_shipped_netlists))
