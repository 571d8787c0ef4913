/*
 * spectral.c - the stationary evaluation: line setup, the batched kernel,
 * the peak-factor model (see spectral.h for the formulation).
 *
 * Kernel layout. QC_SPECTRAL_BATCH designs are one GCC vector of eight
 * doubles per quantity (lanes = designs); the line loop is the outer loop and
 * its per-line constants are scalars broadcast to every lane. Each line is
 * independent work (only the four sums carry over), so the out-of-order core
 * overlaps consecutive lines by itself. Compiled three times on x86-64
 * (baseline, x86-64-v3, x86-64-v4) like the time-domain kernel.
 */
#include "spectral.h"

#include <complex.h>
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "qcx.h"
#include "road.h"
#include "uq.h"
#include "wk.h"

#define EULER_GAMMA 0.57721566490153286

/* |W|^2 of a line at f Hz: the analogue filter, or the Table 3 factor of
 * its one-third-octave band (the band edges of qc_wk_bands_aw). */
static double weight2(qc_weighting how, double f)
{
    if (how == QC_WEIGHTING_FILTER) {
        double w = qc_wk_analog_magnitude(f);
        return w * w;
    }
    double edge = pow(10.0, 1.0 / 20.0);
    for (int b = 0; b < QC_WK_BANDS; b++) {
        double fc = qc_wk_band_centre(b);
        if (f >= fc / edge && f < fc * edge)
            return qc_wk_band_factor(b) * qc_wk_band_factor(b);
    }
    return 0.0;
}

double qc_spectral_sinc2(double x)
{
    if (fabs(x) < 1e-8)
        return 1.0;
    double q = sin(x) / x;
    return q * q;
}

/* The kernel table of qc_ride_ms_variance when the lines are equally spaced
 * and in order (the synthesised ISO 8608 lines are; explicit lines may not
 * be): spacing within 1e-9 of the first one. */
static void finite_record_kernel(qc_spectral *s)
{
    s->dw = 0;
    size_t n = s->nlines;
    if (n < 2)
        return;
    double dw = s->om[1] - s->om[0];
    if (!(dw > 0))
        return;
    for (size_t i = 1; i + 1 < n; i++)
        if (fabs(s->om[i + 1] - s->om[i] - dw) > 1e-9 * dw)
            return;
    s->dw = dw;
    double a = 0.5 * dw * s->duration;
    s->kern[0] = 1.0;
    for (int d = 1; d <= QC_SPECTRAL_KWIN; d++)
        s->kern[d] = qc_spectral_sinc2(d * a);
    double t = 0;
    for (size_t m = 0; m < n; m++) {
        if (m > QC_SPECTRAL_KWIN)
            t += qc_spectral_sinc2((double)m * a);
        s->ktail[m] = t;
    }
}

int qc_spectral_init(qc_spectral *s, const qc_job *job, qc_error *err)
{
    memset(s, 0, sizeof *s);
    const qc_road_spec *r = &job->road;
    if (r->profile.z)
        return qc_fail(err, QC_EINVAL, "/evaluation",
                       "\"spectral\" needs the road's spectral lines: a sampled road.profile has "
                       "none (use \"time\")");
    size_t m = r->lines ? r->nlines : (size_t)r->psd.lines;
    if (m < 1 || m > QC_MAX_LINES)
        return qc_fail(err, QC_ELIMIT, "/road/psd/lines", "lines must be 1..%d", QC_MAX_LINES);
    qc_road_line *lines = NULL;
    const qc_road_line *src = r->lines;
    if (!src) {
        lines = malloc(m * sizeof *lines);
        if (!lines)
            return qc_fail(err, QC_ENOMEM, NULL, "no memory for the road lines");
        qc_road_synthesise(r, lines);
        src = lines;
    }
    s->om = malloc(7 * m * sizeof(double));
    if (!s->om) {
        free(lines);
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the spectral lines");
    }
    s->om2 = s->om + m;
    s->caw = s->om + 2 * m;
    s->c0 = s->om + 3 * m;
    s->c1 = s->om + 4 * m;
    s->c2 = s->om + 5 * m;
    s->ktail = s->om + 6 * m;
    size_t k = 0;
    for (size_t i = 0; i < m; i++) {
        double f = src[i].n * r->speed, w = 2 * QCX_PI * f,
               a2 = 0.5 * src[i].amplitude * src[i].amplitude;
        if (!(f > 0) || !(a2 > 0))
            continue; /* a line without power adds nothing */
        double w2 = w * w, w4 = w2 * w2;
        s->om[k] = w;
        s->om2[k] = w2;
        s->caw[k] = a2 * weight2(job->weighting, f) * w4;
        s->c0[k] = a2 * w4;
        s->c1[k] = a2 * w4 * w;
        s->c2[k] = a2 * w4 * w2;
        k++;
    }
    free(lines);
    s->nlines = k;
    s->duration = job->road.duration;
    finite_record_kernel(s);
    s->m1 = job->model.m1;
    s->cp1 = job->model.cp1;
    s->g = job->model.g;
    s->ws_reference = job->ws_reference;
    return QC_OK;
}

