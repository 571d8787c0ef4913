/*
 * test_ride.c - the road-holding and ISO 2631-1 figures (core/ride.c and the
 * ride kernel of core/model.c), against closed forms and independent
 * computations:
 *   - hand-built records with closed forms: a sinusoidal tyre force
 *     (dtl = F / (sqrt 2 F_s), lift-off fraction 1/2 - asin(F_s / F) / pi)
 *     and a sinusoidal weighted acceleration over whole periods
 *     (vdv^4 = 3/8 A^4 T, crest = sqrt 2, mtvv = A / sqrt 2);
 *   - the ride kernel against the textbook Newmark loop's history (the tyre
 *     force from z1 and z1' and the road's own xi, xi'; MTVV by brute force
 *     over every window), on the paper's case, with tyre damping, with a
 *     sampled profile, and on a class E road at 25 m/s where a soft car
 *     leaves the road; aw and ws_max bit for bit those of the plain kernel;
 *   - the spectral tyre force against Gaussian elimination of the 3x3
 *     system, and against the time domain on a few-line road over 200 s;
 *   - the comfort bands and the health caution zone at their edges.
 */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ensemble.h"
#include "model.h"
#include "qctest.h"
#include "rng.h"
#include "ride.h"
#include "spectral.h"
#include "uq.h"

#define PI 3.14159265358979323846

static const double X0[QC_NX] = {730, 75, 175500, 2500, 100000, 1250, 30000};
/* The soft design (css 1500, kss 60000, cs1 500, ks1 22000). */
static const double XSOFT[QC_NX] = {730, 75, 175500, 1500, 60000, 500, 22000};

static void test_records(void)
{
    /* dt = 1 ms, 10 s: 10001 samples; a 2 Hz sine has whole periods in
     * samples 0..9999 and sample 10000 is 0 again. */
    size_t n = 10001;
    double dt = 1e-3, fs = 4000, F = 8000, A = 0.5;
    double *fd = malloc(n * sizeof *fd), *y = malloc(n * sizeof *y);
    for (size_t j = 0; j < n; j++) {
        double t = (double)j * dt;
        fd[j] = F * sin(2 * PI * 2 * t + 0.1);
        y[j] = A * sin(2 * PI * 2 * t);
    }
    qc_ride r;
    check(qc_ride_from_record(fd, y, n, dt, fs, &r) == 0, "record: computed");
    /* The mean square of a sampled sine over whole periods is exactly
     * A^2 / 2; the extra sample (n = 10000) adds 1/10001 of a sample's share. */
    double nn = (double)n, ms = F * F / 2 * 10000.0 / nn + fd[n - 1] * fd[n - 1] / nn;
    check_rel(r.v[QC_RIDE_DTL], sqrt(ms) / fs, 1e-12, "record: dtl = RMS(F_d)/F_s");
    check_rel(r.v[QC_RIDE_DTL_MAX], F / fs, 1e-6, "record: dtl_max = F/F_s");
    double lift = 0.5 - asin(fs / F) / PI;
    check_abs(r.v[QC_RIDE_LIFTOFF], lift, 2.0 / 500, "record: lift-off fraction of a sine");
    /* sum sin^4 over whole periods = 3/8 per sample. */
    check_rel(r.v[QC_RIDE_VDV], pow(3.0 / 8.0 * pow(A, 4) * 10.0, 0.25), 1e-9,
              "record: vdv^4 = 3/8 A^4 T");
    check_rel(r.v[QC_RIDE_CREST], A / (A / sqrt(2.0) * sqrt(10000.0 / nn)), 1e-9,
              "record: crest = max|y| / a_w = sqrt 2 (over the record's samples)");
    /* Every 1-s window holds two whole periods: mean square A^2 / 2. */
    check_rel(r.v[QC_RIDE_MTVV], A / sqrt(2.0), 1e-9, "record: mtvv of a steady sine = A/sqrt 2");
    /* A burst: 0.2 s of a 5 Hz sine in the middle of silence; the worst
     * window holds all of it: mtvv = sqrt(A^2/2 * 200 / 1000). */
    for (size_t j = 0; j < n; j++)
        y[j] = j >= 5000 && j < 5200 ? A * sin(2 * PI * 5 * (double)(j - 5000) * dt) : 0;
    qc_ride_from_record(fd, y, n, dt, fs, &r);
    check_rel(r.v[QC_RIDE_MTVV], sqrt(A * A / 2 * 0.2), 1e-9, "record: mtvv of a 0.2-s burst");
    check_rel(r.v[QC_RIDE_CREST], A / sqrt(A * A / 2 * 200 / nn), 1e-6,
              "record: crest of a burst (much larger than sqrt 2)");
    /* Shorter than tau: no window. */
    qc_ride_from_record(fd, y, 900, dt, fs, &r);
    check(isnan(r.v[QC_RIDE_MTVV]), "record: mtvv is NaN when T < tau");
    free(fd);
    free(y);
}

