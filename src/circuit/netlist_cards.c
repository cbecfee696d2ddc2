/* The cards of a driver netlist that haselsim reads rather than passes on (see netlist.h): `.tran`
 * (the run's length and step cap), `.meas` / `.measure` (the names of the measurements ngspice will
 * print), `.param` (which names an override may set) and `*@range` comments (what values it may
 * take). They are looked for where ngspice would find them: the netlist and, recursively, the files
 * it includes and the `.lib` sections it pulls in. Text only: nothing is evaluated here. */
#include "netlist.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../units.h"
#include "fibre_names.h"

#define DECK_DEPTH_MAX 8              /* as the netlist policy (deeper is refused there) */
#define DECK_FILE_MAX (16u << 20)     /* bytes per included file */

/* One logical card: its text (continuations joined), where it came from, and whether it sits at
 * the deck's top level (outside any .subckt and .control block). */
typedef struct {
    const char *text;
    const char *file;
    unsigned line;
    int top;
} card;

typedef int (*card_fn)(void *user, const card *c, hasel_error *err);

typedef struct {
    card_fn fn;
    void *user;
    int depth;
    int control; /* 1: the lines of .control blocks are cards too (what a trusted netlist runs) */
} walker;

static int walk_lines(walker *w, char **lines, const unsigned *file_line, size_t n, size_t first, const char *file,
                      const char *dir, const char *section, hasel_error *err);

/* `.inc` (any spelling ngspice takes by prefix) or `.lib`: 1 and 2; 0 otherwise. */
static int include_kind(const char *word)
{
    if (strncasecmp(word, ".inc", 4) == 0) return 1;
    if (strncasecmp(word, ".lib", 4) == 0) return 2;
    return 0;
}

/* The path (unquoted) and the rest after it. */
static int split_path(const char *rest, char *path, size_t size, const char **tail)
{
    while (isspace((unsigned char)*rest)) ++rest;
    const char *p = rest, *end;
    if (*p == '"' || *p == '\'') {
        const char q = *p++;
        end = strchr(p, q);
        if (end == NULL) return 0;
        *tail = end + 1;
    } else {
        end = p;
        while (*end != '\0' && !isspace((unsigned char)*end)) ++end;
        *tail = end;
    }
    const size_t n = (size_t)(end - p);
    if (n == 0 || n >= size) return 0;
    memcpy(path, p, n);
    path[n] = '\0';
    return 1;
}

static char *dir_of(const char *path)
{
    char *d = strdup(path);
    if (d == NULL) return NULL;
    char *slash = strrchr(d, '/');
    if (slash == NULL) strcpy(d, ".");
    else if (slash == d) d[1] = '\0';
    else *slash = '\0';
    return d;
}

/* Reads a regular file into lines (split in place); what cannot be read is skipped: ngspice, or
 * the netlist policy before it, reports it. */
static char *read_lines(const char *path, char ***lines, size_t *n)
{
    *lines = NULL;
    *n = 0;
    /* Opened without blocking and checked on the descriptor: a FIFO swapped in after a check by
     * name must not hang the read. */
    const int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) return NULL;
    struct stat st;
    FILE *f = NULL;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_size > (off_t)DECK_FILE_MAX || (f = fdopen(fd, "rb")) == NULL) {
        close(fd);
        return NULL;
    }
    char *text = malloc((size_t)st.st_size + 1);
    size_t len = text != NULL ? fread(text, 1, (size_t)st.st_size, f) : 0;
    fclose(f);
    if (text == NULL) return NULL;
    text[len] = '\0';
    size_t count = 1;
    for (size_t i = 0; i < len; ++i) count += text[i] == '\n';
    *lines = malloc(count * sizeof **lines);
    if (*lines == NULL) {
        free(text);
        return NULL;
    }
    char *p = text;
    for (size_t k = 0; k < count; ++k) {
        (*lines)[k] = p;
        char *nl = strchr(p, '\n');
        if (nl == NULL) {
            *n = k + 1;
            break;
        }
        *nl = '\0';
        if (nl > p && nl[-1] == '\r') nl[-1] = '\0';
        p = nl + 1;
        *n = k + 1;
    }
    return text;
}

