/* The dashpot of the test bench ([load] damping): part of the load, dissipative. The load's constant
 * force and spring are conservative and live in the model itself (solve/model.c). */
#include "effect.h"

#include "../scene/scene.h"

static int damper_setup(hasel_effect_params *p, const struct hasel_scene *s, const hasel_pouch *pouch,
                        hasel_error *err)
{
    (void)pouch;
    (void)err;
    p->c[0] = s->load_damping;
    return HASEL_OK;
}

static void damper_terms(const hasel_effect_params *p, const hasel_effect_state *st, hasel_effect_terms *out)
{
    (void)st;
    out->damping = p->c[0];
}

const hasel_effect_type hasel_effect_load_damper = {"load_damping", "load_damping", damper_setup, damper_terms};
