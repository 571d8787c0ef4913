/*
 * road.c - ISO 8608 road synthesis and the time signals it feeds.
 *
 * Lines: z(x) = sum_i A_i sin(2 pi n_i x + phi_i), xi(t) = z(v t), and xi_dot
 * its analytic derivative. Evaluating 1000 lines at 5001 instants with sin()
 * costs ~10^7 calls, so each line is advanced by a rotation (complex
 * multiplication by e^{i theta}, theta = 2 pi n v dt) and re-anchored with an
 * exact sin/cos every ANCHOR steps; the drift between anchors stays at a few
 * hundred ulps of the amplitude, far below the 1e-6 the tests ask.
 *
 * Profile: z sampled every dx, linearly interpolated at x = v t_k; xi_dot by
 * central differences of the time signal (first differences at both ends),
 * as numpy.gradient does.
 */
#include "road.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "qcx.h"
#include "rng.h"

#define ANCHOR 256

double qc_road_psd(const qc_road_spec *s, double n)
{
    double w = n <= s->psd.n0 ? s->psd.w1 : s->psd.w2;
    return s->psd.gd_n0 * pow(n / s->psd.n0, -w);
}

void qc_road_synthesise(const qc_road_spec *s, qc_road_line *lines)
{
    qc_rng rng;
    qc_rng_seed(&rng, s->seed);
    int m = s->psd.lines;
    double dn = (s->psd.n_max - s->psd.n_min) / m;
    double k = s->amplitude == QC_AMPLITUDE_ISO ? 2.0 : 1.0;
    for (int i = 0; i < m; i++) {
        double n = s->psd.n_min + (i + 0.5) * dn;
        lines[i].n = n;
        lines[i].amplitude = sqrt(k * qc_road_psd(s, n) * dn);
        lines[i].phase = 2.0 * QCX_PI * qc_rng_uniform(&rng);
    }
}

uint64_t qc_road_seed(uint64_t road_seed, int k)
{
    if (k <= 0)
        return road_seed;
    qc_rng r;
    qc_rng_seed(&r, road_seed ^ UINT64_C(0x524f414453454544)); /* "ROADSEED" */
    uint64_t s = 0;
    for (int i = 0; i < k; i++)
        s = qc_rng_next(&r);
    return s;
}

/* Lines are advanced in blocks of LB side by side, so that the inner loop
 * over a block is independent work the compiler can vectorise. */
#define LB 8

/* QC_OK, or QC_ECANCELLED when exec's cancel callback fired (polled once per
 * block of LB lines; the sum is then incomplete). */
static int lines_to_signal(const qc_road_line *lines, size_t m, double v, double dt, long nsteps,
                           double *xi, double *xidot, const qc_exec *exec)
{
    long npts = nsteps + 1;
    memset(xi, 0, (size_t)npts * sizeof *xi);
    memset(xidot, 0, (size_t)npts * sizeof *xidot);
    for (size_t i0 = 0; i0 < m; i0 += LB) {
        if (qc_exec_cancelled(exec))
            return QC_ECANCELLED;
        double a[LB], aom[LB], om[LB], ph[LB], cr[LB], sr[LB], s[LB], c[LB];
        for (int l = 0; l < LB; l++) {
            size_t i = i0 + (size_t)l < m ? i0 + (size_t)l : m - 1;
            om[l] = 2.0 * QCX_PI * lines[i].n * v;
            a[l] = i0 + (size_t)l < m ? lines[i].amplitude : 0.0; /* padding lines add 0 */
            aom[l] = a[l] * om[l];
            ph[l] = lines[i].phase;
            cr[l] = cos(om[l] * dt);
            sr[l] = sin(om[l] * dt);
        }
        for (long k0 = 0; k0 < npts; k0 += ANCHOR) {
            for (int l = 0; l < LB; l++) {
                double arg = om[l] * (double)k0 * dt + ph[l];
                s[l] = sin(arg);
                c[l] = cos(arg);
            }
            long k1 = k0 + ANCHOR < npts ? k0 + ANCHOR : npts;
            for (long k = k0; k < k1; k++) {
                double zx = 0, zd = 0;
                for (int l = 0; l < LB; l++) {
                    zx += a[l] * s[l];
                    zd += aom[l] * c[l];
                    double s2 = s[l] * cr[l] + c[l] * sr[l];
                    c[l] = c[l] * cr[l] - s[l] * sr[l];
                    s[l] = s2;
                }
                xi[k] += zx;
                xidot[k] += zd;
            }
        }
    }
    return QC_OK;
}

