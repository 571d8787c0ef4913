/*
 * roadpool.c - independent road realisations for fresh-road Monte Carlo.
 *
 * Why a pool and not a road per sample: synthesising a 5 s road of 1000
 * lines costs about 7 ms, a thousand simulations' worth, so 10,000 fresh
 * roads per design would cost a minute where the Monte Carlo itself takes
 * a tenth of a second. A pool of P realisations, each carrying n / P samples,
 * costs P syntheses once (built in parallel: about 1 s of wall time for 256
 * on two cores) and estimates the same expectation over roads; with P >= 256
 * the road-to-road part of the estimate's variance is that of 256
 * independent roads. The roads are built by the job's own synthesis (same
 * code, same numbers), so realisation j is exactly the job's road under
 * another seed, and a test can check it bit for bit.
 *
 * Layout: one qc_model per realisation (its own input sums S, D; the Wk
 * filter and the car's settings are copies of the same values), with the
 * time signals dropped once S and D exist. Simulation walks the requested
 * samples block by block (QC_MODEL_BATCH consecutive indices share a road)
 * and runs each block as one kernel batch on its road's model.
 */
#include "roadpool.h"
#include "road.h"

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "qc_limits.h"
#include "qcx.h"
#include "rng.h"

struct qc_roadpool {
    int size;
    uint64_t *seeds;
    qc_model *models;
};

double qc_roadpool_bytes(const qc_job *job, int size)
{
    return (double)size * (double)qc_job_steps(job) * 2.0 * sizeof(double);
}

static double line_steps(const qc_job *job, int size)
{
    double lines = job->road.lines ? (double)job->road.nlines : (double)job->road.psd.lines;
    return (double)size * lines * (double)(qc_job_steps(job) + 1);
}

typedef struct build_task {
    const qc_job *job;
    qc_roadpool *pool;
    const qc_exec *exec;
    int *rc;         /* per road: QC_OK or the failure */
    qc_error *errs;  /* per road */
    atomic_int stop; /* a failure or a cancel: skip the rest */
} build_task;

static void build_range(void *arg, size_t begin, size_t end)
{
    build_task *t = arg;
    for (size_t j = begin; j < end; j++) {
        if (atomic_load(&t->stop) || qc_exec_cancelled(t->exec)) {
            atomic_store(&t->stop, 1);
            t->rc[j] = QC_ECANCELLED;
            continue;
        }
        qc_job jc;
        if (qc_job_copy(&jc, t->job) != QC_OK) {
            t->rc[j] = qc_fail(&t->errs[j], QC_ENOMEM, NULL, "no memory for a pool road");
            atomic_store(&t->stop, 1);
            continue;
        }
        jc.road.seed = t->pool->seeds[j];
        if (jc.road.lines) {
            /* Explicit lines: the same spectrum, new phases (in line order,
             * as qc_road_synthesise draws them). */
            qc_rng r;
            qc_rng_seed(&r, jc.road.seed);
            for (size_t i = 0; i < jc.road.nlines; i++)
                jc.road.lines[i].phase = 2.0 * QCX_PI * qc_rng_uniform(&r);
        }
        /* The road's own synthesis polls the cancel callback too (once per
         * block of lines): one road may take a second or more at the
         * synthesis cap, and a cancel or SIGTERM should not wait for it. */
        int rc = qc_model_init_exec(&t->pool->models[j], &jc, t->exec, &t->errs[j]);
        qc_job_clear(&jc);
        t->rc[j] = rc;
        if (rc != QC_OK) {
            atomic_store(&t->stop, 1);
            continue;
        }
        qc_model_drop_signal(&t->pool->models[j]);
    }
}

void qc_roadpool_free(qc_roadpool *pool)
{
    if (!pool)
        return;
    if (pool->models)
        for (int j = 0; j < pool->size; j++)
            qc_model_free(&pool->models[j]);
    free(pool->models);
    free(pool->seeds);
    free(pool);
}

