/*
 * verify.c - Monte Carlo verification of the best front designs.
 *
 * State: the candidates (with the statistics of those already verified),
 * the candidate in progress and its outputs so far. The sample matrix
 * (samples x QC_NX standard normals) is drawn once from QC_STREAM_VERIFY of
 * the job's seed and shared by every candidate, so that the candidates are
 * compared on the same samples (and the same roads) and their differences
 * are the designs', not the draws'. Draws happen on one thread at creation;
 * simulations draw nothing, so the result does not depend on the thread
 * count.
 */
#include "verify.h"

#include "constraints.h"
#include "objectives.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "qc_limits.h"
#include "rng.h"
#include "roadpool.h"

#define VERIFY_MAGIC UINT64_C(0x3146524556524351) /* "QCRVERF1" */

struct qc_verify {
    const qc_job *job;
    const qc_ensemble *ens;
    qc_verify_result res;
    long cur, done; /* candidate in progress, its samples done */
    double *z;      /* samples x QC_NX */
    double *x;      /* QC_VERIFY_CHUNK x QC_NX */
    double *aw, *ws;
    qc_ride *ride; /* the samples' ride figures, when a constraint names one */
    /* With "constraints": each verified candidate's worst miss, the largest
     * Monte Carlo Pf - (1 - reliability) over its constraints. */
    double excess[QC_MAX_CANDIDATES];
    qc_roadpool *pool; /* fresh roads only, built at the first step that needs it */
};

long qc_verify_planned(const qc_job *job)
{
    if (job->verify.candidates <= 0)
        return 0;
    long n = (long)job->verify.candidates * (job->verify.rounds > 0 ? job->verify.rounds : 1);
    return (n < QC_MAX_CANDIDATES ? n : QC_MAX_CANDIDATES) * job->verify.samples;
}

size_t qc_verify_pick(const double *utility, const double *viol, size_t k, size_t want, long *idx)
{
    size_t n = 0;
    for (size_t i = 0; i < k; i++) {
        if (viol[i] > 0 || !isfinite(utility[i]))
            continue;
        /* Insert i into the sorted list (at most `want` long, small). */
        size_t pos = n;
        while (pos > 0 && utility[idx[pos - 1]] > utility[i])
            pos--;
        if (pos >= want)
            continue;
        size_t last = n < want ? n : want - 1;
        for (size_t q = last; q > pos; q--)
            idx[q] = idx[q - 1];
        idx[pos] = (long)i;
        if (n < want)
            n++;
    }
    return n;
}

int qc_verify_passes(double p_fail, double target)
{
    return p_fail <= target * (1 + 1e-12);
}

long qc_verify_choose(const qc_verify_candidate *cand, size_t n, int *any_passed)
{
    *any_passed = 0;
    for (size_t i = 0; i < n; i++)
        if (cand[i].passed) {
            *any_passed = 1;
            return (long)i;
        }
    long best = n ? 0 : -1;
    for (size_t i = 1; i < n; i++)
        if (cand[i].mc.p_fail < cand[best].mc.p_fail)
            best = (long)i;
    return best;
}

void qc_verify_free(qc_verify *v)
{
    if (!v)
        return;
    free(v->z);
    free(v->x);
    free(v->aw);
    free(v->ws);
    free(v->ride);
    qc_roadpool_free(v->pool);
    free(v);
}

static int alloc_state(qc_verify *v)
{
    size_t s = (size_t)v->res.samples;
    v->z = malloc(s * QC_NX * sizeof *v->z);
    v->x = malloc((size_t)QC_VERIFY_CHUNK * QC_NX * sizeof *v->x);
    v->aw = malloc(s * sizeof *v->aw);
    v->ws = malloc(s * sizeof *v->ws);
    if (qc_ride_needed(v->job) && !(v->ride = calloc(s, sizeof *v->ride)))
        return QC_ENOMEM;
    if (!v->z || !v->x || !v->aw || !v->ws)
        return QC_ENOMEM;
    qc_rng r;
    qc_rng_seed(&r, qc_rng_stream_seed(v->job->seed, QC_STREAM_VERIFY));
    return qc_uq_sample(&r, v->job->monte_carlo.sampling, s, QC_NX, v->z);
}