static int walk_file(walker *w, const char *path, const char *section, hasel_error *err)
{
    if (w->depth >= DECK_DEPTH_MAX) return HASEL_OK;
    char **lines;
    size_t n;
    char *text = read_lines(path, &lines, &n);
    if (text == NULL) return HASEL_OK;
    char *dir = dir_of(path);
    int s = dir != NULL ? HASEL_OK : hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    w->depth++;
    if (s == HASEL_OK) s = walk_lines(w, lines, NULL, n, 0, path, dir, section, err);
    w->depth--;
    free(dir);
    free(lines);
    free(text);
    return s;
}

/* An include card: the file it names, resolved against the including file's folder. */
static int follow(walker *w, int kind, const char *rest, const char *dir, hasel_error *err)
{
    char path[4096], full[8192];
    const char *tail;
    if (!split_path(rest, path, sizeof path, &tail)) return HASEL_OK;
    char section[128] = "";
    if (kind == 2 && sscanf(tail, "%127s", section) != 1) return HASEL_OK; /* a section header */
    if (path[0] == '/') snprintf(full, sizeof full, "%s", path);
    else snprintf(full, sizeof full, "%s/%s", dir, path);
    if (strcmp(strrchr(full, '/') + 1, HASEL_NETLIST_STANDIN) == 0) return HASEL_OK; /* replaced by haselsim */
    return walk_file(w, full, kind == 2 ? section : NULL, err);
}

/* Logical cards of lines[first..n): '+' continuations joined. With section, only the cards
 * between `.lib section` and its `.endl`; without, `.lib NAME` ... `.endl` blocks are skipped
 * (a section is read only where a `.lib file NAME` asks for it). */
static int walk_lines(walker *w, char **lines, const unsigned *file_line, size_t n, size_t first, const char *file,
                      const char *dir, const char *section, hasel_error *err)
{
    int s = HASEL_OK, depth = 0, control = 0, in_section = section == NULL, skip_section = 0;
    char *buf = NULL;
    size_t cap = 0;
    for (size_t i = first; s == HASEL_OK && i < n;) {
        const size_t start = i;
        /* Each line without its inline comments, as ngspice reads it, so that no card function
         * takes a comment's text for the card's (an "@" in a .meas card's comment); comment lines
         * (`*@range`) and include paths whole. */
        const char *first_word = lines[i] + strspn(lines[i], " \t");
        const int whole = *first_word == '*' || include_kind(first_word) != 0;
        size_t len = whole ? strlen(lines[i]) : hasel_netlist_code_length(lines[i]);
        if (len + 1 > cap) {
            char *g = realloc(buf, cap = 2 * len + 64);
            if (g == NULL) {
                s = hasel_error_set(err, HASEL_ENOMEM, "out of memory");
                break;
            }
            buf = g;
        }
        memcpy(buf, lines[i], len);
        buf[len] = '\0';
        for (++i; i < n; ++i) {
            const char *q = lines[i];
            while (*q == ' ' || *q == '\t') ++q;
            if (*q != '+') break;
            const size_t add = whole ? strlen(q + 1) : hasel_netlist_code_length(q + 1), have = strlen(buf);
            if (have + add + 2 > cap) {
                char *g = realloc(buf, cap = 2 * (have + add) + 64);
                if (g == NULL) {
                    s = hasel_error_set(err, HASEL_ENOMEM, "out of memory");
                    break;
                }
                buf = g;
            }
            buf[have] = ' ';
            memcpy(buf + have + 1, q + 1, add);
            buf[have + 1 + add] = '\0';
        }
        if (s != HASEL_OK) break;
        const char *l = buf;
        while (isspace((unsigned char)*l)) ++l;
        char word[32] = "";
        if (*l == '.') {
            size_t k = 0;
            while (l[k] != '\0' && !isspace((unsigned char)l[k]) && k < sizeof word - 1) {
                word[k] = (char)tolower((unsigned char)l[k]);
                ++k;
            }
            word[k] = '\0';
        }
        const char *rest = l + strlen(word);
        const unsigned line = file_line != NULL ? file_line[start] : (unsigned)start + 1;
        if (control) {
            if (strcmp(word, ".endc") == 0) control = 0;
            else if (w->control && *l != '\0') {
                const card c = {l, file, line, 0};
                s = w->fn(w->user, &c, err);
            }
            continue;
        }
        if (strcmp(word, ".control") == 0) {
            control = 1;
            continue;
        }
        if (strcmp(word, ".endl") == 0) {
            if (skip_section) skip_section = 0;
            else if (section != NULL && in_section) in_section = 0;
            continue;
        }
        const int kind = include_kind(word);
        if (kind == 2) {
            char path[4096];
            const char *tail;
            /* `.lib NAME` alone opens a section definition; `.lib file NAME` reads one. */
            if (split_path(rest, path, sizeof path, &tail)) {
                while (isspace((unsigned char)*tail)) ++tail;
                if (*tail == '\0') {
                    if (section != NULL && !in_section && strcasecmp(path, section) == 0) in_section = 1;
                    else if (section == NULL || !in_section) skip_section = 1;
                    continue;
                }
            }
        }
        if (!in_section || skip_section) continue;
        if (kind != 0) {
            s = follow(w, kind, rest, dir, err);
            continue;
        }
        if (strcmp(word, ".subckt") == 0) ++depth;
        else if (strcmp(word, ".ends") == 0 && depth > 0) --depth;
        else if (strcmp(word, ".end") == 0 && depth == 0 && w->depth == 0) break;
        const card c = {l, file, line, depth == 0};
        s = w->fn(w->user, &c, err);
    }
    free(buf);
    return s;
}

