/*
 * pipeline.h - the whole robust-design run as one steppable object.
 *
 * Phases, in order (suspension problem):
 *   robust        MOQPSO on Taylor moments: f1 = mean a_w, f2 = Var a_w,
 *                 constraint mu_ws + z_R sigma_ws <= ws_crit  -> Pareto front, A
 *   verify        only with robust.verify: Monte Carlo of the best feasible
 *                 front designs, A = the best that keeps its target (verify.h)
 *   deterministic PSO on a_w at the mean parameters, ws_max <= ws_crit  -> B
 *   monte_carlo   Taylor and Monte Carlo at the reference design, A and B,
 *                 in chunks (on the job's road or on fresh roads,
 *                 monte_carlo.roads), then histograms on shared edges,
 *                 importance factors, and the feasibility verdict
 *   done
 * Benchmark problems (zdt*) run the robust phase on plain objectives only.
 *
 * The caller drives it: qc_pipeline_step() does a bounded piece of work (one
 * optimizer iteration or one Monte Carlo chunk) and returns QC_CONTINUE, QC_OK
 * when the result is ready, or an error. Between steps the caller reports
 * progress, checks for cancellation and may save a checkpoint; a pipeline
 * loaded from a checkpoint finishes with exactly the same result as one never
 * interrupted. Within a step, exec->cancelled is polled between chunks: a
 * cancelled step returns QC_ECANCELLED and leaves the state as it was before
 * the step (so a checkpoint taken after it is still valid).
 * Results never depend on exec's thread count.
 */
#ifndef QC_PIPELINE_H
#define QC_PIPELINE_H

#include <stddef.h>

#include "buf.h"
#include "constraints.h"
#include "exec.h"
#include "job.h"
#include "importance.h"
#include "qc_error.h"
#include "ride.h"
#include "uq.h"
#include "verify.h"

/* Numbers are appended, not the run order: verify runs between robust and
 * deterministic. */
typedef enum qc_phase {
    QC_PHASE_ROBUST = 0,
    QC_PHASE_DETERMINISTIC = 1,
    QC_PHASE_MONTE_CARLO = 2,
    QC_PHASE_DONE = 3,
    QC_PHASE_VERIFY = 4
} qc_phase;

/* "robust", "verify", "deterministic", "monte_carlo", "done". */
const char *qc_phase_name(qc_phase ph);

typedef struct qc_progress {
    qc_phase phase;
    double fraction;  /* 0..1 of the whole run, by simulations */
    long simulations; /* done so far */
    long budget;      /* planned in total */
} qc_progress;

enum {
    QC_DESIGN_REFERENCE = 0,
    QC_DESIGN_ROBUST = 1,
    QC_DESIGN_DETERMINISTIC = 2,
    QC_NDESIGNS = 3
};

typedef struct qc_design_result {
    double design[QC_NDESIGN];
    double aw, ws_max; /* deterministic values at the mean parameters (averaged over
                          the roads; spectral: a_w and E[ws_max]) */
    double ws_max_std; /* road-to-road std of ws_max there (0 with one road) */
    qc_moments taylor;
    qc_mc_stats mc;
    long *hist_aw, *hist_ws;     /* bins counts each, on the result's shared edges */
    double utility;              /* robust design only: its utility value */
    double violation;            /* Taylor constraint violation (0 = feasible) */
    int has_importance;          /* importance and mc_importance are set */
    qc_importance importance;    /* first-order shares (from the Taylor points) */
    qc_importance mc_importance; /* Monte Carlo shares (QC_IMPORTANCE_MC_METHOD) */
    double mc_r2[2];             /* R^2 of the linear fits behind mc_importance: aw, ws */
    qc_ride_result ride;         /* road holding and ISO 2631-1 figures (ride.h), when asked */
    qc_cons_design cons;         /* each of the job's "constraints" (cons.n = 0 without) */
} qc_design_result;

/* Something the reader of a result must know: the run succeeded, but a
 * design is not what it claims to be (codes in pipeline.c, finish()). */
#define QC_MAX_WARNINGS 8
typedef struct qc_warning {
    char code[48];
    char message[400];
} qc_warning;

typedef struct qc_history_row {
    long iteration;
    long simulations;
    double hypervolume; /* of the archive, normalised by the first archive's ranges */
    long front_size;
} qc_history_row;

