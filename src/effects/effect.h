/* One piece of physics of the dynamics: the interface every file in effects/ fills, on the pattern
 * of a SPICE device. A type carries its scene keys, its own parameter struct (filled once, at
 * setup, which also validates), its terms at a state (mass, damping, conductance, a conservative
 * force and its potential), an optional monitor after each accepted step, an optional impact law at
 * the stops, and its entries in the energy books (a named loss, a named store). The books close by
 * construction: an effect's loss is the time integral of damping v^2 + pouch_damping u^2 +
 * conductance V^2 (plus what its impact law takes), its store is potential + 1/2 mass v^2.
 * The model (solve/model.h) is the list of the effects of hasel_effect_table the scene turns on; an
 * effect that is off is not in the list at all. docs/architecture.md "Adding an effect". */
#ifndef HASEL_EFFECT_H
#define HASEL_EFFECT_H

#include <stddef.h>

#include "../fibre/geometry.h"
#include "../scene/inifile.h"
#include "../status.h"

struct hasel_scene;
struct hasel_transient_result;

/* The state an effect sees. The terms do not depend on the velocities (the first-order balance
 * solves for them from the terms): velocity and pouch_rate are 0 for terms and known to monitor. */
typedef struct hasel_effect_state {
    const hasel_pouch *pouch;
    int count;                 /* fibres in parallel */
    const hasel_kinematics *k; /* the pouch at alpha */
    double x;                  /* m, contraction of the load coordinate (= k->contraction with rigid films) */
    double velocity;           /* m/s, contraction rate of the load coordinate */
    double voltage;            /* V across the fibres */
    double mass;               /* kg: terms: the moving mass of the effects before this one in the list */
    double stiffness;          /* N/m: terms: the stiffness of the effects before this one (Rayleigh's K) */
    const double *z;           /* terms and rates: the effect's own extra states (nstates of them), else NULL */
} hasel_effect_state;

typedef struct hasel_effect_terms {
    double mass;          /* kg, moving with the load coordinate at this state */
    double dmass;         /* kg/rad, d mass / d alpha (the kinetic energy is 1/2 mass v^2) */
    double damping;       /* N s/m: force -damping * v on the load coordinate */
    double pouch_damping; /* N s/m: on the pouch's own contraction rate (the same as the load's with
                             rigid films; different when film compliance puts a spring between them) */
    double conductance;   /* S, across all fibres */
    double force;         /* N, conservative, on the load coordinate, positive when it contracts it */
    double pouch_force;   /* N, conservative, on the pouch's contraction (rigid films: the same coordinate) */
    double stiffness;     /* N/m, -d(force)/dx of the above at this state (Rayleigh's b K) */
    double potential;     /* J, of the conservative forces: force = -dU/dx, pouch_force = -dU/dx(alpha) */
} hasel_effect_terms;

/* Which of the books' fixed totals an effect's store adds to (transient.h hasel_energy_books). */
enum hasel_store_kind { HASEL_STORE_MECHANICAL = 0, HASEL_STORE_KINETIC = 1, HASEL_STORE_ELASTIC = 2 };

/* flags */
#define HASEL_EFFECT_SPLITS_LOAD 1u /* its force acts between pouch and load: the load gets its own
                                       coordinate (a state of the stepper) and its own stop */

/* A scene key of an effect: an inifile key (its offset is filled in by the registry: the key's slot
 * in the scene's hasel_effect_values), its default (numbers and switches), and the switch that must
 * be on for it to be given (NULL: none). */
typedef struct hasel_effect_key {
    hasel_ini_key ini;
    double dflt;
    const char *requires;
} hasel_effect_key;

/* Key table rows: a number in [lo, hi] (open ends by the flags) defaulting to def, given only with
 * the switch req on; an [effects] switch. */
#define HASEL_EFFECT_NUM(sec, key, lo_, open, hi_, hopen, def, req)                                              \
    {{.section = sec, .name = key, .kind = HASEL_INI_NUMBER, .lo = lo_, .lo_open = open, .hi = hi_, .hi_open = hopen}, \
     def, req}
#define HASEL_EFFECT_SWITCH(key, def) {{.section = "effects", .name = key, .kind = HASEL_INI_SWITCH}, def, NULL}

