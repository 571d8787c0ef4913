/*
 * nsga2.h - NSGA-II (Deb, Pratap, Agarwal & Meyarivan 2002) with Deb's
 * constraint handling, as an ask/tell state object with the same contract as
 * qc_moqpso (moqpso.h):
 *
 *     qc_nsga2 *o; qc_nsga2_create(&params, seed, &o, &err);
 *     for (;;) {
 *         size_t n; const double *x = qc_nsga2_ask(o, &n);    // n x dim positions
 *         ... evaluate f (n x 2), violation (n), aux (n x naux) in parallel ...
 *         int rc = qc_nsga2_tell(o, f, viol, aux, &err);
 *         if (rc != QC_CONTINUE) break;                       // QC_OK: budget spent
 *         ... progress, cancellation, checkpoint (qc_nsga2_save) ...
 *     }
 *     archive: qc_nsga2_archive_size / _archive_x / _archive_f / ...
 *
 * One evaluation is one generation of `population` points, costing
 * population x cost simulations; the optimizer stops when the next
 * generation would exceed budget simulations. Minimisation of both
 * objectives, violation 0 = feasible. Every random draw comes from the
 * object's own generator inside create and tell, in a fixed order (nsga2.c
 * says which); evaluation consumes none, so results do not depend on where or
 * on how many threads the caller evaluates. aux values travel with each
 * point and are never looked at.
 *
 * The building blocks (sorting, crowding, tournament, SBX, mutation) are
 * exported too, for the tests and for anyone who wants them alone.
 */
#ifndef QC_NSGA2_H
#define QC_NSGA2_H

#include <stddef.h>

#include "buf.h"
#include "qc_error.h"
#include "rng.h"

typedef struct qc_nsga2 qc_nsga2;

typedef struct qc_nsga2_params {
    int dim;          /* decision variables, 1..QC_MAX_DIMENSIONS */
    const double *lo; /* dim lower bounds (copied) */
    const double *hi; /* dim upper bounds (copied) */
    int population;   /* N, 2..QC_MAX_PARTICLES (robust.particles) */
    long budget;      /* simulations, >= population x cost */
    long cost;        /* simulations per evaluated point */
    int naux;         /* extra values carried per point, 0..8 */
    double eta_c;     /* SBX distribution index (Deb: 20), 0..1000 */
    double p_c;       /* SBX probability per pair (Deb: 0.9), 0..1 */
    double eta_m;     /* polynomial mutation index (Deb: 20), 0..1000 */
    double p_m;       /* mutation probability per variable (Deb: 1/dim), 0..1 */
} qc_nsga2_params;

/* Deb's settings for a problem of dim variables, population and budget
 * filled in by the caller afterwards. */
qc_nsga2_params qc_nsga2_deb(int dim, const double *lo, const double *hi);

/* Create the optimizer and draw the initial population (the first ask).
 * Returns QC_OK, QC_EINVAL (err names the parameter) or QC_ENOMEM. *out is
 * freed with qc_nsga2_free (which accepts NULL). */
int qc_nsga2_create(const qc_nsga2_params *p, unsigned long long seed, qc_nsga2 **out,
                    qc_error *err);
void qc_nsga2_free(qc_nsga2 *o);

/* Positions waiting for evaluation (borrowed, valid until the next tell);
 * NULL and *n = 0 once finished. */
const double *qc_nsga2_ask(const qc_nsga2 *o, size_t *n);

/* Give the objectives of the asked positions: f n x 2, viol n (>= 0), aux
 * n x naux (NULL when naux = 0). Runs the (mu + lambda) survival, then, while
 * budget remains, breeds the next generation. Returns QC_CONTINUE, QC_OK when
 * done, or an error that leaves the state as it was (QC_ENUMERIC for a
 * non-finite value, QC_EINVAL for a negative violation or a finished object). */
int qc_nsga2_tell(qc_nsga2 *o, const double *f, const double *viol, const double *aux,
                  qc_error *err);

long qc_nsga2_iteration(const qc_nsga2 *o);       /* generations told so far */
long qc_nsga2_simulations(const qc_nsga2 *o);     /* simulations told so far */
long qc_nsga2_budget_used_max(const qc_nsga2 *o); /* simulations when finished */

/* The archive: the constrained non-dominated members (rank 0) of the current
 * population, exact duplicates (same objectives and violation) dropped, in
 * population order: k <= population points; x k x dim, f k x 2, viol k, aux
 * k x naux (NULL when naux = 0). Borrowed until the next tell. Empty before
 * the first tell. */
size_t qc_nsga2_archive_size(const qc_nsga2 *o);
const double *qc_nsga2_archive_x(const qc_nsga2 *o);
const double *qc_nsga2_archive_f(const qc_nsga2 *o);
const double *qc_nsga2_archive_viol(const qc_nsga2 *o);
const double *qc_nsga2_archive_aux(const qc_nsga2 *o);

/* Whole state (population, pending offspring, generator, counters) to bytes
 * and back; a restored object continues bit-identically. load checks that p
 * matches the saved parameters (QC_EFORMAT otherwise, also for a truncated
 * or inconsistent checkpoint). save returns QC_OK or QC_ENOMEM. */
int qc_nsga2_save(const qc_nsga2 *o, qc_buf *b);
int qc_nsga2_load(const qc_nsga2_params *p, qc_reader *r, qc_nsga2 **out, qc_error *err);

/* --- building blocks -------------------------------------------------------- */

/* Fast non-dominated sort of m points (f m x 2, viol m) under constrained
 * domination (qc_pareto_dominates): rank[i] = 0 for the first front, 1 for
 * the next, ... Returns the number of fronts, or -1 without memory. */
int qc_nsga2_rank(const double *f, const double *viol, size_t m, int *rank);

/* Crowding distance of each point within its front (rank as above), by
 * qc_pareto_crowding: the extremes of a front, and every member of a front of
 * one or two, get INFINITY. Returns 0, or -1 without memory. */
int qc_nsga2_crowding(const double *f, const int *rank, size_t m, double *crowd);

/* Deb's constrained binary tournament between a and b: a feasible point
 * beats an infeasible one, of two infeasible points the smaller violation
 * wins, then the lower rank, then the larger crowding distance; a full tie is
 * settled by one draw (a when it is < 0.5). Returns a or b. */
size_t qc_nsga2_tournament(size_t a, size_t b, const double *viol, const int *rank,
                           const double *crowd, qc_rng *rng);

/* Bounded SBX (Deb & Agrawal 1995; Deb's bounded form): with probability p_c
 * (one draw) each variable, with probability 1/2 (one draw) and when the
 * parents differ by more than 1e-14, gets the two spread children (one draw
 * for the spread, one for which child takes which); c1 and c2 start as
 * copies of p1 and p2 and always stay in [lo, hi]. */
void qc_nsga2_sbx(const double *p1, const double *p2, const double *lo, const double *hi, int dim,
                  double eta_c, double p_c, qc_rng *rng, double *c1, double *c2);

/* Polynomial mutation (Deb's bounded form), each variable with probability
 * p_m (one draw each, plus one for the perturbation); x stays in [lo, hi]. */
void qc_nsga2_mutate(double *x, const double *lo, const double *hi, int dim, double eta_m,
                     double p_m, qc_rng *rng);

#endif
