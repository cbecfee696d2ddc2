/* The currents the audit computes itself rather than having ngspice look them up at every point
 * (no `.options savecurrents`, issue 15): a linear resistor's (v1 - v2) / R (at the top level and
 * inside a subcircuit with a {param} value), an inductor's branch current, a linear VCCS's
 * g (v(nc+) - v(nc-)), and the B source of a charge-defined capacitor (`Cf ... Q=`, which ngspice
 * builds from a G, an L and a B) from Kirchhoff's law at its internal node. The reference is
 * ngspice's own: the ngspice program runs the circuit with savecurrents and writes every vector;
 * the audit, indexed on those vectors with the device currents it did not ask for hidden, gives
 * each element's power at every point, against (v1 - v2) @x[i] from ngspice's vector, to 1e-9 of
 * its largest (the vectors pass through 16 printed digits). Its save list must name what it cannot
 * compute (a capacitor, resistors with tc1, r= or a zero value) and nothing else. And a .meas card
 * reading a device current (`@rs[i]`) in a co-simulation, which without a .save for it would read
 * a wrong value silently, against the fibre current the co-simulation reports on the same points. */
#include "testutil.h"
#include "testscene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/audit.h"
#include "scene/scene.h"
#include "solve/cosim.h"

static char g_dir[64];

static const char circuit[] =
    "* audit currents\n"
    ".subckt fib p n rleak=1t\n"
    "Vc c 0 DC 100p\n"
    "Cf p d Q='v(c)*v(p,d)'\n"
    "Rleak p n {rleak}\n"
    "Cd d n 1n\n"
    "Rd d n 1meg\n"
    ".ends\n"
    "V1 in 0 PULSE(0 100 0 1m 1m 1m 4m)\n"
    "R1 in a 1k\n"
    "L1 a b 10m\n"
    "Rx b bus 5\n"
    "G1 0 bus in a 2e-3\n"
    "R2 bus 0 10k tc1=0.001\n"
    "R3 bus 0 r=5k\n"
    "Rz bus bz 0\n"
    "R4 bz 0 50k\n"
    "X1 bus 0 fib rleak=20k\n"
    ".options savecurrents\n"
    ".tran 10u 5m\n"
    ".control\nrun\nlisting e\nset wr_singlescale\nset wr_vecnames\noption numdgt=15\n"
    "wrdata vectors.txt all\nquit\n.endc\n.end\n";

/* The elements whose currents the audit computes, their two terminals, and the vector ngspice
 * saves for them under savecurrents (the reference). */
static const struct {
    const char *name, *n1, *n2;
} computed[] = {{"r1", "in", "a"},          {"rx", "b", "bus"},      {"r.x1.rleak", "bus", "0"},
                {"l1", "a", "b"},           {"g1", "0", "bus"},      {"g.x1.gcf", "bus", "x1.d"},
                {"b.x1.bcf", "0", "x1.cf_int1"}, {"r.x1.rd", "x1.d", "0"}};

static long column(char **names, size_t n, const char *want)
{
    if (strcmp(want, "0") == 0) return -1;
    for (size_t i = 0; i < n; ++i)
        if (strcmp(names[i], want) == 0) return (long)i;
    print_error("no vector %s\n", want);
    fail();
    return -1;
}

