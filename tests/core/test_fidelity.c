/*
 * test_fidelity.c - the spectral evaluation against the time domain it
 * replaces (issue 11 fidelity bar): on designs spread over the bounds, the
 * spectral a_w within 1 % of the RMS over 16 time-domain roads of 100 s of
 * the same class and speed, and the spectral E[ws_max] (T = 100 s) within 3 %
 * of those roads' mean ws_max. Both road settings of the issue (class C at
 * 20 m/s, class D at 15 m/s), the paper's conventions (amplitude "paper",
 * ws_reference "unloaded").
 *
 * Why these tolerances are meaningful: they are the bar; the
 * sampling error of the 16-road reference is printed beside each check (the
 * standard error of the mean over the roads), and is several times smaller
 * for a_w and for ws_max with its static offset. The time-domain side starts
 * at rest, so its first second or so is a transient the stationary
 * evaluation leaves out; over 100 s that is well under 1 % of the record.
 * The roads have the job's default 1000 lines, as the measurement:
 * their envelope repeats every 1 / (v dn) (17.7 s at 20 m/s), which lowers
 * the time-domain ws_max a little; FID_LINES=6000 runs roads that do not
 * repeat within 100 s (about 6x the time), and FID_EQUILIBRIUM=1 adds the
 * equilibrium reference (the dynamic part alone, which the bar does not
 * cover); the README reports both.
 *
 * About 5 s of CPU (road synthesis of 2 x 16 roads of 100 000 steps
 * dominates): ctest LABELS slow.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ensemble.h"
#include "qctest.h"
#include "spectral.h"

enum { KMAX = 64, ND = 6 };

static const double designs[ND][QC_NDESIGN] = {
    {2500, 100000, 1250, 30000}, /* nominal */
    {1800, 50000, 700, 29000},   /* the lightly damped design */
    {3800, 140000, 1900, 38000}, /* the stiff design */
    {1000, 50000, 500, 10000},   /* lower corner of the bounds */
    {4000, 150000, 2000, 40000}, /* upper corner */
    {1240, 50065, 638, 30817},   /* A of the seed-8 paper case */
};

static void compare(char cls, double speed, qc_ws_reference ref, int bar)
{
    /* FID_ROADS and FID_DURATION change the ensemble for the README's
     * numbers (the bar is checked only on the default 16 roads of 100 s). */
    int K = getenv("FID_ROADS") ? atoi(getenv("FID_ROADS")) : 16;
    double T = getenv("FID_DURATION") ? atof(getenv("FID_DURATION")) : 100;
    if (K < 2 || K > KMAX)
        K = 16;
    bar = bar && K == 16 && T == 100;
    qc_job job;
    qc_job_defaults(&job);
    job.road.road_class = cls;
    job.road.psd.gd_n0 = qc_road_class_gd(cls);
    job.road.speed = speed;
    job.road.duration = T;
    job.road.realisations = K;
    if (getenv("FID_LINES"))
        job.road.psd.lines = atoi(getenv("FID_LINES"));
    job.ws_reference = ref;
    qc_ensemble time;
    qc_error err;
    if (qc_ens_init(&time, &job, &err) != QC_OK) {
        check(0, "time-domain ensemble: %s", err.message);
        return;
    }
    qc_job sj = job;
    sj.evaluation = QC_EVALUATION_SPECTRAL;
    sj.road.realisations = 1;
    qc_ensemble spec;
    if (qc_ens_init(&spec, &sj, &err) != QC_OK) {
        check(0, "spectral: %s", err.message);
        qc_ens_free(&time);
        return;
    }
    double x[ND * QC_NX], aw[KMAX * ND], ws[KMAX * ND], sa[ND], sw[ND], ssd[ND];
    for (int d = 0; d < ND; d++) {
        double mu[QC_NX], sd[QC_NX];
        qc_uq_mean_std(&job, designs[d], mu, sd);
        memcpy(x + d * QC_NX, mu, sizeof mu);
    }
    check(qc_ens_all(&time, NULL, ND, x, aw, ws, NULL) == QC_OK, "time-domain roads run");
    check(qc_ens_all(&spec, NULL, ND, x, sa, sw, ssd) == QC_OK, "spectral runs");
    printf("class %c, %g m/s, ws_reference %s, %d roads of %g s, %d lines:\n", cls, speed,
           ref == QC_WS_UNLOADED ? "unloaded" : "equilibrium", K, T, job.road.psd.lines);
    printf("  design                          aw: spectral  roads (se)        ws_max: spectral"
           "  roads (se)      std: spectral roads\n");
    for (int d = 0; d < ND; d++) {
        double m2 = 0, mw = 0, qa = 0, qw = 0;
        for (int k = 0; k < K; k++) {
            m2 += aw[k * ND + d] * aw[k * ND + d];
            mw += ws[k * ND + d];
        }
        m2 /= K;
        mw /= K;
        double rms = sqrt(m2);
        for (int k = 0; k < K; k++) {
            qa += (aw[k * ND + d] - rms) * (aw[k * ND + d] - rms);
            qw += (ws[k * ND + d] - mw) * (ws[k * ND + d] - mw);
        }
        double sea = sqrt(qa / (K - 1) / K), sew = sqrt(qw / (K - 1) / K);
        double ra = sa[d] / rms - 1, rw = sw[d] / mw - 1;
        printf("  %5.0f %6.0f %5.0f %5.0f   %8.5f %8.5f (%.1e) %+6.2f %%   %8.5f %8.5f (%.1e) "
               "%+6.2f %%   %7.5f %7.5f\n",
               designs[d][0], designs[d][1], designs[d][2], designs[d][3], sa[d], rms, sea,
               100 * ra, sw[d], mw, sew, 100 * rw, ssd[d], sqrt(qw / (K - 1)));
        if (bar) {
            check(fabs(ra) <= 0.01,
                  "class %c %g m/s design %d: spectral a_w within 1 %% (%+.2f %%)", cls, speed, d,
                  100 * ra);
            check(fabs(rw) <= 0.03,
                  "class %c %g m/s design %d: spectral ws_max within 3 %% (%+.2f %%)", cls, speed,
                  d, 100 * rw);
        }
    }
    qc_ens_free(&time);
    qc_ens_free(&spec);
}

int main(void)
{
    compare('C', 20, QC_WS_UNLOADED, 1);
    compare('D', 15, QC_WS_UNLOADED, 1);
    if (getenv("FID_EQUILIBRIUM"))
        compare('C', 20, QC_WS_EQUILIBRIUM, 0);
    return check_summary("fidelity");
}
