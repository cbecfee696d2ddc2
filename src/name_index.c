/* Name index (see name_index.h): open addressing with linear probing over a power-of-two table,
 * kept at most half full; the hash is FNV-1a over the bytes, lower-cased unless the index is exact,
 * so that names differing only in case meet in one slot, and equality is the same ASCII case
 * folding strcasecmp does in the C locale. */
#include "name_index.h"

#include "status.h"

#include <ctype.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

typedef struct slot {
    const char *name; /* NULL: empty */
    size_t len;
    long value;
} slot;

struct hasel_name_index {
    slot *s;
    size_t mask, n;
    int exact; /* 1: case matters */
};

static unsigned fold(int exact, char c) { return exact ? (unsigned char)c : (unsigned)tolower((unsigned char)c); }

static uint64_t hash(int exact, const char *name, size_t len)
{
    uint64_t h = 14695981039346656037u;
    for (size_t i = 0; i < len; ++i) h = (h ^ fold(exact, name[i])) * 1099511628211u;
    return h;
}

static int same(int exact, const slot *s, const char *name, size_t len)
{
    if (s->len != len) return 0;
    if (exact) return memcmp(s->name, name, len) == 0;
    for (size_t i = 0; i < len; ++i)
        if (fold(0, s->name[i]) != fold(0, name[i])) return 0;
    return 1;
}

/* The slot of name, or the empty one where it would go. */
static slot *probe(slot *s, size_t mask, int exact, const char *name, size_t len)
{
    for (size_t i = (size_t)hash(exact, name, len) & mask;; i = (i + 1) & mask)
        if (s[i].name == NULL || same(exact, &s[i], name, len)) return &s[i];
}

static int table_alloc(hasel_name_index *x, size_t slots)
{
    x->s = calloc(slots, sizeof *x->s);
    if (x->s == NULL) return HASEL_ENOMEM;
    x->mask = slots - 1;
    return HASEL_OK;
}

static hasel_name_index *index_alloc(size_t expected, int exact)
{
    hasel_name_index *x = calloc(1, sizeof *x);
    size_t slots = 16;
    while (slots < 2 * expected + 2) slots *= 2;
    if (x == NULL || table_alloc(x, slots) != HASEL_OK) {
        free(x);
        return NULL;
    }
    x->exact = exact;
    return x;
}

hasel_name_index *hasel_name_index_alloc(size_t expected) { return index_alloc(expected, 0); }

hasel_name_index *hasel_name_index_alloc_exact(size_t expected) { return index_alloc(expected, 1); }

void hasel_name_index_free(hasel_name_index *x)
{
    if (x == NULL) return;
    free(x->s);
    free(x);
}

static int grow(hasel_name_index *x)
{
    const hasel_name_index old = *x;
    if (table_alloc(x, 2 * (old.mask + 1)) != HASEL_OK) {
        *x = old;
        return HASEL_ENOMEM;
    }
    for (size_t i = 0; i <= old.mask; ++i)
        if (old.s[i].name != NULL) *probe(x->s, x->mask, x->exact, old.s[i].name, old.s[i].len) = old.s[i];
    free(old.s);
    return HASEL_OK;
}

int hasel_name_index_add(hasel_name_index *x, const char *name, long value)
{
    const size_t len = strlen(name);
    if (2 * (x->n + 1) > x->mask + 1 && grow(x) != HASEL_OK) return HASEL_ENOMEM;
    slot *s = probe(x->s, x->mask, x->exact, name, len);
    if (s->name != NULL) return HASEL_OK;
    *s = (slot){name, len, value};
    ++x->n;
    return HASEL_OK;
}

hasel_name_index *hasel_name_index_of(const char *const *names, size_t n)
{
    hasel_name_index *x = hasel_name_index_alloc(n);
    for (size_t i = 0; x != NULL && i < n; ++i)
        if (hasel_name_index_add(x, names[i], (long)i) != HASEL_OK) {
            hasel_name_index_free(x);
            return NULL;
        }
    return x;
}

long hasel_name_index_find_n(const hasel_name_index *x, const char *name, size_t len)
{
    const slot *s = probe(x->s, x->mask, x->exact, name, len);
    return s->name != NULL ? s->value : -1;
}

long hasel_name_index_find(const hasel_name_index *x, const char *name)
{
    return hasel_name_index_find_n(x, name, strlen(name));
}
