/*
 * importance.h - which uncertain variable the spread of a_w and ws_max comes
 * from: each variable's share of the variance, first-order (from the Taylor
 * points) and from Monte Carlo samples (squared standardised regression
 * coefficients).
 */
#ifndef QC_IMPORTANCE_H
#define QC_IMPORTANCE_H

#include <stddef.h>

#include "job.h"

/* Shares per uncertain variable, in QC_X_* order (ms, mc, kp1, css, kss, cs1,
 * ks1); each array sums to 1, or is all NaN when there is no spread to share
 * (zero variance, or too few samples to fit). */
typedef struct qc_importance {
    double aw[QC_NX], ws[QC_NX];
} qc_importance;

/* Name of the Monte Carlo method, as the result document gives it. */
#define QC_IMPORTANCE_MC_METHOD "src2"

/* First-order shares from the outputs at the 1 + 2 QC_NX points of a
 * central-difference layout (point 0 the mean, point 1 + 2i the mean + h_i
 * e_i, point 2 + 2i the mean - h_i e_i; qc_taylor_points), whatever the
 * offsets h_i are (the Taylor step, a sigma, a sigma point):
 *     g_i = (y(+h_i) - y(-h_i)) / (2 h_i),
 *     share_i = sd_i^2 g_i^2 / sum_j sd_j^2 g_j^2.
 * A variable with h_i <= 0 or sd_i = 0 has share 0. */
void qc_importance_first_order(const double sd[QC_NX], const double h[QC_NX], const double *aw,
                               const double *ws, qc_importance *out);

/* Monte Carlo shares from n samples: z holds the n x QC_NX standard-normal
 * inputs (row-major; x_i = mu_i + sd_i z_i), aw and ws the outputs. Each
 * output is fitted by linear least squares on the inputs with sd_i > 0
 * (centred normal equations, Cholesky); the standardised regression
 * coefficient of input i is SRC_i = b_i sd(z_i) / sd(y), and
 *     share_i = SRC_i^2 / sum_j SRC_j^2,
 * which is the first-order share when y is linear (SRC_i^2 = sd_i^2 b_i^2 /
 * Var y). r2 (may be NULL) receives the fit's R^2 for aw and ws: the part of
 * the variance the linear model of the seven inputs explains (the rest is
 * non-linearity, or the road when each sample has its own). No allocation;
 * O(n QC_NX^2). */
void qc_importance_src(const double *z, const double sd[QC_NX], size_t n, const double *aw,
                       const double *ws, qc_importance *out, double r2[2]);

#endif
