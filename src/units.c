/* SPICE-style number parsing (see units.h). Refuses what a SPICE user could misread: NaN,
 * infinities, trailing junk, and the "M" that SPICE reads as milli but SI readers as mega. */
#include "units.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static const char *const unit_symbols[] = {"V", "A", "F", "H", "s", "m", "Pa", "N", "J", "W",
                                           "C", "Hz", "rad", "ohm", "Ohm", "S", NULL};

static int is_unit(const char *s)
{
    if (*s == '\0') return 1;
    for (const char *const *u = unit_symbols; *u != NULL; ++u)
        if (strcmp(s, *u) == 0) return 1;
    return 0;
}

/* Returns the length of the scale factor at s (0 if none) and its multiplier. */
static size_t scale_factor(const char *s, double *mult)
{
    if (strncasecmp(s, "meg", 3) == 0) { *mult = 1e6; return 3; }
    switch (*s) {
    case 'f': case 'F': *mult = 1e-15; return 1;
    case 'p': case 'P': *mult = 1e-12; return 1;
    case 'n': case 'N': *mult = 1e-9; return 1;
    case 'u': case 'U': *mult = 1e-6; return 1;
    case 'm': case 'M': *mult = 1e-3; return 1;
    case 'k': case 'K': *mult = 1e3; return 1;
    case 'g': case 'G': *mult = 1e9; return 1;
    case 't': case 'T': *mult = 1e12; return 1;
    default: *mult = 1.0; return 0;
    }
}

int hasel_units_parse(const char *text, const char *name, double *value, hasel_error *err)
{
    if (text == NULL) return hasel_error_set(err, HASEL_EINVAL, "%s: missing value", name);
    while (isspace((unsigned char)*text)) ++text;
    /* strtod would accept "nan", "inf" and hex floats; a physical input is none of these. */
    if (!(isdigit((unsigned char)*text) || *text == '.' || *text == '-' || *text == '+'))
        return hasel_error_set(err, HASEL_EPARSE, "%s = '%s': not a number", name, text);
    if (strpbrk(text, "xX") != NULL || strncasecmp(text + (*text == '-' || *text == '+'), "inf", 3) == 0 ||
        strncasecmp(text + (*text == '-' || *text == '+'), "nan", 3) == 0)
        return hasel_error_set(err, HASEL_EPARSE, "%s = '%s': not a finite decimal number", name, text);
    char *end = NULL;
    double x = strtod(text, &end);
    if (end == text) return hasel_error_set(err, HASEL_EPARSE, "%s = '%s': not a number", name, text);

    char rest[32];
    size_t n = strlen(end);
    while (n > 0 && isspace((unsigned char)end[n - 1])) --n;
    if (n >= sizeof rest)
        return hasel_error_set(err, HASEL_EPARSE, "%s = '%s': unexpected text after the number", name, text);
    memcpy(rest, end, n);
    rest[n] = '\0';

    double mult = 1.0;
    const char *unit = rest;
    /* "M" followed by anything but "eg": SPICE reads milli, most readers mega. Ask the user. */
    if (rest[0] == 'M' && strncasecmp(rest, "meg", 3) != 0)
        return hasel_error_set(err, HASEL_EPARSE,
                               "%s = '%s': 'M' is milli in SPICE notation; write 'meg' for mega or 'm' for milli",
                               name, text);
    size_t len = scale_factor(rest, &mult);
    /* A lone upper-case F or N reads as femto/nano in SPICE but as farad/newton to everyone else. */
    if (len == 1 && rest[1] == '\0' && (rest[0] == 'F' || rest[0] == 'N'))
        return hasel_error_set(err, HASEL_EPARSE,
                               "%s = '%s': ambiguous '%c' (SPICE reads %s); write the number alone for SI units",
                               name, text, rest[0], rest[0] == 'F' ? "femto" : "nano");
    unit = rest + len;
    if (!is_unit(unit)) {
        /* "1Pa", "5s": the whole rest may be a unit with no scale factor. */
        if (len > 0 && is_unit(rest) && rest[0] != 'm') {
            mult = 1.0;
        } else {
            return hasel_error_set(err, HASEL_EPARSE, "%s = '%s': unknown suffix '%s'", name, text, rest);
        }
    }
    if (mult != 1.0) {
        /* Re-read "20e-6" rather than computing 20 * 1e-6, so that 20u is the double nearest 2e-5. */
        size_t digits = (size_t)(end - text);
        char buf[96];
        int exp10 = (int)lround(log10(mult));
        if (digits + 8 < sizeof buf && memchr(text, 'e', digits) == NULL && memchr(text, 'E', digits) == NULL) {
            memcpy(buf, text, digits);
            snprintf(buf + digits, sizeof buf - digits, "e%d", exp10);
            x = strtod(buf, NULL);
        } else {
            x *= mult;
        }
    }
    if (!isfinite(x))
        return hasel_error_set(err, HASEL_ERANGE, "%s = '%s': not a finite number", name, text);
    *value = x;
    return HASEL_OK;
}

int hasel_units_parse_range(const char *text, const char *name, double lo, int lo_open, double hi,
                            double *value, hasel_error *err)
{
    double x = 0.0;
    int status = hasel_units_parse(text, name, &x, err);
    if (status != HASEL_OK) return status;
    if ((lo_open ? !(x > lo) : !(x >= lo)) || !(x <= hi))
        return hasel_error_set(err, HASEL_ERANGE, "%s = '%s': must be %s %g and <= %g", name, text,
                               lo_open ? ">" : ">=", lo, hi);
    *value = x;
    return HASEL_OK;
}

/* SPICE's prefixes from 1e-15 to 1e12, the SI symbol for micro spelled 'u' as in SPICE. */
static const struct { double factor; const char *prefix; } prefixes[] = {
    {1e12, "T"}, {1e9, "G"}, {1e6, "M"}, {1e3, "k"}, {1.0, ""}, {1e-3, "m"}, {1e-6, "u"}, {1e-9, "n"}, {1e-12, "p"},
    {1e-15, "f"}};

const char *hasel_units_prefix(double largest, double *scale)
{
    const double a = fabs(largest);
    size_t k = 4; /* no prefix for 0 and non-finite values */
    if (isfinite(a) && a > 0.0) {
        k = sizeof prefixes / sizeof prefixes[0] - 1;
        for (size_t i = 0; i < sizeof prefixes / sizeof prefixes[0]; ++i)
            if (a >= prefixes[i].factor * (1.0 - 1e-12)) {
                k = i;
                break;
            }
    }
    *scale = 1.0 / prefixes[k].factor;
    return prefixes[k].prefix;
}

void hasel_units_format(double x, char *buf, size_t size)
{
    if (fabs(x) < 1e-15) { /* below femto: no prefix (and rounding noise around 0 reads as such) */
        snprintf(buf, size, "%.6g", x);
        return;
    }
    double scale;
    const char *p = hasel_units_prefix(x, &scale);
    /* Text is read back by SPICE readers: mega is "meg" there, not "M" (milli). */
    snprintf(buf, size, "%.6g%s", x * scale, strcmp(p, "M") == 0 ? "meg" : p);
}
