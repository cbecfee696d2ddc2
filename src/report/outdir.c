/* Output folders that hold one run's complete results (see outdir.h). The manifest is a result
 * file like the others (outfile.h: written to a temporary name and renamed), a comment line and
 * then one line per entry: "f <hash, 16 hex digits> <size> <name>" or "d - - <name>". */
#include "outdir.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../sys/cleanup.h"
#include "outfile.h"

static int plain_name(const char *name)
{
    const size_t n = strlen(name);
    return n > 0 && n < HASEL_OUTDIR_NAME_MAX && name[0] != '.' && strchr(name, '/') == NULL &&
           hasel_utf8_first_unprintable(name, n) == n;
}

/* What follows ".tmp" in a temporary file an interrupted write of an earlier version left
 * (base.tmp.XXXXXX from mkstemp, base.tmpNNNN with a process id). */
static int temporary_suffix(const char *rest)
{
    if (rest[0] == '.' && strlen(rest + 1) == 6) return 1;
    return rest[0] != '\0' && strspn(rest, "0123456789") == strlen(rest);
}

/* Is name such a temporary of the manifest or of a file the previous run listed? Each ".tmp" in
 * it may end the base. */
static int temporary_of_ours(const hasel_outdir *d, const char *name)
{
    for (const char *p = strstr(name, ".tmp"); p != NULL; p = strstr(p + 1, ".tmp")) {
        if (!temporary_suffix(p + 4)) continue;
        const size_t n = (size_t)(p - name);
        if (n == strlen(HASEL_OUTDIR_MANIFEST) && strncmp(name, HASEL_OUTDIR_MANIFEST, n) == 0) return 1;
        if (d->prev_ix != NULL && hasel_name_index_find_n(d->prev_ix, name, n) >= 0) return 1;
    }
    return 0;
}

int hasel_outdir_hash_file(const char *path, uint64_t *hash, long long *size, hasel_error *err)
{
    int fd = open(path, O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
    struct stat st;
    if (fd < 0 || fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        const int e = fd < 0 ? errno : EINVAL;
        if (fd >= 0) close(fd);
        return hasel_error_set(err, e == ENOENT ? HASEL_ENOENT : HASEL_EIO, "%s: %s", path,
                               e == EINVAL ? "not a regular file" : strerror(e));
    }
    uint64_t h = 0xcbf29ce484222325ull; /* FNV-1a 64: offset basis and prime */
    long long total = 0;
    unsigned char buf[65536];
    for (;;) {
        ssize_t got = read(fd, buf, sizeof buf);
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) {
            const int e = errno;
            close(fd);
            return hasel_error_set(err, HASEL_EIO, "%s: cannot read: %s", path, strerror(e));
        }
        if (got == 0) break;
        for (ssize_t i = 0; i < got; ++i) h = (h ^ buf[i]) * 0x100000001b3ull;
        total += got;
    }
    close(fd);
    *hash = h;
    *size = total;
    return HASEL_OK;
}

static int join_path(char *out, size_t size, const char *dir, const char *name)
{
    const int n = snprintf(out, size, "%s/%s", dir, name);
    return n >= 0 && (size_t)n < size;
}

/* Removes a staging folder an interrupted run left (or anything else at its name): what it holds,
 * never following a link, then the folder. */
static void remove_stage(const char *stage)
{
    struct stat st;
    if (lstat(stage, &st) != 0) return;
    if (!S_ISDIR(st.st_mode)) {
        unlink(stage);
        return;
    }
    DIR *dp = opendir(stage);
    if (dp != NULL) {
        char path[2 * HASEL_PATH_MAX];
        for (struct dirent *e; (e = readdir(dp)) != NULL;) {
            if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
            snprintf(path, sizeof path, "%s/%s", stage, e->d_name);
            if (unlink(path) != 0 && errno == EISDIR) remove_stage(path);
        }
        closedir(dp);
    }
    rmdir(stage);
}

