/* One transient per sweep value (see sweep.h). Each run is independent: the scene is copied,
 * changed, assembled into a model and integrated; the workspaces are made once per sweep. */
#include "sweep.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../fibre/breakdown.h"
#include "../fibre/force.h"
#include "../fibre/lens_modes.h"
#include "../report/cosim_report.h"
#include "../solve/cosim_scene.h"
#include "../solve/model.h"
#include "../solve/transient.h"
#include "../effects/effect.h"

int hasel_sweep_apply(hasel_scene *s, int parameter, double value, hasel_error *err)
{
    switch (parameter) {
    case HASEL_SWEEP_LOAD_FORCE: {
        const int st = hasel_effect_set(s, "load", "force", value, err);
        if (st != HASEL_OK) return st;
        break;
    }
    case HASEL_SWEEP_VOLTAGE: s->design.fibre.voltage = value; break;
    case HASEL_SWEEP_MASS: {
        const int st = hasel_effect_set(s, "load", "mass", value, err);
        if (st != HASEL_OK) return st;
        break;
    }
    case HASEL_SWEEP_RTOL: s->rtol = value; return HASEL_OK;
    case HASEL_SWEEP_MAX_STEP: s->max_step = value; return HASEL_OK;
    case HASEL_SWEEP_SCALE: {
        /* Geometric similarity: every length of the design times the value; materials and load stay. */
        hasel_fibre *f = &s->design.fibre;
        f->pouch_length *= value;
        f->electrode_length *= value;
        f->width *= value;
        f->thickness *= value;
        break;
    }
    default: return hasel_error_set(err, HASEL_EINVAL, "unknown sweep parameter %d", parameter);
    }
    return hasel_fibre_check(&s->design.fibre, err);
}

double hasel_sweep_static_strain(const hasel_scene *s, const hasel_transient_result *r)
{
    const double t_hold_end = s->ramp + s->hold;
    /* The mean over the last quarter of the hold, so that a ring that has not died out yet still
     * gives its equilibrium. */
    const double t_from = s->ramp + 0.75 * s->hold;
    double sum = 0.0;
    size_t count = 0;
    for (size_t i = 0; i < r->n && r->samples[i].time <= t_hold_end * (1 + 1e-12); ++i)
        if (r->samples[i].time >= t_from) {
            sum += r->samples[i].strain;
            ++count;
        }
    return count ? sum / count : r->samples[0].strain;
}

double hasel_sweep_release_time(const hasel_scene *s) { return s->ramp + 0.5 * s->hold; }

int hasel_sweep_release_velocity(const hasel_transient_result *r, double t_release, double *velocity,
                                 double *strain, double *force, double *isometric_force)
{
    size_t i0 = 0;
    while (i0 < r->n && r->samples[i0].time < t_release) ++i0;
    /* The sample recorded at the release is the first after it (the engine restarts there). */
    while (i0 + 1 < r->n && r->samples[i0 + 1].time <= t_release) ++i0;
    if (i0 == 0 || i0 + 2 >= r->n) return 0;
    *isometric_force = r->samples[i0 - 1].force;
    /* The first extremum of the velocity after the release: the release transient (the load's
     * acceleration, the charge's) is over when the velocity stops growing in magnitude. */
    size_t k = i0;
    const double sign = r->samples[i0 + 1].velocity >= r->samples[i0].velocity ? 1.0 : -1.0;
    while (k + 1 < r->n && sign * (r->samples[k + 1].velocity - r->samples[k].velocity) > 0.0) ++k;
    const hasel_sample *b = &r->samples[k];
    *velocity = b->velocity;
    *strain = b->strain;
    *force = b->force;
    if (k > i0 && k + 1 < r->n) {
        /* The vertex of the parabola through the extremum and its neighbours (Newton's form). */
        const hasel_sample *a = &r->samples[k - 1], *c = &r->samples[k + 1];
        const double d1 = (b->velocity - a->velocity) / (b->time - a->time);
        const double d2 = (c->velocity - b->velocity) / (c->time - b->time);
        const double f3 = (d2 - d1) / (c->time - a->time);
        if (f3 != 0.0) {
            const double tv = 0.5 * (a->time + b->time) - d1 / (2.0 * f3);
            if (tv > a->time && tv < c->time)
                *velocity = a->velocity + d1 * (tv - a->time) + f3 * (tv - a->time) * (tv - b->time);
        }
    }
    return 1;
}

