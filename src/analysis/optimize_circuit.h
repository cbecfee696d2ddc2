/* The circuit tier of the optimisation: one candidate design through the scene's driver netlist
 * (solve/cosim.h, the same path as `haselsim run` of a netlist scene), reduced to the figures the
 * electrical constraints need. One ngspice per process: under MPI each rank has its own. */
#ifndef HASEL_CIRCUIT_EVAL_H
#define HASEL_CIRCUIT_EVAL_H

#include "../scene/scene.h"

#include "../optimize/cost.h"

/* Runs the scene's netlist with the scene's fibre replaced by f. With [optimize]
 * circuit_voltage_param, that .param of the netlist is set to circuit_voltage_scale x f->voltage
 * (a [drive] parameters override); without it the netlist's sources set the voltage. The figures:
 * the largest |total current into the fibres|, the largest power into the fibres (sum over fibres of
 * max v i: charging; power a discharge gives back is not counted), the sources' net energy, and for the first fibre its largest strain, its margins
 * and the first time its strain reached 90 % of target_strain (driver.h). */
int hasel_circuit_eval(const hasel_scene *s, const hasel_fibre *f, double target_strain, hasel_dynamic_figures *out,
                       hasel_error *err);

/* The scene's [drive] parameters with circuit_voltage_param set for a candidate voltage (V), into
 * out (size bytes), checked. */
int hasel_circuit_params(const hasel_scene *s, double voltage, char *out, size_t size, hasel_error *err);

/* A netlist scene that runs design f through s's netlist, for a full `haselsim run` of it (the
 * final circuit run with its audit): a copy of s with analysis = transient and f as its fibre,
 * circuit_voltage_param set among its [drive] parameters. hasel_circuit_scene_done is kept for
 * symmetry (nothing to release). */
int hasel_circuit_scene(const hasel_scene *s, const hasel_fibre *f, hasel_scene *out, hasel_error *err);
void hasel_circuit_scene_done(const hasel_scene *s, const hasel_scene *out);

#endif
