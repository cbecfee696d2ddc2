/* One candidate through the driver netlist (see optimize_circuit.h): the model is assembled from a
 * copy of the scene with the candidate's fibre (hasel_circuit_scene), through the one entry point
 * of a scene's co-simulation (solve/cosim_scene.h), as the transient of a netlist scene. The
 * candidate's voltage reaches the circuit as a [drive] parameter override of one .param. */
#include "optimize_circuit.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "../circuit/netlist.h"
#include "../solve/cosim_scene.h"
#include "optimize_driver.h"

/* The scene's [drive] parameters with `param=value` added for the candidate's voltage: the
 * co-simulation appends them as .param lines, and the last definition wins in ngspice. */
int hasel_circuit_params(const hasel_scene *s, double voltage, char *out, size_t size, hasel_error *err)
{
    const char *param = s->optimize.circuit_voltage_param;
    int n = param[0] == '\0' ? snprintf(out, size, "%s", s->netlist_params)
                              : snprintf(out, size, "%s%s%s=%.17g", s->netlist_params, s->netlist_params[0] ? " " : "",
                                         param, s->optimize.circuit_voltage_scale * voltage);
    if (n < 0 || (size_t)n >= size)
        return hasel_error_set(err, HASEL_EINVAL, "%s: [drive] parameters and circuit_voltage_param: too long", s->path);
    return hasel_netlist_params_check(out, err);
}

int hasel_circuit_eval(const hasel_scene *s, const hasel_fibre *f, double target_strain, hasel_dynamic_figures *out,
                       hasel_error *err)
{
    hasel_scene *sc = malloc(sizeof *sc); /* paths and the sweep: keep them off the stack */
    hasel_cosim_result *r = hasel_cosim_alloc();
    if (sc == NULL || r == NULL) {
        free(sc);
        hasel_cosim_free(r);
        return hasel_error_set(err, HASEL_ENOMEM, "circuit tier: out of memory");
    }
    int st = hasel_circuit_scene(s, f, sc, err);
    if (st == HASEL_OK) st = hasel_cosim_scene_run(sc, NULL, NULL, r, err);
    if (st == HASEL_OK) {
        hasel_dynamic_figures_of(r->fibre[0], target_strain, out);
        /* The circuit's own figures where it has them: the current into all fibres together (what
         * the driver tier's reduced source gives, and what a driver's rating is about), the
         * supply of every source, the margins of the first fibre. */
        out->peak_current = r->peak_fibre_current;
        out->supply_energy = r->supply;
        out->film_margin = r->margins[0].film;
        out->liquid_margin = r->margins[0].liquid;
        out->air_margin = r->margins[0].air;
        out->peak_power = 0.0;
        for (size_t k = 0; k < r->nfibres; ++k) {
            const hasel_transient_result *fr = r->fibre[k];
            double p = 0.0;
            for (size_t i = 0; i < fr->n; ++i) p = fmax(p, fr->samples[i].voltage * fr->samples[i].current);
            out->peak_power += p;
        }
    }
    if (st != HASEL_OK) hasel_error_prefix(err, "circuit tier (%s)", s->netlist);
    hasel_cosim_free(r);
    free(sc);
    return st;
}

int hasel_circuit_scene(const hasel_scene *s, const hasel_fibre *f, hasel_scene *out, hasel_error *err)
{
    *out = *s;
    out->analysis = HASEL_ANALYSIS_TRANSIENT;
    hasel_scene_set_fibre(out, f);
    return hasel_circuit_params(s, f->voltage, out->netlist_params, sizeof out->netlist_params, err);
}

void hasel_circuit_scene_done(const hasel_scene *s, const hasel_scene *out)
{
    (void)s;
    (void)out; /* nothing to clean up: the voltage travels as a parameter, not as a file */
}
