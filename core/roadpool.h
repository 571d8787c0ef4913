/*
 * roadpool.h - a pool of independent road realisations, for Monte Carlo on
 * roads the optimizers never saw (monte_carlo.roads = "fresh").
 *
 * The pool holds `size` realisations of the job's road: the same spectrum
 * (PSD, lines, amplitudes, speed, duration) with new phases. Realisation j
 * of a synthesised road is exactly the road the job would have with
 * road.seed = qc_roadpool_seed(pool, j); of explicit road.lines, the same
 * lines with phases 2 pi U drawn in line order from a generator seeded with
 * that seed. A sampled road.profile has no spectrum to redraw: refused.
 * The road seeds are drawn from the caller's stream seed (a QC_STREAM_* the
 * optimizers never use); a draw equal to the job's road.seed, or to an
 * earlier pool seed, is drawn again, so no pool road is the job's road.
 *
 * Which road a sample runs on: samples go in blocks of QC_MODEL_BATCH
 * consecutive indices, and block b runs on realisation b mod size
 * (qc_roadpool_road_of). Latin-hypercube rows are exchangeable (each column
 * is an independent random permutation), so this pairs every parameter
 * sample with a road at random, and every kernel batch is one road. Two
 * calls with the same sample indices use the same roads: designs evaluated
 * on the same samples see the same roads sample by sample (common random
 * numbers).
 *
 * Memory: size x round(duration/dt) x 16 bytes (the Newmark input sums S
 * and D of each road; its time signals are dropped once those are built):
 * 20.5 MB for 256 roads of 5 s at dt = 1e-3. qc_roadpool_bytes gives it;
 * creation refuses more than QC_MAX_POOL_BYTES (qc_limits.h).
 *
 * Thread-safety: read-only after creation; any number of threads may
 * simulate with one pool at once.
 */
#ifndef QC_ROADPOOL_H
#define QC_ROADPOOL_H

#include <stddef.h>
#include <stdint.h>

#include "exec.h"
#include "job.h"
#include "model.h"
#include "ride.h"
#include "qc_error.h"
#include "uq.h"

typedef struct qc_roadpool qc_roadpool;

/* Bytes a pool of `size` roads of this job takes. */
double qc_roadpool_bytes(const qc_job *job, int size);

/* Build the pool (in parallel through exec, NULL = serially; every road is
 * built from its own seed, so the pool does not depend on the thread count).
 * size must be QC_MIN_ROAD_POOL..QC_MAX_ROAD_POOL. On success *out is the
 * pool (qc_roadpool_free). Errors: QC_EINVAL (a profile road), QC_ELIMIT
 * (memory or synthesis work past qc_limits.h), QC_ENOMEM, QC_ECANCELLED
 * (exec's cancel callback fired; nothing is kept), or the road's own. */
int qc_roadpool_create(const qc_job *job, int size, uint64_t stream_seed, const qc_exec *exec,
                       qc_roadpool **out, qc_error *err);
void qc_roadpool_free(qc_roadpool *pool); /* NULL is fine */

int qc_roadpool_size(const qc_roadpool *pool);

/* The road seed of realisation j (0 <= j < size). */
uint64_t qc_roadpool_seed(const qc_roadpool *pool, int j);

/* The realisation sample `i` runs on: (i / QC_MODEL_BATCH) mod size. */
int qc_roadpool_road_of(const qc_roadpool *pool, size_t i);

/* The model of realisation j (borrowed; its road signal is dropped, see
 * qc_model_drop_signal). */
const qc_model *qc_roadpool_model(const qc_roadpool *pool, int j);

/* Simulate samples first .. first + n - 1 (x holds their n rows of QC_NX),
 * each on its road, into aw[n] and ws_max[n]: qc_model_simulate's contract
 * (NaN outputs for an invalid design; QC_OK, QC_ECANCELLED or QC_ENOMEM).
 * A sample's outputs depend only on its row and its index. */
int qc_roadpool_simulate(const qc_roadpool *pool, const qc_exec *exec, size_t first, size_t n,
                         const double *x, double *aw, double *ws_max);

/* The same with the ride figures (ride.h) of every sample in ride[n] (the
 * ride kernel: aw and ws_max bit for bit as above; it recovers the tyre
 * input from the Newmark sums, so it runs on the pool's signal-less
 * models). ride NULL: qc_roadpool_simulate. */
int qc_roadpool_simulate_ride(const qc_roadpool *pool, const qc_exec *exec, size_t first, size_t n,
                              const double *x, double *aw, double *ws_max, qc_ride *ride);

/* The failure probability's interval when samples 0..n-1 ran on a pool of
 * `size` roads (the mapping of qc_roadpool_road_of): the samples on one road
 * share its realisation, so they are not independent, and the Wilson
 * interval of *st (qc_mc_stats_compute) is too narrow. With f_r failures
 * among the n_r samples of road r and p = sum f_r / n, the cluster-robust
 * variance is V = size / (size - 1) sum_r (f_r - p n_r)^2 / n^2, and the
 * interval is the Wilson interval at the effective sample size n / deff,
 * with the design effect deff = max(1, V n / (p (1 - p))) (deff = 1 when p
 * is 0 or 1). Sets
 * st->road_clusters = size and st->p_fail_lo_roads / _hi_roads. */
void qc_roadpool_cluster_ci(const double *ws_max, size_t n, int size, double ws_crit,
                            qc_mc_stats *st);

#endif
