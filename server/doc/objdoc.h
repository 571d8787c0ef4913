/*
 * objdoc.h - the robust phase's "objectives" (core/objectives.h) in the
 * documents: robust.objectives in the job document, and the result's
 * "objectives" block and front keys (schema/job.schema.json#/properties/
 * robust, schema/result.schema.json, docs/ride.md "Objectives").
 */
#ifndef QC_OBJDOC_H
#define QC_OBJDOC_H

#include <jansson.h>

#include "job.h"
#include "jobspec.h"
#include "objectives.h"

/* Read doc's robust.objectives (doc: the whole job document, borrowed) into
 * job, which jobspec has filled from the rest; every mistake goes to errs at
 * its JSON pointer. Rules: exactly two objects {"output" (one of the
 * constraints' outputs), "stat" ("mean", "std" or "variance"; default
 * "mean")}, not the same twice; only for the suspension problem; mtvv needs
 * the time domain and road.duration >= 1 s. Nothing happens without it. */
void qc_objdoc_parse(const json_t *doc, qc_job *job, qc_spec_errors *errs);

/* The job spec's `present` rule: robust.objectives is rendered only when it
 * is not the paper's pair, so a job that spells out the default normalises
 * to the same document as one that leaves it out. */
int qcd_obj_present(const qc_job *job);

/* The list as JSON for the normalised job (new reference; base unused). */
json_t *qcd_obj_emit(const void *base, const qc_job *job);

/* The result's "objectives": [{"output", "stat", "name", "unit"} x 2] (new
 * reference), NULL (no block) for the paper's pair, whose document is
 * unchanged. */
json_t *qc_objdoc_result(const qc_job *job);

#endif
