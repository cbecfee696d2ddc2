/* The cleanup registry (see cleanup.h). Fixed tables of slots, each with a flag that says whether
 * the slot holds a complete entry: a slot's text is written before its flag is raised and its
 * flag lowered before the slot is reused, so that a handler interrupting either sees a whole
 * entry or none. The handler uses only async-signal-safe calls (kill, unlinkat, openat,
 * getdents64, close, write, _exit). */
#define _GNU_SOURCE /* getdents64 (glibc >= 2.30) */
#include "cleanup.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "../scene/inifile.h" /* HASEL_PATH_MAX */

#define MAX_FILES 64
#define MAX_DIRS 16
#define MAX_CHILDREN 32

typedef struct {
    volatile sig_atomic_t used;
    char path[HASEL_PATH_MAX];
} path_slot;

static path_slot files[MAX_FILES], dirs[MAX_DIRS];
static volatile sig_atomic_t child_used[MAX_CHILDREN];
static volatile pid_t child_pid[MAX_CHILDREN];
static volatile pid_t owner; /* the process that installed the handlers (0: not installed) */

static const int fatal_signals[] = {SIGINT, SIGTERM, SIGXFSZ};

int hasel_cleanup_status(int sig) { return 128 + sig; }

static int add_path(path_slot *table, size_t n, const char *what, const char *path, hasel_error *err)
{
    const size_t len = strlen(path);
    if (len == 0 || len >= HASEL_PATH_MAX)
        return hasel_error_set(err, HASEL_EINVAL, "cleanup: %s path '%.60s' is empty or too long", what, path);
    for (size_t i = 0; i < n; ++i)
        if (!table[i].used) {
            memcpy(table[i].path, path, len + 1);
            atomic_signal_fence(memory_order_seq_cst); /* the text before the flag */
            table[i].used = 1;
            return HASEL_OK;
        }
    return hasel_error_set(err, HASEL_EINTERNAL, "cleanup: more than %zu temporary %ss at once", n, what);
}

static void remove_path(path_slot *table, size_t n, const char *path)
{
    for (size_t i = 0; i < n; ++i)
        if (table[i].used && strcmp(table[i].path, path) == 0) {
            table[i].used = 0;
            atomic_signal_fence(memory_order_seq_cst);
            return;
        }
}

int hasel_cleanup_add_file(const char *path, hasel_error *err) { return add_path(files, MAX_FILES, "file", path, err); }
void hasel_cleanup_remove_file(const char *path) { remove_path(files, MAX_FILES, path); }
int hasel_cleanup_add_dir(const char *path, hasel_error *err) { return add_path(dirs, MAX_DIRS, "folder", path, err); }
void hasel_cleanup_remove_dir(const char *path) { remove_path(dirs, MAX_DIRS, path); }

int hasel_cleanup_add_child(pid_t pid, hasel_error *err)
{
    if (pid <= 0) return hasel_error_set(err, HASEL_EINVAL, "cleanup: child pid %ld", (long)pid);
    for (size_t i = 0; i < MAX_CHILDREN; ++i)
        if (!child_used[i]) {
            child_pid[i] = pid;
            atomic_signal_fence(memory_order_seq_cst);
            child_used[i] = 1;
            return HASEL_OK;
        }
    return hasel_error_set(err, HASEL_EINTERNAL, "cleanup: more than %d child processes at once", MAX_CHILDREN);
}

void hasel_cleanup_remove_child(pid_t pid)
{
    for (size_t i = 0; i < MAX_CHILDREN; ++i)
        if (child_used[i] && child_pid[i] == pid) {
            child_used[i] = 0;
            atomic_signal_fence(memory_order_seq_cst);
            return;
        }
}

/* Removes what the folder fd holds, without following links: files and links are unlinked,
 * folders emptied the same way (depth levels further down) and removed. Async-signal-safe. */
static void empty_dir(int fd, int depth)
{
    char buf[4096];
    for (;;) {
        ssize_t n = getdents64(fd, buf, sizeof buf);
        if (n <= 0) break;
        for (ssize_t off = 0; off < n;) {
            struct dirent64 *e = (struct dirent64 *)(buf + off);
            off += e->d_reclen;
            const char *name = e->d_name;
            if (name[0] == '.' && (name[1] == '\0' || (name[1] == '.' && name[2] == '\0'))) continue;
            if (unlinkat(fd, name, 0) == 0 || errno != EISDIR) continue;
            if (depth > 0) {
                int sub = openat(fd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
                if (sub >= 0) {
                    empty_dir(sub, depth - 1);
                    close(sub);
                }
            }
            unlinkat(fd, name, AT_REMOVEDIR);
        }
    }
}

void hasel_cleanup_run(void)
{
    for (size_t i = 0; i < MAX_CHILDREN; ++i)
        if (child_used[i]) kill(child_pid[i], SIGKILL);
    for (size_t i = 0; i < MAX_FILES; ++i)
        if (files[i].used) unlink(files[i].path);
    for (size_t i = 0; i < MAX_DIRS; ++i)
        if (dirs[i].used) {
            int fd = open(dirs[i].path, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
            if (fd >= 0) {
                empty_dir(fd, 1);
                close(fd);
            }
            rmdir(dirs[i].path);
        }
}

/* "haselsim: stopped by SIGINT: this run's unfinished files removed" and the status 128 + sig. */
static void on_fatal(int sig)
{
    if (getpid() != owner) _exit(hasel_cleanup_status(sig)); /* a forked child: the parent cleans up */
    hasel_cleanup_run();
    const char *name = sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGXFSZ (file size limit)";
    char line[160] = "haselsim: stopped by ";
    size_t n = strlen(line);
    for (const char *p = name; *p && n < sizeof line - 1; ++p) line[n++] = *p;
    static const char tail[] = ": this run's unfinished files removed\n";
    for (const char *p = tail; *p && n < sizeof line - 1; ++p) line[n++] = *p;
    ssize_t w = write(STDERR_FILENO, line, n);
    (void)w;
    _exit(hasel_cleanup_status(sig));
}

int hasel_cleanup_install(hasel_error *err)
{
    if (owner == getpid()) return HASEL_OK;
    owner = getpid();
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_fatal;
    sigemptyset(&sa.sa_mask);
    /* One handler at a time: a second signal waits (and never comes back: the first _exits). */
    for (size_t i = 0; i < sizeof fatal_signals / sizeof fatal_signals[0]; ++i) sigaddset(&sa.sa_mask, fatal_signals[i]);
    for (size_t i = 0; i < sizeof fatal_signals / sizeof fatal_signals[0]; ++i)
        if (sigaction(fatal_signals[i], &sa, NULL) != 0)
            return hasel_error_set(err, HASEL_EINTERNAL, "cannot install the handler of signal %d: %s", fatal_signals[i],
                                   strerror(errno));
    return HASEL_OK;
}

void hasel_cleanup_block(int block)
{
    sigset_t set;
    sigemptyset(&set);
    for (size_t i = 0; i < sizeof fatal_signals / sizeof fatal_signals[0]; ++i) sigaddset(&set, fatal_signals[i]);
    sigprocmask(block ? SIG_BLOCK : SIG_UNBLOCK, &set, NULL);
}
