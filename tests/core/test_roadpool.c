/*
 * test_roadpool.c - the fresh-road pool: each realisation is bit for bit the
 * job's road under its own seed (same synthesis), no realisation is the
 * job's road, explicit lines keep their spectrum and get new phases, a
 * sample runs on the road its index says (checked against single-sample
 * runs on that road's model), nothing depends on the thread count, and the
 * limits and cancellation answer as documented.
 */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "job.h"
#include "model.h"
#include "pool.h"
#include "qc_limits.h"
#include "qctest.h"
#include "rng.h"
#include "roadpool.h"
#include "uq.h"

static qc_job short_job(void)
{
    qc_job job;
    qc_job_defaults(&job);
    job.road.duration = 0.5; /* 500 steps: the pool builds in milliseconds */
    return job;
}

static void test_realisations(const qc_exec *ex)
{
    qc_job job = short_job();
    qc_roadpool *pool;
    qc_error err;
    int rc = qc_roadpool_create(&job, 32, 1234, ex, &pool, &err);
    check(rc == QC_OK, "a pool of 32 roads builds");
    if (rc != QC_OK)
        return;
    int same = 1, distinct = 1;
    for (int j = 0; j < 32; j++) {
        uint64_t s = qc_roadpool_seed(pool, j);
        distinct &= s != job.road.seed;
        for (int q = 0; q < j; q++)
            distinct &= qc_roadpool_seed(pool, q) != s;
        /* The independent computation: the job's own model under that seed. */
        qc_job jc = job;
        jc.road.seed = s;
        qc_model m;
        if (qc_model_init(&m, &jc, &err) != QC_OK) {
            same = 0;
            continue;
        }
        const qc_model *pm = qc_roadpool_model(pool, j);
        same &= pm->nsteps == m.nsteps && memcmp(pm->S, m.S, (size_t)m.nsteps * sizeof *m.S) == 0 &&
                memcmp(pm->D, m.D, (size_t)m.nsteps * sizeof *m.D) == 0;
        qc_model_free(&m);
    }
    check(same, "realisation j is bit for bit the job's road with road.seed = seed j");
    check(distinct, "the 32 road seeds are distinct and none is the job's road.seed");

    /* A first draw equal to road.seed is drawn again. */
    qc_rng r;
    qc_rng_seed(&r, 1234);
    job.road.seed = qc_rng_next(&r);
    qc_roadpool *p2;
    rc = qc_roadpool_create(&job, 16, 1234, ex, &p2, &err);
    check(rc == QC_OK && qc_roadpool_seed(p2, 0) != job.road.seed &&
              qc_roadpool_seed(p2, 0) == qc_roadpool_seed(pool, 1),
          "a pool seed equal to road.seed is skipped (the next draw takes its place)");
    qc_roadpool_free(p2);

    /* The realisations differ: the nominal design's ws_max spreads over them. */
    double x[32 * QC_NX], aw[32], ws[32];
    double mu[QC_NX], sd[QC_NX];
    qc_uq_mean_std(&job, job.nominal, mu, sd);
    for (int i = 0; i < 32; i++)
        memcpy(x + i * QC_NX, mu, sizeof mu);
    double mean = 0, var = 0;
    for (int j = 0; j < 32; j++) {
        qc_model_simulate(qc_roadpool_model(pool, j), NULL, 1, mu, &aw[j], &ws[j]);
        mean += ws[j] / 32;
    }
    for (int j = 0; j < 32; j++)
        var += (ws[j] - mean) * (ws[j] - mean) / 31;
    check(sqrt(var) > 1e-3, "ws_max of one design varies from road to road (sd %.4f m)", sqrt(var));
    qc_roadpool_free(pool);
}

