/* The electrical audit of a driver circuit: energy absorbed and delivered by every element of the
 * netlist (after subcircuit expansion), from the node voltages and branch currents ngspice solved
 * at each accepted point, and Tellegen's theorem as the check that nothing was missed: the powers
 * of all elements sum to zero at every instant, so the books close to the circuit's own Newton
 * tolerance, not to a discretisation error (docs/cosimulation.md, "The audit").
 *
 * Use: alloc from ngspice's `listing e` text (hasel_spice_listing) and the netlist (which elements
 * belong to which fibre), load the circuit with the audit's `.save` cards (hasel_audit_save_lines),
 * index once the vector names are known (first accepted point), then accept every point. Text
 * and arithmetic only: nothing here talks to ngspice. */
#ifndef HASEL_AUDIT_H
#define HASEL_AUDIT_H

#include <stddef.h>

#include "../status.h"
#include "netlist.h"

enum hasel_audit_kind {
    HASEL_AUDIT_RESISTOR = 0,   /* R */
    HASEL_AUDIT_CAPACITOR,      /* C */
    HASEL_AUDIT_INDUCTOR,       /* L */
    HASEL_AUDIT_SOURCE,         /* independent V, I */
    HASEL_AUDIT_CONTROLLED,     /* B, E, F, G, H: behavioural and controlled sources */
    HASEL_AUDIT_SWITCH,         /* S, W */
    HASEL_AUDIT_DIODE,          /* D */
    HASEL_AUDIT_FIBRE_CAPACITOR, /* a fibre's variable capacitor (with ngspice's internal helpers) */
    HASEL_AUDIT_BJT,            /* Q: sum over collector, base, emitter (and substrate) */
    HASEL_AUDIT_MOSFET,         /* M: every level, BSIM, VDMOS */
    HASEL_AUDIT_JFET,           /* J, and the MESFET Z */
    HASEL_AUDIT_LINE,           /* T, O (LTRA), U (URC): transmission lines, port by port */
    HASEL_AUDIT_CODE_MODEL      /* A: XSPICE code models, over their analog ports */
};

/* The name last: what every accepted point updates comes first (audit.c, struct entry). */
typedef struct hasel_audit_element {
    int kind;         /* enum hasel_audit_kind */
    int fibre;        /* index of the netlist fibre it belongs to, -1 for the driver's own */
    double absorbed;  /* J: integral of the power flowing into it, where positive */
    double delivered; /* J: integral of the power flowing out of it, where positive */
    double peak_current; /* A, largest |i| (multi-terminal devices: the current into their first
                          * terminal, a transistor's collector or drain) */
    double i2;        /* A^2 s, integral of i^2 (RMS = sqrt(i2 / duration)) */
    char name[128];   /* ngspice's name, lower case: "rbleed", "r.x1.rleak" (longer names cut) */
} hasel_audit_element;

typedef struct hasel_audit hasel_audit;

/* Parses the listing (elements and .model cards); elements the audit cannot account for (ngspice
 * kinds it does not know: P, Y, N) are listed by hasel_audit_unaudited. HASEL_EINVAL if the
 * listing holds no element. */
int hasel_audit_alloc(const char *listing, const hasel_netlist *nl, hasel_audit **out, hasel_error *err);
void hasel_audit_free(hasel_audit *a);

/* The `.save` cards to load the circuit with (before hasel_audit_index): `.save all` (every node
 * voltage and branch current, plain vectors) and the device currents (`@c1[i]`, `@d1[id]`) the
 * audit cannot compute from those: linear resistors and VCCSs are g times a voltage difference,
 * an inductor's current is its branch, a B or F source's Kirchhoff's law fixes from its neighbours
 * where it can. Only currents each device's model answers are named: an empty vector crashes
 * libngspice's per-point data callback (what `.options savecurrents` did to BSIM and VDMOS
 * models; docs/cosimulation.md, "The audit"). The caller frees each line and the array. */
int hasel_audit_save_lines(hasel_audit *a, char ***lines, size_t *n, hasel_error *err);

