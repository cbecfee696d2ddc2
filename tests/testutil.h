/* Shared helpers for the cmocka tests: tolerance assertions that print both values and the
 * reference they were compared with, so a failure says what disagreed and by how much. */
#ifndef HASEL_TESTUTIL_H
#define HASEL_TESTUTIL_H

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>

#include <cmocka.h>

/* |actual - expected| <= abstol + reltol |expected| */
#define assert_close(actual, expected, reltol, abstol) \
    hasel_assert_close((actual), (expected), (reltol), (abstol), #actual, __FILE__, __LINE__)

static inline void hasel_assert_close(double a, double e, double rel, double abs_, const char *what,
                                      const char *file, int line)
{
    if (!(isfinite(a) && fabs(a - e) <= abs_ + rel * fabs(e))) {
        print_error("%s:%d: %s = %.17g, expected %.17g (rel tol %g, abs tol %g, rel err %.3g)\n", file, line,
                    what, a, e, rel, abs_, e != 0 ? fabs(a - e) / fabs(e) : fabs(a - e));
        _fail(file, line);
    }
}

#endif
