/* The electrical audit (see audit.h): per-element energies from ngspice's solved voltages and
 * currents, with Tellegen's theorem as the completeness check. */
#include "audit.h"

#include "fibre_names.h"
#include "../name_index.h"
#include "../units.h"

#include <ctype.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* A linear combination of saved vectors: how a terminal current is computed at each point. */
typedef struct lin {
    long *idx;
    double *c;
    size_t n, cap;
} lin;

/* The current into an element from one node, within one group of its terminals (a transmission
 * line's two ports are two groups; every other element is one). */
typedef struct slot {
    int node, group;
    int known, rank;
    lin cur;
    long rep[4];      /* ngspice's own current(s) for this slot (sum), if rep_n > 0 */
    double rep_sign[4];
    size_t rep_n;
} slot;

enum { MAX_TERM = 8, MAX_GROUP = 2 };

/* Elements whose current the audit computes from node voltages: a resistor (v1 - v2) / R and a
 * voltage-controlled current source g (v(nc+) - v(nc-)), both as their cards give them. */
enum { LIN_NONE = 0, LIN_RESISTOR, LIN_VCCS };

/* What an accepted point reads and updates of an element (its last power and current, its kind
 * and fibre, its four sums) is the first 64 bytes, one cache line: entries are aligned to it
 * (entries_alloc). Spread over the entry they were two lines an element, at 320 fibres on a bus
 * the audit's largest share of the co-simulation's cache misses (docs/performance.md, tenth round). */
typedef struct entry {
    _Alignas(64) double p_last;
    double i_last;
    uint32_t s0;                 /* its slots in the plan (plan_build) */
    uint16_t ns_plan;
    uint8_t plan_flags;          /* PLAN_* */
    hasel_audit_element e;       /* (its name, from byte 40 on, is in the next line) */
    char *full;                  /* the whole name (e.name may be cut) */
    int nterm;
    int term[MAX_TERM];          /* node index, -1 for ground */
    int tgroup[MAX_TERM];
    char tsuffix[MAX_TERM][12];  /* saved current per terminal: "[id]", "#i1", "" for none */
    int trank[MAX_TERM];         /* XSPICE: how likely the port draws no current (lower: likelier) */
    double tsign[MAX_TERM];      /* sign of that vector as the current into the terminal */
    int ngroups;
    char extra_suffix[12];       /* an implicit terminal at ground (a 3-node BJT's substrate) */
    lin extra;                   /* its current, joined to the group's Kirchhoff sum */
    int hard;                    /* the saved currents agree with the converged voltages */
    int soft;                    /* its saved current only where Kirchhoff leaves no other way (B, F, ...) */
    int linear;                  /* LIN_*: its current is g times a voltage difference, no vector of its own */
    double g;                    /* S: its conductance (R) or transconductance (G) */
    int ctrl[2];                 /* a linear G's control nodes (-1: ground) */
    int zero_ok;                 /* unresolved ports may be taken as drawing no current (A) */
    int excluded;
    slot *s;
    size_t ns;
} entry;

_Static_assert(offsetof(entry, e) + offsetof(hasel_audit_element, name) <= 64,
               "what an accepted point reads and updates of an element is one cache line");

/* n entries, aligned for their first line, zeroed; the first n_old copied from old (freed). */
static entry *entries_alloc(entry *old, size_t n_old, size_t n)
{
    entry *e = aligned_alloc(_Alignof(entry), (n > 0 ? n : 1) * sizeof *e);
    if (e == NULL) return NULL;
    memset(e, 0, (n > 0 ? n : 1) * sizeof *e);
    if (old != NULL) memcpy(e, old, n_old * sizeof *e);
    free(old);
    return e;
}

typedef struct anode {
    char *name;
    long iv;      /* vector index, -1 for ground or an event-driven (digital) node */
    int poisoned; /* an element of unknown terminals touches it: no Kirchhoff sum here */
} anode;

typedef struct model {
    char *name, *type;
    int level;
} model;

/* The per-point plan (plan_build): each audited element's slots and their currents' terms, in the
 * order hasel_audit_accept sums them, in two flat arrays; where an element's slots start is in its
 * entry's first line. Read through the entries, an accepted point touched some eight scattered
 * cache lines per element (the slots, each current's two arrays, the node table), which the fibres'
 * steppers had evicted by the next point (docs/performance.md). The slot is 16 bytes and the
 * element's part 8, in 32-bit indices: half and a quarter of the lines of size_t fields (eleventh
 * round). */
enum { PLAN_EXCLUDED = 1, PLAN_TERM0_GROUND = 2, PLAN_ZERO_OK = 4 };

typedef struct {
    int32_t iv;               /* the slot's node's voltage vector (-1: none) */
    uint32_t t0, nt;          /* its current's terms in the plan */
    uint8_t grounded, first;  /* group 0; the current into the element's first terminal */
} plan_slot;

typedef struct {
    long idx;
    double c;
} plan_term;

struct hasel_audit {
    plan_slot *ps;
    plan_term *pt;
    entry *el;
    size_t n, cap;
    anode *nodes;
    size_t nn, ncap;
    hasel_name_index *node_ix;   /* node name -> its index in nodes */
    hasel_name_index *fibre_ix;  /* fibre instance -> its index in the netlist's fibres (alloc only) */
    size_t *fibre_from, *fibre_el; /* fibre i's elements: fibre_el[fibre_from[i] .. fibre_from[i + 1] - 1] */
    size_t nfibres;
    model *models;
    size_t nm, mcap;
    char *unaudited;
    size_t unaudited_len;
    int indexed;
    size_t npoints;
    double t_first, t_last;
    double worst_sum, worst_scale; /* Tellegen: largest |sum p| and largest sum |p| */
};

const char *hasel_audit_kind_name(int kind)
{
    static const char *const names[] = {"resistor",  "capacitor", "inductor", "source",    "controlled source",
                                        "switch",    "diode",     "fibre capacitor", "bjt", "mosfet",
                                        "jfet",      "transmission line", "code model"};
    return (kind >= 0 && kind <= HASEL_AUDIT_CODE_MODEL) ? names[kind] : "unknown";
}

/* The kind of an element by its first letter; -1 for elements the audit cannot account for. */
static int kind_of(char letter)
{
    switch (letter) {
    case 'r': return HASEL_AUDIT_RESISTOR;
    case 'c': return HASEL_AUDIT_CAPACITOR;
    case 'l': return HASEL_AUDIT_INDUCTOR;
    case 'v':
    case 'i': return HASEL_AUDIT_SOURCE;
    case 'b':
    case 'e':
    case 'f':
    case 'g':
    case 'h': return HASEL_AUDIT_CONTROLLED;
    case 's':
    case 'w': return HASEL_AUDIT_SWITCH;
    case 'd': return HASEL_AUDIT_DIODE;
    case 'q': return HASEL_AUDIT_BJT;
    case 'm': return HASEL_AUDIT_MOSFET;
    case 'j':
    case 'z': return HASEL_AUDIT_JFET;
    case 't':
    case 'o':
    case 'u': return HASEL_AUDIT_LINE;
    case 'a': return HASEL_AUDIT_CODE_MODEL;
    default: return -1;
    }
}

