/* Time integration of a model (solve/model.h) with SUNDIALS CVODES: BDF, dense Newton, the stops as
 * events (rootfinding), the energy books as quadratures. One run = one activation cycle of the
 * drive; the result holds the sampled time series, the books and the solver statistics. */
#ifndef HASEL_TRANSIENT_H
#define HASEL_TRANSIENT_H

#include <stddef.h>

#include "model.h"

typedef struct hasel_transient_options {
    double rtol;     /* relative tolerance */
    double atol;     /* absolute tolerance, scaled per state (rad; m/s; C by C_end V) */
    double max_step; /* s, 0 = none */
    double t_end;    /* s */
    size_t samples;  /* evenly spaced output samples over [0, t_end] (>= 2); events are added */
    double wall_limit; /* s of wall-clock time the run may take, 0 = none: a run that would take
                          longer (a max_step far below the dynamics) ends with an error */
} hasel_transient_options;

/* One output row. All quantities SI; force is the fibres' total electrostatic force. */
typedef struct hasel_sample {
    double time;            /* s */
    double source_voltage;  /* V */
    double voltage;         /* V across the fibres */
    double charge;          /* C on fibres and stray capacitance */
    double current;         /* A from the source */
    double alpha;           /* rad */
    double strain;          /* 1, of the load coordinate (negative when the films stretch) */
    double contraction;     /* m, of the load coordinate */
    double velocity;        /* m/s */
    double force;           /* N */
    double capacitance;     /* F, all fibres + stray */
    double supply_energy;   /* J, net, since t = 0 */
    double field_energy;    /* J */
    double kinetic_energy;  /* J */
    int mode;               /* enum hasel_contact_mode */
    double tension;         /* N, in the films of all fibres (film_compliance; >= 0: they never push) */
    double contact_loss;    /* J, booked at inelastic impacts on the stops since t = 0 */
    double dissipated;      /* J, lost to the series resistance and the dissipative effects since t = 0 */
    long impacts;           /* inelastic impacts since t = 0 */
} hasel_sample;

enum hasel_contact_mode {
    HASEL_MODE_FREE = 0,
    HASEL_MODE_HELD_REST = 1,    /* rigid stop at alpha0 */
    HASEL_MODE_HELD_END = 2,     /* rigid stop at alpha_end */
    HASEL_MODE_CLAMPED = 3       /* isometric clamp at the force-velocity sweep's reference strain */
};

/* Each effect of the model books at most one loss and one store, the series resistance one loss. */
#define HASEL_BOOKS_MAX_LOSSES (HASEL_MODEL_MAX_EFFECTS + 1)
#define HASEL_BOOKS_MAX_STORES HASEL_MODEL_MAX_EFFECTS

typedef struct hasel_energy_books {
    double supply;          /* J, net energy from the source */
    double returned;        /* J, energy the source took back (>= 0; part of supply's net) */
    double stored;          /* J, change of field energy */
    double mechanical;      /* J, work done on the load (constant force and spring): the mechanical stores */
    double kinetic;         /* J, change of kinetic energy: the kinetic stores */
    double elastic;         /* J, change of the films' elastic energy (film_compliance): the elastic stores */
    size_t nstores;         /* each effect's store by name (effect.h), change since t = 0 */
    const char *store_name[HASEL_BOOKS_MAX_STORES];
    double store[HASEL_BOOKS_MAX_STORES]; /* J */
    size_t nlosses;
    const char *loss_name[HASEL_BOOKS_MAX_LOSSES];
    double loss[HASEL_BOOKS_MAX_LOSSES]; /* J */
    double balance_error_rel; /* |supply - everything else| / the largest term */
} hasel_energy_books;

typedef struct hasel_solver_stats {
    long steps, rhs_evals, rejected, events, restarts;
    double wall_s;
} hasel_solver_stats;

