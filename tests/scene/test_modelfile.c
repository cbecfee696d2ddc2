/* Model files: the shipped design reproduces the paper's optimum as written in the paper, the
 * shipped materials carry the paper's Table 1 values, and each class of bad file gives its
 * message with file:line and HASEL status. */
#include "testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "scene/modelfile.h"

#define MODELS HASEL_SOURCE_DIR "/models"

static void test_paper_optimum(void **state)
{
    (void)state;
    hasel_design d;
    hasel_error err = {0};
    int s = hasel_design_load(MODELS "/designs/paper-optimum.ini", &d, &err);
    if (s) print_error("%s\n", err.message);
    assert_int_equal(s, HASEL_OK);
    /* Paper abstract: 80 mm, 0.4 rad, 20 um, 7.6 kV; section 2.4: Lp 20 mm, Le 10 mm; Table 1: 2.2, 3.2. */
    assert_close(d.fibre.width, 80e-3, 1e-15, 0.0);
    assert_close(d.fibre.alpha0, 0.40, 1e-15, 0.0);
    assert_close(d.fibre.thickness, 20e-6, 1e-15, 0.0);
    assert_close(d.fibre.voltage, 7600.0, 1e-15, 0.0);
    assert_close(d.fibre.pouch_length, 20e-3, 1e-15, 0.0);
    assert_close(d.fibre.electrode_length, 10e-3, 1e-15, 0.0);
    assert_close(d.fibre.eps_film, 2.2, 1e-15, 0.0);
    assert_close(d.fibre.eps_liquid, 3.2, 1e-15, 0.0);
    assert_close(d.film.youngs_modulus, 2.5e9, 1e-15, 0.0);
    assert_close(d.liquid.viscosity, 0.06, 1e-15, 0.0);
    assert_string_equal(d.film.role, "film");
    /* Severity: the paper's hydrogel electrode (Table 1) and its seal range 18-90 N over 120 mm. */
    assert_string_equal(d.electrode.role, "electrode");
    assert_close(d.electrode.youngs_modulus, 300e3, 1e-15, 0.0);
    assert_close(d.electrode.strain_limit, 0.2, 1e-15, 0.0);
    assert_close(d.seal_strength_min * 0.12, 18.0, 1e-12, 0.0);
    assert_close(d.seal_strength_max * 0.12, 90.0, 1e-12, 0.0);
    /* The built-in default (used without --design) is the same design. */
    hasel_fibre f = hasel_fibre_default();
    assert_memory_equal(&f, &d.fibre, sizeof f);
}

static void test_all_shipped_files_load(void **state)
{
    (void)state;
    const char *materials[] = {"bopp", "fr3", "hydrogel", "pet", "silicone-oil", "air"};
    for (size_t i = 0; i < 6; ++i) {
        char path[512];
        snprintf(path, sizeof path, MODELS "/materials/%s.ini", materials[i]);
        hasel_material m;
        hasel_error err = {0};
        int s = hasel_material_load(path, &m, &err);
        if (s) print_error("%s\n", err.message);
        assert_int_equal(s, HASEL_OK);
    }
    hasel_design d;
    assert_int_equal(hasel_design_load(MODELS "/designs/paper-validation.ini", &d, NULL), HASEL_OK);
    assert_close(d.fibre.alpha0, 0.2415, 1e-15, 0.0);
    hasel_muscle m;
    assert_int_equal(hasel_muscle_load(MODELS "/muscles/triceps-surae.ini", &m, NULL), HASEL_OK);
    assert_close(m.hill_a, 0.41, 1e-15, 0.0);
    assert_close(m.fl_c1, 28.23, 1e-15, 0.0);
}

/* Writes text to a file in the test's working directory and loads it as a design. */
static void expect_design_error(const char *text, int status, const char *fragment)
{
    const char *path = "bad-design.ini";
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fputs(text, fp);
    fclose(fp);
    hasel_design d;
    hasel_error err = {0};
    assert_int_equal(hasel_design_load(path, &d, &err), status);
    if (strstr(err.message, fragment) == NULL) print_error("got '%s', wanted '%s'\n", err.message, fragment);
    assert_non_null(strstr(err.message, fragment));
    if (strstr(err.message, path) == NULL) print_error("'%s' does not name %s\n", err.message, path);
    assert_non_null(strstr(err.message, path));
    remove(path);
}

#define GOOD_TAIL                                                                                              \
    "film = " MODELS "/materials/bopp.ini\nliquid = " MODELS "/materials/fr3.ini\n"

