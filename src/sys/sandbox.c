/* Confined child processes (see sandbox.h): fork, restrict (no_new_privs, Landlock, seccomp),
 * work or exec, and a parent that supervises time, memory and the way the child ended. */
#define _GNU_SOURCE /* close_range, O_PATH, strsignal */
#include "sandbox.h"

#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <linux/landlock.h>
#include <math.h>
#include <poll.h>
#include <sched.h>
#include <seccomp.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cleanup.h"

/* Landlock constants newer than Debian 12's kernel headers (6.1): the running kernel may be newer. */
#ifndef LANDLOCK_ACCESS_FS_TRUNCATE
#define LANDLOCK_ACCESS_FS_TRUNCATE (1ULL << 14)
#endif
#ifndef LANDLOCK_ACCESS_FS_IOCTL_DEV
#define LANDLOCK_ACCESS_FS_IOCTL_DEV (1ULL << 15)
#endif
#define LL_NET_BIND_TCP (1ULL << 0)
#define LL_NET_CONNECT_TCP (1ULL << 1)
#define LL_SCOPE_ABSTRACT_UNIX_SOCKET (1ULL << 0)
#define LL_SCOPE_SIGNAL (1ULL << 1)

/* The ruleset attribute as of Landlock ABI 6; older kernels are given a shorter prefix of it. */
typedef struct {
    uint64_t handled_access_fs, handled_access_net, scoped;
} ll_ruleset_attr;

#define LL_FS_ABI1                                                                                                 \
    (LANDLOCK_ACCESS_FS_EXECUTE | LANDLOCK_ACCESS_FS_WRITE_FILE | LANDLOCK_ACCESS_FS_READ_FILE |                   \
     LANDLOCK_ACCESS_FS_READ_DIR | LANDLOCK_ACCESS_FS_REMOVE_DIR | LANDLOCK_ACCESS_FS_REMOVE_FILE |                \
     LANDLOCK_ACCESS_FS_MAKE_CHAR | LANDLOCK_ACCESS_FS_MAKE_DIR | LANDLOCK_ACCESS_FS_MAKE_REG |                    \
     LANDLOCK_ACCESS_FS_MAKE_SOCK | LANDLOCK_ACCESS_FS_MAKE_FIFO | LANDLOCK_ACCESS_FS_MAKE_BLOCK |                 \
     LANDLOCK_ACCESS_FS_MAKE_SYM)
#define LL_FILE_RIGHTS                                                                                             \
    (LANDLOCK_ACCESS_FS_EXECUTE | LANDLOCK_ACCESS_FS_WRITE_FILE | LANDLOCK_ACCESS_FS_READ_FILE |                   \
     LANDLOCK_ACCESS_FS_TRUNCATE | LANDLOCK_ACCESS_FS_IOCTL_DEV)
#define LL_READ (LANDLOCK_ACCESS_FS_READ_FILE | LANDLOCK_ACCESS_FS_READ_DIR)
#define LL_WORK                                                                                                    \
    (LANDLOCK_ACCESS_FS_WRITE_FILE | LANDLOCK_ACCESS_FS_READ_FILE | LANDLOCK_ACCESS_FS_READ_DIR |                  \
     LANDLOCK_ACCESS_FS_REMOVE_DIR | LANDLOCK_ACCESS_FS_REMOVE_FILE | LANDLOCK_ACCESS_FS_MAKE_DIR |                \
     LANDLOCK_ACCESS_FS_MAKE_REG | LANDLOCK_ACCESS_FS_REFER | LANDLOCK_ACCESS_FS_TRUNCATE)

#define RESULT_MAGIC 0x68617365u /* "hase": a complete message from the child starts with it */
#define RESULT_FD 3
#define LOG_MAX 65536

