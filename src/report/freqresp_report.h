/* The frequency response's CSV, summary.json, Bode figure and terminal text (analysis/freqresp.h). */
#ifndef HASEL_FREQRESP_REPORT_H
#define HASEL_FREQRESP_REPORT_H

#include <stdio.h>

#include <cjson/cJSON.h>

#include "../analysis/freqresp.h"

/* gain_dB: the stroke per volt against the linearised model's static gain, 20 log10(|X1| / (A |H(0)|)). */
int hasel_report_freqresp_csv(FILE *fp, const hasel_scene *s, const hasel_freqresp_result *r, hasel_error *err);
void hasel_report_freqresp_json_fill(cJSON *root, const hasel_scene *s, const hasel_freqresp_result *r);
int hasel_report_freqresp_plot(const hasel_scene *s, const hasel_freqresp_result *r, const char *path, hasel_error *err);
void hasel_report_freqresp_text(FILE *fp, const hasel_scene *s, const hasel_freqresp_result *r, const char *dir);

#endif
