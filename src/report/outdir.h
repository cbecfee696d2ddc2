/* The output folder of one `haselsim run`: it holds the previous run's complete set of results or
 * the new run's, never a mix, never a part, and haselsim deletes nothing there that it did not
 * write. docs/cli.md has the rules:
 *  - one run at a time: open takes an exclusive lock on the folder (flock), a second run is
 *    refused at once ("in use");
 *  - a run writes into a staging folder inside it (HASEL_OUTDIR_STAGE) and commit moves the files
 *    into place, with signals held back, as its last step; a failed or interrupted run leaves the
 *    previous set as it was (the staging folder is removed, on a fatal signal too: sys/cleanup.h);
 *  - the manifest HASEL_OUTDIR_MANIFEST lists each file a run wrote with its size and FNV-1a
 *    64-bit hash; the next run deletes a listed file only if it still matches (a file changed
 *    since, or a manifest naming someone else's file, deletes nothing);
 *  - a folder that holds anything else (files the manifest does not list as they are) is refused,
 *    unless the caller forces it (`haselsim run --force`): then the new results are written
 *    beside what is there. */
#ifndef HASEL_OUTDIR_H
#define HASEL_OUTDIR_H

#include <stddef.h>
#include <stdint.h>

#include "../scene/inifile.h"
#include "../name_index.h"

#define HASEL_OUTDIR_MANIFEST ".haselsim-run"
#define HASEL_OUTDIR_STAGE ".haselsim-new"
/* Files of one run: a netlist drive writes one per fibre, and a muscle's netlist may hold thousands;
 * the bound keeps a hostile manifest from taking the memory (an entry is ~130 bytes). */
#define HASEL_OUTDIR_MAX_FILES 100000
/* A result file's name with its terminator: written as name.tmp.XXXXXX first (report/outfile.c),
 * which must fit the file system's 255 bytes. */
#define HASEL_OUTDIR_NAME_MAX 245

typedef struct hasel_outdir_entry {
    char name[HASEL_OUTDIR_NAME_MAX];
    int is_dir;     /* a subfolder that holds a run of its own (its own manifest) */
    long long size; /* bytes; -1 for a folder */
    uint64_t hash;  /* FNV-1a 64 of the content */
    int matches;    /* previous run's entries: the file in the folder is still the one listed */
} hasel_outdir_entry;

typedef struct hasel_outdir {
    char dir[HASEL_PATH_MAX];
    char stage[HASEL_PATH_MAX];                  /* dir/HASEL_OUTDIR_STAGE */
    hasel_outdir_entry *file; /* this run's, in order */
    size_t n, cap;
    hasel_outdir_entry *prev; /* what the previous run's manifest lists */
    size_t nprev, prev_cap;
    hasel_name_index *file_ix, *prev_ix; /* their names (a scan per name made a folder of thousands quadratic) */
    int lock_fd; /* the folder, flock'ed; -1 when released */
} hasel_outdir;

/* Creates dir if needed, locks it, removes a staging folder an interrupted run left, reads the
 * previous run's manifest and refuses foreign files unless force. Touches no result file. The
 * lock is held until commit or discard. HASEL_EINVAL names the folder and a foreign file, or says
 * the folder is in use. */
int hasel_outdir_open(hasel_outdir *d, const char *dir, int force, hasel_error *err);

/* Lists name (a plain file name: no '/', no leading '.', printable UTF-8) as this run's and gives
 * the path to write it at (in the staging folder) in path. */
int hasel_outdir_file(hasel_outdir *d, const char *name, char *path, size_t size, hasel_error *err);

/* Lists name as a subfolder that holds a run of its own (an outdir opened on the path given in
 * path, which is dir/name itself: not staged). */
int hasel_outdir_subdir(hasel_outdir *d, const char *name, char *path, size_t size, hasel_error *err);

/* After a successful run: moves this run's files into place, deletes the previous run's files
 * that this run did not replace (those that still match the manifest), writes the manifest and
 * releases the folder. A listed file that was not written is left out of the manifest. */
int hasel_outdir_commit(hasel_outdir *d, hasel_error *err);

/* After a failed run: removes the staging folder (what this run wrote) and releases the folder;
 * the previous run's results stay. Safe after a failed open and after commit. */
void hasel_outdir_discard(hasel_outdir *d);

/* FNV-1a 64 of the regular file at path (not following a link) and its size; HASEL_EIO when it
 * is not a regular file or cannot be read. */
int hasel_outdir_hash_file(const char *path, uint64_t *hash, long long *size, hasel_error *err);

#endif
