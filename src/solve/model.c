/* Assembling the model from a scene (see model.h): only the effects the scene asks for enter the list. */
#include "model.h"

#include <stdio.h>
#include <string.h>

#include "../scene/scene.h"
#include "../effects/effect.h"

int hasel_model_add_effect(hasel_model *m, const hasel_effect_type *t, const hasel_scene *s, hasel_error *err)
{
    if (m->neffects == HASEL_MODEL_MAX_EFFECTS)
        return hasel_error_set(err, HASEL_EINTERNAL, "model: more than %d effects (raise HASEL_MODEL_MAX_EFFECTS)",
                               HASEL_MODEL_MAX_EFFECTS);
    const size_t align = _Alignof(max_align_t), at = (m->params_used + align - 1) / align * align;
    if (t->params_size > HASEL_EFFECT_PARAMS_MAX || at + t->params_size > sizeof m->params.bytes)
        return hasel_error_set(err, HASEL_EINTERNAL,
                               "effect %s: its parameters take %zu bytes, more than the %zu left (of %zu)", t->name,
                               t->params_size, at < sizeof m->params.bytes ? sizeof m->params.bytes - at : 0,
                               sizeof m->params.bytes);
    unsigned char *p = m->params.bytes + at;
    memset(p, 0, t->params_size);
    int st = t->setup(p, s, &m->pouch, err);
    if (st != HASEL_OK) return st;
    m->params_at[m->neffects] = (uint16_t)at;
    m->params_used = at + t->params_size;
    m->effect[m->neffects++] = t;
    return HASEL_OK;
}

const void *hasel_model_effect_params(const hasel_model *m, const hasel_effect_type *t)
{
    for (size_t i = 0; i < m->neffects; ++i)
        if (m->effect[i] == t) return hasel_model_params(m, i);
    return NULL;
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
    m->drive = (hasel_drive){s->design.fibre.voltage, s->ramp, s->hold, s->fall, s->waveform, s->frequency, s->amplitude, s->offset,
                             s->duty, s->drive_points, s->drive_npoints};
    if (m->drive.waveform != HASEL_WAVE_RAMP) m->drive.voltage = hasel_drive_peak(&m->drive);
    m->series_resistance = s->series_resistance;
    for (const hasel_effect_type *const *t = hasel_effect_table; *t != NULL; ++t)
        if ((*t)->wanted(s) && (st = hasel_model_add_effect(m, *t, s, err))) return st;
    for (size_t i = 0; i < m->neffects; ++i)
        if (m->effect[i]->flags & HASEL_EFFECT_SPLITS_LOAD) m->elastic_films = 1;
    const hasel_load_params *load = hasel_model_effect_params(m, &hasel_effect_load);
    if (load != NULL) {
        m->load_force = load->force;
        m->load_stiffness = load->stiffness;
    }
    const hasel_film_params *film = hasel_model_effect_params(m, &hasel_effect_film_compliance);
    if (film != NULL) m->film_stiffness = film->stiffness;
    m->monitor_breakdown = hasel_model_effect_params(m, &hasel_effect_breakdown) != NULL;
    /* The terms at rest, summed over the list as the stepper does (mass and stiffness accumulating,
     * so that Rayleigh's a M + b K sees them; extra states at 0): the moving mass, and whether a
     * first-order balance v = F / c has a positive c. Which effect adds what is the effects' own. */
    hasel_kinematics k0;
    hasel_geometry_eval(&m->pouch, m->pouch.fibre.alpha0, &k0);
    static const double z0[HASEL_MODEL_MAX_STATES];
    hasel_effect_state es = {&m->pouch, m->count, &k0, k0.contraction, 0.0, 0.0, 0.0, 0.0, NULL};
    double damping = 0.0;
    for (size_t i = 0; i < m->neffects; ++i) {
        if (m->effect[i]->nstates > HASEL_MODEL_MAX_STATES)
            return hasel_error_set(err, HASEL_EINTERNAL, "effect %s: %zu states, more than %d", m->effect[i]->name,
                                   m->effect[i]->nstates, HASEL_MODEL_MAX_STATES);
        hasel_effect_terms t0 = {0};
        es.z = m->effect[i]->nstates > 0 ? z0 : NULL;
        m->effect[i]->terms(hasel_model_params(m, i), &es, &t0);
        m->mass += t0.mass;
        es.mass += t0.mass;
        es.stiffness += t0.stiffness;
        damping += t0.damping + t0.pouch_damping;
    }
    m->inertial = m->mass > 0.0;
    if (!m->inertial && !(damping > 0.0))
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: transient needs inertia or a dissipative effect; without inertia the damping must "
                               "be positive (at rest it is %g N s/m: [effects] viscous, rayleigh with a [load] "
                               "stiffness, or [load] damping)",
                               s->path, damping);
    if (m->series_resistance > 0.0) {
        /* The charge state's time constant RC far below the drive's makes (V_s - q/C)/R a
         * cancellation whose relative error is rtol t_drive / RC: refuse it rather than return books
         * that do not close (measured: 1e-6 at rtol 1e-8 needs RC above about 5e-5 t_drive). */
        hasel_capacitance_value ce;
        int st2 = m->capacitance->eval(&m->pouch, m->pouch.alpha_end, m->precision, &ce, err);
        if (st2 != HASEL_OK) return st2;
        const double tau = m->series_resistance * (m->count * ce.capacitance + m->stray_capacitance);
        double t_drive = s->t_end;
        if (s->ramp > 0.0 && s->ramp < t_drive) t_drive = s->ramp;
        if (s->fall > 0.0 && s->fall < t_drive) t_drive = s->fall;
        if (tau < 5e-5 * t_drive)
            return hasel_error_set(err, HASEL_ERANGE,
                                   "%s: [drive] series_resistance = %g ohm gives RC = %.3g s, below 5e-5 of the drive's "
                                   "time scale (%.3g s): give 0 for an ideal source, or at least %.3g ohm",
                                   s->path, m->series_resistance, tau, t_drive,
                                   5e-5 * t_drive / (m->count * ce.capacitance + m->stray_capacitance));
    }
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
    if (!m->elastic_films && n < size) n += (size_t)snprintf(out + n, size - n, ",rigid films");
    if (m->series_resistance > 0.0 && n < size) snprintf(out + n, size - n, ",series resistance");
}
