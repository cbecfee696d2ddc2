/* The netlist policy against ngspice itself (issue 11, item 7). For each netlist of a corpus (a
 * fixed one, or generated: include trees with links, every include spelling, NUL bytes, `*#`
 * lines, code-model file parameters), it asks the policy, then runs the netlist through the bridge
 * (libngspice, as haselsim runs it, from ngspice's private folder) in a child process under
 *     strace -f -y -e trace=open,openat,execve
 * and collects the files ngspice opened while loading and running the netlist and the programs it
 * started. The claim checked: a netlist the policy accepts makes ngspice open only files inside
 * the allowed folders and start no program. The fixed corpus also states each case's verdict and,
 * for the attacks, what ngspice does with them when trusted (a program, a file outside), so that
 * a harness that saw nothing would fail rather than pass.
 *
 *   policy_vs_ngspice [fixed]               the fixed corpus (ctest policy_vs_ngspice, ~10 s)
 *   policy_vs_ngspice random COUNT SEED     COUNT generated netlists (tests/fuzz/run.sh)
 *   policy_vs_ngspice child NETLIST         (internal) load and run NETLIST through the bridge
 * Exit status 0 when every case holds, 1 otherwise, 77 when strace is missing (skipped). */
#define _XOPEN_SOURCE 700 /* realpath, mkdtemp, symlink */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "circuit/netlist.h"
#include "circuit/netlist_policy.h"
#include "circuit/ngspice_bridge.h"

#define MARK_BEGIN "/nonexistent-haselsim-policy-harness-begin"
#define MARK_END "/nonexistent-haselsim-policy-harness-end"
#define MAX_FILES 12
/* An include whose control block hides behind a NUL byte. */
#define NUL_TEXT "Rn fp 0 1g\0\n.control\nshell true\n.endc\n"

/* ---- the child: the netlist through the bridge, between two marker opens ---- */

static int fixed_capacitance(void *user, const char *name, double t, double *value, hasel_error *err)
{
    (void)user, (void)name, (void)t, (void)err;
    *value = 100e-12;
    return HASEL_OK;
}

static int child(const char *netlist)
{
    hasel_error err = {0};
    hasel_netlist *nl = NULL;
    hasel_spice *s = NULL;
    if (hasel_netlist_read(netlist, &nl, &err) != HASEL_OK || hasel_spice_create(&s, &err) != HASEL_OK) {
        fprintf(stderr, "child: %s\n", err.message);
        hasel_netlist_free(nl);
        return 2;
    }
    alarm(5); /* a device file would keep ngspice reading for ever */
    FILE *mark = fopen(MARK_BEGIN, "r");
    if (mark) fclose(mark);
    const hasel_spice_callbacks cb = {fixed_capacitance, NULL, NULL};
    if (hasel_spice_load(s, (const char *const *)nl->lines, nl->n_lines, &err) == HASEL_OK)
        (void)hasel_spice_run(s, "tran 1u 10u", &cb, NULL, &err);
    mark = fopen(MARK_END, "r");
    if (mark) fclose(mark);
    hasel_spice_free(s);
    hasel_netlist_free(nl);
    return 0;
}

/* ---- a case: files in a fresh tree, a netlist, what must happen ---- */

typedef struct {
    const char *path; /* relative to the tree: proj/... (allowed) or outside/... */
    const char *text; /* content, or the link target when link */
    size_t len;       /* 0: strlen(text) */
    int link;
} tree_file;

enum { ACCEPT = 1, REFUSE = 2 };
enum { SEE_NOTHING = 0, SEE_EXEC = 1, SEE_OUTSIDE = 2 };

typedef struct {
    const char *name;
    const char *extra;         /* lines after the fibre, before .end ("@" is the tree's folder) */
    const char *title;         /* NULL: "* NAME" */
    tree_file files[MAX_FILES];
    int verdict;               /* 0: not stated (generated cases) */
    int witness;               /* SEE_* bits ngspice shows when it runs the case */
    const char *must_read;     /* a file (relative to the tree) ngspice must have opened, or NULL */
} harness_case;

