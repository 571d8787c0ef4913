/*
 * ensemble.c - the evaluation modes behind one interface (see ensemble.h).
 *
 * Time domain with K roads runs through the batched kernel of model.c. The
 * work is cut into units of at most QC_MODEL_BATCH points that share a road;
 * a unit gathers its points into a small stack buffer when they are not
 * contiguous (Monte Carlo: road k owns samples k, k + K, ...), simulates them
 * and scatters the outputs back. A point's numbers do not depend on its unit
 * (each lane of the kernel does the same operations whatever its
 * neighbours), so the results are independent of the thread count and of how
 * the caller chunks the work. With K = 1 every call goes straight to
 * qc_model_simulate: the paper's numbers are untouched.
 */
#include "ensemble.h"

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "qcx.h"
#include "road.h"
#include "rng.h"

#define EULER_GAMMA 0.57721566490153286

int qc_ens_init(qc_ensemble *e, const qc_job *job, qc_error *err)
{
    return qc_ens_init_exec(e, job, NULL, err);
}

int qc_ens_init_exec(qc_ensemble *e, const qc_job *job, const qc_exec *exec, qc_error *err)
{
    memset(e, 0, sizeof *e);
    e->evaluation = job->evaluation;
    e->spread_seed = qc_rng_stream_seed(job->seed, QC_STREAM_ROAD_SPREAD);
    e->ride_seed = qc_rng_stream_seed(job->seed, QC_STREAM_RIDE_SPREAD);
    e->ride_record = job->ride_spread == 1;
    if (job->evaluation == QC_EVALUATION_SPECTRAL) {
        e->nroads = 1;
        return qc_spectral_init(&e->spec, job, err);
    }
    int k = job->road.realisations;
    if (k < 1 || k > QC_MAX_REALISATIONS)
        return qc_fail(err, QC_ELIMIT, "/road/realisations", "realisations must be 1..%d",
                       QC_MAX_REALISATIONS);
    if (k > 1 && (job->road.lines || job->road.profile.z))
        return qc_fail(err, QC_EINVAL, "/road/realisations",
                       "more than one realisation needs a synthesised road (no road.lines or "
                       "road.profile)");
    e->roads = calloc((size_t)k, sizeof *e->roads);
    if (!e->roads)
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the roads");
    e->nroads = k;
    for (int r = 0; r < k; r++) {
        int rc;
        if (r == 0) {
            rc = qc_model_init_exec(&e->roads[0], job, exec, err);
        } else {
            /* A shallow copy is enough: a synthesised road owns no arrays. */
            qc_job jr = *job;
            jr.road.seed = qc_road_seed(job->road.seed, r);
            rc = qc_model_init_exec(&e->roads[r], &jr, exec, err);
        }
        if (rc != QC_OK) {
            qc_ens_free(e);
            return rc;
        }
    }
    return QC_OK;
}

void qc_ens_free(qc_ensemble *e)
{
    for (int r = 0; e->roads && r < e->nroads; r++)
        qc_model_free(&e->roads[r]);
    free(e->roads);
    qc_spectral_free(&e->spec);
    memset(e, 0, sizeof *e);
}

long qc_ens_cost(const qc_ensemble *e)
{
    return e->evaluation == QC_EVALUATION_SPECTRAL ? 1 : e->nroads;
}

size_t qc_ens_slots(const qc_ensemble *e)
{
    return e->evaluation == QC_EVALUATION_SPECTRAL ? 1 : (size_t)e->nroads;
}

/* ---- time domain, K roads ------------------------------------------------ */

typedef struct ens_task {
    const qc_ensemble *e;
    const qc_exec *exec;
    const double *x;
    double *aw, *ws;
    qc_ride *ride; /* NULL: the plain kernel */
    size_t n;
    int samples;     /* 0: every point on every road; 1: point i on road (first + i) mod K */
    size_t per_road; /* units per road (all mode) */
    /* samples mode: road k owns points off[k], off[k] + K, ...; cnt[k] of them,
     * its units start at unit0[k]. */
    size_t off[QC_MAX_REALISATIONS], cnt[QC_MAX_REALISATIONS], unit0[QC_MAX_REALISATIONS + 1];
    atomic_int cancelled, nomem;
} ens_task;

