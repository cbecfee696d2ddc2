/* The default netlist policy: the shipped netlists pass; a control block, an *ng_script title, an
 * include or a code model's file outside the allowed folders (however it is spelt: prefix forms,
 * symbolic links, ~) are refused with file:line of the card, also when they hide in an included
 * file; library section headers and includes inside the folders pass. Text only, no ngspice. */
#define _XOPEN_SOURCE 700 /* symlink, mkdtemp, mkfifo */
#include "testutil.h"

#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "circuit/netlist_policy.h"

#define FIBRE "Xf1 bus 0 hasel_fibre\n"

typedef struct {
    char dir[256];   /* the allowed folder */
    char other[256]; /* a folder outside it */
} fixture;

static void write_file(const char *dir, const char *name, const char *text)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fputs(text, fp);
    fclose(fp);
}

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    snprintf(f->dir, sizeof f->dir, "policy-XXXXXX");
    snprintf(f->other, sizeof f->other, "outside-XXXXXX");
    if (f == NULL || mkdtemp(f->dir) == NULL || mkdtemp(f->other) == NULL) return -1;
    write_file(f->other, "secret.lib", "* not for netlists\nR1 a 0 1k\n");
    write_file(f->dir, "models.lib", "* models\n.model d1 d is=1e-14\n");
    write_file(f->dir, "sections.lib", ".lib tt\n.model d2 d is=1e-14\n.endl tt\n");
    write_file(f->dir, "sneaky.lib", "* looks like models\n.control\nshell touch /tmp/haselsim-pwned\n.endc\n");
    write_file(f->dir, "loop.lib", ".include loop.lib\n");
    char target[512], link[512];
    snprintf(target, sizeof target, "../%s/secret.lib", f->other);
    snprintf(link, sizeof link, "%s/link.lib", f->dir);
    if (symlink(target, link) != 0) return -1;
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    const char *names[] = {"models.lib", "sections.lib", "sneaky.lib", "loop.lib", "link.lib", "t.cir"};
    char path[512];
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        snprintf(path, sizeof path, "%s/%s", f->dir, names[i]);
        remove(path);
    }
    snprintf(path, sizeof path, "%s/secret.lib", f->other);
    remove(path);
    rmdir(f->dir);
    rmdir(f->other);
    free(f);
    return 0;
}

/* Writes body as dir/t.cir and checks it; returns the status, the message in err. */
static int check(const fixture *f, const char *body, hasel_error *err)
{
    write_file(f->dir, "t.cir", body);
    char path[512];
    snprintf(path, sizeof path, "%s/t.cir", f->dir);
    const char *const roots[] = {f->dir, NULL};
    return hasel_netlist_policy_check_file(path, roots, err);
}

static void expect_ok(const fixture *f, const char *body)
{
    hasel_error err = {0};
    int st = check(f, body, &err);
    if (st != HASEL_OK) print_error("refused: %s\n%s", err.message, body);
    assert_int_equal(st, HASEL_OK);
}

/* Refused with HASEL_EINVAL and every fragment (NULL-terminated) in the message. */
static void expect_refused(const fixture *f, const char *body, ...)
{
    hasel_error err = {0};
    int st = check(f, body, &err);
    if (st != HASEL_EINVAL) print_error("status %d, message '%s' for\n%s", st, err.message, body);
    assert_int_equal(st, HASEL_EINVAL);
    assert_non_null(strstr(err.message, "--trust-netlist"));
    va_list ap;
    va_start(ap, body);
    for (const char *frag = va_arg(ap, const char *); frag != NULL; frag = va_arg(ap, const char *))
        if (strstr(err.message, frag) == NULL) {
            print_error("message '%s' lacks '%s'\n", err.message, frag);
            fail();
        }
    va_end(ap);
}

/* Every netlist shipped in netlists/ (read from the folder, so a new one is covered). */
static void test_shipped_netlists_pass(void **state)
{
    (void)state;
    const char *const roots[] = {HASEL_SOURCE_DIR "/netlists", NULL};
    DIR *d = opendir(HASEL_SOURCE_DIR "/netlists");
    assert_non_null(d);
    size_t n = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL;) {
        const size_t len = strlen(e->d_name);
        if (len < 5 || strcmp(e->d_name + len - 4, ".cir") != 0) continue;
        char path[512];
        snprintf(path, sizeof path, "%s/netlists/%s", HASEL_SOURCE_DIR, e->d_name);
        hasel_error err = {0};
        int st = hasel_netlist_policy_check_file(path, roots, &err);
        if (st != HASEL_OK) print_error("%s\n", err.message);
        assert_int_equal(st, HASEL_OK);
        ++n;
    }
    closedir(d);
    assert_true(n >= 6);
}

