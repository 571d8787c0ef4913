/*
 * series.h - time histories and the road spectrum of one design on a job's
 * road, for plotting (POST /api/v1/evaluate with "series": true, the page's
 * time and road plots).
 *
 * The design is simulated once at the mean parameters with the textbook
 * Newmark loop (qc_model_reference, the only formulation that returns the
 * whole history), then every k-th sample is kept so that at most max_points
 * remain (k = ceil((N + 1) / max_points)).
 */
#ifndef QC_SERIES_H
#define QC_SERIES_H

#include <stddef.h>

#include "job.h"
#include "qc_error.h"

typedef struct qc_series {
    size_t n;              /* samples kept */
    double dt;             /* spacing of the kept samples, s */
    double *t;             /* s */
    double *xi;            /* road elevation under the tyre, m */
    double *aw;            /* W_k-weighted seat acceleration, m/s^2 (the signal whose RMS is a_w) */
    double *seat;          /* seat acceleration, unweighted, m/s^2 */
    double *ws;            /* working space, m, signed, about the job's ws_reference: the
                              constraint is |ws| <= ws_crit, and max |ws| = ws_max */
    double *tyre;          /* dynamic tyre force kp1 (xi - z1) + cp1 (xi' - z1'), N */
    double aw_rms, ws_max; /* of the whole record (not of the kept samples) */

    /* The road's displacement PSD: on a log grid of the job's band for a
     * synthesised road (the ISO 8608 model, which the synthesised lines
     * follow exactly), at the given lines for explicit lines (A^2 / (c dn),
     * c = 1 for "paper", 2 for "iso" amplitudes, dn the spacing to the next
     * line), none for a measured profile. With the ISO class band: the
     * class's geometric mean / 2 and x 2 at n0 (its neighbours' means), with
     * the job's slopes. */
    size_t npsd;
    double *n_psd;              /* spatial frequency, cycles/m */
    double *gd, *gd_lo, *gd_hi; /* m^3 */
} qc_series;

/* Simulate design (QC_NDESIGN values) on job's road; max_points >= 2. On
 * success *out owns its arrays (qc_series_free). Errors: QC_EINVAL (an
 * invalid design), QC_ENOMEM, or the road's. */
int qc_series_compute(const qc_job *job, const double design[QC_NDESIGN], size_t max_points,
                      qc_series *out, qc_error *err);

void qc_series_free(qc_series *s);

#endif
