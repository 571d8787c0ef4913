/*
 * constraints.c - the chance constraints of a job and the run's verdict
 * (see constraints.h).
 */
#include "constraints.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline.h"
#include "roadpool.h"
#include "verify.h"

static const char *const names[QC_NOUTPUTS] = {"ws_max", "dtl", "dtl_max", "liftoff",
                                               "aw",     "vdv", "mtvv",    "crest"};
static const char *const units[QC_NOUTPUTS] = {"m", "", "", "", "m/s^2", "m/s^1.75", "m/s^2", ""};
static const int ride_of[QC_NOUTPUTS] = {-1, QC_RIDE_DTL, QC_RIDE_DTL_MAX, QC_RIDE_LIFTOFF,
                                         -1, QC_RIDE_VDV, QC_RIDE_MTVV,    QC_RIDE_CREST};

const char *qc_output_name(int o)
{
    return o >= 0 && o < QC_NOUTPUTS ? names[o] : NULL;
}

int qc_output_by_name(const char *s)
{
    for (int o = 0; s && o < QC_NOUTPUTS; o++)
        if (strcmp(s, names[o]) == 0)
            return o;
    return -1;
}

const char *qc_output_unit(int o)
{
    return o >= 0 && o < QC_NOUTPUTS ? units[o] : "";
}

int qc_output_ride(int o)
{
    return o >= 0 && o < QC_NOUTPUTS ? ride_of[o] : -1;
}

int qc_cons_needs_ride(const qc_job *job)
{
    for (int c = 0; c < job->ncons; c++)
        if (qc_output_ride(job->cons[c].output) >= 0)
            return 1;
    return 0;
}

static double positive(double v)
{
    return v > 0 ? v : 0.0;
}

void qc_cons_output_moments(const qc_job *job, const qc_ensemble *e, const double mu[QC_NX],
                            const double sd[QC_NX], size_t n, const qc_ride *ride, size_t first,
                            const qc_moments *m, int output, double *mean, double *std)
{
    int f = qc_output_ride(output);
    if (output == QC_OUT_AW) {
        *mean = m->aw_mean;
        *std = m->aw_std;
    } else if (f >= 0) {
        qc_ens_ride_moments(e, job, mu, sd, n, ride, first, f, mean, std);
    } else {
        *mean = m->ws_mean;
        *std = m->ws_std;
    }
}

double qc_cons_robust_violation(const qc_job *job, const qc_ensemble *e, const double mu[QC_NX],
                                const double sd[QC_NX], size_t n, const qc_ride *ride, size_t first,
                                const qc_moments *m, double z_r)
{
    if (job->ncons == 0)
        return qc_taylor_violation(m, z_r, job->ws_crit);
    double total = 0;
    for (int c = 0; c < job->ncons; c++) {
        const qc_constraint *k = &job->cons[c];
        double mean, std;
        qc_cons_output_moments(job, e, mu, sd, n, ride, first, m, k->output, &mean, &std);
        double v = positive(mean + qc_normal_ppf(k->reliability) * std - k->max);
        total += isfinite(v) ? v : INFINITY;
    }
    return total;
}

/* The value of constraint output o of one evaluation. */
static double value_of(int o, double aw, double ws, const qc_ride *r)
{
    int f = qc_output_ride(o);
    return o == QC_OUT_AW ? aw : (f >= 0 ? (r ? r->v[f] : NAN) : ws);
}

double qc_cons_mean_violation(const qc_job *job, double aw, double ws, const qc_ride *r)
{
    if (job->ncons == 0)
        return ws > job->ws_crit ? ws - job->ws_crit : 0.0;
    double total = 0;
    for (int c = 0; c < job->ncons; c++) {
        double v = value_of(job->cons[c].output, aw, ws, r);
        total += isfinite(v) ? positive(v - job->cons[c].max) : INFINITY;
    }
    return total;
}

/* A sample fails constraint k when its value exceeds max (a value that is
 * not finite fails too). */
static int fails(const qc_constraint *k, double aw, double ws, const qc_ride *r)
{
    double v = value_of(k->output, aw, ws, r);
    return !(v <= k->max);
}