static void test_control_blocks(void **state)
{
    const fixture *f = *state;
    expect_refused(f, "* t\n" FIBRE ".tran 1u 1m\n.control\nrun\nshell rm -rf ~\n.endc\n.end\n", "t.cir:4:",
                   ".control block", "line 6 runs a program with shell", NULL);
    expect_refused(f, "* t\n" FIBRE "  .CONTROLS\nset x\n.endc\n.end\n", "t.cir:3:", ".control block", NULL);
    expect_refused(f, "*ng_script\n" FIBRE ".end\n", "t.cir:1:", "*ng_script", NULL);
    expect_refused(f, "*NG_SCRIPT_x\n" FIBRE ".end\n", "t.cir:1:", NULL);
    /* A control block one include away. */
    expect_refused(f, "* t\n.include models.lib\n.include sneaky.lib\n" FIBRE ".end\n", "sneaky.lib:2",
                   "included from", "t.cir:3", "line 3 runs a program", NULL);
    /* A comment or a `.control` word inside an element line is not a control block. */
    expect_ok(f, "* t with .control in the title\n* .control in a comment\n" FIBRE "R1 bus 0 1meg\n.end\n");
}

static void test_includes(void **state)
{
    const fixture *f = *state;
    expect_ok(f, "* t\n.include models.lib\n.lib sections.lib tt\n" FIBRE ".end\n");
    expect_ok(f, "* t\n.include hasel_fibre_standin.lib\n" FIBRE ".end\n"); /* replaced by haselsim's own */
    char body[1024];
    snprintf(body, sizeof body, "* t\n.include ../%s/secret.lib\n" FIBRE ".end\n", f->other);
    expect_refused(f, body, "t.cir:2:", "outside the allowed folders", NULL);
    expect_refused(f, "* t\n" FIBRE ".include /etc/hostname\n.end\n", "t.cir:3:", "/etc/hostname", NULL);
    /* Prefix spellings ngspice also takes as includes, which the front end leaves as they are. */
    expect_refused(f, "* t\n" FIBRE ".incl /etc/hostname\n.end\n", "t.cir:3:", ".incl", NULL);
    expect_refused(f, "* t\n" FIBRE ".LIBRARY '/etc/hostname' tt\n.end\n", "t.cir:3:", NULL);
    expect_refused(f, "* t\n" FIBRE ".include link.lib\n.end\n", "t.cir:3:", "outside", NULL);
    /* The front end makes `.inc ~/x` a path in the netlist's folder; `.incl ~/x` it leaves alone. */
    expect_refused(f, "* t\n" FIBRE ".inc ~/.ssh/id_rsa\n.end\n", "t.cir:3:", NULL);
    expect_refused(f, "* t\n" FIBRE ".incl ~/.ssh/id_rsa\n.end\n", "t.cir:3:", "with ~", NULL);
    expect_refused(f, "* t\n" FIBRE ".include nosuch.lib\n.end\n", "t.cir:3:", "no such file", NULL);
    expect_refused(f, "* t\n" FIBRE ".include loop.lib\n.end\n", "nested deeper", NULL);
    /* A FIFO would block the check (and ngspice) for ever: only regular files are read. */
    char fifo[512];
    snprintf(fifo, sizeof fifo, "%s/pipe.lib", f->dir);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    expect_refused(f, "* t\n" FIBRE ".include pipe.lib\n.end\n", "t.cir:3:", "not a regular file", NULL);
    hasel_error err = {0};
    const char *const roots[] = {f->dir, NULL};
    assert_int_equal(hasel_netlist_policy_check_file(fifo, roots, &err), HASEL_EINVAL);
    assert_non_null(strstr(err.message, "not a regular file"));
    remove(fifo);
    /* A `.lib` section header is not a file; a code model's data file is. */
    expect_ok(f, "* t\n" FIBRE ".lib tt\n.endl\n.end\n");
    expect_refused(f, "* t\n" FIBRE "A1 %v([in]) filesrc\n.model filesrc filesource (file = \"/etc/hostname\")\n.end\n",
                   "t.cir:4:", "file=", NULL);
    expect_ok(f, "* t\n" FIBRE "A1 %v([in]) filesrc\n.model filesrc filesource (file=models.lib amplscale=[1])\n.end\n");
}

static void test_front_end_errors_come_first(void **state)
{
    const fixture *f = *state;
    hasel_error err = {0};
    assert_int_equal(check(f, "* t\n.control\n.endc\n.end\n", &err), HASEL_EINVAL);
    assert_non_null(strstr(err.message, "no fibre")); /* the front end's message, not the policy's */
    hasel_error err2 = {0};
    const char *const roots[] = {f->dir, NULL};
    assert_int_equal(hasel_netlist_policy_check_file("nowhere.cir", roots, &err2), HASEL_ENOENT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shipped_netlists_pass),
        cmocka_unit_test_setup_teardown(test_control_blocks, setup, teardown),
        cmocka_unit_test_setup_teardown(test_includes, setup, teardown),
        cmocka_unit_test_setup_teardown(test_front_end_errors_come_first, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