void qc_spectral_free(qc_spectral *s)
{
    free(s->om);
    memset(s, 0, sizeof *s);
}

static int valid_design(double m1, double cp1, const double *x)
{
    for (int i = 0; i < QC_NX; i++)
        if (!isfinite(x[i]))
            return 0;
    return m1 > 0 && x[QC_X_MS] > 0 && x[QC_X_MC] > 0 && x[QC_X_KP1] > 0 && x[QC_X_KSS] > 0 &&
           x[QC_X_KS1] > 0 && x[QC_X_CSS] >= 0 && x[QC_X_CS1] >= 0 && cp1 >= 0;
}

int qc_spectral_transfer(const double *x, double m1, double cp1, double f, double *seat_re,
                         double *seat_im, double *ws_re, double *ws_im)
{
    if (!valid_design(m1, cp1, x))
        return -1;
    double w = 2 * QCX_PI * f, w2 = w * w;
    double ms = x[QC_X_MS], mc = x[QC_X_MC];
    double complex a1 = x[QC_X_KS1] + I * w * x[QC_X_CS1];
    double complex a2 = x[QC_X_KSS] + I * w * x[QC_X_CSS];
    double complex t = x[QC_X_KP1] + I * w * cp1;
    double complex p = a2 - w2 * mc;
    double complex n = p * (a1 - w2 * ms) - w2 * mc * a2;
    double complex den = (t + a1 - w2 * m1) * n - a1 * a1 * p;
    double complex seat = -w2 * t * a1 * a2 / den;
    double complex ws = w2 * t * (p * ms + mc * a2) / den;
    *seat_re = creal(seat);
    *seat_im = cimag(seat);
    *ws_re = creal(ws);
    *ws_im = cimag(ws);
    return 0;
}

void qc_spectral_peak(double lam0, double lam1, double lam2, double duration, double s,
                      double *mean, double *std, qc_spectral_stats *st)
{
    double sigma = sqrt(lam0);
    double nu0 = lam0 > 0 ? sqrt(lam2 / lam0) / (2 * QCX_PI) : 0.0;
    double q = lam0 > 0 && lam2 > 0 ? 1.0 - lam1 * lam1 / (lam0 * lam2) : 0.0;
    double delta = q > 0 ? sqrt(q) : 0.0;
    /* The rate of independent excursions. Crossings of a high level come in
     * clumps, so fewer than nu_0 T of them are independent: for a narrow band
     * Der Kiureghian's equivalent rate (held at its delta = 0.1 value below,
     * where the fit ends); for the car's broad, low-frequency-dominated ws
     * (delta 0.7-0.85) the wheel-hop wiggles riding on each body-mode swing
     * cross in clumps the envelope does not see, and the mean frequency
     * nu_1 = lambda_1 / (2 pi lambda_0) is the rate that matches the time
     * domain (docs/trust.md, "The spectral evaluation"). The smaller of the two. */
    double dd = delta < 0.1 ? 0.1 : delta;
    double fac = dd < 0.69 ? 1.63 * pow(dd, 0.45) - 0.38 : 1.0;
    double nu1 = lam0 > 0 ? lam1 / (2 * QCX_PI * lam0) : 0.0;
    double nue = fac * nu0 < nu1 ? fac * nu0 : nu1;
    double ne = nue * duration;
    if (!(ne > QCX_E))
        ne = QCX_E; /* fewer than e independent excursions: the asymptotics floor */
    double L = 2 * log(ne), sl = sqrt(L);
    double m1 = sigma * (sl + EULER_GAMMA / sl);
    double s1 = sigma * (1.2 / sl - 5.4 / (13 + pow(L, 3.2)));
    double beta = s1 * sqrt(6.0) / QCX_PI;
    double u = m1 - EULER_GAMMA * beta, as = fabs(s);
    /* beta ln(2 cosh(s/beta)) = |s| + beta ln(1 + e^(-2|s|/beta)), stably. */
    double loc = beta > 0 ? u + as + beta * log1p(exp(-2 * as / beta)) : u + as;
    *mean = loc + EULER_GAMMA * beta;
    *std = s1;
    if (st) {
        st->sigma_ws = sigma;
        st->nu0 = nu0;
        st->delta = delta;
        st->nu_e = nue;
        st->offset = s;
        st->ws_mean = *mean;
        st->ws_std = *std;
    }
}

/* ---- the batched kernel ------------------------------------------------ */

