/*
 * test_importance.c - variance shares against closed forms: first-order
 * shares of a linear function are sigma_i^2 c_i^2 / sum (exact up to the
 * central difference's rounding), the regression shares of an exactly
 * linear output are b_i^2 var(x_i) / sum with the sample variances (the
 * least-squares fit is then exact), R^2 of a linear output plus independent
 * noise is its signal fraction, and at the paper's nominal design the two
 * methods agree (the model is nearly linear over a 4 % spread).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "evaluate.h"
#include "importance.h"
#include "job.h"
#include "qctest.h"
#include "rng.h"
#include "uq.h"

static const double MU[QC_NX] = {730, 75, 175500, 2500, 100000, 1250, 30000};
static const double SD[QC_NX] = {37.5, 6.25, 1250, 100, 4000, 50, 1200};
static const double C[QC_NX] = {0.3, -2.0, 1e-4, 5e-3, -1e-5, 7e-4, 2e-5};

static void test_first_order(void)
{
    double x[QC_TAYLOR_POINTS * QC_NX], g[QC_TAYLOR_POINTS], w[QC_TAYLOR_POINTS], h[QC_NX];
    qc_taylor_points(MU, 1e-3, x);
    qc_taylor_offsets(MU, 1e-3, h);
    for (int p = 0; p < QC_TAYLOR_POINTS; p++) {
        g[p] = 1.0;
        w[p] = 0.0;
        for (int i = 0; i < QC_NX; i++) {
            g[p] += C[i] * x[p * QC_NX + i];
            w[p] += (i == QC_X_KS1 ? 3e-5 : 0.0) * x[p * QC_NX + i];
        }
    }
    qc_importance imp;
    qc_importance_first_order(SD, h, g, w, &imp);
    double tot = 0, sum = 0;
    for (int i = 0; i < QC_NX; i++)
        tot += SD[i] * SD[i] * C[i] * C[i];
    int ok = 1;
    for (int i = 0; i < QC_NX; i++) {
        double want = SD[i] * SD[i] * C[i] * C[i] / tot;
        /* The difference quotient of a linear function is exact up to the
         * rounding of g (~1e-16 |g|) over 2h: 1e-8 relative is generous. */
        ok &= fabs(imp.aw[i] - want) <= 1e-8 * want + 1e-15;
        sum += imp.aw[i];
    }
    check(ok, "first-order shares of a linear function = sigma_i^2 c_i^2 / sum");
    check_abs(sum, 1.0, 1e-12, "first-order shares sum to 1");
    check_abs(imp.ws[QC_X_KS1], 1.0, 1e-12, "a function of ks1 alone: ks1 has the whole share");
    check(imp.ws[QC_X_MS] == 0.0, "... and the others none");

    /* A variable without spread, or not varied, has no share. */
    double sd2[QC_NX], h2[QC_NX];
    memcpy(sd2, SD, sizeof sd2);
    memcpy(h2, h, sizeof h2);
    sd2[QC_X_MS] = 0;
    h2[QC_X_MC] = 0;
    qc_importance_first_order(sd2, h2, g, w, &imp);
    check(imp.aw[QC_X_MS] == 0 && imp.aw[QC_X_MC] == 0, "sd = 0 or h = 0: share 0");
    sum = 0;
    for (int i = 0; i < QC_NX; i++)
        sum += imp.aw[i];
    check_abs(sum, 1.0, 1e-12, "the remaining shares still sum to 1");

    /* No spread at all: nothing to share. */
    double zero[QC_NX] = {0};
    qc_importance_first_order(zero, h, g, w, &imp);
    check(isnan(imp.aw[0]) && isnan(imp.ws[6]), "no variance: shares are NaN");

    /* Other offsets with the same layout (a sigma-sized step) give the same
     * shares for a linear function. */
    double xs[QC_TAYLOR_POINTS * QC_NX];
    for (int p = 0; p < QC_TAYLOR_POINTS; p++)
        memcpy(xs + p * QC_NX, MU, sizeof MU);
    for (int i = 0; i < QC_NX; i++) {
        xs[(1 + 2 * i) * QC_NX + i] += SD[i];
        xs[(2 + 2 * i) * QC_NX + i] -= SD[i];
    }
    for (int p = 0; p < QC_TAYLOR_POINTS; p++) {
        g[p] = 1.0;
        for (int i = 0; i < QC_NX; i++)
            g[p] += C[i] * xs[p * QC_NX + i];
    }
    qc_importance a2;
    qc_importance_first_order(SD, SD, g, w, &a2);
    ok = 1;
    for (int i = 0; i < QC_NX; i++) {
        double want = SD[i] * SD[i] * C[i] * C[i] / tot;
        ok &= fabs(a2.aw[i] - want) <= 1e-9 * want + 1e-15;
    }
    check(ok, "offsets h = sigma (another method's layout): same shares");
}

static double *lhs(size_t n, uint64_t seed)
{
    double *z = malloc(n * QC_NX * sizeof *z);
    qc_rng r;
    qc_rng_seed(&r, seed);
    qc_uq_sample(&r, QC_SAMPLING_LHS, n, QC_NX, z);
    return z;
}