int hasel_sandbox_landlock_abi(void)
{
    const char *off = getenv("HASEL_SANDBOX_NO_LANDLOCK");
    if (off != NULL && strcmp(off, "1") == 0) return 0;
    long v = syscall(SYS_landlock_create_ruleset, NULL, (size_t)0, LANDLOCK_CREATE_RULESET_VERSION);
    return v > 0 ? (int)v : 0;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- in the child ---- */

static uint64_t fs_handled(int abi)
{
    uint64_t h = LL_FS_ABI1;
    if (abi >= 2) h |= LANDLOCK_ACCESS_FS_REFER;
    if (abi >= 3) h |= LANDLOCK_ACCESS_FS_TRUNCATE;
    if (abi >= 5) h |= LANDLOCK_ACCESS_FS_IOCTL_DEV;
    return h;
}

/* One path rule; a path that does not exist is skipped when optional. */
static int ll_allow(int ruleset, const char *path, uint64_t access, uint64_t handled, int optional, hasel_error *err)
{
    int fd = open(path, O_PATH | O_CLOEXEC);
    if (fd < 0) {
        if (optional) return HASEL_OK;
        return hasel_error_set(err, HASEL_EIO, "sandbox: cannot open %s: %s", path, strerror(errno));
    }
    struct stat st;
    if (fstat(fd, &st) == 0 && !S_ISDIR(st.st_mode)) access &= LL_FILE_RIGHTS;
    struct landlock_path_beneath_attr pb = {.allowed_access = access & handled, .parent_fd = fd};
    long rc = pb.allowed_access != 0 ? syscall(SYS_landlock_add_rule, ruleset, LANDLOCK_RULE_PATH_BENEATH, &pb, 0) : 0;
    int e = errno;
    close(fd);
    if (rc != 0) return hasel_error_set(err, HASEL_EIO, "sandbox: Landlock rule for %s: %s", path, strerror(e));
    return HASEL_OK;
}

static int ll_allow_list(int ruleset, const char *const *paths, uint64_t access, uint64_t handled, int optional,
                         hasel_error *err)
{
    int s = HASEL_OK;
    for (size_t i = 0; s == HASEL_OK && paths != NULL && paths[i] != NULL; ++i)
        s = ll_allow(ruleset, paths[i], access, handled, optional, err);
    return s;
}

static int landlock_confine(const hasel_sandbox_rules *r, const char *work_dir, int abi, hasel_error *err)
{
    const uint64_t handled = fs_handled(abi);
    ll_ruleset_attr attr = {.handled_access_fs = handled};
    size_t size = sizeof attr.handled_access_fs;
    if (abi >= 4) {
        attr.handled_access_net = LL_NET_BIND_TCP | LL_NET_CONNECT_TCP;
        size += sizeof attr.handled_access_net;
    }
    if (abi >= 6) {
        attr.scoped = LL_SCOPE_ABSTRACT_UNIX_SOCKET | LL_SCOPE_SIGNAL;
        size += sizeof attr.scoped;
    }
    int rs = (int)syscall(SYS_landlock_create_ruleset, &attr, size, 0);
    if (rs < 0) return hasel_error_set(err, HASEL_EIO, "sandbox: Landlock ruleset: %s", strerror(errno));
    static const char *const devnull[] = {"/dev/null", NULL};
    int s = HASEL_OK;
    if (r->read_everything) s = ll_allow(rs, "/", LL_READ, handled, 0, err);
    if (s == HASEL_OK) s = ll_allow_list(rs, r->read_dirs, LL_READ, handled, 0, err);
    if (s == HASEL_OK) s = ll_allow_list(rs, r->read_files, LANDLOCK_ACCESS_FS_READ_FILE, handled, 1, err);
    if (s == HASEL_OK)
        s = ll_allow_list(rs, r->write_files, LANDLOCK_ACCESS_FS_WRITE_FILE | LANDLOCK_ACCESS_FS_TRUNCATE, handled, 0,
                          err);
    if (s == HASEL_OK)
        s = ll_allow_list(rs, r->exec_files, LANDLOCK_ACCESS_FS_EXECUTE | LANDLOCK_ACCESS_FS_READ_FILE, handled, 0,
                          err);
    if (s == HASEL_OK)
        s = ll_allow_list(rs, devnull, LANDLOCK_ACCESS_FS_READ_FILE | LANDLOCK_ACCESS_FS_WRITE_FILE, handled, 1, err);
    if (s == HASEL_OK && work_dir != NULL) s = ll_allow(rs, work_dir, LL_WORK, handled, 0, err);
    if (s == HASEL_OK && syscall(SYS_landlock_restrict_self, rs, 0) != 0)
        s = hasel_error_set(err, HASEL_EIO, "sandbox: Landlock restrict: %s", strerror(errno));
    close(rs);
    return s;
}

static int seccomp_confine(const char *exec_path, hasel_error *err)
{
    scmp_filter_ctx ctx = seccomp_init(SCMP_ACT_ALLOW);
    if (ctx == NULL) return hasel_error_set(err, HASEL_EIO, "sandbox: seccomp_init failed");
    const uint32_t deny = SCMP_ACT_ERRNO(EPERM);
    int rc = 0;
    /* The calls that start programs or processes, or reach the network: refusing these is the point. */
    if (exec_path != NULL)
        rc |= seccomp_rule_add(ctx, deny, SCMP_SYS(execve), 1,
                               (struct scmp_arg_cmp){.arg = 0, .op = SCMP_CMP_NE,
                                                     .datum_a = (scmp_datum_t)(uintptr_t)exec_path, .datum_b = 0});
    else
        rc |= seccomp_rule_add(ctx, deny, SCMP_SYS(execve), 0);
    rc |= seccomp_rule_add(ctx, deny, SCMP_SYS(execveat), 0);
    rc |= seccomp_rule_add(ctx, deny, SCMP_SYS(fork), 0);
    rc |= seccomp_rule_add(ctx, deny, SCMP_SYS(vfork), 0);
    /* clone of a thread stays allowed; clone3's flags sit behind a pointer seccomp cannot read, so
     * it answers ENOSYS and the C library falls back to clone. */
    rc |= seccomp_rule_add(ctx, deny, SCMP_SYS(clone), 1, SCMP_A0(SCMP_CMP_MASKED_EQ, CLONE_THREAD, 0));
    rc |= seccomp_rule_add(ctx, SCMP_ACT_ERRNO(ENOSYS), SCMP_SYS(clone3), 0);
    rc |= seccomp_rule_add(ctx, deny, SCMP_SYS(socket), 0);
    rc |= seccomp_rule_add(ctx, deny, SCMP_SYS(socketpair), 0);
    if (rc != 0) {
        seccomp_release(ctx);
        return hasel_error_set(err, HASEL_EIO, "sandbox: seccomp rules could not be added");
    }
    /* Further doors out of the confinement (best effort: a call this architecture lacks is skipped). */
    static const char *const more[] = {"ptrace", "process_vm_readv", "process_vm_writev", "mount", "umount2",
                                       "unshare", "setns", "chroot", "pivot_root", "bpf", "perf_event_open",
                                       "keyctl", "add_key", "request_key", "io_uring_setup", "io_uring_enter",
                                       "io_uring_register", "userfaultfd", "kexec_load", "kexec_file_load",
                                       "init_module", "finit_module", "delete_module", "reboot", "swapon",
                                       "swapoff", "open_by_handle_at", "name_to_handle_at", "fanotify_init",
                                       "acct", "quotactl", "personality"};
    for (size_t i = 0; i < sizeof more / sizeof more[0]; ++i) {
        int nr = seccomp_syscall_resolve_name(more[i]);
        if (nr != __NR_SCMP_ERROR) (void)seccomp_rule_add(ctx, deny, nr, 0);
    }
    rc = seccomp_load(ctx);
    seccomp_release(ctx);
    if (rc != 0) return hasel_error_set(err, HASEL_EIO, "sandbox: seccomp_load: %s", strerror(-rc));
    return HASEL_OK;
}

/* Everything a child does before it reads input: default signal dispositions (the parent's
 * handlers would clean up the parent's files), no core file, then the kernel's restrictions. */
static int child_confine(const hasel_sandbox_rules *r, const char *work_dir, int abi, const char *exec_path,
                         hasel_error *err)
{
    for (int sig = 1; sig < NSIG; ++sig)
        if (sig != SIGKILL && sig != SIGSTOP) signal(sig, SIG_DFL);
    const struct rlimit no_core = {0, 0};
    setrlimit(RLIMIT_CORE, &no_core);
    if (prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) != 0)
        return hasel_error_set(err, HASEL_EIO, "sandbox: no_new_privs: %s", strerror(errno));
    int s = abi > 0 ? landlock_confine(r, work_dir, abi, err) : HASEL_OK;
    if (s == HASEL_OK) s = seccomp_confine(exec_path, err);
    return s;
}

