/*
 * ride.h - road holding and the rest of ISO 2631-1's evaluation (issue 20 §1):
 * the dynamic tyre load, lift-off, VDV, MTVV and the crest factor of one
 * simulation, their spectral forms, and the ISO 2631-1 readings of a_w
 * (Annex C comfort reactions, Annex B health guidance caution zone).
 *
 * The figures (docs/ride.md). With the static wheel load
 * F_s = (m1 + ms + mc) g and the dynamic tyre force
 * F_d = kp1 (xi - z1) + cp1 (xi' - z1') (z from static equilibrium) on the
 * N + 1 samples of the record, and y the W_k-weighted seat acceleration
 * (the signal whose RMS is a_w):
 *   dtl     RMS(F_d) / F_s                                      1
 *   dtl_max max |F_d| / F_s                                     1
 *   liftoff fraction of samples with F_d < -F_s (the wheel off) 1
 *   vdv     (sum_n y_n^4 dt)^(1/4)                              m/s^1.75
 *   crest   max |y| / a_w                                       1
 *   mtvv    max over n >= W of sqrt(sum of y^2 over the last W
 *           samples / W), W = round(tau / dt), tau = 1 s       m/s^2
 *           (NaN when N < W: the record is shorter than tau)
 * The time-domain figures come from the same pass as a_w (model.h,
 * qc_model_simulate_batch_ride): accumulators per design (qc_ride_acc),
 * turned into figures by qc_ride_finish. With weighting "bands" (a_w from the
 * record's spectrum) vdv, crest and mtvv still use the Annex A filter's
 * signal, and crest divides by that signal's RMS.
 *
 * Spectral (evaluation "spectral", qc_ride_spectral): the stationary Gaussian
 * response to the road lines. dtl exactly, from F_d / xi =
 * (kp1 + j w cp1)(1 - Z_1 / xi); liftoff = Phi(-1 / dtl); vdv = (3 a_w^4 T)^(1/4)
 * (the Gaussian fourth moment E[y^4] = 3 sigma^4); dtl_max and crest by the
 * peak-factor model of ws_max (qc_spectral_peak, s = 0: the two-sided
 * maximum) on the spectral moments of F_d and of y; mtvv NaN (no model).
 *
 * Thread-safety: pure functions on caller-owned data.
 */
#ifndef QC_RIDE_H
#define QC_RIDE_H

#include <stddef.h>

#include "job.h"
#include "spectral.h"

/* The figures, in the order of qc_ride.v. Append only. */
enum {
    QC_RIDE_DTL = 0,
    QC_RIDE_DTL_MAX = 1,
    QC_RIDE_LIFTOFF = 2,
    QC_RIDE_VDV = 3,
    QC_RIDE_CREST = 4,
    QC_RIDE_MTVV = 5,
    QC_RIDE_N = 6
};

/* The running-RMS integration time of MTVV (ISO 2631-1 §6.3.1), s. */
#define QC_RIDE_TAU 1.0

typedef struct qc_ride {
    double v[QC_RIDE_N]; /* NaN: not available (mtvv of a short record, spectral mtvv) */
} qc_ride;

/* The figures of one design in an evaluation (qc_design_result.ride). */
typedef struct qc_ride_result {
    int has;         /* the figures were computed */
    qc_ride at_mean; /* at the mean parameters (averaged over the roads) */
    double fs;       /* static wheel load F_s there, N */
    double hours;    /* daily exposure of the Annex B reading, h (qc_ride_health) */
    int has_moments; /* the job's uq method: */
    qc_ride mean, std;
    int has_mc; /* the Monte Carlo sample (n - 1 std): */
    qc_ride mc_mean, mc_std;
    /* Runs only (outputs.ride, core/ridetrack.h): each figure's shares of
     * its variance per uncertain variable (QC_X_* order; first-order from
     * the uq points, src2 from the Monte Carlo samples, as importance.h
     * computes them for a_w; NaN where there is no spread), and its
     * histogram on edges shared by the three designs (bins + 1 and bins
     * values; NULL where not computed; borrowed from the tracker). */
    int has_importance, has_mc_importance;
    double imp[QC_RIDE_N][QC_NX], mc_imp[QC_RIDE_N][QC_NX];
    int bins;
    const double *edges[QC_RIDE_N];
    const long *hist[QC_RIDE_N];
} qc_ride_result;

/* "dtl", "dtl_max", "liftoff", "vdv", "crest", "mtvv"; NULL outside 0..QC_RIDE_N-1. */
const char *qc_ride_name(int i);
/* Index of a figure's name, -1 when unknown. */
int qc_ride_index(const char *name);
/* The figure's unit ("1", "m/s^1.75", "m/s^2"). */
const char *qc_ride_unit(int i);

