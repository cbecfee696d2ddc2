/* The fluid pocket: liquid that a film with bending rigidity keeps where the membrane model has a
 * kink. The ideal kinematics (geometry.c) turn each film through alpha at a point at the zipping
 * front and at the heat seal, and squeeze every drop out of the zipped region. A film of rigidity
 * D under tension T turns over a boundary layer lambda = sqrt(D / T) instead (elastica.h), and
 * near full activation T falls (Kellaris' zipping balance T = G / (2 (1 - cos alpha))) so lambda
 * grows to a tenth of the lens: each rounded corner holds liquid the ideal lens does not have
 * (the pocket, lambda^2 tan(alpha/2)) and uses film length the ideal lens counts as zipped. A
 * quasi-static correction of the stroke and of C(alpha), off unless a scene asks for it
 * ([fibre] pocket = on). docs/model.md section 8. */
#ifndef HASEL_POCKET_H
#define HASEL_POCKET_H

#include "capacitance.h"
#include "fibre.h"

/* One corner: the exact elastica clamped at theta = 0 on a flat (the zipped films or the seal),
 * tension T far away along the lens's tangent at angle alpha, lens pressure neglected within the
 * boundary layer (an error of order lambda / R, R the lens radius). Its far tangent line meets the
 * flat at the virtual kink, virtual_kink past the clamp; the kinked path (flat to the virtual kink,
 * then the tangent line) is extra_length longer than the film, and the film holds fillet_area more
 * liquid than that path. Closed forms, per unit width:
 *   virtual_kink = lambda / cos(alpha/2)
 *   extra_length = 2 lambda (1 - cos(alpha/2)) / cos(alpha/2)
 *   fillet_area  = lambda^2 tan(alpha/2)
 * (tests/validation/pocket2d.edp solves the elastica by finite elements as the check). */
typedef struct hasel_pocket_corner {
    double virtual_kink; /* m */
    double extra_length; /* m */
    double fillet_area;  /* m^2 per unit width */
} hasel_pocket_corner;

void hasel_pocket_corner_eval(double boundary_layer, double alpha, hasel_pocket_corner *out);

/* The zipping front's corner in the unzipped electrode's field (pocket_field.c): the elastica
 * under the tension T and the Maxwell pull of the local gap, q = eps0 eps_l V^2 / (2 (g + h)^2),
 * h the liquid gap between the films, g = 2 t eps_l / eps_f (the films in series), acting along
 * the film's normal. The front (where the film leaves the other film) is a free boundary: its
 * curvature is set by the first integral, D kappa0^2 / 2 = T (1 - cos alpha) - G / 2 per film,
 * zero where Kellaris' balance holds (no moment at the front), the clamp's with the field off.
 * The corner is measured, as the clamped one is against the straight tangent, against the outer
 * solution: the membrane (D = 0) under the same field, which leaves the flat tangentially and
 * turns over g / (2 (1 - cos alpha)); the virtual kink is how far the film's far part lies
 * shifted along the flat from that membrane, the extra length and the fillet are against the
 * flat and the shifted membrane. release = G / (2 T) (0: the field off: the clamped closed forms
 * back; 1 - cos alpha: Kellaris' balance), gap g in m, boundary_layer lambda in m. Shooting on the
 * front's vertical force (bisection, GSL's rk8pd), the corner read off at 16 lambda. */
typedef struct hasel_pocket_front {
    double curvature;      /* kappa0 at the front, 1/m */
    double reaction_ratio; /* the flat's point force on the film at the front over T (>= 0: contact) */
} hasel_pocket_front;

int hasel_pocket_corner_field(double alpha, double gap, double release, double boundary_layer,
                              hasel_pocket_corner *out, hasel_pocket_front *front, hasel_error *err);

/* Which corners round. The front's corner lies in the electrode's field, which pulls it towards
 * the flat (the field term of the capacitance). CLAMPED rounds all four corners (the field ignored
 * in the corner: the largest pocket); SEALS rounds the two at the heat seal only (the field pulls
 * the front's corner sharp: the smallest); FIELD rounds the seal's as clamps and the front's as
 * the elastica in the field (hasel_pocket_corner_field, with Kellaris' tension: no moment at the
 * front). */
enum hasel_pocket_bound { HASEL_POCKET_CLAMPED = 2, HASEL_POCKET_SEALS = 1, HASEL_POCKET_FIELD = 3 };

/* The FIELD bound's front corner tabulated over alpha in [alpha0, pi/2] for one pouch and film
 * (Chebyshev interpolation of the dimensionless corner on HASEL_POCKET_FRONT_NODES solves: within
 * 1e-6 of a direct solve, test_pocket_fe), for a curve's many states. */
