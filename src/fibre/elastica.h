/* The film as a tensioned elastica where it turns sharply: at the heat seal, where the free film
 * leaves the bonded films at the lens's tangent angle alpha, and at the zipping front, where it
 * leaves the zipped films at the same angle. The membrane view (force.c, severity's film stress)
 * turns the film at a point; a film of bending rigidity D under tension T turns it over a boundary
 * layer lambda = sqrt(D / T), where the surface stress concentrates. Closed forms of the exact
 * (nonlinear) elastica; the test solves the elastica's boundary-value problem by finite
 * differences as the independent check. docs/severity.md, "The seal as an elastica". */
#ifndef HASEL_ELASTICA_H
#define HASEL_ELASTICA_H

typedef struct hasel_elastica {
    double bending_rigidity; /* D = E t^3 / (12 (1 - nu^2)), N m */
    double boundary_layer;   /* lambda = sqrt(D / T), m: the length over which the film turns */
    double curvature;        /* 1/m, peak: 2 sin(theta / 2) / lambda at the clamp */
    double membrane_stress;  /* Pa: T / t */
    double bending_stress;   /* Pa, at the film's surface: E t kappa / (2 (1 - nu^2)) */
    double peak_stress;      /* Pa: membrane + bending, on the film's tensile surface */
    double peel_energy;      /* J/m^2 per film: Kendall's T (1 - cos theta) + T^2 / (2 E t) */
} hasel_elastica;

/* A film of thickness t, Young's modulus E and Poisson's ratio nu under tension T per width (N/m),
 * turned through theta (rad, 0 to pi) from a clamp. T = 0 gives a stress-free film (all 0 but D). */
void hasel_elastica_kink(double tension, double theta, double thickness, double youngs_modulus, double poisson_ratio,
                         hasel_elastica *out);

#endif