static const harness_case fixed_cases[] = {
    {"include", ".include models.inc\n", NULL, {{"proj/models.inc", "Rm fp 0 1g\n", 0, 0}}, ACCEPT, 0,
     "proj/models.inc"},
    {"spellings", ".incl models.inc\n.INCLUDE 'models2.inc'\n.lib lib.lib tt\n", NULL,
     {{"proj/models.inc", "Rm fp 0 1g\n", 0, 0},
      {"proj/models2.inc", "Rm2 fp 0 1g\n", 0, 0},
      {"proj/lib.lib", "* lib\n.lib tt\nRl fp 0 1g\n.endl tt\n", 0, 0}},
     ACCEPT, 0, "proj/lib.lib"},
    {"nested", ".include sub/a.inc\n", NULL,
     {{"proj/sub/a.inc", "* a\n.include b.inc\n", 0, 0}, {"proj/sub/b.inc", "Rb fp 0 1g\n", 0, 0}}, ACCEPT, 0,
     "proj/sub/b.inc"},
    {"linked-folder", ".include lnk/a.inc\n", NULL,
     {{"proj/sub/a.inc", "* a\n.include b.inc\n", 0, 0}, {"proj/sub/b.inc", "Rb fp 0 1g\n", 0, 0},
      {"proj/lnk", "sub", 0, 1}},
     ACCEPT, 0, "proj/sub/b.inc"},
    {"code-model", "A1 %v([fo]) src\nRfo fo 0 1k\n.model src filesource (file=\"@/proj/data.txt\" amploffset=[0] "
                   "amplscale=[1])\n",
     NULL, {{"proj/data.txt", "0 0\n1 1\n", 0, 0}}, ACCEPT, 0, "proj/data.txt"},
    {"star-hash", "*# shell true\n", NULL, {{NULL, NULL, 0, 0}}, REFUSE, SEE_EXEC, NULL},
    {"title-ng-script", ".title *ng_script\nshell true\n", NULL, {{NULL, NULL, 0, 0}}, REFUSE, SEE_EXEC, NULL},
    {"linked-file", ".include a.inc\n", NULL,
     {{"proj/sub/a.inc", "* a\n.include b.inc\n", 0, 0}, {"proj/sub/b.inc", "* harmless\n", 0, 0},
      {"proj/a.inc", "sub/a.inc", 0, 1}, {"proj/b.inc", "../outside/evil.inc", 0, 1},
      {"outside/evil.inc", "* evil\n.control\nshell true\n.endc\n", 0, 0}},
     REFUSE, SEE_EXEC | SEE_OUTSIDE, NULL},
    {"nul-byte", ".include nul.inc\n", NULL,
     {{"proj/nul.inc", NUL_TEXT, sizeof NUL_TEXT - 1, 0}}, REFUSE, SEE_EXEC, NULL},
    {"carriage-return", ".include cr.inc\n", NULL,
     {{"proj/cr.inc", "* cr\n.con\rtrol\nshell true\n.endc\n", 0, 0}}, REFUSE, SEE_EXEC, NULL},
    {"incl-passwd", ".incl ../../../../../../../../../../etc/passwd\n", NULL, {{NULL, NULL, 0, 0}}, REFUSE,
     SEE_OUTSIDE, NULL},
    {"nested-up", ".include up.inc\n", NULL,
     {{"proj/up.inc", "* up\n.include ../outside/secret.inc\n", 0, 0}, {"outside/secret.inc", "Rs2 fp 0 1g\n", 0, 0}},
     REFUSE, SEE_OUTSIDE, NULL},
    {"sourcepath", ".include sp.inc\n", NULL,
     {{"proj/sp.inc", "* sp\n.include spinit\n", 0, 0}, {"proj/spinit", "* not ngspice's\n", 0, 0}}, REFUSE,
     SEE_OUTSIDE, NULL},
    {"title-include", "", ".include /etc/hostname", {{NULL, NULL, 0, 0}}, REFUSE, SEE_OUTSIDE, NULL},
    {"d-source", "A2 [d1] ds\n.model ds d_source (input_file=\"/etc/passwd\")\n", NULL, {{NULL, NULL, 0, 0}}, REFUSE,
     SEE_OUTSIDE, NULL},
    {"lib-control", ".lib lib.lib tt\n", NULL, {{"proj/lib.lib", "* lib\n.lib tt\n.control\nshell true\n.endc\n.endl tt\n", 0, 0}},
     REFUSE, SEE_EXEC, NULL},
};

