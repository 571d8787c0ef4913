/*
 * response.h - what the result page plots for a design (outputs.response):
 * its frequency responses on a fixed grid and its three modes.
 *
 * The grid is QC_RESPONSE_POINTS log-spaced frequencies from 0.5 to 80 Hz
 * (f_k = 0.5 160^(k/99)), not the road's lines, so that the document stays
 * small whatever the road. Per frequency, for one metre of road amplitude:
 *   seat     |a_seat / xi|, (m/s^2)/m
 *   seat_wk  |W(f)| |a_seat / xi|: the weighting of the job (analogue Annex A
 *            filter, or the Table 3 band factor with "bands")
 *   ws       |ws / xi|, m/m (ws = zs - z1)
 *   wk       |W(f)|
 *   road_psd the temporal displacement PSD of the job's road, m^2/Hz: the
 *            ISO 8608 Gd(f/v)/v scaled by the amplitude convention (1 for
 *            "iso", 1/2 for "paper", which gives the road half the variance),
 *            0 outside [n_min, n_max] v where the road has no lines; not
 *            defined for explicit lines or a profile (has_psd = 0).
 * Modes: the eigenvalues of the state matrix [[0, I], [-M^-1 K, -M^-1 C]]
 * are the roots of det(lambda^2 M + lambda C + K), a real polynomial of
 * degree 6 found by Aberth's simultaneous iteration (scaled to unit root
 * size, then polished by Newton). A complex pair gives f = |lambda| / 2 pi
 * (undamped natural frequency) and zeta = -Re(lambda) / |lambda|; real roots
 * (overdamped modes) are paired in sorted order, f = sqrt(l1 l2) / 2 pi and
 * zeta = -(l1 + l2) / (2 sqrt(l1 l2)). Modes are sorted by f.
 *
 * Pure functions of the job and the design: the result document renders them
 * without anything from the run.
 */
#ifndef QC_RESPONSE_H
#define QC_RESPONSE_H

#include "job.h"

#define QC_RESPONSE_POINTS 100
#define QC_RESPONSE_F_LO   0.5
#define QC_RESPONSE_F_HI   80.0

typedef struct qc_response {
    double f[QC_RESPONSE_POINTS];
    double seat[QC_RESPONSE_POINTS], seat_wk[QC_RESPONSE_POINTS], ws[QC_RESPONSE_POINTS];
    double wk[QC_RESPONSE_POINTS], road_psd[QC_RESPONSE_POINTS];
    int has_psd;
} qc_response;

typedef struct qc_mode {
    double f;    /* Hz */
    double zeta; /* damping ratio */
} qc_mode;

/* The curves of a design at the job's mean parameters. -1 for a design the
 * model refuses (then *out is NaN-filled). */
int qc_response_curves(const qc_job *job, const double design[QC_NDESIGN], qc_response *out);

/* The three modes of the full uncertain vector x (QC_NX) with the job's m1
 * and cp1. 0, or -1 for an invalid design or roots that did not converge. */
int qc_response_modes_x(const double x[QC_NX], double m1, double cp1, qc_mode modes[3]);

/* The same at the job's mean parameters and a design. */
int qc_response_modes(const qc_job *job, const double design[QC_NDESIGN], qc_mode modes[3]);

#endif
