/* The electrical audit (see audit.h): per-element energies from ngspice's solved voltages and
 * currents, with Tellegen's theorem as the completeness check. */
#include "audit.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define NAME_MAX_LEN 64

#define KCL_MAX 16 /* elements at the node a diode's current is derived from */

typedef struct entry {
    hasel_audit_element e;
    /* A diode's current from Kirchhoff's current law at one of its nodes (see kcl_setup). */
    long kcl_index[KCL_MAX];
    double kcl_sign[KCL_MAX];
    size_t kcl_n;
    char node[2][NAME_MAX_LEN]; /* the two nodes of the branch whose power counts (v(n1) - v(n2)) i */
    long iv[2], ii;             /* vector indices of the nodes (-1: ground) and of the current */
    double p_last, i_last;
} entry;

struct hasel_audit {
    entry *el;
    size_t n, cap;
    char *unaudited;
    size_t unaudited_len;
    int indexed;
    size_t npoints;
    double t_first, t_last;
    double worst_sum, worst_scale; /* Tellegen: largest |sum p| and largest sum |p| */
};

const char *hasel_audit_kind_name(int kind)
{
    static const char *const names[] = {"resistor", "capacitor", "inductor", "source",
                                        "controlled source", "switch", "diode", "fibre capacitor"};
    return (kind >= 0 && kind <= HASEL_AUDIT_FIBRE_CAPACITOR) ? names[kind] : "unknown";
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
    default: return -1;
    }
}

/* Which fibre an expanded name "<type>.<instance>.<name>" belongs to, or -1. Sets *port when the
 * element is part of the fibre's variable capacitor: its control source (vcap) and the G/L/B
 * elements ngspice makes of `Cf ... Q=` (gcf, lcf, bcf). */
