/* A SPICE netlist prepared for haselsim: read the file, find the fibres it places by the
 * documented convention (docs/netlists.md), replace the stand-in fibre subcircuit by haselsim's
 * own (capacitance from an `external` source), make include paths absolute. Text only: nothing
 * here talks to ngspice (ngspice_bridge.h does) and nothing of the netlist is executed.
 *
 * Convention: each fibre is a top-level instance `X<name> <node+> <node-> hasel_fibre [params]`;
 * the netlist pulls the stand-in definition in with `.include hasel_fibre_standin.lib` (a fixed
 * 100 pF, so that the netlist also runs alone in ngspice). Instance parameters, the same in the
 * stand-in and in haselsim's subcircuit: c0 (stand-in capacitance, F; ignored by haselsim),
 * rleak (leakage, ohm), rdrift and cdrift (charge retention: injection across the active layer
 * p-d and the trapped charge d-n in series with it, ohm and F; cdrift = 0, the default, turns it
 * off). The active layer's voltage, v(p, <instance>.d), is what the mechanics see. */
#ifndef HASEL_NETLIST_H
#define HASEL_NETLIST_H

#include <stddef.h>

#include "../status.h"

/* The file name of the stand-in library a netlist includes. */
#define HASEL_NETLIST_STANDIN "hasel_fibre_standin.lib"

typedef struct hasel_netlist_fibre {
    char *instance; /* as written, e.g. "Xf1" */
    char *source;   /* the external source ngspice asks the bridge for: "v.xf1.vcap" */
    char *node_p;   /* lower case, as ngspice names them */
    char *node_n;
    char *params;   /* instance parameters as written, normalised to "name=value ..." ("" if none) */
    unsigned line;  /* 1-based line of the instance in the file */
    /* cdrift given other than as a plain 0: the full hasel_fibre, active layer p to <instance>.d.
     * Otherwise (the default) the instance is given hasel_fibre_slim: no retention branch and no
     * node d, the active layer is p to n. */
    int retention;
} hasel_netlist_fibre;

typedef struct hasel_netlist {
    char *path;                 /* as given (used in messages) */
    char **lines;               /* the prepared netlist: title first, ".end" last; pass to hasel_spice_load */
    size_t n_lines;
    unsigned *file_line;        /* file line of each prepared line; 0 for lines haselsim inserted */
    hasel_netlist_fibre *fibres;
    size_t n_fibres;
    int standin_included;       /* the netlist included the stand-in (and it was replaced) */
    int has_control;            /* a .control block is present: ngspice would execute it on loading */
} hasel_netlist;

/* haselsim's hasel_fibre subcircuit, NULL-terminated lines (what replaces the stand-in). */
extern const char *const hasel_netlist_fibre_subckt[];

/* Reads and prepares a netlist file. Errors: HASEL_ENOENT / HASEL_EIO (file), HASEL_EPARSE
 * ("file:line: ..." for malformed fibre instances or include lines), HASEL_EINVAL for a netlist
 * with no fibre, a fibre inside a .subckt, a duplicate instance or its own hasel_fibre definition. */
int hasel_netlist_read(const char *path, hasel_netlist **out, hasel_error *err);

/* The same from text in memory; name is used in messages, dir resolves relative include paths
 * (NULL: the current directory). */
int hasel_netlist_parse(const char *text, const char *name, const char *dir, hasel_netlist **out, hasel_error *err);

void hasel_netlist_free(hasel_netlist *nl);

/* The cards below are read from the netlist and, recursively, what it includes (`.include` and
 * its spellings, `.lib file section`: only that section), as ngspice would (netlist_cards.c). */

/* Checks parameter overrides "name=value ...": names are SPICE identifiers, values plain finite
 * numbers with engineering suffixes (no expressions: a scene must not smuggle code into a
 * netlist), each name once (HASEL_EINVAL for a name given twice). */
int hasel_netlist_params_check(const char *params, hasel_error *err);

/* The `.param name=value` lines of the overrides, one per pair, malloc'ed (free each and the
 * array). With nl, each name must be defined by a top-level .param of nl or of a file it includes
 * (HASEL_EINVAL naming the netlist and the parameter otherwise: a typo must not pass silently), and
 * where the deck declares a range with a comment card `*@range NAME LO HI` (SPICE numbers), the
 * value must lie in [LO, HI] (HASEL_ERANGE naming the file and line of the range). */
