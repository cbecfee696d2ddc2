/* INI tables over libinih (see inifile.h). libinih reports only the first failing line number, so
 * the handler records its message once and the loader prefixes file:line. */
#include "inifile.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include <ini.h>

#include "../units.h"

typedef struct {
    const char *path;
    char dir[HASEL_PATH_MAX];
    const hasel_ini_key *keys;
    size_t nkeys;
    unsigned char *target;
    unsigned *seen; /* line of each key, 0 if absent */
    hasel_error *err;
    const char *text; /* the whole file, checked (see check_text) */
    size_t size, pos;
    int lineno;    /* lines read so far */
    int indented;  /* the line just read starts with a blank: libinih passes it on as a continuation */
    int too_long;  /* the first line that did not fit libinih's line buffer, or 0 */
    int line_max;  /* the longest line that fits */
    int bad_header; /* the first section line with text after its ']', or 0 */
} ini_context;

size_t hasel_utf8_char(const unsigned char *s, size_t n, unsigned long *cp)
{
    if (n == 0) return 0;
    unsigned long c = s[0];
    size_t len = c < 0x80 ? 1 : (c & 0xE0) == 0xC0 ? 2 : (c & 0xF0) == 0xE0 ? 3 : (c & 0xF8) == 0xF0 ? 4 : 0;
    if (len == 0 || len > n) return 0;
    if (len > 1) c &= 0x3Fu >> (len - 1);
    for (size_t i = 1; i < len; ++i) {
        if ((s[i] & 0xC0) != 0x80) return 0;
        c = (c << 6) | (s[i] & 0x3Fu);
    }
    /* Overlong forms, UTF-16 surrogates and values past U+10FFFF are not UTF-8 (RFC 3629). */
    static const unsigned long least[] = {0, 0, 0x80, 0x800, 0x10000};
    if (c < least[len] || (c >= 0xD800 && c <= 0xDFFF) || c > 0x10FFFF) return 0;
    if (cp != NULL) *cp = c;
    return len;
}

int hasel_utf8_printable(unsigned long c)
{
    /* C0 and C1 controls, DEL, the line and paragraph separators, and the bidirectional overrides
     * and isolates (text that displays in another order than it reads). */
    return c >= 0x20 && c != 0x7F && !(c >= 0x80 && c <= 0x9F) && c != 0x2028 && c != 0x2029 &&
           !(c >= 0x202A && c <= 0x202E) && !(c >= 0x2066 && c <= 0x2069) && c != 0xFEFF;
}

size_t hasel_utf8_first_unprintable(const char *s, size_t n)
{
    for (size_t i = 0; i < n;) {
        unsigned long c;
        const size_t len = hasel_utf8_char((const unsigned char *)s + i, n - i, &c);
        if (len == 0 || !hasel_utf8_printable(c)) return i;
        i += len;
    }
    return n;
}

/* The whole file is text haselsim can read as written: no NUL (libinih would stop the line there
 * and read on), UTF-8 only, no control characters but tabs, and LF or CRLF line ends (a lone CR,
 * the old Mac line end, would make the file one line). Names the line at fault. */
static int check_text(const char *path, const char *text, size_t size, hasel_error *err)
{
    const unsigned char *t = (const unsigned char *)text;
    size_t line = 1;
    /* A UTF-8 byte-order mark (libinih skips it) is not a character of the first line. */
    size_t i = size >= 3 && t[0] == 0xEF && t[1] == 0xBB && t[2] == 0xBF ? 3 : 0;
    while (i < size) {
        unsigned long c;
        size_t len = hasel_utf8_char(t + i, size - i, &c);
        if (len == 0)
            return hasel_error_set(err, HASEL_EPARSE, "%s:%zu: byte 0x%02x is not UTF-8 (save the file as UTF-8)", path,
                                   line, t[i]);
        if (c == '\n') ++line;
        else if (c == '\r' && (i + 1 == size || t[i + 1] != '\n'))
            return hasel_error_set(err, HASEL_EPARSE,
                                   "%s:%zu: carriage return without a line feed (save the file with LF or CRLF line ends)",
                                   path, line);
        else if (c == 0)
            return hasel_error_set(err, HASEL_EPARSE, "%s:%zu: NUL byte (not a text file)", path, line);
        else if (c != '\t' && c != '\r' && !hasel_utf8_printable(c))
            return hasel_error_set(err, HASEL_EPARSE, "%s:%zu: control character U+%04lX", path, line, c);
        i += len;
    }
    return HASEL_OK;
}

