/*
 * pipeline.c - the robust-design run as a resumable state machine.
 *
 * DESIGN. The job's seed feeds one generator that draws three stream seeds
 * at creation: the robust optimizer (robust.algorithm: MOQPSO or NSGA-II,
 * core/mo.h), PSO and Monte Carlo each get their own stream, so a
 * phase's draws never depend on how many another phase made. Model
 * evaluations run through qc_model_simulate (parallel, no random draws), so
 * results do not depend on the thread count. A step is one optimizer
 * iteration or one Monte Carlo chunk; a cancelled step changes nothing
 * (the optimizers are told only after a complete evaluation, and Monte Carlo
 * progress advances only after a complete chunk).
 *
 * Checkpoint layout (native byte order, see buf.h): magic, version, the
 * job's hash, phase, counters, stream generator states, history, then the
 * phase's own state: the optimizer's blob (robust; qc_mo_save, which starts
 * with the algorithm's number), or the front, design A and
 * the verification's outcome, then the verification blob (verify), or the
 * PSO blob (deterministic), or B, the Taylor moments and points and the
 * Monte Carlo outputs done so far (monte_carlo). The Monte Carlo sample
 * matrix and the fresh-road pool are not stored: they are redrawn from
 * their stream seeds.
 *
 * Verification (robust.verify, core/verify.c) runs between the robust and
 * the deterministic phase and may replace the Taylor choice of A; the
 * validation (step_mc) then runs on its own samples and, with
 * monte_carlo.roads = "fresh", on its own pool of fresh roads
 * (core/roadpool.c), and finish() adds the importance factors and the
 * verdict (feasible, warnings).
 */
#include "pipeline.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "constraints.h"
#include "objectives.h"
#include "ensemble.h"
#include "mo.h"
#include "pareto.h"
#include "pso.h"
#include "ridetrack.h"
#include "rng.h"
#include "roadpool.h"
#include "scenario.h"
#include "uq.h"
#include "zdt.h"

#define CKPT_MAGIC UINT64_C(0x31544b5052414351) /* "QCARPKT1" */
#define CKPT_VERSION                                                                               \
    4 /* 2: qc_moments grew (second-order means, road part); 3: verify phase, Taylor outputs for   \
         importance; 4: the robust blob is qc_mo's (algorithm number first) */
#define MC_CHUNK 2048
#define NAUX     2 /* ws mean, ws std carried with each robust point */

struct qc_pipeline {
    qc_job job; /* own copy */
    const qc_exec *exec;
    int zdt, dim;
    qc_ensemble ens; /* how a point is evaluated (suspension only) */
    double z_r;
    uint64_t seed_mo, seed_pso, seed_mc;

    qc_phase phase;
    long sims, budget_total;
    /* Simulations used before the deterministic phase (the robust phase, and
     * the verification once it is done) and by the PSO, once finished. */
    long robust_sims, det_sims;

    qc_mo *mo; /* the robust optimizer (robust.algorithm) */
    qc_pso *pso;

    /* Evaluation buffers, sized for the larger swarm; aw and ws hold one
     * slot per road (qc_ens_slots), wsd the spectral road spread. */
    double *x, *aw, *ws, *wsd, *f, *viol, *aux;
    qc_ride *cride; /* their ride figures, when a constraint names one (constraints.h) */

    /* History of the robust phase. */
    qc_history_row *hist;
    size_t nhist, caphist;
    int hv_set;
    double hv_lo[2], hv_scale[2];

    /* The front, kept once the robust phase ends. */
    size_t nfront;
    double *front_x, *front_f, *front_viol, *front_aux;
    long a_index;
    double design[QC_NDESIGNS][QC_NDESIGN];
    double pso_f, pso_viol;
    long pso_iterations;
    int pso_converged;

    /* Verification (robust.verify): in progress, then its outcome. */
    qc_verify *verify;
    int has_verify;
    long taylor_index; /* the Taylor choice of A, before verification */
    qc_verify_result verify_res;

    /* Monte Carlo. */
    qc_roadpool *mc_pool; /* monte_carlo.roads = "fresh" */
    double taylor_aw[QC_NDESIGNS][QC_TAYLOR_POINTS], taylor_ws[QC_NDESIGNS][QC_TAYLOR_POINTS];
    qc_moments taylor[QC_NDESIGNS];
    double taylor_viol[QC_NDESIGNS];
    int mc_design; /* design in progress */
    long mc_done;  /* samples of that design done */
    double *mc_z;  /* samples x QC_NX standard normals */
    double *mc_aw[QC_NDESIGNS], *mc_ws[QC_NDESIGNS];

    qc_ridetrack ride; /* outputs.ride: the designs' ride figures (ridetrack.h) */
    qc_scenset *scen;  /* "scenarios": every point evaluated in each (scenario.h) */
    int have_result;
    qc_result res;
};

const char *qc_phase_name(qc_phase ph)
{
    switch (ph) {
    case QC_PHASE_ROBUST:
        return "robust";
    case QC_PHASE_DETERMINISTIC:
        return "deterministic";
    case QC_PHASE_MONTE_CARLO:
        return "monte_carlo";
    case QC_PHASE_DONE:
        return "done";
    case QC_PHASE_VERIFY:
        return "verify";
    }
    return "unknown";
}

/* ---- small helpers ------------------------------------------------------ */

static void *xcalloc(size_t n, size_t sz, int *fail)
{
    void *p = calloc(n ? n : 1, sz);
    if (!p)
        *fail = 1;
    return p;
}

/* Simulations one evaluation of one point costs (the budgets' unit). */
static long point_cost(const qc_pipeline *p)
{
    return p->zdt ? 1 : p->scen ? qc_scen_cost(p->scen) : qc_ens_cost(&p->ens);
}

static qc_mo_params mo_params(const qc_pipeline *p, double *lo, double *hi)
{
    if (p->zdt) {
        qc_zdt_bounds(p->job.problem, p->dim, lo, hi);
    } else {
        memcpy(lo, p->job.bounds_lo, sizeof(double) * QC_NDESIGN);
        memcpy(hi, p->job.bounds_hi, sizeof(double) * QC_NDESIGN);
    }
    qc_mo_params mp = {.dim = p->dim,
                       .lo = lo,
                       .hi = hi,
                       .spec = p->job.robust,
                       .cost = p->zdt ? 1 : QC_TAYLOR_POINTS * point_cost(p),
                       .naux = p->zdt ? 0 : NAUX};
    return mp;
}

static qc_pso_params pso_params(const qc_pipeline *p)
{
    qc_pso_params pp = {.dim = QC_NDESIGN,
                        .lo = p->job.bounds_lo,
                        .hi = p->job.bounds_hi,
                        .spec = p->job.deterministic,
                        .cost = point_cost(p)};
    return pp;
}

static void history_push(qc_pipeline *p, const qc_history_row *row)
{
    if (p->nhist == p->caphist) {
        size_t cap = p->caphist ? 2 * p->caphist : 64;
        qc_history_row *h = realloc(p->hist, cap * sizeof *h);
        if (!h)
            return; /* history is informative: drop a row rather than fail the run */
        p->hist = h;
        p->caphist = cap;
    }
    p->hist[p->nhist++] = *row;
}

static void record_history(qc_pipeline *p)
{
    size_t k = qc_mo_archive_size(p->mo);
    const double *f = qc_mo_archive_f(p->mo), *v = qc_mo_archive_viol(p->mo);
    qc_history_row row = {
        .iteration = qc_mo_iteration(p->mo), .simulations = p->sims, .front_size = (long)k};
    double ref[2];
    if (p->zdt) {
        const double lo[2] = {0, 0}, sc[2] = {1, 1};
        ref[0] = ref[1] = 1.0;
        row.hypervolume = qc_pareto_hypervolume_scaled(f, v, k, lo, sc, ref);
    } else {
        if (!p->hv_set) {
            int any;
            qc_pareto_feasible_range(f, v, k, p->hv_lo, p->hv_scale, &any);
            p->hv_set = any;
        }
        ref[0] = ref[1] = 1.1;
        row.hypervolume =
            p->hv_set ? qc_pareto_hypervolume_scaled(f, v, k, p->hv_lo, p->hv_scale, ref) : 0.0;
    }
    history_push(p, &row);
}

