/*
 * ridetrack.h - the ride figures (ride.h) of a run's three designs, for
 * "outputs": {"ride": true} (docs/ride.md): the pipeline's side of them,
 * kept out of pipeline.c.
 *
 * The pipeline's Monte Carlo phase evaluates each design's uq points once
 * (the Taylor step) and then its samples in chunks; with outputs.ride both
 * run through the ride kernel (qc_ens_all_ride, qc_ens_samples_ride: the same
 * pass, aw and ws unchanged bit for bit) into the buffers held here. Per
 * design this gives the figures at the mean, their moments by the job's uq
 * method and, at the end, their Monte Carlo mean and std, on the job's
 * roads or on fresh ones (monte_carlo.roads "fresh": the road pool's ride
 * kernel, qc_roadpool_simulate_ride).
 *
 * Checkpoints: qc_ridetrack_save appends what the phase has so far (the
 * per-design results and the samples done); qc_ridetrack_load reads it
 * back. Nothing is written when the job does not ask for the figures, so
 * every other checkpoint keeps its layout.
 */
#ifndef QC_RIDETRACK_H
#define QC_RIDETRACK_H

#include <stddef.h>

#include "buf.h"
#include "ensemble.h"
#include "job.h"
#include "ride.h"

#define QC_RIDETRACK_DESIGNS 3

typedef struct qc_ridetrack {
    int on;                            /* job->outputs.ride */
    long samples;                      /* Monte Carlo samples per design */
    qc_ride *pts;                      /* slots x QC_TAYLOR_POINTS (owned) */
    qc_ride *mc[QC_RIDETRACK_DESIGNS]; /* samples each (owned) */
    qc_ride_result res[QC_RIDETRACK_DESIGNS];
    int bins, hist_done;
    double *edges[QC_RIDE_N];                    /* bins + 1 each (owned) */
    long *hist[QC_RIDETRACK_DESIGNS][QC_RIDE_N]; /* bins each (owned) */
} qc_ridetrack;

/* Set up for job (slots: qc_ens_slots of its ensemble). Off (nothing
 * allocated) unless job->outputs.ride. QC_OK or QC_ENOMEM. */
int qc_ridetrack_init(qc_ridetrack *t, const qc_job *job, size_t slots);
void qc_ridetrack_free(qc_ridetrack *t);

/* The buffer for the uq points' figures, or NULL when off. */
qc_ride *qc_ridetrack_points(qc_ridetrack *t);

/* Design d's figures at the mean and their moments, from the points'
 * figures just simulated (mu, sd of the design). */
void qc_ridetrack_design(qc_ridetrack *t, int d, const qc_ensemble *e, const qc_job *job,
                         const double mu[QC_NX], const double sd[QC_NX]);

/* The buffer for design d's Monte Carlo samples first.., or NULL (off, or
 * fresh roads). */
qc_ride *qc_ridetrack_samples(qc_ridetrack *t, int d, long first);

/* Design d's result once every design's samples are done: Monte Carlo mean
 * and std, the src2 importance of each figure (z: the samples' standard
 * normals, n x QC_NX, sd the design's deviations) and the histograms on
 * edges shared by the designs (built at the first call). QC_OK or
 * QC_ENOMEM. */
int qc_ridetrack_result(qc_ridetrack *t, int d, const double *z, const double sd[QC_NX],
                        qc_ride_result *out);

/* Checkpoint: designs before `design` complete, design `design` with `done`
 * samples (-1: not even its points). */
void qc_ridetrack_save(const qc_ridetrack *t, qc_buf *b, int design, long done);
void qc_ridetrack_load(qc_ridetrack *t, qc_reader *r, int design, long done);

#endif