static void lin_free(lin *l)
{
    free(l->idx);
    free(l->c);
    memset(l, 0, sizeof *l);
}

/* dst += f * (vector i); merges a repeated index. */
static int lin_term(lin *dst, long i, double f)
{
    if (i < 0 || f == 0.0) return HASEL_OK;
    for (size_t k = 0; k < dst->n; ++k)
        if (dst->idx[k] == i) {
            dst->c[k] += f;
            return HASEL_OK;
        }
    if (dst->n == dst->cap) {
        size_t cap = dst->cap ? 2 * dst->cap : 4;
        long *idx = realloc(dst->idx, cap * sizeof *idx);
        if (idx == NULL) return HASEL_ENOMEM;
        dst->idx = idx;
        double *c = realloc(dst->c, cap * sizeof *c);
        if (c == NULL) return HASEL_ENOMEM;
        dst->c = c;
        dst->cap = cap;
    }
    dst->idx[dst->n] = i;
    dst->c[dst->n++] = f;
    return HASEL_OK;
}

static int lin_add(lin *dst, const lin *src, double f)
{
    for (size_t k = 0; k < src->n; ++k)
        if (lin_term(dst, src->idx[k], f * src->c[k]) != HASEL_OK) return HASEL_ENOMEM;
    return HASEL_OK;
}

static int is_ground(const char *node) { return strcmp(node, "0") == 0 || strcasecmp(node, "gnd") == 0; }

static char *dup_lower(const char *s, size_t n)
{
    char *d = malloc(n + 1);
    if (d == NULL) return NULL;
    for (size_t i = 0; i < n; ++i) d[i] = (char)tolower((unsigned char)s[i]);
    d[n] = '\0';
    return d;
}

/* The node's index (added if new), -1 for ground, -2 out of memory. */
static int node_id(hasel_audit *a, const char *name)
{
    if (is_ground(name)) return -1;
    const long known = hasel_name_index_find(a->node_ix, name);
    if (known >= 0) return (int)known;
    if (a->nn == a->ncap) {
        size_t cap = a->ncap ? 2 * a->ncap : 32;
        anode *grown = realloc(a->nodes, cap * sizeof *grown);
        if (grown == NULL) return -2;
        a->nodes = grown;
        a->ncap = cap;
    }
    anode *x = &a->nodes[a->nn];
    memset(x, 0, sizeof *x);
    x->name = dup_lower(name, strlen(name));
    if (x->name == NULL) return -2;
    if (hasel_name_index_add(a->node_ix, x->name, (long)a->nn) != HASEL_OK) {
        free(x->name);
        return -2;
    }
    x->iv = -1;
    return (int)a->nn++;
}

/* Which fibre an expanded name "<type>.<instance>.<name>" belongs to, or -1. Sets *port when the
 * element is part of the fibre's variable capacitor: its control source (vcap) and the G/L/B
 * elements ngspice makes of `Cf ... Q=` (gcf, lcf, bcf). An instance name may itself hold dots,
 * so the instance is matched as a whole prefix and the rest must be one plain name (haselsim's
 * fibre subcircuit has no nested instances). */
static long fibre_of(const char *name, const hasel_name_index *fibres, int *port)
{
    *port = 0;
    if (fibres == NULL || name[0] == '\0' || name[1] != '.') return -1;
    const char *dot = strrchr(name, '.'); /* the rest has no dot: the instance ends at the last */
    if (dot == name + 1) return -1;
    const long i = hasel_name_index_find_n(fibres, name + 2, (size_t)(dot - (name + 2)));
    if (i < 0) return -1;
    const char *base = dot + 1;
    *port = strcmp(base, HASEL_FIBRE_CAP_SOURCE) == 0 || strcmp(base, "g" HASEL_FIBRE_CAPACITOR) == 0 ||
            strcmp(base, "l" HASEL_FIBRE_CAPACITOR) == 0 || strcmp(base, "b" HASEL_FIBRE_CAPACITOR) == 0;
    return i;
}