static void write_all(int fd, const void *p, size_t n)
{
    const unsigned char *b = p;
    while (n > 0) {
        ssize_t w = write(fd, b, n);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) return;
        b += w;
        n -= (size_t)w;
    }
}

/* ---- in the parent ---- */

static double resident_bytes(pid_t pid)
{
    char path[64];
    snprintf(path, sizeof path, "/proc/%d/statm", (int)pid);
    FILE *f = fopen(path, "r");
    if (f == NULL) return 0.0;
    unsigned long size = 0, rss = 0;
    int ok = fscanf(f, "%lu %lu", &size, &rss) == 2;
    fclose(f);
    return ok ? (double)rss * (double)sysconf(_SC_PAGESIZE) : 0.0;
}

static int rm_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw)
{
    (void)sb;
    (void)flag;
    (void)ftw;
    remove(path);
    return 0;
}

static void remove_tree(const char *dir) { nftw(dir, rm_entry, 16, FTW_DEPTH | FTW_PHYS); }

static int make_work_dir(char *dir, size_t size, hasel_error *err)
{
    const char *tmp = getenv("TMPDIR");
    if (tmp == NULL || tmp[0] != '/') tmp = "/tmp";
    int w = snprintf(dir, size, "%s/haselsim-child-XXXXXX", tmp);
    if (w < 0 || (size_t)w >= size) return hasel_error_set(err, HASEL_EIO, "sandbox: TMPDIR path too long");
    if (mkdtemp(dir) == NULL)
        return hasel_error_set(err, HASEL_EIO, "sandbox: cannot create a private folder under %s: %s", tmp,
                               strerror(errno));
    return hasel_cleanup_add_dir(dir, err);
}

