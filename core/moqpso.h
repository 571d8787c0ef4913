/*
 * moqpso.h - multi-objective quantum-behaved PSO with an external archive
 * (NUMERICS.md section 5), as an ask/tell state object.
 *
 * The caller drives the loop:
 *
 *     qc_moqpso *o; qc_moqpso_create(&params, seed, &o, &err);
 *     for (;;) {
 *         size_t n; const double *x = qc_moqpso_ask(o, &n);   // n x dim positions
 *         ... evaluate f (n x 2), violation (n), aux (n x naux) in parallel ...
 *         int rc = qc_moqpso_tell(o, f, viol, aux, &err);
 *         if (rc != QC_CONTINUE) break;                      // QC_OK: budget spent
 *         ... progress, cancellation, checkpoint (qc_moqpso_save) ...
 *     }
 *     archive: qc_moqpso_archive_size / _archive_x / _archive_f / ...
 *
 * Each told evaluation costs params.cost simulations; the optimizer stops when
 * the next swarm evaluation would exceed params.budget simulations. Every
 * random draw comes from the object's own generator, in a fixed order, inside
 * create and tell; evaluation consumes none, so results do not depend on how
 * or where the caller evaluates. Minimisation of both objectives; violation
 * 0 means feasible (constrained domination: feasible beats infeasible, lower
 * violation wins among infeasible, Pareto domination among feasible).
 * aux values travel with each point into the archive (the pipeline keeps
 * ws mean/std there) and are not looked at.
 */
#ifndef QC_MOQPSO_H
#define QC_MOQPSO_H

#include <stddef.h>

#include "buf.h"
#include "job.h"
#include "qc_error.h"

typedef struct qc_moqpso qc_moqpso;

typedef struct qc_moqpso_params {
    int dim;          /* decision variables, 1..QC_MAX_DIMENSIONS */
    const double *lo; /* dim lower bounds (copied) */
    const double *hi; /* dim upper bounds (copied) */
    qc_moqpso_spec spec;
    long cost; /* simulations per evaluation (15 for Taylor, 1 for ZDT) */
    int naux;  /* extra values carried per point, 0..8 */
    /* QC_MOQPSO_PAPER (0): the paper's MOQPSO, what {} runs;
     * QC_MOQPSO_IMPROVED (2): the improved variant (robust.algorithm "moqpso2"):
     * 40 % of each swarm's positions are polynomial mutations of archive
     * members ("scouts"), the rest QPSO particles with split extreme
     * followers, and on a constrained problem 4 of the scouts differential
     * moves at the archive's low-f1 extreme (moqpso.c's opening comment).
     * Same spec, same budget
     * accounting, still n = particles positions per ask. */
    int variant;
} qc_moqpso_params;

enum { QC_MOQPSO_PAPER = 0, QC_MOQPSO_IMPROVED = 2 };

/* Create the optimizer and draw the initial swarm. Returns QC_OK, QC_EINVAL
 * (with err naming the parameter) or QC_ENOMEM. *out is freed with
 * qc_moqpso_free. */
int qc_moqpso_create(const qc_moqpso_params *p, unsigned long long seed, qc_moqpso **out,
                     qc_error *err);
void qc_moqpso_free(qc_moqpso *o);

/* Positions waiting for evaluation (borrowed, valid until the next tell). */
const double *qc_moqpso_ask(const qc_moqpso *o, size_t *n);

/* Give the objectives of the asked positions: f is n x 2, viol n (>= 0), aux
 * n x naux (NULL when naux = 0). Updates personal bests and the archive,
 * then draws the next positions. Returns QC_CONTINUE while budget remains,
 * QC_OK when done, or an error (non-finite objective: QC_ENUMERIC). */
int qc_moqpso_tell(qc_moqpso *o, const double *f, const double *viol, const double *aux,
                   qc_error *err);

long qc_moqpso_iteration(const qc_moqpso *o);       /* swarm evaluations told so far */
long qc_moqpso_simulations(const qc_moqpso *o);     /* simulations told so far */
long qc_moqpso_budget_used_max(const qc_moqpso *o); /* simulations when finished */

/* The archive (non-dominated set under constrained domination): k points,
 * x is k x dim, f is k x 2, viol k, aux k x naux; borrowed until next tell. */
size_t qc_moqpso_archive_size(const qc_moqpso *o);
const double *qc_moqpso_archive_x(const qc_moqpso *o);
const double *qc_moqpso_archive_f(const qc_moqpso *o);
const double *qc_moqpso_archive_viol(const qc_moqpso *o);
const double *qc_moqpso_archive_aux(const qc_moqpso *o);

/* Whole state (positions, personal bests, archive, generator, counters) to
 * bytes and back. A restored object continues bit-identically. load checks
 * that the params (variant included) match those saved (QC_EFORMAT
 * otherwise); checkpoints of the earlier qcmoq-1 and qcmoq-2 formats are
 * refused. */
int qc_moqpso_save(const qc_moqpso *o, qc_buf *b);
int qc_moqpso_load(const qc_moqpso_params *p, qc_reader *r, qc_moqpso **out, qc_error *err);

#endif
