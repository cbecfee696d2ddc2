/* The lens's modes as states of the dynamics (docs/dynamics.md section 13): a reduced-order fibre,
 * the zipping coordinate plus the lowest modes of the lens that the zipping drives (fibre/
 * lens_modes.c: pinned tensioned films, the liquid's potential flow, Lamb's bulk and the Stokes
 * layer's damping). The coupling is the kinetic energy's cross term between the zipping's flow and
 * each mode's: T = 1/2 M v^2 + sum b_i v qdot_i + 1/2 sum m_i qdot_i^2. With the mode's momentum
 * over its mass, P_i = qdot_i + beta_i v (beta_i = b_i / m_i), as its state, T splits into
 * 1/2 (M - sum m_i beta_i^2) v^2 + 1/2 sum m_i P_i^2 and Lagrange's equations are
 *     dq_i/dt = P_i - beta_i v,   m_i dP_i/dt = -k_i q_i - c_i (P_i - beta_i v),
 *     (M - sum m beta^2) dv/dt = F - c v + sum beta_i (k_i q_i + c_i P_i) - sum c_i beta_i^2 v:
 * a (negative) mass, a force of the states alone and a damping, as effect.h's terms are; the
 * store is 1/2 sum m P^2 + 1/2 sum k q^2 (with the negative mass's 1/2 m beta^2 v^2 the exact
 * T + U), the loss sum c_i (P_i - beta_i v)^2 (its terms' c beta^2 v^2 plus state_loss). Every
 * coefficient is frozen at one state, the hold: the equilibrium under the load at the drive's
 * voltage, where a ring-down rings; constant coefficients keep the books exact. */
#include "effect.h"

#include <math.h>
#include <string.h>

#include "../fibre/force.h"
#include "../fibre/lens_modes.h"
#include "../scene/scene.h"

#define SEARCH_MODES 12  /* modes solved for; the lowest coupled HASEL_LENS_MODES_MAX are kept */
#define MASS_GRID 64
#define MASS_MARGIN 0.05 /* the reduced mass must keep this share of the lumped one on the stroke */

static const hasel_effect_key lens_keys[] = {
    HASEL_EFFECT_SWITCH("lens_modes", 0),
};

static int lens_wanted(const hasel_scene *s) { return hasel_effect_switch_on(s, "lens_modes"); }

/* The zipping's normal velocity of the films per unit contraction rate, at the lens's point theta
 * (the arcs' points at fixed relative position, the seal at rest: effects/inertia.c's kinematics,
 * with the lens's translation kept: the modes see all of the zipping's flow). */
typedef struct {
    double a, Rc, dRc, dle, dx;
} zip_motion;

static double zip_normal_rate(const void *user, int arc, double theta)
{
    (void)arc; /* the lower film is the upper's mirror, and so is its motion */
    const zip_motion *z = user;
    const double sa = sin(z->a), ca = cos(z->a), st = sin(theta), ct = cos(theta), tau = theta / z->a;
    const double vx = z->dle + z->dRc * sa + z->Rc * ca + z->dRc * st + z->Rc * tau * ct;
    const double vy = -z->dRc * ca + z->Rc * sa + z->dRc * ct - z->Rc * tau * st;
    return (vx * st + vy * ct) / z->dx;
}

/* The voltage the modes are frozen at: the ramp's plateau, or the other waveforms' peak (as the
 * model takes it, solve/model.c). */
static double hold_voltage(const hasel_scene *s)
{
    const hasel_drive d = {s->design.fibre.voltage, s->ramp, s->hold, s->fall, s->waveform, s->frequency, s->amplitude, s->offset,
                           s->duty, s->drive_points, s->drive_npoints};
    return d.waveform == HASEL_WAVE_RAMP ? d.voltage : hasel_drive_peak(&d);
}

