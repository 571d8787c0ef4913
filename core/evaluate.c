/*
 * evaluate.c - one design on a job's road, outside the optimisation.
 *
 * The deterministic response at the mean parameters, optionally the moments
 * of the job's uq method and a Monte Carlo sample drawn from the same stream
 * as the pipeline's Monte Carlo phase (qc_rng_stream_seed), so that an
 * evaluation of design A reproduces the run's table for the same sample
 * count (with monte_carlo.roads = "fresh" on the same pool of fresh roads),
 * and the importance factors of both. Every evaluation mode of the job
 * applies (core/ensemble.h). The ride figures (ride.h) come from the same
 * kernel pass as a_w and ws_max (qc_ens_all_ride: the same numbers, bit for
 * bit, as the plain pass), with their moments by the job's uq method and
 * their Monte Carlo mean and std (not on fresh roads: the road pool has no
 * ride kernel).
 */
#include "evaluate.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ensemble.h"
#include "importance.h"
#include "qc_limits.h"
#include "rng.h"
#include "roadpool.h"
#include "uq.h"

/* The moments of figure f by the job's uq method over the ensemble's roads
 * (the law of total variance of qc_ens_moments, applied to one output). */
static void ride_moments(const qc_ensemble *e, const qc_job *job, const double *mu,
                         const double *sd, size_t npts, const qc_ride *ride, int f, double *g,
                         double *zero, double *mean, double *std)
{
    size_t slots = qc_ens_slots(e);
    for (size_t k = 0; k < slots * npts; k++)
        g[k] = ride[k].v[f];
    qc_moments m;
    qc_ens_moments(e, job, mu, sd, npts, g, g, zero, 0, &m);
    *mean = m.aw_mean;
    *std = m.aw_std;
}

static void ride_mc(const qc_ride *ride, size_t n, qc_ride_result *out)
{
    for (int f = 0; f < QC_RIDE_N; f++) {
        double s = 0, q = 0;
        for (size_t i = 0; i < n; i++)
            s += ride[i].v[f];
        double m = s / (double)n;
        for (size_t i = 0; i < n; i++)
            q += (ride[i].v[f] - m) * (ride[i].v[f] - m);
        out->mc_mean.v[f] = m;
        out->mc_std.v[f] = sqrt(q / (double)(n - 1));
    }
    out->has_mc = 1;
}

/* The Monte Carlo samples on the pipeline's fresh roads (same stream, same
 * sample-to-road mapping). */
static int simulate_fresh(const qc_job *job, const qc_exec *exec, size_t n, const double *x,
                          double *aw, double *ws, qc_ride *ride, qc_error *err)
{
    qc_roadpool *pool;
    int rc =
        qc_roadpool_create(job, job->monte_carlo.road_pool,
                           qc_rng_stream_seed(job->seed, QC_STREAM_FRESH_ROADS), exec, &pool, err);
    if (rc != QC_OK)
        return rc;
    rc = qc_roadpool_simulate_ride(pool, exec, 0, n, x, aw, ws, ride);
    qc_roadpool_free(pool);
    if (rc != QC_OK)
        return qc_fail(err, rc, NULL, "%s", rc == QC_ECANCELLED ? "cancelled" : "simulation");
    return QC_OK;
}

