/* The quasi-static curve of one fibre: N states evenly spaced in alpha from alpha0 to alpha_end,
 * with the summary figures a designer reads off it. No time integration, no circuit. */
#ifndef HASEL_CURVE_H
#define HASEL_CURVE_H

#include <stddef.h>

#include "../fibre/breakdown.h"
#include "../fibre/capacitance.h"
#include "../fibre/energy.h"
#include "../fibre/pocket.h"

typedef struct hasel_curve {
    size_t n;
    double *alpha;          /* rad */
    double *zipped_length;  /* m */
    double *strain;         /* 1 */
    double *force;          /* N, energy-consistent, chosen model */
    double *capacitance;    /* F, chosen model */
    double *force_kellaris; /* N, closed form */
    double *length;         /* actuator length, m */
    double *dcapacitance;   /* dC/dalpha, F/rad */
} hasel_curve;

typedef struct hasel_curve_summary {
    const char *model;           /* capacitance model name */
    double alpha_end;            /* rad */
    int stop;                    /* enum hasel_stop flags */
    double max_strain;           /* strain at the stop */
    double blocked_force;        /* force at zero strain, N (chosen model) */
    double blocked_force_kellaris;
    hasel_energy_qs energy;
    hasel_breakdown breakdown;
    double breakdown_voltage;    /* V at which the smaller known margin reaches 1; 0 if unknown */
} hasel_curve_summary;

/* The fluid pocket's two bounds and the field's figure between them beside the ideal stroke
 * (fibre/pocket.h), each its own curve of n states evenly spaced in alpha from its start to its
 * stop. */
#define HASEL_CURVE_POCKET_CASES 3
typedef struct hasel_curve_pocket {
    hasel_pocket_stroke stroke[HASEL_CURVE_POCKET_CASES]; /* HASEL_POCKET_CLAMPED, _SEALS, _FIELD */
    size_t n;
    hasel_pocket_state *state[HASEL_CURVE_POCKET_CASES];  /* n states each */
    /* The residual film over the ideal stop's zipped length, 40 ms (the paper's ramp) and 1 s after
     * it was as thick as the films' own gap; has_drainage = 0 when the liquid has no viscosity. */
    int has_drainage;
    double drainage_time[2];
    hasel_pocket_drainage drainage[2];
} hasel_curve_pocket;

/* NULL when out of memory. */
hasel_curve_pocket *hasel_curve_pocket_alloc(size_t n);
void hasel_curve_pocket_free(hasel_curve_pocket *c);
int hasel_curve_pocket_compute(hasel_curve_pocket *c, const hasel_pouch *p, const hasel_pocket_film *film,
                               double viscosity, const hasel_capacitance_type *model, int precision,
                               hasel_error *err);

hasel_curve *hasel_curve_alloc(size_t n);
void hasel_curve_free(hasel_curve *c);

/* Fills c (its n states) and s for the pouch at its voltage. */
int hasel_curve_compute(hasel_curve *c, hasel_curve_summary *s, const hasel_pouch *p,
                        const hasel_capacitance_type *model, int precision, hasel_error *err);

#endif
