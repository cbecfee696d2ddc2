/* Ring-down analysis: the damping ratio and damped natural frequency of the dominant mode of a
 * sampled free decay x(t), as the seed paper read them off its FE results (log decrement of the
 * peak amplitudes and FFT peak; it reports zeta about 0.07 and f_d about 425 Hz).
 *
 * The samples may be non-uniform in time (adaptive solver steps, jittered clocks), noisy, and
 * the decay may settle to a non-zero equilibrium. Method, in short (details in ringdown.c):
 *  - equilibrium: the constant of a least-squares fit of one damped mode,
 *    x_eq + exp(-sigma t) (B cos w t + C sin w t), from the first peak on, started from the
 *    peak estimates (a tail mean would be biased whenever the record has not settled);
 *  - peaks: the maximum of each positive lobe of x - x_eq, lobes separated with hysteresis at
 *    +- 5 x the noise RMS (estimated from the samples themselves), refined by a quadratic fitted
 *    to the original samples around the sampled maximum;
 *  - log decrement: weighted least-squares slope of ln(peak - x_eq) against the peak index
 *    (weights 1 / variance of ln(peak - x_eq), uniform on noise-free data);
 *  - frequency_peaks: 1 / mean spacing of the maxima (same weighted slope, of t_k against k);
 *  - frequency_fft: linear resampling onto a uniform grid, x_eq removed, Hann window,
 *    zero-padded radix-2 real FFT, parabolic interpolation of the log magnitude.
 * For x = x_eq + A exp(-zeta w_n t) cos(w_d t + phi) the maxima are exactly 2 pi / w_d apart and
 * in exact geometric ratio exp(delta), so the peak estimates are unbiased; the FFT peak of a
 * real decay is pulled by its negative-frequency image, by about (zeta w_n / w_d)^4 / 8 of f_d
 * with the Hann window (1.2e-3 at zeta = 0.3; at zeta = 0.07 the 2e-5 of the interpolation between
 * bins dominates, for a record of ten periods). A second mode of comparable
 * amplitude biases the peak estimates (as it does the paper's log decrement) but hardly the FFT. */
#ifndef HASEL_RINGDOWN_H
#define HASEL_RINGDOWN_H

#include <stddef.h>

#include "../status.h"

typedef struct hasel_ringdown {
    double frequency_fft;   /* Hz: damped natural frequency from the FFT peak (parabolic interpolation of
                               the log magnitude) */
    double frequency_peaks; /* Hz: from the mean spacing of successive maxima (independent estimate) */
    double damping_ratio;   /* zeta = delta / sqrt(4 pi^2 + delta^2) */
    double log_decrement;   /* delta: least-squares slope of -ln(peak amplitude about the equilibrium)
                               against the peak index (mean over the peaks used); <= 0 if the
                               oscillation does not decay */
    double equilibrium;     /* the offset the decay settles to (estimate), same unit as x */
    size_t peaks;           /* number of peaks used */
    int oscillates;         /* 0: the response does not ring (constant, over-damped, or too short a
                               record for 3 peaks): a result, not a failure; the figures above are 0
                               and why says what was found */
    char why[160];
} hasel_ringdown;

typedef struct hasel_ringdown_workspace hasel_ringdown_workspace;

/* Workspace with a uniform resampling grid of n_max points (n_max >= 8; NULL otherwise or out of
 * memory) and its zero-padded FFT buffer (the power of two >= 4 n_max). Any number of samples
 * can be analysed with it, but the grid must resolve the mode: at least 8 grid points per period
 * (else HASEL_EINVAL). n_max about the number of samples is the natural choice. */
hasel_ringdown_workspace *hasel_ringdown_alloc(size_t n_max);
void hasel_ringdown_free(hasel_ringdown_workspace *w);

/* Analyses the n samples (t[i], x[i]), t strictly increasing (s), x in any unit. A response that
 * does not ring (constant, over-damped, fewer than 3 peaks above the noise) is a result:
 * out->oscillates = 0. Refuses with HASEL_EINVAL: n < 8, non-finite samples, time not strictly
 * increasing, grid too coarse for the mode. HASEL_ESOLVER if the FFT fails. out is written only
 * on success. */
int hasel_ringdown_analyse(hasel_ringdown_workspace *w, const double *t, const double *x, size_t n,
                           hasel_ringdown *out, hasel_error *err);

#endif
