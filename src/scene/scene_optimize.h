/* The [optimize] section of a scene (docs/scenes.md, docs/optimisation.md): what the evolution
 * strategy searches, its strategy parameters, the cost's weights and targets, the constraints and
 * the driver and circuit tiers. Read with the rest of the scene (scene.c appends these keys to its table);
 * checked here. Plain data; nothing here optimises. */
#ifndef HASEL_SCENE_OPTIMIZE_H
#define HASEL_SCENE_OPTIMIZE_H

#include <stddef.h>

#include "../muscle/muscle.h"
#include "inifile.h"

/* The design parameters a search can vary, in the order of the paper's individual [w, a0, t, V]. */
enum hasel_opt_param { HASEL_OPT_WIDTH = 0, HASEL_OPT_ALPHA0, HASEL_OPT_THICKNESS, HASEL_OPT_VOLTAGE, HASEL_OPT_NPARAM };

extern const char *const hasel_opt_param_names[HASEL_OPT_NPARAM]; /* "width", "alpha0", ... */
extern const char *const hasel_opt_param_units[HASEL_OPT_NPARAM]; /* "m", "rad", "m", "V" */

typedef struct hasel_optimize_config {
    char parameters_text[128];      /* as written: "thickness, alpha0" */
    int nparams;                    /* parameters searched, 1 to 4 */
    int param[HASEL_OPT_NPARAM];    /* enum hasel_opt_param, in the order given */
    double lower[HASEL_OPT_NPARAM]; /* bounds, indexed by enum hasel_opt_param (Eq. 15-18 by default) */
    double upper[HASEL_OPT_NPARAM];
    int mu, lambda, generations, seed;
    int selection;                  /* enum hasel_es_selection: plus | comma */
    int recombination;              /* enum hasel_es_recombination: discrete | intermediate */
    int objective;                  /* enum hasel_objective: paper | max_strain */
    double tau_global, tau_local;   /* 0: the strategy's defaults */
    double sigma_init, sigma_min;   /* fractions of each range */
    int points;                     /* states per curve above the split (and as many below) */
    int nodes;                      /* model evaluations per design, splined to the states (0: every state) */
    char muscle_path[HASEL_PATH_MAX]; /* muscle file ("" : the built-in triceps surae) */
    hasel_muscle muscle;
    double strain_fraction, split_strain, force_target;
    double weight_strain, weight_mimicry, weight_force;
    double min_efficiency;
    double min_margin_removed;      /* the old min_margin key: refused with a pointer to the three below */
    double min_margin_film, min_margin_liquid, min_margin_air; /* 0: none */
    double min_load_margin;         /* blocked force / [load] force (default 1 with a load, else none) */
    int driver_tier;                /* enum hasel_driver_tier_mode as read; after finish: 1 on, 0 off */
    int driver_levels;              /* voltages the driver netlist is characterised at (voltage searched) */
    double max_voltage, max_peak_current, max_peak_power, max_charge_time; /* HUGE_VAL: none */
    int circuit_top_k;              /* per generation, the best k offspring also run through the netlist */
    int circuit_final;              /* on: the final best runs through the netlist too */
    char circuit_voltage_param[32]; /* the netlist's .param set to scale x the candidate's voltage ("": none) */
    double circuit_voltage_scale;   /* 1 (a source in volts); 1/gain for an amplifier's set point */
} hasel_optimize_config;

enum hasel_driver_tier_mode { HASEL_DRIVER_TIER_AUTO = 0, HASEL_DRIVER_TIER_ON = 1, HASEL_DRIVER_TIER_OFF = 2 };

/* The defaults: the paper's mu 1000, lambda 100, 100 generations, all four parameters over
 * Eq. 15-18, objective paper, seed 1, no circuit tier. */
void hasel_optimize_config_defaults(hasel_optimize_config *c);

/* Copies the [optimize] key table into keys, with each offset moved by base (the offset of the
 * hasel_optimize_config in the struct the scene is read into). Returns the count, or 0 (nothing
 * copied) when max cannot hold them all: a key table cut short would silently lose keys. */
size_t hasel_optimize_keys(hasel_ini_key *keys, size_t max, size_t base);

/* After reading: parses the parameter list, loads the muscle, checks the bounds, the keys that
 * go together and that every key given has an effect. seen: the lines of the keys hasel_optimize_keys
 * gave (0: absent); active: the scene's analysis is optimize; netlist: the scene drives a netlist;
 * load_force: its [load] force, N; design: the scene's width, alpha0, thickness and voltage (the
 * values of the parameters not searched). Errors name path:line. */
int hasel_optimize_config_finish(hasel_optimize_config *c, const unsigned *seen, const char *path, int active,
                                 int netlist, double load_force, const double design[HASEL_OPT_NPARAM], hasel_error *err);

#endif
