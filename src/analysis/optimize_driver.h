/* The driver tier of the optimisation (docs/optimisation.md): the scene's driver netlist reduced,
 * once per voltage level, to what it delivers into a capacitive load: a waveform v_th(t) behind an
 * output resistance R(t) and, where the driver has one, a saturating current limit (charging and
 * discharging), plus the supply's books (the driver's own consumption, the share of a discharge
 * its supply recovers). It is measured by three co-simulations of the netlist (solve/cosim.h) with
 * the fibre held (at rest, at the stop, and many fibres at the stop), fitted by least squares at
 * each time, the limits chosen by how well the model replays the loads. Each candidate then runs
 * on the fast engine, the ideal-source transient (solve/transient.h) with v_th as its input behind
 * R(t) and the limit, which gives its peak current, peak power, charge time, supply energy and
 * margins in milliseconds. Plain data once made: every rank holds the same table, so evaluating
 * is a pure function of the design. */
#ifndef HASEL_DRIVER_H
#define HASEL_DRIVER_H

#include <stddef.h>

#include "../scene/scene.h"
#include "../drive/drive.h"
#include "../solve/transient.h"
#include "../optimize/cost.h"

#define HASEL_DRIVER_GRID 1201 /* samples of each level's v_th over [0, t_end] */

/* One characterised voltage level. */
typedef struct hasel_driver_level {
    double voltage;            /* V, the candidate voltage this level was measured at */
    double resistance;         /* ohm, the output resistance of all times together (0: an ideal source) */
    double current_limit[2];   /* A, the saturating limits, charging [0] and discharging [1]: 1.0005-2 times
                                  the largest current a load drew, where the driver limits its current
                                  (0: no limit found) */
    double fit_error;          /* the reduced model run on each load against the netlist's voltage there:
                                  rms difference relative to voltage, the largest over the loads */
    double quiescent_energy;   /* J, what the netlist's sources deliver beyond the reduced source's v i (the
                                  driver's own consumption: dividers, its internal capacitors) */
    double return_share;       /* of the energy a discharge gives back, the share the supply takes back
                                  (1: a source the charge returns into; 0: a sink that burns it) */
    double c_low, c_high;      /* F, the loads' capacitances: the fibre held at rest and at the stop */
    double c_big;              /* F, and the third load: many fibres at the stop (optimize_driver.c) */
    double vth[HASEL_DRIVER_GRID];
    double rth[HASEL_DRIVER_GRID]; /* ohm, the output resistance at each time (resistance where the loads
                                      cannot tell it: they draw one current) */
} hasel_driver_level;

typedef struct hasel_driver hasel_driver;

/* Characterises the netlist of s at nlevels voltages (evenly spaced over [vmin, vmax]; one level at
 * vmin if nlevels is 1 or vmin == vmax), the three held runs of every level spread over the MPI ranks. */
int hasel_driver_alloc(hasel_driver **d, const hasel_scene *s, size_t nlevels, double vmin, double vmax,
                       hasel_error *err);
void hasel_driver_free(hasel_driver *d);

/* The level table (count levels), for reports and tests. */
const hasel_driver_level *hasel_driver_levels(const hasel_driver *d, size_t *count);

/* The reduced driver at a candidate voltage: R and v_th interpolated between the nearest levels
 * (v_th scaled to the voltage), into an input for a model. */
typedef struct hasel_driver_input {
    double dt, resistance;
    double current_limit[2]; /* A, charging and discharging (0: none) */
    double quiescent_energy, return_share; /* the supply's books (hasel_driver_level), at this voltage */
    double v[HASEL_DRIVER_GRID];
    double r[HASEL_DRIVER_GRID]; /* ohm, R over time */
    int varying;       /* 1: r differs from resistance somewhere by more than 1e-6 of it */
    int trapezoid;     /* 1: v is the trapezoid below to within 1e-4 of its peak (a ramp, hold, fall) */
    hasel_drive shape; /* then the transient runs it as its ideal drive, kinks as breakpoints */
} hasel_driver_input;
void hasel_driver_input_at(const hasel_driver *d, double voltage, hasel_driver_input *in);
/* hasel_voltage_input for hasel_model.input (user: a hasel_driver_input). */
void hasel_driver_input_eval(void *user, double t, double *v, double *dvdt);
/* The same for hasel_model.resistance_input: R(t), linear between the grid's times. */
void hasel_driver_resistance_eval(void *user, double t, double *r, double *drdt);

/* Runs fibre f (in s's scene: load, effects, solver) on the reduced driver; target_strain: the
 * stroke whose 90 % sets the charge time. */
int hasel_driver_eval(const hasel_driver *d, const hasel_scene *s, const hasel_fibre *f, double target_strain,
                      hasel_dynamic_figures *out, hasel_error *err);

/* The fit error (hasel_driver_level.fit_error) above which a run warns that the driver tier's
 * figures are a rough screen (docs/optimisation.md). */
#define HASEL_DRIVER_FIT_WARN 0.05

/* The figures of a transient result (the driver tier's, or a co-simulated fibre's): peak current
 * (the largest |current| into the fibres) and power (into the fibres, v i > 0: charging; what a
 * discharge gives back is not counted) from its samples, its supply, largest strain, margins, and
 * the first time (linear between samples) the strain reached 90 % of target_strain (INFINITY if
 * never, or target <= 0). */
void hasel_dynamic_figures_of(const hasel_transient_result *r, double target_strain, hasel_dynamic_figures *out);

#endif
