/* Quasi-static energy and efficiency figures (see energy.h). */
#include "energy.h"

#include <math.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_min.h>

#include "force.h"
#include "geometry.h"

typedef struct {
    const hasel_pouch *p;
    const hasel_capacitance_type *model;
    int precision;
    double voltage;
    int status;
    hasel_error *err;
} load_work_problem;

/* -P x at alpha, with P the force there: the work of a constant load stopped at alpha. */
static double negative_load_work(double alpha, void *params)
{
    load_work_problem *q = params;
    double F = 0.0;
    int s = hasel_force_energy(q->p, q->model, q->precision, alpha, q->voltage, &F, NULL, q->err);
    if (s != HASEL_OK) { q->status = s; return 0.0; }
    hasel_kinematics k;
    hasel_geometry_eval(q->p, alpha, &k);
    return -F * k.contraction;
}

static int refine_maximum(load_work_problem *q, double lo, double mid, double hi, double *alpha_best)
{
    gsl_function fn = {negative_load_work, q};
    gsl_min_fminimizer *m = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
    if (m == NULL) return hasel_error_set(q->err, HASEL_ENOMEM, "cannot allocate the minimiser");
    int s = gsl_min_fminimizer_set(m, &fn, mid, lo, hi);
    for (int iter = 0; s == GSL_SUCCESS && iter < 100; ++iter) {
        s = gsl_min_fminimizer_iterate(m);
        if (s != GSL_SUCCESS) break;
        s = gsl_min_test_interval(gsl_min_fminimizer_x_lower(m), gsl_min_fminimizer_x_upper(m), 1e-12, 0.0);
        if (s == GSL_SUCCESS) break;
        if (s == GSL_CONTINUE) s = GSL_SUCCESS;
    }
    *alpha_best = gsl_min_fminimizer_x_minimum(m);
    gsl_min_fminimizer_free(m);
    if (q->status != HASEL_OK) return q->status;
    /* Not converging to 1e-12 rad is no failure of the figure: the grid point stays a bound. */
    return HASEL_OK;
}

int hasel_energy_quasistatic(const hasel_pouch *p, const hasel_capacitance_type *model, int precision,
                             double voltage, size_t grid, hasel_energy_qs *e, hasel_error *err)
{
    if (grid < 3) return hasel_error_set(err, HASEL_EINVAL, "energy search grid %zu: need >= 3 states", grid);
    const double a0 = p->fibre.alpha0, a1 = p->alpha_end, V2 = voltage * voltage;
    hasel_capacitance_value c0, c1;
    int s = model->eval(p, a0, precision, &c0, err);
    if (s == HASEL_OK) s = model->eval(p, a1, precision, &c1, err);
    if (s != HASEL_OK) return s;
    e->capacitance_start = c0.capacitance;
    e->capacitance_end = c1.capacitance;
    e->supply = V2 * c1.capacitance;
    e->available_work = 0.5 * V2 * (c1.capacitance - c0.capacitance);
    e->efficiency_available = e->supply > 0.0 ? e->available_work / e->supply : 0.0;

    /* A constant load P rises until the force first falls to P: the running minimum of F. */
    load_work_problem q = {p, model, precision, voltage, HASEL_OK, err};
    double best = 0.0, running_min = INFINITY, prev_F = INFINITY;
    size_t best_i = 0;
    int best_is_local_max = 0, found_zero = 0;
    hasel_kinematics k;
    e->no_load_strain = 0.0;
    for (size_t i = 0; i < grid; ++i) {
        double a = (i + 1 == grid) ? a1 : a0 + (a1 - a0) * (double)i / (double)(grid - 1);
        double F = 0.0;
        s = hasel_force_energy(p, model, precision, a, voltage, &F, NULL, err);
        if (s != HASEL_OK) return s;
        hasel_geometry_eval(p, a, &k);
        if (!found_zero) {
            if (F <= 0.0 && i > 0) {
                /* Interpolate the zero crossing between the two grid states. */
                hasel_kinematics kp;
                double ap = a0 + (a1 - a0) * (double)(i - 1) / (double)(grid - 1);
                hasel_geometry_eval(p, ap, &kp);
                double w = prev_F / (prev_F - F);
                e->no_load_strain = kp.strain + w * (k.strain - kp.strain);
                found_zero = 1;
            } else if (F <= 0.0) {
                found_zero = 1;
            } else {
                e->no_load_strain = k.strain;
            }
        }
        prev_F = F;
        if (F < running_min) running_min = F;
        double work = running_min * k.contraction;
        if (work > best) {
            best = work;
            best_i = i;
            best_is_local_max = (F == running_min);
        }
    }
    double alpha_best = a0 + (a1 - a0) * (double)best_i / (double)(grid - 1);
    if (best_i + 1 == grid) alpha_best = a1;
    if (best > 0.0 && best_is_local_max && best_i > 0 && best_i + 1 < grid) {
        double lo = a0 + (a1 - a0) * (double)(best_i - 1) / (double)(grid - 1);
        double hi = a0 + (a1 - a0) * (double)(best_i + 1) / (double)(grid - 1);
        double refined = alpha_best;
        s = refine_maximum(&q, lo, alpha_best, hi, &refined);
        if (s != HASEL_OK) return s;
        if (-negative_load_work(refined, &q) > best) alpha_best = refined;
        if (q.status != HASEL_OK) return q.status;
    }
    double F = 0.0;
    hasel_capacitance_value cb;
    s = hasel_force_energy(p, model, precision, alpha_best, voltage, &F, &cb, err);
    if (s != HASEL_OK) return s;
    hasel_geometry_eval(p, alpha_best, &k);
    if (best > 0.0 && F * k.contraction < best) {
        /* Grid maximum sits on the running minimum's plateau: keep the grid's load level. */
        F = best / k.contraction;
    }
    e->best_load = best > 0.0 ? F : 0.0;
    e->best_load_stroke = best > 0.0 ? k.contraction : 0.0;
    e->best_load_strain = best > 0.0 ? k.strain : 0.0;
    e->best_load_work = e->best_load * e->best_load_stroke;
    e->best_load_supply = V2 * cb.capacitance;
    e->efficiency_best_load = e->best_load_supply > 0.0 ? e->best_load_work / e->best_load_supply : 0.0;
    const double returned = 0.5 * V2 * cb.capacitance;
    e->efficiency_best_load_recovering =
        e->best_load_supply > returned ? e->best_load_work / (e->best_load_supply - returned) : 0.0;
    return HASEL_OK;
}