/* The figures from the textbook loop's history, independently of ride.c. */
static void oracle(const qc_model *m, const double *x, double *aw, double *ws, qc_ride *r)
{
    size_t n = (size_t)m->nsteps + 1;
    double *z1 = malloc(n * sizeof *z1), *v1 = malloc(n * sizeof *v1), *y = malloc(n * sizeof *y);
    qc_history h = {.z1 = z1, .zc_ddot_wk = y, .z1_dot = v1};
    qc_model_reference(m, x, aw, ws, &h);
    double fs = (m->m1 + x[QC_X_MS] + x[QC_X_MC]) * m->g;
    double f2 = 0, fpk = 0, lift = 0, y4 = 0, ypk = 0, sum2 = 0;
    for (size_t j = 0; j < n; j++) {
        double f = x[QC_X_KP1] * (m->road.xi[j] - z1[j]) + m->cp1 * (m->road.xidot[j] - v1[j]);
        f2 += f * f;
        fpk = fmax(fpk, fabs(f));
        lift += f < -fs;
        y4 += pow(y[j], 4);
        ypk = fmax(ypk, fabs(y[j]));
        sum2 += y[j] * y[j];
    }
    long W = lround(1.0 / m->dt);
    double best = -1;
    for (size_t e = (size_t)W; e < n; e++) {
        double s = 0;
        for (size_t j = e + 1 - (size_t)W; j <= e; j++)
            s += y[j] * y[j];
        best = fmax(best, s);
    }
    r->v[QC_RIDE_DTL] = sqrt(f2 / (double)n) / fs;
    r->v[QC_RIDE_DTL_MAX] = fpk / fs;
    r->v[QC_RIDE_LIFTOFF] = lift / (double)n;
    r->v[QC_RIDE_VDV] = pow(y4 * m->dt, 0.25);
    r->v[QC_RIDE_CREST] = ypk / sqrt(sum2 / (double)n);
    r->v[QC_RIDE_MTVV] = best >= 0 ? sqrt(best / (double)W) : NAN;
    free(z1);
    free(v1);
    free(y);
}

static void kernel_case(const char *label, const qc_job *job, const double *x, double want_lift)
{
    qc_model m;
    qc_error err;
    if (qc_model_init(&m, job, &err) != QC_OK) {
        check(0, "%s: model (%s)", label, err.message);
        return;
    }
    /* Three lanes: the design, a neighbour, and the design again (lanes are
     * independent). */
    double xs[3 * QC_NX];
    for (int l = 0; l < 3; l++)
        for (int i = 0; i < QC_NX; i++)
            xs[l * QC_NX + i] = x[i] * (l == 1 ? 1.03 : 1.0);
    double aw[3], ws[3], paw[3], pws[3];
    qc_ride r[3], o;
    double *work = malloc(qc_model_work_size_ride(&m) * sizeof *work);
    double *pwork = malloc((qc_model_work_size(&m) + 1) * sizeof *pwork);
    qc_model_simulate_batch_ride(&m, 3, xs, aw, ws, r, work);
    qc_model_simulate_batch(&m, 3, xs, paw, pws, pwork);
    check(memcmp(aw, paw, sizeof aw) == 0 && memcmp(ws, pws, sizeof ws) == 0,
          "%s: the ride kernel's aw and ws_max are the plain kernel's, bit for bit", label);
    double oaw, ows;
    oracle(&m, x, &oaw, &ows, &o);
    char buf[160];
    for (int i = 0; i < QC_RIDE_N; i++) {
        snprintf(buf, sizeof buf, "%s: %s against the textbook loop's history", label,
                 qc_ride_name(i));
        if (i == QC_RIDE_LIFTOFF)
            check_abs(r[0].v[i], o.v[i], 0.5 / (double)(m.nsteps + 1), buf);
        else
            check_rel(r[0].v[i], o.v[i], 1e-9, buf);
    }
    check(memcmp(&r[0], &r[2], sizeof r[0]) == 0, "%s: the same design in two lanes", label);
    if (want_lift >= 0)
        check(r[0].v[QC_RIDE_LIFTOFF] > want_lift, "%s: the wheel leaves the road (%.4f > %.3g)",
              label, r[0].v[QC_RIDE_LIFTOFF], want_lift);
    /* Through the threaded entry point. */
    double taw[3], tws[3];
    qc_ride tr[3];
    check(qc_model_simulate_ride(&m, NULL, 3, xs, taw, tws, tr) == QC_OK &&
              memcmp(tr, r, sizeof tr) == 0,
          "%s: qc_model_simulate_ride gives the batch's figures", label);
    free(work);
    free(pwork);
    qc_model_free(&m);
}

