/* What a fatal signal must undo: temporary files, private temporary folders and confined child
 * processes that a run has under way. A run registers each one when it creates it and removes it
 * from the registry when it has renamed, removed or reaped it. SIGINT, SIGTERM and SIGXFSZ (see
 * hasel_cleanup_install) then kill the registered children, unlink the registered files, remove
 * the registered folders (with what is in them), print one line and end the process with the
 * documented status (docs/cli.md), so that a folder holds either the previous complete set of
 * results or the new one. This is the one process-wide registry outside the ngspice bridge: a
 * signal handler can reach nothing else. Everything here is async-signal-safe where a handler
 * calls it. */
#ifndef HASEL_CLEANUP_H
#define HASEL_CLEANUP_H

#include <sys/types.h>

#include "../status.h"

/* Installs the handlers (once per process; the CLI calls it). Library users that do not call it
 * keep their own signal dispositions; the registry then only records. */
int hasel_cleanup_install(hasel_error *err);

/* A temporary file (absolute or relative to the working folder at registration). */
int hasel_cleanup_add_file(const char *path, hasel_error *err);
void hasel_cleanup_remove_file(const char *path);

/* A private temporary folder, removed with its contents (one level of files and folders below). */
int hasel_cleanup_add_dir(const char *path, hasel_error *err);
void hasel_cleanup_remove_dir(const char *path);

/* A child process, killed (SIGKILL) on a fatal signal. */
int hasel_cleanup_add_child(pid_t pid, hasel_error *err);
void hasel_cleanup_remove_child(pid_t pid);

#endif