static int lens_setup(void *pv, const hasel_scene *s, const hasel_pouch *pouch, hasel_error *err)
{
    hasel_lens_modes_params *p = pv;
    memset(p, 0, sizeof *p);
    if (!hasel_effect_switch_on(s, "inertia") || hasel_effect_switch_on(s, "film_compliance"))
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: lens_modes needs inertia on and film_compliance off (the modes couple to the "
                               "zipping coordinate through the liquid's kinetic energy)",
                               s->path);
    if (s->drive_kind != HASEL_DRIVE_IDEAL)
        return hasel_error_set(err, HASEL_EINVAL,
                               "%s: lens_modes needs an ideal drive (its modes are frozen at the drive's voltage)", s->path);
    /* (analysis = frequency_response refuses it, as every effect with states of its own:
     * analysis/freqresp.c.) */
    const hasel_material *liq = &s->design.liquid;
    if (!(liq->density > 0.0))
        return hasel_error_set(err, HASEL_EINVAL, "%s: lens_modes is on but the liquid '%s' has no density", s->path,
                               liq->name);
    const double v = hold_voltage(s);
    if (!(v > 0.0))
        return hasel_error_set(err, HASEL_EINVAL, "%s: lens_modes needs a drive voltage above 0 (the films' tension)",
                               s->path);
    double a = 0.0;
    int st = hasel_load_equilibrium(s, pouch, v, &a, err);
    if (st != HASEL_OK) return st;
    hasel_kinematics k;
    hasel_geometry_eval(pouch, a, &k);
    const double T = hasel_force_zipping_tension(&pouch->fibre, a, v);
    const zip_motion z = {a, k.free_length / (2.0 * a), (k.dfree * a - k.free_length) / (2.0 * a * a), k.dzipped,
                          k.dcontraction};
    const double E = s->design.film.youngs_modulus;
    const hasel_lens_state ls = {z.Rc, fmin(a, 0.5 * 3.14159265358979323846), T,
                                 E > 0.0 ? E * pouch->fibre.thickness : 0.0, liq->density,
                                 liq->viscosity > 0.0 ? liq->viscosity : 0.0, zip_normal_rate, &z};
    hasel_lens_modes_workspace *w = hasel_lens_modes_alloc(0, 0);
    if (w == NULL) return hasel_error_set(err, HASEL_ENOMEM, "lens_modes: out of memory for the lens's modes");
    hasel_lens_mode modes[SEARCH_MODES];
    size_t n = 0;
    st = hasel_lens_modes_solve(w, &ls, modes, SEARCH_MODES, &n, err);
    hasel_lens_modes_free(w);
    if (st != HASEL_OK) return st;
    /* A mode the zipping does not drive (the films moving against each other: the zipping's flow
     * is even about the lens's axis) stays at rest from rest exactly: leaving it out changes
     * nothing. Coupled: |b| above 1e-6 of the largest |b| / sqrt(m). */
    double top = 0.0;
    for (size_t i = 0; i < n; ++i) top = fmax(top, fabs(modes[i].coupling) / sqrt(modes[i].mass));
    const double w_all = s->count * pouch->fibre.width;
    p->alpha = a;
    p->voltage = v;
    p->tension = T;
    for (size_t i = 0; i < n && p->n < HASEL_LENS_MODES_MAX; ++i) {
        const hasel_lens_mode *md = &modes[i];
        if (!(fabs(md->coupling) / sqrt(md->mass) > 1e-6 * top)) continue;
        const size_t j = p->n++;
        p->omega[j] = md->omega;
        p->zeta[j] = md->zeta_bulk + md->zeta_wall;
        p->mass[j] = w_all * md->mass;
        p->stiffness[j] = p->mass[j] * md->omega * md->omega;
        p->damping[j] = 2.0 * p->zeta[j] * p->mass[j] * md->omega;
        p->beta[j] = md->coupling / md->mass;
    }
    if (p->n == 0)
        return hasel_error_set(err, HASEL_ESOLVER, "%s: lens_modes: no mode of the lens at alpha = %g rad couples to "
                                                   "the zipping", s->path, a);
    /* The lumped mass less the modes' share must stay positive on the whole stroke (Bessel: at the
     * hold it cannot exceed the liquid's; elsewhere the lumped mass can be smaller). */
    double share = 0.0;
    for (size_t j = 0; j < p->n; ++j) share += p->mass[j] * p->beta[j] * p->beta[j];
    for (int i = 0; i <= MASS_GRID; ++i) {
        const double ai = pouch->fibre.alpha0 + (pouch->alpha_end - pouch->fibre.alpha0) * i / MASS_GRID;
        const double m = hasel_effect_value(s, "load", "mass") + s->count * hasel_effect_fibre_mass(pouch, liq->density, s->design.film.density,
                                                                          ai, NULL);
        if (!(m - share > MASS_MARGIN * m) && a == pouch->fibre.alpha0) {
            /* No hold to freeze at: the fibre does not pull at rest, and at its rest angle (the
             * largest lens) the modes take the most. More mass would hide the cause. */
            double f0 = 0.0;
            if (hasel_load_net_force(s, pouch, a, v, &f0, err) != HASEL_OK) return HASEL_ERANGE;
            return hasel_error_set(err, HASEL_ERANGE,
                                   "%s: lens_modes: at %g V the fibre does not leave its rest angle (net force at rest "
                                   "%.3g N: the load is more than it lifts), so the modes have no hold to be frozen at "
                                   "(a load the fibre lifts, a higher voltage, or lens_modes off)",
                                   s->path, v, f0);
        }
        if (!(m - share > MASS_MARGIN * m))
            return hasel_error_set(err, HASEL_ERANGE,
                                   "%s: lens_modes: frozen at alpha = %g rad the modes take %g kg of the moving mass, "
                                   "more than %g of the %g kg at alpha = %g rad: the coefficients cannot be frozen "
                                   "for this stroke (add [load] mass)",
                                   s->path, a, share, 1.0 - MASS_MARGIN, m, ai);
    }
    return HASEL_OK;
}

