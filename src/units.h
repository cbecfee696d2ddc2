/* Numbers at the edges: SPICE engineering notation ("20u", "7.6k", "80m", "1meg") into SI doubles.
 * Everything inside haselsim is SI; this is the only place that reads human-written numbers. */
#ifndef HASEL_UNITS_H
#define HASEL_UNITS_H

#include <stddef.h>

#include "status.h"

/* Parses text as a finite number with an optional SPICE scale factor (f p n u m k meg g t, case
 * insensitive, "M" alone refused as ambiguous) and an optional unit symbol that is ignored
 * (V A F H s m Pa N J W C Hz rad ohm Ohm S). "name" is used in the error message. */
int hasel_units_parse(const char *text, const char *name, double *value, hasel_error *err);

/* The same, then checks lo <= value <= hi (or lo < value when lo_open). */
int hasel_units_parse_range(const char *text, const char *name, double lo, int lo_open, double hi,
                            double *value, hasel_error *err);

/* The SI prefix (T G M k "" m u n p f; u for micro, as in SPICE) that puts |largest| in [1, 1000),
 * and in *scale the factor to multiply values by: figures choose their axis unit from the data. */
const char *hasel_units_prefix(double largest, double *scale);

/* x in engineering notation, 6 significant digits: "7.9968k", "2.165u", "1.2meg" (SPICE's mega). */
void hasel_units_format(double x, char *buf, size_t size);

#endif
