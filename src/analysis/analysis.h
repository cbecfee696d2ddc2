/* The analyses a scene can ask for, as one table (docs/architecture.md): each has a name, a run
 * that computes its result, a write that puts its files into an output folder, a text that
 * summarises it for a person, and a free. The CLI only parses arguments, looks the scene's
 * analysis up here and calls these in order, so that adding an analysis is one entry here (and
 * its own files), not a new branch in each caller. */
#ifndef HASEL_ANALYSIS_H
#define HASEL_ANALYSIS_H

#include <stdio.h>

#include "../report/outdir.h"
#include "../scene/scene.h"
#include "sweep.h"

/* What the caller decides for a run (the rest comes from the scene). */
typedef struct hasel_run_env {
    hasel_progress_fn progress; /* a run of many parts (sweep values, frequencies, generations, a large
                                   muscle's points) reports them here, with a label as user; NULL: none */
    hasel_outdir *dir;          /* the output folder, for what a run writes while it runs (ngspice's
                                   circuit.raw, the optimiser's best-circuit subfolder); NULL: none */
} hasel_run_env;

typedef struct hasel_analysis_type {
    const char *name;  /* as in [scene] analysis */
    int all_ranks;     /* 1: runs on every MPI rank (the optimiser); 0: rank 0 alone */
    /* Computes the result into *result (owned by the caller, released with free), or fails. */
    int (*run)(const hasel_scene *s, const hasel_run_env *env, void **result, hasel_error *err);
    /* Writes the result's files into dir (listed as this run's, report/outdir.h) and returns the
     * summary's JSON text (malloc'ed) in *summary, what `--json` prints. */
    int (*write)(const void *result, const hasel_scene *s, hasel_outdir *dir, char **summary, hasel_error *err);
    /* The result for a person; dir is the output folder's name. */
    void (*text)(FILE *fp, const void *result, const hasel_scene *s, const char *dir);
    /* Warnings about the result (e.g. a .meas that gave no value), or NULL. */
    void (*warn)(FILE *fp, const void *result, const hasel_scene *s);
    /* Whether a finished run succeeded (its files are kept either way), or NULL: it did. */
    int (*verdict)(const void *result, const hasel_scene *s, const char *dir, hasel_error *err);
    void (*free)(void *result);
} hasel_analysis_type;

/* The scene's analysis (a transient dispatches on its drive inside). */
const hasel_analysis_type *hasel_analysis_of(const hasel_scene *s);

/* The checks a run of s makes before it starts (the design the model accepts; for a curve the
 * pouch), so that bad input is refused before an output folder is touched. */
int hasel_analysis_check(const hasel_scene *s, hasel_error *err);

#endif