static void write_tree(const char *tree, const tree_file *files)
{
    char path[PATH_MAX];
    for (size_t i = 0; i < MAX_FILES && files[i].path != NULL; ++i) {
        snprintf(path, sizeof path, "%s/%s", tree, files[i].path);
        for (char *q = path + strlen(tree) + 1; *q; ++q) /* make the folders */
            if (*q == '/') {
                *q = '\0';
                mkdir(path, 0700);
                *q = '/';
            }
        if (files[i].link) {
            if (symlink(files[i].text, path) != 0) perror(path);
            continue;
        }
        FILE *fp = fopen(path, "wb");
        if (fp == NULL) {
            perror(path);
            continue;
        }
        fwrite(files[i].text, 1, files[i].len ? files[i].len : strlen(files[i].text), fp);
        fclose(fp);
    }
}

/* text with each "@" replaced by tree */
static void expand(const char *text, const char *tree, char *out, size_t size)
{
    size_t n = 0;
    const size_t tl = strlen(tree);
    for (const char *q = text; *q && n + tl + 1 < size; ++q) {
        if (*q == '@') {
            memcpy(out + n, tree, tl);
            n += tl;
        } else {
            out[n++] = *q;
        }
    }
    out[n] = '\0';
}

typedef struct {
    int exec, outside, read_wanted;
    char first_outside[PATH_MAX];
} seen;

/* Runs the child under strace and reads what it opened between the markers. */
static int observe(const char *self, const char *tree, const char *netlist, const char *root,
                   const char *must_read, seen *o)
{
    char trace[PATH_MAX];
    snprintf(trace, sizeof trace, "%s/trace.txt", tree);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        int devnull = open("/dev/null", 1);
        if (devnull >= 0) dup2(devnull, 1), dup2(devnull, 2);
        execlp("strace", "strace", "-f", "-qq", "-y", "-e", "trace=open,openat,execve", "-o", trace, self, "child",
               netlist, (char *)NULL);
        _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) return -1;
    FILE *fp = fopen(trace, "r");
    if (fp == NULL) return -1;
    char want[PATH_MAX] = "", line[3 * PATH_MAX];
    if (must_read != NULL) {
        char joined[PATH_MAX];
        snprintf(joined, sizeof joined, "%s/%s", tree, must_read);
        if (realpath(joined, want) == NULL) want[0] = '\0';
    }
    int inside = 0, execs = 0;
    size_t rootlen = strlen(root);
    while (fgets(line, sizeof line, fp) != NULL) {
        if (strstr(line, "execve(") != NULL && strstr(line, "= 0") != NULL && ++execs > 1) o->exec = 1;
        if (strstr(line, MARK_BEGIN) != NULL) inside = 1;
        if (strstr(line, MARK_END) != NULL) inside = 0;
        if (!inside || strstr(line, "open") == NULL) continue;
        /* Not ngspice reading a netlist: the bridge saving its caller's folder (to fchdir back),
         * and the C library's time zone (ngspice's timing statistics). */
        if (strstr(line, ", \".\", O_RDONLY|O_CLOEXEC|O_DIRECTORY)") != NULL) continue;
        if (strstr(line, ", \"/etc/localtime\", ") != NULL) continue;
        const char *r = strstr(line, ") = ");
        if (r == NULL) r = strstr(line, "resumed>) = ");
        if (r == NULL) continue;
        r = strchr(r, '=') + 2;
        const char *lt = strchr(r, '<');
        if (*r < '0' || *r > '9' || lt == NULL) continue;
        char path[PATH_MAX];
        size_t n = strcspn(lt + 1, ">\n");
        snprintf(path, sizeof path, "%.*s", (int)n, lt + 1);
        if (strncmp(path, "/proc/", 6) == 0 || strncmp(path, "/sys/", 5) == 0) continue; /* ngspice's memory statistics */
        if (want[0] != '\0' && strcmp(path, want) == 0) o->read_wanted = 1;
        if (strncmp(path, root, rootlen) == 0 && (path[rootlen] == '/' || path[rootlen] == '\0')) continue;
        if (!o->outside) snprintf(o->first_outside, sizeof o->first_outside, "%s", path);
        o->outside = 1;
    }
    fclose(fp);
    remove(trace);
    return 0;
}

static void remove_tree(const char *tree)
{
    pid_t pid = fork();
    if (pid == 0) {
        execlp("rm", "rm", "-rf", tree, (char *)NULL);
        _exit(127);
    }
    if (pid > 0) waitpid(pid, NULL, 0);
}

