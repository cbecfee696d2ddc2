/* Engineering-notation parsing: SPICE scale factors, unit symbols, and the inputs it must refuse.
 * Reference: the SPICE scale-factor table (ngspice manual, section 2.3.2 "Numbers"). */
#include "testutil.h"

#include <string.h>

#include "units.h"

static double parse_ok(const char *text)
{
    double x = -1.0;
    hasel_error err = {0};
    int s = hasel_units_parse(text, "value", &x, &err);
    if (s != HASEL_OK) print_error("'%s': %s\n", text, err.message);
    assert_int_equal(s, HASEL_OK);
    return x;
}

static void test_scale_factors(void **state)
{
    (void)state;
    /* Values from the SPICE table; tolerance: one rounding of the decimal multiply. */
    const struct { const char *text; double value; } cases[] = {
        {"20u", 20e-6}, {"7.6k", 7600.0}, {"80m", 0.08}, {"1meg", 1e6}, {"1MEG", 1e6}, {"2.5g", 2.5e9},
        {"3t", 3e12}, {"10p", 10e-12}, {"4n", 4e-9}, {"5f", 5e-15}, {"1e-3", 1e-3}, {"-2.5", -2.5},
        {"  42  ", 42.0}, {"0.4", 0.4}, {".5", 0.5}, {"1.5e3", 1500.0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i)
        assert_close(parse_ok(cases[i].text), cases[i].value, 4e-16, 0.0);
}

static void test_units_ignored(void **state)
{
    (void)state;
    const struct { const char *text; double value; } cases[] = {
        {"20um", 20e-6}, {"8kV", 8000.0}, {"10pF", 10e-12}, {"20mm", 0.02}, {"40ms", 0.04}, {"1Pa", 1.0},
        {"2.5GPa", 2.5e9}, {"150megPa", 150e6}, {"5s", 5.0}, {"1Hz", 1.0}, {"0.4rad", 0.4}, {"7.6kohm", 7600.0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i)
        assert_close(parse_ok(cases[i].text), cases[i].value, 4e-16, 0.0);
}

static void expect_error(const char *text, int status, const char *fragment)
{
    double x = 123.0;
    hasel_error err = {0};
    int s = hasel_units_parse(text, "thickness", &x, &err);
    assert_int_equal(s, status);
    assert_true(x == 123.0); /* untouched on error */
    if (strstr(err.message, fragment) == NULL) print_error("'%s' gave '%s'\n", text, err.message);
    assert_non_null(strstr(err.message, fragment));
    assert_non_null(strstr(err.message, "thickness")); /* the message names the key */
}

static void test_refused(void **state)
{
    (void)state;
    expect_error("nan", HASEL_EPARSE, "not a");
    expect_error("inf", HASEL_EPARSE, "not a");
    expect_error("-inf", HASEL_EPARSE, "not a");
    expect_error("0x10", HASEL_EPARSE, "finite decimal");
    expect_error("abc", HASEL_EPARSE, "not a number");
    expect_error("", HASEL_EPARSE, "not a number");
    expect_error("12 apples", HASEL_EPARSE, "unknown suffix");
    expect_error("150MPa", HASEL_EPARSE, "milli");
    expect_error("3M", HASEL_EPARSE, "milli");
    expect_error("1F", HASEL_EPARSE, "ambiguous");
    expect_error("3N", HASEL_EPARSE, "ambiguous");
    expect_error("1e999", HASEL_ERANGE, "finite");
    expect_error("1e308k", HASEL_ERANGE, "finite");
}

static void test_range(void **state)
{
    (void)state;
    double x = 0;
    hasel_error err = {0};
    assert_int_equal(hasel_units_parse_range("0", "t", 0.0, 1, 1.0, &x, &err), HASEL_ERANGE);
    assert_non_null(strstr(err.message, "must be >"));
    hasel_error_clear(&err);
    assert_int_equal(hasel_units_parse_range("0", "t", 0.0, 0, 1.0, &x, &err), HASEL_OK);
    assert_int_equal(hasel_units_parse_range("2", "t", 0.0, 0, 1.0, &x, &err), HASEL_ERANGE);
}

/* Figures pick the prefix that puts the largest value in [1, 1000): 0.25 A is 250 mA, never
 * "250000 uA"; text reads back through the parser to the same number. */
static void test_prefix_and_format(void **state)
{
    (void)state;
    static const struct { double x; const char *prefix; double scale; } cases[] = {
        {0.25, "m", 1e3}, {86.0, "", 1.0}, {1e-4, "u", 1e6}, {7600.0, "k", 1e-3}, {999.0, "", 1.0},
        {1000.0, "k", 1e-3}, {-2.5e-12, "p", 1e12}, {0.0, "", 1.0}, {NAN, "", 1.0}, {1e-18, "f", 1e15}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        double scale = 0.0;
        assert_string_equal(hasel_units_prefix(cases[i].x, &scale), cases[i].prefix);
        assert_close(scale, cases[i].scale, 1e-15, 0.0);
    }
    static const double back[] = {7.99211e3, 2.165e-6, 1.2e6, 48.338e-3, -8.12196e3, 6.321204};
    for (size_t i = 0; i < sizeof back / sizeof back[0]; ++i) {
        char text[32];
        hasel_units_format(back[i], text, sizeof text);
        double v = 0.0;
        hasel_error err = {0};
        assert_int_equal(hasel_units_parse(text, "x", &v, &err), HASEL_OK);
        assert_close(v, back[i], 1e-6, 0.0);
    }
    char text[32];
    hasel_units_format(1.2e6, text, sizeof text);
    assert_string_equal(text, "1.2meg"); /* SPICE's mega, not its milli */
}

HASEL_TEST_MAIN(
    cmocka_unit_test(test_scale_factors), cmocka_unit_test(test_units_ignored), cmocka_unit_test(test_refused),
    cmocka_unit_test(test_range), cmocka_unit_test(test_prefix_and_format))