/* Simulate the uq points of n designs (n x 4) through the ensemble: the
 * points of design i are points 15 i .. 15 i + 14 of p->x, their outputs in
 * p->aw, p->ws, p->wsd (qc_ens_all layout over n x 15 points). */
static int uq_simulate(qc_pipeline *p, const double *designs, size_t n, qc_ride *ride,
                       qc_error *err)
{
    for (size_t i = 0; i < n; i++) {
        double mu[QC_NX], sd[QC_NX], h[QC_NX];
        qc_uq_mean_std(&p->job, designs + i * QC_NDESIGN, mu, sd);
        qc_uq_offsets(&p->job, mu, sd, h);
        qc_uq_points(mu, h, p->x + i * QC_TAYLOR_POINTS * QC_NX);
    }
    size_t ns = n * QC_TAYLOR_POINTS;
    int rc = qc_ens_all_ride(&p->ens, p->exec, ns, p->x, p->aw, p->ws, p->wsd, ride);
    if (rc != QC_OK)
        return qc_fail(err, rc, NULL, "%s", rc == QC_ECANCELLED ? "cancelled" : "simulation");
    p->sims += (long)ns * point_cost(p);
    return QC_OK;
}

/* The moments of design i of the last uq_simulate over n designs (and its
 * mean parameters and deviations). */
static void uq_moments(const qc_pipeline *p, const double design[QC_NDESIGN], size_t i, size_t n,
                       double mu[QC_NX], double sd[QC_NX], qc_moments *m)
{
    qc_uq_mean_std(&p->job, design, mu, sd);
    qc_ens_moments(&p->ens, &p->job, mu, sd, n * QC_TAYLOR_POINTS, p->aw, p->ws, p->wsd,
                   i * QC_TAYLOR_POINTS, m);
}

/* One design's moments and its deterministic values at the mean
 * parameters (the Monte Carlo phase's first step per design). */
static int design_moments(qc_pipeline *p, const double design[QC_NDESIGN], qc_moments *m,
                          qc_design_result *dr, qc_error *err)
{
    int rc = uq_simulate(p, design, 1, qc_ridetrack_points(&p->ride), err);
    if (rc != QC_OK)
        return rc;
    double mu[QC_NX], sd[QC_NX];
    uq_moments(p, design, 0, 1, mu, sd, m);
    qc_ens_point(&p->ens, QC_TAYLOR_POINTS, p->aw, p->ws, p->wsd, 0, &dr->aw, &dr->ws_max,
                 &dr->ws_max_std);
    return QC_OK;
}

/* Monte Carlo samples first .. first + cnt - 1 of a design at the points in
 * p->x (sample i on road i mod K, or a spectral road-spread draw). */
static int mc_simulate(qc_pipeline *p, long first, long cnt, double *aw, double *ws, qc_ride *ride,
                       qc_error *err)
{
    int rc = qc_ens_samples_ride(&p->ens, p->exec, first, (size_t)cnt, p->x, aw, ws, ride);
    if (rc != QC_OK)
        return qc_fail(err, rc, NULL, "%s", rc == QC_ECANCELLED ? "cancelled" : "simulation");
    return QC_OK;
}

/* Robust objectives of n designs (n x 4) -> f (n x 2), viol, aux. */
static int eval_robust(qc_pipeline *p, const double *designs, size_t n, qc_error *err)
{
    if (p->scen)
        return qc_scen_eval(p->scen, 0, designs, n, p->f, p->viol, p->aux, &p->sims, err);
    int rc = uq_simulate(p, designs, n, p->cride, err);
    if (rc != QC_OK)
        return rc;
    for (size_t i = 0; i < n; i++) {
        qc_moments m;
        double mu[QC_NX], sd[QC_NX];
        uq_moments(p, designs + i * QC_NDESIGN, i, n, mu, sd, &m);
        rc = qc_uq_moments_finite(&p->job, &m, designs + i * QC_NDESIGN, err);
        if (rc != QC_OK)
            return rc;
        qc_obj_values(&p->job, &p->ens, mu, sd, n * QC_TAYLOR_POINTS, p->cride,
                      i * QC_TAYLOR_POINTS, &m, p->f + 2 * i);
        p->viol[i] = qc_cons_robust_violation(&p->job, &p->ens, mu, sd, n * QC_TAYLOR_POINTS,
                                              p->cride, i * QC_TAYLOR_POINTS, &m, p->z_r);
        p->aux[NAUX * i] = m.ws_mean;
        p->aux[NAUX * i + 1] = m.ws_std;
    }
    return QC_OK;
}

/* ---- creation and teardown ---------------------------------------------- */

static int alloc_buffers(qc_pipeline *p)
{
    int fail = 0;
    size_t np = (size_t)p->job.robust.particles;
    size_t nd = (size_t)p->job.deterministic.particles;
    size_t nsim = np * QC_TAYLOR_POINTS > nd ? np * QC_TAYLOR_POINTS : nd;
    if (nsim < MC_CHUNK)
        nsim = MC_CHUNK;
    size_t nev = np > nd ? np : nd;
    size_t dim = (size_t)p->dim, slots = p->zdt ? 1 : qc_ens_slots(&p->ens);
    p->x = xcalloc(nsim * (QC_NX > dim ? QC_NX : dim), sizeof(double), &fail);
    p->aw = xcalloc(nsim * slots, sizeof(double), &fail);
    p->ws = xcalloc(nsim * slots, sizeof(double), &fail);
    p->wsd = xcalloc(nsim, sizeof(double), &fail);
    p->f = xcalloc(nev * 2, sizeof(double), &fail);
    p->viol = xcalloc(nev, sizeof(double), &fail);
    p->aux = xcalloc(nev * NAUX, sizeof(double), &fail);
    if (!p->zdt && qc_ride_needed(&p->job))
        p->cride = xcalloc(nsim * slots, sizeof *p->cride, &fail);
    return fail ? QC_ENOMEM : QC_OK;
}

static int alloc_mc(qc_pipeline *p)
{
    int fail = 0;
    size_t n = (size_t)p->job.monte_carlo.samples;
    p->mc_z = xcalloc(n * QC_NX, sizeof(double), &fail);
    for (int d = 0; d < QC_NDESIGNS; d++) {
        p->mc_aw[d] = xcalloc(n, sizeof(double), &fail);
        p->mc_ws[d] = xcalloc(n, sizeof(double), &fail);
    }
    qc_ridetrack_free(&p->ride);
    if (fail || qc_ridetrack_init(&p->ride, &p->job, p->zdt ? 1 : qc_ens_slots(&p->ens)) != QC_OK)
        return QC_ENOMEM;
    qc_rng r;
    qc_rng_seed(&r, p->seed_mc);
    return qc_uq_sample(&r, p->job.monte_carlo.sampling, n, QC_NX, p->mc_z);
}

static void result_free(qc_result *r)
{
    free(r->pareto_x);
    free(r->pareto_f);
    free(r->pareto_ws);
    free(r->pareto_viol);
    free(r->edges_aw);
    free(r->edges_ws);
    for (int d = 0; d < QC_NDESIGNS; d++) {
        free(r->designs[d].hist_aw);
        free(r->designs[d].hist_ws);
    }
    memset(r, 0, sizeof *r);
}