static void ens_unit(ens_task *t, size_t u, double *work)
{
    const int K = t->e->nroads;
    int road;
    size_t start, stride, cnt, out0;
    if (!t->samples) {
        road = (int)(u / t->per_road);
        start = (u % t->per_road) * QC_MODEL_BATCH;
        stride = 1;
        cnt = t->n - start < QC_MODEL_BATCH ? t->n - start : QC_MODEL_BATCH;
        out0 = (size_t)road * t->n;
    } else {
        road = 0;
        while (u >= t->unit0[road + 1])
            road++;
        size_t m = (u - t->unit0[road]) * QC_MODEL_BATCH;
        start = t->off[road] + m * (size_t)K;
        stride = (size_t)K;
        cnt = t->cnt[road] - m < QC_MODEL_BATCH ? t->cnt[road] - m : QC_MODEL_BATCH;
        out0 = 0;
    }
    const qc_model *m = &t->e->roads[road];
    if (stride == 1) {
        if (t->ride)
            qc_model_simulate_batch_ride(m, cnt, t->x + start * QC_NX, t->aw + out0 + start,
                                         t->ws + out0 + start, t->ride + out0 + start, work);
        else
            qc_model_simulate_batch(m, cnt, t->x + start * QC_NX, t->aw + out0 + start,
                                    t->ws + out0 + start, work);
        return;
    }
    double xb[QC_MODEL_BATCH * QC_NX] = {0}, ab[QC_MODEL_BATCH], wb[QC_MODEL_BATCH];
    qc_ride rb[QC_MODEL_BATCH];
    for (size_t j = 0; j < cnt; j++)
        memcpy(xb + j * QC_NX, t->x + (start + j * stride) * QC_NX, QC_NX * sizeof(double));
    if (t->ride)
        qc_model_simulate_batch_ride(m, cnt, xb, ab, wb, rb, work);
    else
        qc_model_simulate_batch(m, cnt, xb, ab, wb, work);
    for (size_t j = 0; j < cnt; j++) {
        t->aw[out0 + start + j * stride] = ab[j];
        t->ws[out0 + start + j * stride] = wb[j];
        if (t->ride)
            t->ride[out0 + start + j * stride] = rb[j];
    }
}

static void ens_chunk(void *arg, size_t begin, size_t end)
{
    ens_task *t = arg;
    size_t wsize =
        t->ride ? qc_model_work_size_ride(&t->e->roads[0]) : qc_model_work_size(&t->e->roads[0]);
    double *work = NULL;
    if (wsize) {
        work = malloc(wsize * sizeof *work);
        if (!work) {
            atomic_store(&t->nomem, 1);
            return;
        }
    }
    for (size_t u = begin; u < end; u++) {
        if (atomic_load(&t->cancelled) || qc_exec_cancelled(t->exec)) {
            atomic_store(&t->cancelled, 1);
            break;
        }
        ens_unit(t, u, work);
    }
    free(work);
}

static void ens_fill(ens_task *t, const qc_ensemble *e, const qc_exec *exec, const double *x,
                     double *aw, double *ws, qc_ride *ride, size_t n, int samples)
{
    t->ride = ride;
    t->e = e;
    t->exec = exec;
    t->x = x;
    t->aw = aw;
    t->ws = ws;
    t->n = n;
    t->samples = samples;
}

static int ens_run(ens_task *t, size_t units)
{
    atomic_init(&t->cancelled, 0);
    atomic_init(&t->nomem, 0);
    int threads = t->exec && t->exec->threads > 0 ? t->exec->threads : 1;
    size_t per = units / ((size_t)threads * 4);
    if (per < 1)
        per = 1;
    if (per > 8)
        per = 8;
    qc_exec_run(t->exec, units, per, ens_chunk, t);
    if (atomic_load(&t->cancelled))
        return QC_ECANCELLED;
    if (atomic_load(&t->nomem))
        return QC_ENOMEM;
    return QC_OK;
}

/* ---- the interface ------------------------------------------------------- */