/* One manifest line into e; 0 if it is not an entry (a comment, an old manifest's bare name). */
static int parse_entry(const char *line, hasel_outdir_entry *e)
{
    memset(e, 0, sizeof *e);
    if (strncmp(line, "d - - ", 6) == 0) {
        e->is_dir = 1;
        e->size = -1;
        line += 6;
    } else if (line[0] == 'f' && line[1] == ' ') {
        char *end;
        errno = 0;
        e->hash = strtoull(line + 2, &end, 16);
        if (end != line + 18 || *end != ' ' || errno != 0) return 0;
        e->size = strtoll(end + 1, &end, 10);
        if (*end != ' ' || e->size < 0 || errno != 0) return 0;
        line = end + 1;
    } else {
        return 0;
    }
    if (!plain_name(line)) return 0;
    memcpy(e->name, line, strlen(line) + 1); /* < NAME_MAX (plain_name) */
    return 1;
}

/* Room for one more entry in *list (n used of *cap); HASEL_ENOMEM when there is none. */
static int entries_grow(hasel_outdir_entry **list, size_t n, size_t *cap)
{
    if (n < *cap) return HASEL_OK;
    const size_t c = *cap ? 2 * *cap : 64;
    hasel_outdir_entry *grown = realloc(*list, c * sizeof *grown);
    if (grown == NULL) return HASEL_ENOMEM;
    *list = grown;
    *cap = c;
    return HASEL_OK;
}

/* The previous run's manifest into d->prev, each entry marked if the folder still holds it as
 * listed. A manifest that is a link, or not there, lists nothing. */