void qc_pipeline_free(qc_pipeline *p)
{
    if (!p)
        return;
    qc_mo_free(p->mo);
    qc_pso_free(p->pso);
    qc_ens_free(&p->ens);
    qc_ridetrack_free(&p->ride);
    qc_scen_free(p->scen);
    free(p->x);
    free(p->aw);
    free(p->ws);
    free(p->wsd);
    free(p->f);
    free(p->viol);
    free(p->aux);
    free(p->cride);
    free(p->hist);
    free(p->front_x);
    free(p->front_f);
    free(p->front_viol);
    free(p->front_aux);
    free(p->mc_z);
    for (int d = 0; d < QC_NDESIGNS; d++) {
        free(p->mc_aw[d]);
        free(p->mc_ws[d]);
    }
    qc_verify_free(p->verify);
    qc_roadpool_free(p->mc_pool);
    result_free(&p->res);
    qc_job_clear(&p->job);
    free(p);
}

/* The validation and verification settings, checked before any work (the
 * job spec checks them too, with the same limits), so that a job that cannot
 * finish fails at once rather than after its optimizers. */
static int check_validation(const qc_job *job, qc_error *err)
{
    if (job->verify.candidates < 0 || job->verify.candidates > QC_MAX_CANDIDATES)
        return qc_fail(err, QC_ELIMIT, "/robust/verify/candidates", "candidates must be 1..%d",
                       QC_MAX_CANDIDATES);
    if (job->verify.candidates > 0 &&
        (job->verify.rounds < 1 || job->verify.rounds > QC_MAX_CANDIDATES))
        return qc_fail(err, QC_ELIMIT, "/robust/verify/rounds", "rounds must be 1..%d",
                       QC_MAX_CANDIDATES);
    if (job->verify.candidates > 0 &&
        (job->verify.samples < 2 || job->verify.samples > QC_MAX_MC_SAMPLES))
        return qc_fail(err, QC_ELIMIT, "/robust/verify/samples", "samples must be 2..%d",
                       QC_MAX_MC_SAMPLES);
    if (job->monte_carlo.roads != QC_ROADS_FRESH)
        return QC_OK;
    if (job->road.profile.z)
        return qc_fail(err, QC_EINVAL, "/monte_carlo/roads",
                       "fresh roads need a synthesised road or road.lines: a sampled "
                       "road.profile has no spectrum to draw new realisations from");
    if (job->monte_carlo.road_pool < QC_MIN_ROAD_POOL ||
        job->monte_carlo.road_pool > QC_MAX_ROAD_POOL ||
        qc_roadpool_bytes(job, job->monte_carlo.road_pool) > QC_MAX_POOL_BYTES)
        return qc_fail(err, QC_ELIMIT, "/monte_carlo/road_pool",
                       "road_pool must be %d..%d and take at most %.0f MB", QC_MIN_ROAD_POOL,
                       QC_MAX_ROAD_POOL, QC_MAX_POOL_BYTES / 1e6);
    return QC_OK;
}

/* Everything but the optimizer objects; shared by create and load. */
static int pipeline_base(const qc_job *job, const qc_exec *exec, qc_pipeline **out, qc_error *err)
{
    *out = NULL;
    qc_pipeline *p = calloc(1, sizeof *p);
    if (!p)
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the pipeline");
    if (qc_job_copy(&p->job, job) != QC_OK) {
        free(p);
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the job");
    }
    p->exec = exec;
    p->zdt = job->problem != QC_PROBLEM_SUSPENSION;
    p->dim = qc_job_nvars(job);
    p->a_index = -1;
    if (p->dim < 1 || p->dim > QC_MAX_DIMENSIONS) {
        qc_pipeline_free(p);
        return qc_fail(err, QC_EINVAL, "/dimensions", "dimensions must be 1..%d",
                       QC_MAX_DIMENSIONS);
    }
    if (!p->zdt) {
        if (!(job->reliability >= 0.5 && job->reliability < 1)) {
            qc_pipeline_free(p);
            return qc_fail(err, QC_EINVAL, "/reliability", "must be in [0.5, 1)");
        }
        if (job->monte_carlo.samples < 2 || job->monte_carlo.samples > QC_MAX_MC_SAMPLES ||
            job->monte_carlo.bins < 1 || job->monte_carlo.bins > QC_MAX_BINS) {
            qc_pipeline_free(p);
            return qc_fail(err, QC_ELIMIT, "/monte_carlo", "samples 2..%d and bins 1..%d",
                           QC_MAX_MC_SAMPLES, QC_MAX_BINS);
        }
        p->z_r = qc_normal_ppf(job->reliability);
        int rc = check_validation(job, err);
        if (rc == QC_OK)
            rc = qc_ens_init_exec(&p->ens, &p->job, exec, err);
        if (rc == QC_OK && job->nscen > 0)
            rc = qc_scen_create(&p->job, exec, &p->scen, err);
        if (rc != QC_OK) {
            qc_pipeline_free(p);
            return rc;
        }
    }
    p->seed_mo = qc_rng_stream_seed(job->seed, QC_STREAM_ROBUST);
    p->seed_pso = qc_rng_stream_seed(job->seed, QC_STREAM_DETERMINISTIC);
    p->seed_mc = qc_rng_stream_seed(job->seed, QC_STREAM_MONTE_CARLO);
    if (alloc_buffers(p) != QC_OK) {
        qc_pipeline_free(p);
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the evaluation buffers");
    }
    *out = p;
    return QC_OK;
}

/* The planned total: what each optimizer will use (exact once it is done),
 * the verification's samples (at most qc_verify_planned before it starts,
 * then what it has run plus what it may still run), plus the Taylor and
 * Monte Carlo evaluations
 * of the three designs. */
static void plan_budget(qc_pipeline *p)
{
    long cost = point_cost(p);
    long det_plan = p->job.deterministic.budget / (p->job.deterministic.particles * cost) *
                    p->job.deterministic.particles * cost;
    int det_done = p->phase == QC_PHASE_MONTE_CARLO || p->phase == QC_PHASE_DONE;
    p->budget_total = p->mo ? qc_mo_budget_used_max(p->mo) : p->robust_sims;
    if (p->zdt)
        return;
    if (p->phase == QC_PHASE_ROBUST)
        p->budget_total += qc_verify_planned(&p->job) * (p->scen ? p->job.nscen : 1);
    else if (p->phase == QC_PHASE_VERIFY && (p->verify || p->scen))
        p->budget_total = p->sims + (p->scen ? qc_scen_verify_remaining(p->scen)
                                             : qc_verify_remaining(p->verify));
    if (p->pso)
        p->budget_total += qc_pso_budget_used_max(p->pso);
    else
        p->budget_total += det_done ? p->det_sims : det_plan;
    p->budget_total += QC_NDESIGNS * (QC_TAYLOR_POINTS * cost +
                                      p->job.monte_carlo.samples * (p->scen ? p->job.nscen : 1));
}

int qc_pipeline_create(const qc_job *job, const qc_exec *exec, qc_pipeline **out, qc_error *err)
{
    qc_pipeline *p;
    int rc = pipeline_base(job, exec, &p, err);
    if (rc != QC_OK)
        return rc;
    double lo[QC_MAX_DIMENSIONS], hi[QC_MAX_DIMENSIONS];
    qc_mo_params mp = mo_params(p, lo, hi);
    rc = qc_mo_create(&mp, p->seed_mo, &p->mo, err);
    if (rc != QC_OK) {
        qc_pipeline_free(p);
        return rc;
    }
    p->phase = QC_PHASE_ROBUST;
    plan_budget(p);
    *out = p;
    return QC_OK;
}

/* ---- phases --------------------------------------------------------------- */

/* The utility of each front member (lower is better): w1 f1 + w2 f2 on the
 * raw objectives (the paper's UF) or with each objective scaled to [0, 1]
 * over the feasible front; INFINITY for an infeasible member. *any: some
 * member is feasible. */
