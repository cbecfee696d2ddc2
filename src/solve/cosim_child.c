/* hasel_cosim_run: every co-simulation in a confined child process (sys/sandbox.h). The child
 * reads the netlist, runs ngspice and the mechanics (hasel_cosim_run_here), and sends the whole
 * result back as one blob; the parent rebuilds the result from it. So a crash, an exit or a
 * runaway inside ngspice ends one child, never the run, and nothing a netlist says can run a
 * program or touch a file outside the folders allowed here. The raw file is written by the child
 * into its private folder and installed by the parent through report/outfile (complete or not at
 * all). The books' loss names are pointers to string constants of this program: valid in the
 * parent because the child is a fork of it (same image, same addresses). */
#define _DEFAULT_SOURCE /* realpath */
#include "cosim.h"

#include <errno.h>
#include <libgen.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../report/outfile.h"
#include "../sys/blob.h"
#include "../sys/sandbox.h"

#ifndef HASEL_NGSPICE_CODEMODEL_DIR
#define HASEL_NGSPICE_CODEMODEL_DIR "/usr/lib/x86_64-linux-gnu/ngspice"
#endif
#ifndef HASEL_NGSPICE_SCRIPT_DIR
#define HASEL_NGSPICE_SCRIPT_DIR "/usr/share/ngspice"
#endif

#define RAW_NAME "circuit.raw"
#define ROOTS_MAX 32

/* ---- the result as a blob ---- */

static void put_transient(hasel_blob *b, const hasel_transient_result *t)
{
    hasel_blob_put(b, t, sizeof *t); /* scalars, books, stats; the pointer is replaced on reading */
    hasel_blob_put_array(b, t->samples, t->n, sizeof *t->samples);
}

static int get_transient(hasel_blob_reader *rd, hasel_transient_result *t)
{
    hasel_blob_get(rd, t, sizeof *t);
    t->samples = NULL;
    t->samples = hasel_blob_get_array(rd, &t->n, sizeof *t->samples);
    t->capacity = t->n;
    return rd->failed ? HASEL_EINTERNAL : HASEL_OK;
}

static void pack(hasel_blob *b, const hasel_cosim_result *r)
{
    hasel_blob_put(b, r, sizeof *r); /* every scalar; the pointers are replaced on reading */
    const size_t nf = r->nfibres;
    hasel_blob_put_array(b, r->fibre_name, nf, sizeof *r->fibre_name);
    hasel_blob_put_array(b, r->margins, r->margins != NULL ? nf : 0, sizeof *r->margins);
    hasel_blob_put_array(b, r->charge_energy, r->charge_energy != NULL ? nf : 0, sizeof *r->charge_energy);
    hasel_blob_put_u64(b, r->fibre != NULL ? nf : 0);
    for (size_t i = 0; r->fibre != NULL && i < nf; ++i) put_transient(b, r->fibre[i]);
    const size_t ne = hasel_audit_count(r->audit);
    hasel_blob_put_u64(b, r->audit != NULL);
    hasel_blob_put_u64(b, ne);
    for (size_t k = 0; k < ne; ++k) hasel_blob_put(b, hasel_audit_get(r->audit, k), sizeof(hasel_audit_element));
    hasel_blob_put_str(b, hasel_audit_unaudited(r->audit));
    hasel_audit_state st;
    hasel_audit_state_get(r->audit, &st);
    hasel_blob_put(b, &st, sizeof st);
    const hasel_cosim_series *sr = &r->series;
    hasel_blob_put_array(b, sr->t, sr->n, sizeof *sr->t);
    hasel_blob_put_array(b, sr->v, sr->n * sr->nfibres, sizeof *sr->v);
    hasel_blob_put_array(b, sr->i, sr->n * sr->nfibres, sizeof *sr->i);
    hasel_blob_put_array(b, sr->supply, sr->supply != NULL ? sr->n : 0, sizeof *sr->supply);
    hasel_blob_put_array(b, r->measurements, r->nmeasurements, sizeof *r->measurements);
}

