/* Discrete Frechet distance by one rolling row of the coupling table (see frechet.h). */
#include "frechet.h"

#include <math.h>
#include <stdlib.h>

struct hasel_frechet_workspace {
    size_t capacity;
    double *row;
};

hasel_frechet_workspace *hasel_frechet_alloc(size_t m)
{
    if (m == 0) return NULL;
    hasel_frechet_workspace *w = malloc(sizeof *w);
    if (w == NULL) return NULL;
    w->row = malloc(m * sizeof *w->row);
    if (w->row == NULL) { free(w); return NULL; }
    w->capacity = m;
    return w;
}

void hasel_frechet_free(hasel_frechet_workspace *w)
{
    if (w == NULL) return;
    free(w->row);
    free(w);
}

static double max2(double a, double b) { return a > b ? a : b; }
static double min3(double a, double b, double c) { double m = a < b ? a : b; return m < c ? m : c; }

int hasel_frechet_distance(hasel_frechet_workspace *w, const double *px, const double *py, size_t n,
                           const double *qx, const double *qy, size_t m, double *distance, hasel_error *err)
{
    if (n == 0 || m == 0) return hasel_error_set(err, HASEL_EINVAL, "Frechet distance of an empty curve");
    if (w == NULL || m > w->capacity)
        return hasel_error_set(err, HASEL_EINVAL, "Frechet workspace holds %zu points, curve has %zu",
                               w ? w->capacity : 0, m);
    double *row = w->row; /* row[j] = coupling value c(i, j) for the current i */
    for (size_t i = 0; i < n; ++i) {
        double diag = 0.0; /* c(i-1, j-1) */
        for (size_t j = 0; j < m; ++j) {
            const double d = hypot(px[i] - qx[j], py[i] - qy[j]);
            if (!isfinite(d)) return hasel_error_set(err, HASEL_ERANGE, "Frechet distance: non-finite point");
            double c;
            if (i == 0 && j == 0) c = d;
            else if (i == 0) c = max2(row[j - 1], d);
            else if (j == 0) c = max2(row[0], d);
            else c = max2(min3(row[j], diag, row[j - 1]), d);
            diag = row[j];
            row[j] = c;
        }
    }
    *distance = row[m - 1];
    return HASEL_OK;
}