static void front_utilities(const qc_pipeline *p, double *u, int *any)
{
    size_t k = p->nfront;
    double lo[2] = {0, 0}, sc[2] = {1, 1};
    if (p->job.utility_normalise) {
        qc_pareto_feasible_range(p->front_f, p->front_viol, k, lo, sc, any);
    } else {
        double l2[2], s2[2];
        qc_pareto_feasible_range(p->front_f, p->front_viol, k, l2, s2, any);
    }
    for (size_t i = 0; i < k; i++)
        u[i] = p->front_viol[i] > 0
                   ? INFINITY
                   : p->job.utility_weights[0] * (p->front_f[2 * i] - lo[0]) / sc[0] +
                         p->job.utility_weights[1] * (p->front_f[2 * i + 1] - lo[1]) / sc[1];
}

/* Copy the archive out as the front, sorted by f1, and choose A. */
static int keep_front(qc_pipeline *p, qc_error *err)
{
    size_t k = qc_mo_archive_size(p->mo);
    const double *ax = qc_mo_archive_x(p->mo), *af = qc_mo_archive_f(p->mo);
    const double *av = qc_mo_archive_viol(p->mo), *aa = qc_mo_archive_aux(p->mo);
    int fail = 0;
    size_t dim = (size_t)p->dim;
    p->front_x = xcalloc(k * dim, sizeof(double), &fail);
    p->front_f = xcalloc(k * 2, sizeof(double), &fail);
    p->front_viol = xcalloc(k, sizeof(double), &fail);
    p->front_aux = xcalloc(k * NAUX, sizeof(double), &fail);
    size_t *order = xcalloc(k, sizeof(size_t), &fail);
    if (fail) {
        free(order);
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the front");
    }
    for (size_t i = 0; i < k; i++)
        order[i] = i;
    /* Insertion sort by (f1, f2): the archive holds at most a few hundred. */
    for (size_t i = 1; i < k; i++) {
        size_t t = order[i], j = i;
        while (j > 0 &&
               (af[2 * order[j - 1]] > af[2 * t] ||
                (af[2 * order[j - 1]] == af[2 * t] && af[2 * order[j - 1] + 1] > af[2 * t + 1]))) {
            order[j] = order[j - 1];
            j--;
        }
        order[j] = t;
    }
    for (size_t i = 0; i < k; i++) {
        size_t s = order[i];
        memcpy(p->front_x + i * dim, ax + s * dim, dim * sizeof(double));
        memcpy(p->front_f + 2 * i, af + 2 * s, 2 * sizeof(double));
        p->front_viol[i] = av[s];
        if (aa)
            memcpy(p->front_aux + NAUX * i, aa + NAUX * s, NAUX * sizeof(double));
    }
    free(order);
    p->nfront = k;

    if (p->zdt || k == 0)
        return QC_OK;
    /* A = argmin of the utility over the feasible front; with no feasible
     * point, the least violating one (and the result says so: finish()). */
    double *ut = xcalloc(k, sizeof(double), &fail);
    if (fail)
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the front");
    int any;
    front_utilities(p, ut, &any);
    long best = -1;
    double bu = INFINITY;
    for (size_t i = 0; i < k; i++) {
        double u = any ? ut[i] : p->front_viol[i];
        if (u < bu) {
            bu = u;
            best = (long)i;
        }
    }
    free(ut);
    p->a_index = best;
    memcpy(p->design[QC_DESIGN_ROBUST], p->front_x + (size_t)best * dim,
           QC_NDESIGN * sizeof(double));
    p->res.designs[QC_DESIGN_ROBUST].utility = bu;
    return QC_OK;
}

static int start_verify(qc_pipeline *p, qc_error *err);

static int step_robust(qc_pipeline *p, qc_error *err)
{
    size_t n;
    const double *x = qc_mo_ask(p->mo, &n);
    int rc;
    if (p->zdt) {
        if (qc_exec_cancelled(p->exec))
            return qc_fail(err, QC_ECANCELLED, NULL, "cancelled");
        for (size_t i = 0; i < n; i++) {
            qc_zdt_eval(p->job.problem, p->dim, x + i * (size_t)p->dim, p->f + 2 * i);
            p->viol[i] = 0;
        }
        p->sims += (long)n;
    } else {
        rc = eval_robust(p, x, n, err);
        if (rc != QC_OK)
            return rc;
    }
    rc = qc_mo_tell(p->mo, p->f, p->viol, p->zdt ? NULL : p->aux, err);
    if (rc != QC_CONTINUE && rc != QC_OK)
        return rc;
    record_history(p);
    if (rc == QC_CONTINUE)
        return QC_CONTINUE;
    rc = keep_front(p, err);
    if (rc != QC_OK)
        return rc;
    qc_mo_free(p->mo);
    p->mo = NULL;
    p->robust_sims = p->sims;
    if (p->zdt) {
        p->phase = QC_PHASE_DONE;
        return QC_OK;
    }
    return start_verify(p, err);
}

static int start_deterministic(qc_pipeline *p, qc_error *err)
{
    qc_pso_params pp = pso_params(p);
    int rc = qc_pso_create(&pp, p->seed_pso, &p->pso, err);
    if (rc != QC_OK)
        return rc;
    p->phase = QC_PHASE_DETERMINISTIC;
    plan_budget(p);
    return QC_CONTINUE;
}

/* After the front: verification when the job asks for it and the front has
 * feasible members, else straight to the deterministic phase. */
static int start_verify(qc_pipeline *p, qc_error *err)
{
    p->taylor_index = p->a_index;
    if (p->job.verify.candidates <= 0)
        return start_deterministic(p, err);
    p->has_verify = 1;
    memset(&p->verify_res, 0, sizeof p->verify_res);
    p->verify_res.chosen = -1;
    p->verify_res.samples = p->job.verify.samples;
    p->verify_res.target = 1.0 - p->job.reliability;
    size_t k = p->nfront;
    int fail = 0, any;
    double *ut = xcalloc(k, sizeof(double), &fail);
    long *idx = xcalloc(k, sizeof(long), &fail);
    qc_verify_candidate *cand = xcalloc(QC_MAX_CANDIDATES, sizeof *cand, &fail);
    if (fail) {
        free(ut);
        free(idx);
        free(cand);
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the verification");
    }
    front_utilities(p, ut, &any);
    /* Every round's candidates, best utility first (verify.c stops early). */
    long want = (long)p->job.verify.candidates * p->job.verify.rounds;
    if (want > QC_MAX_CANDIDATES)
        want = QC_MAX_CANDIDATES;
    size_t n = qc_verify_pick(ut, p->front_viol, k, (size_t)want, idx);
    for (size_t i = 0; i < n; i++) {
        size_t f = (size_t)idx[i];
        double wm = p->front_aux[NAUX * f], wsd = p->front_aux[NAUX * f + 1];
        cand[i].front_index = idx[i];
        memcpy(cand[i].design, p->front_x + f * QC_NDESIGN, sizeof cand[i].design);
        cand[i].utility = ut[f];
        cand[i].taylor_p_fail =
            wsd > 0 ? qc_normal_cdf((wm - p->job.ws_crit) / wsd) : (wm > p->job.ws_crit);
    }
    int rc = !n        ? QC_OK
             : p->scen ? qc_scen_verify_create(p->scen, cand, n, err)
                       : qc_verify_create(&p->job, &p->ens, cand, n, &p->verify, err);
    free(ut);
    free(idx);
    free(cand);
    if (rc != QC_OK)
        return rc;
    if (n == 0) /* no feasible candidate: nothing to verify (finish() warns) */
        return start_deterministic(p, err);
    p->phase = QC_PHASE_VERIFY;
    plan_budget(p);
    return QC_CONTINUE;
}