void qc_cons_design_result(const qc_job *job, const qc_moments *taylor, const qc_ride_result *ride,
                           const double *aw, const double *ws, const qc_ride *mc_ride, size_t n,
                           int pool, qc_cons_design *out)
{
    memset(out, 0, sizeof *out);
    out->n = job->ncons;
    for (int c = 0; c < job->ncons; c++) {
        const qc_constraint *k = &job->cons[c];
        qc_cons_result *r = &out->c[c];
        int f = qc_output_ride(k->output);
        r->mean = k->output == QC_OUT_AW ? taylor->aw_mean
                  : f >= 0               ? (ride ? ride->mean.v[f] : NAN)
                                         : taylor->ws_mean;
        r->std = k->output == QC_OUT_AW ? taylor->aw_std
                 : f >= 0               ? (ride ? ride->std.v[f] : NAN)
                                        : taylor->ws_std;
        r->taylor_p_fail = qc_moments_p_fail(r->mean, r->std, k->max);
        r->violation = positive(r->mean + qc_normal_ppf(k->reliability) * r->std - k->max);
        r->samples = (long)n;
        for (size_t i = 0; i < n; i++)
            r->failures += fails(k, aw[i], ws[i], mc_ride ? &mc_ride[i] : NULL);
        r->mc_p_fail = n ? (double)r->failures / (double)n : NAN;
        qc_wilson(r->failures, (long)n, &r->mc_lo, &r->mc_hi);
        if (pool > 0) {
            /* Fresh roads: the samples on one road are a cluster. */
            qc_mc_stats s;
            memset(&s, 0, sizeof s);
            double *v = f >= 0 ? malloc((n ? n : 1) * sizeof *v) : NULL;
            for (size_t i = 0; v && i < n; i++)
                v[i] = mc_ride ? mc_ride[i].v[f] : NAN;
            if (f < 0 || v) {
                qc_roadpool_cluster_ci(f >= 0                   ? v
                                       : k->output == QC_OUT_AW ? aw
                                                                : ws,
                                       n, pool, k->max, &s);
                r->mc_lo = s.p_fail_lo_roads;
                r->mc_hi = s.p_fail_hi_roads;
            } else {
                r->mc_lo = 0; /* no memory: the widest honest interval */
                r->mc_hi = 1;
            }
            free(v);
        }
    }
    for (size_t i = 0; i < n && job->ncons; i++) {
        int any = 0;
        for (int c = 0; c < job->ncons; c++)
            any |= fails(&job->cons[c], aw[i], ws[i], mc_ride ? &mc_ride[i] : NULL);
        out->sys_failures += any;
    }
    out->sys_p_fail = n ? (double)out->sys_failures / (double)n : NAN;
    qc_wilson(out->sys_failures, (long)n, &out->sys_lo, &out->sys_hi);
}

int qc_cons_mc_pass(const qc_job *job, const double *aw, const double *ws, const qc_ride *ride,
                    size_t n)
{
    for (int c = 0; c < job->ncons; c++) {
        long k = 0;
        for (size_t i = 0; i < n; i++)
            k += fails(&job->cons[c], aw[i], ws[i], ride ? &ride[i] : NULL);
        if (!qc_verify_passes((double)k / (double)n, 1.0 - job->cons[c].reliability))
            return 0;
    }
    return 1;
}

double qc_cons_mc_excess(const qc_job *job, const double *aw, const double *ws, const qc_ride *ride,
                         size_t n)
{
    double worst = -INFINITY;
    for (int c = 0; c < job->ncons; c++) {
        long k = 0;
        for (size_t i = 0; i < n; i++)
            k += fails(&job->cons[c], aw[i], ws[i], ride ? &ride[i] : NULL);
        double e = (double)k / (double)n - (1.0 - job->cons[c].reliability);
        worst = e > worst ? e : worst;
    }
    return worst;
}

/* ---- the verdict ---------------------------------------------------------- */