/* A pure function of (seed, i): the uniform of spectral sample i. */
static double spread_uniform(uint64_t seed, long i)
{
    qc_rng r;
    qc_rng_seed(&r, seed + (uint64_t)i * UINT64_C(0x9E3779B97F4A7C15));
    return qc_rng_uniform_pos(&r);
}

/* The spectral ride figures of points x[0..n-1] with their a_w (and the
 * road spread of their dtl into dtl_sd[n], when not NULL). */
static void spectral_ride(const qc_ensemble *e, size_t n, const double *x, const double *aw,
                          qc_ride *ride, double *dtl_sd)
{
    for (size_t i = 0; i < n; i++)
        qc_ride_spectral(&e->spec, x + i * QC_NX, aw[i], &ride[i], NULL,
                         dtl_sd ? &dtl_sd[i] : NULL);
}

/* Spectral Monte Carlo: sample i's dtl is that of one T-second road, drawn
 * lognormal about the stationary value with the finite-record spread (the
 * mean kept, its std dtl_sd), from a uniform that is a pure function of
 * (job seed, i) as the ws_max draw is; its liftoff follows it. The two
 * draws are independent (a rough road raises both: their joint failures are
 * understated, each one's are not). */
static void ride_spread(const qc_ensemble *e, long first, size_t n, const double *dtl_sd,
                        qc_ride *ride)
{
    for (size_t i = 0; i < n; i++) {
        double d = ride[i].v[QC_RIDE_DTL], r = dtl_sd[i] / d;
        if (!(d > 0) || !(r > 0) || !isfinite(r))
            continue;
        double s2 = log1p(r * r);
        double z = qc_normal_ppf(spread_uniform(e->ride_seed, first + (long)i));
        double v = d * exp(sqrt(s2) * z - 0.5 * s2);
        ride[i].v[QC_RIDE_DTL] = v;
        ride[i].v[QC_RIDE_LIFTOFF] = qc_normal_cdf(-1.0 / v);
    }
}

static int ens_all(const qc_ensemble *e, const qc_exec *exec, size_t n, const double *x, double *aw,
                   double *ws, double *wsd, qc_ride *ride)
{
    if (e->evaluation == QC_EVALUATION_SPECTRAL) {
        int rc = qc_spectral_evaluate(&e->spec, exec, n, x, aw, ws, wsd);
        if (rc == QC_OK && ride)
            spectral_ride(e, n, x, aw, ride, NULL);
        return rc;
    }
    if (e->nroads == 1)
        return ride ? qc_model_simulate_ride(&e->roads[0], exec, n, x, aw, ws, ride)
                    : qc_model_simulate(&e->roads[0], exec, n, x, aw, ws);
    if (n == 0)
        return QC_OK;
    ens_task *t = calloc(1, sizeof *t);
    if (!t)
        return QC_ENOMEM;
    ens_fill(t, e, exec, x, aw, ws, ride, n, 0);
    t->per_road = (n + QC_MODEL_BATCH - 1) / QC_MODEL_BATCH;
    int rc = ens_run(t, t->per_road * (size_t)e->nroads);
    free(t);
    return rc;
}

int qc_ens_all(const qc_ensemble *e, const qc_exec *exec, size_t n, const double *x, double *aw,
               double *ws, double *wsd)
{
    return ens_all(e, exec, n, x, aw, ws, wsd, NULL);
}

int qc_ens_all_ride(const qc_ensemble *e, const qc_exec *exec, size_t n, const double *x,
                    double *aw, double *ws, double *wsd, qc_ride *ride)
{
    return ens_all(e, exec, n, x, aw, ws, wsd, ride);
}