static int step_verify(qc_pipeline *p, qc_error *err)
{
    int rc = p->scen ? qc_scen_verify_step(p->scen, p->exec, &p->sims, &p->verify_res, err)
                     : qc_verify_step(p->verify, p->exec, &p->sims, err);
    if (rc != QC_OK)
        return rc;
    if (!p->scen)
        p->verify_res = *qc_verify_result_of(p->verify);
    const qc_verify_candidate *c = &p->verify_res.cand[p->verify_res.chosen];
    p->a_index = c->front_index;
    memcpy(p->design[QC_DESIGN_ROBUST], c->design, sizeof c->design);
    p->res.designs[QC_DESIGN_ROBUST].utility = c->utility;
    qc_verify_free(p->verify);
    p->verify = NULL;
    p->robust_sims = p->sims; /* from here on: robust + verification */
    return start_deterministic(p, err);
}

/* The deterministic objective of n designs (n x 4) -> p->f, p->viol. */
static int eval_mean(qc_pipeline *p, const double *x, size_t n, qc_error *err)
{
    if (p->scen)
        return qc_scen_eval(p->scen, 1, x, n, p->f, p->viol, NULL, &p->sims, err);
    for (size_t i = 0; i < n; i++) {
        double mu[QC_NX], sd[QC_NX];
        qc_uq_mean_std(&p->job, x + i * QC_NDESIGN, mu, sd);
        memcpy(p->x + i * QC_NX, mu, sizeof mu);
    }
    int rc = qc_ens_all_ride(&p->ens, p->exec, n, p->x, p->aw, p->ws, p->wsd, p->cride);
    if (rc != QC_OK)
        return qc_fail(err, rc, NULL, "%s", rc == QC_ECANCELLED ? "cancelled" : "simulation");
    for (size_t i = 0; i < n; i++) {
        /* B: a_w and ws_max at the mean parameters, averaged over the roads
         * (spectral: a_w and E[ws_max]); each constraint on that mean. */
        double aw, ws, ws_sd;
        qc_ride r;
        qc_ens_point(&p->ens, n, p->aw, p->ws, p->wsd, i, &aw, &ws, &ws_sd);
        if (p->cride)
            qc_ens_ride_point(&p->ens, n, p->cride, i, &r);
        if (!isfinite(aw) || !isfinite(ws))
            return qc_fail(err, QC_ENUMERIC, NULL, "a deterministic simulation is not finite");
        p->f[i] = aw;
        p->viol[i] = qc_cons_mean_violation(&p->job, aw, ws, p->cride ? &r : NULL);
    }
    p->sims += (long)n * point_cost(p);
    return QC_OK;
}

static int step_deterministic(qc_pipeline *p, qc_error *err)
{
    size_t n;
    const double *x = qc_pso_ask(p->pso, &n);
    int rc = eval_mean(p, x, n, err);
    if (rc != QC_OK)
        return rc;
    rc = qc_pso_tell(p->pso, p->f, p->viol, err);
    if (rc == QC_CONTINUE)
        return QC_CONTINUE;
    if (rc != QC_OK)
        return rc;
    const double *b = qc_pso_best(p->pso, &p->pso_f, &p->pso_viol);
    memcpy(p->design[QC_DESIGN_DETERMINISTIC], b, QC_NDESIGN * sizeof(double));
    p->pso_iterations = qc_pso_iteration(p->pso);
    p->pso_converged = qc_pso_converged(p->pso);
    qc_pso_free(p->pso);
    p->pso = NULL;
    memcpy(p->design[QC_DESIGN_REFERENCE], p->job.nominal, sizeof p->job.nominal);
    p->det_sims = p->sims - p->robust_sims;
    p->phase = QC_PHASE_MONTE_CARLO;
    plan_budget(p); /* the PSO may have stopped early: the plan shrinks */
    rc = alloc_mc(p);
    if (rc != QC_OK)
        return qc_fail(err, rc, NULL, "no memory for the Monte Carlo samples");
    p->mc_design = 0;
    p->mc_done = -1; /* -1: Taylor of this design not yet done */
    return p->scen ? qc_scen_start_mc(p->scen, p->design, err) : QC_CONTINUE;
}

static int finish(qc_pipeline *p, qc_error *err);

static int step_mc(qc_pipeline *p, qc_error *err)
{
    if (p->scen) { /* each scenario's own Monte Carlo of the three designs, in turn */
        int rc = qc_scen_step_mc(p->scen, &p->sims, err);
        return rc == QC_OK ? finish(p, err) : rc;
    }
    int d = p->mc_design;
    double mu[QC_NX], sd[QC_NX];
    qc_uq_mean_std(&p->job, p->design[d], mu, sd);
    if (p->mc_done < 0) {
        int rc = design_moments(p, p->design[d], &p->taylor[d], &p->res.designs[d], err);
        if (rc != QC_OK)
            return rc;
        qc_ridetrack_design(&p->ride, d, &p->ens, &p->job, mu, sd);
        p->taylor_viol[d] = qc_taylor_violation(&p->taylor[d], p->z_r, p->job.ws_crit);
        /* The Taylor points' outputs (averaged over the job's roads) for the
         * importance factors. */
        for (size_t k = 0; k < QC_TAYLOR_POINTS; k++) {
            double sdk;
            qc_ens_point(&p->ens, QC_TAYLOR_POINTS, p->aw, p->ws, p->wsd, k, &p->taylor_aw[d][k],
                         &p->taylor_ws[d][k], &sdk);
        }
        p->mc_done = 0;
        return QC_CONTINUE;
    }
    int fresh = p->job.monte_carlo.roads == QC_ROADS_FRESH;
    if (fresh && !p->mc_pool) {
        /* Fresh roads: the pool is built once (a step of its own, about a
         * second for 256 roads), from a stream no optimizer draws from, and
         * shared by the three designs: sample i runs on the same road for
         * each (qc_roadpool_road_of), as it takes the same parameters. */
        int rc = qc_roadpool_create(&p->job, p->job.monte_carlo.road_pool,
                                    qc_rng_stream_seed(p->job.seed, QC_STREAM_FRESH_ROADS), p->exec,
                                    &p->mc_pool, err);
        return rc == QC_OK ? QC_CONTINUE : rc;
    }
    long n = p->job.monte_carlo.samples;
    long cnt = n - p->mc_done < MC_CHUNK ? n - p->mc_done : MC_CHUNK;
    for (long i = 0; i < cnt; i++) {
        const double *z = p->mc_z + (size_t)(p->mc_done + i) * QC_NX;
        for (int j = 0; j < QC_NX; j++)
            p->x[(size_t)i * QC_NX + (size_t)j] = mu[j] + sd[j] * z[j];
    }
    int rc;
    if (fresh) {
        rc = qc_roadpool_simulate_ride(p->mc_pool, p->exec, (size_t)p->mc_done, (size_t)cnt, p->x,
                                       p->mc_aw[d] + p->mc_done, p->mc_ws[d] + p->mc_done,
                                       qc_ridetrack_samples(&p->ride, d, p->mc_done));
        if (rc != QC_OK)
            rc = qc_fail(err, rc, NULL, "%s", rc == QC_ECANCELLED ? "cancelled" : "simulation");
    } else {
        rc = mc_simulate(p, p->mc_done, cnt, p->mc_aw[d] + p->mc_done, p->mc_ws[d] + p->mc_done,
                         qc_ridetrack_samples(&p->ride, d, p->mc_done), err);
    }
    if (rc != QC_OK)
        return rc;
    for (long i = 0; i < cnt; i++) {
        if (!isfinite(p->mc_aw[d][p->mc_done + i]) || !isfinite(p->mc_ws[d][p->mc_done + i]))
            return qc_fail(err, QC_ENUMERIC, "/monte_carlo",
                           "a Monte Carlo sample of the %s design is not finite (a sampled "
                           "mass, stiffness or damping is not positive: lower the deviations)",
                           d == 0   ? "reference"
                           : d == 1 ? "robust"
                                    : "deterministic");
    }
    p->mc_done += cnt;
    p->sims += cnt;
    if (p->mc_done < n)
        return QC_CONTINUE;
    p->mc_design++;
    p->mc_done = -1;
    if (p->mc_design < QC_NDESIGNS)
        return QC_CONTINUE;
    qc_roadpool_free(p->mc_pool); /* done with it: the memory goes before the result */
    p->mc_pool = NULL;
    return finish(p, err);
}