int qc_roadpool_create(const qc_job *job, int size, uint64_t stream_seed, const qc_exec *exec,
                       qc_roadpool **out, qc_error *err)
{
    *out = NULL;
    if (job->road.profile.z)
        return qc_fail(err, QC_EINVAL, "/monte_carlo/roads",
                       "fresh roads need a synthesised road or road.lines: a sampled "
                       "road.profile has no spectrum to draw new realisations from");
    if (size < QC_MIN_ROAD_POOL || size > QC_MAX_ROAD_POOL)
        return qc_fail(err, QC_ELIMIT, "/monte_carlo/road_pool", "road_pool must be %d..%d",
                       QC_MIN_ROAD_POOL, QC_MAX_ROAD_POOL);
    if (qc_roadpool_bytes(job, size) > QC_MAX_POOL_BYTES)
        return qc_fail(err, QC_ELIMIT, "/monte_carlo/road_pool",
                       "a pool of %d roads of %ld steps takes %.0f MB, past the limit of %.0f MB",
                       size, qc_job_steps(job), qc_roadpool_bytes(job, size) / 1e6,
                       QC_MAX_POOL_BYTES / 1e6);
    if (line_steps(job, size) > QC_MAX_POOL_LINE_STEPS)
        return qc_fail(err, QC_ELIMIT, "/monte_carlo/road_pool",
                       "synthesising %d roads is %.3g line-steps, past the limit of %.3g", size,
                       line_steps(job, size), QC_MAX_POOL_LINE_STEPS);
    qc_roadpool *pool = calloc(1, sizeof *pool);
    int *rcs = calloc((size_t)size, sizeof *rcs);
    qc_error *errs = calloc((size_t)size, sizeof *errs);
    if (pool) {
        pool->size = size;
        pool->seeds = calloc((size_t)size, sizeof *pool->seeds);
        pool->models = calloc((size_t)size, sizeof *pool->models);
    }
    if (!pool || !rcs || !errs || !pool->seeds || !pool->models) {
        qc_roadpool_free(pool);
        free(rcs);
        free(errs);
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the road pool");
    }
    qc_rng r;
    qc_rng_seed(&r, stream_seed);
    for (int j = 0; j < size; j++) {
        uint64_t s;
        int again;
        do {
            s = qc_rng_next(&r);
            /* Never one of the job's own roads (road.realisations of them). */
            again = 0;
            for (int k = 0; k < (job->road.realisations > 1 ? job->road.realisations : 1); k++)
                again |= s == qc_road_seed(job->road.seed, k);
            for (int q = 0; q < j && !again; q++)
                again = pool->seeds[q] == s;
        } while (again);
        pool->seeds[j] = s;
    }
    build_task t = {.job = job, .pool = pool, .exec = exec, .rc = rcs, .errs = errs};
    atomic_init(&t.stop, 0);
    qc_exec_run(exec, (size_t)size, 1, build_range, &t);
    /* Report the failure of the lowest-numbered road, so that the message
     * does not depend on which thread got there first; a cancel only when
     * nothing else failed. */
    int rc = QC_OK, at = -1;
    for (int j = 0; j < size && at < 0; j++)
        if (rcs[j] != QC_OK && rcs[j] != QC_ECANCELLED)
            at = j;
    if (at >= 0) {
        rc = rcs[at];
        if (err)
            *err = errs[at];
    } else {
        for (int j = 0; j < size; j++)
            if (rcs[j] == QC_ECANCELLED)
                rc = qc_fail(err, QC_ECANCELLED, NULL, "cancelled");
    }
    free(rcs);
    free(errs);
    if (rc != QC_OK) {
        qc_roadpool_free(pool);
        return rc;
    }
    *out = pool;
    return QC_OK;
}

int qc_roadpool_size(const qc_roadpool *pool)
{
    return pool->size;
}

uint64_t qc_roadpool_seed(const qc_roadpool *pool, int j)
{
    return pool->seeds[j];
}

int qc_roadpool_road_of(const qc_roadpool *pool, size_t i)
{
    return (int)((i / QC_MODEL_BATCH) % (size_t)pool->size);
}

const qc_model *qc_roadpool_model(const qc_roadpool *pool, int j)
{
    return &pool->models[j];
}

typedef struct sim_task {
    const qc_roadpool *pool;
    const qc_exec *exec;
    size_t first;
    const double *x;
    double *aw, *ws;
    qc_ride *ride; /* NULL: the plain kernel */
    atomic_int cancelled;
    atomic_int nomem;
} sim_task;

