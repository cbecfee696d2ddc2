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

/* User text (a scene's name, a model's or an element's name, a title built from them) as one
 * gnuplot single-quoted string: quotes doubled, and every byte that is not printable UTF-8
 * (hasel_utf8_printable: control characters, invalid sequences) replaced by '?'. Inside single
 * quotes gnuplot expands no backslash escapes and runs no `system`/backquote; the command that
 * takes it must also say `noenhanced`, so that no ^ _ @ { } markup is read either. */
void hasel_plot_put_text(FILE *g, const char *s);
/* The same for printf-style text (at most 480 bytes after formatting). */
void hasel_plot_put_textf(FILE *g, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* User text as a double-quoted column of an inline data block ("$d << EOD"): the same
 * replacement, and '"' written as '\''. */
void hasel_plot_put_column(FILE *g, const char *s);

#endif