/* libinih keeps the name between '[' and ']' and drops the rest of the line: only blanks or a
 * comment may follow. */
static int header_has_trailing_text(const char *line)
{
    line += strspn(line, " \t");
    if (*line != '[') return 0;
    const char *close = strchr(line, ']');
    if (close == NULL) return 0; /* libinih refuses it itself */
    const char *p = close + 1 + strspn(close + 1, " \t\r\n");
    return *p != '\0' && *p != ';' && *p != '#';
}

void hasel_ini_dirname(const char *path, char *out, size_t size)
{
    const char *slash = strrchr(path, '/');
    if (slash == NULL) { snprintf(out, size, "."); return; }
    size_t n = (size_t)(slash - path);
    if (n == 0) n = 1; /* "/file" */
    if (n >= size) n = size - 1;
    memcpy(out, path, n);
    out[n] = '\0';
}

int hasel_ini_resolve(const char *dir, const char *path, char *out, size_t size, hasel_error *err)
{
    int n = (path[0] == '/' || dir[0] == '\0') ? snprintf(out, size, "%s", path)
                                                : snprintf(out, size, "%s/%s", dir, path);
    if (n < 0 || (size_t)n >= size) return hasel_error_set(err, HASEL_EINVAL, "path '%s' is too long", path);
    return HASEL_OK;
}

/* "must be >= 0 and <= 10", "must be > 0", "must be > 0 and < 1": the same words as
 * hasel_units_parse_range for a closed finite upper end. */
static int check_range(const hasel_ini_key *k, const char *label, const char *text, double x, hasel_error *err)
{
    int lo_ok = k->lo_open ? x > k->lo : x >= k->lo;
    int hi_ok = k->hi_open ? x < k->hi : x <= k->hi;
    if (lo_ok && hi_ok) return HASEL_OK;
    char lo[64] = "", hi[64] = "";
    if (!isinf(k->lo)) snprintf(lo, sizeof lo, "%s %g", k->lo_open ? ">" : ">=", k->lo);
    if (!isinf(k->hi)) snprintf(hi, sizeof hi, "%s %g", k->hi_open ? "<" : "<=", k->hi);
    return hasel_error_set(err, HASEL_ERANGE, "%s = '%s': must be %s%s%s", label, text, lo,
                           lo[0] && hi[0] ? " and " : "", hi);
}

static int parse_number(const hasel_ini_key *k, const char *label, const char *value, double *out, hasel_error *err)
{
    double x = 0.0;
    int s = hasel_units_parse(value, label, &x, err);
    if (s == HASEL_OK) s = check_range(k, label, value, x, err);
    if (s == HASEL_OK) *out = x;
    return s;
}

static int parse_choice(const hasel_ini_key *k, const char *label, const char *value, int *out, hasel_error *err)
{
    if (k->names == NULL) return hasel_error_set(err, HASEL_EINTERNAL, "%s: no choices in the key table", label);
    size_t n = 0;
    for (; k->names[n] != NULL; ++n)
        if (strcmp(k->names[n], value) == 0) {
            *out = (int)n;
            return HASEL_OK;
        }
    char list[256] = "";
    size_t used = 0;
    for (size_t i = 0; i < n && used < sizeof list; ++i)
        used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", i == 0 ? "" : i + 1 == n ? " or " : ", ",
                                 k->names[i]);
    return hasel_error_set(err, HASEL_EINVAL, "%s = '%s': expected %s", label, value, list);
}

