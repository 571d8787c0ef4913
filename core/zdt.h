/*
 * zdt.h - the ZDT benchmark problems (Zitzler, Deb & Thiele 2000) and their
 * true fronts, for checking the multi-objective optimizer alone.
 */
#ifndef QC_ZDT_H
#define QC_ZDT_H

#include <stddef.h>

#include "job.h"

/* Bounds of variable i of problem p with n variables. */
void qc_zdt_bounds(qc_problem p, int n, double *lo, double *hi);
/* Objectives of x (n variables) into f[2]. */
void qc_zdt_eval(qc_problem p, int n, const double *x, double f[2]);
/* m points of the true front (m x 2), evenly spread in f1 over its parts. */
void qc_zdt_front(qc_problem p, size_t m, double *f);

#endif
