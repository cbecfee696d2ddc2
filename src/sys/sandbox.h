/* Confined child processes: the kernel, not a text scan, keeps what a netlist or a plot script
 * says from running programs, opening the network or touching files outside its folders.
 *
 * Every ngspice simulation (with its co-simulation) and every gnuplot run happens in a child
 * process that, before it reads any input, restricts itself:
 * - seccomp (libseccomp): no execve (the gnuplot child may execute exactly the one program it
 *   was started for), no fork/vfork/clone of a new process (threads stay allowed), no sockets,
 *   no ptrace, mounts, namespaces, BPF, io_uring or module loading. A forbidden call fails with
 *   EPERM, so ngspice's `shell` and gnuplot's `system` simply fail.
 * - Landlock (Linux >= 5.13): file access limited to reading the folders and files the caller
 *   names, writing only the child's private work folder (and files named for writing), executing
 *   only the files named; on kernels with Landlock ABI >= 4 no TCP bind/connect, >= 6 no signals to
 *   processes outside the child.
 * The parent supervises the child: a wall-clock limit and a resident-memory ceiling (it kills
 * the child and says which limit), a crash or kill becomes a one-line error naming what ran and
 * the signal, the private folder is removed whatever happened, and the child's result reaches the
 * parent only complete (a length-checked blob, sys/blob.h). Fatal signals of the parent kill the
 * child (sys/cleanup.h). No global state: everything a run needs is in its arguments. */
#ifndef HASEL_SANDBOX_H
#define HASEL_SANDBOX_H

#include <stddef.h>

#include "../status.h"
#include "blob.h"

typedef struct hasel_sandbox_rules {
    const char *const *read_dirs;   /* NULL-terminated (or NULL): read files and list folders beneath */
    const char *const *read_files;  /* NULL-terminated: read exactly these files (e.g. /dev/null) */
    const char *const *write_files; /* NULL-terminated: existing files the child may write and truncate */
    const char *const *exec_files;  /* NULL-terminated: files the child may execute (a program, its loader) */
    int read_everything;            /* 1: reads anywhere (trusted input); writes stay confined */
    int require_landlock;           /* 1: refuse to run where the kernel has no Landlock (untrusted input) */
} hasel_sandbox_rules;

typedef struct hasel_sandbox_limits {
    double wall_s;       /* s of wall-clock time, 0: none */
    double memory_bytes; /* resident memory ceiling of the child, 0: none */
    const char *what;    /* what runs, for messages: "netlist examples/x.cir", "gnuplot for a.png" */
} hasel_sandbox_limits;

/* What the parent learnt about the child. */
typedef struct hasel_sandbox_report {
    int landlock_abi; /* the Landlock ABI the child was confined with (0: none, seccomp only) */
    double wall_s;    /* s the child lived */
    double peak_rss;  /* bytes, the largest resident size seen */
} hasel_sandbox_report;

/* The Landlock ABI this kernel offers (0 if none). HASEL_SANDBOX_NO_LANDLOCK=1 in the environment
 * makes it 0 (to test the refusal on kernels that have it). */
int hasel_sandbox_landlock_abi(void);

/* Work done in the child, after confinement: reads what it needs, writes its result into out.
 * work_dir is the child's private folder (also its TMPDIR). Returns a status; err's message
 * reaches the parent. The child ends with _exit: nothing it allocated needs freeing. */
typedef int (*hasel_sandbox_job)(void *user, const char *work_dir, hasel_blob *out, hasel_error *err);

/* Runs job in a confined child. On success result holds the child's blob (the caller releases
 * it). The private folder exists from before the fork until the child is reaped; keep_file, if
 * set, names a file inside it ("circuit.raw") that is moved out first to keep_dest through
 * keep (a callback that installs it, e.g. by copy and rename; NULL keep: ignored). */
typedef int (*hasel_sandbox_keep)(void *user, const char *path_in_work_dir, hasel_error *err);
int hasel_sandbox_run(const hasel_sandbox_rules *rules, const hasel_sandbox_limits *lim, hasel_sandbox_job job,
                      void *user, hasel_blob *result, hasel_sandbox_keep keep, void *keep_user,
                      hasel_sandbox_report *report, hasel_error *err);

/* Runs the program argv[0] (an absolute path) confined, with the given bytes on its standard
 * input, its standard output to /dev/null, its error output collected into log (at most 64 kB).
 * *exit_status is its exit code (or 128 + signal). The program may execute only argv[0] itself
 * (and the files in rules->exec_files, e.g. the dynamic loader). */
int hasel_sandbox_exec(const hasel_sandbox_rules *rules, const hasel_sandbox_limits *lim, char *const argv[],
                       char *const envp[], const void *input, size_t input_size, hasel_blob *log, int *exit_status,
                       hasel_error *err);

#endif
