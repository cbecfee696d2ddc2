/* Breakdown fields and margins (see breakdown.h). */
#include "breakdown.h"

#include <math.h>

#define PASCHEN_A 11.251   /* 1/(Pa m): 15 /(cm Torr) */
#define PASCHEN_B 273.77   /* V/(Pa m): 365 V/(cm Torr) */
#define PASCHEN_GAMMA 0.01 /* secondary electron emission coefficient */
#define ATMOSPHERE 101325.0

double hasel_breakdown_paschen_air(double gap)
{
    const double lg = log(log(1.0 + 1.0 / PASCHEN_GAMMA));
    const double pd_min = exp(1.0 + lg) / PASCHEN_A; /* where the curve has its minimum */
    double pd = ATMOSPHERE * gap;
    if (pd < pd_min) pd = pd_min;
    return PASCHEN_B * pd / (log(PASCHEN_A * pd) - lg);
}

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
    b->air_gap = 2.0 * f->electrode_clearance + 2.0 * f->thickness;
    b->air_margin = voltage > 0.0 ? hasel_breakdown_paschen_air(b->air_gap) / voltage : 0.0;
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

int hasel_margin_known(double margin) { return margin > 0.0; }

int hasel_margin_lower(double *min, double margin)
{
    if (!hasel_margin_known(margin) || (hasel_margin_known(*min) && !(margin < *min))) return 0;
    *min = margin;
    return 1;
}
