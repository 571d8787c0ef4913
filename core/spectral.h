/*
 * spectral.h - the stationary random-vibration evaluation of the quarter car
 * (evaluation = "spectral", issue 11 section 1).
 *
 * The road is a sum of sinusoids (ISO 8608 lines, or the job's explicit
 * lines): line i has spatial frequency n_i, amplitude A_i and temporal
 * frequency f_i = n_i v. The car is linear, so its stationary response to
 * line i is the line's amplitude times the transfer function at
 * omega_i = 2 pi f_i, from the 3x3 complex system
 *     (K - omega^2 M + j omega C) Z = [kp1 + j omega cp1, 0, 0]^T.
 * With random phases the response is a stationary Gaussian process whose
 * variance is the sum of the lines' (A_i^2 / 2) |H(omega_i)|^2:
 *   a_w   = sqrt(sum_i (A_i^2/2) |W_k(f_i)|^2 |omega_i^2 Z_c|^2), the
 *           expected weighted RMS (analogue Annex A W_k; "bands": the Table 3
 *           factor of the line's one-third-octave band, 0 outside 0.5-80 Hz);
 *   ws    = Z_s - Z_1, with spectral moments lambda_k = sum_i omega_i^k
 *           (A_i^2/2) |ws_i|^2 (k = 0, 1, 2): sigma = sqrt(lambda_0),
 *           up-crossing rate nu_0 = sqrt(lambda_2 / lambda_0) / (2 pi),
 *           bandwidth delta = sqrt(1 - lambda_1^2 / (lambda_0 lambda_2));
 *   ws_max over the road's duration T: qc_spectral_peak (below).
 * No random number and no road seed enters: the result is a property of the
 * car, the road class and the speed. The stationary response leaves out the
 * start-up transient of the time-domain simulation (which starts at rest) by
 * design.
 *
 * The kernel. qc_spectral_init computes once per job, per line, omega_i,
 * omega_i^2 and the factors of the sums (the W_k and road weights folded in).
 * The 3x3 solve is done in closed form on the chain structure of the car:
 * with a1 = ks1 + j w cs1, a2 = kss + j w css, t = kp1 + j w cp1,
 * p = a2 - w^2 mc, N = p (a1 - w^2 ms) - w^2 mc a2 and
 * Den = (t + a1 - w^2 m1) N - a1^2 p,
 *     Z_c = t a1 a2 / Den,   Z_s - Z_1 = w^2 t (p ms + mc a2) / Den,
 * so each line costs four complex products and one real division per design,
 * and QC_SPECTRAL_BATCH designs advance in lockstep in vector registers
 * (lines in the outer loop, no allocation). Every lane does the same
 * operations, so a design's numbers do not depend on its batch.
 *
 * Thread-safety: a qc_spectral is read-only after init.
 */
#ifndef QC_SPECTRAL_H
#define QC_SPECTRAL_H

#include <stddef.h>

#include "exec.h"
#include "job.h"
#include "qc_error.h"

#define QC_SPECTRAL_BATCH 8

/* (sin x / x)^2, 1 at x = 0: the finite-record kernel's shape (the table
 * below, and ride.c's pairwise kernel). */
double qc_spectral_sinc2(double x);

/* Neighbours on each side whose finite-record kernel is summed exactly. */
#define QC_SPECTRAL_KWIN 16

typedef struct qc_spectral {
    size_t nlines;
    /* One block (owned), nlines each: omega, omega^2, and the factors of the
     * four sums: a_w^2 (A^2/2 |W|^2 omega^4) and lambda_0..2 of ws
     * (A^2/2 omega^4, omega^5, omega^6; the omega^4 is that of ws = w^2 ...). */
    double *om, *om2, *caw, *c0, *c1, *c2;
    double duration; /* T of the peak factor, s */
    double m1, cp1, g;
    qc_ws_reference ws_reference;
    /* The finite-record kernel of the ride figures' road spread (ride.h,
     * qc_ride_ms_variance): with the lines equally spaced and in order
     * (dw > 0, their spacing in rad/s), kern[d] = sinc^2(d dw T / 2) for
     * d = 1..QC_SPECTRAL_KWIN, and ktail[m] = the sum of kern over
     * d = QC_SPECTRAL_KWIN + 1 .. m (m < nlines; part of the block). dw = 0:
     * each pair's kernel is computed from its frequencies. */
    double dw;
    double kern[QC_SPECTRAL_KWIN + 1];
    double *ktail;
} qc_spectral;

