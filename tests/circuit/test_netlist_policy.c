/* The default netlist policy: the shipped netlists pass; a control block, an *ng_script title, a
 * `*#` command line, an include or a code model's file outside the allowed folders (however it is
 * spelt: prefix forms, symbolic links, ~, NUL bytes, ngspice's search order) are refused with
 * file:line of the card, also when they hide in an included file; library section headers and
 * includes inside the folders pass. Text only, no ngspice: tests/circuit/policy_vs_ngspice.c
 * checks the same constructs against what ngspice itself opens. */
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

static void remove_in(const char *dir, const char *name)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    remove(path);
}

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    if (f == NULL) return -1;
    /* Lower-case names: ngspice lower-cases a model card, file names included. */
    static int serial;
    ++serial;
    snprintf(f->dir, sizeof f->dir, "policy-%ld-%d", (long)getpid(), serial);
    snprintf(f->other, sizeof f->other, "outside-%ld-%d", (long)getpid(), serial);
    if (mkdir(f->dir, 0700) != 0 || mkdir(f->other, 0700) != 0) return -1;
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
    const char *names[] = {"models.lib", "sections.lib", "sneaky.lib", "loop.lib", "link.lib", "t.cir", "extra.cir"};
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
    /* The front end makes `.inc ~/x` (any spelling) a path in the netlist's folder; in an included
     * file ngspice would expand the ~. */
    expect_refused(f, "* t\n" FIBRE ".inc ~/.ssh/id_rsa\n.end\n", "t.cir:3:", NULL);
    expect_refused(f, "* t\n" FIBRE ".incl ~/.ssh/id_rsa\n.end\n", "t.cir:3:", NULL);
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
}

/* Issue 11's bypasses, each as the campaign found it. */

/* ngspice 39 runs a `*#` line outside .control as a command (inp.c); it is not a comment. */
static void test_star_hash_lines(void **state)
{
    const fixture *f = *state;
    expect_refused(f, "* t\n" FIBRE "*# shell touch /tmp/haselsim-pwned\n.end\n", "t.cir:3:", "*# line", NULL);
    expect_refused(f, "* t\n" FIBRE "   *#echo hi\n.end\n", "t.cir:3:", "*# line", NULL);
    write_file(f->dir, "hash.lib", "* a library\n*# shell touch /tmp/haselsim-pwned\n");
    expect_refused(f, "* t\n.include hash.lib\n" FIBRE ".end\n", "hash.lib:2", "included from", "*# line", NULL);
    remove_in(f->dir, "hash.lib");
    /* `* #` (with a blank) is a comment, as in ngspice. */
    expect_ok(f, "* t\n* # not a command\n" FIBRE ".end\n");
    /* `.title *ng_script` turns the whole deck into a command script, wherever it stands. */
    expect_refused(f, "* t\n" FIBRE ".title *ng_script\nshell touch /tmp/haselsim-pwned\n.end\n", "t.cir:3:",
                   "*ng_script", NULL);
    /* ngspice reads the title line for includes too. */
    expect_refused(f, ".include /etc/hostname\n" FIBRE ".end\n", "t.cir:1:", "title", NULL);
}

/* ngspice resolves a nested include against the folder of the including file as it named it (a
 * linked file's folder, not its target's). Here a.inc is a link to sub/a.inc, which includes b.inc:
 * ngspice reads ./b.inc (a link out of the folders), not sub/b.inc. */
static void test_include_through_link(void **state)
{
    const fixture *f = *state;
    char sub[300], path[600], target[600];
    snprintf(sub, sizeof sub, "%s/sub", f->dir);
    assert_int_equal(mkdir(sub, 0700), 0);
    write_file(sub, "a.inc", "* a\n.include b.inc\n");
    write_file(sub, "b.inc", "* harmless\n");
    snprintf(path, sizeof path, "%s/a.inc", f->dir);
    assert_int_equal(symlink("sub/a.inc", path), 0);
    snprintf(path, sizeof path, "%s/b.inc", f->dir);
    snprintf(target, sizeof target, "../%s/secret.lib", f->other);
    assert_int_equal(symlink(target, path), 0);
    expect_refused(f, "* t\n.include a.inc\n" FIBRE ".end\n", "a.inc:2", "b.inc", "outside", NULL);
    /* Through a linked folder: the folder as written is used, and what it holds is checked. */
    remove_in(f->dir, "b.inc");
    write_file(f->dir, "b.inc", "* harmless too\n");
    expect_ok(f, "* t\n.include a.inc\n" FIBRE ".end\n");
    remove_in(f->dir, "b.inc");
    remove_in(f->dir, "a.inc");
    remove_in(sub, "a.inc");
    remove_in(sub, "b.inc");
    rmdir(sub);
}

