/* Status codes and the error record every fallible haselsim function fills.
 * Errors travel in a caller-owned hasel_error (no global errno-like state); the CLI decides what
 * reaches the terminal and maps status classes to exit codes. */
#ifndef HASEL_STATUS_H
#define HASEL_STATUS_H

#include <stddef.h>

/* X(name, value, description). Input errors (the user can fix the input) are < 100. */
#define HASEL_STATUS_LIST(X)                                           \
    X(HASEL_OK, 0, "success")                                          \
    X(HASEL_EINVAL, 1, "invalid input")                                \
    X(HASEL_ERANGE, 2, "value out of range")                           \
    X(HASEL_EPARSE, 3, "malformed input")                              \
    X(HASEL_ENOENT, 4, "file not found")                               \
    X(HASEL_ENOMEM, 100, "out of memory")                              \
    X(HASEL_EIO, 101, "input/output failure")                          \
    X(HASEL_ESOLVER, 102, "numerical solver failure")                  \
    X(HASEL_EEXTERNAL, 103, "external program failure")                \
    X(HASEL_EINTERNAL, 104, "internal error")

enum hasel_status {
#define HASEL_STATUS_ENUM(name, value, text) name = value,
    HASEL_STATUS_LIST(HASEL_STATUS_ENUM)
#undef HASEL_STATUS_ENUM
};

#define HASEL_ERROR_MESSAGE_MAX 512

typedef struct hasel_error {
    int status;
    char message[HASEL_ERROR_MESSAGE_MAX];
} hasel_error;

/* Records status and a printf-style message in err (which may be NULL) and returns status, so
 * that callers can write `return hasel_error_set(err, HASEL_ERANGE, "...", ...);`.
 * The first error recorded wins: later calls do not overwrite a message already set. */
int hasel_error_set(hasel_error *err, int status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Prefixes the message already in err with "prefix: " (used to add file:line context). */
void hasel_error_prefix(hasel_error *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

void hasel_error_clear(hasel_error *err);
const char *hasel_status_text(int status);
/* Input errors are the user's to fix (CLI exit 2); the rest are failures of the run (exit 1). */
int hasel_status_is_input_error(int status);

#endif
