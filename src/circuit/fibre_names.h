/* The names inside haselsim's fibre subcircuit (circuit/netlist.c, hasel_netlist_fibre_subckt),
 * in one place: the netlist front end, the audit and the co-simulation find the subcircuit's
 * elements in ngspice's expanded circuit by these names, so the subcircuit's text and the code that
 * reads its vectors must agree (tests/circuit/test_netlist.c checks the text against them).
 * ngspice lower-cases every name; an element inside instance X1 is "<type>.x1.<name>". */
#ifndef HASEL_FIBRE_NAMES_H
#define HASEL_FIBRE_NAMES_H

#define HASEL_FIBRE_SUBCKT "hasel_fibre" /* the subcircuit's name, as netlists instantiate it */
/* What an instance without charge retention becomes (Vcap, Cf p-n, Rleak: no node d). */
#define HASEL_FIBRE_SLIM_SUBCKT "hasel_fibre_slim"

/* The external source whose voltage is C(t) in farads (the bridge's source callback sets it): card
 * Vcap, vector v.<instance>.vcap. */
#define HASEL_FIBRE_CAP_SOURCE "vcap"
/* The charge-defined capacitor (card Cf, Q=): ngspice builds it from a G, an L and a B, named g, l
 * and b followed by the card's name; the L's branch current is the charge. */
#define HASEL_FIBRE_CAPACITOR "cf"
/* The leakage and dielectric-drift branches (cards Rleak, Rdrift + Cdrift). */
#define HASEL_FIBRE_LEAK "rleak"
#define HASEL_FIBRE_DRIFT_R "rdrift"
#define HASEL_FIBRE_DRIFT_C "cdrift"

#endif