static int add_unaudited(hasel_audit *a, const char *name, hasel_error *err)
{
    size_t n = strlen(name);
    char *grown = realloc(a->unaudited, a->unaudited_len + n + 3);
    if (grown == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    a->unaudited = grown;
    if (a->unaudited_len > 0) {
        memcpy(a->unaudited + a->unaudited_len, ", ", 2);
        a->unaudited_len += 2;
    }
    memcpy(a->unaudited + a->unaudited_len, name, n + 1);
    a->unaudited_len += n;
    return HASEL_OK;
}

/* Splits a card into whitespace-separated tokens in place (at most max). */
static size_t tokens(char *line, char **tok, size_t max)
{
    size_t n = 0;
    for (char *p = line; *p != '\0' && n < max;) {
        while (isspace((unsigned char)*p)) ++p;
        if (*p == '\0') break;
        tok[n++] = p;
        while (*p != '\0' && !isspace((unsigned char)*p)) ++p;
        if (*p != '\0') *p++ = '\0';
    }
    return n;
}

static const model *model_find(const hasel_audit *a, const char *name)
{
    for (size_t i = 0; i < a->nm; ++i)
        if (strcasecmp(a->models[i].name, name) == 0) return &a->models[i];
    return NULL;
}

static int add_model(hasel_audit *a, char **tok, size_t nt, const char *rest, hasel_error *err)
{
    if (nt < 3) return HASEL_OK;
    if (a->nm == a->mcap) {
        size_t cap = a->mcap ? 2 * a->mcap : 16;
        model *grown = realloc(a->models, cap * sizeof *grown);
        if (grown == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
        a->models = grown;
        a->mcap = cap;
    }
    model *m = &a->models[a->nm];
    size_t tl = strcspn(tok[2], "(");
    m->name = dup_lower(tok[1], strlen(tok[1]));
    m->type = dup_lower(tok[2], tl);
    m->level = 1;
    /* "level=8", "level = 49" anywhere in the card */
    for (const char *p = rest; (p = strstr(p, "level")) != NULL; p += 5) {
        const char *q = p + 5;
        while (*q == ' ' || *q == '=') ++q;
        if (q > p + 5 && isdigit((unsigned char)*q)) {
            m->level = atoi(q);
            break;
        }
    }
    if (m->name == NULL || m->type == NULL) {
        free(m->name);
        free(m->type);
        return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    }
    a->nm++;
    return HASEL_OK;
}

/* What ngspice 39 saves for a device (ask parameters that answer in a transient), by model. The
 * lists were read off `display` with `.options savecurrents` for each model family. */
static const char *const *device_currents(const entry *x, const model *m, size_t *n)
{
    static const char *const bjt[] = {"[ic]", "[ib]", "[ie]", "[is]"};
    static const char *const mos[] = {"[id]", "[ig]", "[is]", "[ib]"};
    static const char *const bsim[] = {"[id]"};
    static const char *const jfet[] = {"[id]", "[ig]", "[is]"};
    static const char *const diode[] = {"[id]"};
    *n = 0;
    const char t = x->full[0];
    if (t == 'd') return *n = 1, diode;
    if (m == NULL) return NULL;
    if (t == 'q' && (m->level == 1 || m->level == 4 || m->level == 9)) return *n = 4, bjt;
    if (t == 'j' && (m->level == 1 || m->level == 2)) return *n = 3, jfet;
    if (t == 'm') {
        if (strncmp(m->type, "vdmos", 5) == 0) return *n = 3, jfet; /* drain, gate, source */
        const int l = m->level;
        if (l == 1 || l == 2 || l == 3 || l == 6 || l == 9) return *n = 4, mos;
        if (l == 8 || l == 49 || l == 14 || l == 54) return *n = 1, bsim;
    }
    return NULL;
}

/* ngspice 39 replaces a zero resistance by 1 mohm (checked: the saved current of a 0 ohm resistor is
 * v / 1m); newer ngspice clamps below 1 uohm. Below this the resistor keeps its own saved current. */
#define HASEL_AUDIT_R_MIN 1e-6

/* A card's value token as a plain finite number with a SPICE scale factor ("2.000000000000000e+12",
 * "1k", "10meg"); 0 for an expression, a parameter assignment or anything hasel_units_parse refuses. */
static int plain_number(const char *t, double *v)
{
    hasel_error e = {0};
    return strpbrk(t, "={}()'") == NULL && hasel_units_parse(t, "value", v, &e) == HASEL_OK && isfinite(*v) && *v != 0.0;
}

static int is_a_port_word(const char *t)
{
    return t[0] == '%' || strcmp(t, "[") == 0 || strcmp(t, "]") == 0 || strcasecmp(t, "null") == 0;
}

static int add_element(hasel_audit *a, char *card, hasel_error *err)
{
    char *tok[64];
    size_t nt = tokens(card, tok, 64);
    if (nt < 3) return HASEL_OK; /* not an element card */
    for (char *p = tok[0]; *p; ++p) *p = (char)tolower((unsigned char)*p);
    const char letter = tok[0][0];
    if (letter == 'k') return HASEL_OK; /* coupling of inductors: no branch of its own */
    const int kind = kind_of(letter);
    if (kind < 0) {
        /* Unknown terminals: no Kirchhoff sum at any node it may touch. */
        for (size_t k = 1; k < nt; ++k) {
            int id = node_id(a, tok[k]);
            if (id == -2) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
            if (id >= 0) a->nodes[id].poisoned = 1;
        }
        return add_unaudited(a, tok[0], err);
    }
    if (a->n == a->cap) {
        size_t cap = a->cap ? 2 * a->cap : 32;
        entry *grown = entries_alloc(a->el, a->n, cap);
        if (grown == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
        a->el = grown;
        a->cap = cap;
    }
    entry *x = &a->el[a->n];
    memset(x, 0, sizeof *x);
    x->full = dup_lower(tok[0], strlen(tok[0]));
    if (x->full == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    a->n++;
    snprintf(x->e.name, sizeof x->e.name, "%s", x->full);
    int port;
    x->e.fibre = (int)fibre_of(x->full, a->fibre_ix, &port);
    x->e.kind = port ? HASEL_AUDIT_FIBRE_CAPACITOR : kind;
    x->ngroups = 1;

    /* The node tokens: up to the model name for semiconductors and lossy lines, fixed counts for
     * the others; the control nodes of E, G, S are not terminals (they draw no current). */
    const char *nodes[MAX_TERM];
    size_t nn = 0;
    const model *m = NULL;
    if (letter == 'a') {
        /* A name [%v] n1 [ n2 n3 ] ... model: the last token is the model. */
        /* Ports are ranked for the case where Kirchhoff leaves two of them unknown on one node:
         * code models list inputs before outputs, and a port typed %g, %gd, %h, %hd, %i or %id
         * carries current by its type. */
        int carries = 0;
        for (size_t k = 1; k + 1 < nt && nn < MAX_TERM; ++k) {
            char *t = tok[k];
            if (t[0] == '%') { /* a port type, alone ("%vd") or with its first node ("%vd(f") */
                carries = t[1] == 'g' || t[1] == 'h' || t[1] == 'i';
                char *paren = strchr(t, '(');
                if (paren == NULL) continue;
                t = paren + 1;
            }
            while (*t == '[' || *t == '~' || *t == '(') ++t;
            t[strcspn(t, "[]()")] = '\0';
            if (*t == '\0' || is_a_port_word(t)) continue;
            x->trank[nn] = (int)nn + (carries ? 100 : 0);
            nodes[nn++] = t;
            if (strchr(tok[k], ')') != NULL || (tok[k][0] != '%' && strchr(tok[k], '(') == NULL && strchr(tok[k], '[') == NULL))
                carries = carries && strchr(tok[k], ')') == NULL && tok[k][0] == '%';
        }
        x->zero_ok = 1;
    } else if (strchr("dqmjzou", letter) != NULL) {
        static const char *const letters = "dqmjzou";
        static const size_t fallback[] = {2, 3, 4, 3, 3, 4, 3};
        size_t k = 1;
        while (k < nt && k <= MAX_TERM && (m = model_find(a, tok[k])) == NULL) ++k;
        const size_t want = m != NULL ? k - 1 : fallback[strchr(letters, letter) - letters];
        for (size_t j = 1; j <= want && j < nt; ++j) nodes[nn++] = tok[j];
    } else if (letter == 't') {
        for (size_t j = 1; j <= 4 && j < nt; ++j) nodes[nn++] = tok[j];
    } else {
        nodes[nn++] = tok[1];
        nodes[nn++] = tok[2];
    }
    x->nterm = (int)nn;
    for (size_t j = 0; j < nn; ++j) {
        x->term[j] = node_id(a, nodes[j]);
        if (x->term[j] == -2) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    }

    /* Saved currents per terminal. */
    double value = 0.0;
    if ((letter == 'r' && nt == 4 && plain_number(tok[3], &value) && fabs(value) >= HASEL_AUDIT_R_MIN) ||
        (letter == 'g' && nt == 6 && plain_number(tok[5], &value))) {
        x->linear = letter == 'r' ? LIN_RESISTOR : LIN_VCCS;
        x->g = letter == 'r' ? 1.0 / value : value;
        x->ctrl[0] = x->ctrl[1] = -1;
        for (size_t j = 0; letter == 'g' && j < 2; ++j)
            if ((x->ctrl[j] = node_id(a, tok[3 + j])) == -2) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    } else if (strchr("rclvibefghsw", letter) != NULL && nn == 2) {
        /* B and F: Kirchhoff first (the fibre capacitor's B from its L's branch current), their
         * own current only where the sums leave no way. The R and G the audit cannot compute
         * (tc1, m=, r=, an expression, ...) keep their saved current, exact like a branch's. */
        x->soft = letter == 'b' || letter == 'f';
        x->hard = !x->soft;
        const char *suf = strchr("lveh", letter) != NULL ? "#branch" : letter == 'i' ? "[current]" : "[i]";
        snprintf(x->tsuffix[0], sizeof x->tsuffix[0], "%s", suf);
        snprintf(x->tsuffix[1], sizeof x->tsuffix[1], "%s", suf);
        x->tsign[0] = 1.0;
        x->tsign[1] = -1.0;
    } else if ((letter == 't' || letter == 'o') && nn == 4) {
        /* Two ports, each obeying Kirchhoff on its own: branch currents i1 and i2 are the MNA
         * unknowns of the line's ports (exact), flowing into the + node of each port. */
        x->hard = 1;
        x->ngroups = 2;
        x->tgroup[2] = x->tgroup[3] = 1;
        snprintf(x->tsuffix[0], sizeof x->tsuffix[0], "#i1");
        snprintf(x->tsuffix[1], sizeof x->tsuffix[1], "#i1");
        snprintf(x->tsuffix[2], sizeof x->tsuffix[2], "#i2");
        snprintf(x->tsuffix[3], sizeof x->tsuffix[3], "#i2");
        x->tsign[0] = x->tsign[2] = 1.0;
        x->tsign[1] = x->tsign[3] = -1.0;
    } else {
        size_t nc;
        const char *const *cur = device_currents(x, m, &nc);
        for (size_t j = 0; j < nn && j < nc; ++j) {
            snprintf(x->tsuffix[j], sizeof x->tsuffix[j], "%s", cur[j]);
            x->tsign[j] = 1.0;
        }
        if (letter == 'd') x->tsign[1] = -1.0, snprintf(x->tsuffix[1], sizeof x->tsuffix[1], "[id]");
        if (letter == 'q' && nn == 3 && nc == 4) snprintf(x->extra_suffix, sizeof x->extra_suffix, "[is]");
    }
    return HASEL_OK;
}

/* The per-fibre element lists (hasel_audit_fibre_elements), in element order. */
static int fibre_lists_build(hasel_audit *a)
{
    size_t nf = 0;
    for (size_t k = 0; k < a->n; ++k)
        if (a->el[k].e.fibre >= 0 && (size_t)a->el[k].e.fibre + 1 > nf) nf = (size_t)a->el[k].e.fibre + 1;
    a->fibre_from = calloc(nf + 2, sizeof *a->fibre_from);
    a->fibre_el = malloc((a->n > 0 ? a->n : 1) * sizeof *a->fibre_el);
    if (a->fibre_from == NULL || a->fibre_el == NULL) return HASEL_ENOMEM;
    a->nfibres = nf;
    for (size_t k = 0; k < a->n; ++k)
        if (a->el[k].e.fibre >= 0) ++a->fibre_from[a->el[k].e.fibre + 2];
    for (size_t i = 0; i < nf; ++i) a->fibre_from[i + 2] += a->fibre_from[i + 1];
    for (size_t k = 0; k < a->n; ++k)
        if (a->el[k].e.fibre >= 0) a->fibre_el[a->fibre_from[a->el[k].e.fibre + 1]++] = k;
    return HASEL_OK;
}

size_t hasel_audit_fibre_elements(const hasel_audit *a, long fibre, const size_t **idx)
{
    *idx = NULL;
    if (a == NULL || fibre < 0 || (size_t)fibre >= a->nfibres) return 0;
    *idx = a->fibre_el + a->fibre_from[fibre];
    return a->fibre_from[fibre + 1] - a->fibre_from[fibre];
}

int hasel_audit_alloc(const char *listing, const hasel_netlist *nl, hasel_audit **out, hasel_error *err)
{
    *out = NULL;
    hasel_audit *a = calloc(1, sizeof *a);
    if (a == NULL || (a->node_ix = hasel_name_index_alloc(64)) == NULL ||
        (nl != NULL && (a->fibre_ix = hasel_name_index_alloc(nl->n_fibres)) == NULL)) {
        hasel_audit_free(a);
        return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    }
    int s = HASEL_OK;
    for (size_t i = 0; nl != NULL && s == HASEL_OK && i < nl->n_fibres; ++i)
        s = hasel_name_index_add(a->fibre_ix, nl->fibres[i].instance, (long)i);
    if (s != HASEL_OK) s = hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    /* Cards look like "   95 : rlag ctl ctlf 1k"; the title and analysis lines are skipped, the
     * .model cards read first (an element's node count depends on its model). */
    for (int pass = 0; pass < 2 && s == HASEL_OK; ++pass) {
        for (const char *l = listing; s == HASEL_OK && l != NULL && *l != '\0';) {
            const char *end = strchr(l, '\n');
            size_t len = end ? (size_t)(end - l) : strlen(l);
            char *line = malloc(len + 1);
            if (line == NULL) {
                s = hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
                break;
            }
            memcpy(line, l, len);
            line[len] = '\0';
            l = end ? end + 1 : NULL;
            char *p = line;
            while (isspace((unsigned char)*p)) ++p;
            if (isdigit((unsigned char)*p)) {
                while (isdigit((unsigned char)*p)) ++p;
                while (isspace((unsigned char)*p)) ++p;
                if (*p == ':') {
                    ++p;
                    while (isspace((unsigned char)*p)) ++p;
                    if (pass == 0 && strncasecmp(p, ".model", 6) == 0 && isspace((unsigned char)p[6])) {
                        char *copy = strdup(p), *tok[3];
                        if (copy == NULL) s = hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
                        else s = add_model(a, tok, tokens(copy, tok, 3), p, err);
                        free(copy);
                    } else if (pass == 1 && isalpha((unsigned char)*p)) {
                        s = add_element(a, p, err);
                    }
                }
            }
            free(line);
        }
    }
    if (s == HASEL_OK && a->n == 0) s = hasel_error_set(err, HASEL_EINVAL, "the circuit listing holds no element to audit");
    if (s == HASEL_OK && fibre_lists_build(a) != HASEL_OK) s = hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    hasel_name_index_free(a->fibre_ix); /* (the netlist's names are not the audit's to keep) */
    a->fibre_ix = NULL;
    if (s != HASEL_OK) {
        hasel_audit_free(a);
        return s;
    }
    *out = a;
    return HASEL_OK;
}

static void entry_free(entry *x)
{
    for (size_t k = 0; k < x->ns; ++k) lin_free(&x->s[k].cur);
    free(x->s);
    lin_free(&x->extra);
    free(x->full);
}

void hasel_audit_free(hasel_audit *a)
{
    if (a == NULL) return;
    for (size_t k = 0; k < a->n; ++k) entry_free(&a->el[k]);
    for (size_t k = 0; k < a->nn; ++k) free(a->nodes[k].name);
    for (size_t k = 0; k < a->nm; ++k) {
        free(a->models[k].name);
        free(a->models[k].type);
    }
    free(a->el);
    free(a->nodes);
    free(a->models);
    free(a->unaudited);
    free(a->ps);
    free(a->pt);
    free(a->fibre_from);
    free(a->fibre_el);
    hasel_name_index_free(a->node_ix);
    hasel_name_index_free(a->fibre_ix);
    free(a);
}

int hasel_audit_answers(const hasel_audit *a, const char *device, const char *param)
{
    for (size_t k = 0; a != NULL && k < a->n; ++k) {
        const entry *x = &a->el[k];
        if (strcasecmp(x->full, device) != 0) continue;
        const char t = x->full[0];
        if (strchr("rclgbfswveh", t) != NULL) return strcasecmp(param, "i") == 0;
        if (t == 'i') return strcasecmp(param, "current") == 0;
        char want[48];
        if (snprintf(want, sizeof want, "[%s]", param) >= (int)sizeof want) return 0;
        for (int j = 0; j < x->nterm; ++j)
            if (strcasecmp(x->tsuffix[j], want) == 0) return 1;
        return strcasecmp(x->extra_suffix, want) == 0;
    }
    return 0;
}

const char *hasel_audit_savecurrents_unsafe(const hasel_audit *a)
{
    for (size_t k = 0; a != NULL && k < a->n; ++k) {
        const entry *x = &a->el[k];
        const char t = x->full[0];
        if (t != 'm' && t != 'q' && t != 'j') continue;
        size_t have = x->extra_suffix[0] != '\0';
        for (int j = 0; j < x->nterm; ++j) have += x->tsuffix[j][0] != '\0';
        if (have < (t == 'j' ? 3u : 4u)) return x->full;
    }
    return NULL;
}


/* "@<name><suffix>" for a device parameter, "<name><suffix>" for a branch (find_current's form). */
static char *current_name(const char *name, const char *suffix)
{
    const size_t len = strlen(name) + strlen(suffix) + 2;
    char *s = malloc(len);
    if (s != NULL) snprintf(s, len, "%s%s%s", suffix[0] == '[' ? "@" : "", name, suffix);
    return s;
}

/* The vector current_name gives, -1 if absent. */
static long find_current(const hasel_name_index *names, const char *name, const char *suffix)
{
    char *want = current_name(name, suffix);
    if (want == NULL) return -1;
    long i = hasel_name_index_find(names, want);
    free(want);
    return i;
}

static long node_iv(const hasel_audit *a, int node) { return node < 0 ? -1 : a->nodes[node].iv; }

/* A linear element's slots, known from the start: the current into it from its first terminal is
 * g (v1 - v2) for a resistor, g (v(nc+) - v(nc-)) for a VCCS (ngspice's sign, checked against its
 * own @g[i]), and minus that from the second. */
static int linear_slots(const hasel_audit *a, entry *x)
{
    const int c0 = x->linear == LIN_RESISTOR ? x->term[0] : x->ctrl[0];
    const int c1 = x->linear == LIN_RESISTOR ? x->term[1] : x->ctrl[1];
    for (size_t k = 0; k < x->ns; ++k) {
        slot *sl = &x->s[k];
        for (int j = 0; j < 2; ++j) {
            if (x->term[j] != sl->node) continue;
            const double f = j == 0 ? x->g : -x->g;
            if (lin_term(&sl->cur, node_iv(a, c0), f) != HASEL_OK || lin_term(&sl->cur, node_iv(a, c1), -f) != HASEL_OK)
                return HASEL_ENOMEM;
        }
        sl->known = 1;
    }
    return HASEL_OK;
}

/* Builds the element's slots: one per (terminal group, non-ground node). */
static int make_slots(const hasel_audit *a, entry *x, const hasel_name_index *names)
{
    x->s = calloc((size_t)x->nterm + 1, sizeof *x->s);
    if (x->s == NULL) return HASEL_ENOMEM;
    x->ns = 0;
    for (int j = 0; j < x->nterm; ++j) {
        if (x->term[j] < 0) continue;
        size_t k = 0;
        while (k < x->ns && !(x->s[k].node == x->term[j] && x->s[k].group == x->tgroup[j])) ++k;
        slot *sl = &x->s[k];
        if (k == x->ns) {
            sl->node = x->term[j];
            sl->group = x->tgroup[j];
            sl->rep_n = 0;
            sl->rank = x->trank[j];
            x->ns++;
        }
        long v = x->tsuffix[j][0] != '\0' ? find_current(names, x->full, x->tsuffix[j]) : -1;
        if (v < 0 || sl->rep_n == (size_t)-1) {
            sl->rep_n = (size_t)-1; /* a terminal here without a saved current */
        } else if (sl->rep_n < 4) {
            sl->rep[sl->rep_n] = v;
            sl->rep_sign[sl->rep_n++] = x->tsign[j];
        }
    }
    for (size_t k = 0; k < x->ns; ++k)
        if (x->s[k].rep_n == (size_t)-1) x->s[k].rep_n = 0;
    if (x->extra_suffix[0] != '\0') lin_term(&x->extra, find_current(names, x->full, x->extra_suffix), 1.0);
    return x->linear != LIN_NONE ? linear_slots(a, x) : HASEL_OK;
}

static int slot_fill_reported(slot *sl)
{
    for (size_t r = 0; r < sl->rep_n; ++r)
        if (lin_term(&sl->cur, sl->rep[r], sl->rep_sign[r]) != HASEL_OK) return HASEL_ENOMEM;
    sl->known = 1;
    return HASEL_OK;
}

/* Whether group g of x has a terminal at ground (then its own Kirchhoff sum is not usable:
 * the ground current is not known). */
static int group_grounded(const entry *x, int g)
{
    for (int j = 0; j < x->nterm; ++j)
        if (x->tgroup[j] == g && x->term[j] < 0) return 1;
    return 0;
}

/* The slots at each node, in element order (the order the sums below take them in): node nd's are
 * at[from[nd]] to at[from[nd + 1] - 1]. A scan of every element per node made the set-up
 * quadratic in the circuit's size. */
typedef struct incidence {
    size_t *from;
    slot **at;
} incidence;

static int incidence_build(const hasel_audit *a, incidence *in)
{
    size_t total = 0;
    in->from = calloc(a->nn + 2, sizeof *in->from);
    for (size_t k = 0; in->from != NULL && k < a->n; ++k)
        for (size_t q = 0; !a->el[k].excluded && q < a->el[k].ns; ++q) ++in->from[a->el[k].s[q].node + 2], ++total;
    in->at = malloc((total > 0 ? total : 1) * sizeof *in->at);
    if (in->from == NULL || in->at == NULL) return HASEL_ENOMEM;
    for (size_t nd = 0; nd < a->nn; ++nd) in->from[nd + 2] += in->from[nd + 1];
    for (size_t k = 0; k < a->n; ++k)
        for (size_t q = 0; !a->el[k].excluded && q < a->el[k].ns; ++q)
            in->at[in->from[a->el[k].s[q].node + 1]++] = &a->el[k].s[q];
    return HASEL_OK;
}

/* One pass of Kirchhoff's law over the nodes: a node with one unknown current gets it. */
static int node_sums(const hasel_audit *a, const incidence *in, int *progress)
{
    for (size_t nd = 0; nd < a->nn; ++nd) {
        if (a->nodes[nd].poisoned) continue;
        slot *unknown = NULL;
        size_t nu = 0;
        for (size_t i = in->from[nd]; i < in->from[nd + 1] && nu < 2; ++i)
            if (!in->at[i]->known) unknown = in->at[i], ++nu;
        if (nu != 1) continue;
        for (size_t i = in->from[nd]; i < in->from[nd + 1]; ++i)
            if (in->at[i] != unknown && lin_add(&unknown->cur, &in->at[i]->cur, -1.0) != HASEL_OK) return HASEL_ENOMEM;
        unknown->known = 1;
        *progress = 1;
    }
    return HASEL_OK;
}

/* Kirchhoff's current law fills the terminal currents ngspice gives not at all (lines, code
 * models, MESFETs, some MOSFET levels) or only at the last Newton iterate (diodes, transistors:
 * through an exponential the iterate's current can be kilowatts off at a 10 kV rectifier): at a
 * node where every other current is known, and over a device whose other terminals are known.
 * Exact currents (branch unknowns, linear elements) are used first; a device's own reported
 * current only where the sums leave no other way, one terminal at a time; an XSPICE port that
 * is still unresolved then is an input that draws no current. Elements left with an unknown
 * terminal are left out and named in unaudited; Tellegen's check shows any remaining error. */
static int resolve_with(hasel_audit *a, incidence *in, hasel_error *err)
{
    if (incidence_build(a, in) != HASEL_OK) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    for (;;) {
        int progress = 0;
        if (node_sums(a, in, &progress) != HASEL_OK)
            return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
        /* device sums */
        for (size_t k = 0; k < a->n; ++k) {
            entry *x = &a->el[k];
            if (x->excluded || x->zero_ok) continue;
            for (int g = 0; g < x->ngroups; ++g) {
                if (group_grounded(x, g)) continue;
                slot *unknown = NULL;
                size_t nu = 0;
                for (size_t q = 0; q < x->ns; ++q)
                    if (x->s[q].group == g && !x->s[q].known) unknown = &x->s[q], ++nu;
                if (nu != 1) continue;
                int st = g == 0 ? lin_add(&unknown->cur, &x->extra, -1.0) : HASEL_OK;
                for (size_t q = 0; q < x->ns && st == HASEL_OK; ++q)
                    if (x->s[q].group == g && &x->s[q] != unknown) st = lin_add(&unknown->cur, &x->s[q].cur, -1.0);
                if (st != HASEL_OK) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
                unknown->known = 1;
                progress = 1;
            }
        }
        if (progress) continue;
        /* stuck: one reported current (a B's or an F's before a semiconductor's, whose iterate
         * current is the one to avoid), then the code-model port likeliest to be an input */
        for (size_t k = 0; k < 2 * a->n && !progress; ++k) {
            entry *x = &a->el[k % a->n];
            if ((k < a->n) != (x->soft != 0)) continue;
            for (size_t q = 0; q < x->ns && !progress && !x->excluded; ++q) {
                slot *sl = &x->s[q];
                if (sl->known || sl->rep_n == 0) continue;
                if (slot_fill_reported(sl) != HASEL_OK)
                    return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
                progress = 1;
            }
        }
        slot *input = NULL;
        for (size_t k = 0; k < a->n && !progress; ++k) {
            entry *x = &a->el[k];
            for (size_t q = 0; q < x->ns && x->zero_ok && !x->excluded; ++q)
                if (!x->s[q].known && (input == NULL || x->s[q].rank < input->rank)) input = &x->s[q];
        }
        if (input != NULL) input->known = progress = 1;
        if (!progress) break;
    }
    for (size_t k = 0; k < a->n; ++k) {
        entry *x = &a->el[k];
        for (size_t q = 0; q < x->ns && !x->excluded; ++q)
            if (!x->s[q].known) {
                x->excluded = 1;
                if (add_unaudited(a, x->full, err) != HASEL_OK) return HASEL_ENOMEM;
            }
    }
    return HASEL_OK;
}

static int resolve(hasel_audit *a, hasel_error *err)
{
    incidence in = {NULL, NULL};
    const int s = resolve_with(a, &in, err);
    free(in.from);
    free(in.at);
    return s;
}

static int plan_build(hasel_audit *a)
{
    size_t ns = 0, nt = 0;
    free(a->ps);
    free(a->pt);
    a->ps = NULL;
    a->pt = NULL;
    for (size_t k = 0; k < a->n; ++k)
        for (size_t q = 0; !a->el[k].excluded && q < a->el[k].ns; ++q) ++ns, nt += a->el[k].s[q].cur.n;
    if (ns > UINT32_MAX || nt > UINT32_MAX) return HASEL_ENOMEM; /* (the plan's 32-bit indices) */
    a->ps = malloc((ns > 0 ? ns : 1) * sizeof *a->ps);
    a->pt = malloc((nt > 0 ? nt : 1) * sizeof *a->pt);
    if (a->ps == NULL || a->pt == NULL) return HASEL_ENOMEM;
    ns = nt = 0;
    for (size_t k = 0; k < a->n; ++k) {
        entry *x = &a->el[k];
        x->s0 = (uint32_t)ns;
        x->plan_flags = (uint8_t)((x->excluded ? PLAN_EXCLUDED : 0) | (x->term[0] < 0 ? PLAN_TERM0_GROUND : 0) |
                                  (x->zero_ok ? PLAN_ZERO_OK : 0));
        for (size_t q = 0; !x->excluded && q < x->ns; ++q) {
            const slot *sl = &x->s[q];
            a->ps[ns++] = (plan_slot){(int32_t)a->nodes[sl->node].iv, (uint32_t)nt, (uint32_t)sl->cur.n, sl->group == 0,
                                      x->term[0] >= 0 && sl->node == x->term[0] && sl->group == 0};
            for (size_t m = 0; m < sl->cur.n; ++m) a->pt[nt++] = (plan_term){sl->cur.idx[m], sl->cur.c[m]};
        }
        x->ns_plan = (uint16_t)(ns - x->s0);
    }
    return HASEL_OK;
}

/* Slots and their currents from the vector names (hasel_audit_index without the plan). */
static int index_with(hasel_audit *a, const hasel_name_index *names, hasel_error *err)
{
    for (size_t i = 0; i < a->nn; ++i) a->nodes[i].iv = hasel_name_index_find(names, a->nodes[i].name);
    for (size_t k = 0; k < a->n; ++k) {
        entry *x = &a->el[k];
        for (int j = 0; j < x->nterm; ++j) {
            if (x->term[j] < 0 || a->nodes[x->term[j]].iv >= 0) continue;
            if (x->zero_ok) { /* an event-driven (digital) port: no analog power */
                x->term[j] = -1;
                continue;
            }
            return hasel_error_set(err, HASEL_EINTERNAL, "audit: no voltage vector for node '%s' of %s",
                                   a->nodes[x->term[j]].name, x->full);
        }
        for (int j = 0; x->linear == LIN_VCCS && j < 2; ++j)
            if (x->ctrl[j] >= 0 && a->nodes[x->ctrl[j]].iv < 0)
                return hasel_error_set(err, HASEL_EINTERNAL, "audit: no voltage vector for control node '%s' of %s",
                                       a->nodes[x->ctrl[j]].name, x->full);
        if (make_slots(a, x, names) != HASEL_OK) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
        if (!x->hard) continue;
        for (size_t q = 0; q < x->ns; ++q) {
            if (x->s[q].rep_n == 0)
                return hasel_error_set(err, HASEL_EINVAL,
                                       "audit: the current of %s is not saved (the circuit must be loaded with the "
                                       "audit's .save cards, hasel_audit_save_lines)",
                                       x->full);
            if (slot_fill_reported(&x->s[q]) != HASEL_OK)
                return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
        }
    }
    return resolve(a, err);
}

static int index_names(hasel_audit *a, const char *const *names, size_t n, hasel_error *err)
{
    hasel_name_index *ix = hasel_name_index_of(names, n);
    if (ix == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    const int s = index_with(a, ix, err);
    hasel_name_index_free(ix);
    return s;
}

int hasel_audit_index(hasel_audit *a, const char *const *names, size_t n, hasel_error *err)
{
    int s = index_names(a, names, n, err);
    if (s != HASEL_OK) return s;
    if (plan_build(a) != HASEL_OK) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    a->indexed = 1;
    return HASEL_OK;
}

/* The audit as it was before hasel_audit_index (save lines' trial run). */
static void index_undo(hasel_audit *a, size_t unaudited_len)
{
    for (size_t k = 0; k < a->n; ++k) {
        entry *x = &a->el[k];
        for (size_t q = 0; q < x->ns; ++q) lin_free(&x->s[q].cur);
        free(x->s);
        x->s = NULL;
        x->ns = 0;
        lin_free(&x->extra);
        x->excluded = 0;
    }
    for (size_t i = 0; i < a->nn; ++i) a->nodes[i].iv = -1;
    a->unaudited_len = unaudited_len;
    if (a->unaudited != NULL) a->unaudited[unaudited_len] = '\0';
}

/* Appends a vector to a growing list of .save cards, 16 a card. */
static int save_add(char ***lines, size_t *n, size_t *in_line, const char *vector)
{
    if (*in_line == 0 || *in_line >= 16) {
        char **grown = realloc(*lines, (*n + 1) * sizeof *grown);
        if (grown == NULL) return HASEL_ENOMEM;
        *lines = grown;
        if (((*lines)[*n] = strdup(".save")) == NULL) return HASEL_ENOMEM;
        ++*n;
        *in_line = 0;
    }
    char *l = (*lines)[*n - 1];
    const size_t len = strlen(l), add = strlen(vector) + 2;
    char *grown = realloc(l, len + add);
    if (grown == NULL) return HASEL_ENOMEM;
    snprintf(grown + len, add, " %s", vector);
    (*lines)[*n - 1] = grown;
    ++*in_line;
    return HASEL_OK;
}

/* A trial index over the names a load with every current saved would give (every node, every
 * current device_currents and the branches name): the device currents the resolved sums then use
 * are the ones to save, since the real index, on the names of that .save list, takes the same
 * steps (the same topology, the same order). */
int hasel_audit_save_lines(hasel_audit *a, char ***lines, size_t *n, hasel_error *err)
{
    *lines = NULL;
    *n = 0;
    if (a->indexed) return hasel_error_set(err, HASEL_EINVAL, "audit: the save list is made before the run's index");
    size_t cap = a->nn;
    for (size_t k = 0; k < a->n; ++k) {
        for (int j = 0; j < a->el[k].nterm; ++j) cap += a->el[k].tsuffix[j][0] != '\0';
        cap += a->el[k].extra_suffix[0] != '\0';
    }
    char **names = calloc(cap > 0 ? cap : 1, sizeof *names);
    char *used = calloc(cap > 0 ? cap : 1, 1);
    size_t nv = 0;
    int s = names != NULL && used != NULL ? HASEL_OK : HASEL_ENOMEM;
    for (size_t i = 0; s == HASEL_OK && i < a->nn; ++i)
        if ((names[nv++] = strdup(a->nodes[i].name)) == NULL) s = HASEL_ENOMEM;
    for (size_t k = 0; s == HASEL_OK && k < a->n; ++k) {
        const entry *x = &a->el[k];
        for (int j = 0; s == HASEL_OK && j <= x->nterm; ++j) {
            const char *suf = j < x->nterm ? x->tsuffix[j] : x->extra_suffix;
            if (suf[0] != '\0' && (names[nv++] = current_name(x->full, suf)) == NULL) s = HASEL_ENOMEM;
        }
    }
    if (s != HASEL_OK) s = hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit's save list");
    const size_t unaudited_len = a->unaudited_len;
    if (s == HASEL_OK) s = index_names(a, (const char *const *)names, nv, err);
    for (size_t k = 0; s == HASEL_OK && k < a->n; ++k)
        for (size_t q = 0; !a->el[k].excluded && q < a->el[k].ns; ++q)
            for (size_t m = 0; m < a->el[k].s[q].cur.n; ++m) used[a->el[k].s[q].cur.idx[m]] = 1;
    index_undo(a, unaudited_len);
    char **l = NULL;
    size_t nl = 0, in_line = 16;
    if (s == HASEL_OK && ((l = malloc(sizeof *l)) == NULL || (l[0] = strdup(".save all")) == NULL))
        s = HASEL_ENOMEM;
    if (l != NULL && l[0] != NULL) nl = 1;
    /* (.save all has every node and branch; only device parameters are named) */
    for (size_t v = 0; s == HASEL_OK && v < nv; ++v)
        if (used[v] && names[v][0] == '@') s = save_add(&l, &nl, &in_line, names[v]);
    for (size_t v = 0; names != NULL && v < nv; ++v) free(names[v]);
    free(names);
    free(used);
    if (s == HASEL_ENOMEM) s = hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit's save list");
    if (s != HASEL_OK) {
        for (size_t k = 0; k < nl; ++k) free(l[k]);
        free(l);
        return s;
    }
    *lines = l;
    *n = nl;
    return HASEL_OK;
}

static double at(const double *v, long i) { return i < 0 ? 0.0 : v[i]; }

/* A slot's current from the plan: its terms summed in the order lin_term made them. */
static double plan_eval(const hasel_audit *a, const plan_slot *sl, const double *v)
{
    double x = 0.0;
    for (size_t k = sl->t0; k < sl->t0 + sl->nt; ++k) x += a->pt[k].c * v[a->pt[k].idx];
    return x;
}

void hasel_audit_accept(hasel_audit *a, double t, const double *values)
{
    if (!a->indexed) return;
    const double dt = a->npoints > 0 ? t - a->t_last : 0.0;
    double sum = 0.0, scale = 0.0;
    for (size_t k = 0; k < a->n; ++k) {
        entry *x = &a->el[k];
        if (x->plan_flags & PLAN_EXCLUDED) continue;
        const size_t s0 = x->s0, s1 = s0 + x->ns_plan;
        /* p = sum over nodes of v_node * (current into the element from that node): for a
         * two-terminal branch (v1 - v2) i, for sources too. The element's current is the one
         * into its first terminal (from ground: minus the others). */
        double p = 0.0, i = 0.0, i_ground = 0.0;
        for (size_t q = s0; q < s1; ++q) {
            const plan_slot *sl = &a->ps[q];
            const double c = plan_eval(a, sl, values);
            p += at(values, sl->iv) * c;
            if (sl->grounded) i_ground -= c;
            if (sl->first) i = c;
        }
        if (x->plan_flags & PLAN_TERM0_GROUND) i = i_ground;
        if (x->plan_flags & PLAN_ZERO_OK) /* a code model: its first port is often an input; the busiest port */
            for (size_t q = s0; q < s1; ++q) {
                const double c = plan_eval(a, &a->ps[q], values);
                if (q == s0 || fabs(c) > fabs(i)) i = c;
            }
        sum += p;
        scale += fabs(p);
        if (a->npoints > 0) {
            x->e.absorbed += 0.5 * (fmax(p, 0.0) + fmax(x->p_last, 0.0)) * dt;
            x->e.delivered += 0.5 * (fmax(-p, 0.0) + fmax(-x->p_last, 0.0)) * dt;
            x->e.i2 += 0.5 * (i * i + x->i_last * x->i_last) * dt;
        }
        if (fabs(i) > x->e.peak_current) x->e.peak_current = fabs(i);
        x->p_last = p;
        x->i_last = i;
    }
    if (fabs(sum) > a->worst_sum) a->worst_sum = fabs(sum);
    if (scale > a->worst_scale) a->worst_scale = scale;
    if (a->npoints == 0) a->t_first = t;
    a->t_last = t;
    a->npoints++;
}

size_t hasel_audit_terminal(const hasel_audit *a, long fibre, const char *node, long *index, double *sign, size_t max)
{
    size_t n = 0;
    const size_t *own = NULL;
    const size_t nown = fibre >= 0 ? hasel_audit_fibre_elements(a, fibre, &own) : 0;
    const size_t nk = fibre >= 0 ? nown : a != NULL ? a->n : 0; /* (the driver's own: every element) */
    for (size_t j = 0; a != NULL && a->indexed && j < nk; ++j) {
        const entry *x = &a->el[fibre >= 0 ? own[j] : j];
        if (x->e.fibre != fibre || x->excluded) continue;
        for (size_t q = 0; q < x->ns; ++q) {
            if (strcasecmp(a->nodes[x->s[q].node].name, node) != 0) continue;
            const lin *l = &x->s[q].cur;
            for (size_t m = 0; m < l->n && n < max; ++m) {
                index[n] = l->idx[m];
                sign[n++] = l->c[m];
            }
        }
    }
    return n;
}

double hasel_audit_power(const hasel_audit *a, size_t i) { return (a != NULL && i < a->n) ? a->el[i].p_last : 0.0; }

size_t hasel_audit_count(const hasel_audit *a) { return a != NULL ? a->n : 0; }

const hasel_audit_element *hasel_audit_get(const hasel_audit *a, size_t i)
{
    return (a != NULL && i < a->n) ? &a->el[i].e : NULL;
}

const char *hasel_audit_unaudited(const hasel_audit *a)
{
    return (a != NULL && a->unaudited != NULL) ? a->unaudited : "";
}

double hasel_audit_tellegen(const hasel_audit *a)
{
    return (a != NULL && a->worst_scale > 0.0) ? a->worst_sum / a->worst_scale : 0.0;
}

void hasel_audit_totals_get(const hasel_audit *a, hasel_audit_totals *t)
{
    memset(t, 0, sizeof *t);
    if (a == NULL) return;
    for (size_t k = 0; k < a->n; ++k) {
        t->delivered += a->el[k].e.delivered;
        t->absorbed += a->el[k].e.absorbed;
    }
    const double big = fmax(t->delivered, t->absorbed);
    t->closure_rel = big > 0.0 ? fabs(t->delivered - t->absorbed) / big : 0.0;
    t->duration = a->npoints > 1 ? a->t_last - a->t_first : 0.0;
}

void hasel_audit_state_get(const hasel_audit *a, hasel_audit_state *st)
{
    memset(st, 0, sizeof *st);
    if (a == NULL) return;
    *st = (hasel_audit_state){a->npoints, a->t_first, a->t_last, a->worst_sum, a->worst_scale};
}

int hasel_audit_restore(const hasel_audit_element *el, size_t n, const char *unaudited, const hasel_audit_state *st,
                        hasel_audit **out, hasel_error *err)
{
    *out = NULL;
    hasel_audit *a = calloc(1, sizeof *a);
    if (a == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    a->el = entries_alloc(NULL, 0, n);
    const size_t ulen = unaudited != NULL ? strlen(unaudited) : 0;
    a->unaudited = malloc(ulen + 1);
    if (a->el == NULL || a->unaudited == NULL) {
        hasel_audit_free(a);
        return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    }
    for (size_t k = 0; k < n; ++k) a->el[k].e = el[k];
    a->n = a->cap = n;
    if (fibre_lists_build(a) != HASEL_OK) {
        hasel_audit_free(a);
        return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    }
    memcpy(a->unaudited, ulen > 0 ? unaudited : "", ulen + 1);
    a->unaudited_len = ulen;
    a->npoints = st->npoints;
    a->t_first = st->t_first;
    a->t_last = st->t_last;
    a->worst_sum = st->worst_sum;
    a->worst_scale = st->worst_scale;
    *out = a;
    return HASEL_OK;
}