static void test_lines(void)
{
    qc_job job = short_job();
    qc_road_line lines[40];
    job.road.psd.lines = 40;
    qc_road_synthesise(&job.road, lines);
    job.road.lines = lines;
    job.road.nlines = 40;
    qc_roadpool *pool;
    qc_error err;
    int rc = qc_roadpool_create(&job, 16, 77, NULL, &pool, &err);
    check(rc == QC_OK, "a pool of explicit lines builds");
    if (rc != QC_OK)
        return;
    /* Independent: the same lines, phases redrawn in line order from the
     * realisation's seed, through the ordinary road. */
    qc_road_line mine[40];
    memcpy(mine, lines, sizeof mine);
    qc_rng r;
    qc_rng_seed(&r, qc_roadpool_seed(pool, 3));
    for (int i = 0; i < 40; i++)
        mine[i].phase = 2.0 * 3.14159265358979323846 * qc_rng_uniform(&r);
    qc_job jc = job;
    jc.road.lines = mine;
    qc_model m;
    qc_model_init(&m, &jc, &err);
    const qc_model *pm = qc_roadpool_model(pool, 3);
    check(memcmp(pm->S, m.S, (size_t)m.nsteps * sizeof *m.S) == 0,
          "explicit lines: same spectrum, new phases from the realisation's seed");
    qc_model base;
    qc_model_init(&base, &job, &err);
    check(memcmp(pm->S, base.S, (size_t)m.nsteps * sizeof *m.S) != 0,
          "... and not the job's own phases");
    qc_model_free(&m);
    qc_model_free(&base);
    qc_roadpool_free(pool);
}

static void test_mapping(const qc_exec *ex1, const qc_exec *ex2)
{
    qc_job job = short_job();
    qc_roadpool *a, *b;
    qc_error err;
    qc_roadpool_create(&job, 16, 5, ex1, &a, &err);
    qc_roadpool_create(&job, 16, 5, ex2, &b, &err);
    int same = 1;
    for (int j = 0; j < 16; j++)
        same &= qc_roadpool_seed(a, j) == qc_roadpool_seed(b, j) &&
                memcmp(qc_roadpool_model(a, j)->S, qc_roadpool_model(b, j)->S,
                       (size_t)qc_roadpool_model(a, j)->nsteps * sizeof(double)) == 0;
    check(same, "the pool built on 1 and on 2 threads is identical");

    /* Samples 37..336 (an unaligned start, blocks crossing the pool's end):
     * each equals a one-sample run on the model its index names. */
    enum { FIRST = 37, N = 300 };
    double *x = malloc(N * QC_NX * sizeof *x), aw[N], ws[N], aw2[N], ws2[N];
    double mu[QC_NX], sd[QC_NX];
    qc_uq_mean_std(&job, job.nominal, mu, sd);
    qc_rng r;
    qc_rng_seed(&r, 3);
    for (int i = 0; i < N; i++)
        for (int q = 0; q < QC_NX; q++)
            x[i * QC_NX + q] = mu[q] + sd[q] * (2 * qc_rng_uniform(&r) - 1);
    check(qc_roadpool_simulate(a, ex2, FIRST, N, x, aw, ws) == QC_OK, "pool simulation runs");
    qc_roadpool_simulate(b, ex1, FIRST, N, x, aw2, ws2);
    check(memcmp(aw, aw2, sizeof aw) == 0 && memcmp(ws, ws2, sizeof ws) == 0,
          "pool simulation: 1 and 2 threads give identical outputs");
    int mapped = 1, blocks = 1;
    for (int i = 0; i < N; i++) {
        int road = qc_roadpool_road_of(a, FIRST + (size_t)i);
        blocks &= road == (int)(((FIRST + i) / QC_MODEL_BATCH) % 16);
        double a1, w1;
        qc_model_simulate(qc_roadpool_model(a, road), NULL, 1, x + i * QC_NX, &a1, &w1);
        mapped &= a1 == aw[i] && w1 == ws[i];
    }
    check(blocks, "sample i runs on realisation (i / %d) mod 16", QC_MODEL_BATCH);
    check(mapped, "each sample's outputs are those of its own road (bit for bit)");
    free(x);
    qc_roadpool_free(a);
    qc_roadpool_free(b);
}

/* The cluster interval against its two closed forms: no road-to-road
 * variation (every road fails the same fraction) gives the Wilson interval;
 * all-or-nothing roads (a road's samples all fail or all pass) make the
 * road the unit, n_eff = size - 1 (deff = n / (size - 1)). */
