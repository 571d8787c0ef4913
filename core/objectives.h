/*
 * objectives.h - the two objectives of the robust phase ("robust":
 * {"objectives": [...]}, issue 20 section 3; docs/ride.md, "Objectives").
 *
 * An objective is a statistic (mean, std or variance over the uncertain
 * parameters, by the job's uq method and its roads) of one of the outputs
 * constraints.h names. The default is the paper's pair, a_w mean and a_w
 * variance, and then qc_obj_values computes exactly the expressions the
 * pipeline used before (m.aw_mean and m.aw_std * m.aw_std), so the paper's
 * case keeps its numbers bit for bit. With [aw mean, dtl mean] the front is
 * the comfort - road-holding trade-off ("conflict diagram").
 *
 * Thread-safety: pure functions of their arguments.
 */
#ifndef QC_OBJECTIVES_H
#define QC_OBJECTIVES_H

#include <stddef.h>

#include "ensemble.h"
#include "job.h"
#include "ride.h"
#include "uq.h"

/* 1 when the job's objectives are the paper's (aw mean, aw variance). */
int qc_obj_is_default(const qc_job *job);

/* 1 when the robust, deterministic or Monte Carlo simulations must run the
 * ride kernel: a constraint or an objective names a ride figure. */
int qc_ride_needed(const qc_job *job);

/* "mean", "std", "variance"; NULL for another value. */
const char *qc_stat_name(int s);
/* The stat named s, or -1. */
int qc_stat_by_name(const char *s);

/* Objective o's name, "<output>_<stat>" ("aw_mean", "dtl_std"), into buf
 * (at least 24 bytes); returns buf. */
char *qc_obj_name(const qc_objective *o, char *buf, size_t len);
/* Its unit into buf: the output's, its square for a variance ("(m/s^2)^2"),
 * "" for a ratio. Returns buf. */
char *qc_obj_unit(const qc_objective *o, char *buf, size_t len);

/* The two objective values f[0], f[1] of the design whose uq points are
 * points first .. first + 14 of a qc_ens_all(_ride) call over n points (the
 * arguments of qc_cons_robust_violation; ride may be NULL when
 * !qc_ride_needed). m: its qc_ens_moments. */
void qc_obj_values(const qc_job *job, const qc_ensemble *e, const double mu[QC_NX],
                   const double sd[QC_NX], size_t n, const qc_ride *ride, size_t first,
                   const qc_moments *m, double f[2]);

#endif
