/* Electric fields that limit a pouch, and their margins (strength / field; > 1 is safe).
 * Film: the two films in series in the zipped region carry V / (2t). Liquid: at the zipping front
 * the liquid sliver is in series with the films; as its gap goes to zero its field tends to the
 * upper bound (epsr_f / epsr_l) V / (2t), which is the estimate used. */
#ifndef HASEL_BREAKDOWN_H
#define HASEL_BREAKDOWN_H

#include "fibre.h"

typedef struct hasel_breakdown {
    double film_field;    /* V/m */
    double liquid_field;  /* V/m */
    double film_margin;   /* film strength / film field; 0 when the strength or field is unknown or 0 */
    double liquid_margin; /* liquid strength / liquid field; same convention */
} hasel_breakdown;

void hasel_breakdown_eval(const hasel_pouch *p, double voltage, hasel_breakdown *b);

/* The voltage at which the smaller known margin reaches 1, V (0 if no strength is known). */
double hasel_breakdown_voltage(const hasel_pouch *p);

#endif
