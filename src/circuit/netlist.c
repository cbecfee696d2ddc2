/* Netlist front end (see netlist.h): a line scanner that knows just enough SPICE to find fibre
 * instances, subcircuit nesting, .control blocks and include lines. It must not evaluate anything
 * (no parameters, no expressions): ngspice does that, and reports its own errors. */
#include "netlist.h"

#include "fibre_names.h"
#include "../name_index.h"
#include "../units.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>


#define NETLIST_MAX_BYTES (16u << 20)

/* The names of its elements and nodes are also in fibre_names.h (the code that finds them). */
const char *const hasel_netlist_fibre_subckt[] = {
    "* haselsim: hasel_fibre with its capacitance from haselsim (replaces " HASEL_NETLIST_STANDIN ")",
    ".subckt hasel_fibre p n c0=100p rleak=1t rdrift=1t cdrift=0",
    "* C(t) in farads is the voltage of node c, set by the bridge's source callback for v.<instance>.vcap.",
    "* No DC value on an external source: ngspice 39 segfaults with one. c0 is the stand-in's, unused here.",
    "Vcap c 0 external",
    "* Charge retention (docs/dynamics.md): Cf is the active layer, p-d; Rdrift injects charge across it",
    "* into the trapped-charge capacitance Cdrift, d-n. cdrift = 0: off (Cdrift 1 F, shorted by Rdoff = 1 mohm).",
    "Cf p d Q='v(c)*v(p,d)'",
    "Rleak p n {rleak}",
    "Rdrift p d {cdrift > 0 ? rdrift : 1e30}",
    "Cdrift d n {cdrift > 0 ? cdrift : 1}",
    "Rdoff d n {cdrift > 0 ? 1e30 : 1m}",
    ".ends hasel_fibre",
    "* haselsim: the same fibre without charge retention (no cdrift, or cdrift=0), what such an instance",
    "* is given: d is n, and ngspice evaluates 3 elements and 1 internal node a fibre, not 6 and 3.",
    ".subckt " HASEL_FIBRE_SLIM_SUBCKT " p n c0=100p rleak=1t rdrift=1t cdrift=0",
    "Vcap c 0 external",
    "Cf p n Q='v(c)*v(p,n)'",
    "Rleak p n {rleak}",
    ".ends " HASEL_FIBRE_SLIM_SUBCKT,
    NULL};

static const char *const fibre_params[] = {"c0", "rleak", "rdrift", "cdrift", NULL};

typedef struct builder {
    hasel_netlist *nl;
    size_t cap_lines, cap_fibres;
    const char *name; /* for messages */
    const char *dir;  /* absolute folder for relative includes */
    hasel_name_index *placed; /* fibre instances so far -> their index (a scan made reading quadratic) */
} builder;

static char *dup_range(const char *s, size_t n)
{
    char *d = malloc(n + 1);
    if (d == NULL) return NULL;
    memcpy(d, s, n);
    d[n] = '\0';
    return d;
}

static void lower(char *s)
{
    for (; *s; ++s) *s = (char)tolower((unsigned char)*s);
}

static int push_line(builder *b, char *owned, unsigned file_line, hasel_error *err)
{
    hasel_netlist *nl = b->nl;
    if (owned == NULL) return hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", b->name);
    if (nl->n_lines == b->cap_lines) {
        size_t cap = b->cap_lines ? 2 * b->cap_lines : 64;
        char **l = realloc(nl->lines, cap * sizeof *l);
        if (l == NULL) {
            free(owned);
            return hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", b->name);
        }
        nl->lines = l;
        unsigned *f = realloc(nl->file_line, cap * sizeof *f);
        if (f == NULL) {
            free(owned);
            return hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", b->name);
        }
        nl->file_line = f;
        b->cap_lines = cap;
    }
    nl->lines[nl->n_lines] = owned;
    nl->file_line[nl->n_lines] = file_line;
    nl->n_lines++;
    return HASEL_OK;
}

/* Takes back the lines pushed since mark. */
static void pop_to(builder *b, size_t mark)
{
    while (b->nl->n_lines > mark) free(b->nl->lines[--b->nl->n_lines]);
}

static int push_subckt(builder *b, hasel_error *err)
{
    for (const char *const *l = hasel_netlist_fibre_subckt; *l != NULL; ++l) {
        int st = push_line(b, strdup(*l), 0, err);
        if (st != HASEL_OK) return st;
    }
    return HASEL_OK;
}

