/* Writers for a transient run: the time series CSV (units in the header), the summary JSON
 * (energy books, solver statistics, margins) and the gnuplot figures of waveforms and energy. */
#ifndef HASEL_RUN_REPORT_H
#define HASEL_RUN_REPORT_H

#include <stdio.h>

#include "../scene/scene.h"
#include "../solve/transient.h"

int hasel_report_timeseries_csv(FILE *fp, const hasel_transient_result *r, hasel_error *err);

/* Adds the run's summary members to a cJSON object (passed as void * to keep cJSON out of the API):
 * scene, analysis, drive = ideal, the model's effects, fibres[] (one entry: the scene's fibres in
 * parallel) and, with breakdown on, the smallest margins (docs/summary.schema.json). */
void hasel_report_run_json_fill(void *object, const hasel_scene *s, const hasel_model *m,
                                const hasel_transient_result *r);

/* One entry of a summary's fibres[], the same for an ideal drive and a netlist: instance (NULL:
 * null, no netlist), count, max_strain, final_strain, peak_current_A, energy, solver and margins
 * {film, liquid, air} (the run's smallest, film/liquid/air order; unknown ones null). */
void hasel_report_fibre_json_fill(void *object, const hasel_scene *s, const hasel_model *m,
                                  const hasel_transient_result *r, const char *instance, const double margins[3]);

/* The model's "effects" list (and its drive's "waveform" when with_waveform) into a cJSON object. */
void hasel_report_model_json_fill(void *object, const hasel_model *m, int with_waveform);

/* Returns a malloc'd JSON text of the whole summary (caller frees). */
int hasel_report_run_json(const hasel_scene *s, const hasel_model *m, const hasel_transient_result *r, char **text,
                          hasel_error *err);

/* Prints a short readable summary with units. */
void hasel_report_run_text(FILE *fp, const hasel_scene *s, const hasel_transient_result *r);

/* Waveforms (voltage, current, strain, velocity, force, energies against time) into path. */
int hasel_report_run_plot(const hasel_transient_result *r, const char *title, const char *path, hasel_error *err);

/* The energy books as a bar chart into path. */
int hasel_report_energy_plot(const hasel_transient_result *r, const char *title, const char *path, hasel_error *err);

#endif
