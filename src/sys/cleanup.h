/* What a fatal signal must undo: temporary files, private temporary folders and confined child
 * processes that a run has under way. A run registers each one when it creates it and removes it
 * from the registry when it has renamed, removed or reaped it. SIGINT, SIGTERM and SIGXFSZ (see
 * hasel_cleanup_install) then kill the registered children, unlink the registered files, remove
 * the registered folders (with what is in them), print one line and end the process with the
 * documented status (docs/cli.md; hasel_cleanup_status), so that a folder holds either the previous complete set of
 * results or the new one. This is the one process-wide registry outside the ngspice bridge: a
 * signal handler can reach nothing else. Everything here is async-signal-safe where a handler
 * calls it. */
#ifndef HASEL_CLEANUP_H
#define HASEL_CLEANUP_H

#include <sys/types.h>

#include "../status.h"

/* Installs the handlers (once per process; the CLI calls it). Library users that do not call it
 * keep their own signal dispositions; the registry then only records. In a forked child (a pid
 * other than the installer's) the handler only exits with the status: the parent cleans up. */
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

/* What the handler does before its line and exit: kills the registered children, unlinks the
 * registered files, empties (two levels deep, never following a link) and removes the
 * registered folders. Async-signal-safe. */
void hasel_cleanup_run(void);

/* The exit status after the fatal signal sig: 128 + sig (SIGINT 130, SIGTERM 143, SIGXFSZ 153
 * on Linux), as a shell reports a process killed by it. */
int hasel_cleanup_status(int sig);

/* Holds back (block = 1) or lets through (0) SIGINT, SIGTERM and SIGXFSZ, around a step that
 * must not stop half way (an output folder's commit: a few renames); a signal that came in the
 * meantime is handled at the unblock. */
void hasel_cleanup_block(int block);

#endif