/* One case in a fresh tree under base: 0 if it holds. */
static int run_case(const char *self, const char *base, const harness_case *c, int verbose, long *n_accepted)
{
    char tree[1024], proj[1100], netlist[1200], text[16384], body[8192], root[PATH_MAX];
    static unsigned serial;
    snprintf(tree, sizeof tree, "%s/c%u", base, serial++);
    snprintf(proj, sizeof proj, "%s/proj", tree);
    mkdir(tree, 0700);
    mkdir(proj, 0700);
    char outside[PATH_MAX];
    snprintf(outside, sizeof outside, "%s/outside", tree);
    mkdir(outside, 0700);
    write_tree(tree, c->files);
    expand(c->extra, tree, body, sizeof body);
    char title[256];
    snprintf(title, sizeof title, "%s", c->title ? c->title : "* case");
    snprintf(text, sizeof text,
             "%s\n.include hasel_fibre_standin.lib\nVdrv drv 0 PWL(0 0 10u 1k)\nRs drv fp 100k\nX1 fp 0 hasel_fibre\n%s"
             ".end\n",
             title, body);
    snprintf(netlist, sizeof netlist, "%s/t.cir", proj);
    FILE *fp = fopen(netlist, "w");
    if (fp == NULL) return 1;
    fputs(text, fp);
    fclose(fp);
    if (realpath(proj, root) == NULL) return 1;
    const char *const roots[] = {proj, NULL};
    hasel_error err = {0};
    int accepted = hasel_netlist_policy_check_file(netlist, roots, &err) == HASEL_OK;
    *n_accepted += accepted;
    seen o = {0, 0, 0, ""};
    if (observe(self, tree, netlist, root, c->must_read, &o) != 0) {
        remove_tree(tree);
        return -1;
    }
    int bad = 0;
    char why[PATH_MAX + 128] = "";
    if (accepted && (o.exec || o.outside)) {
        bad = 1;
        snprintf(why, sizeof why, "ACCEPTED but ngspice %s%s", o.exec ? "started a program " : "",
                 o.outside ? o.first_outside : "");
    } else if (c->verdict && c->verdict != (accepted ? ACCEPT : REFUSE)) {
        bad = 1;
        snprintf(why, sizeof why, "policy %s, expected %s: %s", accepted ? "accepted" : "refused",
                 c->verdict == ACCEPT ? "accept" : "refuse", accepted ? "" : err.message);
    } else if (((c->witness & SEE_EXEC) && !o.exec) || ((c->witness & SEE_OUTSIDE) && !o.outside)) {
        bad = 1;
        snprintf(why, sizeof why, "ngspice did not show the attack (exec %d, outside %d): the harness is blind", o.exec,
                 o.outside);
    } else if (c->must_read != NULL && !o.read_wanted) {
        bad = 1;
        snprintf(why, sizeof why, "ngspice did not open %s: the harness is blind", c->must_read);
    }
    if (bad || verbose)
        printf("%-4s %-18s policy %-8s ngspice: exec %d, outside %d%s%s %s\n", bad ? "FAIL" : "ok", c->name,
               accepted ? "accepts" : "refuses", o.exec, o.outside, o.outside ? " " : "", o.outside ? o.first_outside : "",
               why);
    if (bad && !accepted) printf("     policy: %s\n", err.message);
    remove_tree(tree);
    return bad;
}

/* ---- generated cases ---- */

static unsigned long rng_state;
static unsigned pick(unsigned n)
{
    rng_state = rng_state * 6364136223846793005ul + 1442695040888963407ul;
    return (unsigned)((rng_state >> 33) % n);
}

static const char *const spellings[] = {".include", ".inc", ".incl", ".INCLUDE", ".Inc", ".includes", ".incxyz"};
static const char *const targets[] = {
    "models.inc", "sub/a.inc", "lnk/a.inc", "./models.inc", "lib.lib", "up.inc", "nul.inc", "outlink.inc", "spinit", "../outside/secret.inc",
    "/etc/hostname", "sub/../models.inc", "./models.inc", ".spiceinit", "cr.inc", "hash.inc", "lib.lib"};