enum { END_NORMAL = 0, END_WALL, END_MEMORY };

typedef struct {
    const void *in; /* bytes still to send to the child's standard input */
    size_t in_left;
    int in_fd;      /* -1 once sent (closed) */
    int out_fd;     /* what the child sends: its result or its error output */
    hasel_blob *out;
    size_t out_max; /* keep at most this much of out (the rest is read and dropped) */
} channels;

/* Feeds and drains the child until it closes its end, or a limit is reached (then kills it). */
static int supervise(pid_t pid, channels *ch, const hasel_sandbox_limits *lim, hasel_sandbox_report *rep)
{
    const double t0 = now_s();
    int end = END_NORMAL, out_open = 1;
    unsigned char buf[65536];
    while (out_open || ch->in_fd >= 0) {
        struct pollfd p[2];
        nfds_t n = 0;
        int io = -1, oo = -1;
        if (out_open) {
            p[n] = (struct pollfd){.fd = ch->out_fd, .events = POLLIN};
            oo = (int)n++;
        }
        if (ch->in_fd >= 0) {
            p[n] = (struct pollfd){.fd = ch->in_fd, .events = POLLOUT};
            io = (int)n++;
        }
        int rc = poll(p, n, 100);
        if (rc < 0 && errno != EINTR) break;
        if (rc > 0 && oo >= 0 && (p[oo].revents & (POLLIN | POLLHUP | POLLERR))) {
            ssize_t got = read(ch->out_fd, buf, sizeof buf);
            if (got > 0) {
                size_t keep = ch->out->size < ch->out_max ? ch->out_max - ch->out->size : 0;
                hasel_blob_put(ch->out, buf, (size_t)got < keep ? (size_t)got : keep);
            } else if (got == 0 || errno != EINTR) {
                out_open = 0;
            }
        }
        if (rc > 0 && io >= 0 && (p[io].revents & (POLLOUT | POLLHUP | POLLERR))) {
            ssize_t w = ch->in_left > 0 ? send(ch->in_fd, ch->in, ch->in_left, MSG_NOSIGNAL | MSG_DONTWAIT) : 0;
            if (w > 0) {
                ch->in = (const unsigned char *)ch->in + w;
                ch->in_left -= (size_t)w;
            }
            if (ch->in_left == 0 || (w < 0 && errno != EAGAIN && errno != EINTR)) {
                close(ch->in_fd);
                ch->in_fd = -1;
            }
        }
        const double rss = resident_bytes(pid);
        if (rss > rep->peak_rss) rep->peak_rss = rss;
        if (lim->wall_s > 0.0 && now_s() - t0 > lim->wall_s) end = END_WALL;
        if (lim->memory_bytes > 0.0 && rss > lim->memory_bytes) end = END_MEMORY;
        if (end != END_NORMAL) {
            kill(pid, SIGKILL);
            break;
        }
    }
    if (ch->in_fd >= 0) close(ch->in_fd);
    ch->in_fd = -1;
    rep->wall_s = now_s() - t0;
    return end;
}

