/*
 * job.c - the paper's case as defaults, and ownership of the job's arrays.
 * Every default below is the paper's value (Table 1, section 3) read as
 * NUMERICS.md section 6 decides.
 */
#include "job.h"
#include "buf.h"
#include "constraints.h"
#include "objectives.h"
#include "qc_error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

double qc_road_class_gd(char c)
{
    /* ISO 8608 Table 1 geometric means, 16e-6 * 4^k for A..H. */
    if (c < 'A' || c > 'H')
        return 0.0;
    return 16e-6 * pow(4.0, (double)(c - 'A'));
}

void qc_job_defaults(qc_job *j)
{
    memset(j, 0, sizeof *j);
    strcpy(j->name, "");
    j->problem = QC_PROBLEM_SUSPENSION;
    j->dimensions = 0;

    const double lo[QC_NDESIGN] = {1000, 50000, 500, 10000};
    const double hi[QC_NDESIGN] = {4000, 150000, 2000, 40000};
    const double nominal[QC_NDESIGN] = {2500, 100000, 1250, 30000};
    for (int i = 0; i < QC_NDESIGN; i++) {
        j->bounds_lo[i] = lo[i];
        j->bounds_hi[i] = hi[i];
        j->nominal[i] = nominal[i];
        j->design_std[i] = 0.0;
    }
    j->cv = 0.04;
    j->ws_crit = 0.3;
    j->reliability = 0.90;
    j->ws_reference = QC_WS_UNLOADED;
    j->weighting = QC_WEIGHTING_FILTER;
    j->evaluation = QC_EVALUATION_TIME;
    j->seed = 1;

    j->road.duration = 5.0;
    j->road.seed = 1;
    j->road.amplitude = QC_AMPLITUDE_PAPER;
    j->road.realisations = 1;
    j->road.road_class = 'C';
    j->road.speed = 20.0;
    j->road.psd.gd_n0 = qc_road_class_gd('C');
    j->road.psd.gd_n0_set = 0;
    j->road.psd.n0 = 0.1;
    j->road.psd.w1 = 2.0;
    j->road.psd.w2 = 2.0;
    j->road.psd.n_min = 0.011;
    j->road.psd.n_max = 2.83;
    j->road.psd.lines = 1000;

    j->model.dt = 1e-3;
    j->model.m1 = 75.5;
    j->model.cp1 = 0.0;
    j->model.g = 9.81;

    j->ms = (qc_normal_spec){730.0, 37.5};
    j->mc = (qc_normal_spec){75.0, 6.25};
    j->kp1 = (qc_normal_spec){175500.0, 1250.0};
    j->taylor_step = 1e-3;
    j->uq.method = QC_UQ_TAYLOR;
    j->uq.k = 1.0;
    j->uq.kappa = 3.0 - QC_NX; /* offsets sqrt(3) sigma: the Gaussian's kurtosis per axis */

    j->robust = (qc_moqpso_spec){.particles = 40,
                                 .budget = 200460,
                                 .beta_min = 0.3,
                                 .beta_max = 1.3,
                                 .guide_perc = 0.15,
                                 .guide_prox = 0.30,
                                 .extreme_guide = 0.30,
                                 .mutation = 0.12,
                                 .cluster_tol = 1e-6,
                                 .archive = 100,
                                 .algorithm = QC_ALG_MOQPSO};
    j->deterministic = (qc_pso_spec){.particles = 100,
                                     .budget = 200460,
                                     .inertia = 0.9,
                                     .c1 = 2.01,
                                     .c2 = 2.01,
                                     .turbulence = 0.8,
                                     .turbulence_decay = 0.99,
                                     .tol = 1e-3,
                                     .tol_window = 50,
                                     .stall = 5};
    j->monte_carlo.samples = 10000;
    j->monte_carlo.sampling = QC_SAMPLING_LHS;
    j->monte_carlo.bins = 40;
    j->monte_carlo.roads = QC_ROADS_JOB;
    j->monte_carlo.road_pool = 256;
    j->verify.candidates = 0;
    j->verify.samples = 5000;
    j->verify.rounds = 1;
    j->objectives[0] = (qc_objective){QC_OUT_AW, QC_STAT_MEAN};
    j->objectives[1] = (qc_objective){QC_OUT_AW, QC_STAT_VARIANCE};
    j->exposure_hours = 8.0;
    j->utility_weights[0] = 0.5;
    j->utility_weights[1] = 0.5;
}

void qc_job_clear(qc_job *j)
{
    free(j->road.lines);
    j->road.lines = NULL;
    j->road.nlines = 0;
    free(j->road.profile.z);
    j->road.profile.z = NULL;
    j->road.profile.n = 0;
}

int qc_job_copy(qc_job *dst, const qc_job *src)
{
    *dst = *src;
    dst->road.lines = NULL;
    dst->road.profile.z = NULL;
    if (src->road.lines && src->road.nlines) {
        dst->road.lines = malloc(src->road.nlines * sizeof *dst->road.lines);
        if (!dst->road.lines)
            goto nomem;
        memcpy(dst->road.lines, src->road.lines, src->road.nlines * sizeof *dst->road.lines);
    }
    if (src->road.profile.z && src->road.profile.n) {
        dst->road.profile.z = malloc(src->road.profile.n * sizeof(double));
        if (!dst->road.profile.z)
            goto nomem;
        memcpy(dst->road.profile.z, src->road.profile.z, src->road.profile.n * sizeof(double));
    }
    return QC_OK;
nomem:
    free(dst->road.lines);
    dst->road.lines = NULL;
    dst->road.nlines = 0;
    dst->road.profile.n = 0;
    return QC_ENOMEM;
}

