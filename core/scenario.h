/*
 * scenario.h - operating scenarios in one job ("scenarios", issue 21;
 * docs/scenarios.md).
 *
 * A scenario is the job with another road (class, speed, any road field)
 * and other means and deviations of ms, mc and kp1 (qc_scenario in job.h).
 * A job with scenarios evaluates every point in every scenario: the set
 * holds one evaluator pipeline per scenario (pipeline.h,
 * qc_pipeline_create_evaluator), each with its own job and ensemble, and
 * the run's pipeline asks the set instead of its own ensemble:
 *   robust        each scenario's two objectives, combined: weighted
 *                 sum_s w_s f_s, or worst max_s f_s (per objective); the
 *                 violation is the sum over scenarios (every constraint in
 *                 every scenario); aux (ws mean, std) the weighted mixture's;
 *   deterministic a_w at the mean combined the same way, violation summed;
 *   monte_carlo   each scenario's pipeline runs its own Monte Carlo phase
 *                 on the three designs (its own roads, fresh ones when
 *                 asked; monte_carlo.samples each), scenario after scenario;
 *   finish        the design-level figures from the scenarios'
 *                 (qc_scen_finish says which combination each gets) and the
 *                 verdict: every scenario's Monte Carlo must keep every
 *                 constraint; warnings name their scenario.
 * With one scenario the combination is the scenario's own value (no
 * arithmetic), so a one-scenario job without overrides gives the plain job's
 * numbers bit for bit.
 *
 * Thread-safety: one set per pipeline; the exec is borrowed.
 */
#ifndef QC_SCENARIO_H
#define QC_SCENARIO_H

#include <stddef.h>

#include "buf.h"
#include "exec.h"
#include "job.h"
#include "pipeline.h"
#include "qc_error.h"
#include "verify.h"

typedef struct qc_scenset qc_scenset;

/* Scenario s's own job: a copy of job without its scenarios, with the
 * scenario's road and uncertain parameters. *out owns its arrays
 * (qc_job_clear). QC_OK or QC_ENOMEM. */
int qc_scen_job(const qc_job *job, int s, qc_job *out);

/* The set for job (job->nscen >= 1; borrowed: it must outlive the set, as
 * exec). Refuses (QC_EINVAL, with the path) what scenarios cannot do: a
 * benchmark problem. */
int qc_scen_create(const qc_job *job, const qc_exec *exec, qc_scenset **out, qc_error *err);
void qc_scen_free(qc_scenset *S); /* NULL is fine */

/* Simulations one point costs: the sum of the scenarios' costs. */
long qc_scen_cost(const qc_scenset *S);

/* n designs (n x 4) in every scenario: robust (at_mean 0: f n x 2, aux n x
 * 2) or at the mean parameters (at_mean 1: f n x 1, aux unused, may be
 * NULL); viol n. *sims grows by the simulations run, only when every
 * scenario succeeded. */
int qc_scen_eval(qc_scenset *S, int at_mean, const double *designs, size_t n, double *f,
                 double *viol, double *aux, long *sims, qc_error *err);

/* robust.verify over the scenarios (the pipeline's verify phase with
 * scenarios): create takes the n candidates (by utility, best first) as
 * qc_verify_create; step runs one chunk of the scenario in progress
 * (QC_CONTINUE), and once a round has run in every scenario, either the
 * next round or QC_OK with the outcome in *out: a candidate passed when it
 * passed in every scenario, its mc is its worst scenario's (the largest Pf
 * - (1 - reliability)), and with none passing A is the candidate whose
 * worst scenario misses by the least. remaining, save and load as
 * qc_verify's. */
int qc_scen_verify_create(qc_scenset *S, const qc_verify_candidate *cand, size_t n, qc_error *err);
int qc_scen_verify_step(qc_scenset *S, const qc_exec *exec, long *sims, qc_verify_result *out,
                        qc_error *err);
long qc_scen_verify_remaining(const qc_scenset *S);
int qc_scen_verify_save(const qc_scenset *S, qc_buf *b);
int qc_scen_verify_load(qc_scenset *S, qc_reader *r, qc_error *err);

/* Start every scenario's Monte Carlo of the three designs (QC_CONTINUE). */
int qc_scen_start_mc(qc_scenset *S, const double (*design)[QC_NDESIGN], qc_error *err);
/* One step of the scenario in progress: QC_CONTINUE, QC_OK once every
 * scenario is done, or an error (then nothing changed). */
int qc_scen_step_mc(qc_scenset *S, long *sims, qc_error *err);

/* Fill r's designs (utility kept), histograms, scen, scen_binding and
 * verdict from the scenarios' results; the front's violations, A's index
 * and the PSO's violation as for qc_cons_verdict. */
int qc_scen_finish(qc_scenset *S, const qc_job *job, const double *front_viol, size_t nfront,
                   long a_index, double pso_viol, qc_result *r, qc_error *err);

/* Checkpoint of the Monte Carlo phase: the scenario in progress and every
 * scenario's pipeline. load replaces them. */
int qc_scen_save(const qc_scenset *S, qc_buf *b);
int qc_scen_load(qc_scenset *S, qc_reader *r, qc_error *err);

/* For the result document, once qc_scen_finish ran: the count, scenario
 * s's job, its result, and whether design d is feasible there (no uq
 * violation and no constraint's Monte Carlo significantly past its target,
 * the verdict's rule). */
int qc_scen_count(const qc_scenset *S);
const qc_job *qc_scen_job_of(const qc_scenset *S, int s);
const qc_result *qc_scen_result_of(const qc_scenset *S, int s);
int qc_scen_feasible(const qc_scenset *S, int s, int d);

#endif
