/* Atomic result files (see outfile.h). */
#include "outfile.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "../sys/cleanup.h"

/* Creates path.tmp.XXXXXX (six letters or digits) as a new file: O_EXCL and O_NOFOLLOW, so that
 * neither an existing file nor a link planted under the name is opened; registered for removal
 * on a fatal signal (sys/cleanup.h). */
static int create_temporary(hasel_outfile *o, const char *path, int *fd_out, hasel_error *err)
{
    static const char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
    const size_t n = strlen(o->tmp);
    for (int attempt = 0; attempt < 100; ++attempt) {
        unsigned char r[6];
        if (getrandom(r, sizeof r, 0) != (ssize_t)sizeof r) {
            const unsigned long x = (unsigned long)getpid() * 2654435761ul + (unsigned long)attempt * 40503ul +
                                    (unsigned long)clock();
            for (size_t i = 0; i < sizeof r; ++i) r[i] = (unsigned char)(x >> (5 * i));
        }
        for (size_t i = 0; i < 6; ++i) o->tmp[n - 6 + i] = alphabet[r[i] % (sizeof alphabet - 1)];
        int s = hasel_cleanup_add_file(o->tmp, err);
        if (s != HASEL_OK) {
            o->tmp[0] = '\0';
            return s;
        }
        int fd = open(o->tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
        if (fd >= 0) {
            *fd_out = fd;
            return HASEL_OK;
        }
        const int e = errno;
        hasel_cleanup_remove_file(o->tmp);
        if (e != EEXIST) {
            o->tmp[0] = '\0';
            return hasel_error_set(err, HASEL_EIO, "%s: cannot create: %s", path, strerror(e));
        }
    }
    o->tmp[0] = '\0';
    return hasel_error_set(err, HASEL_EIO, "%s: cannot create a temporary name beside it", path);
}

int hasel_outfile_open(hasel_outfile *o, const char *path, hasel_error *err)
{
    memset(o, 0, sizeof *o);
    if (strcmp(path, "-") == 0) {
        o->fp = stdout;
        o->is_stdout = 1;
        return HASEL_OK;
    }
    int n = snprintf(o->path, sizeof o->path, "%s", path);
    int m = snprintf(o->tmp, sizeof o->tmp, "%s.tmp.XXXXXX", path);
    if (n < 0 || m < 0 || (size_t)m >= sizeof o->tmp)
        return hasel_error_set(err, HASEL_EINVAL, "output path '%s' is too long", path);
    int fd = -1;
    int s = create_temporary(o, path, &fd, err);
    if (s != HASEL_OK) return s;
    o->fp = fdopen(fd, "w");
    if (o->fp == NULL) {
        const int e = errno;
        close(fd);
        unlink(o->tmp);
        hasel_cleanup_remove_file(o->tmp);
        o->tmp[0] = '\0';
        return hasel_error_set(err, HASEL_EIO, "%s: cannot open: %s", path, strerror(e));
    }
    return HASEL_OK;
}

int hasel_outfile_fd(const hasel_outfile *o) { return o->fp != NULL ? fileno(o->fp) : -1; }

int hasel_outfile_reserve(hasel_outfile *o, const char *path, hasel_error *err)
{
    if (strcmp(path, "-") == 0) return hasel_error_set(err, HASEL_EINVAL, "'-' (standard output) cannot be a figure");
    int s = hasel_outfile_open(o, path, err);
    if (s != HASEL_OK) return s;
    if (fclose(o->fp) != 0) {
        o->fp = NULL;
        hasel_outfile_abort(o);
        return hasel_error_set(err, HASEL_EIO, "%s: cannot create: %s", path, strerror(errno));
    }
    o->fp = NULL;
    return HASEL_OK;
}

int hasel_outfile_commit(hasel_outfile *o, hasel_error *err)
{
    if (o->is_stdout) {
        if (fflush(stdout) != 0 || ferror(stdout))
            return hasel_error_set(err, HASEL_EIO, "standard output: write failed");
        return HASEL_OK;
    }
    int failed = 0;
    if (o->fp != NULL) { /* NULL: reserved, written by another program */
        failed = ferror(o->fp) != 0;
        failed |= fclose(o->fp) != 0;
        o->fp = NULL;
    }
    if (!failed && rename(o->tmp, o->path) == 0) {
        hasel_cleanup_remove_file(o->tmp);
        o->tmp[0] = '\0';
        return HASEL_OK;
    }
    int e = errno;
    unlink(o->tmp);
    hasel_cleanup_remove_file(o->tmp);
    o->tmp[0] = '\0';
    return hasel_error_set(err, HASEL_EIO, "%s: write failed: %s", o->path, strerror(e));
}

void hasel_outfile_abort(hasel_outfile *o)
{
    if (o->is_stdout) return;
    if (o->fp != NULL) fclose(o->fp);
    o->fp = NULL;
    if (o->tmp[0] != '\0') {
        unlink(o->tmp);
        hasel_cleanup_remove_file(o->tmp);
    }
    o->tmp[0] = '\0';
}

int hasel_outfile_mkdirs(const char *dir, hasel_error *err)
{
    char buf[HASEL_PATH_MAX];
    int n = snprintf(buf, sizeof buf, "%s", dir);
    if (n <= 0 || (size_t)n >= sizeof buf) return hasel_error_set(err, HASEL_EINVAL, "output folder '%s': bad path", dir);
    for (char *p = buf + 1; ; ++p) {
        const int end = (*p == '\0');
        if (*p == '/' || end) {
            char c = *p;
            *p = '\0';
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                return hasel_error_set(err, HASEL_EIO, "cannot create folder '%s': %s", buf, strerror(errno));
            *p = c;
        }
        if (end) break;
    }
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode))
        return hasel_error_set(err, HASEL_EINVAL, "output path '%s' is not a folder", dir);
    return HASEL_OK;
}

int hasel_outfile_write_text(const char *path, const char *text, hasel_error *err)
{
    hasel_outfile o;
    int s = hasel_outfile_open(&o, path, err);
    if (s != HASEL_OK) return s;
    if (fputs(text, o.fp) < 0 || fputc('\n', o.fp) < 0) {
        hasel_outfile_abort(&o);
        return hasel_error_set(err, HASEL_EIO, "%s: write failed", path);
    }
    return hasel_outfile_commit(&o, err);
}