static void test_design_errors(void **state)
{
    (void)state;
    const char *head = "[design]\nname = x\npouch_length = 20m\nelectrode_length = 10m\nwidth = 80m\n";
    char buf[2048];
    snprintf(buf, sizeof buf, "%sthickness = 20u\nalpha0 = 0.4\nvoltage = 7k\ncolour = red\n" GOOD_TAIL, head);
    expect_design_error(buf, HASEL_EPARSE, "bad-design.ini:9: unknown key 'colour' in [design]");
    snprintf(buf, sizeof buf, "%sthickness = -20u\nalpha0 = 0.4\nvoltage = 7k\n" GOOD_TAIL, head);
    expect_design_error(buf, HASEL_ERANGE, "bad-design.ini:6: [design] thickness = '-20u'");
    snprintf(buf, sizeof buf, "%sthickness = twenty\nalpha0 = 0.4\nvoltage = 7k\n" GOOD_TAIL, head);
    expect_design_error(buf, HASEL_EPARSE, ":6: [design] thickness = 'twenty': not a number");
    snprintf(buf, sizeof buf, "%sthickness = 20u\nvoltage = 7k\n" GOOD_TAIL, head);
    expect_design_error(buf, HASEL_EINVAL, "missing key 'alpha0'");
    snprintf(buf, sizeof buf, "%sthickness = 20u\nalpha0 = 0.4\nalpha0 = 0.5\nvoltage = 7k\n" GOOD_TAIL, head);
    expect_design_error(buf, HASEL_EPARSE, ":8: [design] alpha0 is given twice");
    snprintf(buf, sizeof buf, "%sthickness = 20u\nalpha0 = 0.4\nvoltage = 7k\n[pouch]\nx = 1\n" GOOD_TAIL, head);
    expect_design_error(buf, HASEL_EPARSE, "unknown section [pouch]");
    snprintf(buf, sizeof buf, "%sthickness = 20u\nalpha0 = 0.4\nvoltage = 7k\nthis line is junk\n" GOOD_TAIL, head);
    expect_design_error(buf, HASEL_EPARSE, ":9: malformed line");
    snprintf(buf, sizeof buf, "%sthickness = 20u\nalpha0 = 0.4\nvoltage = 7k\nfilm = nowhere.ini\nliquid = %s\n", head,
             MODELS "/materials/fr3.ini");
    expect_design_error(buf, HASEL_ENOENT, "nowhere.ini: cannot open");
    snprintf(buf, sizeof buf, "%sthickness = 20u\nalpha0 = 0.4\nvoltage = 7k\nfilm = %s\nliquid = %s\n", head,
             MODELS "/materials/fr3.ini", MODELS "/materials/fr3.ini");
    expect_design_error(buf, HASEL_EINVAL, "has role 'liquid' where a film is needed");
    /* Cross-field check after loading: Le > Lp. */
    expect_design_error("[design]\nname = x\npouch_length = 20m\nelectrode_length = 30m\nwidth = 80m\n"
                        "thickness = 20u\nalpha0 = 0.4\nvoltage = 7k\n" GOOD_TAIL,
                        HASEL_ERANGE, "electrode_length = 0.03 m: must not exceed");
    expect_design_error("[design]\nname = x\n", HASEL_EINVAL, "missing key");
    snprintf(buf, sizeof buf, "%sthickness = 20u\nalpha0 = 0.4\nvoltage = 7k\nseal_strength_min = 500\n"
             "seal_strength_max = 100\n" GOOD_TAIL, head);
    expect_design_error(buf, HASEL_ERANGE, ":10: [design] seal_strength_max = 100 N/m is below seal_strength_min");
    snprintf(buf, sizeof buf, "%sthickness = 20u\nalpha0 = 0.4\nvoltage = 7k\nseal_strength_min = 500\n" GOOD_TAIL, head);
    expect_design_error(buf, HASEL_EINVAL, "seal_strength_min and seal_strength_max go together");
    snprintf(buf, sizeof buf, "%sthickness = 20u\nalpha0 = 0.4\nvoltage = 7k\nelectrode = %s\n" GOOD_TAIL, head,
             MODELS "/materials/bopp.ini");
    expect_design_error(buf, HASEL_EINVAL, "has role 'film' where an electrode is needed");
    hasel_design d;
    hasel_error err = {0};
    assert_int_equal(hasel_design_load("does-not-exist.ini", &d, &err), HASEL_ENOENT);
    assert_non_null(strstr(err.message, "does-not-exist.ini: cannot open"));
}

