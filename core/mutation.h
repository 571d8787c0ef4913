/*
 * mutation.h - Deb's bounded polynomial mutation of one coordinate, the one
 * implementation that NSGA-II (nsga2.c) and MOQPSO's improved variant
 * (moqpso.c, its scouts) share.
 *
 * Deb & Goyal 1996, in the bounded form (the perturbation's distribution
 * depends on the distance to each bound, so the result stays in [lo, hi]
 * up to rounding, which the final clamp removes): for u < 1/2
 *     dq = (2u + (1 - 2u)(1 - (y - lo)/w)^(eta+1))^(1/(eta+1)) - 1,
 * else
 *     dq = 1 - (2(1 - u) + 2(u - 1/2)(1 - (hi - y)/w)^(eta+1))^(1/(eta+1)),
 * w = hi - lo, and the result is y + dq w clamped to [lo, hi]. The caller
 * draws u (uniform in [0, 1)) from its own generator, so the draw order
 * stays the caller's.
 */
#ifndef QC_MUTATION_H
#define QC_MUTATION_H

/* The mutated value of y in [lo, hi] (lo < hi) with distribution index eta
 * for the uniform draw u. */
double qc_mutation_poly(double y, double lo, double hi, double eta, double u);

#endif