/* Whether the circuit has the element `device` (ngspice's expanded name, any case) and ngspice 39
 * answers `param` for it in a transient: a current, as savecurrents would save it ("i" for two-
 * terminal elements and sources, "current" for I, a semiconductor's terminal currents by its
 * model). A `.save` of a vector ngspice cannot make stops its transient before it starts (and a
 * `.meas` of it fails either way), so a `.meas` card's `@device[param]` is saved only when this
 * holds (solve/cosim.c). */
int hasel_audit_answers(const hasel_audit *a, const char *device, const char *param);

/* A device whose model answers fewer currents than ngspice 39's `.options savecurrents` asks of its
 * family (BSIM and VDMOS MOSFETs: docs/cosimulation.md, "The VDMOS (and BSIM) crash"), or NULL.
 * With savecurrents given, libngspice's per-point callback reads the empty vectors and crashes. */
const char *hasel_audit_savecurrents_unsafe(const hasel_audit *a);

/* Looks up each element's node voltages and currents among the plot's vector names, and derives
 * the terminal currents ngspice does not give (or gives only at the last Newton iterate: diodes,
 * transistors) from Kirchhoff's current law. HASEL_EINVAL naming the element if a current the
 * save list names is missing (a circuit loaded without hasel_audit_save_lines' cards). */
int hasel_audit_index(hasel_audit *a, const char *const *names, size_t n, hasel_error *err);

/* One accepted point (values in the order of the names given to hasel_audit_index). Trapezoids
 * from the previous point. */
void hasel_audit_accept(hasel_audit *a, double t, const double *values);

/* The current flowing into `node` through the elements of group `fibre` (-1: the driver's own):
 * after hasel_audit_index, the vector indices and signs to sum, at most max of them. */
size_t hasel_audit_terminal(const hasel_audit *a, long fibre, const char *node, long *index, double *sign, size_t max);

/* The power element i absorbed at the last accepted point, W (negative: it delivered). */
double hasel_audit_power(const hasel_audit *a, size_t i);

size_t hasel_audit_count(const hasel_audit *a);
const hasel_audit_element *hasel_audit_get(const hasel_audit *a, size_t i);
/* The elements of fibre i (>= 0), in element order: their indices into *idx, how many returned
 * (what a per-fibre sum walks instead of every element: set-up and reports linear in fibres). */
size_t hasel_audit_fibre_elements(const hasel_audit *a, long fibre, const size_t **idx);
/* Names of the elements left out, comma-separated ("" if none). */
const char *hasel_audit_unaudited(const hasel_audit *a);

/* Tellegen's check: the largest |sum of all powers| over the run relative to the largest sum of
 * |powers| (1e-9 or so for a complete audit; of order 1 if an element was missed). */
double hasel_audit_tellegen(const hasel_audit *a);

/* Energy books of the run, J: everything the elements delivered and everything they absorbed
 * (equal by Tellegen; their difference relative to the larger is closure_rel). */
typedef struct hasel_audit_totals {
    double delivered, absorbed, closure_rel;
    double duration; /* s, first to last accepted point */
} hasel_audit_totals;
void hasel_audit_totals_get(const hasel_audit *a, hasel_audit_totals *t);

const char *hasel_audit_kind_name(int kind);

/* A finished audit as plain data, and an audit rebuilt from it: how a run's audit crosses from
 * the confined child process that ran ngspice to the parent that reports it (sys/sandbox.h).
 * The rebuilt audit answers every query above (count, get, unaudited, tellegen, totals) as the
 * original did; it cannot accept further points. */
typedef struct hasel_audit_state {
    size_t npoints;
    double t_first, t_last;        /* s */
    double worst_sum, worst_scale; /* W: Tellegen's largest |sum p| and largest sum |p| */
} hasel_audit_state;
void hasel_audit_state_get(const hasel_audit *a, hasel_audit_state *st);
int hasel_audit_restore(const hasel_audit_element *el, size_t n, const char *unaudited, const hasel_audit_state *st,
                        hasel_audit **out, hasel_error *err);

#endif