/* The point's figures from its run. A ring-down that cannot be analysed (no oscillation, too few
 * samples in the hold, out of memory) is the sweep's error, not a silent zero in its table. */
static int record_point(const hasel_scene *s, const hasel_transient_result *r, hasel_ringdown_workspace *w,
                        hasel_lens_modes_workspace *lw, hasel_sweep_point *pt, hasel_error *err)
{
    const double t_hold_end = s->ramp + s->hold;
    pt->static_strain = hasel_sweep_static_strain(s, r);
    pt->reached = 0;
    pt->velocity = 0.0;
    if (s->sweep_record == HASEL_RECORD_SHORTENING_VELOCITY)
        pt->reached = hasel_sweep_release_velocity(r, hasel_sweep_release_time(s), &pt->velocity,
                                                   &pt->velocity_strain, &pt->velocity_force, &pt->isometric_force);
    pt->ring_ok = 0;
    if (s->sweep_record == HASEL_RECORD_RINGDOWN && w != NULL) {
        /* The free decay during the hold, after the ramp has ended. */
        size_t i0 = 0, i1 = 0;
        while (i0 < r->n && r->samples[i0].time < s->ramp) ++i0;
        i1 = i0;
        while (i1 < r->n && r->samples[i1].time <= t_hold_end) ++i1;
        size_t n = i1 > i0 ? i1 - i0 : 0;
        if (n > 0) {
            /* What the decay lost, and to what: impacts on the stops are not damping (a perfectly
             * inelastic stop takes the ring's energy at each hit whatever the damping is). */
            const hasel_sample *a = &r->samples[i0], *b = &r->samples[i1 - 1];
            pt->ring_impacts = b->impacts - a->impacts;
            pt->impact_loss = b->contact_loss - a->contact_loss;
            pt->damping_loss = b->dissipated - a->dissipated;
        }
        if (n < 8)
            return hasel_error_set(err, HASEL_EINVAL,
                                   "ring-down: the hold (%g s to %g s) has %zu samples, the analysis needs 8", s->ramp,
                                   t_hold_end, n);
        double *t = malloc(n * sizeof *t), *x = malloc(n * sizeof *x);
        int st = t != NULL && x != NULL ? HASEL_OK : hasel_error_set(err, HASEL_ENOMEM, "ring-down: out of memory");
        if (st == HASEL_OK) {
            for (size_t i = 0; i < n; ++i) {
                t[i] = r->samples[i0 + i].time;
                x[i] = r->samples[i0 + i].contraction;
            }
            st = hasel_ringdown_analyse(w, t, x, n, &pt->ring, err);
            pt->ring_ok = st == HASEL_OK && pt->ring.oscillates; /* not ringing is a result (ring.why) */
        }
        if (st == HASEL_OK && lw != NULL) {
            /* The lens's lowest mode at the static equilibrium the ring settles on, at the hold's
             * voltage. Not the last sample's angle: a ring of the paper's 5 ms ramp swings 0.47-1.29
             * rad about 0.87, and the lens's frequency at 1.18 rad is 5 % below the hold's (scale
             * 0.75, docs/dynamics.md 12); nor the ring's mean angle, which a nonlinear ring shifts
             * by an amount that depends on its damping, so on the size. */
            const hasel_sample *end = &r->samples[i1 - 1];
            hasel_pouch p;
            hasel_lens_mode mode;
            double alpha = end->alpha;
            st = hasel_pouch_init(&p, &s->design.fibre, err);
            if (st == HASEL_OK) st = hasel_load_equilibrium(s, &p, end->voltage, &alpha, err);
            if (st == HASEL_OK)
                st = hasel_lens_modes_lowest(lw, &p, alpha, end->voltage, s->design.film.youngs_modulus,
                                             s->design.liquid.density, s->design.liquid.viscosity, &mode, &pt->lens_found,
                                             err);
            if (st == HASEL_OK && pt->lens_found) {
                pt->lens_frequency = mode.omega / (2.0 * HASEL_PI);
                pt->lens_damping = mode.zeta_bulk + mode.zeta_wall;
            }
        }
        free(t);
        free(x);
        return st;
    }
    return HASEL_OK;
}

