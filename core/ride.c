/*
 * ride.c - the road-holding and ISO 2631-1 figures (see ride.h): from the
 * kernel's accumulators, from a whole record, and from the spectral lines;
 * and the Annex C / Annex B readings of a_w.
 *
 * The spectral lines are those of a qc_spectral (spectral.h): line i has
 * omega_i, the road's variance A_i^2 / 2 = c0_i / omega_i^4 and the weighted
 * factor caw_i = (A_i^2 / 2) |W_k|^2 omega_i^4 (a_w^2 = sum caw_i |Z_c|^2),
 * so the figures here see exactly the lines and weights of the job's
 * spectral a_w.
 */
#include "ride.h"

#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "job.h"
#include "qcx.h"
#include "uq.h"

static const char *const names[QC_RIDE_N] = {"dtl", "dtl_max", "liftoff", "vdv", "crest", "mtvv"};
static const char *const units[QC_RIDE_N] = {"1", "1", "1", "m/s^1.75", "1", "m/s^2"};

const char *qc_ride_name(int i)
{
    return i >= 0 && i < QC_RIDE_N ? names[i] : NULL;
}

int qc_ride_index(const char *name)
{
    for (int i = 0; i < QC_RIDE_N; i++)
        if (strcmp(name, names[i]) == 0)
            return i;
    return -1;
}

const char *qc_ride_unit(int i)
{
    return i >= 0 && i < QC_RIDE_N ? units[i] : NULL;
}

double qc_ride_static_load(double m1, double g, const double *x)
{
    return (m1 + x[QC_X_MS] + x[QC_X_MC]) * g;
}

long qc_ride_window(double dt)
{
    return dt > 0 ? lround(QC_RIDE_TAU / dt) : 0;
}

void qc_ride_finish(const qc_ride_acc *a, long npts, double dt, double aw, double fs, long window,
                    qc_ride *out)
{
    double n = (double)npts;
    double fpk = fabs(a->fmax) > fabs(a->fmin) ? fabs(a->fmax) : fabs(a->fmin);
    out->v[QC_RIDE_DTL] = sqrt(a->f2 / n) / fs;
    out->v[QC_RIDE_DTL_MAX] = fpk / fs;
    out->v[QC_RIDE_LIFTOFF] = a->nlift / n;
    out->v[QC_RIDE_VDV] = sqrt(sqrt(a->y4 * dt));
    out->v[QC_RIDE_CREST] = aw > 0 ? a->ymax / aw : NAN;
    out->v[QC_RIDE_MTVV] = a->win >= 0 && window > 0 ? sqrt(a->win / (double)window) : NAN;
}

void qc_ride_acc_signal(const double *y, size_t n, long window, double *ring, qc_ride_acc *a,
                        double *sumsq)
{
    /* Cumulative sums C_j of y^2; the window ending at sample j >= W holds
     * C_j - C_{j-W}; the ring keeps the last W of them. */
    double c = 0, y4 = 0, ymax = 0, win = -1;
    size_t w = window > 0 ? (size_t)window : 0;
    for (size_t j = 0; j < n; j++) {
        double yy = y[j] * y[j];
        c += yy;
        y4 += yy * yy;
        if (fabs(y[j]) > ymax)
            ymax = fabs(y[j]);
        if (!w)
            continue;
        size_t slot = j % w;
        if (j >= w && c - ring[slot] > win)
            win = c - ring[slot];
        ring[slot] = c;
    }
    a->y4 = y4;
    a->ymax = ymax;
    a->win = win;
    if (sumsq)
        *sumsq = c;
}

