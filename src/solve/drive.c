/* Piecewise-linear ideal drive (see drive.h). */
#include "drive.h"

void hasel_drive_eval(const hasel_drive *d, double t, double *v, double *dvdt)
{
    const double t1 = d->ramp, t2 = t1 + d->hold, t3 = t2 + d->fall;
    if (t < 0.0) { *v = 0.0; *dvdt = 0.0; }
    else if (t < t1) { *v = d->voltage * t / d->ramp; *dvdt = d->voltage / d->ramp; }
    else if (t < t2) { *v = d->voltage; *dvdt = 0.0; }
    else if (t < t3) { *v = d->voltage * (1.0 - (t - t2) / d->fall); *dvdt = -d->voltage / d->fall; }
    else { *v = 0.0; *dvdt = 0.0; }
}

int hasel_drive_breakpoints(const hasel_drive *d, double out[3])
{
    const double t[3] = {d->ramp, d->ramp + d->hold, d->ramp + d->hold + d->fall};
    int n = 0;
    for (int i = 0; i < 3; ++i)
        if (t[i] > 0.0 && (n == 0 || t[i] > out[n - 1])) out[n++] = t[i];
    return n;
}
