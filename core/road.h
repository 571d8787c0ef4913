/*
 * road.h - the road input of a job: ISO 8608 synthesis, explicit lines or a
 * sampled profile, turned into the time signals xi(t_k), xi_dot(t_k) on the
 * job's grid t_k = k dt, k = 0..N, that every simulation of the job shares.
 */
#ifndef QC_ROAD_H
#define QC_ROAD_H

#include <stddef.h>
#include <stdint.h>

#include "exec.h"
#include "job.h"
#include "qc_error.h"

typedef struct qc_road {
    long nsteps;   /* N: the signal has N + 1 samples */
    double dt;     /* s */
    double *xi;    /* N + 1 road elevations, m (owned) */
    double *xidot; /* N + 1 road vertical velocities, m/s (owned) */
} qc_road;

/* Two-slope displacement PSD Gd(n) of the job's road (m^3). */
double qc_road_psd(const qc_road_spec *spec, double n);

/* Synthesise the spec's spectral lines: psd.lines cells of equal width on
 * [n_min, n_max], each at its midpoint, amplitude per spec->amplitude, phase
 * 2 pi U from a generator seeded with spec->seed, drawn in line order.
 * lines must hold spec->psd.lines entries. */
void qc_road_synthesise(const qc_road_spec *spec, qc_road_line *lines);

/* Seed of realisation k of a road ensemble (road.realisations): k = 0 is
 * road.seed itself (so one realisation is exactly the paper's road); k >= 1
 * the k-th output of a generator seeded with road.seed ^ "ROADSEED", so
 * that K roads are K fixed, unrelated phase sets common to every design. */
uint64_t qc_road_seed(uint64_t road_seed, int k);

/* Build the time signals of the job's road (explicit profile, explicit lines
 * or synthesised lines, in that order of precedence). On success *road owns
 * its arrays (qc_road_free). QC_EINVAL / QC_ELIMIT / QC_ENOMEM on failure. */
int qc_road_build(const qc_job *job, qc_road *road, qc_error *err);

/* qc_road_build that can be interrupted: exec's cancel callback (exec.h;
 * exec may be NULL, and only its cancel callback is used) is polled between
 * blocks of 8 spectral lines, every ~1.6 million sine updates at the largest
 * road (a 20,000-line, 200,000-step road takes seconds). QC_ECANCELLED when
 * it fired, with *road empty. */
int qc_road_build_exec(const qc_job *job, const qc_exec *exec, qc_road *road, qc_error *err);

void qc_road_free(qc_road *road);

#endif
