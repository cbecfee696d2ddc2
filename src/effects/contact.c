/* The contact law at the stops (the pouch's rest and end stops; with elastic films the load's own
 * stop): perfectly inelastic, the stop catches the moving mass and its kinetic energy is lost,
 * booked as "contact". Where the stops are and when they hold or release is the stepper's event
 * machinery (solve/transient.c); what an impact does is this law. Always on. */
#include "effect.h"

#include "../scene/scene.h"

static int contact_wanted(const hasel_scene *s)
{
    (void)s;
    return 1;
}

static int contact_setup(void *pv, const hasel_scene *s, const hasel_pouch *pouch, hasel_error *err)
{
    (void)pv;
    (void)s;
    (void)pouch;
    (void)err;
    return HASEL_OK;
}

static void contact_terms(const void *pv, const hasel_effect_state *st, hasel_effect_terms *out)
{
    (void)pv;
    (void)st;
    (void)out;
}

static double contact_impact(const void *pv, double mass, double *velocity)
{
    (void)pv;
    const double lost = 0.5 * mass * *velocity * *velocity;
    *velocity = 0.0;
    return lost;
}

const hasel_effect_type hasel_effect_contact = {
    .name = "contact", .params_size = 0, .wanted = contact_wanted, .setup = contact_setup, .terms = contact_terms,
    .impact = contact_impact, .loss = "contact",
};