static int parse_switch(const char *label, const char *value, int *out, hasel_error *err)
{
    static const char *const on[] = {"on", "yes", "true", "1"}, *const off[] = {"off", "no", "false", "0"};
    for (size_t i = 0; i < sizeof on / sizeof on[0]; ++i) {
        if (strcasecmp(value, on[i]) == 0) { *out = 1; return HASEL_OK; }
        if (strcasecmp(value, off[i]) == 0) { *out = 0; return HASEL_OK; }
    }
    return hasel_error_set(err, HASEL_EINVAL, "%s = '%s': expected on or off (or yes/no, true/false, 1/0)", label,
                           value);
}

static int parse_integer(const hasel_ini_key *k, const char *label, const char *value, int *out, hasel_error *err)
{
    const char *p = value + (value[0] == '+' || value[0] == '-');
    int digits = *p != '\0';
    for (; *p != '\0'; ++p)
        if (!isdigit((unsigned char)*p)) digits = 0;
    if (!digits) {
        /* 1e7, 20k, 3.0: a number, but not written as a count. Its range first (1e7 for a count of at
         * most 1e6 is too large, whatever its spelling), then the spelling. */
        double x = 0.0;
        hasel_error ignored = {0};
        if (hasel_units_parse(value, label, &x, &ignored) == HASEL_OK && isfinite(x) && x == floor(x)) {
            const int s = check_range(k, label, value, x, err);
            return s != HASEL_OK ? s
                                 : hasel_error_set(err, HASEL_EPARSE, "%s = '%s': a count is written in plain digits (%.0f)",
                                                   label, value, x);
        }
        return hasel_error_set(err, HASEL_EPARSE, "%s = '%s': not a whole number", label, value);
    }
    errno = 0;
    long v = strtol(value, NULL, 10);
    if (errno == ERANGE || v < INT_MIN || v > INT_MAX)
        return hasel_error_set(err, HASEL_ERANGE, "%s = '%s': too large", label, value);
    int s = check_range(k, label, value, (double)v, err);
    if (s == HASEL_OK) *out = (int)v;
    return s;
}

/* A list may go on over indented lines (append = 1); each line holds whole items, and may end in a
 * comma. */
