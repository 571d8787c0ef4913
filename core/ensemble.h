/*
 * ensemble.h - how a job evaluates a point x: the one place that knows the
 * evaluation modes (issue 11).
 *
 *   time, K = 1   the paper: one Newmark simulation on the job's one road
 *                 (exactly qc_model_simulate);
 *   time, K > 1   road.realisations = K fixed roads (seeds qc_road_seed, the
 *                 same for every design of the job, so designs are compared
 *                 on the same roads): a point costs K simulations;
 *   spectral      the stationary response (spectral.h): a point costs one
 *                 evaluation and gives a_w, E[ws_max] and the road-to-road
 *                 std of ws_max; no road seed enters.
 * The budgets count simulations, so one evaluation of one point costs
 * qc_ens_cost(e) of them.
 *
 * Combining roads. The robust moments of a design (qc_ens_moments) are
 * computed on each road with the job's uq method and combined by the law of
 * total variance over the roads: mean = the average of the per-road means,
 * variance = the average of the per-road variances + the sample variance
 * (K - 1 in the denominator: the K roads are a sample of the road class) of
 * the per-road means. Spectral: the uq method runs on a_w and E[ws_max], and
 * the road-to-road variance of ws_max (the method's mean of std^2 over the
 * points) is added to Var(ws). The deterministic value of a point
 * (qc_ens_point) is the average over the roads.
 *
 * Monte Carlo (qc_ens_samples): sample i (its index in the whole run) is
 * simulated on road i mod K; spectral samples draw ws_max from the
 * road-to-road (Gumbel) distribution of their point with a uniform that is a
 * pure function of (job seed, i), so that a sample's value does not depend
 * on chunking, threads or resumption.
 *
 * Thread-safety: read-only after init; any number of threads may evaluate.
 */
#ifndef QC_ENSEMBLE_H
#define QC_ENSEMBLE_H

#include <stddef.h>
#include <stdint.h>

#include "exec.h"
#include "job.h"
#include "model.h"
#include "qc_error.h"
#include "spectral.h"
#include "uq.h"

typedef struct qc_ensemble {
    qc_evaluation evaluation;
    int nroads;       /* K (time domain); 1 for spectral */
    qc_model *roads;  /* K models, each with its road (owned); NULL for spectral */
    qc_spectral spec; /* spectral only */
    uint64_t spread_seed;
    uint64_t ride_seed; /* spectral Monte Carlo: the dtl draw (QC_STREAM_RIDE_SPREAD) */
    int ride_record;    /* job->ride_spread "record": the ride figures' road spread */
} qc_ensemble;

/* Build the roads or the spectral lines of a validated job. On success *e
 * owns them (qc_ens_free, safe on a zeroed ensemble). */
int qc_ens_init(qc_ensemble *e, const qc_job *job, qc_error *err);
/* The same, polling exec's cancel callback while the roads are built
 * (QC_ECANCELLED; exec may be NULL). */
int qc_ens_init_exec(qc_ensemble *e, const qc_job *job, const qc_exec *exec, qc_error *err);
void qc_ens_free(qc_ensemble *e);

/* Simulations one evaluation of one point costs: K, or 1 for spectral. */
long qc_ens_cost(const qc_ensemble *e);

/* Output slots per point of qc_ens_all: K (time) or 1 (spectral). */
size_t qc_ens_slots(const qc_ensemble *e);

/* Evaluate n points (x: n rows of QC_NX) on every road: aw and ws hold
 * qc_ens_slots(e) x n values, road k of point i at [k n + i]; spectral:
 * aw[i], ws[i] = E[ws_max] and wsd[i] = its road-to-road std (wsd must hold
 * n values; time mode leaves it alone and accepts NULL). Invalid points get
 * NaN. QC_OK, QC_ECANCELLED or QC_ENOMEM. */
int qc_ens_all(const qc_ensemble *e, const qc_exec *exec, size_t n, const double *x, double *aw,
               double *ws, double *wsd);

/* Monte Carlo samples first .. first + n - 1 at points x: one value each
 * (sample i on road i mod K; spectral: a road-to-road draw of ws_max). */
int qc_ens_samples(const qc_ensemble *e, const qc_exec *exec, long first, size_t n, const double *x,
                   double *aw, double *ws);

/* qc_ens_all and qc_ens_samples with the ride figures (ride.h) of every
 * value in ride (the same layout as aw): time domain from the same kernel
 * pass (qc_model_simulate_batch_ride; aw and ws bit for bit those of the
 * plain calls), spectral from the lines (qc_ride_spectral). */
int qc_ens_all_ride(const qc_ensemble *e, const qc_exec *exec, size_t n, const double *x,
                    double *aw, double *ws, double *wsd, qc_ride *ride);
int qc_ens_samples_ride(const qc_ensemble *e, const qc_exec *exec, long first, size_t n,
                        const double *x, double *aw, double *ws, qc_ride *ride);

/* The ride figures of point i of a qc_ens_all_ride call over n points,
 * averaged over the roads (as a_w is). */
void qc_ens_ride_point(const qc_ensemble *e, size_t n, const qc_ride *ride, size_t i, qc_ride *out);

/* The deterministic values of point i of a qc_ens_all call over n points:
 * a_w and ws_max averaged over the roads (spectral: a_w and E[ws_max]), and
 * the road-to-road std of ws_max (K - 1 denominator; 0 for one road). */
void qc_ens_point(const qc_ensemble *e, size_t n, const double *aw, const double *ws,
                  const double *wsd, size_t i, double *aw0, double *ws0, double *ws_sd);

/* Robust moments of the design with mean mu and deviations sd whose
 * QC_TAYLOR_POINTS points (qc_uq_points) are points first .. first + 14 of
 * a qc_ens_all call over n points. */
void qc_ens_moments(const qc_ensemble *e, const qc_job *job, const double mu[QC_NX],
                    const double sd[QC_NX], size_t n, const double *aw, const double *ws,
                    const double *wsd, size_t first, qc_moments *out);

/* The road-to-road standard deviation of ride figure f (ride.h) at the
 * parameters x over one record: in the spectral evaluation with ride_spread
 * "record" the
 * finite-record spread of dtl (qc_ride_spectral's dtl_sd) and, through
 * liftoff = Phi(-1 / dtl), of liftoff; 0 for the other figures and in the
 * time domain (whose K roads carry it in the law of total variance). */
double qc_ens_ride_road_sd(const qc_ensemble *e, const double x[QC_NX], int f);

/* Mean and std of ride figure f of the design whose uq points are points
 * first .. first + 14 of a qc_ens_all_ride call over n points (ride in its
 * layout): qc_ens_moments on the figure as its own output, with its road
 * spread at the mean parameters mu (qc_ens_ride_road_sd) added in
 * quadrature where there is one. The one way every caller (constraints,
 * objectives, ridetrack, evaluate) gets a figure's moments. */
void qc_ens_ride_moments(const qc_ensemble *e, const qc_job *job, const double mu[QC_NX],
                         const double sd[QC_NX], size_t n, const qc_ride *ride, size_t first, int f,
                         double *mean, double *std);

#endif