static void add_warning(qc_result *r, const char *code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void add_warning(qc_result *r, const char *code, const char *fmt, ...)
{
    if (r->nwarnings >= QC_MAX_WARNINGS)
        return;
    qc_warning *w = &r->warnings[r->nwarnings++];
    snprintf(w->code, sizeof w->code, "%s", code);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(w->message, sizeof w->message, fmt, ap);
    va_end(ap);
}

/* "constraint 2 (dtl <= 0.08 at reliability 0.9)". */
static void describe(const qc_job *job, int c, char *buf, size_t n)
{
    const qc_constraint *k = &job->cons[c];
    const char *u = qc_output_unit(k->output);
    snprintf(buf, n, "constraint %d (%s <= %.4g%s%s at reliability %.4g)", c + 1,
             qc_output_name(k->output), k->max, *u ? " " : "", u, k->reliability);
}

/* Every constraint, described, in buf. */
static void describe_all(const qc_job *job, char *buf, size_t n)
{
    size_t len = 0;
    buf[0] = '\0';
    for (int c = 0; c < job->ncons && len < n; c++) {
        char one[128];
        describe(job, c, one, sizeof one);
        int w = snprintf(buf + len, n - len, "%s%s", c ? ", " : "", one);
        len += w > 0 ? (size_t)w : 0;
    }
}

/* The verdict with "constraints" (ncons > 0): the same codes as the
 * paper's, each naming its constraints. */
static void verdict_constraints(const qc_job *job, int any, long a_index, const double *front_viol,
                                int has_verify, const qc_verify_result *vr, double pso_viol,
                                qc_result *r)
{
    char all[QC_MAX_CONSTRAINTS * 128];
    describe_all(job, all, sizeof all);
    int fresh = job->monte_carlo.roads == QC_ROADS_FRESH;
    if (!any) {
        r->feasible = 0;
        add_warning(r, "no-feasible-design",
                    "no design on the robust front meets every constraint under the uq "
                    "approximation (%s); design A is the least violating one (total violation "
                    "%.4g). Widen the bounds, or relax the constraints.",
                    all, a_index >= 0 ? front_viol[a_index] : NAN);
    }
    const qc_cons_design *A = &r->designs[QC_DESIGN_ROBUST].cons;
    for (int c = 0; c < A->n; c++) {
        const qc_cons_result *k = &A->c[c];
        double target = 1.0 - job->cons[c].reliability;
        if (!(k->mc_lo > target))
            continue;
        char one[128];
        describe(job, c, one, sizeof one);
        r->feasible = 0;
        add_warning(r, "robust-design-misses-target",
                    "%s: design A fails in %.2f %% of the Monte Carlo samples%s (95 %% interval "
                    "%.2f-%.2f %%, %ld samples) against a target of at most %.2f %%; the "
                    "approximation it was chosen by promised %.2f %%.",
                    one, 100 * k->mc_p_fail, fresh ? " on fresh roads" : "", 100 * k->mc_lo,
                    100 * k->mc_hi, k->samples, 100 * target, 100 * k->taylor_p_fail);
    }
    if (has_verify && vr->ncand > 0 && !vr->any_passed)
        add_warning(r, "verification-failed",
                    "none of the %zu verified front designs kept every constraint's target in "
                    "its Monte Carlo (%ld samples each; %s); design A is the one whose worst "
                    "constraint misses its target by the least.",
                    vr->ncand, vr->samples, all);
    if (pso_viol > 0)
        add_warning(r, "deterministic-design-infeasible",
                    "the deterministic optimizer found no design that meets every constraint at "
                    "the mean parameters (%s); design B is the least violating one (total "
                    "violation %.4g).",
                    all, pso_viol);
}

/* The verdict on the run, in plain words. The job succeeded either way; a
 * design that is not what it claims is flagged here:
 *   no-feasible-design          no front member meets the constraint (the
 *                               Taylor reliability): A is the least violating;
 *   robust-design-misses-target A's Monte Carlo failure probability is
 *                               significantly above 1 - reliability: the lower
 *                               end of its 95 % Wilson interval is above it
 *                               (on fresh roads, of the interval that counts
 *                               the samples on one road as a cluster); a
 *                               point estimate just above, within the
 *                               sampling error, is not flagged;
 *   verification-failed         robust.verify ran and no candidate kept its
 *                               target: A is the one with the lowest Pf;
 *   deterministic-design-infeasible  the PSO found no design with ws_max <=
 *                               ws_crit at the mean parameters: B is the
 *                               least violating.
 * feasible = neither of the first two. With "constraints" the same codes,
 * per constraint where it is one constraint's (verdict_constraints). */
/* The approximation the job's uq.method makes, as the warnings name it. */
static const char *uq_label(const qc_job *job)
{
    return job->uq.method == QC_UQ_UNSCENTED      ? "unscented"
           : job->uq.method == QC_UQ_TAYLOR_SIGMA ? "Taylor (k sigma)"
                                                  : "Taylor";
}

void qc_cons_verdict(const qc_job *job, const double *front_viol, size_t nfront, long a_index,
                     int has_verify, const qc_verify_result *vr, double pso_viol, qc_result *r)
{
    int fresh = job->monte_carlo.roads == QC_ROADS_FRESH;
    const char *roads = fresh ? " on fresh roads" : "";
    double target = 1.0 - job->reliability;
    int any = 0;
    for (size_t i = 0; i < nfront; i++)
        any |= front_viol[i] == 0;
    r->feasible = 1;
    if (job->ncons > 0) {
        verdict_constraints(job, any, a_index, front_viol, has_verify, vr, pso_viol, r);
        return;
    }
    if (!any) {
        r->feasible = 0;
        add_warning(r, "no-feasible-design",
                    "no design on the robust front meets the reliability constraint "
                    "(P(ws_max <= %.4g m) >= %.4g under the %s approximation); design A is "
                    "the least violating one (by %.4g m)%s. Widen the bounds, or relax ws_crit "
                    "or reliability.",
                    job->ws_crit, job->reliability, uq_label(job),
                    a_index >= 0 ? front_viol[a_index] : NAN,
                    has_verify ? "; verification had no feasible candidate to check" : "");
    }
    const qc_design_result *A = &r->designs[QC_DESIGN_ROBUST];
    /* On fresh roads the samples sharing a road are not independent: the
     * interval that counts them as clusters decides. */
    double lo = fresh ? A->mc.p_fail_lo_roads : A->mc.p_fail_lo;
    double hi = fresh ? A->mc.p_fail_hi_roads : A->mc.p_fail_hi;
    if (lo > target) {
        r->feasible = 0;
        add_warning(r, "robust-design-misses-target",
                    "design A fails in %.2f %% of the Monte Carlo samples%s (95 %% interval "
                    "%.2f-%.2f %%, %ld samples%s) against a target of at most %.2f %%; the "
                    "%s approximation it was chosen by promised %.2f %%.%s",
                    100 * A->mc.p_fail, roads, 100 * lo, 100 * hi, A->mc.samples,
                    fresh ? ", the samples on one road counted as a cluster" : "", 100 * target,
                    uq_label(job), 100 * A->taylor.p_fail,
                    has_verify || !any ? ""
                                       : " Turn on robust.verify to check the best front designs "
                                         "by Monte Carlo before A is chosen.");
    }
    if (has_verify && vr->ncand > 0 && !vr->any_passed) {
        const qc_verify_candidate *c = &vr->cand[vr->chosen];
        add_warning(r, "verification-failed",
                    "none of the %zu verified front designs kept a Monte Carlo failure "
                    "probability of at most %.2f %% (%ld samples each%s); design A is the one "
                    "with the lowest, %.2f %% (95 %% interval %.2f-%.2f %%).",
                    vr->ncand, 100 * target, vr->samples, roads, 100 * c->mc.p_fail,
                    100 * c->mc.p_fail_lo, 100 * c->mc.p_fail_hi);
    }
    if (pso_viol > 0)
        add_warning(r, "deterministic-design-infeasible",
                    "the deterministic optimizer found no design with ws_max <= %.4g m at the "
                    "mean parameters; design B is the least violating one (ws_max %.4g m).",
                    job->ws_crit, r->designs[QC_DESIGN_DETERMINISTIC].ws_max);
}
