/* Rayleigh damping of the membrane, the paper's: c = a M + b K on the load coordinate, with the
 * total moving mass M and the stiffness K acting now (load spring, elastic stops in contact). */
#include "effect.h"

#include "../scene/scene.h"

static int rayleigh_setup(hasel_effect_params *p, const struct hasel_scene *s, const hasel_pouch *pouch,
                          hasel_error *err)
{
    (void)pouch;
    (void)err;
    p->c[0] = s->rayleigh_mass;
    p->c[1] = s->rayleigh_stiffness;
    return HASEL_OK;
}

static void rayleigh_terms(const hasel_effect_params *p, const hasel_effect_state *st, hasel_effect_terms *out)
{
    out->damping = p->c[0] * st->mass + p->c[1] * st->stiffness;
}

const hasel_effect_type hasel_effect_rayleigh = {"rayleigh", "rayleigh", rayleigh_setup, rayleigh_terms};