/* z = (q_0 .. q_2, P_0 .. P_2); the states of modes past n stay 0. */
#define P_AT HASEL_LENS_MODES_MAX
static void lens_terms(const void *pv, const hasel_effect_state *st, hasel_effect_terms *out)
{
    const hasel_lens_modes_params *p = pv;
    static const double rest[2 * HASEL_LENS_MODES_MAX] = {0};
    const double *q = st->z != NULL ? st->z : rest, *P = q + P_AT; /* no states (the model's mass at rest): 0 */
    for (size_t i = 0; i < p->n; ++i) {
        const double b = p->beta[i];
        out->mass -= p->mass[i] * b * b;
        out->damping += p->damping[i] * b * b;
        out->force += b * (p->stiffness[i] * q[i] + p->damping[i] * P[i]);
        out->potential += 0.5 * p->mass[i] * P[i] * P[i] + 0.5 * p->stiffness[i] * q[i] * q[i];
    }
}

static void lens_rates(const void *pv, const hasel_effect_state *st, double *zdot)
{
    const hasel_lens_modes_params *p = pv;
    const double *q = st->z, *P = st->z + P_AT;
    for (size_t i = 0; i < p->n; ++i) {
        const double qdot = P[i] - p->beta[i] * st->velocity;
        zdot[i] = qdot;
        zdot[P_AT + i] = -(p->stiffness[i] * q[i] + p->damping[i] * qdot) / p->mass[i];
    }
    for (size_t i = p->n; i < HASEL_LENS_MODES_MAX; ++i) zdot[i] = zdot[P_AT + i] = 0.0;
}

/* c (P - beta v)^2 less the terms' c beta^2 v^2. */
static double lens_state_loss(const void *pv, const hasel_effect_state *st)
{
    const hasel_lens_modes_params *p = pv;
    const double *P = st->z + P_AT;
    double w = 0.0;
    for (size_t i = 0; i < p->n; ++i) w += p->damping[i] * P[i] * (P[i] - 2.0 * p->beta[i] * st->velocity);
    return w;
}

const hasel_effect_type hasel_effect_lens_modes = {
    .name = "lens_modes", .keys = lens_keys, .nkeys = 1, .params_size = sizeof(hasel_lens_modes_params),
    .wanted = lens_wanted, .setup = lens_setup, .terms = lens_terms, .nstates = 2 * HASEL_LENS_MODES_MAX,
    .state_scale = 1e-3, .rates = lens_rates, .state_loss = lens_state_loss, .loss = "lens_modes",
    .store = "lens_modes", .store_kind = HASEL_STORE_KINETIC,
};
