/* Discrete Frechet distance between two polygonal curves (Eiter and Mannila 1994), the paper's
 * mimicry measure (Eq. 12). O(n m) time, O(m) memory in a workspace made once and reused. */
#ifndef HASEL_FRECHET_H
#define HASEL_FRECHET_H

#include <stddef.h>

#include "../status.h"

typedef struct hasel_frechet_workspace hasel_frechet_workspace;

/* Workspace for curves q of up to m points. */
hasel_frechet_workspace *hasel_frechet_alloc(size_t m);
void hasel_frechet_free(hasel_frechet_workspace *w);

/* Distance between p (n points px, py) and q (m points qx, qy), Euclidean point metric. */
int hasel_frechet_distance(hasel_frechet_workspace *w, const double *px, const double *py, size_t n,
                           const double *qx, const double *qy, size_t m, double *distance, hasel_error *err);

#endif