static int reap(pid_t pid)
{
    int ws = 0;
    while (waitpid(pid, &ws, 0) < 0 && errno == EINTR) {
    }
    hasel_cleanup_remove_child(pid);
    return ws;
}

/* The error for a child that did not end normally; HASEL_OK if it did. */
static int ending_error(int end, int ws, const hasel_sandbox_limits *lim, const hasel_sandbox_report *rep,
                        hasel_error *err)
{
    const char *what = lim->what != NULL ? lim->what : "child process";
    if (end == END_WALL)
        return hasel_error_set(err, HASEL_ESOLVER,
                               "%s: stopped at the wall-clock limit of %.4g s ([solver] wall_limit, --wall-limit)",
                               what, lim->wall_s);
    if (end == END_MEMORY)
        return hasel_error_set(err, HASEL_ESOLVER,
                               "%s: stopped at %.0f MB resident, beyond the memory ceiling of %.0f MB "
                               "([solver] memory_limit)",
                               what, rep->peak_rss / 1048576.0, lim->memory_bytes / 1048576.0);
    if (WIFSIGNALED(ws))
        return hasel_error_set(err, HASEL_EEXTERNAL, "%s: crashed with signal %d (%s); no result was written", what,
                               WTERMSIG(ws), strsignal(WTERMSIG(ws)));
    return HASEL_OK;
}

static void child_run(const hasel_sandbox_rules *rules, const char *work_dir, int abi, hasel_sandbox_job job,
                      void *user)
{
    hasel_error e;
    hasel_error_clear(&e);
    hasel_blob b, payload;
    hasel_blob_init(&b);
    hasel_blob_init(&payload);
    if (setenv("TMPDIR", work_dir, 1) != 0) hasel_error_set(&e, HASEL_EIO, "sandbox: cannot set TMPDIR");
    int s = e.status != HASEL_OK ? e.status : child_confine(rules, work_dir, abi, NULL, &e);
    if (s == HASEL_OK) s = job(user, work_dir, &payload, &e);
    if (s == HASEL_OK && payload.failed) s = hasel_error_set(&e, HASEL_ENOMEM, "out of memory for the result");
    if (s != HASEL_OK && e.message[0] == '\0') hasel_error_set(&e, s, "%s", hasel_status_text(s));
    hasel_blob_put_u64(&b, RESULT_MAGIC);
    hasel_blob_put_u64(&b, (uint64_t)s);
    hasel_blob_put_str(&b, s == HASEL_OK ? "" : e.message);
    hasel_blob_put_u64(&b, s == HASEL_OK ? payload.size : 0);
    if (s == HASEL_OK) hasel_blob_put(&b, payload.data, payload.size);
    if (!b.failed) write_all(RESULT_FD, b.data, b.size);
    const int code = b.failed ? 3 : 0;
    hasel_blob_release(&payload);
    hasel_blob_release(&b);
    _exit(code);
}