size_t hasel_netlist_code_length(const char *line)
{
    size_t n = strcspn(line, ";");
    const char *slash = strstr(line, "//");
    if (slash != NULL && (size_t)(slash - line) < n) n = (size_t)(slash - line);
    for (size_t k = 0; k < n; ++k)
        if (line[k] == '$' && (k == 0 || isspace((unsigned char)line[k - 1]))) return k;
    return n;
}

/* Splits a logical line into tokens, with "a = b", "a= b" and "a =b" merged into "a=b" and the
 * inline comments ngspice knows (";", " $", "//") cut off. Returns the token count (< max). */
static size_t tokenize(char *line, char **tok, size_t max)
{
    line[hasel_netlist_code_length(line)] = '\0';
    size_t n = 0;
    char *save = NULL;
    for (char *p = strtok_r(line, " \t,", &save); p != NULL && n < max; p = strtok_r(NULL, " \t,", &save))
        tok[n++] = p;
    /* Merge "a" "=" "b" into "a=b": a later token is moved down to follow the previous one's
     * text (tokens lie in order in the buffer, so nothing not yet read is overwritten). */
    size_t m = 0;
    for (size_t i = 0; i < n; ++i) {
        if (m > 0 && (tok[i][0] == '=' || tok[m - 1][strlen(tok[m - 1]) - 1] == '=')) {
            size_t a = strlen(tok[m - 1]);
            memmove(tok[m - 1] + a, tok[i], strlen(tok[i]) + 1);
            continue;
        }
        tok[m++] = tok[i];
    }
    return m;
}

static int is_fibre_param(const char *name, size_t len)
{
    for (const char *const *p = fibre_params; *p != NULL; ++p)
        if (strlen(*p) == len && strncasecmp(*p, name, len) == 0) return 1;
    return 0;
}

/* Whether an instance's parameters ("name=value ...") turn charge retention on: cdrift given as
 * anything but a plain number equal to 0. An expression ({cdrift}) counts as on: nothing is
 * evaluated here, and the full subcircuit is right for any value. */
static int wants_retention(const char *params)
{
    char copy[512];
    snprintf(copy, sizeof copy, "%s", params);
    char *save = NULL;
    for (char *p = strtok_r(copy, " ", &save); p != NULL; p = strtok_r(NULL, " ", &save)) {
        if (strncasecmp(p, "cdrift=", 7) != 0) continue;
        double v = 1.0;
        hasel_error ignored;
        return hasel_units_parse(p + 7, "cdrift", &v, &ignored) != HASEL_OK || v != 0.0;
    }
    return 0;
}

/* A fibre without charge retention gets hasel_fibre_slim: its prepared lines (mark on, the card and
 * its continuations) become one card, the instance with that subcircuit and its parameters. */
static int make_slim(builder *b, size_t mark, char *const *tok, const char *params, hasel_error *err)
{
    const unsigned line = b->nl->file_line[mark];
    const size_t need = strlen(tok[0]) + strlen(tok[1]) + strlen(tok[2]) + strlen(params) + 32;
    char *card = malloc(need);
    if (card == NULL) return hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", b->name);
    snprintf(card, need, "%s %s %s " HASEL_FIBRE_SLIM_SUBCKT "%s%s", tok[0], tok[1], tok[2], *params ? " " : "",
             params);
    pop_to(b, mark);
    return push_line(b, card, line, err);
}

