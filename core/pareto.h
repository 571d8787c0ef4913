/*
 * pareto.h - two-objective helpers: constrained domination, 2-D hypervolume,
 * IGD and crowding distance. Pure functions over caller arrays.
 */
#ifndef QC_PARETO_H
#define QC_PARETO_H

#include <stddef.h>

/* 1 when a constrained-dominates b (minimisation; viol >= 0, 0 = feasible).
 * Feasible beats infeasible; of two infeasible points the smaller violation
 * wins; equal violations and feasible pairs compare by Pareto domination. */
int qc_pareto_dominates(const double *fa, double va, const double *fb, double vb);

/* Hypervolume dominated by the n points f (n x 2) and bounded by ref; points
 * not strictly better than ref in both objectives (and NaN points) contribute
 * nothing, dominated points add nothing. Never fails: large sets are sorted
 * in a temporary index, and without memory it falls back to an O(n^2) scan. */
double qc_pareto_hypervolume(const double *f, size_t n, const double ref[2]);

/* Inverted generational distance: mean over the m reference points of the
 * Euclidean distance to the nearest of the n points (INFINITY when n = 0,
 * 0 when m = 0). O(n m). */
double qc_pareto_igd(const double *f, size_t n, const double *ref_front, size_t m);

/* Crowding distance of each of n points (out[n]); the extremes get INFINITY.
 * Objectives are normalised by their range over the set; an objective with a
 * zero range contributes 0 (its extremes are not marked); with n <= 2 every
 * point gets INFINITY. Ties in an objective are ordered by index, so the
 * result is fully determined by f. Never fails (see the hypervolume). */
void qc_pareto_crowding(const double *f, size_t n, double *out);

/* The same with a caller workspace idx[n]: no allocation, O(n log n). */
void qc_pareto_crowding_ws(const double *f, size_t n, double *out, size_t *idx);

/* The hypervolume of the feasible points of f (n x 2; viol[i] = 0) after
 * (f - lo) / scale, against ref: the pipeline's indicator on a front
 * normalised to its feasible range. NaN when out of memory. */
double qc_pareto_hypervolume_scaled(const double *f, const double *viol, size_t n,
                                    const double lo[2], const double scale[2], const double ref[2]);

/* The range of the feasible points of f: lo[o] their minimum, scale[o]
 * max - min (or |lo| or 1 when that is 0); *any = 1 when there is one. */
void qc_pareto_feasible_range(const double *f, const double *viol, size_t n, double lo[2],
                              double scale[2], int *any);

#endif