static int unpack(hasel_blob_reader *rd, hasel_cosim_result *r, hasel_error *err)
{
    hasel_blob_get(rd, r, sizeof *r);
    const size_t nf = r->nfibres;
    /* Nothing the child's pointers said survives: each array is read afresh, or NULL. */
    r->fibre_name = NULL;
    r->fibre = NULL;
    r->margins = NULL;
    r->charge_energy = NULL;
    r->audit = NULL;
    r->series.t = r->series.v = r->series.i = r->series.supply = NULL;
    r->measurements = NULL;
    r->nfibres = 0;
    size_t n = 0;
    r->fibre_name = hasel_blob_get_array(rd, &n, sizeof *r->fibre_name);
    int bad = n != nf;
    r->margins = hasel_blob_get_array(rd, &n, sizeof *r->margins);
    bad |= n != 0 && n != nf;
    r->charge_energy = hasel_blob_get_array(rd, &n, sizeof *r->charge_energy);
    bad |= n != 0 && n != nf;
    const uint64_t nt = hasel_blob_get_u64(rd);
    bad |= nt != 0 && nt != nf;
    if (!bad && !rd->failed && nt > 0) {
        r->fibre = calloc(nf, sizeof *r->fibre);
        if (r->fibre == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the result");
        r->nfibres = nf;
        for (size_t i = 0; i < nf && !rd->failed; ++i) {
            r->fibre[i] = hasel_transient_alloc();
            if (r->fibre[i] == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the result");
            get_transient(rd, r->fibre[i]);
        }
    }
    r->nfibres = nf;
    const uint64_t has_audit = hasel_blob_get_u64(rd);
    const size_t ne = (size_t)hasel_blob_get_u64(rd);
    hasel_audit_element *el = NULL;
    if (!rd->failed && ne <= rd->left / sizeof *el) {
        el = malloc((ne > 0 ? ne : 1) * sizeof *el);
        if (el == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory for the result");
        for (size_t k = 0; k < ne; ++k) hasel_blob_get(rd, &el[k], sizeof *el);
    } else {
        rd->failed = 1;
    }
    char *unaudited = hasel_blob_get_strdup(rd);
    hasel_audit_state st;
    hasel_blob_get(rd, &st, sizeof st);
    int s = HASEL_OK;
    if (!rd->failed && has_audit) s = hasel_audit_restore(el, ne, unaudited, &st, &r->audit, err);
    free(el);
    free(unaudited);
    hasel_cosim_series *sr = &r->series;
    const size_t npts = sr->n;
    sr->capacity = npts;
    sr->t = hasel_blob_get_array(rd, &n, sizeof *sr->t);
    bad |= n != npts;
    sr->v = hasel_blob_get_array(rd, &n, sizeof *sr->v);
    bad |= n != npts * sr->nfibres;
    sr->i = hasel_blob_get_array(rd, &n, sizeof *sr->i);
    bad |= n != npts * sr->nfibres;
    sr->supply = hasel_blob_get_array(rd, &n, sizeof *sr->supply);
    bad |= n != 0 && n != npts;
    r->measurements = hasel_blob_get_array(rd, &r->nmeasurements, sizeof *r->measurements);
    if (s == HASEL_OK && (bad || rd->failed || rd->left != 0))
        s = hasel_error_set(err, HASEL_EINTERNAL, "co-simulation: the child's result is inconsistent");
    return s;
}

/* ---- the child's work ---- */

typedef struct {
    const hasel_model *m;
    const char *path;
    const hasel_cosim_options *o;
} job_args;

static int child_job(void *user, const char *work_dir, hasel_blob *out, hasel_error *err)
{
    const job_args *a = user;
    hasel_cosim_options o = *a->o;
    char raw[PATH_MAX];
    if (o.raw_path != NULL) {
        snprintf(raw, sizeof raw, "%s/%s", work_dir, RAW_NAME);
        o.raw_path = raw;
    }
    hasel_cosim_result *r = hasel_cosim_alloc();
    if (r == NULL) return hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    int s = hasel_cosim_run_here(a->m, a->path, &o, r, err);
    if (s == HASEL_OK) pack(out, r);
    hasel_cosim_free(r);
    return s;
}

/* Installs the child's raw file at its destination, complete or not at all. */
static int keep_raw(void *user, const char *work_dir, hasel_error *err)
{
    const char *dest = user;
    char src[PATH_MAX];
    snprintf(src, sizeof src, "%s/%s", work_dir, RAW_NAME);
    FILE *in = fopen(src, "rb");
    if (in == NULL) return hasel_error_set(err, HASEL_EIO, "co-simulation: the circuit's raw file is missing");
    hasel_outfile of;
    int s = hasel_outfile_open(&of, dest, err);
    char buf[65536];
    size_t got;
    while (s == HASEL_OK && (got = fread(buf, 1, sizeof buf, in)) > 0)
        if (fwrite(buf, 1, got, of.fp) != got) s = hasel_error_set(err, HASEL_EIO, "cannot write %s", dest);
    if (s == HASEL_OK && ferror(in)) s = hasel_error_set(err, HASEL_EIO, "cannot read the circuit's raw file");
    fclose(in);
    if (s == HASEL_OK) s = hasel_outfile_commit(&of, err);
    else hasel_outfile_abort(&of);
    return s;
}

static void add_root(const char **roots, size_t *n, const char *dir)
{
    /* (an allowed folder that does not exist, e.g. the installed netlists/ of an uninstalled
     * build, holds nothing to read) */
    if (*n + 1 < ROOTS_MAX && dir != NULL && dir[0] != '\0' && access(dir, F_OK) == 0) roots[(*n)++] = dir;
    roots[*n] = NULL;
}

int hasel_cosim_run(const hasel_model *m, const char *netlist_path, const hasel_cosim_options *o,
                    hasel_cosim_result *r, hasel_error *err)
{
    /* What the child may read: the netlist's own folder and the allowed include folders (all, if
     * the netlist is trusted), and ngspice's code models and start-up scripts. */
    char own[PATH_MAX];
    if (realpath(netlist_path, own) == NULL)
        return hasel_error_set(err, errno == ENOENT ? HASEL_ENOENT : HASEL_EIO, "netlist %s: %s", netlist_path,
                               strerror(errno));
    char *own_dir = dirname(own);
    const char *roots[ROOTS_MAX];
    size_t n = 0;
    roots[0] = NULL;
    add_root(roots, &n, own_dir);
    for (size_t i = 0; o->policy_roots != NULL && o->policy_roots[i] != NULL; ++i) add_root(roots, &n, o->policy_roots[i]);
    static const char *const spice_dirs[] = {HASEL_NGSPICE_CODEMODEL_DIR, HASEL_NGSPICE_SCRIPT_DIR, NULL};
    const char *read_dirs[ROOTS_MAX + 2];
    size_t k = 0;
    for (size_t i = 0; roots[i] != NULL; ++i) read_dirs[k++] = roots[i];
    for (size_t i = 0; spice_dirs[i] != NULL; ++i) read_dirs[k++] = spice_dirs[i];
    read_dirs[k] = NULL;
    const hasel_sandbox_rules rules = {.read_dirs = read_dirs, .read_everything = o->trust_netlist,
                                       .require_landlock = !o->trust_netlist};
    char what[PATH_MAX + 16];
    snprintf(what, sizeof what, "netlist %s", netlist_path);
    const hasel_sandbox_limits lim = {o->wall_limit, o->memory_limit, what};
    const job_args args = {m, netlist_path, o};
    hasel_blob b;
    hasel_sandbox_report rep;
    int s = hasel_sandbox_run(&rules, &lim, child_job, (void *)&args, &b, o->raw_path != NULL ? keep_raw : NULL,
                              (void *)o->raw_path, &rep, err);
    if (s == HASEL_OK) {
        hasel_blob_reader rd;
        hasel_blob_reader_init(&rd, b.data, b.size);
        s = unpack(&rd, r, err);
        r->landlock_abi = rep.landlock_abi;
        r->child_peak_rss = rep.peak_rss;
    }
    hasel_blob_release(&b);
    return s;
}
