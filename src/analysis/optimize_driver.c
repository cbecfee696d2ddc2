/* The driver tier (see optimize_driver.h): a source behind a time-varying resistance and a saturating
 * current limit, fitted to three held-fibre co-simulations of the driver netlist per voltage level,
 * and candidates on the ideal-source transient behind it. */
#include "optimize_driver.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../solve/cosim_scene.h"
#include "optimize_circuit.h"
#include "../optimize/distribute.h"


/* Output samples of a candidate's transient: the peaks are read from them (enough that a peak
 * between two samples moves the reading by well under a percent, tests/optimize/test_driver.c). */
#define DRIVER_SAMPLES 1201

struct hasel_driver {
    size_t nlevels;
    double t_end;
    hasel_driver_level *level;
};

typedef struct {
    const hasel_scene *s;
    double vmin, vmax;
    size_t nlevels;
} characterise_ctx;

typedef struct {
    double alpha; /* where the fibre is held */
} hold_path;

static int held(void *user, size_t fibre, double t, double *alpha, double *rate)
{
    (void)fibre;
    (void)t;
    *alpha = ((const hold_path *)user)->alpha;
    *rate = 0.0;
    return 0;
}

/* Value of the co-simulated series (fibre 0) at t, linear between accepted points. */
static void series_at(const hasel_cosim_series *sr, double t, double *v, double *i, size_t *cursor)
{
    const size_t nf = sr->nfibres;
    size_t k = *cursor;
    while (k + 1 < sr->n && sr->t[k + 1] < t) ++k;
    *cursor = k;
    if (k + 1 >= sr->n || sr->t[k + 1] <= sr->t[k]) {
        *v = sr->v[k * nf];
        *i = sr->i[k * nf];
        return;
    }
    const double q = fmin(fmax((t - sr->t[k]) / (sr->t[k + 1] - sr->t[k]), 0.0), 1.0);
    *v = sr->v[k * nf] + q * (sr->v[(k + 1) * nf] - sr->v[k * nf]);
    *i = sr->i[k * nf] + q * (sr->i[(k + 1) * nf] - sr->i[k * nf]);
}

/* One held-fibre run of the netlist at the level's voltage. */
static int held_run(const hasel_scene *s, const hasel_fibre *f, double alpha, int count_scale, hasel_cosim_result *r,
                    double *cap, hasel_error *err)
{
    hasel_scene *sc = malloc(sizeof *sc);
    if (sc == NULL) return hasel_error_set(err, HASEL_ENOMEM, "driver tier: out of memory");
    hold_path hp = {alpha};
    const hasel_cosim_scene_extra x = {NULL, 0, NULL, NULL, held, &hp, 0};
    hasel_model m;
    int st = hasel_circuit_scene(s, f, sc, err);
    sc->count *= count_scale;
    if (st == HASEL_OK) st = hasel_cosim_scene_run(sc, &x, &m, r, err);
    if (st == HASEL_OK) {
        hasel_capacitance_value cv;
        st = m.capacitance->eval(&m.pouch, alpha, m.precision, &cv, err);
        *cap = m.count * cv.capacitance + m.stray_capacitance;
    }
    if (st == HASEL_OK && (r->nfibres != 1 || r->series.n < 2))
        st = hasel_error_set(err, HASEL_EINVAL, "%s: the driver tier needs a netlist with one fibre (it has %zu)", s->netlist,
                             r->nfibres);
    free(sc);
    return st;
}

/* One held run resampled onto the level grid: the item the characterisation spreads over ranks
 * (a level's loads may run on several ranks). Doubles only. */
typedef struct {
    double voltage, capacitance;
    double supply; /* J, the netlist's sources' net energy (hasel_cosim_result.supply) */
    double v[HASEL_DRIVER_GRID], i[HASEL_DRIVER_GRID];
    /* Over each grid interval, from the accepted points (a fast edge falls between grid times):
     * the integrals of v i and i^2 while charging (i > 0, [0]) and discharging ([1]). */
    double vi[2][HASEL_DRIVER_GRID], ii[2][HASEL_DRIVER_GRID];
} held_series;