/* Every card of the netlist and what it includes, in the order ngspice reads them. */
static int deck_walk_with(const hasel_netlist *nl, card_fn fn, void *user, int control, hasel_error *err)
{
    walker w = {fn, user, 0, control};
    char *dir = dir_of(nl->path);
    if (dir == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    /* Line 0 is the title, whatever it holds. */
    int s = walk_lines(&w, nl->lines, nl->file_line, nl->n_lines, 1, nl->path, dir, NULL, err);
    free(dir);
    return s;
}

static int deck_walk(const hasel_netlist *nl, card_fn fn, void *user, hasel_error *err)
{
    return deck_walk_with(nl, fn, user, 0, err);
}

/* The n-th whitespace-separated word of text into out (0-based, cut to size - 1); 0 if there is none. */
static int word_at(const char *text, size_t n, char *out, size_t size)
{
    const char *p = text;
    for (size_t k = 0;; ++k) {
        while (isspace((unsigned char)*p)) ++p;
        if (*p == '\0') return 0;
        const char *e = p;
        while (*e != '\0' && !isspace((unsigned char)*e)) ++e;
        if (k == n) { /* a word longer than out is cut: callers compare short words */
            size_t len = (size_t)(e - p);
            if (len >= size) len = size - 1;
            memcpy(out, p, len);
            out[len] = '\0';
            return 1;
        }
        p = e;
    }
}

/* ---- .tran ---- */

typedef struct {
    hasel_netlist_tran *t;
} tran_find;

static int tran_value(const card *c, const char *what, const char *text, double *v, hasel_error *err)
{
    int s = hasel_units_parse(text, what, v, err);
    if (s == HASEL_OK && !(*v >= 0.0)) s = hasel_error_set(err, HASEL_ERANGE, "'%s' is negative", text);
    if (s != HASEL_OK)
        hasel_error_prefix(err, "%s:%u: .tran %s (haselsim reads plain numbers here; or give [solver] t_end and max_step)",
                           c->file, c->line, what);
    return s;
}

static int tran_card(void *user, const card *c, hasel_error *err)
{
    hasel_netlist_tran *t = ((tran_find *)user)->t;
    char word[64];
    if (!c->top || !word_at(c->text, 0, word, sizeof word) || strcasecmp(word, ".tran") != 0) return HASEL_OK;
    if (t->present)
        return hasel_error_set(err, HASEL_EINVAL, "%s:%u: a second .tran (the first is at %s:%u): haselsim runs one transient",
                               c->file, c->line, t->file, t->line);
    t->present = 1;
    t->line = c->line;
    snprintf(t->file, sizeof t->file, "%s", c->file);
    static const char *const what[] = {"tstep", "tstop", "tstart", "tmax"};
    double *dest[] = {&t->tstep, &t->tstop, &t->tstart, &t->tmax};
    size_t k = 0;
    for (; k < 4; ++k) {
        char tok[256];
        if (!word_at(c->text, k + 1, tok, sizeof tok)) break;
        if (strcasecmp(tok, "uic") == 0) break;
        if (strlen(tok) >= sizeof tok - 1)
            return hasel_error_set(err, HASEL_EPARSE, "%s:%u: .tran %s: longer than %zu characters", c->file, c->line,
                                   what[k], sizeof tok - 2);
        int s = tran_value(c, what[k], tok, dest[k], err);
        if (s != HASEL_OK) return s;
    }
    if (k < 2) return hasel_error_set(err, HASEL_EPARSE, "%s:%u: .tran needs tstep and tstop", c->file, c->line);
    t->has_tmax = k == 4;
    char tok[16];
    t->uic = word_at(c->text, k + 1, tok, sizeof tok) && strcasecmp(tok, "uic") == 0;
    if (!(t->tstop > 0.0) || !(t->tstep > 0.0))
        return hasel_error_set(err, HASEL_ERANGE, "%s:%u: .tran tstep and tstop must be > 0", c->file, c->line);
    if (t->tstart > 0.0)
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s:%u: .tran tstart = %g s: haselsim needs every point from t = 0 (the fibres' mechanics "
                               "start there); write 0",
                               c->file, c->line, t->tstart);
    if (t->has_tmax && !(t->tmax > 0.0))
        return hasel_error_set(err, HASEL_ERANGE, "%s:%u: .tran tmax must be > 0", c->file, c->line);
    return HASEL_OK;
}

int hasel_netlist_tran_find(const hasel_netlist *nl, hasel_netlist_tran *t, hasel_error *err)
{
    memset(t, 0, sizeof *t);
    tran_find f = {t};
    return deck_walk(nl, tran_card, &f, err);
}

/* ---- .meas ---- */

typedef struct {
    hasel_netlist_measure *m;
    size_t n, cap;
} meas_list;

static int meas_card(void *user, const card *c, hasel_error *err)
{
    meas_list *l = user;
    char word[64], kind[32], name[64];
    if (!word_at(c->text, 0, word, sizeof word)) return HASEL_OK;
    if (strcasecmp(word, ".meas") != 0 && strcasecmp(word, ".measure") != 0) return HASEL_OK;
    if (!word_at(c->text, 1, kind, sizeof kind) || !word_at(c->text, 2, name, sizeof name))
        return hasel_error_set(err, HASEL_EPARSE, "%s:%u: %s needs an analysis and a name", c->file, c->line, word);
    /* Truncated cards that crash ngspice 39 inside the measurement (SIGSEGV, checked): no function
     * after the name, FIND with neither AT nor WHEN, WHEN with no condition. */
    char tok[64], fn[64] = "";
    size_t ntok = 0;
    int at = 0, when_last = 0;
    while (word_at(c->text, ntok, tok, sizeof tok)) {
        if (ntok == 3) snprintf(fn, sizeof fn, "%s", tok);
        if (ntok > 3 && strncasecmp(tok, "at", 2) == 0 && (tok[2] == '\0' || tok[2] == '=')) at = 1;
        when_last = strcasecmp(tok, "when") == 0;
        if (ntok > 3 && when_last) at = 1;
        ++ntok;
    }
    const char *bad = ntok < 4                             ? "nothing to measure after the name"
                      : when_last                           ? "WHEN without a condition"
                      : strcasecmp(fn, "find") == 0 && !at ? "FIND without AT= or WHEN"
                                                            : NULL;
    if (bad != NULL)
        return hasel_error_set(err, HASEL_EPARSE, "%s:%u: %s %s: %s (ngspice 39 crashes on such a card)", c->file, c->line,
                               word, name, bad);
    if (l->n == l->cap) {
        const size_t cap = l->cap ? 2 * l->cap : 16;
        hasel_netlist_measure *g = realloc(l->m, cap * sizeof *g);
        if (g == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
        l->m = g;
        l->cap = cap;
    }
    hasel_netlist_measure *m = &l->m[l->n++];
    memset(m, 0, sizeof *m);
    for (char *p = name; *p; ++p) *p = (char)tolower((unsigned char)*p);
    snprintf(m->name, sizeof m->name, "%s", name);
    m->transient = strcasecmp(kind, "tran") == 0;
    m->line = c->line;
    return HASEL_OK;
}

int hasel_netlist_measures(const hasel_netlist *nl, hasel_netlist_measure **out, size_t *n, hasel_error *err)
{
    meas_list l = {NULL, 0, 0};
    int s = deck_walk(nl, meas_card, &l, err);
    if (s != HASEL_OK) {
        free(l.m);
        l.m = NULL;
        l.n = 0;
    }
    *out = l.m;
    *n = l.n;
    return s;
}

/* ---- device parameters the .meas cards read ---- */

typedef struct {
    char **line;
    size_t n, cap;
} save_list;

static int meas_ref_card(void *user, const card *c, hasel_error *err)
{
    save_list *l = user;
    char word[16];
    if (!word_at(c->text, 0, word, sizeof word)) return HASEL_OK;
    if (strcasecmp(word, ".meas") != 0 && strcasecmp(word, ".measure") != 0) return HASEL_OK;
    for (const char *at = strchr(c->text, '@'); at != NULL; at = strchr(at + 1, '@')) {
        /* @<device>[<parameter>]: the device as ngspice names it (subcircuit paths hold dots) */
        size_t nd = 0, np = 0;
        while (isalnum((unsigned char)at[1 + nd]) || at[1 + nd] == '_' || at[1 + nd] == '.') ++nd;
        if (nd > 0 && at[1 + nd] == '[')
            while (isalnum((unsigned char)at[2 + nd + np]) || at[2 + nd + np] == '_') ++np;
        if (nd == 0 || np == 0 || at[2 + nd + np] != ']' || nd + np > 200)
            return hasel_error_set(err, HASEL_EPARSE,
                                   "%s:%u: %.40s: a device parameter in a .meas card is read as @<device>[<parameter>] "
                                   "(letters, digits, '_' and '.'), which haselsim saves for it",
                                   c->file, c->line, at);
        char card_text[224];
        snprintf(card_text, sizeof card_text, ".save %.*s", (int)(nd + np + 3), at);
        for (char *p = card_text; *p; ++p) *p = (char)tolower((unsigned char)*p);
        int dup = 0;
        for (size_t k = 0; k < l->n && !dup; ++k) dup = strcmp(l->line[k], card_text) == 0;
        if (dup) continue;
        if (l->n == l->cap) {
            const size_t cap = l->cap ? 2 * l->cap : 8;
            char **g = realloc(l->line, cap * sizeof *g);
            if (g == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
            l->line = g;
            l->cap = cap;
        }
        if ((l->line[l->n] = strdup(card_text)) == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
        l->n++;
    }
    return HASEL_OK;
}

int hasel_netlist_meas_saves(const hasel_netlist *nl, char ***lines, size_t *n, hasel_error *err)
{
    save_list l = {NULL, 0, 0};
    int s = deck_walk(nl, meas_ref_card, &l, err);
    if (s != HASEL_OK) {
        for (size_t k = 0; k < l.n; ++k) free(l.line[k]);
        free(l.line);
        l.line = NULL;
        l.n = 0;
    }
    *lines = l.line;
    *n = l.n;
    return s;
}

/* ---- the first card that says something: an option, a directive ---- */

typedef struct {
    const char *want;             /* the option, or the directive */
    int (*says)(const card *c, const char *want);
    char *file;
    size_t size;
    unsigned line;
} card_find;

static int find_card(void *user, const card *c, hasel_error *err)
{
    (void)err;
    card_find *f = user;
    if (f->line == 0 && f->says(c, f->want)) {
        snprintf(f->file, f->size, "%s", c->file);
        f->line = c->line;
    }
    return HASEL_OK;
}

/* The first card of the deck for which says holds: its file and line (*line = 0: none). */
static int first_card(const hasel_netlist *nl, int control, int (*says)(const card *, const char *), const char *want,
                      char *file, size_t size, unsigned *line, hasel_error *err)
{
    card_find f = {want, says, file, size, 0};
    if (size > 0) file[0] = '\0';
    int s = deck_walk_with(nl, find_card, &f, control, err);
    *line = f.line;
    return s;
}

static int sets_option(const card *c, const char *option)
{
    char word[64];
    if (!word_at(c->text, 0, word, sizeof word)) return 0;
    if (strcasecmp(word, ".option") != 0 && strcasecmp(word, ".options") != 0 && strcasecmp(word, ".opt") != 0) return 0;
    const size_t len = strlen(option);
    for (size_t k = 1; word_at(c->text, k, word, sizeof word); ++k)
        if (strncasecmp(word, option, len) == 0 && (word[len] == '\0' || word[len] == '=')) return 1;
    return 0;
}

static int is_directive(const card *c, const char *directive)
{
    char word[64];
    return word_at(c->text, 0, word, sizeof word) && strcasecmp(word, directive) == 0;
}

int hasel_netlist_option_given(const hasel_netlist *nl, const char *option, char *file, size_t size, unsigned *line,
                               hasel_error *err)
{
    return first_card(nl, 0, sets_option, option, file, size, line, err);
}

int hasel_netlist_card_given(const hasel_netlist *nl, const char *directive, char *file, size_t size, unsigned *line,
                             hasel_error *err)
{
    return first_card(nl, 1, is_directive, directive, file, size, line, err);
}

/* ---- parameter overrides ---- */

/* Splits "name=value" tokens; calls each(name, value) with both NUL-terminated in buf. */
static int params_walk(const char *params, int (*each)(void *user, const char *name, double value, hasel_error *err),
                       void *user, hasel_error *err)
{
    const char *p = params;
    while (*p != '\0') {
        while (isspace((unsigned char)*p)) ++p;
        if (*p == '\0') break;
        char tok[128];
        size_t n = strcspn(p, " \t");
        if (n >= sizeof tok) return hasel_error_set(err, HASEL_EINVAL, "'%.40s...': too long", p);
        memcpy(tok, p, n);
        tok[n] = '\0';
        p += n;
        char *eq = strchr(tok, '=');
        if (eq == NULL || eq == tok || eq[1] == '\0')
            return hasel_error_set(err, HASEL_EPARSE, "'%s': expected name=value", tok);
        *eq = '\0';
        const char *name = tok, *value = eq + 1;
        if (!(isalpha((unsigned char)name[0]) || name[0] == '_'))
            return hasel_error_set(err, HASEL_EPARSE, "'%s': a parameter name starts with a letter", name);
        for (const char *c = name; *c; ++c)
            if (!(isalnum((unsigned char)*c) || *c == '_'))
                return hasel_error_set(err, HASEL_EPARSE, "'%s': a parameter name is letters, digits and _", name);
        /* A name given twice: which one wins would be ngspice's business, and a sweep would be
         * wrong without a word. */
        for (const char *q = params; q < p - n; ++q) {
            const size_t len = strlen(name);
            if ((q == params || isspace((unsigned char)q[-1])) && strncasecmp(q, name, len) == 0 && q[len] == '=')
                return hasel_error_set(err, HASEL_EINVAL, "'%s' is given twice", name);
        }
        double v;
        int s = hasel_units_parse(value, name, &v, err); /* finite always: nan and inf are refused there */
        if (s != HASEL_OK) return s;
        if ((s = each(user, name, v, err)) != HASEL_OK) return s;
    }
    return HASEL_OK;
}

static int params_count(void *user, const char *name, double value, hasel_error *err)
{
    (void)name;
    (void)value;
    (void)err;
    ++*(size_t *)user;
    return HASEL_OK;
}

int hasel_netlist_params_check(const char *params, hasel_error *err)
{
    size_t n = 0;
    return params_walk(params, params_count, &n, err);
}

/* What the deck says about one parameter: a top-level .param defines it; `*@range NAME LO HI`
 * bounds it. */
typedef struct {
    const char *name;
    int defined;
    int ranged;
    double lo, hi;
    char file[256];
    unsigned line;
    int status;
} param_find;

static int param_card(void *user, const card *c, hasel_error *err)
{
    param_find *f = user;
    const size_t len = strlen(f->name);
    const char *p = c->text;
    if (strncmp(p, "*@range", 7) == 0 && isspace((unsigned char)p[7])) {
        char name[64], lo[64], hi[64], extra[8];
        const int got = sscanf(p + 7, "%63s %63s %63s %7s", name, lo, hi, extra);
        if (got != 3)
            return hasel_error_set(err, HASEL_EPARSE, "%s:%u: *@range takes a name and two numbers: *@range NAME LO HI",
                                   c->file, c->line);
        if (strcasecmp(name, f->name) != 0) return HASEL_OK;
        double a, b;
        int s = hasel_units_parse(lo, "LO", &a, err);
        if (s == HASEL_OK) s = hasel_units_parse(hi, "HI", &b, err);
        if (s == HASEL_OK && !(a <= b)) s = hasel_error_set(err, HASEL_ERANGE, "LO = %g is above HI = %g", a, b);
        if (s != HASEL_OK) {
            hasel_error_prefix(err, "%s:%u: *@range %s", c->file, c->line, name);
            return s;
        }
        f->ranged = 1;
        f->lo = a;
        f->hi = b;
        snprintf(f->file, sizeof f->file, "%s", c->file);
        f->line = c->line;
        return HASEL_OK;
    }
    if (!c->top || strncasecmp(p, ".param", 6) != 0 || !isspace((unsigned char)p[6])) return HASEL_OK;
    for (const char *q = p + 6; *q != '\0'; ++q) {
        if (strncasecmp(q, f->name, len) != 0 || isalnum((unsigned char)q[-1]) || q[-1] == '_') continue;
        const char *e = q + len;
        while (*e == ' ' || *e == '\t') ++e;
        if (*e == '=') f->defined = 1;
    }
    return HASEL_OK;
}

typedef struct {
    char **lines;
    size_t n;
    const hasel_netlist *nl; /* when set: each name must be a .param of it, within its *@range */
} params_out;

static int params_line(void *user, const char *name, double value, hasel_error *err)
{
    params_out *o = user;
    if (o->nl != NULL) {
        param_find f = {name, 0, 0, 0.0, 0.0, "", 0, 0};
        int s = deck_walk(o->nl, param_card, &f, err);
        if (s != HASEL_OK) return s;
        if (!f.defined)
            return hasel_error_set(err, HASEL_EINVAL,
                                   "%s: no .param %s to override (looked in the netlist, its includes and .lib sections, "
                                   "outside subcircuits)",
                                   o->nl->path, name);
        if (f.ranged && !(value >= f.lo && value <= f.hi))
            return hasel_error_set(err, HASEL_ERANGE, "%s = %g is outside the range [%g, %g] the netlist declares (%s:%u)",
                                   name, value, f.lo, f.hi, f.file, f.line);
    }
    char buf[160];
    snprintf(buf, sizeof buf, ".param %s=%.17g", name, value); /* the parsed number, not the text */
    o->lines[o->n] = strdup(buf);
    if (o->lines[o->n] == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    o->n++;
    return HASEL_OK;
}

int hasel_netlist_params_lines(const hasel_netlist *nl, const char *params, char ***lines, size_t *n, hasel_error *err)
{
    *lines = NULL;
    *n = 0;
    size_t count = 0;
    int s = params_walk(params, params_count, &count, err);
    if (s != HASEL_OK) return s;
    params_out o = {calloc(count + 1, sizeof(char *)), 0, nl};
    if (o.lines == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    s = params_walk(params, params_line, &o, err);
    if (s != HASEL_OK) {
        for (size_t i = 0; i < o.n; ++i) free(o.lines[i]);
        free(o.lines);
        return s;
    }
    *lines = o.lines;
    *n = o.n;
    return HASEL_OK;
}

/* A `.subckt hasel_fibre` (or _slim) card in a file the netlist includes (the netlist's own lines,
 * which hold haselsim's definitions, come with file = nl->path). */
typedef struct {
    const char *top;
    const char *file;
    unsigned line;
} fibre_def;

static int fibre_def_card(void *user, const card *c, hasel_error *err)
{
    (void)err;
    fibre_def *d = user;
    char word[16], name[64];
    if (d->file != NULL || c->file == d->top || sscanf(c->text, "%15s %63s", word, name) != 2 ||
        strcasecmp(word, ".subckt") != 0)
        return HASEL_OK;
    if (strcasecmp(name, HASEL_FIBRE_SUBCKT) == 0 || strcasecmp(name, HASEL_FIBRE_SLIM_SUBCKT) == 0) {
        d->file = c->file;
        d->line = c->line;
    }
    return HASEL_OK;
}

int hasel_netlist_fibre_check(const hasel_netlist *nl, hasel_error *err)
{
    fibre_def d = {nl->path, NULL, 0};
    int s = deck_walk(nl, fibre_def_card, &d, err);
    if (s != HASEL_OK || d.file == NULL) return s;
    return hasel_error_set(err, HASEL_EINVAL,
                           "%s: fibre %s is not haselsim's hasel_fibre (an included file defines a subcircuit of that "
                           "name, e.g. an exported table fibre: include it only in netlists for plain ngspice): %s:%u",
                           nl->path, nl->n_fibres > 0 ? nl->fibres[0].instance : "?", d.file, d.line);
}
