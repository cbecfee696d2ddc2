/* Result files that appear complete or not at all: written to a temporary name in the target's
 * folder (path.tmp.XXXXXX, created with O_EXCL | O_NOFOLLOW: never an existing file, never
 * through a link, and registered for removal on a fatal signal, sys/cleanup.h), then renamed
 * over it. "-" means standard output (written directly).
 * For a writer that needs a descriptor (a child process writing the file): hasel_outfile_open,
 * then hasel_outfile_fd (dup it for the child), then commit or abort as usual. For a program that
 * opens the file by name itself: hasel_outfile_reserve and o->tmp. */
#ifndef HASEL_OUTFILE_H
#define HASEL_OUTFILE_H

#include <stdio.h>

#include "../scene/inifile.h"

typedef struct hasel_outfile {
    FILE *fp;
    int is_stdout;
    char path[HASEL_PATH_MAX];
    char tmp[HASEL_PATH_MAX];
} hasel_outfile;

int hasel_outfile_open(hasel_outfile *o, const char *path, hasel_error *err);
/* The descriptor of an open outfile (-1 when none: reserved, or committed); close-on-exec. */
int hasel_outfile_fd(const hasel_outfile *o);
/* Creates the temporary file (o->tmp) and closes it, for a program that writes it by name
 * (gnuplot's `set output`); commit renames it into place, abort removes it. */
int hasel_outfile_reserve(hasel_outfile *o, const char *path, hasel_error *err);
/* Flushes, closes and renames; on any failure removes the temporary file. */
int hasel_outfile_commit(hasel_outfile *o, hasel_error *err);
/* Closes and removes the temporary file (safe to call after a failed open). */
void hasel_outfile_abort(hasel_outfile *o);

/* Creates the folder dir and its parents (mode 0777 less umask); an existing folder is fine. */
int hasel_outfile_mkdirs(const char *dir, hasel_error *err);

/* Writes text to path atomically. */
int hasel_outfile_write_text(const char *path, const char *text, hasel_error *err);

#endif
