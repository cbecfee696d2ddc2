/* A map from names to indices: how the audit, the co-simulation and the netlist reader find a
 * node, a vector or a fibre instance among thousands (SPICE names ignore case), and the output
 * folder a file among a run's (file names do not). A linear scan per look-up made setting up a
 * circuit quadratic in its fibres (1.6 s of set-up at 1280 fibres on a bus, docs/performance.md,
 * eleventh round). Keys are borrowed: the strings must outlive the index. */
#ifndef HASEL_NAME_INDEX_H
#define HASEL_NAME_INDEX_H

#include <stddef.h>

#include "status.h"

typedef struct hasel_name_index hasel_name_index;

/* Room for about `expected` names before it grows; NULL when out of memory. Names that differ only
 * in (ASCII) case are one name, as strcasecmp has it; with _exact, names are compared byte for byte. */
hasel_name_index *hasel_name_index_alloc(size_t expected);
hasel_name_index *hasel_name_index_alloc_exact(size_t expected);
void hasel_name_index_free(hasel_name_index *x);

/* Adds name -> value (value >= 0). A name already there keeps its first value, as a scan from
 * the front would find it. HASEL_OK, or HASEL_ENOMEM (the index is unchanged). */
int hasel_name_index_add(hasel_name_index *x, const char *name, long value);

/* A case-insensitive index over names[0..n-1], each to its position (the first of equal names
 * wins); NULL when out of memory. */
hasel_name_index *hasel_name_index_of(const char *const *names, size_t n);

/* The value of a name (its first len bytes, or all of it with hasel_name_index_find), -1 if absent. */
long hasel_name_index_find(const hasel_name_index *x, const char *name);
long hasel_name_index_find_n(const hasel_name_index *x, const char *name, size_t len);

#endif
