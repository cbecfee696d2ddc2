/* Co-simulation of a driver netlist (ngspice, through circuit/ngspice_bridge) with the fibres'
 * mechanics (solve/transient: a stepper per fibre, or one per group of fibres, each fibre a lane),
 * in lock-step (docs/cosimulation.md):
 * ngspice asks for each fibre's capacitance from the committed mechanical state, predicted
 * linearly over the step; the mechanics advance only on accepted circuit points, with the voltage
 * the circuit solved; the step is capped so that the predicted angle moves at most `coupling_tol`.
 * Every accepted point also feeds the electrical audit (circuit/audit.h: the energy of every
 * element, closed by Tellegen's theorem) and each fibre's breakdown margins. */
#ifndef HASEL_COSIM_H
#define HASEL_COSIM_H

#include <stddef.h>

#include "../circuit/audit.h"
#include "transient.h"

/* A prescribed motion instead of the mechanics (tests and fixtures): alpha(t) and its rate for
 * fibre i. Returns 0, or non-zero to stop the run. */
typedef int (*hasel_cosim_path)(void *user, size_t fibre, double t, double *alpha, double *rate);

/* Progress of a long co-simulation: simulated time t of t_end (s); done = 1 once, at the end (only
 * if it was called before). Called from the accepted-point callback, once the run has taken more
 * than a second of wall time and then at most four times a second, so that a terminal display
 * costs nothing measurable. The caller decides whether to show anything (e.g. only on a terminal);
 * the co-simulation itself never prints. */
typedef void (*hasel_cosim_progress)(void *user, double t, double t_end, int done);

typedef struct hasel_cosim_options {
    hasel_transient_options mech; /* tolerances and t_end of the mechanics (samples unused); t_end = 0:
                                     the netlist's .tran tstop (its tmax then caps the step if max_step = 0) */
    double coupling_tol;          /* rad: largest predicted change of alpha over one circuit step */
    double max_step;              /* s: cap on the circuit step (0: t_end / 10000) */
    double voltage_step;          /* V: largest predicted change of a fibre's voltage per step (0: no cap) */
    const char *raw_path;         /* if set: the circuit's waveforms in ngspice's raw format, here */
    const char *params;           /* if set: "name=value ..." overriding the netlist's .param values */
    const char *spice_options;    /* if set: "reltol=1e-4 abstol=1e-12 ...", appended as one `.options` line
                                     after the netlist's own (later wins): ngspice's tolerances; letters,
                                     digits, '=', '.', '-', '+', '_' and spaces only (docs/accuracy.md) */
    hasel_cosim_path path;        /* if set: the fibres follow it and no mechanics are integrated */
    const hasel_model *models;    /* if set: fibre i of the netlist is models[i] (nmodels must equal
                                     the netlist's fibre count); else every fibre is the model given */
    size_t nmodels;
    void *path_user;
    int trust_netlist;            /* 1: run a netlist's .control block (circuit/netlist_policy.h) */
    const char *const *policy_roots; /* if set (and not trusted): the netlist object that is run is
                                        checked against these allowed folders first, so that no file
                                        swapped in after an earlier check can run (NULL-terminated);
                                        also the folders the confined child may read (with the
                                        netlist's own folder) */
    double wall_limit;            /* s: the child is stopped after this much wall-clock time (0: none) */
    double memory_limit;          /* bytes: ... or beyond this resident size (0: none) */
    double node_limit;            /* V: a node voltage beyond this ends the run as a runaway (0: none) */
    int reference;                /* 1: the engine as it was before the muscle-scale work (every C(alpha)
                                     from the model, every fibre's mechanics advanced at every accepted
                                     point, ngspice's default pivot threshold): the reference the fast
                                     path is tested against (docs/performance.md) */
    hasel_cosim_progress progress; /* if set: see hasel_cosim_progress */
    void *progress_user;
    size_t sampled_fibres;        /* 0: every fibre's result keeps its samples at every point; else only
                                     the first this many do, and the others their first and latest
                                     (hasel_transient_result.latest_only: books, extremes, margins
                                     and final state are the same): a caller that reads the time
                                     series of a few fibres only (the muscle's figures) */
} hasel_cosim_options;

/* A fibre's breakdown margins over the run (strength / field, > 1 is safe; 0 = unknown). */
typedef struct hasel_cosim_margins {
    double film, liquid, air;            /* the smallest over the run */
    double film_t, liquid_t, air_t;      /* s, when each was smallest */
    double film_alpha, liquid_alpha;     /* rad, the fibre's angle then (where along the stroke) */
} hasel_cosim_margins;

