/* gnuplot through a pipe (see plot.h). gnuplot's own messages go to a log whose first line
 * becomes the error message, so a failed plot is one clear line, not a screenful. The figure's
 * temporary name comes from outfile.h, like every result file's. */
#include "plot.h"

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "outfile.h"

struct hasel_plot {
    FILE *pipe;
    hasel_outfile out; /* the figure: reserved temporary file, renamed by commit */
    char log[64];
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
    snprintf(pl->log, sizeof pl->log, "/tmp/haselsim-gnuplot.XXXXXX");
    int fd = mkstemp(pl->log);
    if (fd < 0) {
        hasel_outfile_abort(&pl->out);
        free(pl);
        return hasel_error_set(err, HASEL_EIO, "cannot create a log for gnuplot: %s", strerror(errno));
    }
    close(fd);
    char cmd[128];
    /* pl->log is ours: no user text in the shell. stdout to /dev/null: if `set output` fails,
     * gnuplot would write the figure's bytes to our standard output. */
    snprintf(cmd, sizeof cmd, "gnuplot >/dev/null 2>'%s'", pl->log);
    pl->pipe = popen(cmd, "w");
    if (pl->pipe == NULL) {
        unlink(pl->log);
        hasel_outfile_abort(&pl->out);
        free(pl);
        return hasel_error_set(err, HASEL_EEXTERNAL, "cannot start gnuplot: %s", strerror(errno));
    }
    fprintf(pl->pipe, "set terminal %s\nset output ", terminal);
    put_quoted(pl->pipe, pl->out.tmp);
    fputc('\n', pl->pipe);
    *out = pl;
    return HASEL_OK;
}

FILE *hasel_plot_stream(hasel_plot *pl) { return pl->pipe; }

int hasel_plot_close(hasel_plot *pl, hasel_error *err)
{
    fprintf(pl->pipe, "unset output\nexit\n");
    int rc = pclose(pl->pipe);
    int status = HASEL_OK;
    if (rc == -1 || !WIFEXITED(rc) || WEXITSTATUS(rc) != 0) {
        /* gnuplot echoes the failing command ("gnuplot> ...") and a caret line before its reason:
         * keep the last line that is neither. */
        char line[256] = "", buf[256];
        FILE *log = fopen(pl->log, "r");
        if (log != NULL) {
            while (fgets(buf, sizeof buf, log) != NULL)
                if (strncmp(buf, "gnuplot>", 8) != 0 && strspn(buf, " \t\r\n^") != strlen(buf))
                    memcpy(line, buf, sizeof line);
            fclose(log);
        }
        line[strcspn(line, "\r\n")] = '\0';
        if (rc != -1 && WIFEXITED(rc) && WEXITSTATUS(rc) == 127)
            status = hasel_error_set(err, HASEL_EEXTERNAL, "gnuplot is not installed (needed for %s)", pl->out.path);
        else
            status = hasel_error_set(err, HASEL_EEXTERNAL, "gnuplot failed for %s: %s", pl->out.path,
                                     line[0] ? line : "no message");
        hasel_outfile_abort(&pl->out);
    } else {
        status = hasel_outfile_commit(&pl->out, err);
    }
    unlink(pl->log);
    free(pl);
    return status;
}