typedef struct qc_result {
    qc_problem problem;
    int dim; /* decision variables */

    /* Pareto front (the final archive), sorted by f1 ascending. */
    size_t npareto;
    double *pareto_x;    /* npareto x dim */
    double *pareto_f;    /* npareto x 2 (f1 = mean a_w, f2 = Var a_w for the suspension) */
    double *pareto_ws;   /* npareto x 2: ws mean, ws std (suspension only, else NULL) */
    double *pareto_viol; /* npareto */
    long robust_index;   /* index of design A in the front, -1 if none */

    /* Suspension problem only (has_designs = 1). */
    int has_designs;
    qc_design_result designs[QC_NDESIGNS];
    int bins;
    double *edges_aw, *edges_ws; /* bins + 1 each, shared by the three designs */
    long pso_iterations;
    int pso_converged;

    /* The verdict: 0 when no front member met the constraint or design A
     * missed its target in the Monte Carlo check (warnings say which). */
    int feasible;
    int nwarnings;
    qc_warning warnings[QC_MAX_WARNINGS];
    /* robust.verify: the candidates and the choice (has_verify = 1 when the
     * job asked for it; verify.ncand = 0 when no front member was feasible). */
    int has_verify;
    long taylor_index; /* front index of the Taylor choice of A */
    qc_verify_result verify;

    /* Indicators. */
    double hypervolume; /* suspension: normalised front, reference (1.1, 1.1);
                           zdt: raw objectives, reference (1, 1) */
    double hypervolume_ref[2];
    double igd; /* zdt only, against a 1000-point true front; NAN otherwise */
    size_t nhistory;
    qc_history_row *history;

    long simulations; /* model simulations (or benchmark evaluations) run */

    /* "scenarios" (scenario.h): the run's scenario set (borrowed, lives as long
     * as the pipeline; NULL without) and, per design, the scenario closest to
     * (or furthest past) its reliability limit. */
    const struct qc_scenset *scen;
    int scen_binding[QC_NDESIGNS];
} qc_result;

typedef struct qc_pipeline qc_pipeline;

/* Build the pipeline for a validated job (copied; the caller keeps its own).
 * exec may be NULL (serial); it is borrowed and must outlive the pipeline. */
int qc_pipeline_create(const qc_job *job, const qc_exec *exec, qc_pipeline **out, qc_error *err);
void qc_pipeline_free(qc_pipeline *p);

int qc_pipeline_step(qc_pipeline *p, qc_error *err);
qc_progress qc_pipeline_progress(const qc_pipeline *p);

/* The result once a step returned QC_OK; NULL before. Borrowed: lives as
 * long as the pipeline. */
const qc_result *qc_pipeline_result(const qc_pipeline *p);

/* Checkpoint: the whole state at a step boundary, appended to b. load checks
 * that the checkpoint belongs to the same job (QC_EFORMAT otherwise). */
int qc_pipeline_save(const qc_pipeline *p, qc_buf *b);
int qc_pipeline_load(const qc_job *job, const qc_exec *exec, const void *data, size_t len,
                     qc_pipeline **out, qc_error *err);

/* For core/scenario.c only: a pipeline that evaluates points of its job (one
 * scenario's) for another pipeline. create_evaluator builds it without an
 * optimizer; eval evaluates n designs, robust (at_mean 0: f n x 2, viol,
 * aux n x 2) or at the mean parameters (at_mean 1: f n x 1, viol), into
 * buffers it owns (valid until the next call), and counts the simulations
 * in its progress; ensemble is its own (borrowed). start_mc sets the three
 * designs and enters the Monte Carlo phase (then qc_pipeline_step until
 * QC_OK gives the result, and qc_pipeline_save/load work as for a run);
 * mc_samples borrows design d's Monte Carlo outputs. */
int qc_pipeline_create_evaluator(const qc_job *job, const qc_exec *exec, qc_pipeline **out,
                                 qc_error *err);
int qc_pipeline_eval(qc_pipeline *p, int at_mean, const double *designs, size_t n, const double **f,
                     const double **viol, const double **aux, qc_error *err);
const qc_ensemble *qc_pipeline_ensemble(const qc_pipeline *p);
int qc_pipeline_start_mc(qc_pipeline *p, const double (*design)[QC_NDESIGN], qc_error *err);
void qc_pipeline_mc_samples(const qc_pipeline *p, int d, const double **aw, const double **ws);

#endif
