/* Forces on the load axis, N, positive when pulling (contracting). Kellaris' closed form uses the
 * zipped parallel-plate capacitance only; the energy-consistent force F = 1/2 V^2 (dC/dalpha) /
 * (dx/dalpha) works with any capacitance model and is the one the circuit-coupled dynamics use. */
#ifndef HASEL_FORCE_H
#define HASEL_FORCE_H

#include "capacitance.h"

/* F = cos a / (1 - cos a) eps0 epsr_f w / (4 t) V^2 (seed paper Eq. 4). */
double hasel_force_kellaris(const hasel_pouch *p, double alpha, double voltage);

/* Film tension per unit width set by the zipping at angle alpha and voltage V: Kellaris' force
 * carried by the two free films at their angle alpha to the load axis, F / (2 w cos alpha) =
 * eps0 epsr V^2 / (8 t (1 - cos alpha)); finite at the circle, unlike F / cos alpha of a load at a
 * stop. N/m. */
double hasel_force_zipping_tension(const hasel_fibre *f, double alpha, double voltage);

/* F = 1/2 V^2 dC/dx at alpha for the given model; also returns the capacitance value if c != NULL. */
int hasel_force_energy(const hasel_pouch *p, const hasel_capacitance_type *model, int precision,
                       double alpha, double voltage, double *force, hasel_capacitance_value *c,
                       hasel_error *err);

#endif
