/* The load's conservative part ([load] force and stiffness): a constant force opposing contraction
 * and a spring from the rest position, U(x) = F x + 1/2 K x^2 on the load coordinate. The work done
 * on it is its store in the books (the "mechanical" total). Its dashpot is load_damper.c, its mass
 * part of inertia.c. */
#include "effect.h"

#include "../fibre/force.h"
#include "../fibre/geometry.h"
#include "../scene/scene.h"

#define EQUILIBRIUM_GRID 200 /* stroke intervals scanned for the first sign change */

static const hasel_effect_key load_keys[] = {
    HASEL_EFFECT_NUM("load", "force", 0.0, 0, 1e6, 0, 0.0, NULL),
    HASEL_EFFECT_NUM("load", "stiffness", 0.0, 0, 1e9, 0, 0.0, NULL),
};

double hasel_load_force(const hasel_scene *s) { return hasel_effect_value(s, "load", "force"); }

int hasel_load_net_force(const hasel_scene *s, const hasel_pouch *pouch, double a, double v, double *f, hasel_error *err)
{
    double fe = 0.0;
    const int st = hasel_force_energy(pouch, s->capacitance, s->precision, a, v, &fe, NULL, err);
    if (st != HASEL_OK) return st;
    hasel_kinematics k;
    hasel_geometry_eval(pouch, a, &k);
    *f = s->count * fe - hasel_load_force(s) - hasel_effect_value(s, "load", "stiffness") * k.contraction;
    return HASEL_OK;
}

int hasel_load_equilibrium(const hasel_scene *s, const hasel_pouch *pouch, double v, double *alpha, hasel_error *err)
{
    const double lo = pouch->fibre.alpha0, hi = pouch->alpha_end;
    double a0 = lo, f0 = 0.0;
    int st = hasel_load_net_force(s, pouch, a0, v, &f0, err);
    if (st != HASEL_OK) return st;
    *alpha = lo;
    if (!(f0 > 0.0)) return HASEL_OK;
    for (int i = 1; i <= EQUILIBRIUM_GRID; ++i) {
        double a1 = lo + (hi - lo) * i / EQUILIBRIUM_GRID;
        double f1 = 0.0;
        if ((st = hasel_load_net_force(s, pouch, a1, v, &f1, err)) != HASEL_OK) return st;
        if (f1 <= 0.0) {
            for (int it = 0; it < 60; ++it) {
                const double am = 0.5 * (a0 + a1);
                double fm = 0.0;
                if ((st = hasel_load_net_force(s, pouch, am, v, &fm, err)) != HASEL_OK) return st;
                if (fm > 0.0) a0 = am;
                else a1 = am;
            }
            *alpha = 0.5 * (a0 + a1);
            return HASEL_OK;
        }
        a0 = a1;
    }
    *alpha = hi;
    return HASEL_OK;
}


static int load_wanted(const hasel_scene *s)
{
    return hasel_effect_value(s, "load", "force") > 0.0 || hasel_effect_value(s, "load", "stiffness") > 0.0;
}

static int load_setup(void *pv, const hasel_scene *s, const hasel_pouch *pouch, hasel_error *err)
{
    (void)pouch;
    (void)err;
    hasel_load_params *p = pv;
    p->force = hasel_effect_value(s, "load", "force");
    p->stiffness = hasel_effect_value(s, "load", "stiffness");
    return HASEL_OK;
}

static void load_terms(const void *pv, const hasel_effect_state *st, hasel_effect_terms *out)
{
    const hasel_load_params *p = pv;
    out->force = -p->force - p->stiffness * st->x;
    out->stiffness = p->stiffness;
    out->potential = p->force * st->x + 0.5 * p->stiffness * st->x * st->x;
}

const hasel_effect_type hasel_effect_load = {
    .name = "load", .keys = load_keys, .nkeys = sizeof load_keys / sizeof load_keys[0],
    .params_size = sizeof(hasel_load_params), .wanted = load_wanted, .setup = load_setup, .terms = load_terms,
    .store = "load", .store_kind = HASEL_STORE_MECHANICAL,
};
