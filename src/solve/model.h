/* The model a run integrates, assembled from a scene: the fibre, the drive, the load, and the list
 * of the effects the scene turned on (effects/effect.h). Plain data, made once per run. */
#ifndef HASEL_MODEL_H
#define HASEL_MODEL_H

#include "../effects/effect.h"
#include "../fibre/capacitance.h"
#include "../drive/drive.h"

#include <stdint.h>

#define HASEL_MODEL_MAX_EFFECTS 16 /* >= the rows of hasel_effect_table (checked at assembly) */
#define HASEL_MODEL_MAX_STATES 16  /* extra states of one effect (checked at assembly) */
#define HASEL_MODEL_PARAMS_BYTES 2048 /* the effects' parameter structs together (checked at assembly) */

struct hasel_scene;

/* An external voltage across the fibres (a co-simulation's circuit): v(t) and dv/dt, V and V/s. */
typedef void (*hasel_voltage_input)(void *user, double t, double *v, double *dvdt);

typedef struct hasel_model {
    hasel_pouch pouch;
    const hasel_capacitance_type *capacitance;
    int precision;
    int count;                /* identical fibres in parallel */
    double stray_capacitance; /* F */
    hasel_voltage_input input; /* NULL: the ideal drive; else the voltage comes from here */
    void *input_user;
    int supply_by_work;       /* with an input and no series resistance: the source's energy booked as the
                                 field's change plus the force's work (transient.c, supply_of); 0: as v i */
    double series_resistance; /* ohm; 0 = ideal source across the fibres */
    hasel_voltage_input resistance_input; /* NULL: series_resistance throughout; else R(t) (ohm, > 0) from
                                 here, with series_resistance > 0 (a driver whose output path
                                 changes: a switch that opens, analysis/optimize_driver.c) */
    void *resistance_user;
    double current_limit[2];  /* A, with series_resistance: a driver's current limits, charging [0] and
                                 discharging [1] (0 = none): the current through R is then
                                 I tanh(drop / (R I)), a saturating source (analysis/optimize_driver.c),
                                 and the source delivers (v + R i) i, its output pulled down to what
                                 that current needs */
    /* Summaries of the effects in the list, for the linearisations and checks outside the stepper
     * (analysis/freqresp.c, tests/stress): copies of their parameters, set at assembly. */
    double load_force;        /* N, constant, opposing contraction (the load effect) */
    double load_stiffness;    /* N/m (the load effect) */
    int inertial;             /* 1: second order (mass), 0: first order (dissipation balances force) */
    double mass;              /* kg, total moving mass at rest when inertial (it varies with alpha) */
    int elastic_films;        /* an effect with HASEL_EFFECT_SPLITS_LOAD (film_compliance) is in the list */
    double film_stiffness;    /* N/m, all fibres (the film_compliance effect) */
    int monitor_breakdown;    /* the breakdown effect is in the list; a caller may also set it after assembly
                                 (analysis/optimize_driver.c): the stepper then runs the breakdown monitor too */
    /* Hill's quick release (force-velocity sweeps): from t = 0 the fibre is clamped isometric at
     * clamp_alpha (rigid films: the pouch; elastic films: the load at x(clamp_alpha)), released
     * onto its load at clamp_release. clamp_release = 0: no clamp, the run starts at rest. */
    double clamp_alpha;   /* rad */
    double clamp_release; /* s */
    size_t neffects;
    const hasel_effect_type *effect[HASEL_MODEL_MAX_EFFECTS];
    /* Each effect's own parameter struct, packed one after the other (params_at: where each starts,
     * aligned for any type): a right-hand side reads every effect's, and in slots of the largest's
     * size every small one took a cache line of its own (docs/performance.md, tenth round). */
    uint16_t params_at[HASEL_MODEL_MAX_EFFECTS]; /* (< HASEL_MODEL_PARAMS_BYTES) */
    size_t params_used;
    union {
        max_align_t align_;
        unsigned char bytes[HASEL_MODEL_PARAMS_BYTES];
    } params;
    /* The ideal drive, after the parameters: a co-simulation's fibres never read it (their voltage
     * is the input), and between the fields every right-hand side reads it took a line and a half
     * of each fibre's model (docs/performance.md, eleventh round). */
    hasel_drive drive;
} hasel_model;

_Static_assert(HASEL_MODEL_PARAMS_BYTES <= UINT16_MAX, "params_at holds an offset into the parameters");

/* The parameter struct of the model's effect i (i < neffects). */
static inline const void *hasel_model_params(const hasel_model *m, size_t i) { return m->params.bytes + m->params_at[i]; }

/* Sets up effect t from the scene and appends it to the model's list (assembly does this for every
 * effect of hasel_effect_table the scene turns on). */
int hasel_model_add_effect(hasel_model *m, const hasel_effect_type *t, const struct hasel_scene *s, hasel_error *err);

/* The parameter struct of effect t in the model's list, NULL when it is not in the list. */
const void *hasel_model_effect_params(const hasel_model *m, const hasel_effect_type *t);

/* Builds the model from the scene (whose design is already checked); refuses what cannot be integrated. */
int hasel_model_assemble(hasel_model *m, const struct hasel_scene *s, hasel_error *err);

/* Writes the names of what the run simulates ("elliptic capacitance", effects, contact law) into out,
 * comma-separated. */
void hasel_model_describe(const hasel_model *m, char *out, size_t size);

#endif
