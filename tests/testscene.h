/* Scene and co-simulation fixtures for the tests and benchmarks: an example scene of the source
 * tree (tests/ and tests/bench/ run the shipped examples/ scenes as users would, so they load them
 * the same way, from one place), a text file written whole, a fibre held at a fixed angle. */
#ifndef HASEL_TESTSCENE_H
#define HASEL_TESTSCENE_H

#include <stdio.h>
#include <stdlib.h>

#include "scene/scene.h"

/* examples/NAME loaded (malloc'ed: free it), or NULL with the loader's message on stderr. */
static inline hasel_scene *hasel_test_example(const char *name)
{
    char path[512];
    snprintf(path, sizeof path, "%s/examples/%s", HASEL_SOURCE_DIR, name);
    hasel_scene *s = malloc(sizeof *s);
    hasel_error err = {0};
    if (s != NULL && hasel_scene_load(path, s, &err) == HASEL_OK) return s;
    fprintf(stderr, "%s: %s\n", path, s != NULL ? err.message : "out of memory");
    free(s);
    return NULL;
}

/* The defaults with analysis = sweep over an ideal drive's activation: ramp, hold and fall (s),
 * t_end at the fall's end; the caller sets the sweep, the load and the effects. */
static inline void hasel_test_sweep_scene(hasel_scene *s, double ramp, double hold, double fall)
{
    hasel_scene_defaults(s);
    s->analysis = HASEL_ANALYSIS_SWEEP;
    s->ramp = ramp;
    s->hold = hold;
    s->fall = fall;
    s->t_end = ramp + hold + fall;
}

/* A co-simulation's prescribed path (solve/cosim.h hasel_cosim_options.path): every fibre held at
 * the angle of the hasel_test_fixed_path that user points to, at rest. */
typedef struct {
    double alpha; /* rad */
} hasel_test_fixed_path;

static inline int hasel_test_hold_path(void *user, size_t fibre, double t, double *alpha, double *rate)
{
    (void)fibre;
    (void)t;
    *alpha = ((const hasel_test_fixed_path *)user)->alpha;
    *rate = 0.0;
    return 0;
}

#endif
