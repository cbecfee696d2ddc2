/* The cost of a fibre design for the evolution strategy (seed paper Eq. 11-14, docs/optimisation.md)
 * and its constraints, on the quasi-static tier: one pass over the stroke (states evenly spaced in
 * alpha below and above the split strain) gives the no-load strain, the force below the split, the
 * force-length curve above it for the Frechet mimicry, and the best constant-load efficiency.
 * A workspace holds the muscle target curve and the buffers, made once per run; evaluating is pure. */
#ifndef HASEL_COST_H
#define HASEL_COST_H

#include <stddef.h>

#include "../fibre/capacitance.h"
#include "../muscle/muscle.h"

enum hasel_objective { HASEL_OBJECTIVE_PAPER = 0, HASEL_OBJECTIVE_MAX_STRAIN = 1 };

/* Constraints, in the order of hasel_cost_terms.violation_of. */
enum hasel_constraint {
    HASEL_CONSTRAINT_MODEL = 0,    /* the model refuses the design (outside its validity) */
    HASEL_CONSTRAINT_EFFICIENCY,   /* efficiency >= min_efficiency (Eq. 14) */
    HASEL_CONSTRAINT_MARGIN_FILM,  /* film breakdown margin >= min_margin_film */
    HASEL_CONSTRAINT_MARGIN_LIQUID,/* liquid (conservative bulk bound) margin >= min_margin_liquid */
    HASEL_CONSTRAINT_MARGIN_AIR,   /* air margin at the electrode edge >= min_margin_air */
    HASEL_CONSTRAINT_VOLTAGE,      /* voltage <= max_voltage (the driver's) */
    HASEL_CONSTRAINT_LOAD,         /* blocked force >= min_load_margin x load_force */
    HASEL_CONSTRAINT_PEAK_CURRENT, /* driver / circuit tier: peak source current <= max_peak_current */
    HASEL_CONSTRAINT_PEAK_POWER,   /* driver / circuit tier: peak power into the fibres <= max_peak_power */
    HASEL_CONSTRAINT_CHARGE_TIME,  /* driver / circuit tier: time to 90 % of the stroke under load <= max_charge_time */
    HASEL_CONSTRAINT_LIFT,         /* driver / circuit tier: the run reaches 90 % of the stroke under load */
    HASEL_CONSTRAINT_COUNT
};

extern const char *const hasel_constraint_names[HASEL_CONSTRAINT_COUNT];

typedef struct hasel_cost_options {
    int objective;                             /* enum hasel_objective */
    const hasel_capacitance_type *capacitance; /* model of C(alpha) */
    int precision;                             /* of the elliptic integrals */
    size_t points;                             /* states per curve above the split (>= 16), as many below */
    size_t nodes;                              /* model evaluations per design, splined to the states (16);
                                                * 0: the model at every state */
    hasel_muscle muscle;                       /* the force-length target */
    double strain_fraction;   /* Eq. 11: target strain = this times the peak maximum strain (0.8) */
    double split_strain;      /* Eq. 12-13: mimicry above, force below (0.05) */
    double force_target;      /* Eq. 13: F_muscle per fibre, N (10: 800 N from 80 fibres) */
    double weight_strain, weight_mimicry, weight_force; /* (1, 1, 1) */
    double min_efficiency;    /* Eq. 14 (0.2); 0: not enforced */
    double min_margin_film, min_margin_liquid, min_margin_air; /* 0: not enforced */
    double load_force;        /* N, the scene's [load] force: the stroke under load and the load constraint */
    double min_load_margin;   /* blocked force / load_force >= this; 0: not enforced */
    double max_voltage;       /* V; HUGE_VAL: not enforced */
    double max_peak_current;  /* A; HUGE_VAL: not enforced (driver and circuit tiers) */
    double max_peak_power;    /* W; HUGE_VAL: not enforced (driver and circuit tiers) */
    double max_charge_time;   /* s; HUGE_VAL: not enforced (driver and circuit tiers) */
    int require_lift;         /* 1: a dynamic run that does not reach 90 % of the stroke under load violates LIFT */
} hasel_cost_options;

/* What a dynamic run (the driver tier's transient or the circuit tier's co-simulation) measured. */
typedef struct hasel_dynamic_figures {
    double peak_current;  /* A: largest |total current into the fibres| (both tiers) */
    double peak_power;    /* W: largest power into the fibres, max v i (charging) */
    double supply_energy; /* J: net energy out of the source(s) over the run */
    double run_strain;    /* largest strain of the (first) fibre in the run */
    double charge_time;   /* s: first time the strain reached 90 % of the target stroke; INFINITY: never */
    double film_margin, liquid_margin, air_margin; /* smallest over the run (0: unknown) */
} hasel_dynamic_figures;

