/* A gnuplot session that draws one figure into a file (.png via pngcairo, .svg). The figure is
 * drawn to a temporary name and renamed, like every other result file. */
#ifndef HASEL_PLOT_H
#define HASEL_PLOT_H

#include <stdio.h>

#include "../status.h"

typedef struct hasel_plot hasel_plot;

int hasel_plot_open(hasel_plot **pl, const char *path, hasel_error *err);
/* The stream to write gnuplot commands and inline data to. */
FILE *hasel_plot_stream(hasel_plot *pl);
/* Runs the plot to completion and renames the figure into place; frees pl in every case. */
int hasel_plot_close(hasel_plot *pl, hasel_error *err);

#endif