static void test_computed_currents_against_ngspice(void **state)
{
    (void)state;
#ifndef HASEL_NGSPICE_EXE
    skip();
#else
    char path[128], cmd[300];
    snprintf(path, sizeof path, "%s/currents.cir", g_dir);
    hasel_test_write_file(path, circuit);
    snprintf(cmd, sizeof cmd, "cd %s && %s -b currents.cir 2>/dev/null", g_dir, HASEL_NGSPICE_EXE);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t len = 0, cap = 1 << 16;
    char *listing = malloc(cap);
    for (size_t got; (got = fread(listing + len, 1, cap - len - 1, p)) > 0;) len += got;
    listing[len] = '\0';
    assert_int_equal(pclose(p), 0);

    hasel_audit *a = NULL;
    hasel_error err = {0};
    assert_int_equal(hasel_audit_alloc(listing, NULL, &a, &err), HASEL_OK);
    free(listing);
    char **saves = NULL;
    size_t ns = 0;
    assert_int_equal(hasel_audit_save_lines(a, &saves, &ns, &err), HASEL_OK);
    assert_true(ns >= 2);
    assert_string_equal(saves[0], ".save all");
    char joined[2048] = "";
    for (size_t k = 1; k < ns; ++k) {
        strncat(joined, saves[k] + 5, sizeof joined - strlen(joined) - 1); /* (after ".save") */
        free(saves[k]);
    }
    free(saves[0]);
    free(saves);
    strncat(joined, " ", sizeof joined - strlen(joined) - 1);
    print_message("save list:%s\n", joined);
    static const char *const kept[] = {" @c.x1.cd[i] ", " @r2[i] ", " @r3[i] ", " @rz[i] "};
    for (size_t k = 0; k < sizeof kept / sizeof *kept; ++k) assert_non_null(strstr(joined, kept[k]));
    size_t nkept = 0;
    for (const char *q = joined; (q = strchr(q, '@')) != NULL; ++q) ++nkept;
    assert_int_equal(nkept, sizeof kept / sizeof *kept);

    /* ngspice's vectors; the device currents not in the save list hidden from the audit */
    snprintf(path, sizeof path, "%s/vectors.txt", g_dir);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    static char line[1 << 14];
    assert_non_null(fgets(line, sizeof line, f));
    char *names[64], *hidden[64];
    size_t nv = 0;
    for (char *t = strtok(line, " \t\n"); t != NULL && nv < 64; t = strtok(NULL, " \t\n")) {
        names[nv] = strdup(t);
        char probe[160];
        snprintf(probe, sizeof probe, " %s ", t);
        hidden[nv] = strdup(t[0] == '@' && strstr(joined, probe) == NULL ? "(hidden)" : t);
        ++nv;
    }
    assert_int_equal(hasel_audit_index(a, (const char *const *)hidden, nv, &err), HASEL_OK);
    assert_string_equal(hasel_audit_unaudited(a), "");
    const size_t nc = sizeof computed / sizeof *computed;
    size_t el[16];
    long c1[16], c2[16], ci[16];
    double worst[16] = {0}, scale[16] = {0}, ipk[16] = {0};
    for (size_t k = 0; k < nc; ++k) {
        el[k] = (size_t)-1;
        for (size_t j = 0; j < hasel_audit_count(a); ++j)
            if (strcmp(hasel_audit_get(a, j)->name, computed[k].name) == 0) el[k] = j;
        assert_true(el[k] != (size_t)-1);
        char cur[160];
        snprintf(cur, sizeof cur, "@%s[i]", computed[k].name);
        c1[k] = column(names, nv, computed[k].n1);
        c2[k] = column(names, nv, computed[k].n2);
        ci[k] = column(names, nv, cur);
    }
    double v[64];
    size_t points = 0;
    while (fgets(line, sizeof line, f) != NULL) {
        size_t k = 0;
        for (char *t = strtok(line, " \t\n"); t != NULL && k < nv; t = strtok(NULL, " \t\n")) v[k++] = strtod(t, NULL);
        if (k != nv) continue;
        hasel_audit_accept(a, v[0], v);
        ++points;
        for (size_t q = 0; q < nc; ++q) {
            const double dv = (c1[q] >= 0 ? v[c1[q]] : 0.0) - (c2[q] >= 0 ? v[c2[q]] : 0.0);
            const double pref = dv * v[ci[q]];
            worst[q] = fmax(worst[q], fabs(hasel_audit_power(a, el[q]) - pref));
            scale[q] = fmax(scale[q], fabs(pref));
            ipk[q] = fmax(ipk[q], fabs(v[ci[q]]));
        }
    }
    fclose(f);
    assert_true(points > 100);
    for (size_t q = 0; q < nc; ++q) {
        const hasel_audit_element *e = hasel_audit_get(a, el[q]);
        print_message("%-12s largest |p| %.4g W: worst |p - (v1 - v2) @%s[i]| %.1e of it; peak |i| %.6g A, "
                      "ngspice %.6g A\n",
                      computed[q].name, scale[q], computed[q].name, worst[q] / scale[q], e->peak_current, ipk[q]);
        assert_true(scale[q] > 0.0);
        assert_close(worst[q] / scale[q], 0.0, 0.0, 1e-9);
        assert_close(e->peak_current, ipk[q], 1e-9, 0.0);
    }
    print_message("Tellegen %.1e over %zu points\n", hasel_audit_tellegen(a), points);
    assert_close(hasel_audit_tellegen(a), 0.0, 0.0, 1e-9);
    for (size_t k = 0; k < nv; ++k) free(names[k]), free(hidden[k]);
    hasel_audit_free(a);
#endif
}

