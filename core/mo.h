/*
 * mo.h - the multi-objective optimizer of the robust phase, whichever
 * algorithm the job chose (robust.algorithm): one ask/tell interface over
 * qc_moqpso (variants "moqpso" and "moqpso2") and qc_nsga2.
 *
 *     qc_mo *o; qc_mo_create(&params, seed, &o, &err);
 *     for (;;) {
 *         size_t n; const double *x = qc_mo_ask(o, &n);
 *         ... evaluate f (n x 2), viol (n), aux (n x naux) ...
 *         int rc = qc_mo_tell(o, f, viol, aux, &err);
 *         if (rc != QC_CONTINUE) break;
 *     }
 *
 * Every algorithm keeps the contract of moqpso.h: costs counted in
 * simulations (params.cost per point), the budget never exceeded, every
 * random draw from the object's own generator inside create and tell, a
 * checkpoint that resumes bit-identically, aux values carried with each
 * point into the archive. The archive is each algorithm's result set: MOQPSO's
 * bounded external archive (robust.archive points at most), NSGA-II's
 * non-dominated members of its final population (robust.particles at most).
 *
 * Design: a table of functions per algorithm (a qc_mo_type, private to mo.c,
 * in the manner of GSL's minimizer types); a qc_mo is the table plus the
 * algorithm's own object. Adding an algorithm is a new table and a new
 * qc_algorithm value (job.h).
 */
#ifndef QC_MO_H
#define QC_MO_H

#include <stddef.h>

#include "buf.h"
#include "job.h"
#include "qc_error.h"

typedef struct qc_mo qc_mo;

typedef struct qc_mo_params {
    int dim;             /* decision variables */
    const double *lo;    /* dim lower bounds (copied) */
    const double *hi;    /* dim upper bounds (copied) */
    qc_moqpso_spec spec; /* spec.algorithm chooses the algorithm; particles and budget
                            apply to all, the rest to MOQPSO only */
    long cost;           /* simulations per evaluated point */
    int naux;            /* extra values carried per point, 0..8 */
} qc_mo_params;

/* "moqpso", "moqpso2", "nsga2" (the job document's names), NULL for another
 * value. */
const char *qc_mo_name(qc_algorithm alg);

/* Create the optimizer of p->spec.algorithm and draw its first points.
 * Returns QC_OK, QC_EINVAL (unknown algorithm or a bad parameter; err names
 * it) or QC_ENOMEM. *out is freed with qc_mo_free (which accepts NULL). */
int qc_mo_create(const qc_mo_params *p, unsigned long long seed, qc_mo **out, qc_error *err);
void qc_mo_free(qc_mo *o);

qc_algorithm qc_mo_algorithm(const qc_mo *o);

/* Points waiting for evaluation, n x dim (borrowed until the next tell);
 * *n = 0 once finished. */
const double *qc_mo_ask(const qc_mo *o, size_t *n);

/* Objectives of the asked points: QC_CONTINUE, QC_OK when the budget is
 * spent, or an error that leaves the state unchanged. */
int qc_mo_tell(qc_mo *o, const double *f, const double *viol, const double *aux, qc_error *err);

long qc_mo_iteration(const qc_mo *o);       /* evaluations (swarms, generations) told */
long qc_mo_simulations(const qc_mo *o);     /* simulations told */
long qc_mo_budget_used_max(const qc_mo *o); /* simulations when finished */

/* The archive: k points, x k x dim, f k x 2, viol k, aux k x naux (NULL when
 * naux = 0); borrowed until the next tell. */
size_t qc_mo_archive_size(const qc_mo *o);
const double *qc_mo_archive_x(const qc_mo *o);
const double *qc_mo_archive_f(const qc_mo *o);
const double *qc_mo_archive_viol(const qc_mo *o);
const double *qc_mo_archive_aux(const qc_mo *o);

/* State to bytes: the algorithm's number, then its own checkpoint. load
 * refuses (QC_EFORMAT) a checkpoint of another algorithm or other params. */
int qc_mo_save(const qc_mo *o, qc_buf *b);
int qc_mo_load(const qc_mo_params *p, qc_reader *r, qc_mo **out, qc_error *err);

#endif