/* Per-design statistics behind the outputs (for tests and diagnostics). */
typedef struct qc_spectral_stats {
    double aw;       /* expected weighted RMS seat acceleration, m/s^2 */
    double sigma_ws; /* RMS of ws about its mean, m */
    double nu0;      /* up-crossing rate of ws, Hz */
    double delta;    /* Vanmarcke's bandwidth of ws, 0..1 */
    double nu_e;     /* equivalent rate of independent excursions, Hz */
    double offset;   /* static offset s of the working space, m */
    double ws_mean;  /* E[max_t |ws(t) - s|] over T, m */
    double ws_std;   /* its road-to-road standard deviation, m */
} qc_spectral_stats;

/* Set up the lines of the job's road (synthesised or road.lines; a sampled
 * profile has no lines: QC_EINVAL at /evaluation). On success *s owns its
 * block (qc_spectral_free). */
int qc_spectral_init(qc_spectral *s, const qc_job *job, qc_error *err);
void qc_spectral_free(qc_spectral *s);

/* At most QC_SPECTRAL_BATCH designs (x: n rows of QC_NX) on the calling
 * thread: a_w, E[ws_max] and the road-to-road std of ws_max. A design with
 * invalid values gets NaN. st may be NULL (else n entries). */
void qc_spectral_batch(const qc_spectral *s, size_t n, const double *x, double *aw, double *ws_mean,
                       double *ws_std, qc_spectral_stats *st);

/* n designs through exec; QC_OK or QC_ECANCELLED (outputs then incomplete). */
int qc_spectral_evaluate(const qc_spectral *s, const qc_exec *exec, size_t n, const double *x,
                         double *aw, double *ws_mean, double *ws_std);

/* The peak-factor model of ws_max = max_t |x(t) - s| over T for a zero-mean
 * stationary Gaussian x with spectral moments lam0..2 (rad/s based):
 *  - each one-sided largest excursion (of x and of -x) follows Davenport's
 *    asymptotic peak factor with Der Kiureghian's standard deviation, at an
 *    equivalent rate of independent excursions nu_e: the smaller of Der
 *    Kiureghian's (1.63 delta^0.45 - 0.38) nu_0 for delta < 0.69 (nu_0
 *    above; the factor held at its delta = 0.1 value below 0.1), which
 *    accounts for the clumping of crossings of a narrow band, and the mean
 *    frequency nu_1 = lambda_1 / (2 pi lambda_0), which accounts for the
 *    clumping of a broad band dominated by its low frequencies (the car's
 *    ws: calibrated against 48 time-domain roads of 100 s, docs/trust.md). With
 *    L = 2 ln(max(nu_e T, e)),
 *        mean = sigma (sqrt(L) + 0.5772 / sqrt(L)),
 *        std  = sigma (1.2 / sqrt(L) - 5.4 / (13 + L^3.2));
 *  - taken as Gumbel with those moments (scale beta = std sqrt(6) / pi) and
 *    independent, max(G+ - s, G- + s) is Gumbel with the same scale and
 *    location u + beta ln(2 cosh(s / beta)): for |s| >> sigma (the paper's
 *    "unloaded" reference) the one-sided peak plus |s|, for s = 0 the
 *    two-sided peak.
 * Writes E[ws_max] and its std (the road-to-road spread). */
void qc_spectral_peak(double lam0, double lam1, double lam2, double duration, double s,
                      double *mean, double *std, qc_spectral_stats *st);

/* The shortest road duration that the peak-factor model tells apart at
 * design (the job's mean parameters): e / nu_e. Below it nu_e T < e, L holds
 * at its floor 2 ln(e) = 2 and E[ws_max] no longer depends on T. *t_floor is
 * 0 for an invalid design. */
int qc_spectral_floor_duration(const qc_job *job, const double design[QC_NDESIGN], double *t_floor,
                               qc_error *err);

/* How far the time domain's digitised W_k filter (bilinear at the job's dt)
 * is from the analogue one the spectral evaluation uses, on the job's road
 * lines: the largest | |H_digital| / |H_analogue| - 1 | over the lines and
 * the line frequency where it is, and the relative change of a_w at the
 * nominal design when the digital magnitudes replace the analogue ones.
 * Zero for weighting "bands" (the same band factors in both). */
int qc_spectral_wk_gap(const qc_job *job, double *max_rel, double *f_at, double *aw_rel,
                       qc_error *err);

/* The complex transfer functions of design x (QC_NX) at f Hz, per metre of
 * road: seat acceleration (m/s^2)/m and working space ws = zs - z1, m/m.
 * Returns -1 for an invalid design. Independent of a job's lines (used by
 * the response curves and the tests). */
int qc_spectral_transfer(const double *x, double m1, double cp1, double f, double *seat_re,
                         double *seat_im, double *ws_re, double *ws_im);

#endif