static int read_previous(hasel_outdir *d, hasel_error *err)
{
    char path[HASEL_PATH_MAX + 32], line[HASEL_OUTDIR_NAME_MAX + 64];
    if (!join_path(path, sizeof path, d->dir, HASEL_OUTDIR_MANIFEST)) return HASEL_OK;
    int fd = open(path, O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
    struct stat st;
    if (fd < 0) return HASEL_OK;
    FILE *fp = fstat(fd, &st) == 0 && S_ISREG(st.st_mode) ? fdopen(fd, "r") : NULL;
    if (fp == NULL) {
        close(fd);
        return HASEL_OK;
    }
    while (d->nprev < HASEL_OUTDIR_MAX_FILES && fgets(line, sizeof line, fp) != NULL) {
        line[strcspn(line, "\r\n")] = '\0';
        if (entries_grow(&d->prev, d->nprev, &d->prev_cap) != HASEL_OK) {
            fclose(fp);
            return hasel_error_set(err, HASEL_ENOMEM, "output folder '%s': out of memory for its manifest", d->dir);
        }
        hasel_outdir_entry *e = &d->prev[d->nprev];
        if (!parse_entry(line, e)) continue;
        char file[HASEL_PATH_MAX + HASEL_OUTDIR_NAME_MAX];
        struct stat fs;
        if (!join_path(file, sizeof file, d->dir, e->name)) continue;
        if (e->is_dir) {
            e->matches = lstat(file, &fs) == 0 && S_ISDIR(fs.st_mode);
        } else {
            uint64_t h;
            long long size;
            e->matches = hasel_outdir_hash_file(file, &h, &size, NULL) == HASEL_OK && h == e->hash && size == e->size;
        }
        ++d->nprev;
    }
    fclose(fp);
    /* Indexed with the entries that still match first: a name listed twice is ours if either is. */
    if ((d->prev_ix = hasel_name_index_alloc_exact(d->nprev)) == NULL)
        return hasel_error_set(err, HASEL_ENOMEM, "output folder '%s': out of memory for its manifest", d->dir);
    for (int pass = 0; pass < 2; ++pass)
        for (size_t i = 0; i < d->nprev; ++i)
            if (d->prev[i].matches == (pass == 0) && hasel_name_index_add(d->prev_ix, d->prev[i].name, (long)i) != HASEL_OK)
                return hasel_error_set(err, HASEL_ENOMEM, "output folder '%s': out of memory for its manifest", d->dir);
    return HASEL_OK;
}

/* Is the folder entry name something of haselsim's: the manifest, the staging folder, a previous
 * run's entry as it was listed, or a leftover temporary of one? */
static int ours(const hasel_outdir *d, const char *name)
{
    if (strcmp(name, HASEL_OUTDIR_MANIFEST) == 0 || strcmp(name, HASEL_OUTDIR_STAGE) == 0) return 1;
    const long i = d->prev_ix != NULL ? hasel_name_index_find(d->prev_ix, name) : -1;
    return (i >= 0 && d->prev[i].matches) || temporary_of_ours(d, name);
}

static void release(hasel_outdir *d)
{
    if (d->lock_fd >= 0) close(d->lock_fd); /* and with it the lock */
    d->lock_fd = -1;
    free(d->file);
    free(d->prev);
    d->file = d->prev = NULL;
    hasel_name_index_free(d->file_ix);
    hasel_name_index_free(d->prev_ix);
    d->file_ix = d->prev_ix = NULL;
    d->n = d->cap = d->nprev = d->prev_cap = 0;
}

/* Removes the regular files dir/base.tmp* that an earlier version's interrupted write left. */
static void remove_old_temporaries(const hasel_outdir *d)
{
    DIR *dp = opendir(d->dir);
    if (dp == NULL) return;
    char path[2 * HASEL_PATH_MAX];
    struct stat st;
    for (struct dirent *e; (e = readdir(dp)) != NULL;) {
        if (temporary_of_ours(d, e->d_name) && join_path(path, sizeof path, d->dir, e->d_name) && lstat(path, &st) == 0 && S_ISREG(st.st_mode))
            unlink(path);
    }
    closedir(dp);
}

int hasel_outdir_open(hasel_outdir *d, const char *dir, int force, hasel_error *err)
{
    memset(d, 0, sizeof *d);
    d->lock_fd = -1;
    int n = snprintf(d->dir, sizeof d->dir, "%s", dir);
    if (n <= 0 || (size_t)n >= sizeof d->dir || !join_path(d->stage, sizeof d->stage, dir, HASEL_OUTDIR_STAGE))
        return hasel_error_set(err, HASEL_EINVAL, "output folder '%s': bad path", dir);
    int s = hasel_outfile_mkdirs(dir, err);
    if (s != HASEL_OK) return s;
    d->lock_fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (d->lock_fd < 0) return hasel_error_set(err, HASEL_EIO, "output folder '%s': %s", dir, strerror(errno));
    if (flock(d->lock_fd, LOCK_EX | LOCK_NB) != 0) {
        const int e = errno;
        release(d);
        if (e == EWOULDBLOCK)
            return hasel_error_set(err, HASEL_EINVAL,
                                   "output folder '%s' is in use by another haselsim run (folder in use): wait for it "
                                   "or choose another folder",
                                   dir);
        return hasel_error_set(err, HASEL_EIO, "output folder '%s': cannot lock: %s", dir, strerror(e));
    }
    if ((s = read_previous(d, err)) != HASEL_OK) {
        release(d);
        return s;
    }
    /* Refuse before touching anything: a refused run leaves the folder as it was. */
    if (!force) {
        DIR *dp = opendir(dir);
        if (dp == NULL) {
            s = hasel_error_set(err, HASEL_EIO, "output folder '%s': %s", dir, strerror(errno));
            release(d);
            return s;
        }
        char foreign[256] = "";
        for (struct dirent *e; (e = readdir(dp)) != NULL && foreign[0] == '\0';)
            if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0 && !ours(d, e->d_name))
                snprintf(foreign, sizeof foreign, "%s", e->d_name);
        closedir(dp);
        if (foreign[0] != '\0') {
            release(d);
            return hasel_error_set(err, HASEL_EINVAL,
                                   "output folder '%s' holds '%s', which no earlier haselsim run there wrote (or "
                                   "which changed since): choose an empty or new folder, or pass --force to write "
                                   "beside it",
                                   dir, foreign);
        }
    }
    remove_stage(d->stage); /* an interrupted run's */
    remove_old_temporaries(d);
    if ((s = hasel_cleanup_add_dir(d->stage, err)) != HASEL_OK) {
        release(d);
        return s;
    }
    if (mkdir(d->stage, 0755) != 0) {
        s = hasel_error_set(err, HASEL_EIO, "output folder '%s': cannot create '%s': %s", dir, HASEL_OUTDIR_STAGE,
                            strerror(errno));
        hasel_cleanup_remove_dir(d->stage);
        release(d);
        return s;
    }
    return HASEL_OK;
}