static qc_verify *new_verify(const qc_job *job, const qc_ensemble *ens, qc_error *err)
{
    qc_verify *v = calloc(1, sizeof *v);
    if (!v) {
        qc_fail(err, QC_ENOMEM, NULL, "no memory for the verification");
        return NULL;
    }
    v->job = job;
    v->ens = ens;
    v->res.samples = job->verify.samples;
    v->res.target = 1.0 - job->reliability;
    v->res.chosen = -1;
    return v;
}

int qc_verify_create(const qc_job *job, const qc_ensemble *ens, const qc_verify_candidate *cand,
                     size_t n, qc_verify **out, qc_error *err)
{
    *out = NULL;
    if (n < 1 || n > QC_MAX_CANDIDATES)
        return qc_fail(err, QC_EINVAL, "/robust/verify/candidates", "candidates must be 1..%d",
                       QC_MAX_CANDIDATES);
    if (job->verify.samples < 2 || job->verify.samples > QC_MAX_MC_SAMPLES)
        return qc_fail(err, QC_ELIMIT, "/robust/verify/samples", "samples must be 2..%d",
                       QC_MAX_MC_SAMPLES);
    qc_verify *v = new_verify(job, ens, err);
    if (!v)
        return QC_ENOMEM;
    v->res.ncand = n;
    for (size_t i = 0; i < n; i++) {
        v->res.cand[i] = cand[i];
        memset(&v->res.cand[i].mc, 0, sizeof v->res.cand[i].mc);
        v->res.cand[i].passed = 0;
    }
    if (alloc_state(v) != QC_OK) {
        qc_verify_free(v);
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the verification samples");
    }
    *out = v;
    return QC_OK;
}

long qc_verify_remaining(const qc_verify *v)
{
    long left = ((long)v->res.ncand - v->cur) * v->res.samples - v->done;
    return left > 0 ? left : 0;
}

const qc_verify_result *qc_verify_result_of(const qc_verify *v)
{
    return &v->res;
}

int qc_verify_step(qc_verify *v, const qc_exec *exec, long *sims, qc_error *err)
{
    if ((size_t)v->cur >= v->res.ncand)
        return QC_OK;
    int fresh = v->job->monte_carlo.roads == QC_ROADS_FRESH;
    if (fresh && !v->pool) {
        /* A step of its own: about a second for 256 roads. */
        int rc = qc_roadpool_create(v->job, v->job->monte_carlo.road_pool,
                                    qc_rng_stream_seed(v->job->seed, QC_STREAM_VERIFY_ROADS), exec,
                                    &v->pool, err);
        return rc == QC_OK ? QC_CONTINUE : rc;
    }
    qc_verify_candidate *c = &v->res.cand[v->cur];
    double mu[QC_NX], sd[QC_NX];
    qc_uq_mean_std(v->job, c->design, mu, sd);
    long s = v->res.samples;
    long cnt = s - v->done < QC_VERIFY_CHUNK ? s - v->done : QC_VERIFY_CHUNK;
    for (long i = 0; i < cnt; i++) {
        const double *z = v->z + (size_t)(v->done + i) * QC_NX;
        for (int j = 0; j < QC_NX; j++)
            v->x[(size_t)i * QC_NX + (size_t)j] = mu[j] + sd[j] * z[j];
    }
    int rc = fresh ? qc_roadpool_simulate_ride(v->pool, exec, (size_t)v->done, (size_t)cnt, v->x,
                                               v->aw + v->done, v->ws + v->done,
                                               v->ride ? v->ride + v->done : NULL)
                   : qc_ens_samples_ride(v->ens, exec, v->done, (size_t)cnt, v->x, v->aw + v->done,
                                         v->ws + v->done, v->ride ? v->ride + v->done : NULL);
    if (rc != QC_OK)
        return qc_fail(err, rc, NULL, "%s", rc == QC_ECANCELLED ? "cancelled" : "simulation");
    for (long i = 0; i < cnt; i++)
        if (!isfinite(v->aw[v->done + i]) || !isfinite(v->ws[v->done + i]))
            return qc_fail(err, QC_ENUMERIC, "/robust/verify",
                           "a verification sample of front design %ld is not finite",
                           c->front_index);
    v->done += cnt;
    *sims += cnt;
    if (v->done < s)
        return QC_CONTINUE;
    qc_mc_stats_compute(v->aw, v->ws, (size_t)s, v->job->ws_crit, &c->mc);
    if (fresh)
        qc_roadpool_cluster_ci(v->ws, (size_t)s, v->job->monte_carlo.road_pool, v->job->ws_crit,
                               &c->mc);
    /* With "constraints": passed when every one keeps its target. */
    c->passed = v->job->ncons ? qc_cons_mc_pass(v->job, v->aw, v->ws, v->ride, (size_t)s)
                              : qc_verify_passes(c->mc.p_fail, v->res.target);
    if (v->job->ncons)
        v->excess[v->cur] = qc_cons_mc_excess(v->job, v->aw, v->ws, v->ride, (size_t)s);
    v->cur++;
    v->done = 0;
    /* At the end of a round, a candidate that passed ends the verification:
     * the first one in utility order is then the choice. */
    long round = v->job->verify.candidates > 0 ? v->job->verify.candidates : 1;
    int passed = 0;
    for (long i = 0; i < v->cur; i++)
        passed |= v->res.cand[i].passed;
    if ((size_t)v->cur < v->res.ncand && !(passed && v->cur % round == 0))
        return QC_CONTINUE;
    v->res.ncand = (size_t)v->cur;
    v->res.chosen = qc_verify_choose(v->res.cand, v->res.ncand, &v->res.any_passed);
    /* With "constraints" and no candidate passing: the one whose worst
     * constraint misses its target by the least (the first of equals). */
    for (size_t i = 0; v->job->ncons && !v->res.any_passed && i < v->res.ncand; i++)
        if (i == 0 || v->excess[i] < v->excess[v->res.chosen])
            v->res.chosen = (long)i;
    qc_roadpool_free(v->pool); /* done with it: free the memory before the next phase */
    v->pool = NULL;
    return QC_OK;
}

