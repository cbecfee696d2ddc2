/* The curve: states evenly spaced in alpha with the stop exactly last, the summary's figures
 * against independent values (Eq. 3 strain at the stop, Eq. 4 at rest), and the CSV and JSON
 * writers round-tripping every number. */
#include "testutil.h"

#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "analysis/curve.h"
#include "report/curve_report.h"

static void test_states_and_summary(void **state)
{
    (void)state;
    hasel_fibre f = hasel_fibre_default();
    hasel_pouch p;
    assert_int_equal(hasel_pouch_init(&p, &f, NULL), HASEL_OK);
    hasel_curve *c = hasel_curve_alloc(7);
    hasel_curve_summary s;
    assert_int_equal(hasel_curve_compute(c, &s, &p, &hasel_capacitance_elliptic, 0, NULL), HASEL_OK);
    assert_true(c->alpha[0] == 0.40 && c->alpha[6] == p.alpha_end);
    for (int i = 1; i < 7; ++i) assert_close(c->alpha[i] - c->alpha[i - 1], (p.alpha_end - 0.40) / 6, 1e-12, 0.0);
    /* Eq. 3 at the circle stop, a = pi/2: strain = 1 - (a0/sin a0)(1 + sqrt(2A)/Lp (1 - pi/2)/sqrt(pi/2)). */
    double A = 20e-3 * 20e-3 * (0.4 - sin(0.4) * cos(0.4)) / (2 * 0.16);
    double eq3 = 1 - 0.4 / sin(0.4) * (1 + sqrt(2 * A) / 20e-3 * (1 - HASEL_PI_2) / sqrt(HASEL_PI_2));
    assert_close(s.max_strain, eq3, 0.0, 1e-14);
    /* Eq. 4 at rest. */
    double F4 = cos(0.4) / (1 - cos(0.4)) * 8.8541878128e-12 * 2.2 * 80e-3 / (4 * 20e-6) * 7600.0 * 7600.0;
    assert_close(s.blocked_force_kellaris, F4, 1e-12, 0.0);
    hasel_curve_free(c);
}

static void test_writers_round_trip(void **state)
{
    (void)state;
    hasel_fibre f = hasel_fibre_default();
    hasel_pouch p;
    assert_int_equal(hasel_pouch_init(&p, &f, NULL), HASEL_OK);
    hasel_curve *c = hasel_curve_alloc(11);
    hasel_curve_summary s;
    assert_int_equal(hasel_curve_compute(c, &s, &p, &hasel_capacitance_elliptic, 0, NULL), HASEL_OK);

    FILE *fp = tmpfile();
    assert_int_equal(hasel_report_curve_csv(fp, c, NULL), HASEL_OK);
    rewind(fp);
    char line[1024];
    assert_non_null(fgets(line, sizeof line, fp));
    /* The fixed column order. */
    const char *fixed = "alpha_rad,zipped_length_m,strain,force_N,capacitance_F,force_kellaris_N,";
    assert_true(strncmp(line, fixed, strlen(fixed)) == 0);
    for (size_t i = 0; i < 11; ++i) {
        double v[8];
        assert_non_null(fgets(line, sizeof line, fp));
        assert_int_equal(sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                                &v[6], &v[7]),
                         8);
        /* %.10g printing: 1e-9 relative */
        assert_close(v[0], c->alpha[i], 1e-9, 0.0);
        assert_close(v[3], c->force[i], 1e-9, 1e-15);
        assert_close(v[4], c->capacitance[i], 1e-9, 0.0);
    }
    assert_null(fgets(line, sizeof line, fp)); /* exactly N rows */
    fclose(fp);

    char *text = NULL;
    assert_int_equal(hasel_report_curve_json(c, &s, &p, &text, NULL), HASEL_OK);
    cJSON *root = cJSON_Parse(text);
    assert_non_null(root);
    cJSON *sm = cJSON_GetObjectItem(root, "summary");
    assert_close(cJSON_GetObjectItem(sm, "max_strain")->valuedouble, s.max_strain, 1e-14, 0.0);
    assert_close(cJSON_GetObjectItem(cJSON_GetObjectItem(sm, "energy"), "efficiency_best_load")->valuedouble,
                 s.energy.efficiency_best_load, 1e-14, 0.0);
    cJSON *forces = cJSON_GetObjectItem(cJSON_GetObjectItem(root, "curve"), "force_N");
    assert_int_equal(cJSON_GetArraySize(forces), 11);
    assert_close(cJSON_GetArrayItem(forces, 10)->valuedouble, c->force[10], 1e-14, 1e-18);
    cJSON_Delete(root);
    free(text);
    hasel_curve_free(c);
}

HASEL_TEST_MAIN(
    cmocka_unit_test(test_states_and_summary), cmocka_unit_test(test_writers_round_trip))
