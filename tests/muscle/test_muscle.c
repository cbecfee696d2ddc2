/* Muscle reference curves at hand-computed points of Eq. 1 and the algebra of Hill's Eq. 2. */
#include "testutil.h"

#include "muscle/muscle.h"

static void test_force_length_points(void **state)
{
    (void)state;
    hasel_muscle m = hasel_muscle_default();
    double F;
    /* Hand values of -13.43 x^2 + 28.23 x - 13.96. */
    assert_int_equal(hasel_muscle_force_length(&m, 1.0, &F, NULL), HASEL_OK);
    assert_close(F, 0.84, 1e-14, 0.0);
    assert_int_equal(hasel_muscle_force_length(&m, 0.8, &F, NULL), HASEL_OK);
    assert_close(F, 0.0288, 0.0, 1e-13);
    assert_int_equal(hasel_muscle_force_length(&m, 1.3, &F, NULL), HASEL_OK);
    assert_close(F, -13.43 * 1.69 + 28.23 * 1.3 - 13.96, 0.0, 1e-13); /* cancels: absolute tolerance */
    /* Vertex at x = 28.23 / 26.86 with value c0 - c1^2 / (4 c2). */
    assert_int_equal(hasel_muscle_force_length(&m, 28.23 / 26.86, &F, NULL), HASEL_OK);
    assert_close(F, -13.96 + 28.23 * 28.23 / (4 * 13.43), 1e-13, 0.0);
    assert_int_equal(hasel_muscle_force_length(&m, 0.79, &F, NULL), HASEL_ERANGE);
    assert_int_equal(hasel_muscle_force_length(&m, 1.31, &F, NULL), HASEL_ERANGE);
}

static void test_force_velocity(void **state)
{
    (void)state;
    hasel_muscle m = hasel_muscle_default();
    double F;
    /* Isometric: v = 0 gives F_L. */
    assert_int_equal(hasel_muscle_force_velocity(&m, 0.84, 0.0, &F, NULL), HASEL_OK);
    assert_close(F, 0.84, 1e-14, 0.0);
    /* Unloaded shortening: F = 0 at v = F_L b / a. */
    assert_int_equal(hasel_muscle_force_velocity(&m, 1.0, 0.12 / 0.41, &F, NULL), HASEL_OK);
    assert_close(F, 0.0, 0.0, 1e-14);
    /* The hyperbola: (F + a)(v + b) = (F_L + a) b at every v. */
    for (int i = 0; i <= 10; ++i) {
        double v = i / 10.0;
        assert_int_equal(hasel_muscle_force_velocity(&m, 0.9, v, &F, NULL), HASEL_OK);
        assert_close((F + 0.41) * (v + 0.12), (0.9 + 0.41) * 0.12, 1e-14, 0.0);
    }
    assert_int_equal(hasel_muscle_force_velocity(&m, 1.0, 1.5, &F, NULL), HASEL_ERANGE);
}

HASEL_TEST_MAIN(
    cmocka_unit_test(test_force_length_points), cmocka_unit_test(test_force_velocity))
