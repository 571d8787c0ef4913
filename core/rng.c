/*
 * rng.c - xoshiro256** seeded by SplitMix64, written from the published
 * algorithm descriptions (Vigna, "Further scramblings of Marsaglia's xorshift
 * generators"; Steele et al., "Fast splittable pseudorandom number
 * generators").
 */
#include "rng.h"

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += UINT64_C(0x9E3779B97F4A7C15));
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

static inline uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

void qc_rng_seed(qc_rng *r, uint64_t seed)
{
    uint64_t x = seed;
    for (int i = 0; i < 4; i++)
        r->s[i] = splitmix64(&x);
    /* SplitMix64 cannot give four zero words, but keep the invariant explicit. */
    if ((r->s[0] | r->s[1] | r->s[2] | r->s[3]) == 0)
        r->s[0] = 1;
}

uint64_t qc_rng_next(qc_rng *r)
{
    uint64_t *s = r->s;
    const uint64_t result = rotl(s[1] * 5, 7) * 9;
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double qc_rng_uniform(qc_rng *r)
{
    return (double)(qc_rng_next(r) >> 11) * 0x1.0p-53;
}

double qc_rng_uniform_pos(qc_rng *r)
{
    /* (k + 0.5) / 2^53: symmetric about 1/2, never 0 or 1. */
    return ((double)(qc_rng_next(r) >> 11) + 0.5) * 0x1.0p-53;
}

uint64_t qc_rng_below(qc_rng *r, uint64_t n)
{
    /* Rejection of the top partial range keeps every value equally likely. */
    uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    uint64_t x;
    do {
        x = qc_rng_next(r);
    } while (x >= limit);
    return x % n;
}

uint64_t qc_rng_stream_seed(uint64_t seed, qc_stream which)
{
    qc_rng r;
    qc_rng_seed(&r, seed);
    uint64_t s = qc_rng_next(&r);
    for (int i = 0; i < (int)which; i++)
        s = qc_rng_next(&r);
    return s;
}
