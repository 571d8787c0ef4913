/*
 * verify.h - design A checked before it is chosen (robust.verify).
 *
 * The Taylor choice of A trusts a first-order, normal-approximation
 * reliability; on a road where the working space is not linear in the
 * parameters it can promise 8 % and deliver 17 %. Verification takes the N
 * feasible front designs with the best utility, gives each an S-sample
 * Monte Carlo (its own Latin hypercube, QC_STREAM_VERIFY, the same samples
 * for every candidate; on the job's road, or with monte_carlo.roads =
 * "fresh" on a pool of fresh roads of its own, QC_STREAM_VERIFY_ROADS, not
 * the validation's), and chooses A as the best-utility candidate whose
 * Monte Carlo failure probability is at most 1 - reliability. When none
 * is and robust.verify.rounds > 1, the next N front designs by utility are
 * verified, round after round, until a round has a candidate that passes or
 * the rounds (or the feasible front, or QC_MAX_CANDIDATES) run out. When
 * none passes, A is the candidate with the lowest Monte Carlo failure
 * probability (ties: the better utility), and the result says so.
 *
 * The validation phase later runs on its own samples (and fresh roads of
 * its own), so the final check of A is independent of the samples it was
 * chosen on.
 *
 * A qc_verify is steppable like the pipeline: each qc_verify_step is one
 * chunk of at most QC_VERIFY_CHUNK simulations (or, once, the building of
 * the fresh-road pool), and a step that fails or is cancelled changes
 * nothing. Its whole state saves into a checkpoint and loads back.
 */
#ifndef QC_VERIFY_H
#define QC_VERIFY_H

#include <stddef.h>

#include "buf.h"
#include "exec.h"
#include "job.h"
#include "ensemble.h"
#include "qc_error.h"
#include "uq.h"

#define QC_VERIFY_CHUNK 2048

typedef struct qc_verify_candidate {
    long front_index;          /* in the front (sorted by f1) */
    double design[QC_NDESIGN]; /* css, kss, cs1, ks1 */
    double utility;            /* of the choice rule (lower is better) */
    double taylor_p_fail;      /* normal approximation from the front's ws moments */
    qc_mc_stats mc;            /* the verification Monte Carlo, once done */
    int passed;                /* mc.p_fail <= 1 - reliability */
} qc_verify_candidate;

typedef struct qc_verify_result {
    size_t ncand; /* listed; once done, verified (a round that passed ends it) */
    qc_verify_candidate cand[QC_MAX_CANDIDATES]; /* by utility, best first */
    long chosen;    /* index into cand of the verified choice (-1 until done) */
    int any_passed; /* some candidate passed */
    long samples;   /* per candidate */
    double target;  /* 1 - reliability */
} qc_verify_result;

typedef struct qc_verify qc_verify;

/* Simulations the job's verification may take at most: min(candidates x
 * rounds, QC_MAX_CANDIDATES) x samples (0 when off). */
long qc_verify_planned(const qc_job *job);

/* The `want` feasible (viol == 0) points of a front of k with the lowest
 * utility, best first (ties: lower index), into idx; returns how many. */
size_t qc_verify_pick(const double *utility, const double *viol, size_t k, size_t want, long *idx);

/* The pass rule: p_fail <= target, up to the rounding of target = 1 -
 * reliability (1 - 0.9 is 0.09999999999999998, and 500 failures in 5000
 * samples must pass a 10 % target). */
int qc_verify_passes(double p_fail, double target);

/* The choice rule on n verified candidates (best utility first): the first
 * that passed, else the lowest mc.p_fail (first among equals). *any_passed
 * says which case it was. */
long qc_verify_choose(const qc_verify_candidate *cand, size_t n, int *any_passed);

/* Start verifying up to n candidates (1..QC_MAX_CANDIDATES, copied, by
 * utility, best first; mc and passed are filled in here) with
 * job->verify.samples samples each, job->verify.candidates per round. job
 * and ens (the job's roads) are borrowed and must outlive the object. */
int qc_verify_create(const qc_job *job, const qc_ensemble *ens, const qc_verify_candidate *cand,
                     size_t n, qc_verify **out, qc_error *err);
void qc_verify_free(qc_verify *v); /* NULL is fine */

/* One chunk: QC_CONTINUE while candidates remain, QC_OK once every one is
 * verified and the choice is made (qc_verify_result). *sims grows by the
 * simulations run. */
int qc_verify_step(qc_verify *v, const qc_exec *exec, long *sims, qc_error *err);

/* Simulations still to run at most (fewer when a round passes early). */
long qc_verify_remaining(const qc_verify *v);

/* The candidates and, once qc_verify_step returned QC_OK, the choice. */
const qc_verify_result *qc_verify_result_of(const qc_verify *v);

/* With "constraints": verified candidate i's worst miss, the largest Monte
 * Carlo Pf - (1 - reliability) over its constraints (NaN before it is
 * verified, or without constraints). */
double qc_verify_excess(const qc_verify *v, size_t i);

/* Checkpoint: the candidates, their results so far and the outputs of the
 * one in progress (the sample matrix and the pool are rebuilt from their
 * seeds). load reads what save wrote (QC_EFORMAT when it cannot). */
int qc_verify_save(const qc_verify *v, qc_buf *b);
int qc_verify_load(const qc_job *job, const qc_ensemble *ens, qc_reader *r, qc_verify **out,
                   qc_error *err);

#endif
