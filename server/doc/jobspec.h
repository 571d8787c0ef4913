/*
 * jobspec.h - the job document (JSON) <-> qc_job, shared by qcar and qcard.
 *
 * Parsing is strict: defaults first (qc_job_defaults, the paper's case), then
 * every field the user gave, each checked for type and range; unknown fields,
 * duplicate keys, NaN/Inf, inverted bounds and values past core/qc_limits.h are
 * refused. Every problem found is reported (not just the first) with the JSON
 * pointer of the field and the rule it breaks.
 */
#ifndef QC_JOBSPEC_H
#define QC_JOBSPEC_H

#include <jansson.h>
#include <stddef.h>

#include "job.h"

#define QC_JOBSPEC_MAX_ERRORS 64

typedef struct qc_spec_error {
    char path[128];    /* JSON pointer, "" for the whole document */
    char message[256]; /* e.g. "must be > 0", "unknown field" */
} qc_spec_error;

typedef struct qc_spec_errors {
    size_t n;       /* errors recorded (at most QC_JOBSPEC_MAX_ERRORS) */
    size_t dropped; /* errors found past the cap */
    qc_spec_error e[QC_JOBSPEC_MAX_ERRORS];
} qc_spec_errors;

/* Parse and validate a job document from text (len bytes, not necessarily
 * NUL-terminated). On success returns 0 and *job owns its arrays (free with
 * qc_job_clear). On failure returns -1, *job owns nothing (it holds the
 * defaults), errs lists why; errs may be NULL. Syntax errors are reported at
 * path "" with jansson's message, line and column; a duplicate key and a
 * number that fits no double or integer (1e400) at the pointer of the key or
 * value. */
int qc_jobspec_parse(const char *text, size_t len, qc_job *job, qc_spec_errors *errs);

/* Same from an already-parsed JSON value (borrowed). Duplicate keys cannot be
 * detected here; qc_jobspec_parse detects them. */
int qc_jobspec_from_json(const json_t *doc, qc_job *job, qc_spec_errors *errs);

/* The normalised job: every field with its value (defaults filled in), plus
 * "conventions" describing the NUMERICS.md choices in force. Parsing it gives
 * back the same job (the parser ignores "conventions"), and rendering that
 * gives the same bytes. For this the parser normalises two fields: a zdt job
 * without "dimensions" gets the standard count (30 or 10; the suspension keeps
 * 0 and renders null), and road.psd.gd_n0_set is 1 only when the given gd_n0
 * differs from the class value. New reference, NULL when out of memory. */
json_t *qc_jobspec_to_json(const qc_job *job);

/* The conventions object alone (new reference). */
json_t *qc_jobspec_conventions(const qc_job *job); /* in conventions.c */

/* The document's names of a problem, a uq method and design variable i
 * ("?" outside their range). */
const char *qc_jobspec_problem_name(int problem);
const char *qc_jobspec_uq_name(int method);
const char *qc_jobspec_design_name(int i);

/* Record one error (path a JSON pointer, "" for the document) in errs. */
void qc_spec_errors_add(qc_spec_errors *errs, const char *path, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* errs as a JSON array of {"path","message"} (new reference). */
json_t *qc_spec_errors_json(const qc_spec_errors *errs);

#endif