static int parse_list(const hasel_ini_key *k, const char *label, const char *value, unsigned char *target, int append,
                      hasel_error *err)
{
    double *out = (double *)(target + k->offset);
    size_t capacity = k->size / sizeof(double), n = 0;
    if (append) memcpy(&n, target + k->count_offset, sizeof n);
    const char *p = value;
    while (*p == ' ' || *p == '\t') ++p;
    if (*p == '\0') return hasel_error_set(err, HASEL_EINVAL, "%s: empty list", label);
    for (;;) {
        const char *end = strchr(p, ',');
        size_t len = end != NULL ? (size_t)(end - p) : strlen(p);
        if (end != NULL && end[1 + strspn(end + 1, " \t")] == '\0' && len > 0) end = NULL; /* "1, 2," */
        while (len > 0 && isspace((unsigned char)*p)) { ++p; --len; }
        while (len > 0 && isspace((unsigned char)p[len - 1])) --len;
        char item[64], item_label[160];
        snprintf(item_label, sizeof item_label, "%s item %zu", label, n + 1);
        if (len == 0) return hasel_error_set(err, HASEL_EPARSE, "%s = '%s': item %zu is empty", label, value, n + 1);
        if (len >= sizeof item)
            return hasel_error_set(err, HASEL_EPARSE, "%s: '%.*s' is too long for a number", item_label, (int)len, p);
        if (n == capacity)
            return hasel_error_set(err, HASEL_ERANGE, "%s = '%s': more than %zu values", label, value, capacity);
        memcpy(item, p, len);
        item[len] = '\0';
        int s = parse_number(k, item_label, item, &out[n], err);
        if (s != HASEL_OK) return s;
        ++n;
        if (end == NULL) break;
        p = end + 1;
    }
    memcpy(target + k->count_offset, &n, sizeof n);
    return HASEL_OK;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    ini_context *c = user;
    int section_known = 0;
    for (size_t i = 0; i < c->nkeys; ++i) {
        const hasel_ini_key *k = &c->keys[i];
        if (strcmp(k->section, section) != 0) continue;
        section_known = 1;
        if (strcmp(k->name, name) != 0) continue;
        char label[128];
        snprintf(label, sizeof label, "[%s] %s", section, name);
        if (c->seen[i] && c->indented) {
            if (k->kind == HASEL_INI_LIST) return parse_list(k, label, value, c->target, 1, c->err) == HASEL_OK;
            hasel_error_set(c->err, HASEL_EPARSE,
                            "indented line '%s' would continue %s, which takes one line (remove the indentation)",
                            value, label);
            return 0;
        }
        if (c->seen[i]) {
            hasel_error_set(c->err, HASEL_EPARSE, "[%s] %s is given twice", section, name);
            return 0;
        }
        c->seen[i] = c->lineno > 0 ? (unsigned)c->lineno : 1u;
        void *field = c->target + k->offset;
        int s = HASEL_OK;
        switch (k->kind) {
        case HASEL_INI_NUMBER: s = parse_number(k, label, value, (double *)field, c->err); break;
        case HASEL_INI_STRING:
            if (strlen(value) >= k->size)
                s = hasel_error_set(c->err, HASEL_EINVAL, "%s: value longer than %zu characters", label, k->size - 1);
            else
                memcpy(field, value, strlen(value) + 1);
            break;
        case HASEL_INI_PATH:
            if (value[0] == '\0') s = hasel_error_set(c->err, HASEL_EINVAL, "%s: empty path", label);
            else s = hasel_ini_resolve(c->dir, value, field, k->size, c->err);
            break;
        case HASEL_INI_CHOICE: s = parse_choice(k, label, value, (int *)field, c->err); break;
        case HASEL_INI_SWITCH: s = parse_switch(label, value, (int *)field, c->err); break;
        case HASEL_INI_INTEGER: s = parse_integer(k, label, value, (int *)field, c->err); break;
        case HASEL_INI_LIST: s = parse_list(k, label, value, c->target, 0, c->err); break;
        default: s = hasel_error_set(c->err, HASEL_EINTERNAL, "%s: unknown key kind %d", label, k->kind); break;
        }
        return s == HASEL_OK;
    }
    if (section_known)
        hasel_error_set(c->err, HASEL_EPARSE, "unknown key '%s' in [%s]", name, section);
    else if (section[0] == '\0')
        hasel_error_set(c->err, HASEL_EPARSE, "key '%s' outside any [section]", name);
    else
        hasel_error_set(c->err, HASEL_EPARSE, "unknown section [%s]", section);
    return 0;
}

/* fgets over the file in memory for libinih: counts lines, notes indentation, and stops at a line
 * too long for libinih's buffer (which would otherwise go on with the rest of the line as if it
 * were the next) or at a section line with text after its ']'. */
static char *reader(char *str, int num, void *stream)
{
    ini_context *c = stream;
    if (c->too_long || c->bad_header || c->pos >= c->size || num < 2) return NULL;
    const char *start = c->text + c->pos;
    const char *nl = memchr(start, '\n', c->size - c->pos);
    size_t n = nl != NULL ? (size_t)(nl - start) + 1 : c->size - c->pos; /* with its newline */
    ++c->lineno;
    c->line_max = num - 1;
    size_t body = n - (nl != NULL);
    if (body > (size_t)num - 1) {
        c->too_long = c->lineno;
        return NULL;
    }
    size_t copy = n <= (size_t)num - 1 ? n : body; /* a line that fills the buffer exactly leaves only its newline */
    memcpy(str, start, copy);
    str[copy] = '\0';
    c->pos += n;
    if (header_has_trailing_text(str)) {
        c->bad_header = c->lineno;
        return NULL;
    }
    c->indented = str[0] == ' ' || str[0] == '\t';
    return str;
}