static void test_src(void)
{
    const size_t n = 20000;
    double *z = lhs(n, 7), *y = malloc(n * sizeof *y), *e = malloc(n * sizeof *e);
    /* Exactly linear in x = mu + sd z. */
    for (size_t s = 0; s < n; s++) {
        y[s] = 2.0;
        for (int i = 0; i < QC_NX; i++)
            y[s] += C[i] * (MU[i] + SD[i] * z[s * QC_NX + i]);
    }
    qc_importance imp;
    double r2[2];
    qc_importance_src(z, SD, n, y, y, &imp, r2);
    /* Independent computation: for an exact linear output the fit recovers
     * b_i = c_i sd_i (in z), so SRC_i^2 = c_i^2 sd_i^2 var(z_i) / var(y) with
     * the sample variances. */
    double vz[QC_NX], tot = 0;
    for (int i = 0; i < QC_NX; i++) {
        double m = 0, q = 0;
        for (size_t s = 0; s < n; s++)
            m += z[s * QC_NX + i];
        m /= (double)n;
        for (size_t s = 0; s < n; s++)
            q += (z[s * QC_NX + i] - m) * (z[s * QC_NX + i] - m);
        vz[i] = q;
        tot += C[i] * C[i] * SD[i] * SD[i] * vz[i];
    }
    int ok = 1;
    double sum = 0;
    for (int i = 0; i < QC_NX; i++) {
        double want = C[i] * C[i] * SD[i] * SD[i] * vz[i] / tot;
        ok &= fabs(imp.aw[i] - want) <= 1e-9 * want + 1e-14;
        sum += imp.aw[i];
    }
    check(ok, "regression shares of an exactly linear output: c_i^2 sd_i^2 var(z_i) / sum");
    check_abs(sum, 1.0, 1e-12, "regression shares sum to 1");
    check_abs(r2[0], 1.0, 1e-9, "R^2 of an exactly linear output is 1");

    /* Plus independent noise of the same variance as the signal: R^2 is
     * 1/2 (standard error about 2 sqrt(R^2) (1 - R^2) / sqrt(n) = 0.005;
     * tolerance 4 of them), the shares stay those of the signal. */
    double vsig = 0;
    for (int i = 0; i < QC_NX; i++)
        vsig += C[i] * C[i] * SD[i] * SD[i];
    qc_rng r;
    qc_rng_seed(&r, 99);
    for (size_t s = 0; s < n; s++) {
        double u1 = qc_rng_uniform_pos(&r), u2 = qc_rng_uniform(&r);
        e[s] = y[s] + sqrt(vsig) * sqrt(-2 * log(u1)) * cos(2 * 3.141592653589793 * u2);
    }
    qc_importance_src(z, SD, n, e, y, &imp, r2);
    check_abs(r2[0], 0.5, 0.02, "R^2 of signal + equal noise ~ 1/2");
    double want_ms = C[0] * C[0] * SD[0] * SD[0] / vsig;
    check_abs(imp.aw[QC_X_MS], want_ms, 0.02, "the largest share survives the noise");

    /* A variable without spread gets exactly 0, and too few samples nothing. */
    double sd2[QC_NX];
    memcpy(sd2, SD, sizeof sd2);
    sd2[QC_X_KP1] = 0;
    qc_importance_src(z, sd2, n, y, y, &imp, r2);
    check(imp.aw[QC_X_KP1] == 0.0, "sd = 0: excluded from the fit, share 0");
    qc_importance_src(z, SD, 8, y, y, &imp, r2);
    check(isnan(imp.aw[0]) && isnan(r2[0]), "8 samples for 7 inputs + intercept: no shares");
    free(z);
    free(y);
    free(e);
}

/* The two methods on the real model: at cv = 4 % a_w and ws_max are close to
 * linear (R^2 ~ 0.998 on the paper's road), so the shares agree. Tolerance
 * 0.01 per share: the regression's sampling error at n = 10^4 is about
 * 2 SRC sqrt((1 - R^2) / n) < 1e-3, the rest is the mild non-linearity. */
static void test_model_agreement(void)
{
    qc_job job;
    qc_job_defaults(&job);
    qc_design_result d;
    qc_error err;
    int rc = qc_evaluate_design(&job, NULL, job.nominal, 1, 10000, &d, &err);
    check(rc == QC_OK && d.has_importance, "nominal design with Taylor and 10,000 samples");
    double worst = 0, sa = 0, sw = 0;
    for (int i = 0; i < QC_NX; i++) {
        worst = fmax(worst, fabs(d.importance.aw[i] - d.mc_importance.aw[i]));
        worst = fmax(worst, fabs(d.importance.ws[i] - d.mc_importance.ws[i]));
        sa += d.mc_importance.aw[i];
        sw += d.importance.ws[i];
    }
    check(worst < 0.01, "first-order and regression shares agree within 0.01 (worst %.4f)", worst);
    check_abs(sa, 1.0, 1e-12, "Monte Carlo shares sum to 1");
    check_abs(sw, 1.0, 1e-12, "first-order shares sum to 1");
    check(d.mc_r2[0] > 0.99 && d.mc_r2[1] > 0.99, "R^2 of the linear fits %.4f, %.4f", d.mc_r2[0],
          d.mc_r2[1]);
    check(d.importance.ws[QC_X_MS] > 0.4 && d.importance.ws[QC_X_KS1] > 0.3,
          "ws_max spread comes from ms and ks1 (static deflection): %.3f, %.3f",
          d.importance.ws[QC_X_MS], d.importance.ws[QC_X_KS1]);
}

int main(void)
{
    test_first_order();
    test_src();
    test_model_agreement();
    return check_summary("importance");
}
