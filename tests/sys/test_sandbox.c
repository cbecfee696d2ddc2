/* The confined child (sys/sandbox.h) against the kernel's own answers: what the child may not do
 * fails with the errno the kernel gives for a refused call (EPERM from seccomp, EACCES from
 * Landlock), what it may do succeeds; a crash, an exit without a result, a hang and a memory
 * blow-up each end as one error of the documented class within its limit; the private folder is
 * gone afterwards whatever happened. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "testutil.h"

#include "sys/sandbox.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* What the probing child tried, as errno values (0: it worked). */
typedef struct {
    int exec_true, fork_, socket_, read_passwd, write_tmp, write_work, read_allowed, thread_ok;
    char work_dir[512];
} probe_result;

static void *thread_fn(void *p) { return p; }

#include <pthread.h>

static int probe_job(void *user, const char *work_dir, hasel_blob *out, hasel_error *err)
{
    (void)err;
    const char *allowed = user;
    probe_result pr;
    memset(&pr, 0, sizeof pr);
    snprintf(pr.work_dir, sizeof pr.work_dir, "%s", work_dir);
    char *const argv[] = {"/bin/true", NULL};
    char *const envp[] = {NULL};
    pr.exec_true = execve("/bin/true", argv, envp) == 0 ? 0 : errno;
    pid_t pid = fork();
    if (pid == 0) _exit(0);
    pr.fork_ = pid >= 0 ? 0 : errno;
    if (pid > 0) waitpid(pid, NULL, 0);
    int sfd = socket(AF_INET, SOCK_STREAM, 0);
    pr.socket_ = sfd >= 0 ? 0 : errno;
    int fd = open("/etc/passwd", O_RDONLY);
    pr.read_passwd = fd >= 0 ? 0 : errno;
    if (fd >= 0) close(fd);
    char path[600];
    snprintf(path, sizeof path, "/tmp/haselsim-sandbox-probe-%d", (int)getpid());
    fd = open(path, O_WRONLY | O_CREAT | O_EXCL, 0600);
    pr.write_tmp = fd >= 0 ? 0 : errno;
    if (fd >= 0) {
        close(fd);
        unlink(path);
    }
    snprintf(path, sizeof path, "%s/inside", work_dir);
    fd = open(path, O_WRONLY | O_CREAT | O_EXCL, 0600);
    pr.write_work = fd >= 0 ? 0 : errno;
    if (fd >= 0) close(fd);
    fd = open(allowed, O_RDONLY);
    pr.read_allowed = fd >= 0 ? 0 : errno;
    if (fd >= 0) close(fd);
    pthread_t th;
    pr.thread_ok = pthread_create(&th, NULL, thread_fn, NULL);
    if (pr.thread_ok == 0) pthread_join(th, NULL);
    hasel_blob_put(out, &pr, sizeof pr);
    return HASEL_OK;
}

static void test_confined_child_cannot_escape(void **state)
{
    (void)state;
    if (hasel_sandbox_landlock_abi() == 0) skip();
    const char *dirs[] = {HASEL_SOURCE_DIR "/netlists", NULL};
    const hasel_sandbox_rules rules = {.read_dirs = dirs, .require_landlock = 1};
    const hasel_sandbox_limits lim = {30.0, 0.0, "probe"};
    hasel_blob b;
    hasel_error err;
    hasel_error_clear(&err);
    hasel_sandbox_report rep;
    int s = hasel_sandbox_run(&rules, &lim, probe_job, HASEL_SOURCE_DIR "/netlists/ideal-ramp.cir", &b, NULL, NULL,
                              &rep, &err);
    assert_int_equal(s, HASEL_OK);
    assert_int_equal(b.size, sizeof(probe_result));
    probe_result pr;
    memcpy(&pr, b.data, sizeof pr);
    hasel_blob_release(&b);
    assert_int_equal(pr.exec_true, EPERM);   /* seccomp */
    assert_int_equal(pr.fork_, EPERM);       /* seccomp */
    assert_int_equal(pr.socket_, EPERM);     /* seccomp */
    assert_int_equal(pr.read_passwd, EACCES); /* Landlock: outside the allowed folders */
    assert_int_equal(pr.write_tmp, EACCES);  /* Landlock: outside the private folder */
    assert_int_equal(pr.write_work, 0);      /* its private folder is its own */
    assert_int_equal(pr.read_allowed, 0);    /* the allowed folder reads */
    assert_int_equal(pr.thread_ok, 0);       /* threads are not processes */
    struct stat st;
    assert_int_not_equal(stat(pr.work_dir, &st), 0); /* removed after the run */
    assert_true(rep.landlock_abi >= 1);
}

static int crash_job(void *user, const char *work_dir, hasel_blob *out, hasel_error *err)
{
    (void)user;
    (void)work_dir;
    (void)out;
    (void)err;
    raise(SIGSEGV);
    return HASEL_OK;
}

static int exit_job(void *user, const char *work_dir, hasel_blob *out, hasel_error *err)
{
    (void)user;
    (void)work_dir;
    (void)out;
    (void)err;
    _exit(5); /* as ngspice's exit() would */
    return HASEL_OK;
}

static int hang_job(void *user, const char *work_dir, hasel_blob *out, hasel_error *err)
{
    (void)user;
    (void)work_dir;
    (void)out;
    (void)err;
    for (;;) pause();
    return HASEL_OK;
}

static int memory_job(void *user, const char *work_dir, hasel_blob *out, hasel_error *err)
{
    (void)user;
    (void)work_dir;
    (void)out;
    (void)err;
    for (;;) { /* grows without bound, touching every page */
        char *p = malloc(16 << 20);
        if (p == NULL) return HASEL_ENOMEM;
        memset(p, 1, 16 << 20);
        usleep(10000);
    }
}

