/* The registry of effects (effect.h) and what the scene loader and the model take from it: the key
 * tables, their defaults and the switch each key belongs to. Adding an effect is its file and one
 * row here (docs/architecture.md "Adding an effect"). */
#include "effect.h"

#include <string.h>

#include "../scene/scene.h"

/* The rows, in evaluation order: inertia (the mass), the load and the films (the stiffness) before
 * Rayleigh's a M + b K; the contact law last. A row names the effect's type hasel_effect_<row> and
 * declares it, so a new effect needs its file and its row here, nothing else. */
#define HASEL_EFFECT_ROWS(X)                                                                           \
    X(inertia) X(load) X(film_compliance) X(viscous) X(rayleigh) X(leakage) X(load_damper) X(breakdown) \
    X(contact)

#define HASEL_EFFECT_DECLARE(row) extern const hasel_effect_type hasel_effect_##row;
HASEL_EFFECT_ROWS(HASEL_EFFECT_DECLARE)
#define HASEL_EFFECT_ENTRY(row) &hasel_effect_##row,

const hasel_effect_type *const hasel_effect_table[] = {HASEL_EFFECT_ROWS(HASEL_EFFECT_ENTRY) NULL};

size_t hasel_effect_scene_keys(hasel_ini_key *keys, size_t max, size_t base)
{
    size_t n = 0;
    for (const hasel_effect_type *const *t = hasel_effect_table; *t != NULL; ++t)
        for (size_t i = 0; i < (*t)->nkeys; ++i) {
            if (n == max) return 0;
            keys[n] = (*t)->keys[i].ini;
            keys[n++].offset += base;
        }
    return n;
}

void hasel_effect_scene_defaults(hasel_scene *s)
{
    for (const hasel_effect_type *const *t = hasel_effect_table; *t != NULL; ++t)
        for (size_t i = 0; i < (*t)->nkeys; ++i) {
            const hasel_effect_key *k = &(*t)->keys[i];
            unsigned char *at = (unsigned char *)s + k->ini.offset;
            if (k->ini.kind == HASEL_INI_NUMBER) memcpy(at, &k->dflt, sizeof k->dflt);
            else if (k->ini.kind == HASEL_INI_SWITCH) {
                const int on = k->dflt != 0.0;
                memcpy(at, &on, sizeof on);
            }
        }
}

static const hasel_effect_key *find_key(const char *section, const char *name)
{
    for (const hasel_effect_type *const *t = hasel_effect_table; *t != NULL; ++t)
        for (size_t i = 0; i < (*t)->nkeys; ++i)
            if (strcmp((*t)->keys[i].ini.section, section) == 0 && strcmp((*t)->keys[i].ini.name, name) == 0)
                return &(*t)->keys[i];
    return NULL;
}

const char *hasel_effect_key_requires(const char *section, const char *name)
{
    const hasel_effect_key *k = find_key(section, name);
    return k != NULL ? k->requires : NULL;
}

int hasel_effect_switch_on(const hasel_scene *s, const char *name)
{
    const hasel_effect_key *k = find_key("effects", name);
    if (k == NULL || k->ini.kind != HASEL_INI_SWITCH) return 0;
    int on;
    memcpy(&on, (const unsigned char *)s + k->ini.offset, sizeof on);
    return on;
}