static int landlock_check(const hasel_sandbox_rules *rules, const hasel_sandbox_limits *lim, int abi,
                          hasel_error *err)
{
    if (abi == 0 && rules->require_landlock)
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: this kernel has no Landlock (Linux >= 5.13) to confine it, so untrusted input is "
                               "refused: run with --trust-netlist only if you trust it",
                               lim->what != NULL ? lim->what : "input");
    return HASEL_OK;
}

int hasel_sandbox_run(const hasel_sandbox_rules *rules, const hasel_sandbox_limits *lim, hasel_sandbox_job job,
                      void *user, hasel_blob *result, hasel_sandbox_keep keep, void *keep_user,
                      hasel_sandbox_report *report, hasel_error *err)
{
    hasel_sandbox_report rep = {0};
    hasel_blob_init(result);
    const int abi = hasel_sandbox_landlock_abi();
    rep.landlock_abi = abi;
    int s = landlock_check(rules, lim, abi, err);
    char dir[4096];
    int have_dir = 0;
    if (s == HASEL_OK) s = make_work_dir(dir, sizeof dir, err);
    have_dir = s == HASEL_OK;
    int fds[2] = {-1, -1};
    if (s == HASEL_OK && pipe2(fds, O_CLOEXEC) != 0)
        s = hasel_error_set(err, HASEL_EIO, "sandbox: pipe: %s", strerror(errno));
    fflush(NULL); /* buffered output must not be written twice */
    pid_t pid = s == HASEL_OK ? fork() : -1;
    if (s == HASEL_OK && pid < 0) s = hasel_error_set(err, HASEL_EIO, "sandbox: fork: %s", strerror(errno));
    if (s == HASEL_OK && pid == 0) {
        int devnull = open("/dev/null", O_RDONLY);
        if (devnull >= 0) dup2(devnull, 0);
        if (dup2(fds[1], RESULT_FD) != RESULT_FD) _exit(3);
        close_range(RESULT_FD + 1, ~0U, 0);
        child_run(rules, dir, abi, job, user);
    }
    if (fds[1] >= 0) close(fds[1]);
    if (s == HASEL_OK) s = hasel_cleanup_add_child(pid, err);
    if (pid > 0) {
        hasel_blob raw;
        hasel_blob_init(&raw);
        channels ch = {NULL, 0, -1, fds[0], &raw, SIZE_MAX};
        const int end = supervise(pid, &ch, lim, &rep);
        const int ws = reap(pid);
        int e = ending_error(end, ws, lim, &rep, err);
        if (s == HASEL_OK) s = e;
        hasel_blob_reader rd;
        hasel_blob_reader_init(&rd, raw.data, raw.size);
        const uint64_t magic = hasel_blob_get_u64(&rd), status = hasel_blob_get_u64(&rd);
        char msg[HASEL_ERROR_MESSAGE_MAX];
        hasel_blob_get_str(&rd, msg, sizeof msg);
        const uint64_t size = hasel_blob_get_u64(&rd);
        if (s == HASEL_OK && (rd.failed || magic != RESULT_MAGIC || size != rd.left))
            s = hasel_error_set(err, HASEL_EEXTERNAL, "%s: ended (exit status %d) without a complete result",
                                lim->what != NULL ? lim->what : "child process",
                                WIFEXITED(ws) ? WEXITSTATUS(ws) : -1);
        if (s == HASEL_OK && status != HASEL_OK)
            s = hasel_error_set(err, (int)status, "%s", msg);
        if (s == HASEL_OK) hasel_blob_put(result, rd.p, rd.left);
        if (s == HASEL_OK && result->failed) s = hasel_error_set(err, HASEL_ENOMEM, "out of memory for the result");
        hasel_blob_release(&raw);
        if (s == HASEL_OK && keep != NULL) s = keep(keep_user, dir, err);
    }
    if (fds[0] >= 0) close(fds[0]);
    if (have_dir) {
        remove_tree(dir);
        hasel_cleanup_remove_dir(dir);
    }
    if (s != HASEL_OK) hasel_blob_release(result);
    if (report != NULL) *report = rep;
    return s;
}

