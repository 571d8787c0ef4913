/*
 * evaluate.h - one design evaluated against a job's settings (qcar eval,
 * POST /api/v1/evaluate).
 */
#ifndef QC_EVALUATE_H
#define QC_EVALUATE_H

#include "exec.h"
#include "job.h"
#include "pipeline.h"
#include "qc_error.h"

/* One design evaluated as the job says (its road or roads, or spectral):
 * the deterministic aw/ws_max at the mean parameters, and when asked the
 * moments of the job's uq method (with the first-order importance factors)
 * and an mc_samples-sample Monte Carlo (sampling, seed and monte_carlo.roads
 * from the job; with its importance factors; no histograms). *out owns
 * nothing. */
int qc_evaluate_design(const qc_job *job, const qc_exec *exec, const double design[QC_NDESIGN],
                       int taylor, long mc_samples, qc_design_result *out, qc_error *err);

#endif
