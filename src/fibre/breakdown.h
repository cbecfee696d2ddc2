/* Electric fields that limit a pouch, and their margins (strength / field; > 1 is safe).
 * Film: the two films in series in the zipped region carry V / (2t). Liquid: at the zipping front
 * the liquid sliver is in series with the films; as its gap goes to zero its field tends to the
 * upper bound (epsr_f / epsr_l) V / (2t), which is the estimate used. Air: the electrodes sit on the
 * outside of the films, set back from the film's lateral edges by electrode_clearance; the
 * shortest path through air from one electrode to the other runs round the edge, 2 c + 2 t long,
 * and its strength is Paschen's for that gap (docs/cosimulation.md, "Breakdown margins"). */
#ifndef HASEL_BREAKDOWN_H
#define HASEL_BREAKDOWN_H

#include "fibre.h"

typedef struct hasel_breakdown {
    double film_field;    /* V/m */
    double liquid_field;  /* V/m */
    double film_margin;   /* film strength / film field; 0 when the strength or field is unknown or 0 */
    double liquid_margin; /* liquid strength / liquid field; same convention */
    double air_gap;       /* m: shortest path through air between the electrodes (around the film edge) */
    double air_margin;    /* Paschen breakdown voltage of that gap / voltage; 0 when voltage is 0 */
} hasel_breakdown;

/* Film and liquid fields and margins (air_gap and air_margin are set too). */
void hasel_breakdown_eval(const hasel_pouch *p, double voltage, hasel_breakdown *b);

/* A margin of 0 is "not known" (no field: no voltage yet, or no strength given), the convention
 * of hasel_breakdown, hasel_transient_result and hasel_cosim_margins. The smallest margin over a run
 * is kept with hasel_margin_lower: it returns 1 (and sets *min) when margin is known and below
 * *min, or *min is still unknown; an unknown margin never replaces a known one. Summaries print an
 * unknown margin as null (hasel_margin_known). */
int hasel_margin_known(double margin);
int hasel_margin_lower(double *min, double margin);

/* Paschen's law for air at 101.325 kPa: breakdown voltage of a uniform gap d, V (constants
 * A = 15 /(cm Torr), B = 365 V/(cm Torr), secondary emission 0.01; below the Paschen minimum,
 * about 11 um, the minimum itself, which is the conservative value). */
double hasel_breakdown_paschen_air(double gap);

/* The voltage at which the smaller known margin reaches 1, V (0 if no strength is known). */
double hasel_breakdown_voltage(const hasel_pouch *p);

#endif
