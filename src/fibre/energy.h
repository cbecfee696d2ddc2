/* Quasi-static energy of one activation at constant voltage V (docs/model.md section 4).
 * Cycle: charge the pouch at rest to V (supply C0 V^2), let it contract quasi-statically at V to a
 * final angle (supply V^2 (C1 - C0)), hold. Supply total V^2 C1; the field then stores C1 V^2 / 2.
 *  - available work: the whole stroke against a load that follows the force, 1/2 V^2 (C_end - C0);
 *  - best constant-load work: max over loads P of P * x(P), x(P) the stroke at which the force first
 *    falls to P (what lifting a weight captures: the rectangle under the force-stroke curve).
 * Efficiencies are work / supply; "recovering" also credits the field energy a driver could return. */
#ifndef HASEL_ENERGY_H
#define HASEL_ENERGY_H

#include "capacitance.h"

typedef struct hasel_energy_qs {
    double capacitance_start;    /* C(alpha0), F */
    double capacitance_end;      /* C(alpha_end), F */
    double supply;               /* V^2 C_end, J */
    double available_work;       /* 1/2 V^2 (C_end - C0), J */
    double efficiency_available; /* available_work / supply */
    double best_load;            /* P maximising P x(P), N */
    double best_load_stroke;     /* x(P), m */
    double best_load_strain;     /* x(P) / h0 */
    double best_load_work;       /* P x(P), J */
    double best_load_supply;     /* V^2 C(alpha(P)), J */
    double efficiency_best_load; /* best_load_work / best_load_supply */
    double efficiency_best_load_recovering; /* best_load_work / (supply - field energy returned) */
    double no_load_strain;       /* strain where the force first reaches 0 (or the stop), quasi-static */
} hasel_energy_qs;

/* grid: number of states for the search (>= 3); the maximum is refined between grid points. */
int hasel_energy_quasistatic(const hasel_pouch *p, const hasel_capacitance_type *model, int precision,
                             double voltage, size_t grid, hasel_energy_qs *e, hasel_error *err);

#endif