static int ens_samples(const qc_ensemble *e, const qc_exec *exec, long first, size_t n,
                       const double *x, double *aw, double *ws, qc_ride *ride)
{
    if (e->evaluation == QC_EVALUATION_SPECTRAL) {
        double *sd = malloc((n ? n : 1) * sizeof *sd);
        if (!sd)
            return QC_ENOMEM;
        int rc = qc_spectral_evaluate(&e->spec, exec, n, x, aw, ws, sd);
        if (rc == QC_OK && ride && !e->ride_record) {
            spectral_ride(e, n, x, aw, ride, NULL);
        } else if (rc == QC_OK && ride) {
            double *dsd = malloc((n ? n : 1) * sizeof *dsd);
            if (!dsd) {
                free(sd);
                return QC_ENOMEM;
            }
            spectral_ride(e, n, x, aw, ride, dsd);
            ride_spread(e, first, n, dsd, ride);
            free(dsd);
        }
        /* ws_max ~ Gumbel(mean, sd): location mean - gamma beta, scale beta. */
        for (size_t i = 0; rc == QC_OK && i < n; i++) {
            double beta = sd[i] * sqrt(6.0) / QCX_PI;
            double u = spread_uniform(e->spread_seed, first + (long)i);
            ws[i] = ws[i] - EULER_GAMMA * beta - beta * log(-log(u));
        }
        free(sd);
        return rc;
    }
    const int K = e->nroads;
    if (K == 1)
        return ride ? qc_model_simulate_ride(&e->roads[0], exec, n, x, aw, ws, ride)
                    : qc_model_simulate(&e->roads[0], exec, n, x, aw, ws);
    if (n == 0)
        return QC_OK;
    ens_task *t = calloc(1, sizeof *t);
    if (!t)
        return QC_ENOMEM;
    ens_fill(t, e, exec, x, aw, ws, ride, n, 1);
    size_t units = 0;
    for (int k = 0; k < K; k++) {
        /* Local index j holds sample first + j, on road (first + j) mod K. */
        size_t off = (size_t)((((long)k - first) % K + K) % K);
        t->off[k] = off;
        t->cnt[k] = off < n ? (n - off + (size_t)K - 1) / (size_t)K : 0;
        t->unit0[k] = units;
        units += (t->cnt[k] + QC_MODEL_BATCH - 1) / QC_MODEL_BATCH;
    }
    t->unit0[K] = units;
    int rc = ens_run(t, units);
    free(t);
    return rc;
}

int qc_ens_samples(const qc_ensemble *e, const qc_exec *exec, long first, size_t n, const double *x,
                   double *aw, double *ws)
{
    return ens_samples(e, exec, first, n, x, aw, ws, NULL);
}

int qc_ens_samples_ride(const qc_ensemble *e, const qc_exec *exec, long first, size_t n,
                        const double *x, double *aw, double *ws, qc_ride *ride)
{
    return ens_samples(e, exec, first, n, x, aw, ws, ride);
}

void qc_ens_ride_point(const qc_ensemble *e, size_t n, const qc_ride *ride, size_t i, qc_ride *out)
{
    size_t K = qc_ens_slots(e);
    for (int f = 0; f < QC_RIDE_N; f++) {
        double s = 0;
        for (size_t k = 0; k < K; k++)
            s += ride[k * n + i].v[f];
        out->v[f] = s / (double)K;
    }
}

void qc_ens_point(const qc_ensemble *e, size_t n, const double *aw, const double *ws,
                  const double *wsd, size_t i, double *aw0, double *ws0, double *ws_sd)
{
    if (e->evaluation == QC_EVALUATION_SPECTRAL) {
        *aw0 = aw[i];
        *ws0 = ws[i];
        *ws_sd = wsd[i];
        return;
    }
    const int K = e->nroads;
    if (K == 1) {
        *aw0 = aw[i];
        *ws0 = ws[i];
        *ws_sd = 0.0;
        return;
    }
    double sa = 0, sw = 0;
    for (int k = 0; k < K; k++) {
        sa += aw[(size_t)k * n + i];
        sw += ws[(size_t)k * n + i];
    }
    double ma = sa / K, mw = sw / K, q = 0;
    for (int k = 0; k < K; k++) {
        double d = ws[(size_t)k * n + i] - mw;
        q += d * d;
    }
    *aw0 = ma;
    *ws0 = mw;
    *ws_sd = sqrt(q / (K - 1));
}