/* The importance factors of design d: first-order from its Taylor points,
 * and from its Monte Carlo samples. */
static void importance_of(const qc_pipeline *p, int d, qc_design_result *dr)
{
    double mu[QC_NX], sd[QC_NX], h[QC_NX];
    qc_uq_mean_std(&p->job, p->design[d], mu, sd);
    qc_uq_offsets(&p->job, mu, sd, h);
    qc_importance_first_order(sd, h, p->taylor_aw[d], p->taylor_ws[d], &dr->importance);
    qc_importance_src(p->mc_z, sd, (size_t)p->job.monte_carlo.samples, p->mc_aw[d], p->mc_ws[d],
                      &dr->mc_importance, dr->mc_r2);
    dr->has_importance = 1;
}

/* Assemble the result document's numbers. */
static int finish(qc_pipeline *p, qc_error *err)
{
    qc_result *r = &p->res;
    int fail = 0;
    size_t dim = (size_t)p->dim, k = p->nfront;
    r->problem = p->job.problem;
    r->dim = p->dim;
    r->npareto = k;
    r->pareto_x = xcalloc(k * dim, sizeof(double), &fail);
    r->pareto_f = xcalloc(k * 2, sizeof(double), &fail);
    r->pareto_viol = xcalloc(k, sizeof(double), &fail);
    if (!p->zdt)
        r->pareto_ws = xcalloc(k * 2, sizeof(double), &fail);
    if (fail)
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the result");
    memcpy(r->pareto_x, p->front_x, k * dim * sizeof(double));
    memcpy(r->pareto_f, p->front_f, k * 2 * sizeof(double));
    memcpy(r->pareto_viol, p->front_viol, k * sizeof(double));
    if (r->pareto_ws)
        memcpy(r->pareto_ws, p->front_aux, k * 2 * sizeof(double));
    r->robust_index = p->a_index;
    r->hypervolume_ref[0] = r->hypervolume_ref[1] = p->zdt ? 1.0 : 1.1;
    r->igd = NAN;
    if (p->zdt) {
        const double lo[2] = {0, 0}, sc[2] = {1, 1};
        r->hypervolume =
            qc_pareto_hypervolume_scaled(p->front_f, p->front_viol, k, lo, sc, r->hypervolume_ref);
        double *tf = xcalloc(1000 * 2, sizeof(double), &fail);
        if (tf) {
            qc_zdt_front(p->job.problem, 1000, tf);
            r->igd = qc_pareto_igd(p->front_f, k, tf, 1000);
            free(tf);
        }
    } else {
        double lo[2], sc[2];
        int any;
        qc_pareto_feasible_range(p->front_f, p->front_viol, k, lo, sc, &any);
        r->hypervolume = any ? qc_pareto_hypervolume_scaled(p->front_f, p->front_viol, k, lo, sc,
                                                            r->hypervolume_ref)
                             : 0;
    }
    r->nhistory = p->nhist;
    r->history = p->hist;
    r->simulations = p->sims;

    if (p->scen) { /* the three designs from their scenarios' evaluations (scenario.h) */
        r->pso_iterations = p->pso_iterations;
        r->pso_converged = p->pso_converged;
        r->has_verify = p->has_verify;
        r->taylor_index = p->taylor_index;
        r->verify = p->verify_res;
        int rc = qc_scen_finish(p->scen, &p->job, p->front_viol, p->nfront, p->a_index, p->pso_viol,
                                r, err);
        if (rc != QC_OK)
            return rc;
    } else if (!p->zdt) {
        r->has_designs = 1;
        r->pso_iterations = p->pso_iterations;
        r->pso_converged = p->pso_converged;
        int bins = p->job.monte_carlo.bins;
        size_t n = (size_t)p->job.monte_carlo.samples;
        r->bins = bins;
        r->edges_aw = xcalloc((size_t)bins + 1, sizeof(double), &fail);
        r->edges_ws = xcalloc((size_t)bins + 1, sizeof(double), &fail);
        for (int d = 0; d < QC_NDESIGNS; d++) {
            r->designs[d].hist_aw = xcalloc((size_t)bins, sizeof(long), &fail);
            r->designs[d].hist_ws = xcalloc((size_t)bins, sizeof(long), &fail);
        }
        if (fail)
            return qc_fail(err, QC_ENOMEM, NULL, "no memory for the histograms");
        double alo = INFINITY, ahi = -INFINITY, wlo = INFINITY, whi = -INFINITY;
        for (int d = 0; d < QC_NDESIGNS; d++) {
            qc_design_result *dr = &r->designs[d];
            memcpy(dr->design, p->design[d], sizeof dr->design);
            dr->taylor = p->taylor[d];
            dr->violation = p->taylor_viol[d];
            qc_mc_stats_compute(p->mc_aw[d], p->mc_ws[d], n, p->job.ws_crit, &dr->mc);
            if (p->job.monte_carlo.roads == QC_ROADS_FRESH)
                qc_roadpool_cluster_ci(p->mc_ws[d], n, p->job.monte_carlo.road_pool, p->job.ws_crit,
                                       &dr->mc);
            alo = fmin(alo, dr->mc.aw_min);
            ahi = fmax(ahi, dr->mc.aw_max);
            wlo = fmin(wlo, dr->mc.ws_min);
            whi = fmax(whi, dr->mc.ws_max);
        }
        qc_hist_edges(alo, ahi, bins, r->edges_aw);
        qc_hist_edges(wlo, whi, bins, r->edges_ws);
        for (int d = 0; d < QC_NDESIGNS; d++) {
            qc_hist_count(p->mc_aw[d], n, r->edges_aw, bins, r->designs[d].hist_aw);
            qc_hist_count(p->mc_ws[d], n, r->edges_ws, bins, r->designs[d].hist_ws);
            importance_of(p, d, &r->designs[d]);
            double mu[QC_NX], sd[QC_NX];
            qc_uq_mean_std(&p->job, p->design[d], mu, sd);
            if (qc_ridetrack_result(&p->ride, d, p->mc_z, sd, &r->designs[d].ride) != QC_OK)
                return qc_fail(err, QC_ENOMEM, NULL, "no memory for the ride figures");
            qc_cons_design_result(
                &p->job, &p->taylor[d], p->ride.on ? &p->ride.res[d] : NULL, p->mc_aw[d],
                p->mc_ws[d], p->ride.on ? p->ride.mc[d] : NULL, n,
                p->job.monte_carlo.roads == QC_ROADS_FRESH ? p->job.monte_carlo.road_pool : 0,
                &r->designs[d].cons);
        }
        r->has_verify = p->has_verify;
        r->taylor_index = p->taylor_index;
        r->verify = p->verify_res;
        r->nwarnings = 0;
        qc_cons_verdict(&p->job, p->front_viol, p->nfront, p->a_index, p->has_verify,
                        &p->verify_res, p->pso_viol, r);
    } else {
        r->feasible = 1;
        r->nwarnings = 0;
    }
    p->phase = QC_PHASE_DONE;
    p->have_result = 1;
    return QC_OK;
}

