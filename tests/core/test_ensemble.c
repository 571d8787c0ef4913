/*
 * test_ensemble.c - the evaluation modes behind core/ensemble.h:
 *   - one road is exactly qc_model_simulate (bit for bit);
 *   - K roads: road k's outputs are those of a model built alone with seed
 *     qc_road_seed(road.seed, k), bit for bit, and road 0 is the paper's road;
 *   - Monte Carlo samples: sample i on road i mod K, whatever the chunking
 *     and however the executor splits the work (an executor that cuts the
 *     range into odd pieces);
 *   - the law of total variance of qc_ens_moments, against the per-road
 *     moments combined by hand;
 *   - spectral samples: the road-to-road draws of ws_max have the model's
 *     mean (4 standard errors of 20000 draws) and standard deviation (5 %:
 *     a Gumbel's excess kurtosis 5.4 makes the standard error of a sample
 *     std about 1 % at this size);
 *   - cancellation: a cancel callback that fires stops the work with
 *     QC_ECANCELLED.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "ensemble.h"
#include "qctest.h"
#include "road.h"

static const double X0[QC_NX] = {730, 75, 175500, 2500, 100000, 1250, 30000};

/* A serial executor that cuts [0, n) into pieces of 1, 2, 3, ... items. */
static void odd_for(void *ctx, size_t n, size_t grain, qc_task_fn fn, void *arg)
{
    (void)ctx;
    (void)grain;
    size_t b = 0, w = 1;
    while (b < n) {
        size_t e = b + w < n ? b + w : n;
        fn(arg, b, e);
        b = e;
        w++;
    }
}

static int always(void *c)
{
    (void)c;
    return 1;
}

static void points(double *x, size_t n)
{
    for (size_t i = 0; i < n; i++)
        for (int j = 0; j < QC_NX; j++)
            x[i * QC_NX + (size_t)j] =
                X0[j] * (1.0 + 0.01 * (double)((i * 7 + (size_t)j) % 9) - 0.04);
}

static qc_job small_job(int K)
{
    qc_job job;
    qc_job_defaults(&job);
    job.road.duration = 1;
    job.road.realisations = K;
    return job;
}

enum { N = 37, KR = 3 };