int hasel_netlist_params_lines(const hasel_netlist *nl, const char *params, char ***lines, size_t *n,
                               hasel_error *err);

/* The caller's ngspice options (a scene's [solver] spice_options) as the card `.options OPTIONS`
 * into line (size bytes, at least HASEL_NETLIST_OPTIONS_LINE): the text goes into the deck, so only
 * option assignments may pass: letters, digits, '=', '.', '-', '+', '_' and spaces, 1 to size - 10
 * characters; no newline, comment, quote or brace expression a dot-card could hide in. HASEL_EINVAL
 * names the character at fault. */
#define HASEL_NETLIST_OPTIONS_LINE 256
int hasel_netlist_options_card(const char *options, char *line, size_t size, hasel_error *err);

/* The netlist's `.tran tstep tstop [tstart [tmax]] [uic]` (top level; present = 0 if none).
 * HASEL_EPARSE / HASEL_ERANGE for values that are not plain non-negative numbers (an expression
 * cannot be read without ngspice), a second .tran, or tstart > 0 (the mechanics start at 0). */
typedef struct hasel_netlist_tran {
    int present, has_tmax;
    int uic;                           /* `uic`: start from the initial conditions, no operating point */
    double tstep, tstop, tstart, tmax; /* s */
    char file[256];
    unsigned line;
} hasel_netlist_tran;
int hasel_netlist_tran_find(const hasel_netlist *nl, hasel_netlist_tran *tran, hasel_error *err);

/* The netlist's `.meas` / `.measure` cards in deck order: name (lower case, as ngspice prints it),
 * whether it measures the transient (`.meas tran`: the only analysis haselsim runs), its line.
 * *out is malloc'ed (NULL when n = 0). */
typedef struct hasel_netlist_measure {
    char name[64];
    int transient;
    unsigned line;
} hasel_netlist_measure;
int hasel_netlist_measures(const hasel_netlist *nl, hasel_netlist_measure **out, size_t *n, hasel_error *err);

/* A `.save @<device>[<parameter>]` card for each device parameter the .meas cards read (`.meas tran
 * imax max @r1[i]`), lower case, each once: without `.options savecurrents` ngspice keeps such a
 * vector only when a .save card names it (without one, a .meas reads a wrong value silently:
 * checked). HASEL_EPARSE for an '@' not followed by a plain @name[param] (the text goes into a
 * card). Free each line and the array. */
int hasel_netlist_meas_saves(const hasel_netlist *nl, char ***lines, size_t *n, hasel_error *err);

/* Where a `.options` card of the deck (included files too) sets `option` (a word of its own or
 * `option=...`, any case): its file (into file, size bytes) and *line, or *line = 0 when none does. */
int hasel_netlist_option_given(const hasel_netlist *nl, const char *option, char *file, size_t size, unsigned *line,
                               hasel_error *err);

/* Where the deck (included files and .control blocks too, unselected .lib sections not: ngspice 39
 * acts on a `.probe` in a .control block as well) has a card `directive` (".probe", any case): its
 * file and *line, or *line = 0 when it has none. */
int hasel_netlist_card_given(const hasel_netlist *nl, const char *directive, char *file, size_t size, unsigned *line,
                             hasel_error *err);

/* The length of line before the inline comments ngspice knows (";", "//", "$" at the start or after
 * a blank): what of a card ngspice reads. */
size_t hasel_netlist_code_length(const char *line);

/* HASEL_EINVAL when a file the netlist includes defines hasel_fibre or hasel_fibre_slim (e.g. an
 * exported table fibre, docs/spice-export.md): its definition would stand in for haselsim's. */
int hasel_netlist_fibre_check(const hasel_netlist *nl, hasel_error *err);

/* Index of the fibre whose external source ngspice calls `source` (as passed to the bridge's
 * source callback), or -1 if it is not a fibre's. hint (may be NULL) is where to look first
 * and is updated: pass the same variable on every call of a run to make a sweep over the fibres
 * in order cost one comparison per call. */
long hasel_netlist_fibre_index(const hasel_netlist *nl, const char *source, size_t *hint);

#endif