int qc_ride_from_record(const double *fd, const double *y, size_t n, double dt, double fs,
                        qc_ride *out)
{
    long w = qc_ride_window(dt);
    double *ring = malloc((size_t)(w > 0 ? w : 1) * sizeof *ring);
    if (!ring)
        return -1;
    qc_ride_acc a = {0};
    a.fmax = a.fmin = n ? fd[0] : 0;
    for (size_t j = 0; j < n; j++) {
        a.f2 += fd[j] * fd[j];
        if (fd[j] > a.fmax)
            a.fmax = fd[j];
        if (fd[j] < a.fmin)
            a.fmin = fd[j];
        if (fd[j] < -fs)
            a.nlift += 1;
    }
    double sumsq;
    qc_ride_acc_signal(y, n, w, ring, &a, &sumsq);
    free(ring);
    qc_ride_finish(&a, (long)n, dt, sqrt(sumsq / (double)n), fs, w, out);
    return 0;
}

static int valid_design(double m1, double cp1, const double *x)
{
    for (int i = 0; i < QC_NX; i++)
        if (!isfinite(x[i]))
            return 0;
    return m1 > 0 && x[QC_X_MS] > 0 && x[QC_X_MC] > 0 && x[QC_X_KP1] > 0 && x[QC_X_KSS] > 0 &&
           x[QC_X_KS1] > 0 && x[QC_X_CSS] >= 0 && x[QC_X_CS1] >= 0 && cp1 >= 0;
}

/* The chain solve of spectral.h at omega: F_d / xi = t (1 - Z_1) with
 * Z_1 = t N / Den, and the seat's |Z_c|^2 = |t a1 a2 / Den|^2. */
static void tyre_seat(const double *x, double m1, double cp1, double w, double complex *fd,
                      double *zc2)
{
    double w2 = w * w, ms = x[QC_X_MS], mc = x[QC_X_MC];
    double complex a1 = x[QC_X_KS1] + I * w * x[QC_X_CS1];
    double complex a2 = x[QC_X_KSS] + I * w * x[QC_X_CSS];
    double complex t = x[QC_X_KP1] + I * w * cp1;
    double complex p = a2 - w2 * mc;
    double complex n = p * (a1 - w2 * ms) - w2 * mc * a2;
    double complex den = (t + a1 - w2 * m1) * n - a1 * a1 * p;
    *fd = t * (1.0 - t * n / den);
    if (zc2) {
        double complex zc = t * a1 * a2 / den;
        *zc2 = creal(zc) * creal(zc) + cimag(zc) * cimag(zc);
    }
}

int qc_ride_tyre_transfer(const double *x, double m1, double cp1, double f, double *re, double *im)
{
    if (!valid_design(m1, cp1, x))
        return -1;
    double complex fd;
    tyre_seat(x, m1, cp1, 2 * QCX_PI * f, &fd, NULL);
    *re = creal(fd);
    *im = cimag(fd);
    return 0;
}

double qc_ride_ms_variance(const qc_spectral *s, const double *p)
{
    const size_t n = s->nlines, D = QC_SPECTRAL_KWIN;
    const double T = s->duration;
    double var = 0;
    for (size_t i = 0; i < n; i++) {
        size_t lo = i > D ? i - D : 0, hi = i + D < n ? i + D : n - 1;
        double near = 0, tail = 0;
        if (s->dw > 0) {
            for (size_t j = lo; j <= hi; j++)
                if (j != i)
                    near += p[j] * s->kern[j > i ? j - i : i - j];
            /* The lines beyond the window, at about line i's power. */
            tail = s->ktail[i] + s->ktail[n - 1 - i];
        } else {
            for (size_t j = lo; j <= hi; j++)
                if (j != i)
                    near += p[j] * qc_spectral_sinc2(0.5 * (s->om[i] - s->om[j]) * T);
            /* sinc^2 < 4 / x^2: past the window each side adds at most
             * about 4 / ((dw T)^2 (D + 1/2)) at the local spacing dw. */
            double dw = hi > lo ? fabs(s->om[hi] - s->om[lo]) / (double)(hi - lo) : 0;
            double side = dw > 0 ? 4.0 / (dw * T * dw * T * (D + 0.5)) : 0;
            tail = (i > D ? side : 0) + (n - 1 - i > D ? side : 0);
        }
        var += p[i] * (near + p[i] * tail);
    }
    return var;
}