static int add_fibre(builder *b, char *logical, unsigned line, size_t mark, const char *subckt, hasel_error *err)
{
    char *tok[256];
    size_t n = tokenize(logical, tok, 256);
    if (n == 0) return HASEL_OK;
    /* Instance parameters trail the subcircuit name; "params:" may precede them. */
    size_t last = n;
    while (last > 1 && (strchr(tok[last - 1], '=') != NULL || strcasecmp(tok[last - 1], "params:") == 0)) --last;
    if (last < 2 || strcasecmp(tok[last - 1], HASEL_FIBRE_SUBCKT) != 0) return HASEL_OK; /* not a fibre */
    const char *inst = tok[0];
    if (subckt != NULL)
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s:%u: fibre %s is inside .subckt %s: place hasel_fibre instances at top level", b->name,
                               line, inst, subckt);
    size_t nodes = last - 2;
    if (nodes != 2)
        return hasel_error_set(err, HASEL_EPARSE, "%s:%u: %s: hasel_fibre takes two nodes (node+ node-), found %zu",
                               b->name, line, inst, nodes);
    char params[512] = "";
    size_t plen = 0;
    for (size_t i = last; i < n; ++i) {
        if (strcasecmp(tok[i], "params:") == 0) continue;
        const char *eq = strchr(tok[i], '=');
        if (eq == NULL || eq == tok[i] || eq[1] == '\0')
            return hasel_error_set(err, HASEL_EPARSE, "%s:%u: %s: malformed parameter '%s'", b->name, line, inst, tok[i]);
        if (!is_fibre_param(tok[i], (size_t)(eq - tok[i])))
            return hasel_error_set(err, HASEL_EPARSE,
                                   "%s:%u: %s: unknown hasel_fibre parameter '%.*s' (known: c0 rleak rdrift cdrift)",
                                   b->name, line, inst, (int)(eq - tok[i]), tok[i]);
        int w = snprintf(params + plen, sizeof params - plen, "%s%s", plen ? " " : "", tok[i]);
        if (w < 0 || (size_t)w >= sizeof params - plen)
            return hasel_error_set(err, HASEL_EPARSE, "%s:%u: %s: parameters too long", b->name, line, inst);
        plen += (size_t)w;
    }
    hasel_netlist *nl = b->nl;
    const long placed = hasel_name_index_find(b->placed, inst);
    if (placed >= 0)
        return hasel_error_set(err, HASEL_EINVAL, "%s:%u: fibre %s is already placed on line %u", b->name, line, inst,
                               nl->fibres[placed].line);
    if (nl->n_fibres == b->cap_fibres) {
        size_t cap = b->cap_fibres ? 2 * b->cap_fibres : 8;
        hasel_netlist_fibre *f = realloc(nl->fibres, cap * sizeof *f);
        if (f == NULL) return hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", b->name);
        nl->fibres = f;
        b->cap_fibres = cap;
    }
    hasel_netlist_fibre *f = &nl->fibres[nl->n_fibres];
    memset(f, 0, sizeof *f);
    f->line = line;
    f->instance = strdup(inst);
    f->node_p = strdup(tok[1]);
    f->node_n = strdup(tok[2]);
    f->params = strdup(params);
    f->retention = wants_retention(params);
    size_t sl = strlen(inst) + 8;
    f->source = malloc(sl);
    nl->n_fibres++; /* counted now so that free releases whatever was allocated */
    if (!f->instance || !f->node_p || !f->node_n || !f->params || !f->source)
        return hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", b->name);
    if (hasel_name_index_add(b->placed, f->instance, (long)(nl->n_fibres - 1)) != HASEL_OK)
        return hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", b->name);
    snprintf(f->source, sl, "v.%s." HASEL_FIBRE_CAP_SOURCE, inst);
    lower(f->source);
    lower(f->node_p);
    lower(f->node_n);
    return f->retention ? HASEL_OK : make_slim(b, mark, tok, params, err);
}

/* An include line, in any spelling ngspice 39 takes for one (a card starting `.inc` or `.lib`,
 * whatever follows, in any case): drops the stand-in (inserting haselsim's subcircuit once), makes
 * a relative path absolute (ngspice runs in a private folder), leaves a `.lib section` header
 * alone. The file name is read as ngspice reads it: for `.inc`, one quoted or blank-delimited
 * token; for `.lib`, a run between blanks and quotes (ngspice's expand_section_ref), and a `.lib`
 * line with one such run is a section header. */
