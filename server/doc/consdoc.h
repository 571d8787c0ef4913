/*
 * consdoc.h - the job's "constraints" (core/constraints.h) in the documents:
 * parsing and rendering of the list in the job document, and each design's
 * constraints block in the result (schema/job.schema.json#/properties/
 * constraints, schema/result.schema.json, docs/ride.md "Constraints").
 * (Named consdoc.h, not constraints.h, so as not to shadow core's header.)
 */
#ifndef QC_CONSDOC_H
#define QC_CONSDOC_H

#include <jansson.h>

#include "constraints.h"
#include "job.h"
#include "jobspec.h"

/* The end of the conventions' "constraint" note for a job with constraints. */
#define QCD_CONS_NOTE                                                                              \
    " This job has \"constraints\": the form above applies to each one on its own output (mu "     \
    "and sigma of that output, z_R of its reliability; ws_crit and reliability here are the "      \
    "first ws_max entry's, or their defaults without one). The robust optimizers see the sum of "  \
    "the violations; the deterministic PSO applies each constraint at the mean parameters "        \
    "(docs/ride.md, Constraints)."

/* Read doc's "constraints" (doc: the whole job document, borrowed) into
 * job, which jobspec has filled from the rest of the document; every
 * mistake goes to errs at its JSON pointer. Rules: a list of 1 to
 * QC_MAX_CONSTRAINTS objects {"output" (required), "max" (required, > 0;
 * liftoff <= 1), "reliability" (default 0.9, in [0.5, 0.999999])}; only for
 * the suspension problem; mtvv needs the time domain and road.duration >=
 * 1 s. Consistency with the
 * paper's pair: the list decides, and ws_crit and reliability are set from
 * its first ws_max entry (or keep their defaults without one); a document
 * that also gives ws_crit or reliability must give exactly those values,
 * else a 400 at /ws_crit (/reliability) naming /constraints/i/max
 * (/reliability). The normalised document carries them so: the round trip
 * stays exact. Nothing happens when doc has no "constraints". */
void qc_consdoc_parse(const json_t *doc, qc_job *job, qc_spec_errors *errs);

/* The job spec's `present` rule: rendered only when the job has them. */
int qcd_cons_present(const qc_job *job);

/* The list as JSON for the normalised job (new reference; base unused, the
 * job spec's emit signature). */
json_t *qcd_cons_emit(const void *base, const qc_job *job);

/* Set design.constraints: [{"output", "max", "reliability", "taylor_p_fail",
 * "mc_p_fail", "mc_p_fail_ci"}] and design.constraints_any: {"mc_p_fail",
 * "mc_p_fail_ci"} (the probability that any constraint fails) on obj
 * (borrowed) when c->n > 0. Returns 0 or -1 (out of memory). */
int qc_consdoc_design(json_t *obj, const qc_job *job, const qc_cons_design *c);

#endif