long qc_job_steps(const qc_job *j)
{
    if (!(j->model.dt > 0) || !(j->road.duration > 0))
        return 0;
    return lround(j->road.duration / j->model.dt);
}

int qc_job_nvars(const qc_job *j)
{
    switch (j->problem) {
    case QC_PROBLEM_SUSPENSION:
        return QC_NDESIGN;
    case QC_PROBLEM_ZDT1:
    case QC_PROBLEM_ZDT2:
    case QC_PROBLEM_ZDT3:
        return j->dimensions > 0 ? j->dimensions : 30;
    case QC_PROBLEM_ZDT4:
    case QC_PROBLEM_ZDT6:
        return j->dimensions > 0 ? j->dimensions : 10;
    }
    return 0;
}

uint64_t qc_job_hash(const qc_job *j)
{
    qc_buf b;
    qc_buf_init(&b);
    qc_buf_put_i64(&b, j->problem);
    qc_buf_put_i64(&b, qc_job_nvars(j));
    qc_buf_put_f64s(&b, j->bounds_lo, QC_NDESIGN);
    qc_buf_put_f64s(&b, j->bounds_hi, QC_NDESIGN);
    qc_buf_put_f64s(&b, j->design_std, QC_NDESIGN);
    qc_buf_put_f64s(&b, j->nominal, QC_NDESIGN);
    const double sc[] = {j->cv,
                         j->ws_crit,
                         j->reliability,
                         j->road.duration,
                         j->road.speed,
                         j->road.psd.gd_n0,
                         j->road.psd.n0,
                         j->road.psd.w1,
                         j->road.psd.w2,
                         j->road.psd.n_min,
                         j->road.psd.n_max,
                         j->model.dt,
                         j->model.m1,
                         j->model.cp1,
                         j->model.g,
                         j->ms.mean,
                         j->ms.std,
                         j->mc.mean,
                         j->mc.std,
                         j->kp1.mean,
                         j->kp1.std,
                         j->taylor_step,
                         j->utility_weights[0],
                         j->utility_weights[1],
                         (double)j->utility_normalise};
    qc_buf_put_f64s(&b, sc, sizeof sc / sizeof sc[0]);
    const int64_t ints[] = {j->ws_reference,          j->weighting,
                            (int64_t)j->seed,         (int64_t)j->road.seed,
                            j->road.amplitude,        j->road.psd.lines,
                            j->monte_carlo.samples,   j->monte_carlo.sampling,
                            j->monte_carlo.bins,      j->monte_carlo.roads,
                            j->monte_carlo.road_pool, j->verify.candidates,
                            j->verify.samples,        j->verify.rounds};
    for (size_t i = 0; i < sizeof ints / sizeof ints[0]; i++)
        qc_buf_put_i64(&b, ints[i]);
    /* The evaluation mode, the moment method and the extra outputs. */
    const double uq[] = {j->uq.k, j->uq.kappa};
    qc_buf_put_f64s(&b, uq, sizeof uq / sizeof uq[0]);
    const int64_t modes[] = {j->evaluation, j->road.realisations, j->uq.method, j->outputs.response,
                             j->outputs.second_order};
    for (size_t i = 0; i < sizeof modes / sizeof modes[0]; i++)
        qc_buf_put_i64(&b, modes[i]);
    qc_buf_put(&b, &j->robust, sizeof j->robust);
    /* In the bytes above too; named here so that it survives a change of the
     * struct's layout. */
    qc_buf_put_i64(&b, j->robust.algorithm);
    qc_buf_put(&b, &j->deterministic, sizeof j->deterministic);
    if (j->road.lines)
        qc_buf_put(&b, j->road.lines, j->road.nlines * sizeof *j->road.lines);
    if (j->road.profile.z) {
        qc_buf_put_f64(&b, j->road.profile.dx);
        qc_buf_put_f64s(&b, j->road.profile.z, j->road.profile.n);
    }
    /* Appended only when set, so that every other job keeps its hash (and
     * its checkpoints stay valid across the upgrade). */
    if (j->outputs.ride)
        qc_buf_put_i64(&b, 1);
    /* Ride figures on fresh roads have Monte Carlo samples (and so another
     * checkpoint layout) since the road pool got the ride kernel: older
     * checkpoints of such jobs must not be resumed. */
    if (j->monte_carlo.roads == QC_ROADS_FRESH && (j->outputs.ride || qc_ride_needed(j)))
        qc_buf_put_i64(&b, 2);
    for (int c = 0; c < j->ncons; c++) {
        qc_buf_put_i64(&b, j->cons[c].output);
        qc_buf_put_f64(&b, j->cons[c].max);
        qc_buf_put_f64(&b, j->cons[c].reliability);
    }
    if (!qc_obj_is_default(j))
        for (int o = 0; o < 2; o++) {
            qc_buf_put_i64(&b, 1000 + j->objectives[o].output);
            qc_buf_put_i64(&b, j->objectives[o].stat);
        }
    uint64_t h = b.failed ? 0 : qc_hash64(b.data, b.len);
    qc_buf_free(&b);
    return h;
}
