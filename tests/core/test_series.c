/*
 * test_series.c - time histories and road spectrum of one design (core/series.c)
 * against the production kernel and the road's own PSD.
 */
#include <math.h>
#include <string.h>

#include "model.h"
#include "qctest.h"
#include "series.h"
#include "uq.h"

static void test_history_matches_kernel(void)
{
    qc_job job;
    qc_job_defaults(&job);
    const double d[QC_NDESIGN] = {2000, 90000, 1000, 25000};
    qc_series s;
    qc_error err;
    /* No decimation: every sample, so the extremes and the RMS are exact. */
    int rc = qc_series_compute(&job, d, 1u << 20, &s, &err);
    check(rc == QC_OK, "series of the paper's road: %s", err.message);
    if (rc != QC_OK)
        return;
    qc_model m;
    qc_model_init(&m, &job, &err);
    double mu[QC_NX], sd[QC_NX], aw, ws;
    qc_uq_mean_std(&job, d, mu, sd);
    qc_model_simulate_batch(&m, 1, mu, &aw, &ws, NULL);
    check(s.n == (size_t)m.nsteps + 1, "all %zu samples kept", s.n);
    double mx = 0, sq = 0;
    for (size_t i = 0; i < s.n; i++) {
        mx = fmax(mx, fabs(s.ws[i]));
        sq += s.aw[i] * s.aw[i];
    }
    /* The kernel and the reference loop agree to ~1e-11 (test_model). */
    check_rel(mx, ws, 1e-9, "max |ws(t)| = the kernel's ws_max (signed about ws_reference)");
    check_rel(s.ws_max, ws, 1e-9, "series ws_max = kernel");
    check_rel(s.aw_rms, aw, 1e-9, "series a_w = kernel");
    check_rel(sqrt(sq / (double)s.n), aw, 0.02,
              "RMS of the weighted signal ~ a_w (the record's own RMS rule within 2 %%)");
    check_abs(s.t[1] - s.t[0], job.model.dt, 1e-15, "dt");
    /* Tyre force: kp1 (xi - z1) with cp1 = 0; the car starts at rest (z1 = 0)
     * on a road that need not be at 0 there. */
    check_rel(s.tyre[0], mu[QC_X_KP1] * s.xi[0], 1e-12, "tyre force at t = 0: kp1 xi(0)");
    qc_model_free(&m);

    /* The synthesised road follows the ISO model; the class band brackets it
     * by a factor 2 each side (the default PSD is class C's mean). */
    check(s.npsd == 200, "200 PSD points");
    int band_ok = 1, model_ok = 1;
    for (size_t i = 0; i < s.npsd; i++) {
        band_ok &= fabs(s.gd_lo[i] * 2 - s.gd[i]) <= 1e-12 * s.gd[i] &&
                   fabs(s.gd_hi[i] / 2 - s.gd[i]) <= 1e-12 * s.gd[i];
        model_ok &= s.gd[i] == qc_road_psd(&job.road, s.n_psd[i]);
    }
    check(band_ok, "class band = class mean / 2 .. x 2");
    check(model_ok, "PSD = the job's model PSD");
    check_rel(s.n_psd[0], job.road.psd.n_min, 1e-12, "grid starts at n_min");
    check_rel(s.n_psd[s.npsd - 1], job.road.psd.n_max, 1e-12, "grid ends at n_max");
    qc_series_free(&s);
}

static void test_decimation(void)
{
    qc_job job;
    qc_job_defaults(&job);
    qc_series s;
    qc_error err;
    int rc = qc_series_compute(&job, job.nominal, 1000, &s, &err);
    check(rc == QC_OK, "decimated series");
    if (rc != QC_OK)
        return;
    /* 5001 samples, at most 1000 kept: every 6th (ceil(5001 / 1000)). */
    check(s.n <= 1000 && s.n == 834, "n = %zu", s.n);
    check_abs(s.dt, 6 * job.model.dt, 1e-15, "kept spacing");
    check_abs(s.t[s.n - 1], 6.0 * (double)(s.n - 1) * job.model.dt, 1e-12, "last time");
    qc_series_free(&s);
    check(qc_series_compute(&job, job.nominal, 1, &s, &err) == QC_EINVAL, "max_points 1 refused");
    const double bad[QC_NDESIGN] = {-1, 90000, 1000, 25000};
    check(qc_series_compute(&job, bad, 1000, &s, &err) != QC_OK && s.t == NULL,
          "an invalid design fails and owns nothing");
}

int main(void)
{
    test_history_matches_kernel();
    test_decimation();
    return check_summary("series");
}