static void sim_range(void *arg, size_t begin, size_t end)
{
    sim_task *t = arg;
    size_t wsize = t->ride ? qc_model_work_size_ride(&t->pool->models[0])
                           : qc_model_work_size(&t->pool->models[0]);
    double *work = NULL;
    if (wsize) {
        work = malloc(wsize * sizeof *work);
        if (!work) {
            atomic_store(&t->nomem, 1);
            for (size_t i = begin; i < end; i++)
                t->aw[i] = t->ws[i] = NAN;
            return;
        }
    }
    for (size_t i = begin; i < end;) {
        if (atomic_load(&t->cancelled) || qc_exec_cancelled(t->exec)) {
            atomic_store(&t->cancelled, 1);
            break;
        }
        size_t abs = t->first + i;
        size_t cnt = QC_MODEL_BATCH - abs % QC_MODEL_BATCH; /* to the end of the block */
        if (cnt > end - i)
            cnt = end - i;
        const qc_model *m = &t->pool->models[qc_roadpool_road_of(t->pool, abs)];
        if (t->ride)
            qc_model_simulate_batch_ride(m, cnt, t->x + i * QC_NX, t->aw + i, t->ws + i,
                                         t->ride + i, work);
        else
            qc_model_simulate_batch(m, cnt, t->x + i * QC_NX, t->aw + i, t->ws + i, work);
        i += cnt;
    }
    free(work);
}

/* Wilson score interval for a proportion p observed in n (not necessarily
 * whole) trials. */
static void wilson(double p, double n, double *lo, double *hi)
{
    const double z = 1.959963984540054, z2 = z * z;
    double den = 1 + z2 / n, c = (p + z2 / (2 * n)) / den;
    double h = z / den * sqrt(p * (1 - p) / n + z2 / (4 * n * n));
    *lo = fmax(0.0, c - h);
    *hi = fmin(1.0, c + h);
}

void qc_roadpool_cluster_ci(const double *ws_max, size_t n, int size, double ws_crit,
                            qc_mc_stats *st)
{
    st->road_clusters = size;
    st->p_fail_lo_roads = st->p_fail_lo;
    st->p_fail_hi_roads = st->p_fail_hi;
    if (n < 2 || size < 2)
        return;
    double *f = calloc((size_t)size, sizeof *f), *c = calloc((size_t)size, sizeof *c);
    if (!f || !c) {
        free(f);
        free(c);
        st->p_fail_lo_roads = 0; /* cannot say better: the widest honest interval */
        st->p_fail_hi_roads = 1;
        return;
    }
    long k = 0;
    for (size_t i = 0; i < n; i++) {
        size_t r = (i / QC_MODEL_BATCH) % (size_t)size;
        c[r] += 1;
        if (ws_max[i] > ws_crit) {
            f[r] += 1;
            k++;
        }
    }
    double nn = (double)n, p = (double)k / nn, v = 0;
    for (int r = 0; r < size; r++) {
        double e = f[r] - p * c[r];
        v += e * e;
    }
    v *= (double)size / (size - 1.0) / (nn * nn);
    free(f);
    free(c);
    double deff = p > 0 && p < 1 ? fmax(1.0, v * nn / (p * (1 - p))) : 1.0;
    wilson(p, nn / deff, &st->p_fail_lo_roads, &st->p_fail_hi_roads);
}

int qc_roadpool_simulate(const qc_roadpool *pool, const qc_exec *exec, size_t first, size_t n,
                         const double *x, double *aw, double *ws_max)
{
    return qc_roadpool_simulate_ride(pool, exec, first, n, x, aw, ws_max, NULL);
}

int qc_roadpool_simulate_ride(const qc_roadpool *pool, const qc_exec *exec, size_t first, size_t n,
                              const double *x, double *aw, double *ws_max, qc_ride *ride)
{
    sim_task t = {
        .pool = pool, .exec = exec, .first = first, .x = x, .aw = aw, .ws = ws_max, .ride = ride};
    atomic_init(&t.cancelled, 0);
    atomic_init(&t.nomem, 0);
    /* Ranges of whole blocks when first is block-aligned (the callers' chunks
     * are), a few per thread, as qc_model_simulate does. */
    size_t blocks = (n + QC_MODEL_BATCH - 1) / QC_MODEL_BATCH;
    int threads = exec && exec->threads > 0 ? exec->threads : 1;
    size_t per = blocks / ((size_t)threads * 4);
    if (per < 1)
        per = 1;
    if (per > 8)
        per = 8;
    qc_exec_run(exec, n, per * QC_MODEL_BATCH, sim_range, &t);
    if (atomic_load(&t.cancelled))
        return QC_ECANCELLED;
    if (atomic_load(&t.nomem))
        return QC_ENOMEM;
    return QC_OK;
}