void qc_ens_moments(const qc_ensemble *e, const qc_job *job, const double mu[QC_NX],
                    const double sd[QC_NX], size_t n, const double *aw, const double *ws,
                    const double *wsd, size_t first, qc_moments *out)
{
    if (e->evaluation == QC_EVALUATION_SPECTRAL) {
        qc_uq_moments(job, mu, sd, aw + first, ws + first, out);
        /* The road-to-road variance of ws_max, averaged over the points by
         * the method's own mean estimator. */
        double v[QC_TAYLOR_POINTS];
        qc_moments vm;
        for (int j = 0; j < QC_TAYLOR_POINTS; j++)
            v[j] = wsd[first + (size_t)j] * wsd[first + (size_t)j];
        qc_uq_moments(job, mu, sd, v, v, &vm);
        double road = vm.aw_mean > 0 ? vm.aw_mean : 0.0;
        out->ws_std = sqrt(out->ws_std * out->ws_std + road);
        out->ws_road_std = sqrt(road);
        out->p_fail = qc_moments_p_fail(out->ws_mean, out->ws_std, job->ws_crit);
        return;
    }
    const int K = e->nroads;
    if (K == 1) {
        qc_uq_moments(job, mu, sd, aw + first, ws + first, out);
        return;
    }
    qc_moments m[QC_MAX_REALISATIONS];
    double am = 0, wm = 0, a2 = 0, w2 = 0, av = 0, wv = 0;
    for (int k = 0; k < K; k++) {
        qc_uq_moments(job, mu, sd, aw + (size_t)k * n + first, ws + (size_t)k * n + first, &m[k]);
        am += m[k].aw_mean;
        wm += m[k].ws_mean;
        a2 += m[k].aw_mean_2nd;
        w2 += m[k].ws_mean_2nd;
        av += m[k].aw_std * m[k].aw_std;
        wv += m[k].ws_std * m[k].ws_std;
    }
    am /= K;
    wm /= K;
    double ab = 0, wb = 0;
    for (int k = 0; k < K; k++) {
        ab += (m[k].aw_mean - am) * (m[k].aw_mean - am);
        wb += (m[k].ws_mean - wm) * (m[k].ws_mean - wm);
    }
    ab /= K - 1;
    wb /= K - 1;
    out->aw_mean = am;
    out->ws_mean = wm;
    out->aw_mean_2nd = a2 / K;
    out->ws_mean_2nd = w2 / K;
    out->aw_std = sqrt(av / K + ab);
    out->ws_std = sqrt(wv / K + wb);
    out->ws_road_std = sqrt(wb);
    out->p_fail = qc_moments_p_fail(out->ws_mean, out->ws_std, job->ws_crit);
}

double qc_ens_ride_road_sd(const qc_ensemble *e, const double x[QC_NX], int f)
{
    if (e->evaluation != QC_EVALUATION_SPECTRAL || !e->ride_record ||
        (f != QC_RIDE_DTL && f != QC_RIDE_LIFTOFF))
        return 0.0;
    qc_ride r;
    double sd;
    if (qc_ride_spectral(&e->spec, x, 0.0, &r, NULL, &sd) != 0 || !isfinite(sd))
        return 0.0;
    if (f == QC_RIDE_DTL)
        return sd;
    /* d liftoff / d dtl = phi(1 / dtl) / dtl^2 */
    double d = r.v[QC_RIDE_DTL];
    return d > 0 ? exp(-0.5 / (d * d)) / sqrt(2 * QCX_PI) / (d * d) * sd : 0.0;
}

void qc_ens_ride_moments(const qc_ensemble *e, const qc_job *job, const double mu[QC_NX],
                         const double sd[QC_NX], size_t n, const qc_ride *ride, size_t first, int f,
                         double *mean, double *std)
{
    double g[QC_MAX_REALISATIONS * QC_TAYLOR_POINTS], road[QC_TAYLOR_POINTS];
    size_t slots = qc_ens_slots(e);
    for (size_t k = 0; k < slots; k++)
        for (size_t j = 0; j < QC_TAYLOR_POINTS; j++)
            g[k * QC_TAYLOR_POINTS + j] = ride[k * n + first + j].v[f];
    double r = qc_ens_ride_road_sd(e, mu, f);
    for (size_t j = 0; j < QC_TAYLOR_POINTS; j++)
        road[j] = r;
    qc_moments m;
    qc_ens_moments(e, job, mu, sd, QC_TAYLOR_POINTS, g, g, road, 0, &m);
    *mean = m.aw_mean;
    /* ws carries the road part (spectral); without one, aw's std exactly. */
    *std = r > 0 ? m.ws_std : m.aw_std;
}