/* The interval integrals of held_series from the accepted points of fibre 0. */
static void interval_integrals(const hasel_cosim_series *sr, double dt, held_series *h)
{
    const size_t nf = sr->nfibres;
    for (size_t j = 0; j + 1 < sr->n; ++j) {
        const double t0 = sr->t[j], t1 = sr->t[j + 1], v0 = sr->v[j * nf], v1 = sr->v[(j + 1) * nf];
        const double i0 = sr->i[j * nf], i1 = sr->i[(j + 1) * nf];
        if (!(t1 > t0)) continue;
        const double k = floor(0.5 * (t0 + t1) / dt);
        const size_t at = k < 0.0 ? 0 : k > HASEL_DRIVER_GRID - 2 ? HASEL_DRIVER_GRID - 2 : (size_t)k;
        const int side = i0 + i1 < 0.0;
        h->vi[side][at] += 0.5 * (v0 * i0 + v1 * i1) * (t1 - t0);
        h->ii[side][at] += 0.5 * (i0 * i0 + i1 * i1) * (t1 - t0);
    }
}

static double level_voltage(const characterise_ctx *c, size_t level)
{
    return c->nlevels > 1 ? c->vmin + (c->vmax - c->vmin) * (double)level / (double)(c->nlevels - 1) : c->vmin;
}

/* The loads of a level: the fibre held at rest, at the stop, and BIG_LOAD fibres held at the stop in
 * parallel. The first two span the capacitances a stroke passes through; the third draws what a
 * zipping fibre draws (its v dC/dt: the paper's design on an ideal 6 kV ramp peaks at 1.4 mA, 30
 * times what its stop capacitance alone takes on that ramp), so that a driver's current limit shows
 * in the characterisation where a candidate would meet it. */
#define NLOADS 3
#define BIG_LOAD 32

/* Item NLOADS l + j: level l, load j. */
static int characterise(void *user, size_t index, void *out, hasel_error *err)
{
    const characterise_ctx *c = user;
    held_series *h = out;
    memset(h, 0, sizeof *h);
    h->voltage = level_voltage(c, index / NLOADS);
    const size_t load = index % NLOADS;
    hasel_fibre f = c->s->design.fibre;
    f.voltage = h->voltage;
    hasel_pouch p;
    int st = hasel_pouch_init(&p, &f, err);
    hasel_cosim_result *r = hasel_cosim_alloc();
    if (r == NULL) st = hasel_error_set(err, HASEL_ENOMEM, "driver tier: out of memory");
    if (st == HASEL_OK)
        st = held_run(c->s, &f, load > 0 ? p.alpha_end : f.alpha0, load == 2 ? BIG_LOAD : 1, r, &h->capacitance, err);
    if (st == HASEL_OK) {
        h->supply = r->supply;
        const double dt = c->s->t_end / (HASEL_DRIVER_GRID - 1);
        size_t cursor = 0;
        for (size_t k = 0; k < HASEL_DRIVER_GRID; ++k) series_at(&r->series, (double)k * dt, &h->v[k], &h->i[k], &cursor);
        interval_integrals(&r->series, dt, h);
    }
    if (st != HASEL_OK) hasel_error_prefix(err, "driver tier, characterising at %.6g V", h->voltage);
    hasel_cosim_free(r);
    return st;
}

/* The reduced source's current for a drop d = v_th - v behind R: d / R, or where the driver limits
 * its current (lim > 0: charging [0], discharging [1]) a saturating source I tanh(d / (R I)), which
 * is d / R for a small drop and I for a large one (what a converter's current loop, or an
 * optocoupler's transistor, gives). The transient's charge state runs the same (transient.c). */
static double limited_current(double d, double r, const double lim[2])
{
    const double l = d > 0.0 ? lim[0] : lim[1];
    return l > 0.0 ? l * tanh(d / (r * l)) : d / r;
}