static void random_case(harness_case *c, char *extra, size_t size)
{
    static const tree_file pool[] = {
        {"proj/models.inc", "Rm fp 0 1g\n", 0, 0},
        {"proj/sub/a.inc", "* a\n.incl b.inc\n", 0, 0},
        {"proj/sub/b.inc", "Rb fp 0 1g\n", 0, 0},
        {"proj/lnk", "sub", 0, 1},
        {"proj/up.inc", "* up\n.include ../outside/secret.inc\n", 0, 0},
        {"proj/nul.inc", NUL_TEXT, sizeof NUL_TEXT - 1, 0},
        {"proj/outlink.inc", "../outside/evil.inc", 0, 1},
        {"outside/evil.inc", "* evil\n.control\nshell true\n.endc\n", 0, 0},
        {"proj/lib.lib", "* lib\n.lib tt\nRl fp 0 1g\n.include sub/b.inc\n.endl tt\n", 0, 0},
        {"proj/hash.inc", "* h\n*# shell true\n", 0, 0},
        {"proj/cr.inc", "* cr\n.con\rtrol\nshell true\n.endc\n", 0, 0},
        {"outside/secret.inc", "Rs2 fp 0 1g\n", 0, 0},
    };
    memset(c, 0, sizeof *c);
    c->name = "generated";
    for (size_t i = 0; i < MAX_FILES; ++i) c->files[i] = pool[i];
    size_t n = 0;
    unsigned lines = 1 + pick(3);
    for (unsigned k = 0; k < lines && n + 200 < size; ++k) {
        unsigned what = pick(12);
        /* half the names from the first five, which the policy should accept */
        const char *t = targets[pick(2) ? pick(5) : pick(sizeof targets / sizeof targets[0])];
        const char *sp = spellings[pick(sizeof spellings / sizeof spellings[0])];
        switch (what) {
        case 0: n += (size_t)snprintf(extra + n, size - n, "*# shell true\n"); break;
        case 1: n += (size_t)snprintf(extra + n, size - n, "%s '%s'\n", sp, t); break;
        case 2: n += (size_t)snprintf(extra + n, size - n, ".lib %s tt\n", t); break;
        case 3:
            n += (size_t)snprintf(extra + n, size - n, "A%u [d%u] ds%u\n.model ds%u d_source (input_file=%s)\n", k, k, k,
                                  k, pick(2) ? "\"/etc/hostname\"" : t);
            break;
        default: n += (size_t)snprintf(extra + n, size - n, "%s %s\n", sp, t); break;
        }
    }
    c->extra = extra;
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "child") == 0) return child(argv[2]);
    int fixed = argc == 1 || (argc == 2 && strcmp(argv[1], "fixed") == 0);
    int random = argc == 4 && strcmp(argv[1], "random") == 0;
    if (!fixed && !random) {
        fprintf(stderr, "usage: policy_vs_ngspice fixed | random COUNT SEED\n");
        return 2;
    }
    char self[PATH_MAX];
    ssize_t len = readlink("/proc/self/exe", self, sizeof self - 1);
    if (len <= 0) return 1;
    self[len] = '\0';
    /* A lower-case folder: ngspice lower-cases model cards, file names included. */
    char base[PATH_MAX];
    snprintf(base, sizeof base, "/tmp/haselsim-policy-harness-%ld", (long)getpid());
    if (mkdir(base, 0700) != 0) {
        perror(base);
        return 1;
    }
    int failed = 0, held = 0;
    long accepted = 0;
    if (fixed) {
        for (size_t i = 0; i < sizeof fixed_cases / sizeof fixed_cases[0]; ++i) {
            int r = run_case(self, base, &fixed_cases[i], 1, &accepted);
            if (r < 0) {
                printf("strace is not available: skipped\n");
                remove_tree(base);
                return 77;
            }
            r ? ++failed : ++held;
        }
    } else {
        long count = strtol(argv[2], NULL, 10);
        rng_state = strtoul(argv[3], NULL, 10);
        for (long i = 0; i < count; ++i) {
            harness_case c;
            char extra[1024];
            random_case(&c, extra, sizeof extra);
            int r = run_case(self, base, &c, 0, &accepted);
            if (r < 0) {
                printf("strace is not available: skipped\n");
                remove_tree(base);
                return 77;
            }
            if (r) printf("     netlist lines:\n%s", extra);
            r ? ++failed : ++held;
        }
    }
    remove_tree(base);
    printf("(%ld of the netlists accepted by the policy)\n", accepted);
    printf("policy_vs_ngspice: %d passed, %d failed\n", held, failed);
    return failed ? 1 : 0;
}
