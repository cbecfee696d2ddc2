/* Quasi-static curve and summary (see curve.h). */
#include "curve.h"

#include <math.h>
#include <stdlib.h>

#include "../fibre/force.h"
#include "../fibre/geometry.h"

#define CURVE_COLUMNS 8
#define ENERGY_GRID 2001 /* states for the best-load search, independent of the printed N */

hasel_curve *hasel_curve_alloc(size_t n)
{
    if (n < 2) return NULL;
    hasel_curve *c = malloc(sizeof *c);
    if (c == NULL) return NULL;
    double *block = malloc(CURVE_COLUMNS * n * sizeof *block);
    if (block == NULL) { free(c); return NULL; }
    c->n = n;
    double **cols[CURVE_COLUMNS] = {&c->alpha, &c->zipped_length, &c->strain, &c->force,
                                    &c->capacitance, &c->force_kellaris, &c->length, &c->dcapacitance};
    for (size_t j = 0; j < CURVE_COLUMNS; ++j) *cols[j] = block + j * n;
    return c;
}

void hasel_curve_free(hasel_curve *c)
{
    if (c == NULL) return;
    free(c->alpha); /* the first column owns the block */
    free(c);
}

int hasel_curve_compute(hasel_curve *c, hasel_curve_summary *s, const hasel_pouch *p,
                        const hasel_capacitance_type *model, int precision, hasel_error *err)
{
    const double a0 = p->fibre.alpha0, a1 = p->alpha_end, V = p->fibre.voltage;
    for (size_t i = 0; i < c->n; ++i) {
        /* The last state is exactly the stop, not a rounding of it. */
        double a = (i + 1 == c->n) ? a1 : a0 + (a1 - a0) * (double)i / (double)(c->n - 1);
        hasel_kinematics k;
        hasel_geometry_eval(p, a, &k);
        hasel_capacitance_value cv;
        int st = hasel_force_energy(p, model, precision, a, V, &c->force[i], &cv, err);
        if (st != HASEL_OK) return st;
        c->alpha[i] = a;
        c->zipped_length[i] = k.zipped_length;
        c->strain[i] = k.strain;
        c->capacitance[i] = cv.capacitance;
        c->dcapacitance[i] = cv.dcapacitance;
        c->force_kellaris[i] = hasel_force_kellaris(p, a, V);
        c->length[i] = k.length;
        const double row[] = {c->force[i], c->capacitance[i], c->force_kellaris[i], c->strain[i]};
        for (size_t j = 0; j < sizeof row / sizeof row[0]; ++j)
            if (!isfinite(row[j]))
                return hasel_error_set(err, HASEL_ESOLVER, "non-finite value at alpha = %.17g rad", a);
    }
    s->model = model->name;
    s->alpha_end = a1;
    s->stop = p->stop;
    s->max_strain = c->strain[c->n - 1];
    s->blocked_force = c->force[0];
    s->blocked_force_kellaris = c->force_kellaris[0];
    int st = hasel_energy_quasistatic(p, model, precision, V, ENERGY_GRID, &s->energy, err);
    if (st != HASEL_OK) return st;
    hasel_breakdown_eval(p, V, &s->breakdown);
    s->breakdown_voltage = hasel_breakdown_voltage(p);
    return HASEL_OK;
}

hasel_curve_pocket *hasel_curve_pocket_alloc(size_t n)
{
    if (n < 2) return NULL;
    hasel_curve_pocket *c = calloc(1, sizeof *c);
    if (c == NULL) return NULL;
    c->n = n;
    c->state[0] = calloc(HASEL_CURVE_POCKET_CASES * n, sizeof *c->state[0]);
    if (c->state[0] == NULL) { free(c); return NULL; }
    for (int b = 1; b < HASEL_CURVE_POCKET_CASES; ++b) c->state[b] = c->state[0] + (size_t)b * n;
    return c;
}

void hasel_curve_pocket_free(hasel_curve_pocket *c)
{
    if (c == NULL) return;
    free(c->state[0]); /* the first owns all */
    free(c);
}

int hasel_curve_pocket_compute(hasel_curve_pocket *c, const hasel_pouch *p, const hasel_pocket_film *film,
                               double viscosity, const hasel_capacitance_type *model, int precision,
                               hasel_error *err)
{
    static const int bounds[HASEL_CURVE_POCKET_CASES] = {HASEL_POCKET_CLAMPED, HASEL_POCKET_SEALS, HASEL_POCKET_FIELD};
    /* The field's front corner once per node of its table instead of at every state. */
    hasel_pocket_film tabulated = *film;
    hasel_pocket_front_table *table = NULL;
    int s = hasel_pocket_front_table_alloc(p, film, &table, err);
    if (s != HASEL_OK) return s;
    tabulated.front = table;
    film = &tabulated;
    for (int b = 0; b < HASEL_CURVE_POCKET_CASES && s == HASEL_OK; ++b) {
        hasel_pocket_stroke *st = &c->stroke[b];
        s = hasel_pocket_stroke_eval(p, film, bounds[b], model, precision, st, err);
        if (s != HASEL_OK) break;
        const double a0 = st->start.alpha, a1 = st->end.alpha;
        for (size_t i = 0; i < c->n; ++i) {
            hasel_pocket_state *x = &c->state[b][i];
            if (i == 0) { *x = st->start; continue; }
            if (i + 1 == c->n) { *x = st->end; continue; }
            const double a = a0 + (a1 - a0) * (double)i / (double)(c->n - 1);
            s = hasel_pocket_eval(p, film, bounds[b], a, model, precision, x, err);
            if (s != HASEL_OK) break;
        }
    }
    hasel_pocket_front_table_free(table);
    if (s != HASEL_OK) return s;
    c->has_drainage = viscosity > 0.0;
    c->drainage_time[0] = 40e-3;
    c->drainage_time[1] = 1.0;
    hasel_kinematics end;
    hasel_geometry_eval(p, p->alpha_end, &end);
    for (int j = 0; c->has_drainage && j < 2; ++j) {
        s = hasel_pocket_drainage_eval(p, viscosity, end.zipped_length, c->drainage_time[j], &c->drainage[j], err);
        if (s != HASEL_OK) return s;
    }
    return HASEL_OK;
}