enum hasel_tier { HASEL_TIER_QUASISTATIC = 0, HASEL_TIER_DRIVER = 1, HASEL_TIER_CIRCUIT = 2 };

/* Everything one evaluation yields. Doubles only, so that a batch travels as one MPI_DOUBLE array. */
typedef struct hasel_cost_terms {
    double cost;          /* weighted sum (paper) or -max_strain (max_strain) */
    double violation;     /* sum of violation_of (0: feasible) */
    double max_strain;    /* geometric strain at the stop */
    double strain;        /* no-load quasi-static strain */
    double strain_term;   /* |strain - fraction peak| / peak */
    double mimicry;       /* Frechet distance of the normalised force-length curves above the split */
    double force;         /* N, largest force below the split strain */
    double force_term;    /* |force - target| / target */
    double force_split;   /* N, force at the split strain: the start (and scale) of the mimicked curve */
    double efficiency;    /* best constant-load work / supply */
    double film_margin, liquid_margin, air_margin; /* quasi-static at the voltage; the run's smallest once a
                                                    * dynamic tier ran (0: unknown) */
    double blocked_force; /* N, force at rest at the voltage (what the fibre can start to lift) */
    double load_strain;   /* quasi-static stroke under load_force (the no-load strain without a load);
                           * 0: the load is not lifted at all */
    double peak_current;  /* A, driver or circuit tier (0: not run) */
    double peak_power;    /* W, driver or circuit tier */
    double supply_energy; /* J, driver or circuit tier: net energy from the supply */
    double run_strain;    /* driver or circuit tier: largest strain in the run */
    double charge_time;   /* s, driver or circuit tier: first time the strain reached 90 % of load_strain
                           * (the run's end when it never did: see reached) */
    double reached;       /* 1 if the run reached 90 % of load_strain */
    double tier;          /* enum hasel_tier of the figures above (the last tier that ran) */
    double circuit;       /* 1 if the circuit tier ran for this design */
    double violation_of[HASEL_CONSTRAINT_COUNT]; /* each normalised by its threshold */
} hasel_cost_terms;

typedef struct hasel_cost_workspace hasel_cost_workspace;

/* Defaults (docs/optimisation.md): paper objective, elliptic double, 64 points, triceps surae,
 * 16 nodes, 0.8, 0.05, 10 N, unit weights, efficiency >= 0.2, no electrical limits. */
hasel_cost_options hasel_cost_default_options(void);

/* Checks the options and precomputes the muscle curve and the peak maximum strain for the
 * pouch's Le / Lp ratio (ratio = electrode_length / pouch_length). */
int hasel_cost_alloc(hasel_cost_workspace **w, const hasel_cost_options *o, double ratio, hasel_error *err);
void hasel_cost_free(hasel_cost_workspace *w);

/* The peak maximum strain over alpha0 for the workspace's Le / Lp, and the alpha0 where it occurs. */
double hasel_cost_peak_strain(const hasel_cost_workspace *w, double *alpha0);

/* Evaluates fibre f (its voltage included). A design the model refuses is not an error: it comes
 * back infeasible (violation_of[MODEL] = 1e3, cost 1e3) and hasel_cost_refusal says why. Errors
 * are only failures of the run (out of memory, a non-finite Frechet input). */
int hasel_cost_eval(hasel_cost_workspace *w, const hasel_fibre *f, hasel_cost_terms *t, hasel_error *err);

/* The model's reason for refusing the design of the last hasel_cost_eval on w (its message,
 * naming the value at fault), or "" when that design was not refused. Valid until the next
 * evaluation on w: a caller that keeps a history copies it there. */
const char *hasel_cost_refusal(const hasel_cost_workspace *w);

/* Marks t refused (as a design the model refuses: violation_of[MODEL] = 1e3, cost 1e3): for a
 * design whose dynamic run the engine cannot integrate. */
void hasel_cost_refuse(hasel_cost_terms *t);

/* Adds a dynamic run's measurements (tier: HASEL_TIER_DRIVER or HASEL_TIER_CIRCUIT, whose figures
 * replace any earlier tier's) to t and recomputes its violation. t_end: the run's length, reported
 * as the charge time of a run that never reached the stroke. */
void hasel_cost_add_dynamic(const hasel_cost_workspace *w, hasel_cost_terms *t, const hasel_dynamic_figures *d,
                            int tier, double t_end);


#endif
