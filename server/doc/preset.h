/*
 * preset.h - "preset": "paper" | "recommended" (issue 21 section 2): one
 * word that expands, at normalisation, into the explicit fields of a setup
 * (docs/guide.md, "Which setup: presets"; schema/job.schema.json).
 *
 * The expansion is a merge: the preset's fields first, the document's own
 * fields over them (objects merged key by key, anything else replaced), so
 * a field given in the same document wins. The normalised job shows the
 * expanded fields and keeps "preset" as a record of where they came from;
 * parsing that document again expands to the same job, so the round trip
 * stays exact. "paper" adds nothing: {"preset": "paper"} runs {}.
 */
#ifndef QC_PRESET_H
#define QC_PRESET_H

#include <jansson.h>

#include "job.h"
#include "jobspec.h"

/* The job document to parse for doc (borrowed): NULL when doc has no
 * "preset" (parse doc itself), else a new reference to the expanded
 * document. A "preset" that is not one of the names is an error at /preset
 * in errs, and then the result is NULL too. *preset receives the
 * QC_PRESET_* value (0 without one). */
json_t *qcd_preset_expand(const json_t *doc, int *preset, qc_spec_errors *errs);

/* The job spec's present and emit rules for "preset". */
int qcd_preset_present(const qc_job *job);
json_t *qcd_preset_emit(const void *base, const qc_job *job);

/* The fields a preset expands into (new reference; NULL for an unknown
 * name), for the documentation and the tests. */
json_t *qcd_preset_fields(const char *name);

#endif
