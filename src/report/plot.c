/* gnuplot in a confined child (see plot.h, sys/sandbox.h). The script is collected in memory
 * and fed to a gnuplot that may read only the system's program files and fonts, write only the
 * figure's reserved temporary file, start no program and open no socket: so even a string that
 * slipped through unescaped could not run a command (gnuplot's `system`, backquotes and pipes
 * need a new process). gnuplot's messages are collected and their last line becomes the error
 * message, so a failed plot is one clear line, not a screenful. */
#define _GNU_SOURCE /* open_memstream */
#include "plot.h"

#include <elf.h>
#include <errno.h>
#include <limits.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../sys/sandbox.h"
#include "outfile.h"

#define PLOT_WALL_S 120.0      /* a figure takes well under a second; a stuck gnuplot is killed */
#define PLOT_MEMORY 2e9        /* bytes */

struct hasel_plot {
    FILE *script;      /* gnuplot's commands and inline data, in memory */
    char *text;
    size_t size;
    hasel_outfile out; /* the figure: reserved temporary file, renamed by commit */
};

static const char *extension(const char *path)
{
    const char *dot = strrchr(path, '.');
    return dot ? dot + 1 : "";
}

/* gnuplot single-quoted string: a quote is written twice. */
static void put_quoted(FILE *fp, const char *s)
{
    fputc('\'', fp);
    for (; *s; ++s) {
        if (*s == '\'') fputc('\'', fp);
        fputc(*s, fp);
    }
    fputc('\'', fp);
}

/* Writes s with each character that is not printable UTF-8 as '?', and quote as twice itself
 * (0: as itself) or as the replacement. */
static void put_clean(FILE *g, const char *s, char quote, const char *quote_as)
{
    const unsigned char *t = (const unsigned char *)s;
    const size_t n = strlen(s);
    for (size_t i = 0; i < n;) {
        unsigned long c;
        size_t len = hasel_utf8_char(t + i, n - i, &c);
        if (len == 0 || !hasel_utf8_printable(c)) {
            fputc('?', g);
            i += len ? len : 1;
        } else if (quote != 0 && c == (unsigned char)quote) {
            fputs(quote_as, g);
            ++i;
        } else {
            fwrite(t + i, 1, len, g);
            i += len;
        }
    }
}

void hasel_plot_put_text(FILE *g, const char *s)
{
    fputc('\'', g);
    put_clean(g, s, '\'', "''");
    fputc('\'', g);
}

void hasel_plot_put_textf(FILE *g, const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    hasel_plot_put_text(g, buf);
}

void hasel_plot_put_column(FILE *g, const char *s)
{
    fputc('"', g);
    put_clean(g, s, '"', "'");
    fputc('"', g);
}

