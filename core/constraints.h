/*
 * constraints.h - the chance constraints of a job ("constraints", issue 20
 * section 2; docs/ride.md, "Constraints"): their outputs, their moments and
 * violations for the optimizers, their Monte Carlo failure probabilities,
 * and the run's verdict on them.
 *
 * A constraint is P(output <= max) >= reliability on one of the outputs
 * below. A job without "constraints" (ncons = 0) has the paper's single
 * constraint on ws_max from ws_crit and reliability, and every function here
 * then reduces to the expression pipeline.c used before, so such a job keeps
 * its numbers bit for bit.
 *
 * Moments: ws_max and aw are the job's qc_moments (its uq.method, the law of
 * total variance over K roads, the spectral road spread of ws_max); a ride
 * figure (ride.h) goes through qc_ens_moments as its own output, from the
 * same points' ride kernel pass. The probability is the normal
 * approximation, as for ws_max: Pf = Phi((mean - max) / std), and the
 * violation max(0, mean + z_R std - max), z_R = Phi^-1(reliability). The
 * optimizers see the sum of the violations (constrained domination on the
 * total); the deterministic PSO the sum of max(0, value - max) at the mean
 * parameters.
 *
 * Thread-safety: pure functions of their arguments.
 */
#ifndef QC_CONSTRAINTS_H
#define QC_CONSTRAINTS_H

#include <stddef.h>

#include "ensemble.h"
#include "job.h"
#include "ride.h"
#include "uq.h"

/* The outputs a constraint may name; numbers are appended, never reused. */
typedef enum qc_output {
    QC_OUT_WS_MAX = 0,  /* m */
    QC_OUT_DTL = 1,     /* RMS dynamic tyre load / static wheel load */
    QC_OUT_DTL_MAX = 2, /* max |F_d| / F_s */
    QC_OUT_LIFTOFF = 3, /* fraction of the time the tyre is off the road */
    QC_OUT_AW = 4,      /* m/s^2 */
    QC_OUT_VDV = 5,     /* m/s^1.75 */
    QC_OUT_MTVV = 6,    /* m/s^2 */
    QC_OUT_CREST = 7,   /* max |a_w(t)| / a_w */
    QC_NOUTPUTS = 8
} qc_output;

/* "ws_max", "dtl", ...; NULL outside 0..QC_NOUTPUTS-1. */
const char *qc_output_name(int o);
/* The output named s (qc_output), or -1. */
int qc_output_by_name(const char *s);
/* Its unit ("m", "m/s^2", "" for a ratio). */
const char *qc_output_unit(int o);
/* The ride.h figure of output o (QC_RIDE_*), or -1 for ws_max and aw. */
int qc_output_ride(int o);

/* 1 when some constraint names a ride figure (objectives.h's
 * qc_ride_needed says whether the simulations run the ride kernel). */
int qc_cons_needs_ride(const qc_job *job);

/* Mean and std of output (qc_output) of the design whose uq points are
 * points first .. first + 14 of a qc_ens_all(_ride) call over n points (the
 * ride figures in ride, in its layout; NULL when no ride figure is needed);
 * m: the design's qc_ens_moments, which give ws_max and aw directly. A ride
 * figure goes through qc_ens_moments as its own output. */
void qc_cons_output_moments(const qc_job *job, const qc_ensemble *e, const double mu[QC_NX],
                            const double sd[QC_NX], size_t n, const qc_ride *ride, size_t first,
                            const qc_moments *m, int output, double *mean, double *std);

/* Total violation of a robust design (arguments as qc_cons_output_moments),
 * z_r = Phi^-1(job->reliability). ncons = 0: qc_taylor_violation(m, z_r,
 * ws_crit). */
double qc_cons_robust_violation(const qc_job *job, const qc_ensemble *e, const double mu[QC_NX],
                                const double sd[QC_NX], size_t n, const qc_ride *ride, size_t first,
                                const qc_moments *m, double z_r);

/* Total violation at the mean parameters of values aw, ws (averaged over the
 * roads) and the ride figures r (NULL when not needed). */
double qc_cons_mean_violation(const qc_job *job, double aw, double ws, const qc_ride *r);

/* One constraint of one design in the result. */
typedef struct qc_cons_result {
    double mean, std;     /* by the job's uq method */
    double taylor_p_fail; /* normal approximation of P(output > max) */
    double violation;     /* max(0, mean + z_R std - max) */
    long samples, failures;
    double mc_p_fail;    /* failures / samples */
    double mc_lo, mc_hi; /* 95 % Wilson interval (fresh roads: the road-cluster one) */
} qc_cons_result;

typedef struct qc_cons_design {
    int n; /* job->ncons; 0: no block in the result */
    qc_cons_result c[QC_MAX_CONSTRAINTS];
    long sys_failures; /* samples where any constraint fails */
    double sys_p_fail, sys_lo, sys_hi;
} qc_cons_design;

/* Design d's block from its moments (taylor: the job's qc_moments; ride: the
 * ridetrack moments, NULL when no ride figure is constrained) and its n
 * Monte Carlo samples (aw, ws, mc_ride; mc_ride NULL likewise). pool: the
 * fresh-road pool size (0 on the job's road). */
void qc_cons_design_result(const qc_job *job, const qc_moments *taylor, const qc_ride_result *ride,
                           const double *aw, const double *ws, const qc_ride *mc_ride, size_t n,
                           int pool, qc_cons_design *out);

/* 1 when n Monte Carlo samples keep every constraint's target
 * (failures / n <= 1 - reliability, qc_verify_passes). */
int qc_cons_mc_pass(const qc_job *job, const double *aw, const double *ws, const qc_ride *ride,
                    size_t n);

/* The largest failures / n - (1 - reliability) over the constraints: how
 * far the worst one misses its target (<= 0: every one keeps it). */
double qc_cons_mc_excess(const qc_job *job, const double *aw, const double *ws, const qc_ride *ride,
                         size_t n);

struct qc_result;
struct qc_verify_result;
/* The verdict (feasible, warnings) on the run's result r whose designs are
 * filled in: front_viol of the nfront front members, a_index design A's,
 * the verification's outcome (vr, when has_verify), the PSO's violation.
 * pipeline.h lists the warning codes; with constraints, every warning names
 * the constraints it is about. */
void qc_cons_verdict(const qc_job *job, const double *front_viol, size_t nfront, long a_index,
                     int has_verify, const struct qc_verify_result *vr, double pso_viol,
                     struct qc_result *r);

#endif
