/* Bracketed roots by GSL's Brent solver for hasel functions with a status (see root.h). GSL's
 * gsl_function returns a bare double: a failed evaluation returns NaN, which GSL reports as
 * GSL_EBADFUNC, and the status kept in the trampoline's context says what really happened. */
#include "root.h"

#include <math.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#define ROOT_MAX_ITER 200

typedef struct {
    hasel_root_fn fn;
    void *ctx;
    hasel_error *err;
    int status;
} trampoline;

static double evaluate(double x, void *params)
{
    trampoline *t = params;
    if (t->status != HASEL_OK) return NAN;
    double g = NAN;
    t->status = t->fn(t->ctx, x, &g, t->err);
    return t->status == HASEL_OK ? g : NAN;
}

int hasel_root_brent(hasel_root_fn fn, void *ctx, double lo, double hi, double xabs, double xrel, double *root,
                     hasel_error *err)
{
    trampoline t = {fn, ctx, err, HASEL_OK};
    gsl_function f = {evaluate, &t};
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (s == NULL) return hasel_error_set(err, HASEL_ENOMEM, "root search: out of memory");
    int st = gsl_root_fsolver_set(s, &f, lo, hi);
    int iter = 0;
    while (st == GSL_SUCCESS && iter++ < ROOT_MAX_ITER) {
        st = gsl_root_fsolver_iterate(s);
        if (st != GSL_SUCCESS) break;
        st = gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), xabs, xrel);
        if (st == GSL_SUCCESS) break;
        st = st == GSL_CONTINUE ? GSL_SUCCESS : st;
    }
    const double x = gsl_root_fsolver_root(s);
    gsl_root_fsolver_free(s);
    if (t.status != HASEL_OK) return t.status;
    if (st == GSL_EINVAL)
        return hasel_error_set(err, HASEL_EINVAL, "root search: [%.17g, %.17g] does not bracket a sign change", lo, hi);
    if (st != GSL_SUCCESS || iter > ROOT_MAX_ITER)
        return hasel_error_set(err, HASEL_ESOLVER, "root search in [%.17g, %.17g] failed after %d iterations: %s", lo,
                               hi, iter, st != GSL_SUCCESS ? gsl_strerror(st) : "no convergence");
    *root = x;
    return HASEL_OK;
}