#if defined(__clang__)
#pragma clang diagnostic ignored "-Wunknown-warning-option"
#pragma clang diagnostic ignored "-Wpsabi"
#elif defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

#define VL QC_SPECTRAL_BATCH
typedef double sv __attribute__((vector_size(VL * sizeof(double))));

typedef struct slanes {
    double m1[VL], ms[VL], mc[VL], kp1[VL], cp1[VL], ks1[VL], cs1[VL], kss[VL], css[VL];
} slanes;

static inline sv sload(const double *p)
{
    sv v;
    memcpy(&v, p, sizeof v);
    return v;
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(QCAR_NO_CLONES)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
void qcx_spectral_kernel(const qc_spectral *s, const slanes *L, double acc[4][VL]);

void qcx_spectral_kernel(const qc_spectral *s, const slanes *L, double acc[4][VL])
{
    const sv m1 = sload(L->m1), ms = sload(L->ms), mc = sload(L->mc), kp1 = sload(L->kp1);
    const sv cp1 = sload(L->cp1), ks1 = sload(L->ks1), cs1 = sload(L->cs1);
    const sv kss = sload(L->kss), css = sload(L->css);
    const sv msmc = ms + mc, kssm = kss * msmc, cssm = css * msmc, msxmc = ms * mc;
    sv aw = {0}, l0 = {0}, l1 = {0}, l2 = {0};
    const double *om = s->om, *om2 = s->om2, *caw = s->caw, *c0 = s->c0, *c1 = s->c1, *c2 = s->c2;
    for (size_t i = 0; i < s->nlines; i++) {
        const double w = om[i], w2 = om2[i];
        sv a1i = w * cs1, a2i = w * css, ti = w * cp1;
        sv pr = kss - w2 * mc;                       /* p = a2 - w^2 mc (imag a2i) */
        sv qr = ks1 - w2 * ms;                       /* a1 - w^2 ms (imag a1i) */
        sv nr = pr * qr - a2i * a1i - w2 * mc * kss; /* N = p q - w^2 mc a2 */
        sv ni = pr * a1i + a2i * qr - w2 * mc * a2i;
        sv rr = kp1 + ks1 - w2 * m1, ri = ti + a1i;          /* t + a1 - w^2 m1 */
        sv sr = ks1 * ks1 - a1i * a1i, si = 2.0 * ks1 * a1i; /* a1^2 */
        sv ur = sr * pr - si * a2i, ui = sr * a2i + si * pr; /* a1^2 p */
        sv dr = rr * nr - ri * ni - ur, di = rr * ni + ri * nr - ui;
        sv inv = 1.0 / (dr * dr + di * di);
        sv t2 = kp1 * kp1 + ti * ti;
        sv gr = kssm - w2 * msxmc, gi = w * cssm; /* p ms + mc a2 */
        sv hws = t2 * (gr * gr + gi * gi) * inv;
        sv haw = t2 * (ks1 * ks1 + a1i * a1i) * (kss * kss + a2i * a2i) * inv;
        aw += caw[i] * haw;
        l0 += c0[i] * hws;
        l1 += c1[i] * hws;
        l2 += c2[i] * hws;
    }
    memcpy(acc[0], &aw, sizeof aw);
    memcpy(acc[1], &l0, sizeof l0);
    memcpy(acc[2], &l1, sizeof l1);
    memcpy(acc[3], &l2, sizeof l2);
}

static void lane_set(slanes *L, int l, double m1, double cp1, const double *x)
{
    L->m1[l] = m1;
    L->cp1[l] = cp1;
    L->ms[l] = x[QC_X_MS];
    L->mc[l] = x[QC_X_MC];
    L->kp1[l] = x[QC_X_KP1];
    L->ks1[l] = x[QC_X_KS1];
    L->cs1[l] = x[QC_X_CS1];
    L->kss[l] = x[QC_X_KSS];
    L->css[l] = x[QC_X_CSS];
}

void qc_spectral_batch(const qc_spectral *s, size_t n, const double *x, double *aw, double *ws_mean,
                       double *ws_std, qc_spectral_stats *st)
{
    if (n == 0)
        return;
    if (n > VL)
        n = VL;
    slanes L;
    int bad[VL] = {0}, first_ok = -1;
    for (size_t l = 0; l < n; l++) {
        bad[l] = !valid_design(s->m1, s->cp1, x + l * QC_NX);
        if (!bad[l] && first_ok < 0)
            first_ok = (int)l;
    }
    for (size_t l = 0; l < VL; l++) {
        /* Padding and invalid lanes repeat a valid design (or the first). */
        size_t src = l < n && !bad[l] ? l : (size_t)(first_ok < 0 ? 0 : first_ok);
        lane_set(&L, (int)l, s->m1, s->cp1, x + src * QC_NX);
    }
    double acc[4][VL];
    if (first_ok >= 0)
        qcx_spectral_kernel(s, &L, acc);
    for (size_t l = 0; l < n; l++) {
        if (bad[l] || first_ok < 0) {
            aw[l] = ws_mean[l] = ws_std[l] = NAN;
            continue;
        }
        const double *xl = x + l * QC_NX;
        double off = s->ws_reference == QC_WS_EQUILIBRIUM
                         ? 0.0
                         : (xl[QC_X_MS] + xl[QC_X_MC]) * s->g / xl[QC_X_KS1];
        aw[l] = sqrt(acc[0][l]);
        qc_spectral_peak(acc[1][l], acc[2][l], acc[3][l], s->duration, off, &ws_mean[l], &ws_std[l],
                         st ? &st[l] : NULL);
        if (st)
            st[l].aw = aw[l];
    }
}

int qc_spectral_floor_duration(const qc_job *job, const double design[QC_NDESIGN], double *t_floor,
                               qc_error *err)
{
    *t_floor = 0;
    qc_spectral s;
    int rc = qc_spectral_init(&s, job, err);
    if (rc != QC_OK)
        return rc;
    double mu[QC_NX], sd[QC_NX], aw, wm, wsd;
    qc_uq_mean_std(job, design, mu, sd);
    qc_spectral_stats st;
    qc_spectral_batch(&s, 1, mu, &aw, &wm, &wsd, &st);
    if (isfinite(aw) && st.nu_e > 0)
        *t_floor = QCX_E / st.nu_e;
    qc_spectral_free(&s);
    return QC_OK;
}

int qc_spectral_wk_gap(const qc_job *job, double *max_rel, double *f_at, double *aw_rel,
                       qc_error *err)
{
    *max_rel = *f_at = *aw_rel = 0;
    if (job->weighting != QC_WEIGHTING_FILTER)
        return QC_OK;
    qc_spectral s;
    int rc = qc_spectral_init(&s, job, err);
    if (rc != QC_OK)
        return rc;
    double x[QC_NX] = {job->ms.mean,         job->mc.mean,         job->kp1.mean,
                       job->nominal[QC_CSS], job->nominal[QC_KSS], job->nominal[QC_CS1],
                       job->nominal[QC_KS1]};
    double aw_a, aw_d, wm, wsd;
    qc_spectral_batch(&s, 1, x, &aw_a, &wm, &wsd, NULL);
    qc_wk_filter dig;
    qc_wk_filter_init(&dig, job->model.dt);
    for (size_t i = 0; i < s.nlines; i++) {
        double f = s.om[i] / (2 * QCX_PI);
        double ha = qc_wk_analog_magnitude(f), hd = qc_wk_digital_magnitude(&dig, f, job->model.dt);
        double r = ha > 0 ? hd / ha : 1.0;
        if (fabs(r - 1) > *max_rel) {
            *max_rel = fabs(r - 1);
            *f_at = f;
        }
        s.caw[i] *= r * r;
    }
    qc_spectral_batch(&s, 1, x, &aw_d, &wm, &wsd, NULL);
    *aw_rel = aw_d / aw_a - 1;
    qc_spectral_free(&s);
    return QC_OK;
}

typedef struct spec_task {
    const qc_spectral *s;
    const qc_exec *exec;
    const double *x;
    double *aw, *wm, *wsd;
    atomic_int cancelled;
} spec_task;

static void spec_chunk(void *arg, size_t begin, size_t end)
{
    spec_task *t = arg;
    for (size_t b = begin; b < end; b += VL) {
        if (atomic_load(&t->cancelled) || qc_exec_cancelled(t->exec)) {
            atomic_store(&t->cancelled, 1);
            return;
        }
        size_t cnt = end - b < VL ? end - b : VL;
        qc_spectral_batch(t->s, cnt, t->x + b * QC_NX, t->aw + b, t->wm + b, t->wsd + b, NULL);
    }
}

int qc_spectral_evaluate(const qc_spectral *s, const qc_exec *exec, size_t n, const double *x,
                         double *aw, double *ws_mean, double *ws_std)
{
    spec_task t = {.s = s, .exec = exec, .x = x, .aw = aw, .wm = ws_mean, .wsd = ws_std};
    atomic_init(&t.cancelled, 0);
    size_t batches = (n + VL - 1) / VL;
    int threads = exec && exec->threads > 0 ? exec->threads : 1;
    size_t per = batches / ((size_t)threads * 4);
    if (per < 1)
        per = 1;
    if (per > 16)
        per = 16;
    qc_exec_run(exec, n, per * VL, spec_chunk, &t);
    return atomic_load(&t.cancelled) ? QC_ECANCELLED : QC_OK;
}
