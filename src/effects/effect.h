/* One physical effect of the dynamics: the interface every file in effects/ fills. An effect adds
 * to the moving mass, to the damping on the load coordinate, or to a conductance across the fibres;
 * its dissipation is then damping * v^2 (+ pouch_damping * u^2 for the pouch's own rate u) +
 * conductance * V^2, which is exactly the integrand of its
 * loss in the energy books, so the books close by construction. The model (solve/model.h) is the
 * list of the effects the scene turned on; an effect that is off is not in the list at all. */
#ifndef HASEL_EFFECT_H
#define HASEL_EFFECT_H

#include "../fibre/geometry.h"
#include "../status.h"

struct hasel_scene;

/* The state an effect sees: the fibre geometry, the capacitor voltage, the load velocity, and the
 * totals of mass and stiffness (for stiffness- and mass-proportional damping). */
typedef struct hasel_effect_state {
    const hasel_pouch *pouch;
    int count;          /* fibres in parallel */
    const hasel_kinematics *k;
    double velocity;    /* m/s, contraction rate of the load coordinate */
    double voltage;     /* V across the fibres */
    double mass;        /* kg, total moving mass */
    double stiffness;   /* N/m, total stiffness acting on the load coordinate now */
} hasel_effect_state;

typedef struct hasel_effect_terms {
    double mass;          /* kg, moving with the load coordinate at this state */
    double dmass;         /* kg/rad, d mass / d alpha (the kinetic energy is 1/2 mass v^2) */
    double damping;       /* N s/m: force -damping * v on the load coordinate */
    double pouch_damping; /* N s/m: on the pouch's own contraction rate (the same as the load's with
                             rigid films; different when film_compliance puts a spring between them) */
    double conductance;   /* S, across all fibres */
} hasel_effect_terms;

/* Coefficients an effect computes once, at setup. */
typedef struct hasel_effect_params {
    double c[4];
} hasel_effect_params;

typedef struct hasel_effect_type {
    const char *name; /* its [effects] key */
    const char *loss; /* its key in the energy books' losses, or NULL when it stores, not dissipates */
    int (*setup)(hasel_effect_params *p, const struct hasel_scene *s, const hasel_pouch *pouch, hasel_error *err);
    void (*terms)(const hasel_effect_params *p, const hasel_effect_state *st, hasel_effect_terms *out);
} hasel_effect_type;

extern const hasel_effect_type hasel_effect_inertia;
extern const hasel_effect_type hasel_effect_viscous;
extern const hasel_effect_type hasel_effect_rayleigh;
extern const hasel_effect_type hasel_effect_leakage;
extern const hasel_effect_type hasel_effect_load_damper;

/* Elastic films (film_compliance): the stiffness of one fibre's films in tension, N/m. */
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
