/* Capacitance models of a pouch behind one interface, in the manner of gsl_rng_type: a table of
 * const types, each giving C(alpha) and dC/dalpha. Adding a model is adding a row. The same C
 * feeds the circuit and the force, so the energy books can close. */
#ifndef HASEL_CAPACITANCE_H
#define HASEL_CAPACITANCE_H

#include "fibre.h"

/* Precision of the complete elliptic integrals (values equal GSL's gsl_mode_t). */
enum hasel_precision { HASEL_PREC_DOUBLE = 0, HASEL_PREC_SINGLE = 1, HASEL_PREC_APPROX = 2 };

typedef struct hasel_capacitance_value {
    double capacitance;  /* C, F */
    double dcapacitance; /* dC/dalpha, F/rad */
    double zipped;       /* parallel-plate part of the zipped region, F */
    double inner;        /* field in the liquid wedge ahead of the zipping front, F */
    double outer;        /* field outside the pouch, F */
} hasel_capacitance_value;

typedef struct hasel_capacitance_type {
    const char *name;
    const char *description;
    int (*eval)(const hasel_pouch *p, double alpha, int precision, hasel_capacitance_value *out,
                hasel_error *err);
} hasel_capacitance_type;

extern const hasel_capacitance_type hasel_capacitance_parallel_plate;
extern const hasel_capacitance_type hasel_capacitance_elliptic;

/* NULL-terminated list of all models, for help texts and lookups. */
extern const hasel_capacitance_type *const hasel_capacitance_types[];

/* The model called name, or NULL. */
const hasel_capacitance_type *hasel_capacitance_find(const char *name);

/* Normalised capacitance of a wedge of opening angle theta with electrodes on both faces from
 * radius r to R, per unit length and unit permittivity (conformal map z -> z^(pi/theta), then the
 * coplanar-strip result K(k')/(2 K(k)) with k = (r/R)^(pi/theta)). Written in q = (pi/theta) ln(R/r):
 * g = K(k')/(2K(k)), dg/dq = pi / (4 k'^2 K(k)^2) (Legendre's relation). */
int hasel_capacitance_wedge(double q, int precision, double *g, double *dg_dq, hasel_error *err);

#endif