static void test_kernel(void)
{
    qc_job job;
    qc_job_defaults(&job);
    kernel_case("paper case", &job, X0, -1);
    job.model.cp1 = 300;
    kernel_case("tyre damping cp1 = 300", &job, X0, -1);
    qc_job_defaults(&job);
    job.weighting = QC_WEIGHTING_BANDS;
    kernel_case("weighting bands", &job, X0, -1);
    qc_job_defaults(&job);
    job.road.road_class = 'E';
    job.road.psd.gd_n0 = qc_road_class_gd('E');
    job.road.speed = 25;
    job.road.amplitude = QC_AMPLITUDE_ISO;
    kernel_case("class E, 25 m/s, soft design", &job, XSOFT, 0.01);
    /* A sampled profile: a 5 cm bump at 20 m/s. */
    qc_job_defaults(&job);
    double z[400];
    for (int i = 0; i < 400; i++)
        z[i] = i >= 100 && i < 110 ? 0.05 * sin(PI * (i - 100) / 10.0) : 0;
    job.road.profile.z = z;
    job.road.profile.n = 400;
    job.road.profile.dx = 0.25;
    kernel_case("profile: a bump", &job, X0, -1);
}

/* Z_1 by Gaussian elimination of (K - w^2 M + j w C) Z = [t, 0, 0]. */
static double complex z1_elim(const double *x, double m1, double cp1, double f)
{
    double w = 2 * PI * f;
    double M[3] = {m1, x[QC_X_MS], x[QC_X_MC]};
    double ks1 = x[QC_X_KS1], kss = x[QC_X_KSS], cs1 = x[QC_X_CS1], css = x[QC_X_CSS];
    double kp1 = x[QC_X_KP1];
    double K[3][3] = {{kp1 + ks1, -ks1, 0}, {-ks1, ks1 + kss, -kss}, {0, -kss, kss}};
    double C[3][3] = {{cp1 + cs1, -cs1, 0}, {-cs1, cs1 + css, -css}, {0, -css, css}};
    double complex A[3][4];
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            A[i][j] = K[i][j] + I * w * C[i][j] - (i == j ? w * w * M[i] : 0.0);
        A[i][3] = i == 0 ? kp1 + I * w * cp1 : 0.0;
    }
    for (int c = 0; c < 3; c++)
        for (int r = c + 1; r < 3; r++) {
            double complex q = A[r][c] / A[c][c];
            for (int j = c; j < 4; j++)
                A[r][j] -= q * A[c][j];
        }
    double complex Z[3];
    for (int i = 2; i >= 0; i--) {
        double complex s = A[i][3];
        for (int j = i + 1; j < 3; j++)
            s -= A[i][j] * Z[j];
        Z[i] = s / A[i][i];
    }
    return Z[0];
}