typedef struct hasel_transient_result {
    size_t n, capacity;
    hasel_sample *samples;             /* with latest_only: at most two, the first and the latest */
    int latest_only; /* set by the caller before the run (0 from hasel_transient_alloc): keep only the
                        first sample and the latest (the books, the extremes and the margins are
                        tracked at every sample all the same), for a caller that reads no time
                        series (the co-simulation's unplotted fibres) */
    hasel_energy_books books;
    hasel_solver_stats stats;
    double max_strain, final_strain, peak_current; /* 1, 1, A (absolute value) */
    double min_film_margin, min_liquid_margin;      /* over the run (0 = unknown) */
    double min_air_margin;                           /* air at the electrode edge, over the run */
    double min_margin_time;                          /* s, when the smaller margin was lowest */
} hasel_transient_result;

hasel_transient_result *hasel_transient_alloc(void);
void hasel_transient_free(hasel_transient_result *r);

/* Step by step (a co-simulation advances the mechanics to each accepted circuit point):
 * begin sets up from rest at t = 0 and records the first sample; advance integrates to t_target
 * (never past it: an external input is only known up to there), recording events, drive
 * breakpoints and, if record_end, t_target itself; end closes the books and the statistics. */
typedef struct hasel_transient_stepper hasel_transient_stepper;
int hasel_transient_begin(const hasel_model *m, const hasel_transient_options *opt, hasel_transient_result *r,
                          hasel_transient_stepper **st, hasel_error *err);
int hasel_transient_advance(hasel_transient_stepper *st, double t_target, int record_end);
int hasel_transient_end(hasel_transient_stepper *st);
/* alpha and d alpha/dt of the committed state (a query: it changes nothing). */
int hasel_transient_state(const hasel_transient_stepper *st, double *alpha, double *alpha_rate);
double hasel_transient_time(const hasel_transient_stepper *st);
/* The committed values of effect t's extra states (effect.h nstates, n of them) into z. */
int hasel_transient_effect_states(const hasel_transient_stepper *st, const hasel_effect_type *t, double *z, size_t n);
void hasel_transient_stepper_free(hasel_transient_stepper *st);

/* Several models integrated by one stepper (a co-simulation's fibres: docs/performance.md), each a
 * "lane" with its own result r[i], events, modes and books, all advanced together by one CVODES
 * memory (block-diagonal Newton matrix; a step passes only where every lane's error passes its own
 * tolerances; an event of any lane restarts the integrator for all, counted in every lane's
 * stats.restarts). Every model must have an external input (model.h input) and no isometric clamp
 * when nlanes > 1; nlanes = 1 is hasel_transient_begin. advance, time and end act on all lanes;
 * hasel_transient_state and hasel_transient_effect_states on the first, lane_state on lane i. */
int hasel_transient_begin_lanes(const hasel_model *const *m, hasel_transient_result *const *r, size_t nlanes,
                                const hasel_transient_options *opt, hasel_transient_stepper **st, hasel_error *err);
int hasel_transient_lane_state(const hasel_transient_stepper *st, size_t lane, double *alpha, double *alpha_rate);

/* The model's equations off the stops, for linearisations (analysis/freqresp.c): the states are
 * y = (alpha; the load coordinate if film_compliance; the load velocity if inertial; the charge if
 * a series resistance; the effects' extra states, in the list's order), nstates of them; ydot their rates, and the load's contraction (m) and the
 * source current (A) at (t, y). */
size_t hasel_transient_nstates(const hasel_model *m);
int hasel_transient_rhs(const hasel_model *m, double t, const double *y, double *ydot, double *contraction,
                        double *current, hasel_error *err);

/* Integrates m from rest at t = 0 to opt->t_end into r (reset first): begin, advance over
 * opt->samples evenly spaced times, end. */
int hasel_transient_run(const hasel_model *m, const hasel_transient_options *opt, hasel_transient_result *r,
                        hasel_error *err);

#endif
