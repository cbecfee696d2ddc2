/* The fibre for tools outside haselsim: a table of the quasi-static charge Q(V) of one fibre under a
 * constant load, and its SPICE subcircuit (`haselsim curve --format spice`, docs/spice-export.md).
 * The table is parametrised by the pouch angle: for a load P the fibre is held at rest until the
 * electrostatic force 1/2 V^2 (dC/dalpha)/(dx/dalpha) reaches P, then sits where it equals P, so
 * each angle of the stroke has the closed-form voltage V = sqrt(P / f(alpha)), f = F / V^2. */
#ifndef HASEL_SPICE_EXPORT_H
#define HASEL_SPICE_EXPORT_H

#include <stdio.h>

#include "../fibre/capacitance.h"

typedef struct hasel_spice_table {
    size_t points;        /* stroke nodes, as allocated */
    size_t n;             /* nodes, including |V| = 0 and the onset */
    double *voltage;      /* |V|, V, strictly increasing from 0 to vmax */
    double *alpha;        /* rad */
    double *capacitance;  /* Q / V = C(alpha(V)), F */
    double *strain;       /* 1 */
    double *contraction;  /* m */
    double load;          /* N */
    double vmax;          /* V, the table's upper end */
    double onset;         /* V at which the fibre leaves rest (>= vmax: never on the table) */
    double stop_voltage;  /* V at which it reaches the stop; 0 when not reached by vmax */
    double err_charge;    /* largest relative error of Q at the midpoints between nodes */
    double err_strain;    /* largest strain error at the midpoints, over the strain at vmax (0 if none) */
} hasel_spice_table;

/* points: nodes along the stroke (2 to 1e6); the table adds |V| = 0 (and vmax past a stop). NULL
 * when out of memory or out of range. The table is empty (n = 0) until computed. */
hasel_spice_table *hasel_spice_table_alloc(size_t points);
void hasel_spice_table_free(hasel_spice_table *t);

/* Fills t for the pouch under load (N, > 0) from |V| = 0 to vmax (V, > 0). Refuses (HASEL_EINVAL)
 * a design whose F / V^2 rises somewhere on the loaded stroke: there the fibre snaps through and
 * its Q(V) is hysteretic, which no single table describes. */
int hasel_spice_table_compute(hasel_spice_table *t, const hasel_pouch *p, const hasel_capacitance_type *model,
                              int precision, double load, double vmax, hasel_error *err);

/* The subcircuit's own interpolation at any V (both signs): Q (C) and strain, as ngspice computes
 * them from the written table (linear in |V| for Q/V and strain, held beyond vmax); 0 if empty. */
void hasel_spice_table_eval(const hasel_spice_table *t, double v, double *charge, double *strain);

typedef struct hasel_spice_meta {
    const char *subckt;      /* subcircuit name (default "hasel_fibre") */
    const char *generator;   /* e.g. "haselsim 0.9.0" */
    const char *command;     /* the command line, for the header (sanitised when written) */
    const char *design_file; /* NULL: the built-in default design */
    const char *design_name; /* NULL or "" when none */
    const char *model;       /* capacitance model name */
    const char *precision;   /* elliptic integrals precision name */
} hasel_spice_meta;

/* Valid subcircuit names: a letter or '_', then letters, digits, '_' (at most 48 characters). */
int hasel_spice_name_check(const char *name, hasel_error *err);

/* Writes the library: the header (what, from what, numbers with units), <subckt> (two pins, the
 * stand-in's interface) and <subckt>_strain (a third pin carrying the strain). */
int hasel_spice_write(FILE *fp, const hasel_spice_table *t, const hasel_pouch *p, const hasel_spice_meta *m,
                      hasel_error *err);

#endif