static void test_spectral(void)
{
    for (int c = 0; c < 2; c++) {
        double cp1 = c ? 400 : 0;
        for (double f = 0.3; f < 40; f *= 1.7) {
            double re, im;
            qc_ride_tyre_transfer(X0, 40, cp1, f, &re, &im);
            double complex want =
                (X0[QC_X_KP1] + I * 2 * PI * f * cp1) * (1 - z1_elim(X0, 40, cp1, f));
            char buf[96];
            snprintf(buf, sizeof buf, "tyre transfer at %.2f Hz, cp1 = %g", f, cp1);
            check_rel(hypot(re, im), cabs(want), 1e-10, buf);
        }
    }
    /* A few lines: the stationary RMS of F_d is sqrt(sum A^2/2 |F_d/xi|^2);
     * the time domain over 200 s gives it up to the start-up transient. */
    qc_job job;
    qc_job_defaults(&job);
    qc_road_line lines[3] = {{.n = 0.06, .amplitude = 0.01, .phase = 0.3},
                             {.n = 0.4, .amplitude = 0.002, .phase = 1.1},
                             {.n = 0.7, .amplitude = 0.001, .phase = 2.0}};
    job.road.lines = lines;
    job.road.nlines = 3;
    job.road.duration = 200;
    qc_spectral s;
    qc_model m;
    qc_error err;
    check(qc_spectral_init(&s, &job, &err) == QC_OK, "lines: spectral");
    check(qc_model_init(&m, &job, &err) == QC_OK, "lines: time domain");
    double aw, wm, wsd, var = 0, sfd;
    qc_spectral_batch(&s, 1, X0, &aw, &wm, &wsd, NULL);
    qc_ride sr, tr;
    check(qc_ride_spectral(&s, X0, aw, &sr, &sfd, NULL) == 0, "lines: spectral ride");
    for (int i = 0; i < 3; i++) {
        double re, im;
        qc_ride_tyre_transfer(X0, job.model.m1, 0, lines[i].n * job.road.speed, &re, &im);
        var += lines[i].amplitude * lines[i].amplitude / 2 * (re * re + im * im);
    }
    double fs = qc_ride_static_load(job.model.m1, job.model.g, X0);
    check_rel(sr.v[QC_RIDE_DTL], sqrt(var) / fs, 1e-12,
              "lines: spectral dtl = sqrt(sum A^2/2 |H|^2)/F_s");
    check_rel(sr.v[QC_RIDE_LIFTOFF], qc_normal_cdf(-1 / sr.v[QC_RIDE_DTL]), 1e-12,
              "lines: spectral liftoff = Phi(-1/dtl)");
    check_rel(sr.v[QC_RIDE_VDV], pow(3 * pow(aw, 4) * 200, 0.25), 1e-12,
              "lines: spectral vdv = (3 a_w^4 T)^(1/4)");
    check(isnan(sr.v[QC_RIDE_MTVV]), "lines: spectral mtvv is null");
    double taw, tws;
    double *work = malloc(qc_model_work_size_ride(&m) * sizeof *work);
    qc_model_simulate_batch_ride(&m, 1, X0, &taw, &tws, &tr, work);
    check_rel(tr.v[QC_RIDE_DTL], sr.v[QC_RIDE_DTL], 2e-3,
              "lines: time-domain dtl over 200 s = the spectral dtl");
    free(work);
    qc_model_free(&m);
    qc_spectral_free(&s);
}

/* Spectral against the time domain on synthesised roads: K = 8 roads of 60 s
 * (issue 20 measures 16 of 100 s; docs/ride.md has those numbers). The
 * sample RMS of a 60-s record scatters by ~1 % of dtl (the body mode's few
 * hundred cycles), so the mean of 8 roads is within ~0.4 %; 1.5 % is ~4
 * sigma. Lift-off: the soft car on class E at 25 m/s leaves the road ~3 % of
 * the time; the Gaussian Phi(-1/dtl) against the mean fraction within 10 %. */
