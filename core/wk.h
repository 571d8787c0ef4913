/*
 * wk.h - ISO 2631-1 Wk frequency weighting (vertical, seated).
 *
 * Two ways to weight a seat acceleration record, as NUMERICS.md section 3:
 *  - the Annex A analogue filter H = Hh Hl Ht Hs, each section digitised by
 *    the bilinear transform at fs = 1/dt without pre-warping, run from zero
 *    state; a_w = RMS of the output over every sample (the default);
 *  - paper eq. 4: one-third-octave band RMS values from the record's
 *    spectrum, weighted by the Table 3 factors (0.5-80 Hz) and summed in
 *    quadrature.
 */
#ifndef QC_WK_H
#define QC_WK_H

#include <stddef.h>

#include "qc_error.h"

#define QC_WK_SECTIONS 4
#define QC_WK_BANDS    23

/* One biquad in direct form II transposed: y = b0 x + s1,
 * s1' = b1 x - a1 y + s2, s2' = b2 x - a2 y. */
typedef struct qc_biquad {
    double b0, b1, b2, a1, a2;
} qc_biquad;

typedef struct qc_wk_filter {
    qc_biquad s[QC_WK_SECTIONS]; /* Hh, Hl, Ht, Hs */
} qc_wk_filter;

/* Digitise the Annex A Wk filter for sampling interval dt. */
void qc_wk_filter_init(qc_wk_filter *f, double dt);

/* |H(j 2 pi f)| of the analogue Annex A filter. */
double qc_wk_analog_magnitude(double f);

/* |H(e^{j 2 pi f dt})| of the digitised filter. */
double qc_wk_digital_magnitude(const qc_wk_filter *f, double freq, double dt);

/* Weight n samples of x into y (may alias x), from zero state. */
void qc_wk_filter_run(const qc_wk_filter *f, const double *x, double *y, size_t n);

/* The band centres (exact 10^(k/10) Hz, k = -3..19) and Table 3 factors. */
double qc_wk_band_centre(int band);
double qc_wk_band_factor(int band);

/* Paper eq. 4 over n samples of x at interval dt: sqrt(sum_i (W_i a_i)^2),
 * a_i the band RMS from the zero-padded spectrum (Parseval-scaled).
 * work must hold qc_wk_bands_work_size(n) doubles. */
size_t qc_wk_bands_work_size(size_t n);
double qc_wk_bands_aw(const double *x, size_t n, double dt, double *work);

#endif