static long fibre_of(const char *name, const hasel_netlist *nl, int *port)
{
    *port = 0;
    const char *d1 = strchr(name, '.');
    if (d1 == NULL) return -1;
    const char *d2 = strchr(d1 + 1, '.');
    if (d2 == NULL) return -1;
    size_t len = (size_t)(d2 - d1 - 1);
    for (size_t i = 0; nl != NULL && i < nl->n_fibres; ++i) {
        const char *inst = nl->fibres[i].instance;
        if (strlen(inst) == len && strncasecmp(inst, d1 + 1, len) == 0) {
            const char *base = d2 + 1;
            *port = strcmp(base, "vcap") == 0 || strcmp(base, "gcf") == 0 || strcmp(base, "lcf") == 0 ||
                    strcmp(base, "bcf") == 0;
            return (long)i;
        }
    }
    return -1;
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

static int add_element(hasel_audit *a, const char *card, const hasel_netlist *nl, hasel_error *err)
{
    char name[NAME_MAX_LEN], n1[NAME_MAX_LEN], n2[NAME_MAX_LEN];
    if (sscanf(card, "%63s %63s %63s", name, n1, n2) != 3) return HASEL_OK; /* not a two-node card */
    for (char *p = name; *p; ++p) *p = (char)tolower((unsigned char)*p);
    if (name[0] == 'k') return HASEL_OK; /* coupling of inductors: no branch of its own */
    const int kind = kind_of(name[0]);
    if (kind < 0) return add_unaudited(a, name, err);
    if (a->n == a->cap) {
        size_t cap = a->cap ? 2 * a->cap : 32;
        entry *grown = realloc(a->el, cap * sizeof *grown);
        if (grown == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
        a->el = grown;
        a->cap = cap;
    }
    entry *x = &a->el[a->n++];
    memset(x, 0, sizeof *x);
    snprintf(x->e.name, sizeof x->e.name, "%s", name);
    int port;
    x->e.fibre = fibre_of(name, nl, &port);
    x->e.kind = port ? HASEL_AUDIT_FIBRE_CAPACITOR : kind;
    snprintf(x->node[0], sizeof x->node[0], "%s", n1);
    snprintf(x->node[1], sizeof x->node[1], "%s", n2);
    return HASEL_OK;
}

int hasel_audit_alloc(const char *listing, const hasel_netlist *nl, hasel_audit **out, hasel_error *err)
{
    *out = NULL;
    hasel_audit *a = calloc(1, sizeof *a);
    if (a == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    int s = HASEL_OK;
    /* Cards look like "   95 : rlag ctl ctlf 1k"; the title, analysis and dot lines are skipped. */
    for (const char *l = listing; s == HASEL_OK && l != NULL && *l != '\0';) {
        const char *end = strchr(l, '\n');
        size_t len = end ? (size_t)(end - l) : strlen(l);
        char line[1024];
        if (len >= sizeof line) len = sizeof line - 1;
        memcpy(line, l, len);
        line[len] = '\0';
        l = end ? end + 1 : NULL;
        char *p = line;
        while (isspace((unsigned char)*p)) ++p;
        if (!isdigit((unsigned char)*p)) continue;
        while (isdigit((unsigned char)*p)) ++p;
        while (isspace((unsigned char)*p)) ++p;
        if (*p != ':') continue;
        ++p;
        while (isspace((unsigned char)*p)) ++p;
        if (!isalpha((unsigned char)*p)) continue;
        s = add_element(a, p, nl, err);
    }
    if (s == HASEL_OK && a->n == 0) s = hasel_error_set(err, HASEL_EINVAL, "the circuit listing holds no element to audit");
    if (s != HASEL_OK) {
        hasel_audit_free(a);
        return s;
    }
    *out = a;
    return HASEL_OK;
}

void hasel_audit_free(hasel_audit *a)
{
    if (a == NULL) return;
    free(a->el);
    free(a->unaudited);
    free(a);
}

static long find(const char *const *names, size_t n, const char *want)
{
    for (size_t i = 0; i < n; ++i)
        if (strcasecmp(names[i], want) == 0) return (long)i;
    return -1;
}

static int is_ground(const char *node) { return strcmp(node, "0") == 0 || strcmp(node, "gnd") == 0; }

/* ngspice reports a device's current as evaluated at the last Newton iterate, whose voltages may
 * differ from the converged ones by the voltage tolerance; through a diode's exponential that is
 * a large error (at a 10 kV rectifier, kilowatts where there is a watt). A diode's current is
 * therefore taken from Kirchhoff's current law at one of its nodes where every other element is
 * linear or a source, whose reported currents agree with the converged voltages. When no such node
 * exists the reported current stays; Tellegen's check then shows the disagreement. */
static void kcl_setup(hasel_audit *a)
{
    for (size_t k = 0; k < a->n; ++k) {
        entry *d = &a->el[k];
        d->kcl_n = 0;
        if (d->e.kind != HASEL_AUDIT_DIODE) continue;
        for (int j = 0; j < 2 && d->kcl_n == 0; ++j) {
            const char *node = d->node[j];
            if (is_ground(node) || a->unaudited_len > 0) continue; /* unknown connections: no KCL */
            size_t n = 0;
            int ok = 1;
            for (size_t m = 0; m < a->n && ok; ++m) {
                if (m == k) continue;
                const entry *x = &a->el[m];
                for (int q = 0; q < 2 && ok; ++q) {
                    if (strcmp(x->node[q], node) != 0) continue;
                    if (x->e.kind == HASEL_AUDIT_DIODE || n == KCL_MAX) {
                        ok = 0;
                        break;
                    }
                    /* Leaving the node through x counts +, entering -; the diode's current
                     * leaves at its node 0 and enters at its node 1. */
                    d->kcl_index[n] = x->ii;
                    d->kcl_sign[n++] = (q == 0 ? -1.0 : 1.0) * (j == 0 ? 1.0 : -1.0);
                }
            }
            if (ok && n > 0) d->kcl_n = n;
        }
    }
}

int hasel_audit_index(hasel_audit *a, const char *const *names, size_t n, hasel_error *err)
{
    for (size_t k = 0; k < a->n; ++k) {
        entry *x = &a->el[k];
        for (int j = 0; j < 2; ++j) {
            if (strcmp(x->node[j], "0") == 0 || strcmp(x->node[j], "gnd") == 0) {
                x->iv[j] = -1;
                continue;
            }
            x->iv[j] = find(names, n, x->node[j]);
            if (x->iv[j] < 0)
                return hasel_error_set(err, HASEL_EINTERNAL, "audit: no voltage vector for node '%s' of %s", x->node[j],
                                       x->e.name);
        }
        /* Branch elements (V, E, H, L, B as a voltage) carry "<name>#branch"; with savecurrents
         * every other element has "@<name>[i]" (diodes "@<name>[id]"). */
        char want[NAME_MAX_LEN + 8];
        snprintf(want, sizeof want, "@%s[i]", x->e.name);
        x->ii = find(names, n, want);
        if (x->ii < 0) { /* diodes save their current as [id] */
            snprintf(want, sizeof want, "@%s[id]", x->e.name);
            x->ii = find(names, n, want);
        }
        if (x->ii < 0) {
            snprintf(want, sizeof want, "%s#branch", x->e.name);
            x->ii = find(names, n, want);
        }
        if (x->ii < 0)
            return hasel_error_set(err, HASEL_EINVAL,
                                   "audit: the current of %s is not saved (the circuit needs .options savecurrents)",
                                   x->e.name);
    }
    kcl_setup(a);
    a->indexed = 1;
    return HASEL_OK;
}

static double at(const double *v, long i) { return i < 0 ? 0.0 : v[i]; }

void hasel_audit_accept(hasel_audit *a, double t, const double *values)
{
    if (!a->indexed) return;
    const double dt = a->npoints > 0 ? t - a->t_last : 0.0;
    double sum = 0.0, scale = 0.0;
    for (size_t k = 0; k < a->n; ++k) {
        entry *x = &a->el[k];
        /* SPICE's branch current flows from the first node through the element to the second,
         * so (v1 - v2) i is the power the element absorbs, for sources too. */
        double i = at(values, x->ii);
        if (x->kcl_n > 0) {
            i = 0.0;
            for (size_t m = 0; m < x->kcl_n; ++m) i += x->kcl_sign[m] * at(values, x->kcl_index[m]);
        }
        const double p = (at(values, x->iv[0]) - at(values, x->iv[1])) * i;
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
    for (size_t k = 0; a != NULL && a->indexed && k < a->n && n < max; ++k) {
        const entry *x = &a->el[k];
        if (x->e.fibre != fibre) continue;
        /* The branch current flows in at the first node and out at the second. */
        for (int j = 0; j < 2 && n < max; ++j)
            if (strcasecmp(x->node[j], node) == 0) {
                index[n] = x->ii;
                sign[n++] = j == 0 ? 1.0 : -1.0;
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
    a->el = calloc(n > 0 ? n : 1, sizeof *a->el);
    const size_t ulen = unaudited != NULL ? strlen(unaudited) : 0;
    a->unaudited = malloc(ulen + 1);
    if (a->el == NULL || a->unaudited == NULL) {
        hasel_audit_free(a);
        return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the audit");
    }
    for (size_t k = 0; k < n; ++k) a->el[k].e = el[k];
    a->n = a->cap = n;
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