/* The inverse: the drop R x(i) a current i needs, x(i) = I atanh(i / I) with a limit, else i. */
static double drop_current(double i, const double lim[2])
{
    const double l = i > 0.0 ? lim[0] : lim[1];
    return l > 0.0 ? l * atanh(fmax(fmin(i / l, 1.0 - 1e-12), -1.0 + 1e-12)) : i;
}

/* R and v_th at each time from the loads there (v_x = v_th - R x(i_x), a line through the loads'
 * points by least squares: a driver whose output path changes, an optocoupler that opens, has
 * another R at another time), and where the loads draw one current (at t = 0, at a limit, with no
 * current) the R of all times together; then v_th the loads' mean of v + R x. */
static void fit_thevenin(const held_series *h, double t_end, const double lim[2], hasel_driver_level *L)
{
    double num = 0.0, den = 0.0, peak = 0.0;
    for (size_t k = 0; k < HASEL_DRIVER_GRID; ++k)
        for (int x = 0; x < NLOADS; ++x) {
            peak = fmax(peak, fabs(h[x].i[k]));
            for (int y = x + 1; y < NLOADS; ++y) {
                const double dx = drop_current(h[x].i[k], lim), dy = drop_current(h[y].i[k], lim);
                num += (h[y].v[k] - h[x].v[k]) * (dx - dy);
                den += (dx - dy) * (dx - dy);
            }
        }
    L->resistance = den > 0.0 ? fmax(num / den, 0.0) : 0.0;
    L->current_limit[0] = lim[0];
    L->current_limit[1] = lim[1];
    /* An RC far below the run is an ideal source: the charge state would only add stiffness. A
     * limited source keeps an R whose RC the engine resolves (model.c: above 5e-5 of the drive's
     * time), so that the limit has a charge state to act on. */
    const int limited = lim[0] > 0.0 || lim[1] > 0.0;
    if (limited) L->resistance = fmax(L->resistance, 1e-4 * t_end / L->c_low);
    else if (L->resistance * L->c_low < 1e-6 * t_end) L->resistance = 0.0;
    const double r_floor = (limited ? 1e-4 : 1e-6) * t_end / L->c_low;
    for (size_t k = 0; k < HASEL_DRIVER_GRID; ++k) {
        double x[NLOADS], mx = 0.0, mv = 0.0;
        for (int j = 0; j < NLOADS; ++j) {
            x[j] = drop_current(h[j].i[k], lim);
            mx += x[j] / NLOADS;
            mv += h[j].v[k] / NLOADS;
        }
        double sxx = 0.0, sxv = 0.0;
        for (int j = 0; j < NLOADS; ++j) {
            sxx += (x[j] - mx) * (x[j] - mx);
            sxv += (x[j] - mx) * (h[j].v[k] - mv);
        }
        /* The loads' currents apart by 1e-3 of the largest: enough to tell R from the samples' noise. */
        double r = L->resistance;
        if (L->resistance > 0.0 && sxx > NLOADS * 1e-6 * peak * peak) r = fmax(-sxv / sxx, r_floor);
        L->rth[k] = r;
        L->vth[k] = mv + r * mx;
    }
}

/* The reduced model of L run on a fixed capacitance c from the load's own starting voltage: its
 * voltage against the netlist's over the grid, rms relative to the level's voltage. Implicit Euler
 * in SUB substeps per grid step (Newton on the saturating current; one step when it is linear). */
