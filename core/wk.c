/*
 * wk.c - the Wk weighting: Annex A filter sections, their bilinear
 * digitisation, and the one-third-octave band method with a radix-2 FFT.
 *
 * Each analogue section is written as (b0 + b1 s + b2 s^2)/(a0 + a1 s + a2 s^2)
 * and mapped with s = K (1 - z^-1)/(1 + z^-1), K = 2/dt (no pre-warping, as
 * NUMERICS.md fixes). Parameters: f1 = 0.4 Hz, f2 = 100 Hz (Q = 1/sqrt 2),
 * f3 = f4 = 12.5 Hz, Q4 = 0.63, f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz,
 * Q6 = 0.91.
 */
#include "wk.h"

#include <complex.h>
#include <math.h>
#include <string.h>

#include "qcx.h"

static const double F1 = 0.4, F2 = 100.0, F3 = 12.5, F4 = 12.5, Q4 = 0.63, F5 = 2.37, Q5 = 0.91,
                    F6 = 3.35, Q6 = 0.91;

/* ISO 2631-1 Table 3, Wk, bands 0.5 .. 80 Hz (ANCHORS.md 3.2). */
static const double TABLE3_WK[QC_WK_BANDS] = {
    0.418, 0.459, 0.477, 0.482, 0.484, 0.494, 0.531, 0.631, 0.804, 0.967, 1.039, 1.054,
    1.036, 0.988, 0.902, 0.768, 0.636, 0.513, 0.405, 0.314, 0.246, 0.186, 0.132};

typedef struct analog {
    double b[3], a[3]; /* coefficients of s^0, s^1, s^2 */
} analog;

static void sections(analog out[QC_WK_SECTIONS])
{
    double w1 = 2 * QCX_PI * F1, w2 = 2 * QCX_PI * F2, w3 = 2 * QCX_PI * F3;
    double w4 = 2 * QCX_PI * F4, w5 = 2 * QCX_PI * F5, w6 = 2 * QCX_PI * F6;
    double g = (w5 / w6) * (w5 / w6);
    /* Hh = s^2 / (s^2 + sqrt2 w1 s + w1^2) */
    out[0] = (analog){{0, 0, 1}, {w1 * w1, QCX_SQRT2 * w1, 1}};
    /* Hl = 1 / (1 + sqrt2 s / w2 + s^2 / w2^2) */
    out[1] = (analog){{1, 0, 0}, {1, QCX_SQRT2 / w2, 1 / (w2 * w2)}};
    /* Ht = (1 + s / w3) / (1 + s / (Q4 w4) + s^2 / w4^2) */
    out[2] = (analog){{1, 1 / w3, 0}, {1, 1 / (Q4 * w4), 1 / (w4 * w4)}};
    /* Hs = (w5/w6)^2 (1 + s/(Q5 w5) + s^2/w5^2) / (1 + s/(Q6 w6) + s^2/w6^2) */
    out[3] = (analog){{g, g / (Q5 * w5), g / (w5 * w5)}, {1, 1 / (Q6 * w6), 1 / (w6 * w6)}};
}

void qc_wk_filter_init(qc_wk_filter *f, double dt)
{
    analog an[QC_WK_SECTIONS];
    sections(an);
    double k = 2.0 / dt, k2 = k * k;
    for (int i = 0; i < QC_WK_SECTIONS; i++) {
        const double *b = an[i].b, *a = an[i].a;
        double nb0 = b[0] + b[1] * k + b[2] * k2;
        double nb1 = 2 * b[0] - 2 * b[2] * k2;
        double nb2 = b[0] - b[1] * k + b[2] * k2;
        double na0 = a[0] + a[1] * k + a[2] * k2;
        double na1 = 2 * a[0] - 2 * a[2] * k2;
        double na2 = a[0] - a[1] * k + a[2] * k2;
        f->s[i] = (qc_biquad){nb0 / na0, nb1 / na0, nb2 / na0, na1 / na0, na2 / na0};
    }
}

double qc_wk_analog_magnitude(double freq)
{
    analog an[QC_WK_SECTIONS];
    sections(an);
    double complex s = I * 2 * QCX_PI * freq, h = 1;
    for (int i = 0; i < QC_WK_SECTIONS; i++) {
        const double *b = an[i].b, *a = an[i].a;
        h *= (b[0] + b[1] * s + b[2] * s * s) / (a[0] + a[1] * s + a[2] * s * s);
    }
    return cabs(h);
}

