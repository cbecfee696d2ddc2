/* Closed-form and energy-consistent forces (see force.h). */
#include "force.h"

#include <math.h>

#include "geometry.h"

double hasel_force_kellaris(const hasel_pouch *p, double alpha, double voltage)
{
    const hasel_fibre *f = &p->fibre;
    const double half = sin(0.5 * alpha);
    const double one_minus_cos = 2.0 * half * half; /* 1 - cos a without cancellation */
    return cos(alpha) / one_minus_cos * HASEL_EPS0 * f->eps_film * f->width / (4.0 * f->thickness) * voltage *
           voltage;
}

int hasel_force_energy(const hasel_pouch *p, const hasel_capacitance_type *model, int precision,
                       double alpha, double voltage, double *force, hasel_capacitance_value *c,
                       hasel_error *err)
{
    hasel_capacitance_value v;
    int s = model->eval(p, alpha, precision, &v, err);
    if (s != HASEL_OK) return s;
    hasel_kinematics k;
    hasel_geometry_eval(p, alpha, &k);
    if (!(k.dcontraction > 0.0))
        return hasel_error_set(err, HASEL_EINTERNAL, "dx/dalpha = %g at alpha = %g rad is not positive",
                               k.dcontraction, alpha);
    *force = 0.5 * voltage * voltage * v.dcapacitance / k.dcontraction;
    if (c != NULL) *c = v;
    return HASEL_OK;
}

double hasel_force_zipping_tension(const hasel_fibre *f, double alpha, double voltage)
{
    const double half = sin(0.5 * alpha);
    return HASEL_EPS0 * f->eps_film * voltage * voltage / (8.0 * f->thickness * 2.0 * half * half);
}