int hasel_plot_open(hasel_plot **out, const char *path, hasel_error *err)
{
    const char *ext = extension(path);
    const char *terminal = NULL;
    if (strcmp(ext, "png") == 0) terminal = "pngcairo size 1000,640 font 'sans,11'";
    else if (strcmp(ext, "svg") == 0) terminal = "svg size 1000,640 font 'sans,11' dynamic";
    else return hasel_error_set(err, HASEL_EINVAL, "plot file '%s': the name must end in .png or .svg", path);

    hasel_plot *pl = calloc(1, sizeof *pl);
    if (pl == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    int s = hasel_outfile_reserve(&pl->out, path, err);
    if (s != HASEL_OK) {
        free(pl);
        return s;
    }
    pl->script = open_memstream(&pl->text, &pl->size);
    if (pl->script == NULL) {
        hasel_outfile_abort(&pl->out);
        free(pl);
        return hasel_error_set(err, HASEL_ENOMEM, "out of memory for a plot script");
    }
    fprintf(pl->script, "set terminal %s\nset output ", terminal);
    put_quoted(pl->script, pl->out.tmp);
    fputc('\n', pl->script);
    *out = pl;
    return HASEL_OK;
}

FILE *hasel_plot_stream(hasel_plot *pl) { return pl->script; }

/* The first gnuplot on PATH, as a real path (the confined child may execute only that file). */
static int find_gnuplot(char *path, size_t size)
{
    const char *env = getenv("PATH");
    const char *p = env != NULL && env[0] != '\0' ? env : "/usr/bin:/bin";
    while (*p != '\0') {
        size_t n = strcspn(p, ":");
        char cand[PATH_MAX];
        if (n > 0 && (size_t)snprintf(cand, sizeof cand, "%.*s/gnuplot", (int)n, p) < sizeof cand &&
            access(cand, X_OK) == 0 && realpath(cand, path) != NULL && strlen(path) < size)
            return 1;
        p += n + (p[n] == ':');
    }
    return 0;
}

/* The ELF interpreter (dynamic loader) a program names: the kernel executes it too. */
static int elf_interpreter(const char *program, char *path, size_t size)
{
    FILE *f = fopen(program, "rb");
    if (f == NULL) return 0;
    Elf64_Ehdr eh;
    int found = 0;
    if (fread(&eh, sizeof eh, 1, f) == 1 && memcmp(eh.e_ident, ELFMAG, SELFMAG) == 0 &&
        eh.e_ident[EI_CLASS] == ELFCLASS64 && eh.e_phentsize == sizeof(Elf64_Phdr)) {
        for (unsigned i = 0; i < eh.e_phnum && !found; ++i) {
            Elf64_Phdr ph;
            if (fseek(f, (long)(eh.e_phoff + i * sizeof ph), SEEK_SET) != 0 || fread(&ph, sizeof ph, 1, f) != 1) break;
            if (ph.p_type != PT_INTERP || ph.p_filesz == 0 || ph.p_filesz >= PATH_MAX) continue;
            char interp[PATH_MAX];
            if (fseek(f, (long)ph.p_offset, SEEK_SET) == 0 && fread(interp, 1, ph.p_filesz, f) == ph.p_filesz) {
                interp[ph.p_filesz - 1] = '\0';
                found = realpath(interp, path) != NULL && strlen(path) < size;
            }
        }
    }
    fclose(f);
    return found;
}

/* gnuplot echoes the failing command ("gnuplot> ...") and a caret line before its reason: keep
 * the last line that is neither. */
static void last_reason(const char *log, char *line, size_t size)
{
    line[0] = '\0';
    for (const char *p = log; *p != '\0';) {
        size_t n = strcspn(p, "\n");
        if (strncmp(p, "gnuplot>", 8) != 0 && strspn(p, " \t\r^") < n)
            snprintf(line, size, "%.*s", (int)(n < size ? n : size - 1), p);
        p += n + (p[n] == '\n');
    }
    line[strcspn(line, "\r")] = '\0';
}

static int run_gnuplot(hasel_plot *pl, hasel_error *err)
{
    char program[PATH_MAX], loader[PATH_MAX];
    if (!find_gnuplot(program, sizeof program))
        return hasel_error_set(err, HASEL_EEXTERNAL, "gnuplot is not installed (needed for %s)", pl->out.path);
    const char *exec_files[3] = {program, NULL, NULL};
    if (elf_interpreter(program, loader, sizeof loader)) exec_files[1] = loader;
    const char *read_dirs[4] = {"/usr", NULL};
    size_t k = 1;
    static const char *const optional[] = {"/etc/fonts", "/var/cache/fontconfig"};
    for (size_t i = 0; i < sizeof optional / sizeof optional[0]; ++i)
        if (access(optional[i], R_OK) == 0) read_dirs[k++] = optional[i];
    static const char *const read_files[] = {"/etc/ld.so.cache", "/etc/localtime"};
    /* The script goes to gnuplot as a file, not on its standard input: gnuplot reads its input
     * one byte per system call (1.2 million reads for a 1.2 MB script, 0.47 s against 0.14 s from
     * a file, measured: docs/performance.md), and every call of the confined child passes the
     * seccomp filter. The file is a temporary one beside the figure, removed afterwards. */
    char script_name[HASEL_PATH_MAX + 8];
    if ((size_t)snprintf(script_name, sizeof script_name, "%s.gp", pl->out.path) >= sizeof script_name)
        return hasel_error_set(err, HASEL_EINVAL, "plot file name too long: %s", pl->out.path);
    hasel_outfile script;
    int s = hasel_outfile_open(&script, script_name, err);
    if (s != HASEL_OK) return s;
    if (fwrite(pl->text, 1, pl->size, script.fp) != pl->size || fflush(script.fp) != 0) {
        hasel_outfile_abort(&script);
        return hasel_error_set(err, HASEL_EIO, "%s: writing the plot script failed", script.tmp);
    }
    /* A relative name that starts with '-' would be read as an option: "./" before it. */
    char script_arg[HASEL_PATH_MAX + 2];
    snprintf(script_arg, sizeof script_arg, "%s%s", script.tmp[0] == '/' ? "" : "./", script.tmp);
    const char *read_files2[4] = {read_files[0], read_files[1], script.tmp, NULL};
    const char *write_files[] = {pl->out.tmp, NULL};
    const hasel_sandbox_rules rules = {.read_dirs = read_dirs, .read_files = read_files2,
                                       .write_files = write_files, .exec_files = exec_files};
    char what[PATH_MAX + 16];
    snprintf(what, sizeof what, "gnuplot for %s", pl->out.path);
    const hasel_sandbox_limits lim = {PLOT_WALL_S, PLOT_MEMORY, what};
    char *argv[] = {program, script_arg, NULL};
    char *envp[] = {"LC_ALL=C", "PATH=/usr/bin:/bin", "HOME=/nonexistent", NULL};
    hasel_blob log;
    int code = -1;
    s = hasel_sandbox_exec(&rules, &lim, argv, envp, NULL, 0, &log, &code, err);
    hasel_outfile_abort(&script);
    if (s == HASEL_OK && code != 0) {
        char line[256];
        last_reason(log.data != NULL ? (const char *)log.data : "", line, sizeof line);
        /* gnuplot names the script file ("\"./out/x.png.gp.tmp.Ab12Cd\" line 3: ..."): a name
         * the user never saw, so the reason starts at its line number. */
        const size_t qn = strlen(script_arg);
        const char *reason = line;
        if (line[0] == '"' && strncmp(line + 1, script_arg, qn) == 0 && line[qn + 1] == '"')
            reason = line + qn + 2 + (line[qn + 2] == ' ');
        s = hasel_error_set(err, HASEL_EEXTERNAL, "gnuplot failed for %s: %s", pl->out.path,
                            reason[0] ? reason : (code > 128 ? "killed by a signal" : "no message"));
    }
    hasel_blob_release(&log);
    return s;
}

int hasel_plot_close(hasel_plot *pl, hasel_error *err)
{
    fprintf(pl->script, "unset output\nexit\n");
    int s = fclose(pl->script) == 0 && pl->text != NULL
                ? HASEL_OK
                : hasel_error_set(err, HASEL_ENOMEM, "out of memory for the plot script of %s", pl->out.path);
    if (s == HASEL_OK) s = run_gnuplot(pl, err);
    if (s == HASEL_OK) s = hasel_outfile_commit(&pl->out, err);
    else hasel_outfile_abort(&pl->out);
    free(pl->text);
    free(pl);
    return s;
}