int qc_verify_save(const qc_verify *v, qc_buf *b)
{
    qc_buf_put_u64(b, VERIFY_MAGIC);
    qc_buf_put_u64(b, v->res.ncand);
    qc_buf_put(b, v->res.cand, v->res.ncand * sizeof v->res.cand[0]);
    qc_buf_put_i64(b, v->res.chosen);
    qc_buf_put_i64(b, v->res.any_passed);
    qc_buf_put_i64(b, v->cur);
    qc_buf_put_i64(b, v->done);
    qc_buf_put_f64s(b, v->aw, (size_t)v->done);
    qc_buf_put_f64s(b, v->ws, (size_t)v->done);
    for (long i = 0; v->ride && i < v->done; i++)
        qc_buf_put_f64s(b, v->ride[i].v, QC_RIDE_N);
    if (v->job->ncons)
        qc_buf_put_f64s(b, v->excess, (size_t)v->cur);
    return b->failed ? QC_ENOMEM : QC_OK;
}

int qc_verify_load(const qc_job *job, const qc_ensemble *ens, qc_reader *r, qc_verify **out,
                   qc_error *err)
{
    const char *bad = "the checkpoint's verification state is truncated or malformed";
    *out = NULL;
    if (qc_reader_u64(r) != VERIFY_MAGIC)
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    uint64_t n = qc_reader_u64(r);
    if (r->failed || n < 1 || n > QC_MAX_CANDIDATES)
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    qc_verify *v = new_verify(job, ens, err);
    if (!v)
        return QC_ENOMEM;
    v->res.ncand = (size_t)n;
    qc_reader_get(r, v->res.cand, v->res.ncand * sizeof v->res.cand[0]);
    v->res.chosen = qc_reader_i64(r);
    v->res.any_passed = (int)qc_reader_i64(r);
    v->cur = qc_reader_i64(r);
    v->done = qc_reader_i64(r);
    if (r->failed || v->cur < 0 || (size_t)v->cur > v->res.ncand || v->done < 0 ||
        v->done >= v->res.samples || v->res.chosen < -1 || v->res.chosen >= (long)n) {
        qc_verify_free(v);
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    }
    if (alloc_state(v) != QC_OK) {
        qc_verify_free(v);
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the verification samples");
    }
    qc_reader_f64s(r, v->aw, (size_t)v->done);
    qc_reader_f64s(r, v->ws, (size_t)v->done);
    for (long i = 0; v->ride && i < v->done; i++)
        qc_reader_f64s(r, v->ride[i].v, QC_RIDE_N);
    if (v->job->ncons)
        qc_reader_f64s(r, v->excess, (size_t)v->cur);
    if (r->failed) {
        qc_verify_free(v);
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    }
    *out = v;
    return QC_OK;
}