/* The largest parameter struct an effect may have (inertia's, with the Chebyshev table of the
 * liquid's mass: 600 bytes). The model packs its effects' structs (solve/model.h, hasel_model_params);
 * this union holds one on its own (an effect set up outside a model, as the effects' tests do). */
#define HASEL_EFFECT_PARAMS_MAX 640
typedef union hasel_effect_params {
    max_align_t align_;
    unsigned char bytes[HASEL_EFFECT_PARAMS_MAX];
} hasel_effect_params;

typedef struct hasel_effect_type {
    const char *name;                 /* its name in the model's list and the run summary */
    const hasel_effect_key *keys;     /* its scene keys, nkeys of them */
    size_t nkeys;
    size_t params_size;               /* sizeof its parameter struct (<= HASEL_EFFECT_PARAMS_MAX) */
    unsigned flags;                   /* HASEL_EFFECT_* */
    int (*wanted)(const struct hasel_scene *s); /* whether the scene turns it on */
    /* Fills the parameter struct p from the scene, refusing what it cannot integrate (the message
     * names the scene file and the value at fault). */
    int (*setup)(void *p, const struct hasel_scene *s, const hasel_pouch *pouch, hasel_error *err);
    void (*terms)(const void *p, const hasel_effect_state *st, hasel_effect_terms *out);
    /* Optional extra states, integrated with the others from 0 at t = 0: their rates at a state
     * (velocities known), their absolute scale (the solver's atol is atol * state_scale). */
    size_t nstates;
    double state_scale;
    void (*rates)(const void *p, const hasel_effect_state *st, double *zdot);
    /* Optional (NULL): the dissipation of its extra states beyond its terms' damping v^2 (velocities
     * known), W, added to its loss: a loss that depends on its own rates and the load's together. */
    double (*state_loss)(const void *p, const hasel_effect_state *st);
    /* Optional (NULL): after each accepted step and each recorded sample, with the velocities known. */
    void (*monitor)(const void *p, const hasel_effect_state *st, double t, struct hasel_transient_result *r);
    /* Optional (NULL): the contact law at a stop that catches the mass moving at *velocity: sets the
     * velocity after the impact and returns the energy it takes (J, booked as its loss). */
    double (*impact)(const void *p, double mass, double *velocity);
    const char *loss;  /* its key in the energy books' losses, or NULL when it dissipates nothing */
    const char *store; /* its key in the books' stores, or NULL when it stores nothing */
    int store_kind;    /* enum hasel_store_kind of its store */
    const char *circuit; /* what it becomes inside a netlist's fibre (an instance parameter), or NULL */
} hasel_effect_type;

/* The registry: every effect, in the order the model evaluates them (mass and stiffness first, so
 * that Rayleigh's a M + b K sees them), NULL-terminated. */
extern const hasel_effect_type *const hasel_effect_table[];

extern const hasel_effect_type hasel_effect_inertia;
extern const hasel_effect_type hasel_effect_load;
extern const hasel_effect_type hasel_effect_film_compliance;
extern const hasel_effect_type hasel_effect_viscous;
extern const hasel_effect_type hasel_effect_rayleigh;
extern const hasel_effect_type hasel_effect_leakage;
extern const hasel_effect_type hasel_effect_load_damper;
extern const hasel_effect_type hasel_effect_breakdown;
extern const hasel_effect_type hasel_effect_contact;
extern const hasel_effect_type hasel_effect_lens_modes;

/* The scene keys of every effect appended to keys (room for max), their offsets those of their slots
 * in the hasel_scene at offset base of the loader's target. Returns how many, 0 if they do not fit. */
size_t hasel_effect_scene_keys(hasel_ini_key *keys, size_t max, size_t base);

/* The defaults of every effect's keys written into s (lines cleared: nothing given). */
void hasel_effect_scene_defaults(struct hasel_scene *s);

/* The value of an effect's key ([section] name) in s: a number, or 1/0 for a switch; NAN for a key
 * no effect has (a programming error that shows in every figure it reaches). */
double hasel_effect_value(const struct hasel_scene *s, const char *section, const char *name);

/* Sets an effect's key in s (a switch: on when value != 0), as a scene file would: HASEL_EINVAL for
 * a key no effect has, HASEL_ERANGE for a number outside the key's range; err may be NULL. */
