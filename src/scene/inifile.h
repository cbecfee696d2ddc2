/* Table-driven INI reading on top of libinih: every file haselsim reads (materials, designs,
 * muscles, scenes) is a table of keys into a plain struct. Errors carry file:line and the value.
 * Nothing here simulates. */
#ifndef HASEL_INIFILE_H
#define HASEL_INIFILE_H

#include <stddef.h>

#include "../status.h"

#define HASEL_PATH_MAX 4096
/* The largest file hasel_ini_load reads (scenes and models are a few kB). */
#define HASEL_INI_FILE_MAX (1 << 20)

enum hasel_ini_kind {
    HASEL_INI_NUMBER, /* double, engineering notation, range-checked */
    HASEL_INI_STRING, /* char[size] */
    HASEL_INI_PATH,   /* char[size]; a relative path resolves against the file's folder */
    HASEL_INI_CHOICE, /* int: the index of the value in names (NULL-terminated, exact match) */
    HASEL_INI_SWITCH, /* int: 1 for on|yes|true|1, 0 for off|no|false|0 (case-insensitive) */
    HASEL_INI_INTEGER, /* int, decimal digits only, range-checked like a number */
    HASEL_INI_LIST    /* double[size / sizeof(double)]: comma-separated numbers, each as a NUMBER with
                       * the key's range; the count goes to the size_t at count_offset. The list may
                       * go on over indented lines and end in a comma. */
};

typedef struct hasel_ini_key {
    const char *section;
    const char *name;
    int kind;
    size_t offset;  /* offsetof the field in the target struct */
    size_t size;    /* strings and paths: the buffer size; lists: sizeof the double array */
    double lo, hi;  /* numbers, integers, list items: accepted range (hi = HUGE_VAL: no upper bound) */
    int lo_open;    /* numbers, integers, list items: 1 for lo < x, 0 for lo <= x */
    int required;
    /* For the kinds added with the scene files. A positional table gives them as NULL, 0, 0; a
     * table with designated initializers may leave out what its kind does not use. */
    const char *const *names; /* choices: the accepted values, NULL-terminated */
    size_t count_offset;      /* lists: offsetof the size_t that receives the count */
    int hi_open;              /* numbers, integers, list items: 1 for x < hi, 0 for x <= hi */
} hasel_ini_key;

/* Reads path into target. seen (nkeys entries, may be NULL) gets the line of each key present (0 if
 * absent), for messages about keys in conflict; a required key that is missing is an error naming
 * the file and the key. A line longer than libinih's buffer (199 characters by default) is an
 * error, not cut in two. The file must be UTF-8 text with LF or CRLF line ends: a NUL byte, a
 * byte that is not UTF-8, a control character other than tab, a carriage return not followed by
 * a line feed, and text after a section line's ']' (other than a ; or # comment) are errors
 * naming file:line. */
int hasel_ini_load(const char *path, const hasel_ini_key *keys, size_t nkeys, void *target, unsigned *seen,
                   hasel_error *err);

/* The length of the UTF-8 character at s (n bytes available), its code point in *cp (may be NULL);
 * 0 if s does not start with a well-formed character (RFC 3629: no overlong forms, surrogates or
 * values past U+10FFFF). */
size_t hasel_utf8_char(const unsigned char *s, size_t n, unsigned long *cp);

/* Whether code point c is printable text: not a control character (C0, DEL, C1), not a line or
 * paragraph separator, not a bidirectional override or isolate, not a byte-order mark. */
int hasel_utf8_printable(unsigned long c);

/* The offset of the first byte of s (n bytes) that does not start a printable UTF-8 character,
 * n when there is none. */
size_t hasel_utf8_first_unprintable(const char *s, size_t n);

/* dir of path (without the trailing slash) into out; "." when path has no folder. */
void hasel_ini_dirname(const char *path, char *out, size_t size);

/* Joins a relative path to dir into out (absolute paths are copied); HASEL_EINVAL if too long. */
int hasel_ini_resolve(const char *dir, const char *path, char *out, size_t size, hasel_error *err);

#endif
