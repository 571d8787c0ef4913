/*
 * rng.h - the seeded pseudo-random generator of core/.
 *
 * xoshiro256** (Blackman & Vigna, 2018): 256 bits of state, period 2^256 - 1,
 * passes BigCrush. The state is seeded from one 64-bit seed by SplitMix64 so
 * that nearby seeds give unrelated streams. The state is a plain struct the
 * caller owns; it serialises as four 64-bit words (checkpoints store it).
 * No global state: two generators with the same seed give the same stream.
 */
#ifndef QC_RNG_H
#define QC_RNG_H

#include <stdint.h>

typedef struct qc_rng {
    uint64_t s[4];
} qc_rng;

/* Seed the generator; every seed (0 included) gives a valid, distinct state. */
void qc_rng_seed(qc_rng *r, uint64_t seed);

/* Next 64 random bits. */
uint64_t qc_rng_next(qc_rng *r);

/* Uniform double in [0, 1) with 53 random bits. */
double qc_rng_uniform(qc_rng *r);

/* Uniform double in (0, 1): never 0, for logarithms. */
double qc_rng_uniform_pos(qc_rng *r);

/* Uniform integer in [0, n), n >= 1, without modulo bias. */
uint64_t qc_rng_below(qc_rng *r, uint64_t n);

/* The independent streams a job's seed is split into: one generator seeded
 * with the job seed draws one 64-bit stream seed per phase, in this order,
 * so that a phase's draws never depend on how many another phase made.
 * New streams are only ever appended (existing results must not move). */
typedef enum qc_stream {
    QC_STREAM_ROBUST = 0,        /* the multi-objective optimizer */
    QC_STREAM_DETERMINISTIC = 1, /* the single-objective PSO */
    QC_STREAM_MONTE_CARLO = 2,   /* the validation sample matrix */
    QC_STREAM_ROAD_SPREAD = 3,   /* spectral Monte Carlo: the road-to-road draw of ws_max */
    QC_STREAM_FRESH_ROADS = 4,   /* road seeds of the validation's fresh-road pool */
    QC_STREAM_VERIFY = 5,        /* the verification sample matrix (robust.verify) */
    QC_STREAM_VERIFY_ROADS = 6,  /* road seeds of the verification's fresh-road pool */
    QC_STREAM_RIDE_SPREAD = 7,   /* spectral Monte Carlo: the road-to-road draw of dtl */
    QC_NSTREAMS = 8
} qc_stream;

/* Seed of stream `which` derived from `seed`. */
uint64_t qc_rng_stream_seed(uint64_t seed, qc_stream which);

#endif
