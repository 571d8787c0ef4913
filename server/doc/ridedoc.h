/*
 * ridedoc.h - the road-holding and ISO 2631-1 figures (core/ride.h) in the
 * documents: qcar eval, POST /api/v1/evaluate (schema/result.schema.json
 * #/$defs/eval, docs/ride.md).
 */
#ifndef QC_RIDEDOC_H
#define QC_RIDEDOC_H

#include <jansson.h>

#include "job.h"
#include "ride.h"

/* outputs.ride is rendered in the normalised job only when set (the job
 * spec's `present` rule for opt-in fields: every other job keeps its bytes). */
int qc_ride_present(const qc_job *job);
/* exposure_hours is rendered when it is not the default 8 h. */
int qc_ride_hours_present(const qc_job *job);

/* The default daily exposure of the Annex B health reading, h. */
#define QC_RIDEDOC_HOURS 8.0

/* Set, on obj (borrowed), the figures at the mean parameters ("dtl",
 * "dtl_max", "liftoff", "vdv", "crest", "mtvv"; null where not available),
 * "static_load" (F_s, N) and "iso2631": {"comfort": [labels],
 * "health": {"exposure_hours", "zone": [lo, hi], "reading"}} for a_w.
 * Returns 0, or -1 when out of memory. */
int qc_ridedoc_figures(json_t *obj, const qc_ride_result *r, double aw, double hours);

/* Set "<name>_mean" and "<name>_std" of every figure on obj (a moment or a
 * Monte Carlo block, borrowed). Returns 0 or -1. */
int qc_ridedoc_moments(json_t *obj, const qc_ride *mean, const qc_ride *std);

/* Set each figure's shares of its variance ({ms, mc, kp1, css, kss, cs1,
 * ks1}) on obj (an importance block, borrowed), keyed by the figure's name.
 * Returns 0 or -1. */
int qc_ridedoc_shares(json_t *obj, const double imp[QC_RIDE_N][QC_NX]);

/* Set each figure's histogram {edges, counts} (null where not computed) on
 * obj (a design's histograms block, borrowed). Returns 0 or -1. */
int qc_ridedoc_histograms(json_t *obj, const qc_ride_result *r);

/* Add "tyre": |F_d / xi| / F_s, 1/m, at the mean parameters, on the
 * response block's own frequencies ("f", borrowed obj) to a response block:
 * the dynamic tyre load per metre of road. Returns 0 or -1. */
int qc_ridedoc_tyre_curve(json_t *response, const qc_job *job, const double design[QC_NDESIGN]);

#endif
