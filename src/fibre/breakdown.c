/* Breakdown fields and margins (see breakdown.h). */
#include "breakdown.h"

static double margin(double strength, double field)
{
    return (strength > 0.0 && field > 0.0) ? strength / field : 0.0;
}

void hasel_breakdown_eval(const hasel_pouch *p, double voltage, hasel_breakdown *b)
{
    const hasel_fibre *f = &p->fibre;
    b->film_field = voltage / (2.0 * f->thickness);
    b->liquid_field = f->eps_film / f->eps_liquid * b->film_field;
    b->film_margin = margin(f->film_breakdown_field, b->film_field);
    b->liquid_margin = margin(f->liquid_breakdown_field, b->liquid_field);
}

double hasel_breakdown_voltage(const hasel_pouch *p)
{
    const hasel_fibre *f = &p->fibre;
    double v = 0.0;
    if (f->film_breakdown_field > 0.0) v = f->film_breakdown_field * 2.0 * f->thickness;
    if (f->liquid_breakdown_field > 0.0) {
        double vl = f->liquid_breakdown_field * 2.0 * f->thickness * f->eps_liquid / f->eps_film;
        if (v == 0.0 || vl < v) v = vl;
    }
    return v;
}
