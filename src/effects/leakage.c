/* Leakage: conduction through the films, a resistance across each fibre. */
#include "effect.h"

#include "../scene/scene.h"

static int leakage_setup(hasel_effect_params *p, const struct hasel_scene *s, const hasel_pouch *pouch,
                         hasel_error *err)
{
    (void)pouch;
    (void)err;
    p->c[0] = s->count / s->leakage_resistance;
    return HASEL_OK;
}

static void leakage_terms(const hasel_effect_params *p, const hasel_effect_state *st, hasel_effect_terms *out)
{
    (void)st;
    out->conductance = p->c[0];
}

const hasel_effect_type hasel_effect_leakage = {"leakage", "leakage", leakage_setup, leakage_terms};
