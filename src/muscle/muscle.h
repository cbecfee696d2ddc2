/* Human muscle references the fibre is compared against (seed paper Eq. 1-2):
 * Ralston's force-length parabola and Hill's force-velocity hyperbola, in dimensionless form
 * (force over the maximum isometric force F_L0, length over L0, velocity over v_L0). */
#ifndef HASEL_MUSCLE_H
#define HASEL_MUSCLE_H

#include "../status.h"

typedef struct hasel_muscle {
    char name[64];
    double fl_c2, fl_c1, fl_c0;    /* F/F_L0 = c2 (L/L0)^2 + c1 (L/L0) + c0 */
    double length_min, length_max; /* validity of the force-length fit, L/L0 */
    double hill_a;                 /* a / F_L0 */
    double hill_b;                 /* b / v_L0 */
} hasel_muscle;

/* Ralston's human pectoralis force-length fit with the triceps surae Hill constants 0.41 and 0.12. */
hasel_muscle hasel_muscle_default(void);

int hasel_muscle_check(const hasel_muscle *m, hasel_error *err);

/* F/F_L0 at L/L0; HASEL_ERANGE outside [length_min, length_max]. */
int hasel_muscle_force_length(const hasel_muscle *m, double length_ratio, double *force, hasel_error *err);

/* Shortening force from (F + a)(v + b) = (F_L + a) b: F/F_L0 for the isometric force fl = F_L/F_L0
 * and the shortening velocity v/v_L0 in [0, 1]. May be negative past the unloaded velocity. */
int hasel_muscle_force_velocity(const hasel_muscle *m, double fl, double velocity, double *force,
                                hasel_error *err);

#endif