static double replay_error(const hasel_driver_level *L, const held_series *h, double t_end)
{
    enum { SUB = 8 };
    const double dt = t_end / (HASEL_DRIVER_GRID - 1), hs = dt / SUB, c = h->capacitance;
    const double *lim = L->current_limit;
    double v = h->v[0], sq = 0.0;
    for (size_t k = 0; k + 1 < HASEL_DRIVER_GRID; ++k) {
        for (int j = 1; j <= SUB; ++j) {
            const double q = (double)j / SUB, vth = L->vth[k] + q * (L->vth[k + 1] - L->vth[k]);
            const double r = L->resistance > 0.0 ? L->rth[k] + q * (L->rth[k + 1] - L->rth[k]) : 0.0;
            if (!(r > 0.0)) {
                v = vth;
                continue;
            }
            double w = v; /* g(w) = w - v - hs/c i(vth - w), increasing in w */
            for (int it = 0; it < 6; ++it) {
                const double d = vth - w, l = d > 0.0 ? lim[0] : lim[1];
                const double slope = l > 0.0 ? 1.0 / (r * cosh(d / (r * l)) * cosh(d / (r * l))) : 1.0 / r;
                const double g = w - v - hs / c * limited_current(d, r, lim);
                w -= g / (1.0 + hs / c * slope);
                if (!(l > 0.0)) break; /* linear: exact in one */
            }
            v = w;
        }
        sq += (v - h->v[k + 1]) * (v - h->v[k + 1]);
    }
    return sqrt(sq / (HASEL_DRIVER_GRID - 1)) / L->voltage;
}

static double replay_worst(const hasel_driver_level *L, const held_series *h, double t_end)
{
    double e = 0.0;
    for (int x = 0; x < NLOADS; ++x) e = fmax(e, replay_error(L, &h[x], t_end));
    return e;
}

/* The supply's books: the netlist's sources deliver E = E_0 + G - s B, G and B what the reduced
 * source (its output v + R i) gives and takes back, E_0 the driver's own consumption and s in
 * [0, 1] the share of B its supply recovers: two unknowns from the two fibre loads (the many-fibre
 * load is left out: it holds the driver at its limit, where the driver's own consumption is not a
 * charging fibre's). */
static void fit_supply(const held_series *h, hasel_driver_level *L)
{
    double rest[2], back[2];
    for (int x = 0; x < 2; ++x) {
        double g = 0.0;
        back[x] = 0.0;
        for (size_t k = 0; k + 1 < HASEL_DRIVER_GRID; ++k) {
            const double r = L->resistance > 0.0 ? 0.5 * (L->rth[k] + L->rth[k + 1]) : 0.0;
            g += h[x].vi[0][k] + r * h[x].ii[0][k];
            back[x] -= h[x].vi[1][k] + r * h[x].ii[1][k];
        }
        rest[x] = h[x].supply - g; /* = E_0 - s B */
    }
    const double db = back[1] - back[0];
    L->return_share = fabs(db) > 1e-6 * fmax(fabs(back[0]), fabs(back[1])) && db != 0.0
                          ? fmin(fmax(-(rest[1] - rest[0]) / db, 0.0), 1.0)
                          : 1.0;
    L->quiescent_energy = 0.5 * (rest[0] + rest[1] + L->return_share * (back[0] + back[1]));
}

/* One level from its loads. First the plain Thevenin fit; where it misses the loads' voltages by
 * more than 1e-3, the saturating fit: the charging limit, then the discharging one, each tried at
 * LIMITS multiples of the largest current any load drew, keeping the one whose model runs the loads
 * closest to the netlist (a driver that limits its current holds the loads near one current while
 * their voltages differ, which no resistance explains). On a driver without a limit the plain fit
 * is exact and kept, so that a candidate that draws more than every load is not held to their
 * largest current. */
