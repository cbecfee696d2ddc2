/* Sweeps (analysis = sweep): one transient per value of a scene parameter, recording the static
 * strain at the end of the hold (force-length), the shortening velocity at a reference strain
 * (force-velocity), or the ring-down (damping ratio and damped frequency); or an accuracy sweep
 * over rtol or max_step, recording each run's error against a tight reference run (rtol 1e-11,
 * atol 1e-14) on the fixed 2001-point output grid, its wall time and its steps (docs/accuracy.md). */
#ifndef HASEL_SWEEP_H
#define HASEL_SWEEP_H

#include <stddef.h>

#include "../scene/scene.h"
#include "../solve/transient.h"
#include "ringdown.h"

typedef struct hasel_sweep_point {
    double value;        /* the swept parameter, SI */
    double load_force;   /* N, the constant load of this run */
    double static_strain;/* strain at the end of the hold */
    double velocity;     /* m/s, contraction rate when the strain first reached reference_strain */
    int reached;         /* the reference strain was reached */
    hasel_ringdown ring; /* when record = ringdown */
    int ring_ok;
    long ring_impacts;   /* inelastic impacts on the stops during the ring-down window */
    double impact_loss;  /* J lost in those impacts */
    double damping_loss; /* J lost to damping (effects, series resistance) in the same window */
    double balance_error_rel;
    long steps, rhs_evals;
    double wall_s;
    double error_l2;     /* record = accuracy: relative L2 of the strain against the reference run */
    double error_force;  /* relative L2 of the electrostatic force, same grid */
} hasel_sweep_point;

typedef struct hasel_sweep_result {
    size_t n;
    hasel_sweep_point points[HASEL_SWEEP_MAX];
    double blocked_force;  /* N, quasi-static force at rest at the drive voltage (all fibres) */
    double max_strain;     /* geometric stroke */
    double reference_wall_s; /* record = accuracy: the reference run (rtol 1e-11, atol 1e-14) */
} hasel_sweep_result;

/* Called after each point: done, total. The library prints nothing; the CLI draws the bar. */
typedef void (*hasel_progress_fn)(size_t done, size_t total, void *user);

int hasel_sweep_run(const hasel_scene *s, hasel_sweep_result *out, hasel_progress_fn progress, void *user,
                    hasel_error *err);

/* The equilibrium strain at the end of the hold: the mean strain over its last quarter. */
double hasel_sweep_static_strain(const hasel_scene *s, const hasel_transient_result *r);

/* Applies the swept parameter's value to a copy of the scene (exposed for tests). */
int hasel_sweep_apply(hasel_scene *s, int parameter, double value, hasel_error *err);

#endif