static void test_roads(void)
{
    qc_job job = small_job(1);
    qc_ensemble e;
    qc_model m;
    qc_error err;
    double x[N * QC_NX], aw[KR * N], ws[KR * N], ra[N], rw[N];
    points(x, N);
    check(qc_ens_init(&e, &job, &err) == QC_OK && qc_ens_cost(&e) == 1, "one road");
    qc_model_init(&m, &job, &err);
    qc_ens_all(&e, NULL, N, x, aw, ws, NULL);
    qc_model_simulate(&m, NULL, N, x, ra, rw);
    check(!memcmp(aw, ra, sizeof ra) && !memcmp(ws, rw, sizeof rw),
          "one road = qc_model_simulate, bit for bit");
    qc_ens_free(&e);
    qc_model_free(&m);

    job = small_job(KR);
    check(qc_ens_init(&e, &job, &err) == QC_OK && qc_ens_cost(&e) == KR && qc_ens_slots(&e) == KR,
          "three roads cost three simulations a point");
    qc_exec odd = {.parallel_for = odd_for, .threads = 3};
    qc_ens_all(&e, &odd, N, x, aw, ws, NULL);
    int same = 1;
    for (int k = 0; k < KR; k++) {
        qc_job jk = small_job(1);
        jk.road.seed = qc_road_seed(job.road.seed, k);
        qc_model_init(&m, &jk, &err);
        qc_model_simulate(&m, NULL, N, x, ra, rw);
        same &= !memcmp(aw + k * N, ra, sizeof ra) && !memcmp(ws + k * N, rw, sizeof rw);
        qc_model_free(&m);
    }
    check(same, "road k = a model with seed qc_road_seed(seed, k) alone, bit for bit");
    check(qc_road_seed(1, 0) == 1 && qc_road_seed(1, 1) != 1 &&
              qc_road_seed(1, 2) != qc_road_seed(1, 1),
          "road 0 keeps road.seed, the others differ");
    double aw0, ws0, sd0;
    qc_ens_point(&e, N, aw, ws, NULL, 4, &aw0, &ws0, &sd0);
    double ma = (aw[4] + aw[N + 4] + aw[2 * N + 4]) / 3,
           mw = (ws[4] + ws[N + 4] + ws[2 * N + 4]) / 3;
    double q = 0;
    for (int k = 0; k < KR; k++)
        q += (ws[k * N + 4] - mw) * (ws[k * N + 4] - mw);
    check_rel(aw0, ma, 1e-15, "deterministic a_w: mean over the roads");
    check_rel(ws0, mw, 1e-15, "deterministic ws_max: mean over the roads");
    check_rel(sd0, sqrt(q / 2), 1e-12, "road spread: sample std (K - 1)");

    /* Monte Carlo: sample i on road i mod K, in one piece or two. */
    double sa[N], sw[N], ta[N], tw[N];
    qc_ens_samples(&e, &odd, 0, N, x, sa, sw);
    qc_ens_samples(&e, NULL, 0, 17, x, ta, tw);
    qc_ens_samples(&e, &odd, 17, N - 17, x + 17 * QC_NX, ta + 17, tw + 17);
    int road_ok = 1;
    for (int i = 0; i < N; i++)
        road_ok &= sa[i] == aw[(i % KR) * N + i] && sw[i] == ws[(i % KR) * N + i];
    check(road_ok, "sample i is simulated on road i mod K");
    check(!memcmp(sa, ta, sizeof sa) && !memcmp(sw, tw, sizeof sw),
          "samples do not depend on the chunking");

    /* Law of total variance over the roads. */
    double mu[QC_NX], sdv[QC_NX], h[QC_NX], xp[QC_TAYLOR_POINTS * QC_NX];
    double pa[KR * QC_TAYLOR_POINTS], pw[KR * QC_TAYLOR_POINTS];
    qc_uq_mean_std(&job, job.nominal, mu, sdv);
    qc_uq_offsets(&job, mu, sdv, h);
    qc_uq_points(mu, h, xp);
    qc_ens_all(&e, NULL, QC_TAYLOR_POINTS, xp, pa, pw, NULL);
    qc_moments m3, mk[KR];
    qc_ens_moments(&e, &job, mu, sdv, QC_TAYLOR_POINTS, pa, pw, NULL, 0, &m3);
    double am = 0, wm = 0, av = 0, wv = 0, ab = 0, wb = 0;
    for (int k = 0; k < KR; k++) {
        qc_taylor_moments(mu, sdv, job.taylor_step, pa + k * QC_TAYLOR_POINTS,
                          pw + k * QC_TAYLOR_POINTS, job.ws_crit, &mk[k]);
        am += mk[k].aw_mean / KR;
        wm += mk[k].ws_mean / KR;
        av += mk[k].aw_std * mk[k].aw_std / KR;
        wv += mk[k].ws_std * mk[k].ws_std / KR;
    }
    for (int k = 0; k < KR; k++) {
        ab += (mk[k].aw_mean - am) * (mk[k].aw_mean - am) / (KR - 1);
        wb += (mk[k].ws_mean - wm) * (mk[k].ws_mean - wm) / (KR - 1);
    }
    check_rel(m3.aw_mean, am, 1e-14, "total variance: mean of the per-road means (a_w)");
    check_rel(m3.ws_mean, wm, 1e-14, "total variance: mean of the per-road means (ws)");
    check_rel(m3.aw_std, sqrt(av + ab), 1e-12, "total variance: a_w");
    check_rel(m3.ws_std, sqrt(wv + wb), 1e-12, "total variance: ws");
    check_rel(m3.ws_road_std, sqrt(wb), 1e-12, "the road part of ws_std");
    check(wb > 0 && ab > 0, "the roads differ (between-road variances %.3g, %.3g)", ab, wb);

    qc_exec stop = {.cancelled = always};
    check(qc_ens_all(&e, &stop, N, x, aw, ws, NULL) == QC_ECANCELLED,
          "a cancel stops the road ensemble");
    check(qc_ens_samples(&e, &stop, 0, N, x, sa, sw) == QC_ECANCELLED,
          "a cancel stops the samples");
    qc_ens_free(&e);

    qc_job lines = small_job(2);
    qc_road_line line = {.n = 0.1, .amplitude = 0.01, .phase = 0};
    lines.road.lines = &line;
    lines.road.nlines = 1;
    check(qc_ens_init(&e, &lines, &err) == QC_EINVAL,
          "several realisations of explicit lines refused");
}

static void test_spectral_samples(void)
{
    qc_job job = small_job(1);
    job.evaluation = QC_EVALUATION_SPECTRAL;
    job.road.duration = 5;
    qc_ensemble e;
    qc_error err;
    check(qc_ens_init(&e, &job, &err) == QC_OK && qc_ens_cost(&e) == 1, "spectral ensemble");
    enum { S = 20000 };
    static double x[S * QC_NX], aw[S], ws[S];
    for (int i = 0; i < S; i++)
        memcpy(x + i * QC_NX, X0, sizeof X0);
    double a0, w0, sd0;
    qc_ens_all(&e, NULL, 1, x, &a0, &w0, &sd0);
    qc_ens_samples(&e, NULL, 0, S, x, aw, ws);
    double m = 0, q = 0;
    for (int i = 0; i < S; i++)
        m += ws[i] / S;
    for (int i = 0; i < S; i++)
        q += (ws[i] - m) * (ws[i] - m) / (S - 1);
    check(fabs(m - w0) < 4 * sd0 / sqrt(S), "spectral draws: mean %.6f = E[ws_max] %.6f", m, w0);
    check(fabs(sqrt(q) / sd0 - 1) < 0.05, "spectral draws: std %.6f = model %.6f", sqrt(q), sd0);
    check(aw[17] == a0, "spectral samples keep a_w");
    double again[3];
    qc_ens_samples(&e, NULL, 17, 3, x, aw, again);
    check(again[0] == ws[17] && again[2] == ws[19], "a draw is a function of the sample index");
    qc_ens_free(&e);
}

int main(void)
{
    test_roads();
    test_spectral_samples();
    return check_summary("ensemble");
}