int qc_evaluate_design(const qc_job *job, const qc_exec *exec, const double design[QC_NDESIGN],
                       int taylor, long mc_samples, qc_design_result *out, qc_error *err)
{
    memset(out, 0, sizeof *out);
    memcpy(out->design, design, sizeof out->design);
    if (mc_samples < 0 || mc_samples > QC_MAX_MC_SAMPLES)
        return qc_fail(err, QC_ELIMIT, "/monte_carlo/samples", "samples must be 0..%d",
                       QC_MAX_MC_SAMPLES);
    qc_ensemble e;
    int rc = qc_ens_init_exec(&e, job, exec, err);
    if (rc != QC_OK)
        return rc;
    size_t slots = qc_ens_slots(&e);
    size_t n = QC_TAYLOR_POINTS > (size_t)mc_samples ? QC_TAYLOR_POINTS : (size_t)mc_samples;
    double *x = malloc(n * QC_NX * sizeof *x), *aw = malloc(n * slots * sizeof *aw);
    double *ws = malloc(n * slots * sizeof *ws), *wsd = malloc(n * sizeof *wsd), *z = NULL;
    qc_ride *ride = malloc(n * slots * sizeof *ride);
    if (!x || !aw || !ws || !wsd || !ride) {
        rc = qc_fail(err, QC_ENOMEM, NULL, "no memory for the evaluation");
        goto done;
    }
    double mu[QC_NX], sd[QC_NX], h[QC_NX];
    qc_uq_mean_std(job, design, mu, sd);
    qc_uq_offsets(job, mu, sd, h);
    qc_uq_points(mu, h, x);
    size_t npts = taylor ? QC_TAYLOR_POINTS : 1;
    rc = qc_ens_all_ride(&e, exec, npts, x, aw, ws, wsd, ride);
    if (rc != QC_OK) {
        rc = qc_fail(err, rc, NULL, "%s", rc == QC_ECANCELLED ? "cancelled" : "simulation");
        goto done;
    }
    qc_ens_point(&e, npts, aw, ws, wsd, 0, &out->aw, &out->ws_max, &out->ws_max_std);
    if (!isfinite(out->aw) || !isfinite(out->ws_max)) {
        rc = qc_fail(err, QC_ENUMERIC, "/design", "the design's simulation is not finite");
        goto done;
    }
    qc_ens_ride_point(&e, npts, ride, 0, &out->ride.at_mean);
    out->ride.fs = qc_ride_static_load(job->model.m1, job->model.g, mu);
    out->ride.hours = 8.0; /* the caller may set another exposure */
    out->ride.has = 1;
    if (taylor) {
        qc_ens_moments(&e, job, mu, sd, npts, aw, ws, wsd, 0, &out->taylor);
        rc = qc_uq_moments_finite(job, &out->taylor, design, err);
        if (rc != QC_OK)
            goto done;
        out->violation =
            qc_taylor_violation(&out->taylor, qc_normal_ppf(job->reliability), job->ws_crit);
        /* First-order shares from the method's own points and offsets, on
         * the outputs averaged over the job's roads (one road: as is). */
        double gaw[QC_TAYLOR_POINTS], gws[QC_TAYLOR_POINTS], gsd;
        for (size_t k = 0; k < QC_TAYLOR_POINTS; k++)
            qc_ens_point(&e, npts, aw, ws, wsd, k, &gaw[k], &gws[k], &gsd);
        qc_importance_first_order(sd, h, gaw, gws, &out->importance);
        /* ws and wsd are free now: scratch for the per-figure moments (npts
         * zeros for wsd, the road-to-road spread the figures do not have). */
        for (size_t k = 0; k < npts; k++)
            wsd[k] = 0.0;
        for (int f = 0; f < QC_RIDE_N; f++)
            ride_moments(&e, job, mu, sd, npts, ride, f, ws, wsd, &out->ride.mean.v[f],
                         &out->ride.std.v[f]);
        out->ride.has_moments = 1;
    }
    if (mc_samples > 0) {
        /* The same stream as the pipeline's Monte Carlo phase, and the same
         * sample-to-road assignment, so that `eval --mc N` at a design
         * matches the run's table. */
        qc_rng r;
        qc_rng_seed(&r, qc_rng_stream_seed(job->seed, QC_STREAM_MONTE_CARLO));
        z = malloc((size_t)mc_samples * QC_NX * sizeof *z);
        if (!z || qc_uq_sample(&r, job->monte_carlo.sampling, (size_t)mc_samples, QC_NX, z)) {
            rc = qc_fail(err, QC_ENOMEM, NULL, "no memory for the samples");
            goto done;
        }
        for (long i = 0; i < mc_samples; i++)
            for (int j = 0; j < QC_NX; j++)
                x[(size_t)i * QC_NX + (size_t)j] = mu[j] + sd[j] * z[(size_t)i * QC_NX + (size_t)j];
        if (job->monte_carlo.roads == QC_ROADS_FRESH) {
            rc = simulate_fresh(job, exec, (size_t)mc_samples, x, aw, ws, ride, err);
            if (rc != QC_OK)
                goto done;
        } else {
            rc = qc_ens_samples_ride(&e, exec, 0, (size_t)mc_samples, x, aw, ws, ride);
            if (rc != QC_OK) {
                rc = qc_fail(err, rc, NULL, "%s", rc == QC_ECANCELLED ? "cancelled" : "simulation");
                goto done;
            }
        }
        for (long i = 0; i < mc_samples; i++)
            if (!isfinite(aw[i]) || !isfinite(ws[i])) {
                rc = qc_fail(err, QC_ENUMERIC, "/monte_carlo",
                             "a Monte Carlo sample is not finite (a sampled mass, stiffness or "
                             "damping is not positive: lower the deviations)");
                goto done;
            }
        qc_mc_stats_compute(aw, ws, (size_t)mc_samples, job->ws_crit, &out->mc);
        if (job->monte_carlo.roads == QC_ROADS_FRESH)
            qc_roadpool_cluster_ci(ws, (size_t)mc_samples, job->monte_carlo.road_pool, job->ws_crit,
                                   &out->mc);
        qc_importance_src(z, sd, (size_t)mc_samples, aw, ws, &out->mc_importance, out->mc_r2);
        ride_mc(ride, (size_t)mc_samples, &out->ride);
    }
    out->has_importance = taylor || mc_samples > 0;
    rc = QC_OK;
done:
    free(x);
    free(aw);
    free(ws);
    free(wsd);
    free(ride);
    free(z);
    qc_ens_free(&e);
    return rc;
}