/* A NUL byte ends a C string, not ngspice's reading: the control block after it would run. */
static void test_nul_in_include(void **state)
{
    const fixture *f = *state;
    char path[512];
    snprintf(path, sizeof path, "%s/nul.lib", f->dir);
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    static const char text[] = "* models\nR1 a 0 1k\0\n.control\nshell touch /tmp/haselsim-pwned\n.endc\n";
    fwrite(text, 1, sizeof text - 1, fp);
    fclose(fp);
    expect_refused(f, "* t\n.include nul.lib\n" FIBRE ".end\n", "nul.lib:2", "NUL byte", "t.cir:2", NULL);
    remove(path);
    /* A carriage return inside a word is dropped by ngspice, so `.con\rtrol` is a control block. */
    write_file(f->dir, "cr.lib", "* models\n.con\rtrol\nshell touch /tmp/haselsim-pwned\n.endc\n");
    expect_refused(f, "* t\n.include cr.lib\n" FIBRE ".end\n", "cr.lib:2", ".control block", NULL);
    remove_in(f->dir, "cr.lib");
}

/* Every spelling ngspice takes for an include is rewritten to an absolute path by the front end
 * (ngspice would resolve a relative one from its private folder) and checked. */
static void test_spellings(void **state)
{
    const fixture *f = *state;
    const char *ok[] = {".incl models.lib", ".INCLUDE 'models.lib'", ".Inc \"models.lib\"", ".includes models.lib",
                        ".inc models.lib ; a comment", ".lib sections.lib tt", ".LIB 'sections.lib' tt",
                        ".library sections.lib \"tt\""};
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; ++i) {
        char body[256];
        snprintf(body, sizeof body, "* t\n%s\n" FIBRE ".end\n", ok[i]);
        expect_ok(f, body);
        char path[512];
        snprintf(path, sizeof path, "%s/t.cir", f->dir);
        hasel_netlist *nl = NULL;
        hasel_error err = {0};
        assert_int_equal(hasel_netlist_read(path, &nl, &err), HASEL_OK);
        /* line 1 of the prepared netlist is the include, now with the netlist's absolute folder */
        if (strstr(nl->lines[1], "/policy-") == NULL || nl->lines[1][strcspn(nl->lines[1], "\"")] != '"') {
            print_error("'%s' became '%s'\n", ok[i], nl->lines[1]);
            fail();
        }
        hasel_netlist_free(nl);
    }
    const char *bad[] = {".incl ../../../../../../etc/passwd", ".INCL /etc/passwd", ".incfoo /etc/passwd",
                         ".lib /etc/passwd tt", ".inc 'link.lib'"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        char body[256];
        snprintf(body, sizeof body, "* t\n%s\n" FIBRE ".end\n", bad[i]);
        expect_refused(f, body, "t.cir:2:", NULL);
    }
    /* The refusal does not echo the file's content. */
    hasel_error err = {0};
    assert_int_equal(check(f, "* t\n.incl /etc/passwd\n" FIBRE ".end\n", &err), HASEL_EINVAL);
    assert_null(strstr(err.message, "root:"));
}

/* In an included file, a relative name is looked for in ngspice's working folder first, then in
 * its scripts folder (sourcepath), then beside the file. */
static void test_search_order(void **state)
{
    const fixture *f = *state;
    /* `..` leaves ngspice's private working folder: which file that is, haselsim cannot know. */
    write_file(f->dir, "up.lib", "* up\n.include ../x.lib\n");
    expect_refused(f, "* t\n.include up.lib\n" FIBRE ".end\n", "up.lib:2", "working folder", NULL);
    /* A name found in ngspice's scripts folder wins over the file beside the including one. */
    write_file(f->dir, "spinit", "* a harmless file named like ngspice's start-up script\n");
    write_file(f->dir, "sp.lib", "* sp\n.include spinit\n");
    expect_refused(f, "* t\n.include sp.lib\n" FIBRE ".end\n", "sp.lib:2", "outside", NULL);
    /* The start-up file in the working folder is what `.include .spiceinit` finds. */
    write_file(f->dir, "si.lib", "* si\n.include .spiceinit\n");
    expect_refused(f, "* t\n.include si.lib\n" FIBRE ".end\n", "si.lib:2", "working folder", NULL);
    remove_in(f->dir, "up.lib");
    remove_in(f->dir, "spinit");
    remove_in(f->dir, "sp.lib");
    remove_in(f->dir, "si.lib");
}

/* The code models Debian ships that read a file (ifspec.ifs of filesource, d_source, d_state,
 * table2D, table3D), by parameter or by default, and CIDER's devices. */