#define GRID 2001

/* Strain and force of a run on the fixed output grid (linear between its samples: events and drive
 * breakpoints add samples of their own, so two runs' samples do not line up). */
static void on_grid(const hasel_transient_result *r, double t_end, double *strain, double *force)
{
    size_t j = 0;
    for (size_t k = 0; k < GRID; ++k) {
        const double t = t_end * (double)k / (GRID - 1);
        while (j + 1 < r->n && r->samples[j + 1].time < t) ++j;
        const hasel_sample *a = &r->samples[j], *b = &r->samples[j + 1 < r->n ? j + 1 : j];
        const double w = b->time > a->time ? (t - a->time) / (b->time - a->time) : 0.0;
        strain[k] = a->strain + w * (b->strain - a->strain);
        force[k] = a->force + w * (b->force - a->force);
    }
}

static double l2_rel(const double *x, const double *ref)
{
    double num = 0.0, den = 0.0;
    for (size_t k = 0; k < GRID; ++k) {
        num += (x[k] - ref[k]) * (x[k] - ref[k]);
        den += ref[k] * ref[k];
    }
    return den > 0.0 ? sqrt(num / den) : sqrt(num);
}

/* The accuracy sweep's reference: the scene at rtol 1e-11, atol 1e-14, no step cap. */
static int reference_run(const hasel_scene *s, hasel_transient_result *r, double *strain, double *force,
                         double *wall, hasel_error *err)
{
    hasel_model m;
    int st = hasel_model_assemble(&m, s, err);
    const hasel_transient_options o = {1e-11, 1e-14, 0.0, s->t_end, GRID, s->wall_limit};
    if (st == HASEL_OK) st = hasel_transient_run(&m, &o, r, err);
    if (st != HASEL_OK) {
        hasel_error_prefix(err, "accuracy sweep: the reference run (rtol 1e-11)");
        return st;
    }
    on_grid(r, s->t_end, strain, force);
    *wall = r->stats.wall_s;
    return HASEL_OK;
}