static int failing_job(void *user, const char *work_dir, hasel_blob *out, hasel_error *err)
{
    (void)user;
    (void)work_dir;
    (void)out;
    return hasel_error_set(err, HASEL_EPARSE, "x.cir:3: a message from the child");
}

static int run_job(hasel_sandbox_job job, double wall, double memory, hasel_error *err, double *seconds)
{
    const hasel_sandbox_rules rules = {.read_everything = 1};
    const hasel_sandbox_limits lim = {wall, memory, "netlist x.cir"};
    hasel_blob b;
    hasel_error_clear(err);
    const double t0 = now_s();
    int s = hasel_sandbox_run(&rules, &lim, job, NULL, &b, NULL, NULL, NULL, err);
    *seconds = now_s() - t0;
    hasel_blob_release(&b);
    return s;
}

static void test_child_endings(void **state)
{
    (void)state;
    hasel_error err;
    double sec;
    assert_int_equal(run_job(crash_job, 30.0, 0.0, &err, &sec), HASEL_EEXTERNAL);
    assert_non_null(strstr(err.message, "netlist x.cir: crashed with signal 11"));
    assert_int_equal(run_job(exit_job, 30.0, 0.0, &err, &sec), HASEL_EEXTERNAL);
    assert_non_null(strstr(err.message, "exit status 5"));
    assert_int_equal(run_job(failing_job, 30.0, 0.0, &err, &sec), HASEL_EPARSE);
    assert_string_equal(err.message, "x.cir:3: a message from the child");
    /* A hang ends at its limit (0.5 s; the supervisor looks every 0.1 s). */
    assert_int_equal(run_job(hang_job, 0.5, 0.0, &err, &sec), HASEL_ESOLVER);
    assert_non_null(strstr(err.message, "wall-clock limit of 0.5 s"));
    assert_true(sec >= 0.5 && sec < 3.0);
    /* Memory: a ceiling of 200 MB is met at 16 MB per 10 ms within a few seconds. */
    assert_int_equal(run_job(memory_job, 60.0, 2e8, &err, &sec), HASEL_ESOLVER);
    assert_non_null(strstr(err.message, "memory ceiling of 191 MB"));
    assert_true(sec < 20.0);
}

static void test_no_landlock_refuses_untrusted(void **state)
{
    (void)state;
    setenv("HASEL_SANDBOX_NO_LANDLOCK", "1", 1);
    const hasel_sandbox_rules rules = {.require_landlock = 1};
    const hasel_sandbox_limits lim = {5.0, 0.0, "netlist x.cir"};
    hasel_blob b;
    hasel_error err;
    hasel_error_clear(&err);
    int s = hasel_sandbox_run(&rules, &lim, failing_job, NULL, &b, NULL, NULL, NULL, &err);
    unsetenv("HASEL_SANDBOX_NO_LANDLOCK");
    assert_int_equal(s, HASEL_EINVAL);
    assert_non_null(strstr(err.message, "no Landlock"));
}

static void test_exec_confined_program(void **state)
{
    (void)state;
    if (hasel_sandbox_landlock_abi() == 0) skip();
    char sh[512], loader[] = "/usr/lib64/ld-linux-x86-64.so.2";
    assert_non_null(realpath("/bin/sh", sh));
    char ld[512];
    const char *exec_files[3] = {sh, NULL, NULL};
    if (realpath("/lib64/ld-linux-x86-64.so.2", ld) != NULL) exec_files[1] = ld;
    (void)loader;
    const char *read_dirs[] = {"/usr", NULL};
    const char *read_files[] = {"/etc/ld.so.cache", NULL};
    const hasel_sandbox_rules rules = {.read_dirs = read_dirs, .read_files = read_files, .exec_files = exec_files};
    const hasel_sandbox_limits lim = {10.0, 0.0, "sh"};
    char *const envp[] = {"PATH=/usr/bin:/bin", NULL};
    hasel_blob log;
    hasel_error err;
    hasel_error_clear(&err);
    int code = -1;
    /* The program itself runs and reads its input... */
    char *const argv1[] = {sh, "-c", "read x; test \"$x\" = hello", NULL};
    assert_int_equal(hasel_sandbox_exec(&rules, &lim, argv1, envp, "hello\n", 6, &log, &code, &err), HASEL_OK);
    if (code != 0) fprintf(stderr, "log: %s\n", (const char *)log.data);
    hasel_blob_release(&log);
    assert_int_equal(code, 0);
    /* ...but starts nothing: a second program (by fork+exec or by exec) fails. */
    char *const argv2[] = {sh, "-c", "/bin/true; /bin/true", NULL};
    assert_int_equal(hasel_sandbox_exec(&rules, &lim, argv2, envp, "", 0, &log, &code, &err), HASEL_OK);
    hasel_blob_release(&log);
    assert_int_not_equal(code, 0);
    char *const argv3[] = {sh, "-c", "cat /etc/passwd", NULL};
    assert_int_equal(hasel_sandbox_exec(&rules, &lim, argv3, envp, "", 0, &log, &code, &err), HASEL_OK);
    hasel_blob_release(&log);
    assert_int_not_equal(code, 0);
}

HASEL_TEST_MAIN(
    cmocka_unit_test(test_confined_child_cannot_escape), cmocka_unit_test(test_child_endings),
    cmocka_unit_test(test_no_landlock_refuses_untrusted), cmocka_unit_test(test_exec_confined_program))
