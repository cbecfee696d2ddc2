/* Inertia: the load mass plus each fibre's liquid and films, which move with the lens centroid
 * (docs/dynamics.md section 2). The mass depends on alpha; kinetic energy is a store, not a loss. */
#include "effect.h"

#include <math.h>

#include "../scene/scene.h"

/* Speed of the lens centroid (le + chord/2 from the seal) over the speed of the free end (le + chord). */
static double centroid_speed_ratio(const hasel_pouch *p, double a)
{
    hasel_kinematics k;
    hasel_geometry_eval(p, a, &k);
    const double lp = k.free_length, dlp = k.dfree;
    const double dchord = dlp * sin(a) / a + lp * (a * cos(a) - sin(a)) / (a * a);
    return (k.dzipped + 0.5 * dchord) / (k.dzipped + dchord);
}

double hasel_effect_fibre_mass(const hasel_pouch *p, double liquid_density, double film_density, double alpha,
                               double *dmass)
{
    const hasel_fibre *f = &p->fibre;
    /* Liquid: all of it at the speed of the lens centroid, r v. Free films: their speed grows from
     * zero at the zipping front to v at the free end, so on average (1/3) v^2 in the kinetic energy.
     * The zipped films do not move. */
    const double m_liquid = liquid_density * p->area * f->width;
    const double film_per_length = film_density * 2.0 * f->thickness * f->width;
    hasel_kinematics k;
    hasel_geometry_eval(p, alpha, &k);
    const double r = centroid_speed_ratio(p, alpha);
    if (dmass != NULL) {
        /* The ratio is analytic; its slope by a central difference (error ~1e-10 relative). */
        const double h = 1e-6 * (1.0 + alpha);
        const double dr = (centroid_speed_ratio(p, alpha + h) - centroid_speed_ratio(p, alpha - h)) / (2.0 * h);
        *dmass = m_liquid * 2.0 * r * dr + film_per_length * k.dfree / 3.0;
    }
    return m_liquid * r * r + film_per_length * k.free_length / 3.0;
}

static int inertia_setup(hasel_effect_params *p, const struct hasel_scene *s, const hasel_pouch *pouch,
                         hasel_error *err)
{
    const double per_fibre = hasel_effect_fibre_mass(pouch, s->design.liquid.density, s->design.film.density,
                                                     pouch->fibre.alpha0, NULL);
    if (!(s->load_mass + per_fibre > 0.0))
        return hasel_error_set(err, HASEL_EINVAL, "%s: inertia is on but the moving mass is zero", s->path);
    p->c[0] = s->load_mass;
    p->c[1] = s->count;
    p->c[2] = s->design.liquid.density;
    p->c[3] = s->design.film.density;
    return HASEL_OK;
}

static void inertia_terms(const hasel_effect_params *p, const hasel_effect_state *st, hasel_effect_terms *out)
{
    double dm = 0.0;
    const double m = hasel_effect_fibre_mass(st->pouch, p->c[2], p->c[3], st->k->alpha, &dm);
    out->mass = p->c[0] + p->c[1] * m;
    out->dmass = p->c[1] * dm;
}

const hasel_effect_type hasel_effect_inertia = {"inertia", NULL, inertia_setup, inertia_terms};
