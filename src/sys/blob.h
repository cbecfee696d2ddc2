/* A growable byte buffer and a bounds-checked reader over one: how a result crosses from a
 * confined child process to its parent through a pipe (sys/sandbox.h). Values are written in the
 * machine's own representation: both ends are the same binary (fork), so no byte order or
 * padding question arises; every read checks that the bytes are there and that sizes are sane. */
#ifndef HASEL_BLOB_H
#define HASEL_BLOB_H

#include <stddef.h>
#include <stdint.h>

#include "../status.h"

typedef struct hasel_blob {
    unsigned char *data;
    size_t size, capacity;
    int failed; /* an allocation failed: every later put is a no-op, the owner reports ENOMEM */
} hasel_blob;

void hasel_blob_init(hasel_blob *b);
void hasel_blob_release(hasel_blob *b);
void hasel_blob_put(hasel_blob *b, const void *p, size_t n);
void hasel_blob_put_u64(hasel_blob *b, uint64_t v);
void hasel_blob_put_f64(hasel_blob *b, double v);
/* A length and the bytes; NULL is written as length 0. */
void hasel_blob_put_str(hasel_blob *b, const char *s);
/* A count and n elements of size each (the array may be NULL when n == 0). */
void hasel_blob_put_array(hasel_blob *b, const void *p, size_t n, size_t size);

typedef struct hasel_blob_reader {
    const unsigned char *p;
    size_t left;
    int failed; /* a read ran past the end or met an absurd size: the result is unusable */
} hasel_blob_reader;

void hasel_blob_reader_init(hasel_blob_reader *r, const void *data, size_t size);
void hasel_blob_get(hasel_blob_reader *r, void *p, size_t n);
uint64_t hasel_blob_get_u64(hasel_blob_reader *r);
double hasel_blob_get_f64(hasel_blob_reader *r);
/* Into a fixed buffer (truncated, always terminated). */
void hasel_blob_get_str(hasel_blob_reader *r, char *dst, size_t size);
/* A malloc'ed copy (NULL for length 0 or on failure; *failed tells which). */
char *hasel_blob_get_strdup(hasel_blob_reader *r);
/* A malloc'ed array of *n elements of size each (NULL when *n is 0). */
void *hasel_blob_get_array(hasel_blob_reader *r, size_t *n, size_t size);

#endif