static void fit_level(const held_series *h, double t_end, hasel_driver_level *L)
{
    static const double LIMITS[] = {1.0005, 1.002, 1.01, 1.03, 1.1, 1.3, 2.0};
    memset(L, 0, sizeof *L);
    L->voltage = h[0].voltage;
    L->c_low = h[0].capacitance;
    L->c_high = h[1].capacitance;
    L->c_big = h[2].capacitance;
    double peak[2] = {0.0, 0.0};
    for (int x = 0; x < NLOADS; ++x)
        for (size_t k = 0; k < HASEL_DRIVER_GRID; ++k) {
            peak[0] = fmax(peak[0], h[x].i[k]);
            peak[1] = fmax(peak[1], -h[x].i[k]);
        }
    double lim[2] = {0.0, 0.0};
    fit_thevenin(h, t_end, lim, L);
    L->fit_error = replay_worst(L, h, t_end);
    hasel_driver_level trial = *L; /* about 10 kB */
    for (int side = 0; L->fit_error > 1e-3 && side < 2; ++side) {
        const double kept = lim[side];
        double best = kept;
        for (size_t j = 0; peak[side] > 0.0 && j < sizeof LIMITS / sizeof LIMITS[0]; ++j) {
            lim[side] = LIMITS[j] * peak[side];
            fit_thevenin(h, t_end, lim, &trial);
            trial.fit_error = replay_worst(&trial, h, t_end);
            if (trial.fit_error < L->fit_error) {
                *L = trial;
                best = lim[side];
            }
        }
        lim[side] = best;
    }
    fit_supply(h, L);
}

int hasel_driver_alloc(hasel_driver **out, const hasel_scene *s, size_t nlevels, double vmin, double vmax,
                       hasel_error *err)
{
    *out = NULL;
    if (nlevels < 1 || !(vmin > 0.0) || !(vmax >= vmin))
        return hasel_error_set(err, HASEL_EINVAL, "driver tier: %zu levels over [%g, %g] V", nlevels, vmin, vmax);
    if (vmax == vmin) nlevels = 1;
    hasel_driver *d = calloc(1, sizeof *d);
    if (d != NULL) d->level = calloc(nlevels, sizeof *d->level);
    if (d == NULL || d->level == NULL) {
        hasel_driver_free(d);
        return hasel_error_set(err, HASEL_ENOMEM, "driver tier: out of memory");
    }
    d->nlevels = nlevels;
    d->t_end = s->t_end;
    characterise_ctx c = {s, vmin, vmax, nlevels};
    held_series *h = malloc(NLOADS * nlevels * sizeof *h);
    int st = h != NULL ? hasel_mpi_map_items(NLOADS * nlevels, sizeof *h, characterise, &c, h, err)
                       : hasel_error_set(err, HASEL_ENOMEM, "driver tier: out of memory");
    for (size_t l = 0; st == HASEL_OK && l < nlevels; ++l) fit_level(&h[NLOADS * l], s->t_end, &d->level[l]);
    free(h);
    if (st != HASEL_OK) {
        hasel_driver_free(d);
        return st;
    }
    *out = d;
    return HASEL_OK;
}

void hasel_driver_free(hasel_driver *d)
{
    if (d == NULL) return;
    free(d->level);
    free(d);
}

const hasel_driver_level *hasel_driver_levels(const hasel_driver *d, size_t *count)
{
    *count = d->nlevels;
    return d->level;
}

/* Is the waveform a trapezoid 0 -> V -> 0 (the ideal source of drive.h)? The corners are read off
 * the grid, refined by intersecting the straight segments, and every grid value must lie within
 * 1e-4 V of the trapezoid: then the transient steps it with its kinks as breakpoints, without
 * stopping at every output sample as it must for a tabulated input. */