static void spectral_vs_time(const char *label, char cls, double speed, const double *x,
                             double tol_lift)
{
    qc_job job;
    qc_job_defaults(&job);
    job.road.road_class = cls;
    job.road.psd.gd_n0 = qc_road_class_gd(cls);
    job.road.speed = speed;
    job.road.duration = 60;
    job.road.realisations = 8;
    qc_ensemble te, se;
    qc_error err;
    check(qc_ens_init(&te, &job, &err) == QC_OK, "%s: time ensemble", label);
    job.evaluation = QC_EVALUATION_SPECTRAL;
    check(qc_ens_init(&se, &job, &err) == QC_OK, "%s: spectral", label);
    double aw[8], ws[8], wsd[8];
    qc_ride tr[8], sr, t, s;
    check(qc_ens_all_ride(&te, NULL, 1, x, aw, ws, NULL, tr) == QC_OK, "%s: time ride", label);
    qc_ens_ride_point(&te, 1, tr, 0, &t);
    check(qc_ens_all_ride(&se, NULL, 1, x, aw, ws, wsd, &sr) == QC_OK, "%s: spectral ride", label);
    s = sr;
    char buf[128];
    snprintf(buf, sizeof buf, "%s: spectral dtl = the mean of 8 time-domain roads of 60 s", label);
    check_rel(s.v[QC_RIDE_DTL], t.v[QC_RIDE_DTL], 0.015, buf);
    if (tol_lift > 0) {
        snprintf(buf, sizeof buf, "%s: spectral liftoff = the roads' mean lift-off fraction",
                 label);
        check_rel(s.v[QC_RIDE_LIFTOFF], t.v[QC_RIDE_LIFTOFF], tol_lift, buf);
    }
    snprintf(buf, sizeof buf, "%s: spectral vdv within 5 %% of the roads' (Gaussian 4th moment)",
             label);
    check_rel(s.v[QC_RIDE_VDV], t.v[QC_RIDE_VDV], 0.05, buf);
    qc_ens_free(&te);
    qc_ens_free(&se);
}

static void test_iso(void)
{
    const char *l[2];
    check(qc_ride_comfort(0.2, l) == 1 && strcmp(l[0], "not uncomfortable") == 0, "comfort 0.2");
    check(qc_ride_comfort(0.315, l) == 1 && strcmp(l[0], "a little uncomfortable") == 0,
          "comfort 0.315 (lower edge inclusive)");
    check(qc_ride_comfort(0.55, l) == 2 && strcmp(l[0], "a little uncomfortable") == 0 &&
              strcmp(l[1], "fairly uncomfortable") == 0,
          "comfort 0.55: two overlapping bands");
    check(qc_ride_comfort(2.2, l) == 2 && strcmp(l[1], "extremely uncomfortable") == 0,
          "comfort 2.2");
    check(qc_ride_comfort(NAN, l) == 0, "comfort NaN");
    double lo, hi;
    check(strcmp(qc_ride_health(0.3, 8, &lo, &hi), "below") == 0 && lo == 0.43 && hi == 0.86,
          "health 8 h: 0.3 below [0.43, 0.86]");
    check(strcmp(qc_ride_health(0.6, 8, &lo, &hi), "within") == 0, "health 8 h: 0.6 within");
    check(strcmp(qc_ride_health(0.9, 8, &lo, &hi), "above") == 0, "health 8 h: 0.9 above");
    /* eq. B.1: a_w T^(1/2) constant, so 2 h doubles the bounds. */
    check(strcmp(qc_ride_health(0.9, 2, &lo, &hi), "within") == 0 && fabs(lo - 0.86) < 1e-12 &&
              fabs(hi - 1.72) < 1e-12,
          "health 2 h: bounds x2 (eq. B.1)");
    check(qc_ride_health(0.5, 0, &lo, &hi) == NULL && qc_ride_health(0.5, 25, &lo, &hi) == NULL,
          "health: hours outside (0, 24]");
    check(qc_ride_index("mtvv") == QC_RIDE_MTVV && qc_ride_index("ws") == -1, "names");
}

/* The finite-record spread (qc_ride_ms_variance) against brute force: the
 * mean square over T of F = sum_i sqrt(2 p_i) cos(w_i t + phi_i) for 1500
 * draws of the phases, integrated by the midpoint rule on 2000 steps (the
 * highest line has 25 steps a period: the quadrature error is far below
 * the sampling one). The sample variance of 1500 draws has a relative
 * standard error of about 3.7 % (M is near Gaussian); the neglected
 * sum-frequency terms are below 0.3 % here (w T >= 60); 12 % is 3 sigma.
 * Equally spaced lines (the kernel table) and unequal ones (each pair's
 * kernel, the tail at the local spacing). */