int hasel_sandbox_exec(const hasel_sandbox_rules *rules, const hasel_sandbox_limits *lim, char *const argv[],
                       char *const envp[], const void *input, size_t input_size, hasel_blob *log, int *exit_status,
                       hasel_error *err)
{
    hasel_sandbox_report rep = {0};
    hasel_blob_init(log);
    *exit_status = -1;
    const int abi = hasel_sandbox_landlock_abi();
    int s = landlock_check(rules, lim, abi, err);
    char dir[4096];
    int have_dir = 0;
    if (s == HASEL_OK) s = make_work_dir(dir, sizeof dir, err);
    have_dir = s == HASEL_OK;
    int in[2] = {-1, -1}, out[2] = {-1, -1};
    /* A socket pair for the input: send() with MSG_NOSIGNAL, so a program that stops reading
     * early cannot raise SIGPIPE in this process. */
    if (s == HASEL_OK && (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, in) != 0 || pipe2(out, O_CLOEXEC) != 0))
        s = hasel_error_set(err, HASEL_EIO, "sandbox: pipe: %s", strerror(errno));
    fflush(NULL);
    pid_t pid = s == HASEL_OK ? fork() : -1;
    if (s == HASEL_OK && pid < 0) s = hasel_error_set(err, HASEL_EIO, "sandbox: fork: %s", strerror(errno));
    if (s == HASEL_OK && pid == 0) {
        int devnull = open("/dev/null", O_WRONLY);
        if (dup2(in[1], 0) != 0 || dup2(out[1], 2) != 2 || devnull < 0 || dup2(devnull, 1) != 1) _exit(126);
        close_range(3, ~0U, 0);
        hasel_error e;
        hasel_error_clear(&e);
        if (child_confine(rules, dir, abi, argv[0], &e) != HASEL_OK) {
            write_all(2, e.message, strlen(e.message));
            _exit(126);
        }
        execve(argv[0], argv, envp);
        _exit(127);
    }
    if (in[1] >= 0) close(in[1]);
    if (out[1] >= 0) close(out[1]);
    if (s == HASEL_OK) s = hasel_cleanup_add_child(pid, err);
    if (pid > 0) {
        channels ch = {input, input_size, in[0], out[0], log, LOG_MAX};
        in[0] = -1;
        const int end = supervise(pid, &ch, lim, &rep);
        const int ws = reap(pid);
        if (end == END_NORMAL && WIFSIGNALED(ws)) *exit_status = 128 + WTERMSIG(ws);
        else if (end == END_NORMAL && WIFEXITED(ws)) *exit_status = WEXITSTATUS(ws);
        if (end != END_NORMAL) s = ending_error(end, ws, lim, &rep, err);
    }
    if (in[0] >= 0) close(in[0]);
    if (out[0] >= 0) close(out[0]);
    if (have_dir) {
        remove_tree(dir);
        hasel_cleanup_remove_dir(dir);
    }
    hasel_blob_put(log, "", 1); /* terminated, for the caller's message */
    return s;
}
