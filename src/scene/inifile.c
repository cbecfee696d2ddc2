/* INI tables over libinih (see inifile.h). libinih reports only the first failing line number, so
 * the handler records its message once and the loader prefixes file:line. */
#include "inifile.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ini.h>

#include "../units.h"

typedef struct {
    const char *path;
    char dir[HASEL_PATH_MAX];
    const hasel_ini_key *keys;
    size_t nkeys;
    unsigned char *target;
    unsigned char *seen;
    hasel_error *err;
} ini_context;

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

static int handler(void *user, const char *section, const char *name, const char *value)
{
    ini_context *c = user;
    int section_known = 0;
    for (size_t i = 0; i < c->nkeys; ++i) {
        const hasel_ini_key *k = &c->keys[i];
        if (strcmp(k->section, section) != 0) continue;
        section_known = 1;
        if (strcmp(k->name, name) != 0) continue;
        if (c->seen[i]) {
            hasel_error_set(c->err, HASEL_EPARSE, "[%s] %s is given twice", section, name);
            return 0;
        }
        c->seen[i] = 1;
        void *field = c->target + k->offset;
        char label[128];
        snprintf(label, sizeof label, "[%s] %s", section, name);
        int s = HASEL_OK;
        if (k->kind == HASEL_INI_NUMBER) {
            s = hasel_units_parse_range(value, label, k->lo, k->lo_open, k->hi, (double *)field, c->err);
        } else if (k->kind == HASEL_INI_STRING) {
            if (strlen(value) >= k->size)
                s = hasel_error_set(c->err, HASEL_EINVAL, "%s: value longer than %zu characters", label, k->size - 1);
            else
                memcpy(field, value, strlen(value) + 1);
        } else {
            if (value[0] == '\0') s = hasel_error_set(c->err, HASEL_EINVAL, "%s: empty path", label);
            else s = hasel_ini_resolve(c->dir, value, field, k->size, c->err);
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

int hasel_ini_load(const char *path, const hasel_ini_key *keys, size_t nkeys, void *target, unsigned char *seen,
                   hasel_error *err)
{
    unsigned char local_seen[64];
    if (seen == NULL) {
        if (nkeys > sizeof local_seen) return hasel_error_set(err, HASEL_EINTERNAL, "key table too large");
        seen = local_seen;
    }
    memset(seen, 0, nkeys);
    ini_context c = {path, {0}, keys, nkeys, target, seen, err};
    hasel_ini_dirname(path, c.dir, sizeof c.dir);

    hasel_error mine = {0};
    c.err = &mine;
    errno = 0;
    int line = ini_parse(path, handler, &c);
    if (line == -1)
        return hasel_error_set(err, HASEL_ENOENT, "%s: cannot open: %s", path, strerror(errno ? errno : ENOENT));
    if (line == -2) return hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory while reading", path);
    if (line > 0) {
        if (mine.status == HASEL_OK)
            return hasel_error_set(err, HASEL_EPARSE, "%s:%d: malformed line (expected 'key = value' or '[section]')",
                                   path, line);
        return hasel_error_set(err, mine.status, "%s:%d: %s", path, line, mine.message);
    }
    for (size_t i = 0; i < nkeys; ++i)
        if (keys[i].required && !seen[i])
            return hasel_error_set(err, HASEL_EINVAL, "%s: missing key '%s' in [%s]", path, keys[i].name,
                                   keys[i].section);
    return HASEL_OK;
}