static int include_line(builder *b, const char *directive, const char *rest, const char *raw, unsigned line,
                        hasel_error *err)
{
    int is_lib = strncmp(directive, ".lib", 4) == 0;
    while (isspace((unsigned char)*rest)) ++rest;
    const char *p = rest, *path;
    size_t plen;
    if (is_lib) {
        while (*p == '"' || *p == '\'' || isspace((unsigned char)*p)) ++p;
        path = p;
        while (*p && *p != '"' && *p != '\'' && !isspace((unsigned char)*p)) ++p;
        plen = (size_t)(p - path);
        while (*p == '"' || *p == '\'' || isspace((unsigned char)*p)) ++p;
        if (plen > 0 && *p == '\0') return push_line(b, strdup(raw), line, err); /* section header */
    } else if (*p == '"' || *p == '\'') {
        char quote = *p++;
        path = p;
        const char *end = strchr(p, quote);
        if (end == NULL) return hasel_error_set(err, HASEL_EPARSE, "%s:%u: unterminated quote in %s", b->name, line, directive);
        plen = (size_t)(end - path);
        p = end + 1;
    } else {
        path = p;
        while (*p && !isspace((unsigned char)*p)) ++p;
        plen = (size_t)(p - path);
    }
    const char *tail = p;
    while (isspace((unsigned char)*tail)) ++tail;
    if (plen == 0) return hasel_error_set(err, HASEL_EPARSE, "%s:%u: %s without a file name", b->name, line, directive);
    const char *base = path;
    for (size_t i = 0; i < plen; ++i)
        if (path[i] == '/') base = path + i + 1;
    size_t blen = plen - (size_t)(base - path);
    if (blen == strlen(HASEL_NETLIST_STANDIN) && strncmp(base, HASEL_NETLIST_STANDIN, blen) == 0) {
        int first = !b->nl->standin_included;
        b->nl->standin_included = 1;
        return first ? push_subckt(b, err) : HASEL_OK;
    }
    if (path[0] == '/') return push_line(b, strdup(raw), line, err);
    size_t need = strlen(directive) + strlen(b->dir) + plen + strlen(tail) + 8;
    char *text = malloc(need);
    if (text == NULL) return hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", b->name);
    snprintf(text, need, "%s \"%s/%.*s\"%s%s", directive, b->dir, (int)plen, path, *tail ? " " : "", tail);
    return push_line(b, text, line, err);
}