static void find_trapezoid(hasel_driver_input *in)
{
    const size_t n = HASEL_DRIVER_GRID;
    double vmax = 0.0;
    for (size_t k = 0; k < n; ++k) vmax = fmax(vmax, in->v[k]);
    in->trapezoid = 0;
    if (!(vmax > 0.0) || fabs(in->v[0]) > 1e-4 * vmax) return;
    const double tol = 1e-4 * vmax;
    size_t up = 0, down = n - 1;
    while (up < n && in->v[up] < vmax - tol) ++up;       /* first grid point on the plateau */
    while (down > up && in->v[down] < vmax - tol) --down; /* last one */
    if (up == 0 || up >= n) return;
    /* The ramp: through (0, 0) and the slope of the grid segment before the plateau. */
    const double slope_up = (in->v[up - 1] - in->v[up >= 2 ? up - 2 : 0]) / (up >= 2 ? in->dt : 1.0);
    const double ramp = slope_up > 0.0 ? vmax / slope_up : (double)up * in->dt;
    double hold = 0.0, fall = 0.0;
    if (down + 1 < n) {
        size_t z = down + 1;
        while (z < n && in->v[z] > tol) ++z;
        if (z >= n) return;
        /* The fall: from the plateau's end to the first zero, from the segment's slope. */
        const double slope_dn = down + 2 < n ? (in->v[down + 2] - in->v[down + 1]) / in->dt : 0.0;
        const double t_zero = (double)z * in->dt;
        fall = slope_dn < 0.0 ? fmin(vmax / -slope_dn, t_zero - (double)down * in->dt) : 0.0;
        const double t_fall_start = slope_dn < 0.0 ? (double)(down + 1) * in->dt - (vmax - in->v[down + 1]) / -slope_dn
                                                  : (double)down * in->dt;
        hold = fmax(t_fall_start - ramp, 0.0);
    } else {
        hold = 10.0 * (double)n * in->dt; /* holds to the end */
    }
    in->shape = (hasel_drive){.voltage = vmax, .ramp = ramp, .hold = hold, .fall = fall};
    for (size_t k = 0; k < n; ++k) {
        double v, dv;
        hasel_drive_eval(&in->shape, (double)k * in->dt, &v, &dv);
        if (fabs(v - in->v[k]) > 10.0 * tol) return;
    }
    in->trapezoid = 1;
}

void hasel_driver_input_at(const hasel_driver *d, double voltage, hasel_driver_input *in)
{
    size_t j = 0;
    while (j + 2 < d->nlevels && d->level[j + 1].voltage < voltage) ++j;
    const hasel_driver_level *a = &d->level[j], *b = &d->level[j + 1 < d->nlevels ? j + 1 : j];
    /* Between two levels: their waveforms per volt and their resistances, mixed linearly; outside
     * the levels, the nearest one's per volt. */
    double q = b->voltage > a->voltage ? (voltage - a->voltage) / (b->voltage - a->voltage) : 0.0;
    q = fmin(fmax(q, 0.0), 1.0);
    in->dt = d->t_end / (HASEL_DRIVER_GRID - 1);
    in->resistance = (1.0 - q) * a->resistance + q * b->resistance;
    for (int x = 0; x < 2; ++x) {
        /* A limit found at one level only is the other's too (its loads did not reach it there). */
        const double la = a->current_limit[x] > 0.0 ? a->current_limit[x] : b->current_limit[x];
        const double lb = b->current_limit[x] > 0.0 ? b->current_limit[x] : a->current_limit[x];
        in->current_limit[x] = (1.0 - q) * la + q * lb;
    }
    /* The driver's own consumption goes as V^2 (a divider, its capacitors); the share as it is. */
    in->quiescent_energy = voltage * voltage *
                           ((1.0 - q) * a->quiescent_energy / (a->voltage * a->voltage) +
                            q * b->quiescent_energy / (b->voltage * b->voltage));
    in->return_share = (1.0 - q) * a->return_share + q * b->return_share;
    in->varying = 0;
    for (size_t k = 0; k < HASEL_DRIVER_GRID; ++k) {
        in->v[k] = voltage * ((1.0 - q) * a->vth[k] / a->voltage + q * b->vth[k] / b->voltage);
        in->r[k] = (1.0 - q) * a->rth[k] + q * b->rth[k];
        if (fabs(in->r[k] - in->resistance) > 1e-6 * in->resistance) in->varying = 1;
    }
    find_trapezoid(in);
}

/* Linear between the grid's samples y (step dt); the ends held. */
static void grid_eval(const double *y, double dt, double t, double *v, double *dvdt)
{
    const double x = t / dt;
    if (!(x > 0.0)) {
        *v = y[0];
        *dvdt = (y[1] - y[0]) / dt;
        return;
    }
    size_t k = (size_t)x;
    if (k >= HASEL_DRIVER_GRID - 1) {
        *v = y[HASEL_DRIVER_GRID - 1];
        *dvdt = 0.0;
        return;
    }
    const double q = x - (double)k;
    *dvdt = (y[k + 1] - y[k]) / dt;
    *v = y[k] + q * (y[k + 1] - y[k]);
}

