/*
 * response.c - frequency-response curves and modes of one design (see
 * response.h). Scalar complex arithmetic: at most a few hundred frequencies
 * per document, far from any hot path.
 */
#include "response.h"

#include <complex.h>
#include <math.h>
#include <string.h>

#include "qcx.h"
#include "road.h"
#include "spectral.h"
#include "uq.h"
#include "wk.h"

static double weight(qc_weighting how, double f)
{
    if (how == QC_WEIGHTING_FILTER)
        return qc_wk_analog_magnitude(f);
    double edge = pow(10.0, 1.0 / 20.0);
    for (int b = 0; b < QC_WK_BANDS; b++) {
        double fc = qc_wk_band_centre(b);
        if (f >= fc / edge && f < fc * edge)
            return qc_wk_band_factor(b);
    }
    return 0.0;
}

int qc_response_curves(const qc_job *job, const double design[QC_NDESIGN], qc_response *out)
{
    double mu[QC_NX], sd[QC_NX];
    qc_uq_mean_std(job, design, mu, sd);
    const qc_road_spec *r = &job->road;
    out->has_psd = !r->lines && !r->profile.z;
    int rc = 0;
    for (int k = 0; k < QC_RESPONSE_POINTS; k++) {
        double f = QC_RESPONSE_F_LO *
                   pow(QC_RESPONSE_F_HI / QC_RESPONSE_F_LO, (double)k / (QC_RESPONSE_POINTS - 1));
        double sr, si, wr, wi;
        out->f[k] = f;
        if (qc_spectral_transfer(mu, job->model.m1, job->model.cp1, f, &sr, &si, &wr, &wi) != 0) {
            out->seat[k] = out->seat_wk[k] = out->ws[k] = NAN;
            rc = -1;
        } else {
            out->seat[k] = hypot(sr, si);
            out->ws[k] = hypot(wr, wi);
        }
        out->wk[k] = weight(job->weighting, f);
        out->seat_wk[k] = out->wk[k] * out->seat[k];
        double n = f / r->speed;
        if (!out->has_psd)
            out->road_psd[k] = NAN;
        else if (n < r->psd.n_min || n > r->psd.n_max)
            out->road_psd[k] = 0.0;
        else
            out->road_psd[k] =
                (r->amplitude == QC_AMPLITUDE_ISO ? 1.0 : 0.5) * qc_road_psd(r, n) / r->speed;
    }
    return rc;
}

/* ---- modes --------------------------------------------------------------- */

/* Polynomials of degree < 7, coefficients in ascending powers. */
static void pmul(const double *a, int na, const double *b, int nb, double *c)
{
    for (int i = 0; i < na + nb - 1; i++)
        c[i] = 0;
    for (int i = 0; i < na; i++)
        for (int j = 0; j < nb; j++)
            c[i + j] += a[i] * b[j];
}

static double complex peval(const double *c, int deg, double complex z, double complex *dp)
{
    double complex p = c[deg], d = 0;
    for (int i = deg - 1; i >= 0; i--) {
        d = d * z + p;
        p = p * z + c[i];
    }
    *dp = d;
    return p;
}