static void test_code_model_files(void **state)
{
    const fixture *f = *state;
    char cwd[256], data[600], body[1400];
    assert_non_null(getcwd(cwd, sizeof cwd));
    snprintf(data, sizeof data, "%s/%s/models.lib", cwd, f->dir);
    for (const char *q = data; *q; ++q)
        if (*q >= 'A' && *q <= 'Z') skip(); /* ngspice lower-cases the card: this path could not be named */
    const char *cards[][2] = {{"filesource", "file"}, {"d_source", "input_file"}, {"d_state", "state_file"},
                              {"table2d", "file"}, {"table3d", "file"}};
    for (size_t i = 0; i < 5; ++i) {
        snprintf(body, sizeof body, "* t\n" FIBRE ".model m %s (%s=\"/etc/hostname\")\n.end\n", cards[i][0], cards[i][1]);
        expect_refused(f, body, "t.cir:3:", cards[i][1], "outside", NULL);
        snprintf(body, sizeof body, "* t\n" FIBRE ".model m %s\n+ (%s = %s)\n.end\n", cards[i][0], cards[i][1], data);
        expect_ok(f, body);
        snprintf(body, sizeof body, "* t\n" FIBRE ".model m %s (%s=models.lib)\n.end\n", cards[i][0], cards[i][1]);
        expect_refused(f, body, "t.cir:3:", "absolute path", NULL);
        snprintf(body, sizeof body, "* t\n" FIBRE ".model m %s ()\n.end\n", cards[i][0]);
        expect_refused(f, body, "t.cir:3:", "without", NULL);
    }
    expect_refused(f, "* t\n" FIBRE ".model m d_source (input_file=/dev/zero)\n.end\n", "t.cir:3:", "not a regular",
                   NULL);
    expect_refused(f, "* t\n" FIBRE ".model m D_SOURCE (INPUT_FILE={name})\n.end\n", "t.cir:3:", "expression", NULL);
    expect_refused(f, "* t\n" FIBRE ".model m numd level=1\n.end\n", "t.cir:3:", "CIDER", NULL);
    /* In an included file too. */
    write_file(f->dir, "cm.lib", "* cm\n.model m d_source (input_file=\"/etc/passwd\")\n");
    expect_refused(f, "* t\n.include cm.lib\n" FIBRE ".end\n", "cm.lib:2", "outside", NULL);
    remove_in(f->dir, "cm.lib");
}

/* A fan-out of includes (each file includes the next ten times) ends the check, not the machine. */
static void test_include_fan_out(void **state)
{
    const fixture *f = *state;
    char name[32], text[512];
    for (int k = 0; k < 6; ++k) {
        size_t n = 0;
        for (int r = 0; r < 10; ++r) n += (size_t)snprintf(text + n, sizeof text - n, ".include fan%d.inc\n", k + 1);
        snprintf(name, sizeof name, "fan%d.inc", k);
        write_file(f->dir, name, text);
    }
    write_file(f->dir, "fan6.inc", "* leaf\n");
    expect_refused(f, "* t\n.include fan0.inc\n" FIBRE ".end\n", "more than 2000 included files", NULL);
    for (int k = 0; k < 7; ++k) {
        snprintf(name, sizeof name, "fan%d.inc", k);
        remove_in(f->dir, name);
    }
}

/* Extra folders (a scene's include_path, --include-dir) are allowed like the netlist's own. */
static void test_extra_roots(void **state)
{
    const fixture *f = *state;
    write_file(f->other, "vendor.lib", "* vendor\n.model dv d is=1e-14\n");
    char body[600], path[512];
    snprintf(body, sizeof body, "* t\n.include ../%s/vendor.lib\n" FIBRE ".end\n", f->other);
    write_file(f->dir, "t.cir", body);
    snprintf(path, sizeof path, "%s/t.cir", f->dir);
    hasel_error err = {0};
    const char *const only[] = {f->dir, NULL}, *const both[] = {f->dir, f->other, NULL};
    assert_int_equal(hasel_netlist_policy_check_file(path, only, &err), HASEL_EINVAL);
    assert_int_equal(hasel_netlist_policy_check_file(path, both, &err), HASEL_OK);
    remove_in(f->other, "vendor.lib");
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
        cmocka_unit_test_setup_teardown(test_star_hash_lines, setup, teardown),
        cmocka_unit_test_setup_teardown(test_include_through_link, setup, teardown),
        cmocka_unit_test_setup_teardown(test_nul_in_include, setup, teardown),
        cmocka_unit_test_setup_teardown(test_spellings, setup, teardown),
        cmocka_unit_test_setup_teardown(test_search_order, setup, teardown),
        cmocka_unit_test_setup_teardown(test_code_model_files, setup, teardown),
        cmocka_unit_test_setup_teardown(test_include_fan_out, setup, teardown),
        cmocka_unit_test_setup_teardown(test_extra_roots, setup, teardown),
        cmocka_unit_test_setup_teardown(test_front_end_errors_come_first, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