typedef struct hasel_pocket_front_table hasel_pocket_front_table;

/* The film's bending: D = E t^3 / (12 (1 - nu^2)). E > 0 and -1 < nu < 1/2 are checked. front
 * (may be NULL: the FIELD bound then solves the front's corner at each alpha) is a table made by
 * hasel_pocket_front_table_alloc for the same pouch and film. */
typedef struct hasel_pocket_film {
    double youngs_modulus; /* Pa */
    double poisson_ratio;
    const hasel_pocket_front_table *front;
} hasel_pocket_film;

#define HASEL_POCKET_FRONT_NODES 12
int hasel_pocket_front_table_alloc(const hasel_pouch *p, const hasel_pocket_film *film, hasel_pocket_front_table **out,
                                   hasel_error *err);
void hasel_pocket_front_table_free(hasel_pocket_front_table *t);

/* The corrected state at the lens's tangent angle alpha (the virtual arcs' half-angle). */
typedef struct hasel_pocket_state {
    double alpha;          /* rad */
    double tension;        /* T per unit width, N/m (Kellaris' zipping balance) */
    double boundary_layer; /* lambda = sqrt(D / T), m */
    double zipped_length;  /* real zipped length, m (ideal: hasel_kinematics.zipped_length) */
    double length;         /* actuator length along the load axis, m */
    double strain;         /* 1 - length / h(alpha0), the ideal rest length (paper Eq. 3) */
    double pocket_area;    /* liquid held in the rounded corners, m^2 per unit width */
    double pocket_fraction; /* pocket_area / A */
    double capacitance;    /* the model's C(alpha) less the zipped plate the pocket keeps open, F */
} hasel_pocket_state;

/* The state at alpha for one bound; model (may be NULL: capacitance left 0) gives the C(alpha) it
 * corrects. HASEL_ERANGE when the corners do not fit the lens (2 virtual kinks longer than the
 * free film, or fillets larger than the liquid). */
int hasel_pocket_eval(const hasel_pouch *p, const hasel_pocket_film *film, int bound, double alpha,
                      const hasel_capacitance_type *model, int precision, hasel_pocket_state *out, hasel_error *err);

/* The corrected stroke: from where the real zipped length is 0 (the rounded corners make the
 * powered, blocked pouch a little longer than the ideal one: alpha_start <= alpha0) to the first
 * of the electrode stop (real zipped length = Le) and the circle stop (alpha = pi/2). */
typedef struct hasel_pocket_stroke {
    int bound;
    hasel_pocket_state start, end;
    int stop; /* enum hasel_stop */
} hasel_pocket_stroke;

int hasel_pocket_stroke_eval(const hasel_pouch *p, const hasel_pocket_film *film, int bound,
                             const hasel_capacitance_type *model, int precision, hasel_pocket_stroke *out,
                             hasel_error *err);

/* The liquid the zipped region has not yet squeezed out: a film of thickness h between the two
 * films over the zipped length L, closed at the seal, draining towards the front under the
 * electrostatic pressure q(h) = eps0 eps_l V^2 / (2 (g + h)^2), g = 2 t eps_l / eps_f (the films'
 * own gap in liquid units). The thin-film equation h_t = d/dx (h^3 p_x / (12 mu)) with a uniform h
 * gives the parabolic pressure p = 6 mu (-h_t) (L^2 - x^2) / h^3, whose mean is q:
 *   -dh/dt = q(h) h^3 / (4 mu L^2),
 * integrated in closed form from h = g:
 *   t(h) = (4 mu L^2 / K) [ (g^2 / h^2 - 1) / 2 + 2 (g / h - 1) + ln(g / h) ],  K = q(0) g^2,
 * inverted for h(t) by Brent's method. An estimate (uniform film, rigid films, the front's motion
 * ignored), for the time scale and the size of what stays trapped. */
typedef struct hasel_pocket_drainage {
    double time_scale;         /* s: 2 mu L^2 / (q(0) g^2), the film thins below g after about this */
    double film;               /* h(t), m */
    double trapped_fraction;   /* h L / A: the share of the liquid still in the zipped region */
    double capacitance_factor; /* the zipped plate's C with the film over its C without: g_f / (g_f + h / eps_l) */
} hasel_pocket_drainage;

/* At time (s) after the film was as thick as g, over zipped_length (m), liquid viscosity (Pa s). */
int hasel_pocket_drainage_eval(const hasel_pouch *p, double viscosity, double zipped_length, double time,
                               hasel_pocket_drainage *out, hasel_error *err);

#endif