/* A .meas card that reads a resistor's current: ngspice measures its own vector, which the audit
 * does not need (the resistor's current is computed) and which exists only by the card's .save. */
static void test_meas_reads_a_device_current(void **state)
{
    (void)state;
    hasel_scene *s = hasel_test_example("netlist-ideal-ramp.ini");
    assert_non_null(s);
    hasel_model m;
    hasel_error err = {0};
    assert_int_equal(hasel_model_assemble(&m, s, &err), HASEL_OK);
    char net[128];
    snprintf(net, sizeof net, "%s/meas.cir", g_dir);
    hasel_test_write_file(net, "* the ideal ramp, its series current measured\n.include hasel_fibre_standin.lib\n"
                               "Vdrv drv 0 PWL(0 0 10m 8k 15m 8k 16m 0)\nRs drv fp 100k\nX1 fp 0 hasel_fibre rleak=1e20\n"
                               ".meas tran ipeak MAX @Rs[i]\n.meas tran ilow MIN @rs[i]\n.tran 20u 20m\n.end\n");
    hasel_cosim_options o;
    hasel_cosim_options_from_scene(&o, s);
    o.mech.t_end = 20e-3;
    o.max_step = 20e-6;
    hasel_cosim_result *r = hasel_cosim_alloc();
    int st = hasel_cosim_run(&m, net, &o, r, &err);
    if (st) print_error("%s\n", err.message);
    assert_int_equal(st, HASEL_OK);
    double imax = -INFINITY, imin = INFINITY;
    for (size_t k = 0; k < r->series.n; ++k) imax = fmax(imax, r->series.i[k]), imin = fmin(imin, r->series.i[k]);
    assert_int_equal(r->nmeasurements, 2);
    print_message("ngspice's max @rs[i] %.9g A, min %.9g A; the co-simulation's fibre current %.9g, %.9g A\n",
                  r->measurements[0].value, r->measurements[1].value, imax, imin);
    assert_true(r->measurements[0].ok && r->measurements[1].ok);
    assert_true(imin < -1e-3 * imax); /* the fall returns charge */
    /* (.meas prints 7 digits) */
    assert_close(r->measurements[0].value, imax, 1e-6, 0.0);
    assert_close(r->measurements[1].value, imin, 1e-6, 0.0);
    hasel_cosim_free(r);

    /* an '@' that is not @device[param] cannot go into a .save card: refused, not passed on */
    hasel_test_write_file(net, "* bad\n.include hasel_fibre_standin.lib\nVdrv drv 0 PWL(0 0 10m 8k)\nRs drv fp 100k\n"
                               "X1 fp 0 hasel_fibre\n.meas tran ipeak MAX @rs[i]x@\n.tran 20u 20m\n.end\n");
    r = hasel_cosim_alloc();
    memset(&err, 0, sizeof err);
    assert_int_equal(hasel_cosim_run(&m, net, &o, r, &err), HASEL_EPARSE);
    print_message("refused: %s\n", err.message);
    assert_non_null(strstr(err.message, "meas.cir:6"));
    hasel_cosim_free(r);
    free(s);
}

HASEL_TEST_SCRATCH_MAIN(g_dir, "hasel-audit-currents", cmocka_unit_test(test_computed_currents_against_ngspice),
                        cmocka_unit_test(test_meas_reads_a_device_current))