static int prepare(builder *b, const char *text, hasel_error *err)
{
    hasel_netlist *nl = b->nl;
    const char *p = text;
    unsigned lineno = 0;
    int depth = 0, in_control = 0, ended = 0;
    char subckt_name[128] = "";
    if (*p == '\0') return hasel_error_set(err, HASEL_EPARSE, "%s: empty netlist", b->name);
    while (*p != '\0' && !ended) {
        /* One logical line: a physical line plus its '+' continuations. */
        const char *start = p;
        const char *eol = strchr(p, '\n');
        size_t len = eol ? (size_t)(eol - p) : strlen(p);
        unsigned first_line = ++lineno;
        p = eol ? eol + 1 : p + len;
        size_t rlen = len;
        while (rlen > 0 && start[rlen - 1] == '\r') --rlen;
        if (first_line == 1) { /* the title line, whatever it holds */
            int st = push_line(b, dup_range(start, rlen), first_line, err);
            if (st != HASEL_OK) return st;
            continue;
        }
        char *logical = dup_range(start, rlen);
        if (logical == NULL) return hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", b->name);
        /* The physical lines go out as written; an include or .end line is taken back below. */
        size_t mark = nl->n_lines;
        int st = push_line(b, dup_range(start, rlen), first_line, err);
        while (st == HASEL_OK && *p != '\0') {
            const char *q = p;
            while (*q == ' ' || *q == '\t') ++q;
            if (*q != '+') break;
            const char *e2 = strchr(p, '\n');
            size_t l2 = e2 ? (size_t)(e2 - p) : strlen(p);
            size_t r2 = l2;
            while (r2 > 0 && p[r2 - 1] == '\r') --r2;
            ++lineno;
            st = push_line(b, dup_range(p, r2), lineno, err);
            if (st != HASEL_OK) break;
            size_t cl = strlen(logical);
            size_t add = r2 - (size_t)(q + 1 - p);
            char *grown = realloc(logical, cl + add + 2);
            if (grown == NULL) {
                st = hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", b->name);
                break;
            }
            logical = grown;
            logical[cl] = ' ';
            memcpy(logical + cl + 1, q + 1, add);
            logical[cl + 1 + add] = '\0';
            p = e2 ? e2 + 1 : p + l2;
        }
        const char *l = logical;
        while (isspace((unsigned char)*l)) ++l;
        char word[32] = "";
        if (st == HASEL_OK && *l == '.') {
            size_t w = 0;
            while (l[w] && !isspace((unsigned char)l[w]) && w < sizeof word - 1) {
                word[w] = (char)tolower((unsigned char)l[w]);
                ++w;
            }
            word[w] = '\0';
            const char *rest = l + w;
            if (in_control) {
                if (strcmp(word, ".endc") == 0) in_control = 0;
            } else if (strcmp(word, ".control") == 0) {
                in_control = 1;
                nl->has_control = 1;
            } else if (strcmp(word, ".subckt") == 0) {
                char name[128] = "";
                if (sscanf(rest, "%127s", name) == 1 &&
                    (strcasecmp(name, HASEL_FIBRE_SUBCKT) == 0 || strcasecmp(name, HASEL_FIBRE_SLIM_SUBCKT) == 0))
                    st = hasel_error_set(err, HASEL_EINVAL,
                                         "%s:%u: the netlist defines %s itself: include %s instead, so that "
                                         "haselsim can replace it",
                                         b->name, first_line, name, HASEL_NETLIST_STANDIN);
                if (depth++ == 0) snprintf(subckt_name, sizeof subckt_name, "%s", name);
            } else if (strcmp(word, ".ends") == 0) {
                if (depth > 0 && --depth == 0) subckt_name[0] = '\0';
            } else if (strncmp(word, ".inc", 4) == 0 || strncmp(word, ".lib", 4) == 0) {
                pop_to(b, mark);
                st = include_line(b, word, rest, logical, first_line, err);
            } else if (strcmp(word, ".end") == 0 && depth == 0) {
                pop_to(b, mark); /* put back once, at the very end */
                ended = 1;
            }
        } else if (st == HASEL_OK && !in_control && (*l == 'x' || *l == 'X')) {
            char *scratch = strdup(l);
            if (scratch == NULL) st = hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", b->name);
            else st = add_fibre(b, scratch, first_line, mark, depth > 0 ? subckt_name : NULL, err);
            free(scratch);
        }
        free(logical);
        if (st != HASEL_OK) return st;
    }
    if (in_control) return hasel_error_set(err, HASEL_EPARSE, "%s: .control block without .endc", b->name);
    if (depth > 0) return hasel_error_set(err, HASEL_EPARSE, "%s: .subckt %s without .ends", b->name, subckt_name);
    if (nl->n_fibres == 0)
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: no fibre: place at least one `X<name> <node+> <node-> hasel_fibre` at top level",
                               b->name);
    int st = HASEL_OK;
    if (!nl->standin_included) st = push_subckt(b, err);
    if (st == HASEL_OK) st = push_line(b, strdup(".end"), 0, err);
    return st;
}

/* dir made absolute against the current directory (the bridge runs ngspice elsewhere). */
static char *absolute_dir(const char *dir)
{
    if (dir != NULL && dir[0] == '/') return strdup(dir);
    char cwd[PATH_MAX];
    if (getcwd(cwd, sizeof cwd) == NULL) return NULL;
    if (dir == NULL || strcmp(dir, ".") == 0) return strdup(cwd);
    size_t n = strlen(cwd) + strlen(dir) + 2;
    char *abs = malloc(n);
    if (abs != NULL) snprintf(abs, n, "%s/%s", cwd, dir);
    return abs;
}

int hasel_netlist_parse(const char *text, const char *name, const char *dir, hasel_netlist **out, hasel_error *err)
{
    if (out == NULL || text == NULL) return hasel_error_set(err, HASEL_EINVAL, "netlist: NULL argument");
    *out = NULL;
    if (name == NULL) name = "netlist";
    char *absdir = absolute_dir(dir);
    if (absdir == NULL)
        return hasel_error_set(err, HASEL_EIO, "%s: cannot resolve the folder %s: %s", name, dir ? dir : ".",
                               strerror(errno));
    hasel_netlist *nl = calloc(1, sizeof *nl);
    if (nl == NULL) {
        free(absdir);
        return hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", name);
    }
    nl->path = strdup(name);
    builder b = {nl, 0, 0, name, absdir, hasel_name_index_alloc(64)};
    int st = nl->path && b.placed ? prepare(&b, text, err) : hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", name);
    hasel_name_index_free(b.placed);
    free(absdir);
    if (st != HASEL_OK) {
        hasel_netlist_free(nl);
        return st;
    }
    *out = nl;
    return HASEL_OK;
}