int qc_pipeline_step(qc_pipeline *p, qc_error *err)
{
    switch (p->phase) {
    case QC_PHASE_ROBUST: {
        int rc = step_robust(p, err);
        if (rc == QC_OK && p->zdt)
            return finish(p, err);
        return rc;
    }
    case QC_PHASE_VERIFY:
        return step_verify(p, err);
    case QC_PHASE_DETERMINISTIC:
        return step_deterministic(p, err);
    case QC_PHASE_MONTE_CARLO:
        return step_mc(p, err);
    case QC_PHASE_DONE:
        return QC_OK;
    }
    return qc_fail(err, QC_EINVAL, NULL, "bad pipeline phase");
}

qc_progress qc_pipeline_progress(const qc_pipeline *p)
{
    qc_progress g = {.phase = p->phase, .simulations = p->sims, .budget = p->budget_total};
    g.fraction = p->phase == QC_PHASE_DONE
                     ? 1.0
                     : (p->budget_total > 0 ? (double)p->sims / (double)p->budget_total : 0);
    if (g.fraction > 1)
        g.fraction = 1;
    return g;
}

const qc_result *qc_pipeline_result(const qc_pipeline *p)
{
    return p->have_result ? &p->res : NULL;
}

/* ---- checkpoints ----------------------------------------------------------- */

static void put_blob(qc_buf *b, const qc_buf *blob)
{
    qc_buf_put_u64(b, blob->len);
    qc_buf_put(b, blob->data, blob->len);
}

/* What verification decided (or that it did not run), kept from the end of
 * the robust phase on. */
static void save_verify_outcome(const qc_pipeline *p, qc_buf *b)
{
    qc_buf_put_i64(b, p->has_verify);
    qc_buf_put_i64(b, p->taylor_index);
    const qc_verify_result *v = &p->verify_res;
    qc_buf_put_u64(b, v->ncand);
    qc_buf_put(b, v->cand, v->ncand * sizeof v->cand[0]);
    qc_buf_put_i64(b, v->chosen);
    qc_buf_put_i64(b, v->any_passed);
    qc_buf_put_i64(b, v->samples);
    qc_buf_put_f64(b, v->target);
}

static int load_verify_outcome(qc_pipeline *p, qc_reader *r)
{
    p->has_verify = (int)qc_reader_i64(r);
    p->taylor_index = qc_reader_i64(r);
    qc_verify_result *v = &p->verify_res;
    uint64_t n = qc_reader_u64(r);
    if (r->failed || n > QC_MAX_CANDIDATES)
        return -1;
    v->ncand = (size_t)n;
    qc_reader_get(r, v->cand, v->ncand * sizeof v->cand[0]);
    v->chosen = qc_reader_i64(r);
    v->any_passed = (int)qc_reader_i64(r);
    v->samples = qc_reader_i64(r);
    v->target = qc_reader_f64(r);
    if (r->failed || v->chosen < -1 || v->chosen >= (long)(n ? n : 1) ||
        p->taylor_index >= (long)p->nfront)
        return -1;
    return 0;
}

int qc_pipeline_save(const qc_pipeline *p, qc_buf *b)
{
    qc_buf_put_u64(b, CKPT_MAGIC);
    qc_buf_put_u64(b, CKPT_VERSION);
    qc_buf_put_u64(b, qc_job_hash(&p->job));
    qc_buf_put_i64(b, p->phase);
    qc_buf_put_i64(b, p->sims);
    qc_buf_put_i64(b, p->robust_sims);
    qc_buf_put_i64(b, p->det_sims);
    qc_buf_put_i64(b, p->hv_set);
    qc_buf_put_f64s(b, p->hv_lo, 2);
    qc_buf_put_f64s(b, p->hv_scale, 2);
    qc_buf_put_u64(b, p->nhist);
    qc_buf_put(b, p->hist, p->nhist * sizeof *p->hist);
    if (p->phase == QC_PHASE_ROBUST) {
        qc_buf blob;
        qc_buf_init(&blob);
        int rc = qc_mo_save(p->mo, &blob);
        put_blob(b, &blob);
        qc_buf_free(&blob);
        if (rc != QC_OK)
            return rc;
        return b->failed ? QC_ENOMEM : QC_OK;
    }
    size_t dim = (size_t)p->dim;
    qc_buf_put_u64(b, p->nfront);
    qc_buf_put_f64s(b, p->front_x, p->nfront * dim);
    qc_buf_put_f64s(b, p->front_f, p->nfront * 2);
    qc_buf_put_f64s(b, p->front_viol, p->nfront);
    qc_buf_put_f64s(b, p->front_aux, p->nfront * NAUX);
    qc_buf_put_i64(b, p->a_index);
    qc_buf_put_f64s(b, &p->design[0][0], QC_NDESIGNS * QC_NDESIGN);
    qc_buf_put_f64(b, p->res.designs[QC_DESIGN_ROBUST].utility);
    if (p->zdt)
        return b->failed ? QC_ENOMEM : QC_OK;
    save_verify_outcome(p, b);
    if (p->phase == QC_PHASE_VERIFY) {
        int rc = p->scen ? qc_scen_verify_save(p->scen, b) : qc_verify_save(p->verify, b);
        if (rc != QC_OK)
            return rc;
        return b->failed ? QC_ENOMEM : QC_OK;
    }
    if (p->phase == QC_PHASE_DETERMINISTIC) {
        qc_buf blob;
        qc_buf_init(&blob);
        int rc = qc_pso_save(p->pso, &blob);
        put_blob(b, &blob);
        qc_buf_free(&blob);
        if (rc != QC_OK)
            return rc;
        return b->failed ? QC_ENOMEM : QC_OK;
    }
    qc_buf_put_f64(b, p->pso_f);
    qc_buf_put_f64(b, p->pso_viol);
    qc_buf_put_i64(b, p->pso_iterations);
    qc_buf_put_i64(b, p->pso_converged);
    qc_buf_put_i64(b, p->mc_design);
    qc_buf_put_i64(b, p->mc_done);
    for (int d = 0; d < QC_NDESIGNS; d++) {
        qc_buf_put(b, &p->taylor[d], sizeof p->taylor[d]);
        qc_buf_put_f64(b, p->taylor_viol[d]);
        qc_buf_put_f64(b, p->res.designs[d].aw);
        qc_buf_put_f64(b, p->res.designs[d].ws_max);
        qc_buf_put_f64(b, p->res.designs[d].ws_max_std);
        qc_buf_put_f64s(b, p->taylor_aw[d], QC_TAYLOR_POINTS);
        qc_buf_put_f64s(b, p->taylor_ws[d], QC_TAYLOR_POINTS);
    }
    for (int d = 0; d < QC_NDESIGNS; d++) {
        long have = d < p->mc_design ? p->job.monte_carlo.samples
                                     : (d == p->mc_design && p->mc_done > 0 ? p->mc_done : 0);
        qc_buf_put_f64s(b, p->mc_aw[d], (size_t)have);
        qc_buf_put_f64s(b, p->mc_ws[d], (size_t)have);
    }
    qc_ridetrack_save(&p->ride, b, p->mc_design, p->mc_done);
    if (p->scen && qc_scen_save(p->scen, b) != QC_OK)
        return QC_ENOMEM;
    return b->failed ? QC_ENOMEM : QC_OK;
}

/* A reader over the next length-prefixed blob. */
static int get_blob(qc_reader *r, qc_reader *blob)
{
    uint64_t len = qc_reader_u64(r);
    if (r->failed || len > r->len - r->pos) {
        r->failed = 1;
        return -1;
    }
    qc_reader_init(blob, r->data + r->pos, (size_t)len);
    r->pos += (size_t)len;
    return 0;
}