int hasel_effect_set(struct hasel_scene *s, const char *section, const char *name, double value, hasel_error *err);

/* The scene file's line of an effect's key, 0 if the file did not give it (or s was not loaded). */
unsigned hasel_effect_given(const struct hasel_scene *s, const char *section, const char *name);

/* The effect key that must be on for the given key, NULL if none or unknown. */
const char *hasel_effect_key_requires(const char *section, const char *name);

/* Whether the [effects] switch name is on in s (0 for a name that is no switch). */
int hasel_effect_switch_on(const struct hasel_scene *s, const char *name);

/* Parameters of the effects that other modules use. */
typedef struct hasel_film_params {
    double stiffness; /* N/m, all fibres */
} hasel_film_params;

typedef struct hasel_load_params {
    double force;     /* N, constant, opposing contraction */
    double stiffness; /* N/m, spring from the rest position */
} hasel_load_params;

/* [load] force of s, N: the load's key that analyses other than the dynamics read (a sweep over it,
 * the optimiser's load constraint, the severity's force margin). */
double hasel_load_force(const struct hasel_scene *s);
/* The net static force on the load at alpha under V, N: the scene's fibres' pull (its capacitance
 * model) less the load's force and spring. */
int hasel_load_net_force(const struct hasel_scene *s, const struct hasel_pouch *pouch, double alpha, double voltage,
                         double *net, hasel_error *err);
/* The static equilibrium a hold at V settles on: the first alpha on the stroke where the net static
 * force turns from pulling to pushing (a scan of the stroke, then bisection to rounding), alpha0 if
 * it never pulls, alpha_end if it always does. */
int hasel_load_equilibrium(const struct hasel_scene *s, const struct hasel_pouch *pouch, double voltage, double *alpha,
                           hasel_error *err);

/* The lens's modes as states (lens_modes, docs/dynamics.md section 13): the lowest modes of the
 * lens that the zipping drives, frozen at the hold (the equilibrium under the load at the drive's
 * voltage), all fibres moving together. Mode i: amplitude q_i (m, the films' root-mean-square
 * displacement), mass, stiffness mass omega^2, damping 2 zeta mass omega, and beta_i, the kinetic
 * energy's cross term mass beta_i v qdot_i with the load's contraction rate v over its mass. */
#define HASEL_LENS_MODES_MAX 3
typedef struct hasel_lens_modes_params {
    size_t n;                 /* modes in the model */
    double alpha, voltage;    /* rad, V: the state they are frozen at */
    double tension;           /* N/m, each film's, there */
    double omega[HASEL_LENS_MODES_MAX], zeta[HASEL_LENS_MODES_MAX]; /* rad/s, 1 */
    double mass[HASEL_LENS_MODES_MAX];      /* kg, all fibres */
    double stiffness[HASEL_LENS_MODES_MAX]; /* N/m */
    double damping[HASEL_LENS_MODES_MAX];   /* N s/m */
    double beta[HASEL_LENS_MODES_MAX];      /* 1 */
} hasel_lens_modes_params;

/* Elastic films (film_compliance): the stiffness of one fibre's films in tension, E (2 t w) / Lp, N/m. */
double hasel_effect_film_stiffness(const hasel_pouch *pouch, double youngs_modulus);

/* The viscous damping coefficient of one fibre at a state, N s/m (docs/dynamics.md). */
double hasel_effect_viscous_coefficient(const hasel_pouch *pouch, double viscosity, const hasel_kinematics *k);

/* The moving mass of one fibre at alpha, kg, referred to the free end through the kinetic energy:
 * the liquid's potential flow in the moving lens (translation of its centroid plus its change of
 * shape) and the free films; and its derivative in alpha, kg/rad (docs/dynamics.md section 2). */
double hasel_effect_fibre_mass(const hasel_pouch *pouch, double liquid_density, double film_density, double alpha,
                               double *dmass);

/* The earlier rigid-lens liquid mass, rho w A (centroid speed / end speed)^2, kg: the translation
 * part of the above alone (kept for the validation's comparison). */
double hasel_effect_liquid_mass_rigid(const hasel_pouch *pouch, double liquid_density, double alpha);

#endif
