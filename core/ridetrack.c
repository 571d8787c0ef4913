/*
 * ridetrack.c - the ride figures of a run's designs (see ridetrack.h).
 */
#include "ridetrack.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "constraints.h"
#include "objectives.h"
#include "importance.h"
#include "pipeline.h"
#include "uq.h"

_Static_assert(QC_RIDETRACK_DESIGNS == QC_NDESIGNS, "one ride result per design");

int qc_ridetrack_init(qc_ridetrack *t, const qc_job *job, size_t slots)
{
    memset(t, 0, sizeof *t);
    if ((!job->outputs.ride && !qc_ride_needed(job)) || job->problem != QC_PROBLEM_SUSPENSION)
        return QC_OK;
    t->on = 1;
    t->samples = job->monte_carlo.samples;
    t->bins = job->monte_carlo.bins;
    t->pts = calloc(slots * QC_TAYLOR_POINTS, sizeof *t->pts);
    int fail = !t->pts;
    for (int d = 0; d < QC_RIDETRACK_DESIGNS; d++) {
        t->mc[d] = calloc((size_t)(t->samples > 0 ? t->samples : 1), sizeof *t->mc[d]);
        fail |= !t->mc[d];
    }
    if (fail) {
        qc_ridetrack_free(t);
        return QC_ENOMEM;
    }
    return QC_OK;
}

void qc_ridetrack_free(qc_ridetrack *t)
{
    free(t->pts);
    for (int d = 0; d < QC_RIDETRACK_DESIGNS; d++) {
        free(t->mc[d]);
        for (int f = 0; f < QC_RIDE_N; f++)
            free(t->hist[d][f]);
    }
    for (int f = 0; f < QC_RIDE_N; f++)
        free(t->edges[f]);
    memset(t, 0, sizeof *t);
}

qc_ride *qc_ridetrack_points(qc_ridetrack *t)
{
    return t->on ? t->pts : NULL;
}

void qc_ridetrack_design(qc_ridetrack *t, int d, const qc_ensemble *e, const qc_job *job,
                         const double mu[QC_NX], const double sd[QC_NX])
{
    if (!t->on)
        return;
    qc_ride_result *r = &t->res[d];
    size_t slots = qc_ens_slots(e), n = QC_TAYLOR_POINTS;
    qc_ens_ride_point(e, n, t->pts, 0, &r->at_mean);
    r->fs = qc_ride_static_load(job->model.m1, job->model.g, mu);
    r->hours = 8.0;
    r->has = 1;
    /* One figure at a time through the moments of the ensemble (aw = ws =
     * the figure, no road-to-road spread). */
    double g[QC_MAX_REALISATIONS * QC_TAYLOR_POINTS], zero[QC_TAYLOR_POINTS] = {0};
    for (int f = 0; f < QC_RIDE_N; f++) {
        for (size_t k = 0; k < slots * n; k++)
            g[k] = t->pts[k].v[f];
        qc_moments m;
        qc_ens_moments(e, job, mu, sd, n, g, g, zero, 0, &m);
        r->mean.v[f] = m.aw_mean;
        r->std.v[f] = m.aw_std;
    }
    r->has_moments = 1;
    /* First-order shares from the points (averaged over the roads). */
    double h[QC_NX], gp[QC_TAYLOR_POINTS];
    qc_uq_offsets(job, mu, sd, h);
    for (int f = 0; f < QC_RIDE_N; f++) {
        for (size_t k = 0; k < n; k++) {
            qc_ride avg;
            qc_ens_ride_point(e, n, t->pts, k, &avg);
            gp[k] = avg.v[f];
        }
        qc_importance imp;
        qc_importance_first_order(sd, h, gp, gp, &imp);
        memcpy(r->imp[f], imp.aw, sizeof imp.aw);
    }
    r->has_importance = 1;
}

qc_ride *qc_ridetrack_samples(qc_ridetrack *t, int d, long first)
{
    return t->on ? t->mc[d] + first : NULL;
}

/* Every value of figure f of design d finite? */
static int all_finite(const qc_ridetrack *t, int d, int f)
{
    for (long i = 0; i < t->samples; i++)
        if (!isfinite(t->mc[d][i].v[f]))
            return 0;
    return 1;
}