static int load_body(qc_pipeline *p, qc_reader *r, qc_error *err)
{
    const char *bad = "the checkpoint is truncated or does not belong to this job";
    if (qc_reader_u64(r) != CKPT_MAGIC || qc_reader_u64(r) != CKPT_VERSION ||
        qc_reader_u64(r) != qc_job_hash(&p->job))
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    int64_t phase = qc_reader_i64(r);
    if (phase < QC_PHASE_ROBUST || phase > QC_PHASE_VERIFY)
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    p->phase = (qc_phase)phase;
    p->sims = qc_reader_i64(r);
    p->robust_sims = qc_reader_i64(r);
    p->det_sims = qc_reader_i64(r);
    p->hv_set = (int)qc_reader_i64(r);
    qc_reader_f64s(r, p->hv_lo, 2);
    qc_reader_f64s(r, p->hv_scale, 2);
    uint64_t nh = qc_reader_u64(r);
    if (r->failed || nh > (r->len - r->pos) / sizeof(qc_history_row))
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    if (nh) {
        p->hist = malloc((size_t)nh * sizeof *p->hist);
        if (!p->hist)
            return qc_fail(err, QC_ENOMEM, NULL, "no memory for the history");
        p->caphist = p->nhist = (size_t)nh;
        qc_reader_get(r, p->hist, (size_t)nh * sizeof *p->hist);
    }
    if (p->phase == QC_PHASE_ROBUST) {
        double lo[QC_MAX_DIMENSIONS], hi[QC_MAX_DIMENSIONS];
        qc_mo_params mp = mo_params(p, lo, hi);
        qc_reader blob;
        if (get_blob(r, &blob) != 0)
            return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
        int rc = qc_mo_load(&mp, &blob, &p->mo, err);
        return rc != QC_OK ? rc : (r->failed ? qc_fail(err, QC_EFORMAT, NULL, "%s", bad) : QC_OK);
    }
    size_t dim = (size_t)p->dim;
    uint64_t k = qc_reader_u64(r);
    if (r->failed || k > (uint64_t)QC_MAX_ARCHIVE * 4)
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    int fail = 0;
    p->nfront = (size_t)k;
    p->front_x = xcalloc(p->nfront * dim, sizeof(double), &fail);
    p->front_f = xcalloc(p->nfront * 2, sizeof(double), &fail);
    p->front_viol = xcalloc(p->nfront, sizeof(double), &fail);
    p->front_aux = xcalloc(p->nfront * NAUX, sizeof(double), &fail);
    if (fail)
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the front");
    qc_reader_f64s(r, p->front_x, p->nfront * dim);
    qc_reader_f64s(r, p->front_f, p->nfront * 2);
    qc_reader_f64s(r, p->front_viol, p->nfront);
    qc_reader_f64s(r, p->front_aux, p->nfront * NAUX);
    p->a_index = qc_reader_i64(r);
    qc_reader_f64s(r, &p->design[0][0], QC_NDESIGNS * QC_NDESIGN);
    p->res.designs[QC_DESIGN_ROBUST].utility = qc_reader_f64(r);
    if (r->failed)
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    if (p->zdt)
        return p->phase == QC_PHASE_DONE ? finish(p, err)
                                         : qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    if (load_verify_outcome(p, r) != 0)
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    if (p->phase == QC_PHASE_VERIFY)
        return p->scen ? qc_scen_verify_load(p->scen, r, err)
                       : qc_verify_load(&p->job, &p->ens, r, &p->verify, err);
    if (p->phase == QC_PHASE_DETERMINISTIC) {
        qc_pso_params pp = pso_params(p);
        qc_reader blob;
        if (get_blob(r, &blob) != 0)
            return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
        return qc_pso_load(&pp, &blob, &p->pso, err);
    }
    p->pso_f = qc_reader_f64(r);
    p->pso_viol = qc_reader_f64(r);
    p->pso_iterations = qc_reader_i64(r);
    p->pso_converged = (int)qc_reader_i64(r);
    p->mc_design = (int)qc_reader_i64(r);
    p->mc_done = qc_reader_i64(r);
    long n = p->job.monte_carlo.samples;
    if (r->failed || p->mc_design < 0 || p->mc_design > QC_NDESIGNS || p->mc_done < -1 ||
        p->mc_done > n)
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    for (int d = 0; d < QC_NDESIGNS; d++) {
        qc_reader_get(r, &p->taylor[d], sizeof p->taylor[d]);
        p->taylor_viol[d] = qc_reader_f64(r);
        p->res.designs[d].aw = qc_reader_f64(r);
        p->res.designs[d].ws_max = qc_reader_f64(r);
        p->res.designs[d].ws_max_std = qc_reader_f64(r);
        qc_reader_f64s(r, p->taylor_aw[d], QC_TAYLOR_POINTS);
        qc_reader_f64s(r, p->taylor_ws[d], QC_TAYLOR_POINTS);
    }
    int rc = alloc_mc(p);
    if (rc != QC_OK)
        return qc_fail(err, rc, NULL, "no memory for the Monte Carlo samples");
    for (int d = 0; d < QC_NDESIGNS; d++) {
        long have = d < p->mc_design ? n : (d == p->mc_design && p->mc_done > 0 ? p->mc_done : 0);
        qc_reader_f64s(r, p->mc_aw[d], (size_t)have);
        qc_reader_f64s(r, p->mc_ws[d], (size_t)have);
    }
    qc_ridetrack_load(&p->ride, r, p->mc_design, p->mc_done);
    if (r->failed)
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    if (p->scen && (rc = qc_scen_load(p->scen, r, err)) != QC_OK)
        return rc;
    if (p->phase == QC_PHASE_DONE)
        return finish(p, err);
    return QC_OK;
}

int qc_pipeline_load(const qc_job *job, const qc_exec *exec, const void *data, size_t len,
                     qc_pipeline **out, qc_error *err)
{
    qc_pipeline *p;
    int rc = pipeline_base(job, exec, &p, err);
    if (rc != QC_OK)
        return rc;
    qc_reader r;
    qc_reader_init(&r, data, len);
    rc = load_body(p, &r, err);
    if (rc != QC_OK) {
        qc_pipeline_free(p);
        *out = NULL;
        return rc;
    }
    plan_budget(p);
    *out = p;
    return QC_OK;
}

/* ---- scenarios (scenario.c drives one evaluator pipeline per scenario) ---- */

int qc_pipeline_create_evaluator(const qc_job *job, const qc_exec *exec, qc_pipeline **out,
                                 qc_error *err)
{
    return pipeline_base(job, exec, out, err);
}

int qc_pipeline_eval(qc_pipeline *p, int at_mean, const double *designs, size_t n, const double **f,
                     const double **viol, const double **aux, qc_error *err)
{
    int rc = at_mean ? eval_mean(p, designs, n, err) : eval_robust(p, designs, n, err);
    *f = p->f;
    *viol = p->viol;
    *aux = p->aux;
    return rc;
}

const qc_ensemble *qc_pipeline_ensemble(const qc_pipeline *p)
{
    return &p->ens;
}

int qc_pipeline_start_mc(qc_pipeline *p, const double (*design)[QC_NDESIGN], qc_error *err)
{
    memcpy(p->design, design, sizeof p->design); /* QC_NDESIGNS rows */
    p->taylor_index = -1;
    p->phase = QC_PHASE_MONTE_CARLO;
    int fail = 0; /* an empty front, as a loaded checkpoint's: finish() copies it */
    p->front_x = xcalloc(0, sizeof(double), &fail);
    p->front_f = xcalloc(0, sizeof(double), &fail);
    p->front_viol = xcalloc(0, sizeof(double), &fail);
    p->front_aux = xcalloc(0, sizeof(double), &fail);
    int rc = fail ? QC_ENOMEM : alloc_mc(p);
    if (rc != QC_OK)
        return qc_fail(err, rc, NULL, "no memory for the Monte Carlo samples");
    p->mc_design = 0;
    p->mc_done = -1;
    return QC_CONTINUE;
}

void qc_pipeline_mc_samples(const qc_pipeline *p, int d, const double **aw, const double **ws)
{
    *aw = p->mc_aw[d];
    *ws = p->mc_ws[d];
}