int qc_response_modes_x(const double x[QC_NX], double m1, double cp1, qc_mode modes[3])
{
    for (int i = 0; i < 3; i++)
        modes[i] = (qc_mode){NAN, NAN};
    for (int i = 0; i < QC_NX; i++)
        if (!isfinite(x[i]))
            return -1;
    double ms = x[QC_X_MS], mc = x[QC_X_MC], kp1 = x[QC_X_KP1], css = x[QC_X_CSS];
    double kss = x[QC_X_KSS], cs1 = x[QC_X_CS1], ks1 = x[QC_X_KS1];
    if (!(m1 > 0 && ms > 0 && mc > 0 && kp1 > 0 && kss > 0 && ks1 > 0 && css >= 0 && cs1 >= 0 &&
          cp1 >= 0))
        return -1;
    /* det(lambda^2 M + lambda C + K) of the tridiagonal chain. */
    const double d1[3] = {kp1 + ks1, cp1 + cs1, m1}, d2[3] = {ks1 + kss, cs1 + css, ms};
    const double d3[3] = {kss, css, mc}, e1[2] = {ks1, cs1}, e2[2] = {kss, css};
    double d12[5], d123[7], e22[3], d1e[5], e11[3], e1d[5], c[7];
    pmul(d1, 3, d2, 3, d12);
    pmul(d12, 5, d3, 3, d123);
    pmul(e2, 2, e2, 2, e22);
    pmul(d1, 3, e22, 3, d1e);
    pmul(e1, 2, e1, 2, e11);
    pmul(e11, 3, d3, 3, e1d);
    for (int i = 0; i < 7; i++)
        c[i] = d123[i] - (i < 5 ? d1e[i] + e1d[i] : 0.0);
    if (!(c[0] > 0 && c[6] > 0))
        return -1;
    /* lambda = ws z with ws the geometric mean of the root sizes; monic in z. */
    double wsc = pow(c[0] / c[6], 1.0 / 6.0), sc[7];
    for (int i = 0; i < 7; i++)
        sc[i] = c[i] * pow(wsc, i) / c[6];
    double complex z[6];
    for (int k = 0; k < 6; k++)
        z[k] = cexp(I * (2 * QCX_PI * k / 6 + 0.4)) * (0.5 + 0.2 * k);
    int converged = 0;
    for (int it = 0; it < 500 && !converged; it++) {
        double worst = 0;
        for (int k = 0; k < 6; k++) {
            double complex dp, p = peval(sc, 6, z[k], &dp), s = 0;
            if (p == 0)
                continue;
            for (int j = 0; j < 6; j++)
                if (j != k)
                    s += 1.0 / (z[k] - z[j]);
            double complex w = p / dp, step = w / (1.0 - w * s);
            z[k] -= step;
            double rel = cabs(step) / fmax(cabs(z[k]), 1e-300);
            if (rel > worst)
                worst = rel;
        }
        converged = worst < 1e-14;
    }
    for (int k = 0; k < 6; k++) { /* Newton polish on the same polynomial */
        for (int it = 0; it < 3; it++) {
            double complex dp, p = peval(sc, 6, z[k], &dp);
            if (dp != 0)
                z[k] -= p / dp;
        }
    }
    double complex lam[6];
    for (int k = 0; k < 6; k++) {
        if (!isfinite(creal(z[k])) || !isfinite(cimag(z[k])))
            return -1;
        lam[k] = wsc * z[k];
    }
    /* Complex pairs first (upper half plane), then real roots in pairs. */
    int nm = 0, nr = 0;
    double real[6];
    for (int k = 0; k < 6; k++) {
        double a = cabs(lam[k]);
        if (fabs(cimag(lam[k])) > 1e-9 * a) {
            if (cimag(lam[k]) > 0 && nm < 3) {
                modes[nm].f = a / (2 * QCX_PI);
                modes[nm].zeta = -creal(lam[k]) / a;
                nm++;
            }
        } else {
            real[nr++] = creal(lam[k]);
        }
    }
    for (int i = 1; i < nr; i++) /* insertion sort */
        for (int j = i; j > 0 && real[j - 1] > real[j]; j--) {
            double t = real[j];
            real[j] = real[j - 1];
            real[j - 1] = t;
        }
    for (int i = 0; i + 1 < nr && nm < 3; i += 2) {
        double w = sqrt(real[i] * real[i + 1]);
        modes[nm].f = w / (2 * QCX_PI);
        modes[nm].zeta = -(real[i] + real[i + 1]) / (2 * w);
        nm++;
    }
    if (nm != 3)
        return -1;
    for (int i = 1; i < 3; i++)
        for (int j = i; j > 0 && modes[j - 1].f > modes[j].f; j--) {
            qc_mode t = modes[j];
            modes[j] = modes[j - 1];
            modes[j - 1] = t;
        }
    return converged ? 0 : -1;
}

int qc_response_modes(const qc_job *job, const double design[QC_NDESIGN], qc_mode modes[3])
{
    double mu[QC_NX], sd[QC_NX];
    qc_uq_mean_std(job, design, mu, sd);
    return qc_response_modes_x(mu, job->model.m1, job->model.cp1, modes);
}
