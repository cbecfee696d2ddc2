/* The ideal voltage source of [drive] kind = ideal: 0 -> V linearly over the ramp, hold, V -> 0
 * linearly over the fall, then 0. Its kinks are breakpoints the integrator must not step across. */
#ifndef HASEL_DRIVE_H
#define HASEL_DRIVE_H

typedef struct hasel_drive {
    double voltage; /* V */
    double ramp;    /* s; 0 = step */
    double hold;    /* s */
    double fall;    /* s; 0 = step down */
} hasel_drive;

/* Source voltage and its time derivative at t (the right-hand derivative at a kink). */
void hasel_drive_eval(const hasel_drive *d, double t, double *v, double *dvdt);

/* The breakpoints in (0, inf): end of ramp, end of hold, end of fall. Returns how many (<= 3). */
int hasel_drive_breakpoints(const hasel_drive *d, double out[3]);

#endif
