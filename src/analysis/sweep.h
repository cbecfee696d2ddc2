/* Sweeps (analysis = sweep): one transient per value of a scene parameter, recording the static
 * strain at the end of the hold (force-length), the shortening velocity at a reference strain
 * (force-velocity), or the ring-down (damping ratio and damped frequency); or an accuracy sweep
 * over rtol or max_step, recording each run's error against a tight reference run (rtol 1e-11,
 * atol 1e-14) on the fixed 2001-point output grid, its wall time and its steps (docs/accuracy.md). */
#ifndef HASEL_SWEEP_H
#define HASEL_SWEEP_H

#include <stddef.h>

#include "../scene/scene.h"
#include "../solve/cosim.h"
#include "../solve/transient.h"
#include "ringdown.h"

typedef struct hasel_sweep_point {
    double value;        /* the swept parameter, SI */
    double load_force;   /* N, the constant load of this run */
    double static_strain;/* strain at the end of the hold */
    double velocity;     /* m/s, shortening_velocity: after the release from the isometric clamp at
                            reference_strain, the velocity at its first extremum (negative: lengthening) */
    int reached;         /* a velocity was measured */
    double velocity_strain, velocity_force; /* strain and electrostatic force (N) where it was taken */
    double isometric_force; /* N, the electrostatic force held by the clamp just before the release */
    hasel_ringdown ring; /* when record = ringdown */
    int ring_ok;
    long ring_impacts;   /* inelastic impacts on the stops during the ring-down window */
    double impact_loss;  /* J lost in those impacts */
    double damping_loss; /* J lost to damping (effects, series resistance) in the same window */
    /* record = ringdown: the lens's own lowest mode at the end of the hold (fibre/lens_modes.h; not
     * simulated by the run, an estimate beside its ring-down), when the films are tensioned */
    int lens_found;
    double lens_frequency; /* Hz */
    double lens_damping;   /* 1: bulk plus the films' Stokes layers */
    double balance_error_rel;
    long steps, rhs_evals;
    double wall_s;
    double error_l2;     /* record = accuracy: relative L2 of the strain against the reference run */
    double error_force;  /* relative L2 of the electrostatic force, same grid */
    /* parameter = netlist:NAME: one co-simulation per value */
    double stroke;       /* largest strain of any fibre over the run */
    double supply_J, driver_losses_J, fibre_losses_J; /* the run's books (report/cosim_report.h) */
    double closure_rel;  /* how well those books close */
    double margin_film, margin_liquid, margin_air;    /* smallest over the run and the fibres (0 = unknown) */
    double charge_time;  /* s: when the slowest fibre's |voltage| first reached 90 % of its peak */
} hasel_sweep_point;

typedef struct hasel_sweep_result {
    size_t n;
    hasel_sweep_point points[HASEL_SWEEP_MAX];
    double blocked_force;  /* N, quasi-static force at rest at the drive voltage (all fibres) */
    double max_strain;     /* geometric stroke */
    double reference_wall_s; /* record = accuracy: the reference run (rtol 1e-11, atol 1e-14) */
    double clamp_alpha;      /* rad, shortening_velocity: the clamp at reference_strain */
    double isometric_force;  /* N, quasi-static force there at the drive voltage (all fibres) */
    double dcapacitance_dx;  /* F/m, dC/dx there (all fibres): the driver-limited closed form */
} hasel_sweep_result;

/* Called after each point: done, total. The library prints nothing; the CLI draws the bar. */
typedef void (*hasel_progress_fn)(size_t done, size_t total, void *user);

/* One transient per value. A failed run, or with record = ringdown a decay the analysis refuses
 * (it does not oscillate, too few samples in the hold), ends the sweep with that error prefixed
 * "sweep value V"; out->n counts the points recorded before it. */
int hasel_sweep_run(const hasel_scene *s, hasel_sweep_result *out, hasel_progress_fn progress, void *user,
                    hasel_error *err);

/* parameter = netlist:NAME: one co-simulation per value with NAME=value added to the scene's
 * [drive] parameters (range-checked against the netlist's *@range), through the scene's one
 * co-simulation entry point (solve/cosim_scene.h: trust, allowed folders and progress from the scene). */
int hasel_sweep_netlist_run(const hasel_scene *s, hasel_sweep_result *out, hasel_progress_fn progress, void *user,
                            hasel_error *err);

/* The equilibrium strain at the end of the hold: the mean strain over its last quarter. */
double hasel_sweep_static_strain(const hasel_scene *s, const hasel_transient_result *r);

/* Hill's quick release: the fibre is released from its isometric clamp at this time (the ramp's
 * end plus half the hold: a charge behind a resistance has settled). */
double hasel_sweep_release_time(const hasel_scene *s);

/* From a run released at t_release: the velocity at its first extremum after the release (the
 * release transient over), the strain and force there, and the force just before the release.
 * Returns 0 when the record does not reach past the release. */
int hasel_sweep_release_velocity(const hasel_transient_result *r, double t_release, double *velocity,
                                 double *strain, double *force, double *isometric_force);

/* Applies the swept parameter's value to a copy of the scene (exposed for tests). */
int hasel_sweep_apply(hasel_scene *s, int parameter, double value, hasel_error *err);

#endif