/* The histograms of every figure on edges shared by the three designs. */
static int histograms(qc_ridetrack *t, double *g)
{
    size_t n = (size_t)t->samples;
    for (int f = 0; f < QC_RIDE_N; f++) {
        int ok = 1;
        double lo = INFINITY, hi = -INFINITY;
        for (int d = 0; d < QC_RIDETRACK_DESIGNS; d++) {
            ok &= all_finite(t, d, f);
            for (size_t i = 0; ok && i < n; i++) {
                lo = fmin(lo, t->mc[d][i].v[f]);
                hi = fmax(hi, t->mc[d][i].v[f]);
            }
        }
        if (!ok)
            continue; /* a figure without a value (spectral mtvv): no histogram */
        t->edges[f] = malloc(((size_t)t->bins + 1) * sizeof *t->edges[f]);
        if (!t->edges[f])
            return QC_ENOMEM;
        qc_hist_edges(lo, hi, t->bins, t->edges[f]);
        for (int d = 0; d < QC_RIDETRACK_DESIGNS; d++) {
            t->hist[d][f] = calloc((size_t)t->bins, sizeof *t->hist[d][f]);
            if (!t->hist[d][f])
                return QC_ENOMEM;
            for (size_t i = 0; i < n; i++)
                g[i] = t->mc[d][i].v[f];
            qc_hist_count(g, n, t->edges[f], t->bins, t->hist[d][f]);
        }
    }
    return QC_OK;
}

int qc_ridetrack_result(qc_ridetrack *t, int d, const double *z, const double sd[QC_NX],
                        qc_ride_result *out)
{
    if (!t->on)
        return QC_OK;
    qc_ride_result *r = &t->res[d];
    if (t->samples >= 2) {
        size_t n = (size_t)t->samples;
        double *g = malloc(n * sizeof *g);
        if (!g)
            return QC_ENOMEM;
        if (!t->hist_done) {
            int rc = histograms(t, g);
            t->hist_done = 1;
            if (rc != QC_OK) {
                free(g);
                return rc;
            }
        }
        for (int f = 0; f < QC_RIDE_N; f++) {
            double s = 0, q = 0;
            for (size_t i = 0; i < n; i++)
                s += t->mc[d][i].v[f];
            double m = s / (double)n;
            for (size_t i = 0; i < n; i++)
                q += (t->mc[d][i].v[f] - m) * (t->mc[d][i].v[f] - m);
            r->mc_mean.v[f] = m;
            r->mc_std.v[f] = sqrt(q / (double)(n - 1));
            for (size_t i = 0; i < n; i++)
                g[i] = t->mc[d][i].v[f];
            qc_importance imp;
            if (all_finite(t, d, f) && z) {
                qc_importance_src(z, sd, n, g, g, &imp, NULL);
            } else {
                for (int k = 0; k < QC_NX; k++)
                    imp.aw[k] = NAN;
            }
            memcpy(r->mc_imp[f], imp.aw, sizeof imp.aw);
            r->edges[f] = t->edges[f];
            r->hist[f] = t->hist[d][f];
        }
        free(g);
        r->bins = t->bins;
        r->has_mc = r->has_mc_importance = 1;
    }
    *out = *r;
    return QC_OK;
}

static void put_result(qc_buf *b, const qc_ride_result *r)
{
    qc_buf_put_f64s(b, r->at_mean.v, QC_RIDE_N);
    qc_buf_put_f64s(b, r->mean.v, QC_RIDE_N);
    qc_buf_put_f64s(b, r->std.v, QC_RIDE_N);
    qc_buf_put_f64(b, r->fs);
    for (int f = 0; f < QC_RIDE_N; f++)
        qc_buf_put_f64s(b, r->imp[f], QC_NX);
}

static void get_result(qc_reader *rd, qc_ride_result *r)
{
    qc_reader_f64s(rd, r->at_mean.v, QC_RIDE_N);
    qc_reader_f64s(rd, r->mean.v, QC_RIDE_N);
    qc_reader_f64s(rd, r->std.v, QC_RIDE_N);
    r->fs = qc_reader_f64(rd);
    for (int f = 0; f < QC_RIDE_N; f++)
        qc_reader_f64s(rd, r->imp[f], QC_NX);
    r->hours = 8.0;
    r->has = r->has_moments = r->has_importance = 1;
}

/* Samples of design d held at (design, done). */
static long have(const qc_ridetrack *t, int d, int design, long done)
{
    return d < design ? t->samples : (d == design && done > 0 ? done : 0);
}

void qc_ridetrack_save(const qc_ridetrack *t, qc_buf *b, int design, long done)
{
    if (!t->on)
        return;
    for (int d = 0; d < QC_RIDETRACK_DESIGNS; d++) {
        if (d < design || (d == design && done >= 0))
            put_result(b, &t->res[d]);
        for (long i = 0; i < have(t, d, design, done); i++)
            qc_buf_put_f64s(b, t->mc[d][i].v, QC_RIDE_N);
    }
}

void qc_ridetrack_load(qc_ridetrack *t, qc_reader *r, int design, long done)
{
    if (!t->on)
        return;
    for (int d = 0; d < QC_RIDETRACK_DESIGNS; d++) {
        if (d < design || (d == design && done >= 0))
            get_result(r, &t->res[d]);
        for (long i = 0; i < have(t, d, design, done); i++)
            qc_reader_f64s(r, t->mc[d][i].v, QC_RIDE_N);
    }
}