static void test_cluster_ci(void)
{
    enum { P = 64, M = 2 * QC_MODEL_BATCH, N = P * M };
    static double ws[N];
    /* 1: on every road exactly 4 of its 32 samples fail (p = 1/8). */
    for (int i = 0; i < N; i++)
        ws[i] = (i % QC_MODEL_BATCH) < 2 ? 0.4 : 0.2;
    qc_mc_stats st;
    double aw[N] = {0};
    qc_mc_stats_compute(aw, ws, N, 0.3, &st);
    qc_roadpool_cluster_ci(ws, N, P, 0.3, &st);
    check(st.road_clusters == P && fabs(st.p_fail_lo_roads - st.p_fail_lo) < 1e-15 &&
              fabs(st.p_fail_hi_roads - st.p_fail_hi) < 1e-15,
          "no road-to-road variation: the cluster interval is the Wilson interval");
    /* 2: roads 0..15 fail entirely (q = 1/4), the rest never. Samples
     * i -> road (i / 16) mod 64: block b and b + 64 share road b. */
    for (int i = 0; i < N; i++)
        ws[i] = ((i / QC_MODEL_BATCH) % P) < 16 ? 0.4 : 0.2;
    qc_mc_stats_compute(aw, ws, N, 0.3, &st);
    qc_roadpool_cluster_ci(ws, N, P, 0.3, &st);
    double q = 0.25, n = P - 1, z = 1.959963984540054, z2 = z * z;
    double den = 1 + z2 / n, c = (q + z2 / (2 * n)) / den;
    double h = z / den * sqrt(q * (1 - q) / n + z2 / (4 * n * n));
    check(st.p_fail == 0.25, "all-or-nothing roads: p = 1/4");
    check_rel(st.p_fail_lo_roads, c - h, 1e-12,
              "all-or-nothing roads: Wilson at n = size - 1 (lo)");
    check_rel(st.p_fail_hi_roads, c + h, 1e-12,
              "all-or-nothing roads: Wilson at n = size - 1 (hi)");
    check(st.p_fail_hi_roads - st.p_fail_lo_roads > 4 * (st.p_fail_hi - st.p_fail_lo),
          "... far wider than the Wilson interval of %d independent samples", N);
}

static int always(void *ctx)
{
    (void)ctx;
    return 1;
}

static int counting(void *ctx)
{
    atomic_int *calls = ctx;
    atomic_fetch_add(calls, 1);
    return 0;
}

static void test_limits(void)
{
    qc_job job = short_job();
    qc_roadpool *pool = NULL;
    qc_error err;
    check(qc_roadpool_create(&job, QC_MIN_ROAD_POOL - 1, 1, NULL, &pool, &err) == QC_ELIMIT &&
              !pool,
          "a pool below %d roads is refused", QC_MIN_ROAD_POOL);
    job.road.duration = 200; /* 200,000 steps: 3.2 MB a road */
    check(qc_roadpool_create(&job, 256, 1, NULL, &pool, &err) == QC_ELIMIT && !pool &&
              strcmp(err.path, "/monte_carlo/road_pool") == 0,
          "256 roads of 200,000 steps (819 MB) pass the memory limit: refused (%s)", err.message);
    check(qc_roadpool_bytes(&job, 256) == 256.0 * 200000 * 16, "the pool's bytes as documented");
    job = short_job();
    double z[3] = {0, 0, 0};
    job.road.profile.z = z;
    job.road.profile.n = 3;
    job.road.profile.dx = 10;
    check(qc_roadpool_create(&job, 16, 1, NULL, &pool, &err) == QC_EINVAL && !pool,
          "a sampled profile has no spectrum to redraw: refused");
    job = short_job();
    qc_exec cancel = {.cancelled = always};
    check(qc_roadpool_create(&job, 16, 1, &cancel, &pool, &err) == QC_ECANCELLED && !pool,
          "a cancelled build returns QC_ECANCELLED and keeps nothing");
    /* Each road's synthesis polls the callback once per block of 8 lines
     * (1000 lines: 125 polls), not only once between roads: a cancel does
     * not wait for a road to finish. The build used to poll 16 times. */
    atomic_int calls;
    atomic_init(&calls, 0);
    qc_exec count = {.cancelled = counting, .cancel_ctx = &calls};
    check(qc_roadpool_create(&job, 16, 1, &count, &pool, &err) == QC_OK,
          "a build polled by a callback that never fires succeeds");
    check(atomic_load(&calls) >= 16 * 125,
          "the build polls within every road's synthesis (%d polls)", atomic_load(&calls));
    qc_roadpool_free(pool);
}

int main(void)
{
    qc_pool *p1 = qc_pool_create(1), *p2 = qc_pool_create(2);
    qc_exec ex1 = qc_pool_exec(p1, NULL, NULL), ex2 = qc_pool_exec(p2, NULL, NULL);
    test_realisations(&ex2);
    test_lines();
    test_mapping(&ex1, &ex2);
    test_limits();
    test_cluster_ci();
    qc_pool_free(p1);
    qc_pool_free(p2);
    return check_summary("roadpool");
}