static void ms_variance_case(const char *label, int uneven)
{
    enum { L = 24, DRAWS = 1500, STEPS = 2000 };
    qc_job job;
    qc_job_defaults(&job);
    qc_road_line lines[L];
    double p[L];
    for (int i = 0; i < L; i++) {
        double n = 0.5 + 0.013 * i + (uneven ? 0.004 * sin(1.7 * i) : 0);
        lines[i] = (qc_road_line){.n = n, .amplitude = 0.01, .phase = 0};
        p[i] = 1.0 + 0.8 * cos(0.9 * i) + (i == 7 ? 3 : 0);
    }
    job.road.lines = lines;
    job.road.nlines = L;
    job.road.speed = 20;
    job.road.duration = 5;
    qc_spectral s;
    qc_error err;
    check(qc_spectral_init(&s, &job, &err) == QC_OK, "%s: spectral lines", label);
    check(uneven ? s.dw == 0 : s.dw > 0, "%s: %s kernel", label, uneven ? "pairwise" : "table");
    double want = qc_ride_ms_variance(&s, p);
    qc_rng r;
    qc_rng_seed(&r, 20);
    double T = job.road.duration, h = T / STEPS, sum = 0, sum2 = 0;
    for (int k = 0; k < DRAWS; k++) {
        double phi[L], m = 0;
        for (int i = 0; i < L; i++)
            phi[i] = 2 * PI * qc_rng_uniform(&r);
        for (int q = 0; q < STEPS; q++) {
            double t = (q + 0.5) * h, f = 0;
            for (int i = 0; i < L; i++)
                f += sqrt(2 * p[i]) * cos(s.om[i] * t + phi[i]);
            m += f * f;
        }
        m /= STEPS;
        sum += m;
        sum2 += m * m;
    }
    double mean = sum / DRAWS, var = (sum2 - DRAWS * mean * mean) / (DRAWS - 1), total = 0;
    for (int i = 0; i < L; i++)
        total += p[i];
    char buf[128];
    snprintf(buf, sizeof buf, "%s: E[M] = sum p_i", label);
    check_rel(mean, total, 0.02, buf);
    snprintf(buf, sizeof buf, "%s: Var[M] = the phases' variance of the mean square", label);
    check_rel(want, var, 0.12, buf);
    qc_spectral_free(&s);
}

/* The road spread of the spectral dtl against 64 time-domain roads of 5 s
 * (class C, 20 m/s, the nominal design at its mean parameters): the std of
 * their dtl. 64 roads give it to about 9 % (one sigma), so 25 %. Measured:
 * 0.00703 spectral, 0.00710 over 48 roads of qcar eval, and with the
 * parameters' spread 0.00781 against 0.00793 over 10,000 fresh-road
 * samples (docs/ride.md). */
static void test_record_spread(void)
{
    qc_job job;
    qc_job_defaults(&job);
    job.road.realisations = 64;
    qc_ensemble te, se;
    qc_error err;
    check(qc_ens_init(&te, &job, &err) == QC_OK, "record: 64 roads");
    job.evaluation = QC_EVALUATION_SPECTRAL;
    check(qc_ens_init(&se, &job, &err) == QC_OK, "record: spectral");
    double aw[64], ws[64];
    qc_ride tr[64];
    check(qc_ens_all_ride(&te, NULL, 1, X0, aw, ws, NULL, tr) == QC_OK, "record: time ride");
    double m = 0, q = 0;
    for (int k = 0; k < 64; k++)
        m += tr[k].v[QC_RIDE_DTL] / 64;
    for (int k = 0; k < 64; k++)
        q += (tr[k].v[QC_RIDE_DTL] - m) * (tr[k].v[QC_RIDE_DTL] - m) / 63;
    check(qc_ens_ride_road_sd(&se, X0, QC_RIDE_DTL) == 0, "record: stationary by default");
    qc_ens_free(&se);
    job.ride_spread = 1;
    check(qc_ens_init(&se, &job, &err) == QC_OK, "record: spectral, ride_spread record");
    double sd = qc_ens_ride_road_sd(&se, X0, QC_RIDE_DTL);
    check_rel(sd, sqrt(q), 0.25, "record: spectral dtl road spread = the std over 64 roads of 5 s");
    check(qc_ens_ride_road_sd(&se, X0, QC_RIDE_VDV) == 0, "record: no model for vdv's spread");
    qc_ens_free(&te);
    qc_ens_free(&se);
}

int main(void)
{
    test_records();
    test_kernel();
    test_spectral();
    spectral_vs_time("class C, 20 m/s, nominal", 'C', 20, X0, 0);
    spectral_vs_time("class E, 25 m/s, soft", 'E', 25, XSOFT, 0.10);
    test_iso();
    ms_variance_case("equal spacing", 0);
    ms_variance_case("unequal spacing", 1);
    test_record_spread();
    return check_summary("test_ride");
}