int qc_ride_spectral(const qc_spectral *s, const double *x, double aw, qc_ride *out,
                     double *sigma_fd, double *dtl_sd)
{
    for (int i = 0; i < QC_RIDE_N; i++)
        out->v[i] = NAN;
    if (sigma_fd)
        *sigma_fd = NAN;
    if (dtl_sd)
        *dtl_sd = NAN;
    if (!valid_design(s->m1, s->cp1, x))
        return -1;
    /* The lines' F_d powers, kept for the finite-record spread. */
    double *pw = dtl_sd ? malloc((s->nlines ? s->nlines : 1) * sizeof *pw) : NULL;
    /* Spectral moments lambda_0..2 of F_d and of the weighted seat
     * acceleration y (rad/s based). */
    double f0 = 0, f1 = 0, f2 = 0, y0 = 0, y1 = 0, y2 = 0;
    for (size_t i = 0; i < s->nlines; i++) {
        double w = s->om[i], w4 = s->om2[i] * s->om2[i];
        double complex fd;
        double zc2;
        tyre_seat(x, s->m1, s->cp1, w, &fd, &zc2);
        double pf = s->c0[i] / w4 * (creal(fd) * creal(fd) + cimag(fd) * cimag(fd));
        double py = s->caw[i] * zc2;
        if (pw)
            pw[i] = pf;
        f0 += pf;
        f1 += pf * w;
        f2 += pf * w * w;
        y0 += py;
        y1 += py * w;
        y2 += py * w * w;
    }
    double fs = qc_ride_static_load(s->m1, s->g, x), sf = sqrt(f0), mean, std;
    out->v[QC_RIDE_DTL] = sf / fs;
    out->v[QC_RIDE_LIFTOFF] = sf > 0 ? qc_normal_cdf(-fs / sf) : 0.0;
    out->v[QC_RIDE_VDV] = sqrt(sqrt(3.0 * aw * aw * aw * aw * s->duration));
    qc_spectral_peak(f0, f1, f2, s->duration, 0.0, &mean, &std, NULL);
    out->v[QC_RIDE_DTL_MAX] = mean / fs;
    qc_spectral_peak(y0, y1, y2, s->duration, 0.0, &mean, &std, NULL);
    out->v[QC_RIDE_CREST] = y0 > 0 ? mean / sqrt(y0) : NAN;
    if (sigma_fd)
        *sigma_fd = sf;
    if (pw && f0 > 0) /* sd of sqrt(M) by the delta method: sd(M) / (2 sqrt M) */
        *dtl_sd = out->v[QC_RIDE_DTL] * sqrt(qc_ride_ms_variance(s, pw)) / (2.0 * f0);
    free(pw);
    return 0;
}

/* ---- ISO 2631-1 readings ------------------------------------------------ */

static const struct {
    double lo, hi;
    const char *label;
} comfort_bands[QC_RIDE_COMFORT_BANDS] = {
    {-INFINITY, 0.315, "not uncomfortable"}, {0.315, 0.63, "a little uncomfortable"},
    {0.5, 1.0, "fairly uncomfortable"},      {0.8, 1.6, "uncomfortable"},
    {1.25, 2.5, "very uncomfortable"},       {2.0, INFINITY, "extremely uncomfortable"}};

int qc_ride_comfort(double aw, const char *labels[2])
{
    int n = 0;
    if (!isfinite(aw))
        return 0;
    for (int b = 0; b < QC_RIDE_COMFORT_BANDS && n < 2; b++)
        if (aw >= comfort_bands[b].lo && aw < comfort_bands[b].hi)
            labels[n++] = comfort_bands[b].label;
    return n;
}

const char *qc_ride_health(double aw, double hours, double *lo, double *hi)
{
    *lo = *hi = NAN;
    if (!isfinite(aw) || !(hours > 0) || !(hours <= 24))
        return NULL;
    double f = sqrt(8.0 / hours);
    *lo = QC_RIDE_HGCZ_LO * f;
    *hi = QC_RIDE_HGCZ_HI * f;
    return aw < *lo ? "below" : aw <= *hi ? "within" : "above";
}
