/* analysis = frequency_response (docs/dynamics.md "Frequency response"): the ideal source drives
 * offset + amplitude sin(2 pi f t) at each frequency of [frequency_response]; the nonlinear model is
 * integrated from rest until a period changes the response's fundamental by less than the
 * tolerance, and the last period gives the stroke's and the current's fundamentals (a DFT over the
 * whole period), the real and reactive power and the stroke's harmonics. Beside it, the
 * small-signal transfer function of the model linearised at the DC operating point (central
 * differences of the model's right-hand side), H(jw) = C (jw I - A)^-1 B, an independent method. */
#ifndef HASEL_FREQRESP_H
#define HASEL_FREQRESP_H

#include <stddef.h>

#include "../scene/scene.h"
#include "../solve/model.h"
#include "sweep.h"

#define HASEL_FR_HARMONICS 5 /* the stroke's harmonics 1..5 */
#define HASEL_FR_SAMPLES 64  /* samples per period (the DFT's length) */
#define HASEL_LINEAR_MAX 4   /* states of the model (solve/transient.h) */

/* The model linearised at its DC operating point under the voltage V0: dy/dt = A dy + B dV,
 * d stroke = Cx dy, d current = Ci dy + Di dV + Ei d(dV/dt). */
typedef struct hasel_linear_model {
    size_t n;
    double V0;                  /* V */
    double y0[HASEL_LINEAR_MAX]; /* the operating point (solve/transient.h's state layout) */
    double contraction0, strain0; /* m, 1 */
    double A[HASEL_LINEAR_MAX][HASEL_LINEAR_MAX], B[HASEL_LINEAR_MAX];
    double Cx[HASEL_LINEAR_MAX], Ci[HASEL_LINEAR_MAX], Di, Ei;
} hasel_linear_model;

/* Finds the operating point (off the stops: else an error saying which stop holds the fibre) and
 * the matrices. */
int hasel_linearise(const hasel_model *m, double V0, hasel_linear_model *lin, hasel_error *err);

/* H at f (Hz): the stroke (m/V) and the current (A/V) per volt of drive, as complex numbers
 * (re, im) with the drive's own phase as reference. */
int hasel_linear_response(const hasel_linear_model *lin, double f, double stroke[2], double current[2]);

typedef struct hasel_freqresp_point {
    double frequency;               /* Hz */
    double stroke_amplitude;        /* m: the fundamental of the load's contraction */
    double stroke_phase;            /* rad, against the drive's sine (negative: lagging) */
    double current_amplitude;       /* A: the fundamental of the source current */
    double current_phase;           /* rad */
    double real_power;              /* W: the mean of v i over the period */
    double reactive_power;          /* var: 1/2 Im(V1 conj(I1)) (negative: capacitive) */
    double mean_strain;             /* 1, over the period */
    double harmonic[HASEL_FR_HARMONICS]; /* |X_k| / |X_1|, k = 1..5 (harmonic[0] = 1) */
    double thd;                     /* sqrt(sum_{k>=2} |X_k|^2) / |X_1| */
    double linear_amplitude;        /* m: |H| times the amplitude */
    double linear_phase;            /* rad */
    double linear_current;          /* A */
    double deviation;               /* |X1/V1 - H| / |H|: the nonlinear against the linear model */
    int periods;                    /* periods integrated */
    double change;                  /* the last period-to-period change of the fundamental */
} hasel_freqresp_point;

typedef struct hasel_freqresp_result {
    size_t n;
    hasel_freqresp_point points[HASEL_SWEEP_MAX];
    hasel_linear_model lin;
    double dc_gain;            /* m/V: |H(0)| */
    double bandwidth_linear;   /* Hz: |H| first below |H(0)| / sqrt 2 (NAN: not within 0.1 x .. 10 x the range) */
    double bandwidth;          /* Hz: the measured gain first below the lowest frequency's / sqrt 2 (NAN: not in range) */
    double max_deviation;      /* over the frequencies */
    double wall_s;
} hasel_freqresp_result;

int hasel_freqresp_run(const hasel_scene *s, hasel_freqresp_result *r, hasel_progress_fn progress, void *user,
                       hasel_error *err);

#endif
