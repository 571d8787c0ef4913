/*
 * pareto.h - two-objective helpers: constrained domination, 2-D hypervolume,
 * IGD and crowding distance. Pure functions over caller arrays.
 */
#ifndef QC_PARETO_H
#define QC_PARETO_H

#include <stddef.h>

/* 1 when a constrained-dominates b (minimisation; viol >= 0, 0 = feasible). */
int qc_pareto_dominates(const double *fa, double va, const double *fb, double vb);

/* Hypervolume dominated by the n points f (n x 2) and bounded by ref; points
 * not strictly better than ref in both objectives contribute nothing. */
double qc_pareto_hypervolume(const double *f, size_t n, const double ref[2]);

/* Inverted generational distance: mean over the m reference points of the
 * Euclidean distance to the nearest of the n points. */
double qc_pareto_igd(const double *f, size_t n, const double *ref_front, size_t m);

/* Crowding distance of each of n points (out[n]); the extremes get INFINITY.
 * Objectives are normalised by their range over the set. */
void qc_pareto_crowding(const double *f, size_t n, double *out);

#endif
