/*
 * uq.h - uncertainty: the normal distribution, first-order Taylor moments,
 * Latin hypercube sampling and Monte Carlo statistics (NUMERICS.md section 4).
 */
#ifndef QC_UQ_H
#define QC_UQ_H

#include <stddef.h>

#include "job.h"
#include "qc_error.h"
#include "rng.h"

/* Points of a central-difference Taylor evaluation: the mean, then
 * mean +- h_i e_i for each of the QC_NX variables (+ first). */
#define QC_TAYLOR_POINTS (1 + 2 * QC_NX)

typedef struct qc_moments {
    double aw_mean, aw_std, ws_mean, ws_std;
    double p_fail; /* normal approximation of P(ws_max > ws_crit) */
} qc_moments;

typedef struct qc_mc_stats {
    double aw_mean, aw_std, ws_mean, ws_std; /* sample mean and std (n - 1) */
    double p_fail;                           /* failures / samples */
    double p_fail_lo, p_fail_hi;             /* 95 % Wilson interval */
    long samples, failures;
    double aw_min, aw_max, ws_min, ws_max;
    /* Fresh roads only (road_clusters = the pool's size, else 0): a 95 %
     * interval of p_fail that counts the samples sharing a road as a
     * cluster (roadpool.h, qc_roadpool_cluster_ci); wider than the Wilson
     * interval, which takes the samples as independent. */
    int road_clusters;
    double p_fail_lo_roads, p_fail_hi_roads;
} qc_mc_stats;

/* Standard normal CDF, accurate in both tails (via erfc). */
double qc_normal_cdf(double x);

/* Inverse standard normal CDF for p in (0, 1), to full double precision
 * (Halley refinement on erfc); -INFINITY / INFINITY at 0 / 1, NaN outside. */
double qc_normal_ppf(double p);

/* The uncertain vector of a design: means mu (parameters from the job, design
 * variables = the design) and deviations sd (parameters from the job, design
 * variables job->design_std or cv x value). */
void qc_uq_mean_std(const qc_job *job, const double design[QC_NDESIGN], double mu[QC_NX],
                    double sd[QC_NX]);

/* The QC_TAYLOR_POINTS x QC_NX points to simulate; h_i = step |mu_i|. */
void qc_taylor_points(const double mu[QC_NX], double step, double *x);

/* Moments from the simulated outputs at the Taylor points: E = g(mu),
 * Var = sum sd_i^2 (dg/dx_i)^2; p_fail = P(ws > ws_crit) under the normal
 * assumption. */
void qc_taylor_moments(const double mu[QC_NX], const double sd[QC_NX], double step,
                       const double *aw, const double *ws, double ws_crit, qc_moments *out);

/* The central-difference offsets of qc_taylor_points: h_i = step |mu_i|.
 * Point 1 + 2i is mu + h_i e_i, point 2 + 2i is mu - h_i e_i. */
void qc_taylor_offsets(const double mu[QC_NX], double step, double h[QC_NX]);

/* Constraint violation of Taylor moments: max(0, mu_ws + z_R sigma_ws - ws_crit). */
double qc_taylor_violation(const qc_moments *m, double z_r, double ws_crit);

/* n x d standard normal samples into z (row-major), by Latin hypercube
 * (one stratum per sample and variable, a random permutation per variable,
 * a uniform point in each stratum) or by independent draws. Draws, in order:
 * for each variable the permutation, then the n in-stratum points. Every
 * value is censored to [-QC_SAMPLE_Z_MAX, QC_SAMPLE_Z_MAX] (qc_limits.h).
 * Returns QC_OK or QC_ENOMEM. */
int qc_uq_sample(qc_rng *rng, qc_sampling how, size_t n, int d, double *z);

/* Statistics of n Monte Carlo outputs (n >= 2). */
void qc_mc_stats_compute(const double *aw, const double *ws, size_t n, double ws_crit,
                         qc_mc_stats *out);

/* 95 % Wilson score interval of k successes in n trials. */
void qc_wilson(long k, long n, double *lo, double *hi);

/* bins + 1 equal-width edges spanning [lo, hi] (widened when lo == hi). */
void qc_hist_edges(double lo, double hi, int bins, double *edges);

/* Count v into bins (the last bin includes its upper edge; values outside
 * are clamped to the end bins). */
void qc_hist_count(const double *v, size_t n, const double *edges, int bins, long *counts);

#endif