/* Reads the regular file path whole (at most HASEL_INI_FILE_MAX bytes) into a new buffer. */
static int read_whole(const char *path, char **text, size_t *size, hasel_error *err)
{
    errno = 0;
    FILE *fp = fopen(path, "rb");
    if (fp == NULL)
        return hasel_error_set(err, HASEL_ENOENT, "%s: cannot open: %s", path, strerror(errno ? errno : ENOENT));
    char *buf = malloc(HASEL_INI_FILE_MAX + 1);
    if (buf == NULL) {
        fclose(fp);
        return hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory while reading", path);
    }
    size_t n = fread(buf, 1, HASEL_INI_FILE_MAX + 1, fp);
    int read_error = ferror(fp) ? (errno ? errno : EIO) : 0;
    fclose(fp);
    if (read_error) {
        free(buf);
        return hasel_error_set(err, HASEL_ENOENT, "%s: cannot read: %s", path, strerror(read_error));
    }
    if (n > HASEL_INI_FILE_MAX) {
        free(buf);
        return hasel_error_set(err, HASEL_EINVAL, "%s: larger than %d bytes", path, HASEL_INI_FILE_MAX);
    }
    buf[n] = '\0';
    *text = buf;
    *size = n;
    return HASEL_OK;
}

int hasel_ini_load(const char *path, const hasel_ini_key *keys, size_t nkeys, void *target, unsigned *seen,
                   hasel_error *err)
{
    unsigned local_seen[64];
    if (seen == NULL) {
        if (nkeys > sizeof local_seen / sizeof local_seen[0])
            return hasel_error_set(err, HASEL_EINTERNAL, "key table too large");
        seen = local_seen;
    }
    memset(seen, 0, nkeys * sizeof *seen);
    ini_context c = {path, {0}, keys, nkeys, target, seen, err, NULL, 0, 0, 0, 0, 0, 0, 0};
    hasel_ini_dirname(path, c.dir, sizeof c.dir);

    hasel_error mine = {0};
    c.err = &mine;
    /* A FIFO or a device would block or never end: every input file is a regular file. */
    struct stat sb;
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode))
        return hasel_error_set(err, HASEL_EINVAL, "%s: not a regular file", path);
    char *text = NULL;
    int s = read_whole(path, &text, &c.size, err);
    if (s != HASEL_OK) return s;
    c.text = text;
    s = check_text(path, text, c.size, err);
    int line = s == HASEL_OK ? ini_parse_stream(reader, &c, handler, &c) : 0;
    free(text);
    if (s != HASEL_OK) return s;
    if (line == -2) return hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory while reading", path);
    if (line > 0) {
        if (mine.status == HASEL_OK)
            return hasel_error_set(err, HASEL_EPARSE, "%s:%d: malformed line (expected 'key = value' or '[section]')",
                                   path, line);
        return hasel_error_set(err, mine.status, "%s:%d: %s", path, line, mine.message);
    }
    if (c.too_long)
        return hasel_error_set(err, HASEL_EPARSE,
                               "%s:%d: line longer than %d characters (a list can go on over indented lines)", path,
                               c.too_long, c.line_max);
    if (c.bad_header)
        return hasel_error_set(err, HASEL_EPARSE, "%s:%d: text after the section's ']' (only a ; or # comment may follow)",
                               path, c.bad_header);
    for (size_t i = 0; i < nkeys; ++i)
        if (keys[i].required && !seen[i])
            return hasel_error_set(err, HASEL_EINVAL, "%s: missing key '%s' in [%s]", path, keys[i].name,
                                   keys[i].section);
    return HASEL_OK;
}