int hasel_sweep_run(const hasel_scene *s, hasel_sweep_result *out, hasel_progress_fn progress, void *user,
                    hasel_error *err)
{
    if (s->sweep_count == 0) return hasel_error_set(err, HASEL_EINVAL, "%s: the sweep has no values", s->path);
    hasel_scene *copy = malloc(sizeof *copy);
    hasel_transient_result *r = hasel_transient_alloc();
    hasel_ringdown_workspace *w = s->sweep_record == HASEL_RECORD_RINGDOWN ? hasel_ringdown_alloc(4096) : NULL;
    hasel_lens_modes_workspace *lw = s->sweep_record == HASEL_RECORD_RINGDOWN ? hasel_lens_modes_alloc(0, 0) : NULL;
    int status = HASEL_OK;
    if (copy == NULL || r == NULL || (s->sweep_record == HASEL_RECORD_RINGDOWN && (w == NULL || lw == NULL)))
        status = hasel_error_set(err, HASEL_ENOMEM, "out of memory for the sweep");
    out->n = 0;
    hasel_pouch p;
    if (status == HASEL_OK) status = hasel_pouch_init(&p, &s->design.fibre, err);
    if (status == HASEL_OK) {
        double F = 0.0;
        status = hasel_force_energy(&p, s->capacitance, s->precision, p.fibre.alpha0, s->design.fibre.voltage, &F, NULL, err);
        out->blocked_force = s->count * F;
        hasel_kinematics k;
        hasel_geometry_eval(&p, p.alpha_end, &k);
        out->max_strain = k.strain;
        if (status == HASEL_OK && s->sweep_record == HASEL_RECORD_SHORTENING_VELOCITY && s->reference_strain >= k.strain)
            status = hasel_error_set(err, HASEL_ERANGE,
                                     "%s: [sweep] reference_strain = %g is not below the design's maximum strain %g",
                                     s->path, s->reference_strain, k.strain);
        if (status == HASEL_OK && s->sweep_record == HASEL_RECORD_SHORTENING_VELOCITY && !(s->reference_strain > 0.0))
            status = hasel_error_set(err, HASEL_ERANGE,
                                     "%s: [sweep] reference_strain = %g: the clamp must be inside the stroke (> 0)",
                                     s->path, s->reference_strain);
        if (status == HASEL_OK && s->sweep_record == HASEL_RECORD_SHORTENING_VELOCITY) {
            /* The quasi-static isometric force at the clamp, and dC/dx there (the driver-limited
             * closed form, docs/dynamics.md section 7). */
            status = hasel_geometry_alpha_from_strain(&p, s->reference_strain, &out->clamp_alpha, err);
            hasel_capacitance_value cv;
            if (status == HASEL_OK) status = s->capacitance->eval(&p, out->clamp_alpha, s->precision, &cv, err);
            if (status == HASEL_OK)
                status = hasel_force_energy(&p, s->capacitance, s->precision, out->clamp_alpha, s->design.fibre.voltage, &F, NULL, err);
            if (status == HASEL_OK) {
                hasel_kinematics kc;
                hasel_geometry_eval(&p, out->clamp_alpha, &kc);
                out->isometric_force = s->count * F;
                out->dcapacitance_dx = s->count * cv.dcapacitance / kc.dcontraction;
            }
        }
    }
    const int accuracy = s->sweep_record == HASEL_RECORD_ACCURACY;
    double *grid = accuracy ? malloc(4 * GRID * sizeof *grid) : NULL;
    if (status == HASEL_OK && accuracy && grid == NULL) status = hasel_error_set(err, HASEL_ENOMEM, "out of memory");
    if (status == HASEL_OK && accuracy) status = reference_run(s, r, grid, grid + GRID, &out->reference_wall_s, err);
    for (size_t i = 0; status == HASEL_OK && i < s->sweep_count; ++i) {
        *copy = *s;
        status = hasel_sweep_apply(copy, s->sweep_parameter, s->sweep_values[i], err);
        hasel_model m;
        if (status == HASEL_OK) status = hasel_model_assemble(&m, copy, err);
        if (status == HASEL_OK && s->sweep_record == HASEL_RECORD_SHORTENING_VELOCITY) {
            /* Hill: isometric at the reference strain until the release, then isotonic. A scaled
             * design's clamp angle is the same (the strain is scale-free). */
            m.clamp_alpha = out->clamp_alpha;
            m.clamp_release = hasel_sweep_release_time(copy);
            if (s->sweep_parameter == HASEL_SWEEP_SCALE || s->sweep_parameter == HASEL_SWEEP_VOLTAGE) {
                hasel_pouch pc;
                status = hasel_pouch_init(&pc, &copy->design.fibre, err);
                if (status == HASEL_OK)
                    status = hasel_geometry_alpha_from_strain(&pc, s->reference_strain, &m.clamp_alpha, err);
            }
        }
        const hasel_transient_options o = {copy->rtol, copy->atol, copy->max_step, copy->t_end, GRID, copy->wall_limit};
        if (status == HASEL_OK) status = hasel_transient_run(&m, &o, r, err);
        if (status != HASEL_OK) {
            hasel_error_prefix(err, "sweep value %g", s->sweep_values[i]);
            break;
        }
        hasel_sweep_point *pt = &out->points[out->n++];
        memset(pt, 0, sizeof *pt);
        pt->value = s->sweep_values[i];
        pt->load_force = hasel_load_force(copy);
        pt->balance_error_rel = r->books.balance_error_rel;
        pt->steps = r->stats.steps;
        pt->rhs_evals = r->stats.rhs_evals;
        pt->wall_s = r->stats.wall_s;
        status = record_point(copy, r, w, lw, pt, err);
        if (status != HASEL_OK) {
            out->n--; /* the point at fault is not a result */
            hasel_error_prefix(err, "sweep value %g", s->sweep_values[i]);
            break;
        }
        if (accuracy) {
            on_grid(r, s->t_end, grid + 2 * GRID, grid + 3 * GRID);
            pt->error_l2 = l2_rel(grid + 2 * GRID, grid);
            pt->error_force = l2_rel(grid + 3 * GRID, grid + GRID);
        }
        if (progress != NULL) progress(i + 1, s->sweep_count, user);
    }
    if (w != NULL) hasel_ringdown_free(w);
    hasel_lens_modes_free(lw);
    hasel_transient_free(r);
    free(grid);
    free(copy);
    return status;
}

