/* Hill-type muscle reference curves (see muscle.h). */
#include "muscle.h"

#include <math.h>
#include <string.h>

hasel_muscle hasel_muscle_default(void)
{
    hasel_muscle m = {.fl_c2 = -13.43, .fl_c1 = 28.23, .fl_c0 = -13.96, .length_min = 0.8, .length_max = 1.3,
                      .hill_a = 0.41, .hill_b = 0.12};
    strcpy(m.name, "human triceps surae");
    return m;
}

int hasel_muscle_check(const hasel_muscle *m, hasel_error *err)
{
    const double v[] = {m->fl_c2, m->fl_c1, m->fl_c0, m->length_min, m->length_max, m->hill_a, m->hill_b};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; ++i)
        if (!isfinite(v[i])) return hasel_error_set(err, HASEL_ERANGE, "muscle '%s': non-finite coefficient", m->name);
    if (!(m->length_min > 0.0 && m->length_min < m->length_max))
        return hasel_error_set(err, HASEL_ERANGE, "muscle '%s': need 0 < length_min < length_max", m->name);
    if (!(m->hill_a > 0.0) || !(m->hill_b > 0.0))
        return hasel_error_set(err, HASEL_ERANGE, "muscle '%s': Hill constants a and b must be > 0", m->name);
    return HASEL_OK;
}

int hasel_muscle_force_length(const hasel_muscle *m, double x, double *force, hasel_error *err)
{
    if (!(x >= m->length_min && x <= m->length_max))
        return hasel_error_set(err, HASEL_ERANGE, "L/L0 = %g is outside the fit's range [%g, %g]", x,
                               m->length_min, m->length_max);
    *force = (m->fl_c2 * x + m->fl_c1) * x + m->fl_c0;
    return HASEL_OK;
}

int hasel_muscle_force_velocity(const hasel_muscle *m, double fl, double v, double *force, hasel_error *err)
{
    if (!(v >= 0.0 && v <= 1.0))
        return hasel_error_set(err, HASEL_ERANGE, "v/v_L0 = %g: Hill's relation is used for 0 <= v <= 1", v);
    if (!isfinite(fl)) return hasel_error_set(err, HASEL_ERANGE, "isometric force %g is not finite", fl);
    *force = (fl + m->hill_a) * m->hill_b / (v + m->hill_b) - m->hill_a;
    return HASEL_OK;
}
