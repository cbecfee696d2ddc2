/* Film compliance: the films in tension are springs, E (2 t w) / Lp per fibre, between the pouch's
 * zipping kinematics and the load (docs/dynamics.md section 4). With it on, the load meets the
 * stops through the films; off, the films are rigid and the stops catch the load itself. */
#include "effect.h"

double hasel_effect_film_stiffness(const hasel_pouch *p, double youngs_modulus)
{
    const hasel_fibre *f = &p->fibre;
    return youngs_modulus * 2.0 * f->thickness * f->width / f->pouch_length;
}
