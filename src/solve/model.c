/* Assembling the model from a scene (see model.h): only the effects the scene asks for enter the list. */
#include "model.h"

#include <stdio.h>
#include <string.h>

#include "../scene/scene.h"

static int add_effect(hasel_model *m, const hasel_effect_type *t, const hasel_scene *s, hasel_error *err)
{
    if (m->neffects == HASEL_MODEL_MAX_EFFECTS) return hasel_error_set(err, HASEL_EINTERNAL, "too many effects");
    int st = t->setup(&m->params[m->neffects], s, &m->pouch, err);
    if (st != HASEL_OK) return st;
    m->effect[m->neffects++] = t;
    return HASEL_OK;
}

int hasel_model_assemble(hasel_model *m, const hasel_scene *s, hasel_error *err)
{
    memset(m, 0, sizeof *m);
    int st = hasel_pouch_init(&m->pouch, &s->design.fibre, err);
    if (st != HASEL_OK) return st;
    m->capacitance = s->capacitance;
    m->precision = s->precision;
    m->count = s->count;
    m->stray_capacitance = s->stray_capacitance;
    m->drive = (hasel_drive){s->voltage, s->ramp, s->hold, s->fall};
    m->series_resistance = s->series_resistance;
    m->load_force = s->load_force;
    m->load_stiffness = s->load_stiffness;
    m->monitor_breakdown = s->breakdown;

    /* Inertia first: the effects after it (Rayleigh's a M) see the total moving mass. */
    if (s->inertia && (st = add_effect(m, &hasel_effect_inertia, s, err))) return st;
    if (s->viscous && (st = add_effect(m, &hasel_effect_viscous, s, err))) return st;
    if (s->rayleigh && (st = add_effect(m, &hasel_effect_rayleigh, s, err))) return st;
    if (s->leakage && (st = add_effect(m, &hasel_effect_leakage, s, err))) return st;
    if (s->load_damping > 0.0 && (st = add_effect(m, &hasel_effect_load_damper, s, err))) return st;
    if (s->inertia) {
        hasel_kinematics k0;
        hasel_geometry_eval(&m->pouch, m->pouch.fibre.alpha0, &k0);
        hasel_effect_state es = {&m->pouch, m->count, &k0, 0.0, 0.0, 0.0, 0.0};
        hasel_effect_terms t0 = {0, 0, 0, 0, 0};
        hasel_effect_inertia.terms(&m->params[0], &es, &t0);
        m->inertial = 1;
        m->mass = t0.mass;
    }
    if (s->film_compliance) {
        if (!(s->design.film.youngs_modulus > 0.0))
            return hasel_error_set(err, HASEL_EINVAL, "%s: film_compliance is on but the film '%s' has no youngs_modulus",
                                   s->path, s->design.film.name);
        if (!s->inertia || !s->viscous)
            return hasel_error_set(err, HASEL_EINVAL,
                                   "%s: film_compliance needs inertia and viscous on (the films sit between the pouch's "
                                   "viscous zipping and the moving load)",
                                   s->path);
        m->elastic_films = 1;
        m->film_stiffness = s->count * hasel_effect_film_stiffness(&m->pouch, s->design.film.youngs_modulus);
    }
    if (!m->inertial && !s->viscous && !(s->load_damping > 0.0) && !s->rayleigh)
        return hasel_error_set(err, HASEL_EINVAL, "%s: transient needs inertia or a dissipative effect", s->path);
    if (!m->inertial && s->rayleigh && !s->viscous && !(s->load_damping > 0.0) && !(s->load_stiffness > 0.0) &&
        !m->elastic_films)
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: without inertia, rayleigh damping (a M + b K) has neither mass nor stiffness to act on",
                               s->path);
    if (!(m->pouch.fibre.voltage >= 0.0)) return hasel_error_set(err, HASEL_ERANGE, "%s: negative voltage", s->path);
    if (m->capacitance == &hasel_capacitance_parallel_plate && m->series_resistance > 0.0 &&
        !(m->stray_capacitance > 0.0))
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: the parallel-plate model has C = 0 at rest, so the charge through series_resistance "
                               "is undefined; give [fibre] stray_capacitance > 0",
                               s->path);
    return HASEL_OK;
}

void hasel_model_describe(const hasel_model *m, char *out, size_t size)
{
    size_t n = (size_t)snprintf(out, size, "%s capacitance", m->capacitance->name);
    for (size_t i = 0; i < m->neffects && n < size; ++i) n += (size_t)snprintf(out + n, size - n, ",%s", m->effect[i]->name);
    if (n < size) n += (size_t)snprintf(out + n, size - n, ",%s", m->elastic_films ? "film_compliance" : "rigid films");
    if (m->series_resistance > 0.0 && n < size) snprintf(out + n, size - n, ",series resistance");
}