/* Accepted circuit points: time, and for each fibre its voltage and terminal current. */
typedef struct hasel_cosim_series {
    size_t n, capacity, nfibres;
    double *t;       /* s */
    double *v;       /* V, n x nfibres, row-major: v[k * nfibres + i] */
    double *i;       /* A, into the fibre's + terminal, same layout */
    double *supply;  /* W, total power the circuit's sources deliver (sum over sources) */
} hasel_cosim_series;

/* The longest fibre instance name a run takes, in bytes with its terminator: whole in every result
 * (summary.json, circuit.csv's columns, fibre-<instance>.csv), so two fibres never share a name,
 * and fibre-<instance>.csv a result file's name (report/outdir.h: 244 bytes, within the file
 * system's 255 with the writer's .tmp.XXXXXX). Longer names are refused at set-up. */
#define HASEL_COSIM_NAME_MAX 235

/* One `.meas` / `.measure` result of the netlist (issue 12): its name as ngspice prints it (lower
 * case) and its value in SI units; ok = 0 when ngspice could not measure it (value NAN). */
typedef struct hasel_cosim_measure {
    char name[64];
    double value;
    int ok;
} hasel_cosim_measure;

typedef struct hasel_cosim_result {
    size_t nfibres;
    char (*fibre_name)[HASEL_COSIM_NAME_MAX]; /* instance names, whole, as written in the netlist */
    hasel_transient_result **fibre;   /* mechanics and fibre-side books, per fibre (empty with a path) */
    hasel_cosim_margins *margins;     /* per fibre */
    hasel_audit *audit;               /* the energy of every element (owned) */
    hasel_cosim_series series;
    size_t npoints;          /* accepted circuit points */
    double supply;           /* J: net energy out of the driver's sources (independent and controlled) */
    double into_fibres;      /* J: electrical energy into all fibres (their mechanical books' supply) */
    double driver;           /* J: the rest, supply - into_fibres: the driver's losses and stores */
    double coupling_error;   /* rad: largest |alpha - predicted alpha| at an accepted point */
    double peak_source_current; /* A, largest |current| of any source (independent or controlled) */
    double charge_delivered;    /* C: charge that flowed into the fibres (their + terminals) */
    double charge_recovered;    /* C: charge that flowed back out of them (discharge) */
    double rms_source_current;  /* A: RMS current of the source that delivered the most energy */
    double *charge_energy;      /* J per fibre: sum of mean voltage x charge step, the circuit's own
                                   charge (Q of its capacitor); the counterpart of its books' supply */
    double peak_fibre_voltage;  /* V, largest |v| across any fibre */
    double peak_fibre_current;  /* A, largest |total current into the fibres| */
    double rms_fibre_current;   /* A, RMS of the total current into the fibres */
    unsigned long source_calls, rejected;
    double wall_s;
    int landlock_abi;       /* the Landlock ABI the child ran under (0: seccomp only, trusted netlist) */
    double child_peak_rss;  /* bytes, the child's largest resident size */
    size_t nmeasurements;             /* the netlist's .meas results, in netlist order (a .meas of another
                                         analysis than tran is listed with ok = 0: haselsim runs a transient) */
    hasel_cosim_measure *measurements; /* malloc'ed, freed by hasel_cosim_free */
} hasel_cosim_result;

/* The options a scene asks for: its tolerances, t_end, coupling_tol, max_step, voltage_step
 * (default 0.5 % of the design's voltage) and [drive] parameters; no raw file, no path. */
struct hasel_scene;
void hasel_cosim_options_from_scene(hasel_cosim_options *o, const struct hasel_scene *s);

hasel_cosim_result *hasel_cosim_alloc(void);
void hasel_cosim_free(hasel_cosim_result *r);

/* Runs the netlist at path with the model's fibres in it, in a confined child process
 * (solve/cosim_child.c, sys/sandbox.h): a crash or exit inside ngspice, or a limit reached, is an
 * error of this call, never the end of the process. The model's drive is ignored. */
int hasel_cosim_run(const hasel_model *m, const char *netlist_path, const hasel_cosim_options *o,
                    hasel_cosim_result *r, hasel_error *err);

/* The same in the calling process, unconfined: what the child runs. ngspice's global state then
 * lives in this process (one simulation at a time; a fatal ngspice error ends ngspice for it). */
int hasel_cosim_run_here(const hasel_model *m, const char *netlist_path, const hasel_cosim_options *o,
                         hasel_cosim_result *r, hasel_error *err);

/* Per fibre i, from the audit: the energy into its variable capacitor (J, net) and into its
 * leakage and drift branches (J); the circuit-side counterpart of fibre[i]->books.supply. */
void hasel_cosim_fibre_energy(const hasel_cosim_result *r, size_t i, double *capacitor, double *branches);

#endif