static void profile_to_signal(const qc_road_spec *s, double dt, long nsteps, double *xi,
                              double *xidot)
{
    size_t n = s->profile.n;
    for (long k = 0; k <= nsteps; k++) {
        double x = s->speed * (double)k * dt / s->profile.dx;
        size_t j = (size_t)x;
        if (j >= n - 1)
            j = n - 2; /* validation guarantees coverage; guard the last cell */
        double f = x - (double)j;
        if (f > 1.0)
            f = 1.0;
        xi[k] = s->profile.z[j] * (1.0 - f) + s->profile.z[j + 1] * f;
    }
    if (nsteps == 0) {
        xidot[0] = 0;
        return;
    }
    xidot[0] = (xi[1] - xi[0]) / dt;
    xidot[nsteps] = (xi[nsteps] - xi[nsteps - 1]) / dt;
    for (long k = 1; k < nsteps; k++)
        xidot[k] = (xi[k + 1] - xi[k - 1]) / (2.0 * dt);
}

int qc_road_build(const qc_job *job, qc_road *road, qc_error *err)
{
    return qc_road_build_exec(job, NULL, road, err);
}

int qc_road_build_exec(const qc_job *job, const qc_exec *exec, qc_road *road, qc_error *err)
{
    const qc_road_spec *s = &job->road;
    memset(road, 0, sizeof *road);
    long nsteps = qc_job_steps(job);
    if (nsteps < 1)
        return qc_fail(err, QC_EINVAL, "/model/dt", "duration/dt must give at least one step");
    if (nsteps > QC_MAX_STEPS)
        return qc_fail(err, QC_ELIMIT, "/model/dt", "%ld time steps exceed the limit of %d", nsteps,
                       QC_MAX_STEPS);
    road->nsteps = nsteps;
    road->dt = job->model.dt;
    road->xi = malloc((size_t)(nsteps + 1) * sizeof(double));
    road->xidot = malloc((size_t)(nsteps + 1) * sizeof(double));
    if (!road->xi || !road->xidot) {
        qc_road_free(road);
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the road signal");
    }
    if (s->profile.z) {
        if (s->profile.n < 2 || !(s->profile.dx > 0)) {
            qc_road_free(road);
            return qc_fail(err, QC_EINVAL, "/road/profile", "a profile needs dx > 0 and 2 points");
        }
        profile_to_signal(s, road->dt, nsteps, road->xi, road->xidot);
    } else if (s->lines) {
        if (lines_to_signal(s->lines, s->nlines, s->speed, road->dt, nsteps, road->xi, road->xidot,
                            exec) != QC_OK) {
            qc_road_free(road);
            return qc_fail(err, QC_ECANCELLED, NULL, "cancelled while building the road");
        }
    } else {
        if (s->psd.lines < 1 || s->psd.lines > QC_MAX_LINES) {
            qc_road_free(road);
            return qc_fail(err, QC_ELIMIT, "/road/psd/lines", "lines must be 1..%d", QC_MAX_LINES);
        }
        qc_road_line *lines = malloc((size_t)s->psd.lines * sizeof *lines);
        if (!lines) {
            qc_road_free(road);
            return qc_fail(err, QC_ENOMEM, NULL, "no memory for the road lines");
        }
        qc_road_synthesise(s, lines);
        int rc = lines_to_signal(lines, (size_t)s->psd.lines, s->speed, road->dt, nsteps, road->xi,
                                 road->xidot, exec);
        free(lines);
        if (rc != QC_OK) {
            qc_road_free(road);
            return qc_fail(err, QC_ECANCELLED, NULL, "cancelled while building the road");
        }
    }
    for (long k = 0; k <= nsteps; k++) {
        if (!isfinite(road->xi[k]) || !isfinite(road->xidot[k])) {
            qc_road_free(road);
            return qc_fail(err, QC_ENUMERIC, "/road", "the road signal is not finite");
        }
    }
    return QC_OK;
}

void qc_road_free(qc_road *road)
{
    free(road->xi);
    free(road->xidot);
    road->xi = road->xidot = NULL;
    road->nsteps = 0;
}