/* Static wheel load F_s = (m1 + ms + mc) g of design x (QC_NX), N. */
double qc_ride_static_load(double m1, double g, const double *x);

/* Samples of the MTVV window at step dt: round(QC_RIDE_TAU / dt). */
long qc_ride_window(double dt);

/* Per-design accumulators of one record (every sum over the N + 1 samples). */
typedef struct qc_ride_acc {
    double f2;         /* sum F_d^2, N^2 */
    double fmax, fmin; /* extremes of F_d, N */
    double nlift;      /* samples with F_d < -F_s */
    double y4;         /* sum y^4 */
    double ymax;       /* max |y| */
    double win;        /* largest sum of y^2 over W consecutive samples (-1: none) */
} qc_ride_acc;

/* Figures from the accumulators of a record of npts = N + 1 samples at step
 * dt, with a_w (the RMS of y, for crest), F_s and the window W. */
void qc_ride_finish(const qc_ride_acc *a, long npts, double dt, double aw, double fs, long window,
                    qc_ride *out);

/* Accumulate the y-part (y4, ymax, win) of a whole weighted record y[0..n-1]
 * (window W; ring: W doubles of scratch). Also returns sum y^2 in *sumsq
 * (may be NULL). Used by the kernel's band-weighting path and the tests. */
void qc_ride_acc_signal(const double *y, size_t n, long window, double *ring, qc_ride_acc *a,
                        double *sumsq);

/* The figures straight from a record (tests, series): tyre force fd[n] (N),
 * weighted seat acceleration y[n], step dt, static load fs. Allocates the
 * window's scratch; returns 0, or -1 when out of memory. */
int qc_ride_from_record(const double *fd, const double *y, size_t n, double dt, double fs,
                        qc_ride *out);

/* Spectral figures of design x on the lines of s (spectral.h): dtl,
 * liftoff, vdv (T = s->duration), dtl_max and crest by the peak factor,
 * mtvv NaN. aw is the design's spectral a_w (qc_spectral_batch). Returns 0,
 * or -1 for an invalid design (figures NaN). sigma_fd, when not NULL,
 * receives RMS(F_d) in N; dtl_sd, when not NULL, the road-to-road standard
 * deviation of dtl over a record of T = s->duration (the finite-record
 * spread, qc_ride_ms_variance, by the delta method: sd(dtl) = dtl sd(M) /
 * (2 M)), NaN when out of memory. */
int qc_ride_spectral(const qc_spectral *s, const double *x, double aw, qc_ride *out,
                     double *sigma_fd, double *dtl_sd);

/* The variance over random phases of the mean square M = (1/T) int_0^T F^2
 * of F(t) = sum_i sqrt(2 p_i) cos(omega_i t + phi_i), the lines of s with
 * powers p[0..nlines-1] and independent uniform phases (what one road of a
 * time-domain ensemble is): the difference-frequency terms
 * sum_{i != j} p_i p_j sinc^2((omega_i - omega_j) T / 2), summed exactly
 * over QC_SPECTRAL_KWIN neighbours on each side and past them at line i's
 * own power; the sum-frequency and double-frequency terms, below
 * 4 / ((omega_i + omega_j) T)^2 each, are left out. */
double qc_ride_ms_variance(const qc_spectral *s, const double *p);

/* The complex transfer function of the dynamic tyre force F_d / xi of design
 * x at f Hz, N/m. -1 for an invalid design. */
int qc_ride_tyre_transfer(const double *x, double m1, double cp1, double f, double *re, double *im);

/* ISO 2631-1 Annex C (C.2.3): the likely comfort reactions of a_w, as the
 * overlapping bands are printed (m/s^2):
 *   < 0.315 not uncomfortable, 0.315-0.63 a little uncomfortable,
 *   0.5-1 fairly uncomfortable, 0.8-1.6 uncomfortable,
 *   1.25-2.5 very uncomfortable, > 2 extremely uncomfortable.
 * Writes up to two labels (an a_w in an overlap falls in both) and returns
 * how many (0 for a non-finite a_w). */
#define QC_RIDE_COMFORT_BANDS 6
int qc_ride_comfort(double aw, const char *labels[2]);

/* ISO 2631-1 Annex B (B.3.1, Figure B.1, eq. B.1: a_w T^(1/2) constant): the
 * health guidance caution zone for a daily exposure of `hours` (0 < hours
 * <= 24) is [QC_RIDE_HGCZ_LO, QC_RIDE_HGCZ_HI] x sqrt(8 / hours) m/s^2.
 * Writes the zone's bounds and returns "below", "within" or "above" (NULL
 * for a non-finite a_w or hours outside (0, 24]). */
#define QC_RIDE_HGCZ_LO 0.43 /* m/s^2 at 8 h */
#define QC_RIDE_HGCZ_HI 0.86
const char *qc_ride_health(double aw, double hours, double *lo, double *hi);

#endif
