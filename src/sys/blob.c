/* Byte buffer and checked reader (see blob.h). */
#include "blob.h"

#include <stdlib.h>
#include <string.h>

void hasel_blob_init(hasel_blob *b) { memset(b, 0, sizeof *b); }

void hasel_blob_release(hasel_blob *b)
{
    free(b->data);
    hasel_blob_init(b);
}

void hasel_blob_put(hasel_blob *b, const void *p, size_t n)
{
    if (b->failed || n == 0) return;
    if (b->size + n > b->capacity) {
        size_t cap = b->capacity > 0 ? b->capacity : 4096;
        while (cap < b->size + n) cap *= 2;
        unsigned char *grown = realloc(b->data, cap);
        if (grown == NULL) {
            b->failed = 1;
            return;
        }
        b->data = grown;
        b->capacity = cap;
    }
    memcpy(b->data + b->size, p, n);
    b->size += n;
}

void hasel_blob_put_u64(hasel_blob *b, uint64_t v) { hasel_blob_put(b, &v, sizeof v); }
void hasel_blob_put_f64(hasel_blob *b, double v) { hasel_blob_put(b, &v, sizeof v); }

void hasel_blob_put_str(hasel_blob *b, const char *s)
{
    const size_t n = s != NULL ? strlen(s) : 0;
    hasel_blob_put_u64(b, n);
    hasel_blob_put(b, s, n);
}

void hasel_blob_put_array(hasel_blob *b, const void *p, size_t n, size_t size)
{
    hasel_blob_put_u64(b, n);
    if (n > 0) hasel_blob_put(b, p, n * size);
}

void hasel_blob_reader_init(hasel_blob_reader *r, const void *data, size_t size)
{
    r->p = data;
    r->left = size;
    r->failed = 0;
}

void hasel_blob_get(hasel_blob_reader *r, void *p, size_t n)
{
    if (r->failed || n > r->left) {
        r->failed = 1;
        memset(p, 0, n);
        return;
    }
    memcpy(p, r->p, n);
    r->p += n;
    r->left -= n;
}

uint64_t hasel_blob_get_u64(hasel_blob_reader *r)
{
    uint64_t v;
    hasel_blob_get(r, &v, sizeof v);
    return v;
}

double hasel_blob_get_f64(hasel_blob_reader *r)
{
    double v;
    hasel_blob_get(r, &v, sizeof v);
    return v;
}

/* A count that the remaining bytes can actually hold. */
static size_t get_count(hasel_blob_reader *r, size_t size)
{
    const uint64_t n = hasel_blob_get_u64(r);
    if (r->failed || (size > 0 && n > r->left / size)) {
        r->failed = 1;
        return 0;
    }
    return (size_t)n;
}

void hasel_blob_get_str(hasel_blob_reader *r, char *dst, size_t size)
{
    const size_t n = get_count(r, 1);
    const size_t keep = n < size ? n : size - 1;
    hasel_blob_get(r, dst, keep);
    dst[r->failed ? 0 : keep] = '\0';
    if (!r->failed && n > keep) {
        r->p += n - keep;
        r->left -= n - keep;
    }
}

char *hasel_blob_get_strdup(hasel_blob_reader *r)
{
    const size_t n = get_count(r, 1);
    if (r->failed || n == 0) return NULL;
    char *s = malloc(n + 1);
    if (s == NULL) {
        r->failed = 1;
        return NULL;
    }
    hasel_blob_get(r, s, n);
    s[n] = '\0';
    return s;
}

void *hasel_blob_get_array(hasel_blob_reader *r, size_t *n, size_t size)
{
    *n = get_count(r, size);
    if (r->failed || *n == 0) return NULL;
    void *p = malloc(*n * size);
    if (p == NULL) {
        r->failed = 1;
        *n = 0;
        return NULL;
    }
    hasel_blob_get(r, p, *n * size);
    return p;
}
