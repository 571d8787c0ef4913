/*
 * pso.h - single-objective constrained PSO (NUMERICS.md section 5): inertia,
 * Clerc constriction, turbulence kicks for stalled particles, a relative stop
 * tolerance over a window of iterations. Ask/tell like moqpso.h: the caller
 * evaluates the asked positions (one objective and a violation each) and
 * tells them back. Ranking is the feasibility rule: feasible beats
 * infeasible, then the lower objective (feasible) or lower violation.
 */
#ifndef QC_PSO_H
#define QC_PSO_H

#include <stddef.h>

#include "buf.h"
#include "job.h"
#include "qc_error.h"

typedef struct qc_pso qc_pso;

typedef struct qc_pso_params {
    int dim;
    const double *lo, *hi; /* copied */
    qc_pso_spec spec;
    long cost; /* simulations per evaluation */
} qc_pso_params;

int qc_pso_create(const qc_pso_params *p, unsigned long long seed, qc_pso **out, qc_error *err);
void qc_pso_free(qc_pso *o);
const double *qc_pso_ask(const qc_pso *o, size_t *n);
/* f and viol have n entries. QC_CONTINUE, QC_OK (budget spent or tolerance
 * met) or an error. */
int qc_pso_tell(qc_pso *o, const double *f, const double *viol, qc_error *err);
long qc_pso_iteration(const qc_pso *o);
long qc_pso_simulations(const qc_pso *o);
long qc_pso_budget_used_max(const qc_pso *o);
/* Best point so far: x (dim, borrowed), its objective and violation. */
const double *qc_pso_best(const qc_pso *o, double *f, double *viol);
int qc_pso_converged(const qc_pso *o); /* 1 when stopped by the tolerance */
int qc_pso_save(const qc_pso *o, qc_buf *b);
int qc_pso_load(const qc_pso_params *p, qc_reader *r, qc_pso **out, qc_error *err);

#endif
