/* The model a run integrates, assembled from a scene: the fibre, the drive, the load, and the list
 * of the effects the scene turned on (effects/effect.h). Plain data, made once per run. */
#ifndef HASEL_MODEL_H
#define HASEL_MODEL_H

#include "../effects/effect.h"
#include "../fibre/capacitance.h"
#include "drive.h"

#define HASEL_MODEL_MAX_EFFECTS 8

struct hasel_scene;

/* An external voltage across the fibres (a co-simulation's circuit): v(t) and dv/dt, V and V/s. */
typedef void (*hasel_voltage_input)(void *user, double t, double *v, double *dvdt);

typedef struct hasel_model {
    hasel_pouch pouch;
    const hasel_capacitance_type *capacitance;
    int precision;
    int count;                /* identical fibres in parallel */
    double stray_capacitance; /* F */
    hasel_drive drive;
    hasel_voltage_input input; /* NULL: the ideal drive; else the voltage comes from here */
    void *input_user;
    double series_resistance; /* ohm; 0 = ideal source across the fibres */
    double load_force;        /* N, constant, opposing contraction */
    double load_stiffness;    /* N/m */
    int inertial;             /* 1: second order (mass), 0: first order (dissipation balances force) */
    double mass;              /* kg, total moving mass at rest when inertial (it varies with alpha) */
    int elastic_films;        /* film_compliance: a spring of film_stiffness between pouch and load */
    double film_stiffness;    /* N/m, all fibres */
    int monitor_breakdown;
    /* Hill's quick release (force-velocity sweeps): from t = 0 the fibre is clamped isometric at
     * clamp_alpha (rigid films: the pouch; elastic films: the load at x(clamp_alpha)), released
     * onto its load at clamp_release. clamp_release = 0: no clamp, the run starts at rest. */
    double clamp_alpha;   /* rad */
    double clamp_release; /* s */
    size_t neffects;
    const hasel_effect_type *effect[HASEL_MODEL_MAX_EFFECTS];
    hasel_effect_params params[HASEL_MODEL_MAX_EFFECTS];
} hasel_model;

/* Builds the model from the scene (whose design is already checked); refuses what cannot be integrated. */
int hasel_model_assemble(hasel_model *m, const struct hasel_scene *s, hasel_error *err);

/* Writes the names of what the run simulates ("elliptic capacitance", effects, contact law) into out,
 * comma-separated. */
void hasel_model_describe(const hasel_model *m, char *out, size_t size);

#endif
