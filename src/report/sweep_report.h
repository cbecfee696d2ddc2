/* Writers for a sweep: sweep.csv (one row per value, units in the header), its JSON summary
 * members, and the figure (force-length or force-velocity beside the muscle, or the ring-down). */
#ifndef HASEL_SWEEP_REPORT_H
#define HASEL_SWEEP_REPORT_H

#include <stdio.h>

#include "../analysis/sweep.h"
#include "../muscle/muscle.h"

int hasel_report_sweep_csv(FILE *fp, const hasel_scene *s, const hasel_sweep_result *r, hasel_error *err);
void hasel_report_sweep_json_fill(void *object, const hasel_scene *s, const hasel_sweep_result *r);
int hasel_report_sweep_plot(const hasel_scene *s, const hasel_sweep_result *r, const hasel_muscle *muscle,
                            const char *path, hasel_error *err);

/* One line per value for a person: what the sweep recorded (dir: the output folder's name). */
void hasel_report_sweep_text(FILE *fp, const hasel_scene *s, const hasel_sweep_result *r, const char *dir);

#endif