/* The numbers of one netlist run (sweep.h): stroke, books, margins, charge time. */
static void record_netlist(const hasel_cosim_result *r, hasel_sweep_point *pt)
{
    hasel_cosim_books b;
    hasel_cosim_books_get(r, &b);
    pt->supply_J = b.supply;
    pt->driver_losses_J = b.driver_losses;
    pt->fibre_losses_J = b.fibre_losses;
    pt->closure_rel = b.closure_rel;
    double *m[3] = {&pt->margin_film, &pt->margin_liquid, &pt->margin_air};
    const hasel_cosim_series *sr = &r->series;
    for (size_t i = 0; i < r->nfibres; ++i) {
        if (r->fibre[i] != NULL && r->fibre[i]->max_strain > pt->stroke) pt->stroke = r->fibre[i]->max_strain;
        const double x[3] = {r->margins[i].film, r->margins[i].liquid, r->margins[i].air};
        for (int k = 0; k < 3; ++k)
            hasel_margin_lower(m[k], x[k]);
        double peak = 0.0;
        for (size_t k = 0; k < sr->n; ++k) peak = fmax(peak, fabs(sr->v[k * sr->nfibres + i]));
        for (size_t k = 0; peak > 0.0 && k < sr->n; ++k)
            if (fabs(sr->v[k * sr->nfibres + i]) >= 0.9 * peak) {
                /* Linear between the two points either side of the crossing. */
                double t = sr->t[k];
                if (k > 0) {
                    const double a = fabs(sr->v[(k - 1) * sr->nfibres + i]), c = fabs(sr->v[k * sr->nfibres + i]);
                    if (c > a) t = sr->t[k - 1] + (0.9 * peak - a) / (c - a) * (sr->t[k] - sr->t[k - 1]);
                }
                if (t > pt->charge_time) pt->charge_time = t;
                break;
            }
    }
}

int hasel_sweep_netlist_run(const hasel_scene *s, hasel_sweep_result *out, hasel_progress_fn progress, void *user,
                            hasel_error *err)
{
    out->n = 0;
    int st = HASEL_OK;
    for (size_t i = 0; st == HASEL_OK && i < s->sweep_count; ++i) {
        char params[sizeof s->netlist_params + 96];
        snprintf(params, sizeof params, "%s%s%s=%.17g", s->netlist_params, s->netlist_params[0] ? " " : "",
                 s->sweep_netlist_param, s->sweep_values[i]);
        const hasel_cosim_scene_extra x = {NULL, 0, NULL, params, NULL, NULL, 0};
        hasel_cosim_result *r = hasel_cosim_alloc();
        st = r != NULL ? hasel_cosim_scene_run(s, &x, NULL, r, err)
                       : hasel_error_set(err, HASEL_ENOMEM, "out of memory for the sweep");
        if (st == HASEL_OK) {
            hasel_sweep_point *pt = &out->points[out->n++];
            memset(pt, 0, sizeof *pt);
            pt->value = s->sweep_values[i];
            pt->load_force = hasel_load_force(s);
            pt->wall_s = r->wall_s;
            pt->steps = (long)r->npoints;
            record_netlist(r, pt);
        } else {
            hasel_error_prefix(err, "sweep value %s=%g", s->sweep_netlist_param, s->sweep_values[i]);
        }
        hasel_cosim_free(r);
        if (st == HASEL_OK && progress != NULL) progress(i + 1, s->sweep_count, user);
    }
    return st;
}
