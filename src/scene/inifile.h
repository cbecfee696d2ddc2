/* Table-driven INI reading on top of libinih: every file haselsim reads (materials, designs,
 * muscles, scenes) is a table of keys into a plain struct. Errors carry file:line and the value.
 * Nothing here simulates. */
#ifndef HASEL_INIFILE_H
#define HASEL_INIFILE_H

#include <stddef.h>

#include "../status.h"

#define HASEL_PATH_MAX 4096

enum hasel_ini_kind {
    HASEL_INI_NUMBER, /* double, engineering notation, range-checked */
    HASEL_INI_STRING, /* char[size] */
    HASEL_INI_PATH    /* char[size]; a relative path resolves against the file's folder */
};

typedef struct hasel_ini_key {
    const char *section;
    const char *name;
    int kind;
    size_t offset;  /* offsetof the field in the target struct */
    size_t size;    /* strings and paths: the buffer size */
    double lo, hi;  /* numbers: accepted range */
    int lo_open;    /* numbers: 1 for lo < x, 0 for lo <= x */
    int required;
} hasel_ini_key;

/* Reads path into target. seen (nkeys flags, may be NULL) tells which keys were present; a required
 * key that is missing is an error naming the file and the key. */
int hasel_ini_load(const char *path, const hasel_ini_key *keys, size_t nkeys, void *target, unsigned char *seen,
                   hasel_error *err);

/* dir of path (without the trailing slash) into out; "." when path has no folder. */
void hasel_ini_dirname(const char *path, char *out, size_t size);

/* Joins a relative path to dir into out (absolute paths are copied); HASEL_EINVAL if too long. */
int hasel_ini_resolve(const char *dir, const char *path, char *out, size_t size, hasel_error *err);

#endif
