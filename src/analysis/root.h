/* A bracketed scalar root with GSL's Brent solver (gsl_root_fsolver_brent), for functions that can
 * fail with a hasel status: the equilibrium searches of severity.c and bundle.c. */
#ifndef HASEL_ROOT_H
#define HASEL_ROOT_H

#include "../status.h"

/* g(x) into *g; a status other than HASEL_OK ends the search with that status. */
typedef int (*hasel_root_fn)(void *ctx, double x, double *g, hasel_error *err);

/* The root of g in [lo, hi], where g(lo) and g(hi) do not have the same sign (either may be 0), to
 * |bracket| <= xabs + xrel min(|lo|, |hi|). A function of a jump changing sign gives the jump.
 * HASEL_EINVAL if the ends have the same sign, HASEL_ESOLVER if 200 iterations do not converge
 * or g is not finite, HASEL_ENOMEM, or g's own status. Needs GSL's error handler off. */
int hasel_root_brent(hasel_root_fn fn, void *ctx, double lo, double hi, double xabs, double xrel, double *root,
                     hasel_error *err);

#endif
