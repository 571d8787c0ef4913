/*
 * series.c - time histories and the road spectrum of one design (series.h).
 */
#include "series.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"
#include "road.h"
#include "uq.h"

#define NPSD_GRID 200

void qc_series_free(qc_series *s)
{
    if (!s)
        return;
    free(s->t);
    free(s->n_psd);
    memset(s, 0, sizeof *s);
}

/* The road PSD part; returns QC_OK or QC_ENOMEM. */
static int road_psd(const qc_job *job, qc_series *s)
{
    const qc_road_spec *r = &job->road;
    if (r->profile.n)
        return QC_OK; /* a measured profile: no spectral description */
    size_t n = r->nlines ? r->nlines : NPSD_GRID;
    double *buf = malloc(4 * n * sizeof *buf);
    if (!buf)
        return QC_ENOMEM;
    s->n_psd = buf;
    s->gd = buf + n;
    s->gd_lo = buf + 2 * n;
    s->gd_hi = buf + 3 * n;
    s->npsd = n;
    /* The class band follows the job's two-slope shape through the class's
     * neighbours' geometric means at n0 (ISO 8608: a class spans x 1/2 .. x 2
     * of its mean). */
    qc_road_spec band = *r;
    double mean = qc_road_class_gd(r->road_class);
    double c = r->amplitude == QC_AMPLITUDE_ISO ? 2.0 : 1.0;
    for (size_t i = 0; i < n; i++) {
        double f;
        if (r->nlines) {
            f = r->lines[i].n;
            double dn =
                i + 1 < n ? fabs(r->lines[i + 1].n - f) : (i ? fabs(f - r->lines[i - 1].n) : f);
            s->gd[i] = dn > 0 ? r->lines[i].amplitude * r->lines[i].amplitude / (c * dn) : NAN;
        } else {
            f = r->psd.n_min * pow(r->psd.n_max / r->psd.n_min, (double)i / (double)(n - 1));
            s->gd[i] = qc_road_psd(r, f);
        }
        s->n_psd[i] = f;
        band.psd.gd_n0 = mean / 2;
        s->gd_lo[i] = mean > 0 ? qc_road_psd(&band, f) : NAN;
        band.psd.gd_n0 = mean * 2;
        s->gd_hi[i] = mean > 0 ? qc_road_psd(&band, f) : NAN;
    }
    return QC_OK;
}

int qc_series_compute(const qc_job *job, const double design[QC_NDESIGN], size_t max_points,
                      qc_series *out, qc_error *err)
{
    memset(out, 0, sizeof *out);
    if (max_points < 2)
        return qc_fail(err, QC_EINVAL, NULL, "series: max_points must be >= 2");
    qc_model m;
    int rc = qc_model_init(&m, job, err);
    if (rc != QC_OK)
        return rc;
    size_t full = (size_t)m.nsteps + 1;
    double *h = malloc(5 * full * sizeof *h);
    double *t = NULL;
    if (!h) {
        rc = qc_fail(err, QC_ENOMEM, NULL, "no memory for the series");
        goto done;
    }
    qc_history hist = {.z1 = h,
                       .zs = h + full,
                       .zc = h + 2 * full,
                       .zc_ddot = h + 3 * full,
                       .zc_ddot_wk = h + 4 * full};
    double mu[QC_NX], sd[QC_NX];
    qc_uq_mean_std(job, design, mu, sd);
    rc = qc_model_reference(&m, mu, &out->aw_rms, &out->ws_max, &hist);
    if (rc != QC_OK) {
        rc = qc_fail(err, rc, "/design", "the design cannot be simulated (non-positive values?)");
        goto done;
    }
    size_t k = (full + max_points - 1) / max_points;
    size_t n = (full + k - 1) / k;
    t = malloc(6 * n * sizeof *t);
    if (!t) {
        rc = qc_fail(err, QC_ENOMEM, NULL, "no memory for the series");
        goto done;
    }
    out->t = t;
    out->xi = t + n;
    out->aw = t + 2 * n;
    out->seat = t + 3 * n;
    out->ws = t + 4 * n;
    out->tyre = t + 5 * n;
    out->n = n;
    out->dt = m.dt * (double)k;
    double s = qc_model_static_offset(&m, mu);
    for (size_t i = 0, j = 0; j < n; i += k, j++) {
        /* z1' by central differences (one-sided at the ends), for the tyre
         * damping term; 0 in the paper's case (cp1 = 0). */
        size_t a = i ? i - 1 : i, b = i + 1 < full ? i + 1 : i;
        double z1dot = b > a ? (hist.z1[b] - hist.z1[a]) / ((double)(b - a) * m.dt) : 0;
        out->t[j] = (double)i * m.dt;
        out->xi[j] = m.road.xi[i];
        out->aw[j] = hist.zc_ddot_wk[i];
        out->seat[j] = hist.zc_ddot[i];
        out->ws[j] = hist.zs[i] - hist.z1[i] - s;
        out->tyre[j] =
            mu[QC_X_KP1] * (m.road.xi[i] - hist.z1[i]) + m.cp1 * (m.road.xidot[i] - z1dot);
    }
    rc = road_psd(job, out);
    if (rc != QC_OK)
        rc = qc_fail(err, rc, NULL, "no memory for the road spectrum");
done:
    free(h);
    if (rc != QC_OK)
        qc_series_free(out);
    qc_model_free(&m);
    return rc;
}