/* The index of this run's names anew: it holds pointers into the list, which moved. */
static int reindex_files(hasel_outdir *d)
{
    hasel_name_index_free(d->file_ix);
    d->file_ix = hasel_name_index_alloc_exact(d->cap);
    for (size_t i = 0; d->file_ix != NULL && i < d->n; ++i)
        if (hasel_name_index_add(d->file_ix, d->file[i].name, (long)i) != HASEL_OK) {
            hasel_name_index_free(d->file_ix);
            d->file_ix = NULL;
        }
    return d->file_ix != NULL ? HASEL_OK : HASEL_ENOMEM;
}

static int list(hasel_outdir *d, const char *name, int is_dir, hasel_error *err)
{
    if (d->lock_fd < 0) return hasel_error_set(err, HASEL_EINTERNAL, "output folder '%s' is not open", d->dir);
    if (!plain_name(name)) return hasel_error_set(err, HASEL_EINVAL, "output file name '%s' is not a plain name", name);
    if (d->file_ix != NULL && hasel_name_index_find(d->file_ix, name) >= 0) return HASEL_OK;
    if (d->n == HASEL_OUTDIR_MAX_FILES)
        return hasel_error_set(err, HASEL_EINVAL, "output folder '%s': more than %d result files", d->dir,
                               HASEL_OUTDIR_MAX_FILES);
    const size_t cap = d->cap; /* (grown: the list moved, and the index points into it) */
    if (entries_grow(&d->file, d->n, &d->cap) != HASEL_OK || (d->cap != cap && reindex_files(d) != HASEL_OK))
        return hasel_error_set(err, HASEL_ENOMEM, "output folder '%s': out of memory for its file list", d->dir);
    hasel_outdir_entry *e = &d->file[d->n++];
    memset(e, 0, sizeof *e);
    snprintf(e->name, sizeof e->name, "%s", name);
    if (hasel_name_index_add(d->file_ix, e->name, (long)(d->n - 1)) != HASEL_OK) {
        --d->n;
        return hasel_error_set(err, HASEL_ENOMEM, "output folder '%s': out of memory for its file list", d->dir);
    }
    e->is_dir = is_dir;
    e->size = -1;
    return HASEL_OK;
}

int hasel_outdir_file(hasel_outdir *d, const char *name, char *path, size_t size, hasel_error *err)
{
    int s = list(d, name, 0, err);
    if (s == HASEL_OK && !join_path(path, size, d->stage, name))
        s = hasel_error_set(err, HASEL_EINVAL, "output path in '%s' is too long", d->dir);
    return s;
}

int hasel_outdir_subdir(hasel_outdir *d, const char *name, char *path, size_t size, hasel_error *err)
{
    int s = list(d, name, 1, err);
    if (s == HASEL_OK && !join_path(path, size, d->dir, name))
        s = hasel_error_set(err, HASEL_EINVAL, "output path in '%s' is too long", d->dir);
    return s;
}

static int write_manifest(hasel_outdir *d, const int *written, hasel_error *err)
{
    char path[HASEL_PATH_MAX + 32];
    if (!join_path(path, sizeof path, d->stage, HASEL_OUTDIR_MANIFEST))
        return hasel_error_set(err, HASEL_EINVAL, "output folder '%s': path too long", d->dir);
    hasel_outfile o;
    int s = hasel_outfile_open(&o, path, err);
    if (s != HASEL_OK) return s;
    fputs("# haselsim: the files of the last run in this folder, with their FNV-1a 64 hash and size; the next run\n"
          "# deletes a file only while it still matches\n",
          o.fp);
    for (size_t i = 0; i < d->n; ++i) {
        if (!written[i]) continue;
        if (d->file[i].is_dir) fprintf(o.fp, "d - - %s\n", d->file[i].name);
        else fprintf(o.fp, "f %016" PRIx64 " %lld %s\n", d->file[i].hash, d->file[i].size, d->file[i].name);
    }
    return hasel_outfile_commit(&o, err);
}

