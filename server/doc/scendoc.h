/*
 * scendoc.h - the job's "scenarios" and "scenario_combine" in the job
 * document (core/scenario.h; schema/job.schema.json; docs/scenarios.md).
 * (Named scendoc.h, not scenario.h, so as not to shadow core's header.)
 */
#ifndef QC_SCENDOC_H
#define QC_SCENDOC_H

#include <jansson.h>

#include "job.h"
#include "jobspec.h"

/* Read doc's "scenarios" and "scenario_combine" (doc: the whole job
 * document, borrowed) into job, which jobspec has filled from the rest of
 * the document; every mistake goes to errs at its JSON pointer. Rules: a
 * list of 1 to QC_MAX_SCENARIOS objects {"name" (required, 1..40
 * characters, unique), "weight" (> 0, default 1; normalised to sum 1),
 * "road_class", "speed", "road", "uncertain": {"ms"|"mc"|"kp1": {"mean",
 * "std"}}}; only for the suspension problem. Each
 * scenario's overrides are laid over the job document and the result is
 * parsed as a job: its rules are the job's, and its errors are reported
 * under /scenarios/i. Nothing happens when doc has neither key. */
void qcd_scen_parse(const json_t *doc, qc_job *job, qc_spec_errors *errs);

/* The job spec's present/emit pair for each key (rendered only when the
 * job has scenarios; base unused). New references. */
int qcd_scen_present(const qc_job *job);
json_t *qcd_scen_emit(const void *base, const qc_job *job);
json_t *qcd_combine_emit(const void *base, const qc_job *job);

#endif