int hasel_netlist_read(const char *path, hasel_netlist **out, hasel_error *err)
{
    if (out == NULL || path == NULL) return hasel_error_set(err, HASEL_EINVAL, "netlist: NULL argument");
    *out = NULL;
    FILE *f = fopen(path, "rb");
    if (f == NULL)
        return hasel_error_set(err, errno == ENOENT ? HASEL_ENOENT : HASEL_EIO, "%s: cannot open: %s", path,
                               strerror(errno));
    size_t cap = 8192, len = 0;
    char *text = malloc(cap);
    int st = text ? HASEL_OK : hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", path);
    while (st == HASEL_OK) {
        if (len + 1 >= cap) {
            if (cap >= NETLIST_MAX_BYTES) {
                st = hasel_error_set(err, HASEL_EINVAL, "%s: larger than %u bytes", path, NETLIST_MAX_BYTES);
                break;
            }
            char *grown = realloc(text, 2 * cap);
            if (grown == NULL) {
                st = hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", path);
                break;
            }
            text = grown;
            cap *= 2;
        }
        size_t got = fread(text + len, 1, cap - 1 - len, f);
        len += got;
        if (got == 0) {
            if (ferror(f)) st = hasel_error_set(err, HASEL_EIO, "%s: read error", path);
            break;
        }
    }
    fclose(f);
    if (st == HASEL_OK && memchr(text, '\0', len) != NULL)
        st = hasel_error_set(err, HASEL_EPARSE, "%s: not a text file (NUL byte)", path);
    if (st != HASEL_OK) {
        free(text);
        return st;
    }
    text[len] = '\0';
    /* Relative includes resolve against the netlist's folder, as ngspice itself does. */
    char *dir = strdup(path);
    if (dir == NULL) {
        free(text);
        return hasel_error_set(err, HASEL_ENOMEM, "%s: out of memory", path);
    }
    char *slash = strrchr(dir, '/');
    if (slash == NULL) strcpy(dir, ".");
    else if (slash == dir) dir[1] = '\0';
    else *slash = '\0';
    st = hasel_netlist_parse(text, path, dir, out, err);
    free(dir);
    free(text);
    return st;
}

void hasel_netlist_free(hasel_netlist *nl)
{
    if (nl == NULL) return;
    for (size_t i = 0; i < nl->n_lines; ++i) free(nl->lines[i]);
    free(nl->lines);
    free(nl->file_line);
    for (size_t i = 0; i < nl->n_fibres; ++i) {
        free(nl->fibres[i].instance);
        free(nl->fibres[i].source);
        free(nl->fibres[i].node_p);
        free(nl->fibres[i].node_n);
        free(nl->fibres[i].params);
    }
    free(nl->fibres);
    free(nl->path);
    free(nl);
}

long hasel_netlist_fibre_index(const hasel_netlist *nl, const char *source, size_t *hint)
{
    if (nl == NULL || source == NULL || nl->n_fibres == 0) return -1;
    const size_t start = hint != NULL ? *hint + 1 : 0;
    for (size_t k = 0; k < nl->n_fibres; ++k) {
        const size_t i = (start + k) % nl->n_fibres;
        if (strcasecmp(nl->fibres[i].source, source) == 0) {
            if (hint != NULL) *hint = i;
            return (long)i;
        }
    }
    return -1;
}

int hasel_netlist_options_card(const char *options, char *line, size_t size, hasel_error *err)
{
    size_t n = 0;
    for (const char *p = options; *p != '\0'; ++p, ++n) {
        const unsigned char ch = (unsigned char)*p;
        if (!isalnum(ch) && strchr("=.-+_ ", ch) == NULL)
            return hasel_error_set(err, HASEL_EINVAL,
                                   "ngspice options '%s': character %zu ('%c', 0x%02x) is not allowed (letters, "
                                   "digits, '=', '.', '-', '+', '_' and spaces only)",
                                   options, n + 1, isprint(ch) ? ch : '?', ch);
    }
    if (n == 0 || size < 16 || (size_t)snprintf(line, size, ".options %s", options) >= size)
        return hasel_error_set(err, HASEL_EINVAL, "ngspice options '%s': must be 1 to %zu characters", options,
                               size > 10 ? size - 10 : 0);
    return HASEL_OK;
}