/* Moves the staged files and the manifest into place and deletes the previous run's files that
 * this run did not replace (only those still as listed). */
static int move_into_place(hasel_outdir *d, const int *written, hasel_error *err)
{
    char from[HASEL_PATH_MAX + HASEL_OUTDIR_NAME_MAX + 2], to[HASEL_PATH_MAX + HASEL_OUTDIR_NAME_MAX + 2];
    for (size_t i = 0; i < d->n; ++i) {
        if (!written[i] || d->file[i].is_dir) continue;
        join_path(from, sizeof from, d->stage, d->file[i].name);
        join_path(to, sizeof to, d->dir, d->file[i].name);
        if (rename(from, to) != 0)
            return hasel_error_set(err, HASEL_EIO, "%s: cannot move into place: %s", to, strerror(errno));
    }
    for (size_t j = 0; j < d->nprev; ++j) {
        const hasel_outdir_entry *p = &d->prev[j];
        if (p->is_dir || !p->matches) continue;
        int replaced = 0;
        for (size_t i = 0; i < d->n && !replaced; ++i) replaced = written[i] && strcmp(d->file[i].name, p->name) == 0;
        uint64_t h;
        long long size;
        if (!replaced && join_path(to, sizeof to, d->dir, p->name) &&
            hasel_outdir_hash_file(to, &h, &size, NULL) == HASEL_OK && h == p->hash && size == p->size)
            unlink(to);
    }
    join_path(from, sizeof from, d->stage, HASEL_OUTDIR_MANIFEST);
    join_path(to, sizeof to, d->dir, HASEL_OUTDIR_MANIFEST);
    if (rename(from, to) != 0) return hasel_error_set(err, HASEL_EIO, "%s: cannot move into place: %s", to, strerror(errno));
    return HASEL_OK;
}

int hasel_outdir_commit(hasel_outdir *d, hasel_error *err)
{
    if (d->lock_fd < 0) return hasel_error_set(err, HASEL_EINTERNAL, "output folder '%s' is not open", d->dir);
    int *written = calloc(d->n > 0 ? d->n : 1, sizeof *written);
    int s = written != NULL ? HASEL_OK : hasel_error_set(err, HASEL_ENOMEM, "output folder '%s': out of memory", d->dir);
    for (size_t i = 0; s == HASEL_OK && i < d->n; ++i) {
        hasel_outdir_entry *e = &d->file[i];
        char path[HASEL_PATH_MAX + HASEL_OUTDIR_NAME_MAX + 2];
        struct stat st;
        if (e->is_dir) {
            join_path(path, sizeof path, d->dir, e->name);
            written[i] = lstat(path, &st) == 0 && S_ISDIR(st.st_mode);
            continue;
        }
        join_path(path, sizeof path, d->stage, e->name);
        if (lstat(path, &st) != 0 && errno == ENOENT) continue; /* listed, not written */
        s = hasel_outdir_hash_file(path, &e->hash, &e->size, err);
        written[i] = s == HASEL_OK;
    }
    if (s == HASEL_OK) s = write_manifest(d, written, err);
    /* The renames go through whole, or a signal waits for them: the folder holds one complete set. */
    hasel_cleanup_block(1);
    if (s == HASEL_OK) s = move_into_place(d, written, err);
    remove_stage(d->stage);
    hasel_cleanup_remove_dir(d->stage);
    release(d);
    hasel_cleanup_block(0);
    free(written);
    return s;
}

void hasel_outdir_discard(hasel_outdir *d)
{
    if (d->lock_fd < 0) return; /* not open, or committed */
    remove_stage(d->stage);
    hasel_cleanup_remove_dir(d->stage);
    release(d);
    d->n = 0;
}