double qc_wk_digital_magnitude(const qc_wk_filter *f, double freq, double dt)
{
    double complex zi = cexp(-I * 2 * QCX_PI * freq * dt), h = 1; /* z^-1 */
    for (int i = 0; i < QC_WK_SECTIONS; i++) {
        const qc_biquad *q = &f->s[i];
        h *= (q->b0 + q->b1 * zi + q->b2 * zi * zi) / (1 + q->a1 * zi + q->a2 * zi * zi);
    }
    return cabs(h);
}

void qc_wk_filter_run(const qc_wk_filter *f, const double *x, double *y, size_t n)
{
    double s1[QC_WK_SECTIONS] = {0}, s2[QC_WK_SECTIONS] = {0};
    for (size_t k = 0; k < n; k++) {
        double v = x[k];
        for (int i = 0; i < QC_WK_SECTIONS; i++) {
            const qc_biquad *q = &f->s[i];
            double out = q->b0 * v + s1[i];
            s1[i] = q->b1 * v - q->a1 * out + s2[i];
            s2[i] = q->b2 * v - q->a2 * out;
            v = out;
        }
        y[k] = v;
    }
}

double qc_wk_band_centre(int band)
{
    return pow(10.0, (band - 3) / 10.0);
}

double qc_wk_band_factor(int band)
{
    return TABLE3_WK[band];
}

static size_t fft_size(size_t n)
{
    /* Zero-pad to at least twice the record so that the narrow low bands
     * (0.115 Hz wide at 0.5 Hz) hold some bins of the padded spectrum. */
    size_t m = 1;
    while (m < 2 * n)
        m <<= 1;
    return m;
}

size_t qc_wk_bands_work_size(size_t n)
{
    return 2 * fft_size(n);
}

/* In-place iterative radix-2 FFT of m complex values stored re,im pairs. */
static void fft(double *d, size_t m)
{
    for (size_t i = 1, j = 0; i < m; i++) {
        size_t bit = m >> 1;
        for (; j & bit; bit >>= 1)
            j ^= bit;
        j ^= bit;
        if (i < j) {
            double tr = d[2 * i], ti = d[2 * i + 1];
            d[2 * i] = d[2 * j];
            d[2 * i + 1] = d[2 * j + 1];
            d[2 * j] = tr;
            d[2 * j + 1] = ti;
        }
    }
    for (size_t len = 2; len <= m; len <<= 1) {
        double ang = -2 * QCX_PI / (double)len;
        for (size_t i = 0; i < m; i += len) {
            for (size_t k = 0; k < len / 2; k++) {
                /* Twiddles from sin/cos directly: exact to rounding, and the
                 * band method is not on the optimizers' hot path. */
                double wr = cos(ang * (double)k), wi = sin(ang * (double)k);
                double *a = d + 2 * (i + k), *b = d + 2 * (i + k + len / 2);
                double tr = b[0] * wr - b[1] * wi, ti = b[0] * wi + b[1] * wr;
                b[0] = a[0] - tr;
                b[1] = a[1] - ti;
                a[0] += tr;
                a[1] += ti;
            }
        }
    }
}

double qc_wk_bands_aw(const double *x, size_t n, double dt, double *work)
{
    size_t m = fft_size(n);
    memset(work, 0, 2 * m * sizeof *work);
    for (size_t k = 0; k < n; k++)
        work[2 * k] = x[k];
    fft(work, m);
    /* Parseval: mean square = sum_k |X_k|^2 / (m n); one-sided bins double. */
    double df = 1.0 / ((double)m * dt), sum = 0;
    double edge = pow(10.0, 1.0 / 20.0);
    for (int b = 0; b < QC_WK_BANDS; b++) {
        double fc = qc_wk_band_centre(b), lo = fc / edge, hi = fc * edge, p = 0;
        for (size_t k = (size_t)ceil(lo / df); k <= m / 2 && (double)k * df < hi; k++) {
            double re = work[2 * k], im = work[2 * k + 1];
            double w = (k == 0 || k == m / 2) ? 1.0 : 2.0;
            p += w * (re * re + im * im);
        }
        p /= (double)m * (double)n;
        sum += TABLE3_WK[b] * TABLE3_WK[b] * p;
    }
    return sqrt(sum);
}