/* Writes text as path, loads it with the loader of its kind (0 material, 1 muscle) and checks the
 * status and the fragment of the message. */
static void expect_file_error(int kind, const char *text, int status, const char *fragment)
{
    const char *path = kind == 0 ? "bad-material.ini" : "bad-muscle.ini";
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fputs(text, fp);
    fclose(fp);
    hasel_error err = {0};
    hasel_material m;
    hasel_muscle mu;
    int st = kind == 0 ? hasel_material_load(path, &m, &err) : hasel_muscle_load(path, &mu, &err);
    if (st != status || strstr(err.message, fragment) == NULL)
        print_error("status %d (want %d), got '%s', wanted '%s'\n", st, status, err.message, fragment);
    assert_int_equal(st, status);
    assert_non_null(strstr(err.message, fragment));
    remove(path);
}

/* NaN, infinities, negative and absurd numbers in each kind of model file: an error naming the
 * file, the line and the key, never a value that reaches the model. */
static void test_numbers_refused(void **state)
{
    (void)state;
    const char *mat = "[material]\nname = m\nrole = film\nrelative_permittivity = ";
    char buf[1024];
    const struct { const char *value; int status; const char *fragment; } eps[] = {
        {"nan", HASEL_EPARSE, ":4: [material] relative_permittivity = 'nan': not a"},
        {"inf", HASEL_EPARSE, ":4: [material] relative_permittivity = 'inf': not a"},
        {"-2.2", HASEL_ERANGE, ":4: [material] relative_permittivity = '-2.2': must be >= 1"},
        {"1e300", HASEL_ERANGE, ":4: [material] relative_permittivity = '1e300': must be >= 1 and <= 10000"},
        {"1e999", HASEL_ERANGE, "'1e999': not a finite number"},
    };
    for (size_t i = 0; i < sizeof eps / sizeof eps[0]; ++i) {
        snprintf(buf, sizeof buf, "%s%s\n", mat, eps[i].value);
        expect_file_error(0, buf, eps[i].status, eps[i].fragment);
    }
    snprintf(buf, sizeof buf, "%s2.2\ndensity = -910\n", mat);
    expect_file_error(0, buf, HASEL_ERANGE, "bad-material.ini:5: [material] density = '-910': must be > 0");
    snprintf(buf, sizeof buf, "%s2.2\nviscosity = 1e7\n", mat);
    expect_file_error(0, buf, HASEL_ERANGE, ":5: [material] viscosity = '1e7': must be > 0 and <= 1e+06");
    const char *mus = "[muscle]\nname = m\nforce_length_c2 = -1\nforce_length_c1 = 2\nforce_length_c0 = 0\n"
                      "length_min = 0.5\nlength_max = 1.5\nhill_a = 0.25\nhill_b = ";
    snprintf(buf, sizeof buf, "%snan\n", mus);
    expect_file_error(1, buf, HASEL_EPARSE, "bad-muscle.ini:9: [muscle] hill_b = 'nan': not a");
    snprintf(buf, sizeof buf, "%s-0.25\n", mus);
    expect_file_error(1, buf, HASEL_ERANGE, ":9: [muscle] hill_b = '-0.25': must be > 0");
    snprintf(buf, sizeof buf, "%s+inf\n", mus);
    expect_file_error(1, buf, HASEL_EPARSE, ":9: [muscle] hill_b = '+inf': not a");
    /* A design with width and voltage as given. */
    const struct { const char *width, *voltage; int status; const char *fragment; } design[] = {
        {"NaN", "7k", HASEL_EPARSE, "bad-design.ini:5: [design] width = 'NaN': not a"},
        {"1e30", "7k", HASEL_ERANGE, "bad-design.ini:5: [design] width = '1e30': must be > 0 and <= 10"},
        {"80m", "-inf", HASEL_EPARSE, "bad-design.ini:8: [design] voltage = '-inf': not a"},
    };
    for (size_t i = 0; i < sizeof design / sizeof design[0]; ++i) {
        snprintf(buf, sizeof buf,
                 "[design]\nname = x\npouch_length = 20m\nelectrode_length = 10m\nwidth = %s\nthickness = 20u\n"
                 "alpha0 = 0.4\nvoltage = %s\n" GOOD_TAIL, design[i].width, design[i].voltage);
        expect_design_error(buf, design[i].status, design[i].fragment);
    }
}

HASEL_TEST_MAIN(
    cmocka_unit_test(test_paper_optimum), cmocka_unit_test(test_all_shipped_files_load),
    cmocka_unit_test(test_design_errors), cmocka_unit_test(test_numbers_refused))