void hasel_driver_input_eval(void *user, double t, double *v, double *dvdt)
{
    const hasel_driver_input *in = user;
    grid_eval(in->v, in->dt, t, v, dvdt);
}

void hasel_driver_resistance_eval(void *user, double t, double *r, double *drdt)
{
    const hasel_driver_input *in = user;
    grid_eval(in->r, in->dt, t, r, drdt);
}

void hasel_dynamic_figures_of(const hasel_transient_result *r, double target_strain, hasel_dynamic_figures *out)
{
    memset(out, 0, sizeof *out);
    out->charge_time = INFINITY;
    out->run_strain = r->n > 0 ? r->max_strain : 0.0;
    out->supply_energy = r->books.supply;
    out->film_margin = r->min_film_margin;
    out->liquid_margin = r->min_liquid_margin;
    out->air_margin = r->min_air_margin;
    const double goal = 0.9 * target_strain;
    for (size_t i = 0; i < r->n; ++i) {
        const hasel_sample *p = &r->samples[i];
        out->peak_current = fmax(out->peak_current, fabs(p->current));
        out->peak_power = fmax(out->peak_power, p->voltage * p->current);
        if (goal > 0.0 && !isfinite(out->charge_time) && p->strain >= goal) {
            out->charge_time = p->time;
            if (i > 0 && p->strain > r->samples[i - 1].strain) {
                const hasel_sample *o = &r->samples[i - 1];
                out->charge_time = o->time + (goal - o->strain) / (p->strain - o->strain) * (p->time - o->time);
            }
        }
    }
}

int hasel_driver_eval(const hasel_driver *d, const hasel_scene *s, const hasel_fibre *f, double target_strain,
                      hasel_dynamic_figures *out, hasel_error *err)
{
    hasel_scene *sc = malloc(sizeof *sc);
    hasel_driver_input *in = malloc(sizeof *in);
    hasel_transient_result *r = hasel_transient_alloc();
    int st = sc && in && r ? HASEL_OK : hasel_error_set(err, HASEL_ENOMEM, "driver tier: out of memory");
    hasel_model m;
    if (st == HASEL_OK) {
        *sc = *s;
        hasel_scene_set_fibre(sc, f);
        st = hasel_model_assemble(&m, sc, err);
    }
    if (st == HASEL_OK) {
        hasel_driver_input_at(d, f->voltage, in);
        if (in->trapezoid && !in->varying) m.drive = in->shape;
        else {
            m.input = hasel_driver_input_eval;
            m.input_user = in;
        }
        m.series_resistance = in->resistance;
        if (in->varying && in->resistance > 0.0) {
            m.resistance_input = hasel_driver_resistance_eval;
            m.resistance_user = in;
        }
        m.current_limit[0] = in->current_limit[0];
        m.current_limit[1] = in->current_limit[1];
        m.monitor_breakdown = 1; /* the margins over the run */
        const hasel_transient_options o = {s->rtol, s->atol, s->max_step, s->t_end, DRIVER_SAMPLES, s->wall_limit};
        st = hasel_transient_run(&m, &o, r, err);
    }
    if (st == HASEL_OK) {
        hasel_dynamic_figures_of(r, target_strain, out);
        /* Booked as the netlist's sources are (fit_supply): what the reduced source delivers, the
         * share of what the fibre gives back that the supply does not recover, and the driver's own. */
        out->supply_energy = fmax(r->books.supply + (1.0 - in->return_share) * r->books.returned + in->quiescent_energy, 0.0);
    } else hasel_error_prefix(err, "driver tier");
    hasel_transient_free(r);
    free(in);
    free(sc);
    return st;
}
