/*
 * scenario.c - operating scenarios: the loops over them (scenario.h).
 *
 * DESIGN. Each scenario is evaluated by a pipeline of its own (an
 * "evaluator": pipeline.c's own evaluation code on the scenario's job, so
 * a scenario's numbers are exactly those of a plain job with its overrides
 * applied, and a future change to how pipeline.c evaluates a point, the
 * objectives of robust.objectives for one, reaches every scenario without
 * a second copy here). The run's pipeline keeps the optimizers, its
 * streams and its counters; the set only combines.
 *
 * Combination rules (docs/scenarios.md): with one scenario every combined
 * value is the scenario's own (no arithmetic, so the bytes stay the plain
 * job's); with several,
 *   objectives, a_w and every mean     sum_s w_s x_s ("worst": the robust
 *                                      and deterministic objectives take
 *                                      max_s instead)
 *   stds                               of the weighted mixture:
 *                                      sqrt(sum_s w_s (sd_s^2 + (m_s - m)^2))
 *   probabilities of failure           sum_s w_s pf_s (the car's use), with
 *                                      a stratified normal interval
 *   violations                         sum_s (every constraint everywhere)
 *   constraint blocks                  each constraint's binding scenario
 *   min, max                           over the scenarios
 *   importance shares, R^2             sum_s w_s x_s (a usage-weighted
 *                                      reading, not the mixture's own)
 *   ride figures                       per scenario only
 *
 * Checkpoints: in the robust and deterministic phases the evaluators hold
 * no state; in the Monte Carlo phase each scenario's pipeline saves itself.
 */
#include "scenario.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "constraints.h"
#include "verify.h"

/* robust.verify over the scenarios: the candidates round by round (a round
 * is robust.verify.candidates of them), each round verified scenario after
 * scenario by that scenario's own qc_verify (its samples, its fresh roads),
 * and a candidate passes when it passes in every scenario. */
typedef struct scen_verify {
    size_t ncand;                                /* listed, by utility */
    qc_verify_candidate cand[QC_MAX_CANDIDATES]; /* mc: its worst scenario's */
    size_t first, nround;                        /* the round in progress */
    int cur_s;                                   /* its scenario in progress */
    qc_verify *v;                                /* that scenario's verification */
    qc_job vjob;                      /* the scenario's job, verify.candidates = nround (shallow) */
    int passed[QC_MAX_CANDIDATES];    /* in every scenario verified so far */
    double excess[QC_MAX_CANDIDATES]; /* max over those of Pf - (1 - reliability) */
} scen_verify;

struct qc_scenset {
    int n;
    int worst;
    double w[QC_MAX_SCENARIOS];
    const qc_job *job; /* the run's (borrowed) */
    const qc_exec *exec;
    qc_job jobs[QC_MAX_SCENARIOS];      /* each scenario's own job */
    qc_pipeline *sub[QC_MAX_SCENARIOS]; /* its evaluator */
    int mc_cur;                         /* scenario whose Monte Carlo is in progress */
    scen_verify *ver;                   /* robust.verify, while it runs */
};

int qc_scen_job(const qc_job *job, int s, qc_job *out)
{
    const qc_scenario *sc = &job->scen[s];
    qc_job tmp = *job; /* shallow: qc_job_copy makes the arrays its own */
    tmp.nscen = 0;
    tmp.scen = NULL;
    tmp.road = sc->road;
    tmp.ms = sc->ms;
    tmp.mc = sc->mc;
    tmp.kp1 = sc->kp1;
    return qc_job_copy(out, &tmp);
}

void qc_scen_free(qc_scenset *S)
{
    if (!S)
        return;
    for (int s = 0; s < S->n; s++) {
        qc_pipeline_free(S->sub[s]);
        qc_job_clear(&S->jobs[s]);
    }
    if (S->ver)
        qc_verify_free(S->ver->v);
    free(S->ver);
    free(S);
}

/* Prefix a scenario's error path with its place in the job document. */
static int scen_fail(qc_error *err, int rc, int s)
{
    if (err) {
        char path[QC_ERROR_PATH_SIZE];
        snprintf(path, sizeof path, "/scenarios/%d%.100s", s, err->path);
        memcpy(err->path, path, sizeof path);
    }
    return rc;
}

int qc_scen_create(const qc_job *job, const qc_exec *exec, qc_scenset **out, qc_error *err)
{
    *out = NULL;
    if (job->nscen < 1 || job->nscen > QC_MAX_SCENARIOS || !job->scen)
        return qc_fail(err, QC_ELIMIT, "/scenarios", "a list of 1..%d scenarios", QC_MAX_SCENARIOS);
    if (job->problem != QC_PROBLEM_SUSPENSION)
        return qc_fail(err, QC_EINVAL, "/scenarios", "only for the suspension problem");
    qc_scenset *S = calloc(1, sizeof *S);
    if (!S)
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the scenarios");
    S->job = job;
    S->exec = exec;
    S->worst = job->scen_worst;
    for (int s = 0; s < job->nscen; s++) {
        S->w[s] = job->scen[s].weight;
        if (qc_scen_job(job, s, &S->jobs[s]) != QC_OK) {
            qc_scen_free(S);
            return qc_fail(err, QC_ENOMEM, NULL, "no memory for the scenarios");
        }
        S->n = s + 1;
        int rc = qc_pipeline_create_evaluator(&S->jobs[s], exec, &S->sub[s], err);
        if (rc != QC_OK) {
            qc_scen_free(S);
            return scen_fail(err, rc, s);
        }
    }
    *out = S;
    return QC_OK;
}

long qc_scen_cost(const qc_scenset *S)
{
    long c = 0;
    for (int s = 0; s < S->n; s++)
        c += qc_ens_cost(qc_pipeline_ensemble(S->sub[s]));
    return c;
}

/* Combine scenario s's value v into the running combination *acc. */
static void combine(const qc_scenset *S, int s, int worst, double v, double *acc)
{
    if (S->n == 1)
        *acc = v;
    else if (s == 0)
        *acc = worst ? v : S->w[0] * v;
    else
        *acc = worst ? fmax(*acc, v) : *acc + S->w[s] * v;
}

int qc_scen_eval(qc_scenset *S, int at_mean, const double *designs, size_t n, double *f,
                 double *viol, double *aux, long *sims, qc_error *err)
{
    long used = 0;
    size_t no = at_mean ? 1 : 2;
    /* aux: the mixture's ws mean, then (second pass) its std. */
    for (int s = 0; s < S->n; s++) {
        const double *fs, *vs, *as;
        long before = qc_pipeline_progress(S->sub[s]).simulations;
        int rc = qc_pipeline_eval(S->sub[s], at_mean, designs, n, &fs, &vs, &as, err);
        if (rc != QC_OK)
            return scen_fail(err, rc, s);
        used += qc_pipeline_progress(S->sub[s]).simulations - before;
        for (size_t i = 0; i < n; i++) {
            for (size_t o = 0; o < no; o++)
                combine(S, s, S->worst, fs[no * i + o], &f[no * i + o]);
            viol[i] = s == 0 ? vs[i] : viol[i] + vs[i];
            if (at_mean)
                continue;
            combine(S, s, 0, as[2 * i], &aux[2 * i]);
            /* sum_s w_s (sd^2 + m^2) for now; the mean is known at the end. */
            double m2 = as[2 * i + 1] * as[2 * i + 1] + as[2 * i] * as[2 * i];
            if (S->n == 1)
                aux[2 * i + 1] = as[2 * i + 1];
            else
                aux[2 * i + 1] = (s == 0 ? 0 : aux[2 * i + 1]) + S->w[s] * m2;
        }
    }
    for (size_t i = 0; !at_mean && S->n > 1 && i < n; i++)
        aux[2 * i + 1] = sqrt(fmax(0, aux[2 * i + 1] - aux[2 * i] * aux[2 * i]));
    *sims += used;
    return QC_OK;
}

int qc_scen_start_mc(qc_scenset *S, const double (*design)[QC_NDESIGN], qc_error *err)
{
    for (int s = 0; s < S->n; s++) {
        int rc = qc_pipeline_start_mc(S->sub[s], design, err);
        if (rc != QC_CONTINUE)
            return scen_fail(err, rc, s);
    }
    S->mc_cur = 0;
    return QC_CONTINUE;
}

int qc_scen_step_mc(qc_scenset *S, long *sims, qc_error *err)
{
    if (S->mc_cur >= S->n)
        return QC_OK;
    qc_pipeline *sub = S->sub[S->mc_cur];
    long before = qc_pipeline_progress(sub).simulations;
    int rc = qc_pipeline_step(sub, err);
    *sims += qc_pipeline_progress(sub).simulations - before;
    if (rc == QC_CONTINUE)
        return QC_CONTINUE;
    if (rc != QC_OK)
        return scen_fail(err, rc, S->mc_cur);
    S->mc_cur++;
    return S->mc_cur < S->n ? QC_CONTINUE : QC_OK;
}

/* ---- the result ------------------------------------------------------------ */

static const qc_design_result *sd_of(const qc_scenset *S, int s, int d)
{
    return &qc_pipeline_result(S->sub[s])->designs[d];
}

/* sum_s w_s v_s (v_0 itself with one scenario). */
static double wmean(const qc_scenset *S, const double *v)
{
    if (S->n == 1)
        return v[0];
    double t = 0;
    for (int s = 0; s < S->n; s++)
        t += S->w[s] * v[s];
    return t;
}

/* The std of the weighted mixture of (m_s, sd_s) whose mean is mean. */
static double wstd(const qc_scenset *S, const double *m, const double *sd, double mean)
{
    if (S->n == 1)
        return sd[0];
    double t = 0;
    for (int s = 0; s < S->n; s++)
        t += S->w[s] * (sd[s] * sd[s] + (m[s] - mean) * (m[s] - mean));
    return sqrt(t);
}

/* A 95 % interval of p = sum_s w_s p_s from the scenarios' own intervals:
 * the stratified estimator's normal interval, each stratum's variance from
 * its interval's half width (so p_s = 0 keeps its Wilson width). */
static void strat_ci(const qc_scenset *S, double p, const double *lo, const double *hi, double *olo,
                     double *ohi)
{
    if (S->n == 1) {
        *olo = lo[0];
        *ohi = hi[0];
        return;
    }
    double var = 0;
    for (int s = 0; s < S->n; s++) {
        double h = (hi[s] - lo[s]) / (2 * 1.959963984540054);
        var += S->w[s] * S->w[s] * h * h;
    }
    *olo = fmax(0, p - 1.959963984540054 * sqrt(var));
    *ohi = fmin(1, p + 1.959963984540054 * sqrt(var));
}

/* Gather field F of every scenario's design d into v. */
#define GATHER(v, expr)                                                                            \
    for (int s_ = 0; s_ < S->n; s_++) {                                                            \
        const qc_design_result *x_ = sd_of(S, s_, d);                                              \
        (v)[s_] = (expr);                                                                          \
    }

static void mix_moments(const qc_scenset *S, int d, qc_moments *m)
{
    double a[QC_MAX_SCENARIOS], b[QC_MAX_SCENARIOS];
    GATHER(a, x_->taylor.aw_mean);
    GATHER(b, x_->taylor.aw_std);
    m->aw_mean = wmean(S, a);
    m->aw_std = wstd(S, a, b, m->aw_mean);
    GATHER(a, x_->taylor.ws_mean);
    GATHER(b, x_->taylor.ws_std);
    m->ws_mean = wmean(S, a);
    m->ws_std = wstd(S, a, b, m->ws_mean);
    GATHER(a, x_->taylor.p_fail);
    m->p_fail = wmean(S, a);
    GATHER(a, x_->taylor.aw_mean_2nd);
    m->aw_mean_2nd = wmean(S, a);
    GATHER(a, x_->taylor.ws_mean_2nd);
    m->ws_mean_2nd = wmean(S, a);
    /* The road part of the mixture's variance: sum_s w_s road_s^2. */
    GATHER(a, x_->taylor.ws_road_std * x_->taylor.ws_road_std);
    GATHER(b, x_->taylor.ws_road_std);
    m->ws_road_std = S->n == 1 ? b[0] : sqrt(wmean(S, a));
}

static void mix_mc(const qc_scenset *S, int d, qc_mc_stats *m)
{
    double a[QC_MAX_SCENARIOS], b[QC_MAX_SCENARIOS];
    if (S->n == 1) {
        *m = sd_of(S, 0, d)->mc;
        return;
    }
    *m = sd_of(S, 0, d)->mc; /* road_clusters: the same pool size in each */
    GATHER(a, x_->mc.aw_mean);
    GATHER(b, x_->mc.aw_std);
    m->aw_mean = wmean(S, a);
    m->aw_std = wstd(S, a, b, m->aw_mean);
    GATHER(a, x_->mc.ws_mean);
    GATHER(b, x_->mc.ws_std);
    m->ws_mean = wmean(S, a);
    m->ws_std = wstd(S, a, b, m->ws_mean);
    GATHER(a, x_->mc.p_fail);
    m->p_fail = wmean(S, a);
    GATHER(a, x_->mc.p_fail_lo);
    GATHER(b, x_->mc.p_fail_hi);
    strat_ci(S, m->p_fail, a, b, &m->p_fail_lo, &m->p_fail_hi);
    GATHER(a, x_->mc.p_fail_lo_roads);
    GATHER(b, x_->mc.p_fail_hi_roads);
    strat_ci(S, m->p_fail, a, b, &m->p_fail_lo_roads, &m->p_fail_hi_roads);
    m->samples = m->failures = 0;
    for (int s = 0; s < S->n; s++) {
        const qc_mc_stats *x = &sd_of(S, s, d)->mc;
        m->samples += x->samples;
        m->failures += x->failures;
        m->aw_min = fmin(m->aw_min, x->aw_min);
        m->aw_max = fmax(m->aw_max, x->aw_max);
        m->ws_min = fmin(m->ws_min, x->ws_min);
        m->ws_max = fmax(m->ws_max, x->ws_max);
    }
}

static void mix_shares(const qc_scenset *S, int d, int mc, qc_importance *out)
{
    double a[QC_MAX_SCENARIOS];
    for (int i = 0; i < QC_NX; i++) {
        GATHER(a, mc ? x_->mc_importance.aw[i] : x_->importance.aw[i]);
        out->aw[i] = wmean(S, a);
        GATHER(a, mc ? x_->mc_importance.ws[i] : x_->importance.ws[i]);
        out->ws[i] = wmean(S, a);
    }
}

/* How far design d's Monte Carlo in scenario s is past its reliability
 * limit: the largest Pf - (1 - reliability) over the constraints. */
static double excess(const qc_scenset *S, int s, int d)
{
    const qc_design_result *x = sd_of(S, s, d);
    const qc_job *j = &S->jobs[s];
    if (j->ncons == 0)
        return x->mc.p_fail - (1.0 - j->reliability);
    double e = -INFINITY;
    for (int c = 0; c < x->cons.n; c++)
        e = fmax(e, x->cons.c[c].mc_p_fail - (1.0 - j->cons[c].reliability));
    return e;
}

/* The design-level constraint blocks: each constraint's binding scenario's
 * entry, and the any-constraint probability of the scenario where it is
 * largest. */
static void mix_cons(const qc_scenset *S, int d, qc_cons_design *out)
{
    *out = sd_of(S, 0, d)->cons;
    for (int c = 0; c < out->n; c++) {
        double tgt = 1.0 - S->job->cons[c].reliability;
        for (int s = 1; s < S->n; s++) {
            const qc_cons_result *k = &sd_of(S, s, d)->cons.c[c];
            if (k->mc_p_fail - tgt > out->c[c].mc_p_fail - tgt)
                out->c[c] = *k;
        }
    }
    for (int s = 1; s < S->n; s++) {
        const qc_cons_design *k = &sd_of(S, s, d)->cons;
        if (k->sys_p_fail > out->sys_p_fail) {
            out->sys_failures = k->sys_failures;
            out->sys_p_fail = k->sys_p_fail;
            out->sys_lo = k->sys_lo;
            out->sys_hi = k->sys_hi;
        }
    }
}

static void mix_design(const qc_scenset *S, int d, qc_design_result *dr)
{
    double a[QC_MAX_SCENARIOS], b[QC_MAX_SCENARIOS];
    const qc_design_result *x0 = sd_of(S, 0, d);
    memcpy(dr->design, x0->design, sizeof dr->design);
    GATHER(a, x_->aw);
    dr->aw = wmean(S, a);
    GATHER(a, x_->ws_max);
    GATHER(b, x_->ws_max_std);
    dr->ws_max = wmean(S, a);
    dr->ws_max_std = wstd(S, a, b, dr->ws_max);
    mix_moments(S, d, &dr->taylor);
    mix_mc(S, d, &dr->mc);
    dr->violation = 0;
    for (int s = 0; s < S->n; s++)
        dr->violation += sd_of(S, s, d)->violation;
    if (S->n == 1)
        dr->violation = x0->violation;
    mix_shares(S, d, 0, &dr->importance);
    mix_shares(S, d, 1, &dr->mc_importance);
    for (int k = 0; k < 2; k++) {
        GATHER(a, x_->mc_r2[k]);
        dr->mc_r2[k] = wmean(S, a);
    }
    dr->has_importance = x0->has_importance;
    /* The ride figures: one scenario's own, else per scenario only. */
    if (S->n == 1)
        dr->ride = x0->ride;
    else
        memset(&dr->ride, 0, sizeof dr->ride);
    if (S->n == 1)
        dr->cons = x0->cons;
    else
        mix_cons(S, d, &dr->cons);
}

/* The three designs' histograms of the pooled samples (every scenario's
 * monte_carlo.samples, so the equal-weight mixture) on shared edges. */
static int pooled_histograms(const qc_scenset *S, qc_result *r)
{
    int bins = S->job->monte_carlo.bins;
    size_t n = (size_t)S->job->monte_carlo.samples;
    long *tmp = calloc((size_t)bins, sizeof *tmp);
    r->bins = bins;
    r->edges_aw = calloc((size_t)bins + 1, sizeof(double));
    r->edges_ws = calloc((size_t)bins + 1, sizeof(double));
    int fail = !tmp || !r->edges_aw || !r->edges_ws;
    for (int d = 0; d < QC_NDESIGNS; d++) {
        r->designs[d].hist_aw = calloc((size_t)bins, sizeof(long));
        r->designs[d].hist_ws = calloc((size_t)bins, sizeof(long));
        fail |= !r->designs[d].hist_aw || !r->designs[d].hist_ws;
    }
    if (fail) {
        free(tmp);
        return QC_ENOMEM;
    }
    double alo = INFINITY, ahi = -INFINITY, wlo = INFINITY, whi = -INFINITY;
    for (int d = 0; d < QC_NDESIGNS; d++)
        for (int s = 0; s < S->n; s++) {
            const qc_mc_stats *m = &sd_of(S, s, d)->mc;
            alo = fmin(alo, m->aw_min);
            ahi = fmax(ahi, m->aw_max);
            wlo = fmin(wlo, m->ws_min);
            whi = fmax(whi, m->ws_max);
        }
    qc_hist_edges(alo, ahi, bins, r->edges_aw);
    qc_hist_edges(wlo, whi, bins, r->edges_ws);
    for (int d = 0; d < QC_NDESIGNS; d++)
        for (int s = 0; s < S->n; s++) {
            const double *aw, *ws;
            qc_pipeline_mc_samples(S->sub[s], d, &aw, &ws);
            qc_hist_count(aw, n, r->edges_aw, bins, tmp);
            for (int k = 0; k < bins; k++)
                r->designs[d].hist_aw[k] += tmp[k];
            qc_hist_count(ws, n, r->edges_ws, bins, tmp);
            for (int k = 0; k < bins; k++)
                r->designs[d].hist_ws[k] += tmp[k];
        }
    free(tmp);
    return QC_OK;
}

int qc_scen_feasible(const qc_scenset *S, int s, int d)
{
    const qc_design_result *x = sd_of(S, s, d);
    const qc_job *j = &S->jobs[s];
    if (j->ncons == 0) {
        int fresh = j->monte_carlo.roads == QC_ROADS_FRESH;
        double lo = fresh ? x->mc.p_fail_lo_roads : x->mc.p_fail_lo;
        return x->violation == 0 && !(lo > 1.0 - j->reliability);
    }
    for (int c = 0; c < x->cons.n; c++)
        if (x->cons.c[c].violation > 0 || x->cons.c[c].mc_lo > 1.0 - j->cons[c].reliability)
            return 0;
    return 1;
}

/* Append warning w to r, its message after 'scenario "name": '. */
static void add_named(qc_result *r, const char *name, const qc_warning *w)
{
    if (r->nwarnings >= QC_MAX_WARNINGS)
        return;
    qc_warning *o = &r->warnings[r->nwarnings++];
    memcpy(o->code, w->code, sizeof o->code);
    int k = snprintf(o->message, sizeof o->message, "scenario \"%.100s\": ", name);
    size_t at = k > 0 ? (size_t)k : 0, room = sizeof o->message - at - 1;
    size_t len = strlen(w->message);
    memcpy(o->message + at, w->message, len < room ? len : room);
    o->message[at + (len < room ? len : room)] = '\0';
}

/* 1 when design d breaks a constraint of scenario s: A (d robust) under
 * the uq approximation, B (deterministic) at the mean parameters. */
static int breaks(const qc_scenset *S, int s, int d)
{
    const qc_design_result *x = sd_of(S, s, d);
    const qc_job *j = &S->jobs[s];
    if (d == QC_DESIGN_DETERMINISTIC)
        return qc_cons_mean_violation(j, x->aw, x->ws_max, x->ride.has ? &x->ride.at_mean : NULL) >
               0;
    if (j->ncons == 0)
        return x->violation > 0;
    for (int c = 0; c < x->cons.n; c++)
        if (x->cons.c[c].violation > 0)
            return 1;
    return 0;
}

/* Append text to w's message (cut at its size). */
static void append(qc_warning *w, const char *text)
{
    size_t len = strlen(w->message), room = sizeof w->message - len - 1, n = strlen(text);
    memcpy(w->message + len, text, n < room ? n : room);
    w->message[len + (n < room ? n : room)] = '\0';
}

/* Append to w's message the scenarios where design d breaks a constraint. */
static void name_breaking(const qc_scenset *S, int d, qc_warning *w)
{
    size_t len = strlen(w->message);
    int first = 1;
    for (int s = 0; s < S->n; s++) {
        if (!breaks(S, s, d))
            continue;
        int k = snprintf(w->message + len, sizeof w->message - len, "%s\"%.60s\"",
                         first ? (d == QC_DESIGN_ROBUST ? " A breaks them in scenario "
                                                        : " B breaks them in scenario ")
                               : ", ",
                         S->job->scen[s].name);
        if (k < 0 || (size_t)k >= sizeof w->message - len)
            return;
        len += (size_t)k;
        first = 0;
    }
    if (!first && len + 1 < sizeof w->message)
        memcpy(w->message + len, ".", 2);
}

/* The verdict: the front's and the PSO's warnings once, for the combined
 * result; design A's Monte Carlo per scenario, each warning naming it. */
static int verdict(const qc_scenset *S, const double *front_viol, size_t nfront, long a_index,
                   double pso_viol, qc_result *r)

{
    qc_result *t = malloc(sizeof *t);
    if (!t)
        return QC_ENOMEM;
    *t = *r; /* shallow: only read by qc_cons_verdict */
    qc_design_result *A = &t->designs[QC_DESIGN_ROBUST];
    A->mc.p_fail_lo = A->mc.p_fail_lo_roads = -INFINITY; /* A's target: per scenario below */
    for (int c = 0; c < A->cons.n; c++)
        A->cons.c[c].mc_lo = -INFINITY;
    t->nwarnings = 0;
    qc_cons_verdict(S->job, front_viol, nfront, a_index, r->has_verify, &r->verify, pso_viol, t);
    r->feasible = t->feasible;
    r->nwarnings = 0;
    for (int i = 0; i < t->nwarnings; i++) {
        qc_warning *w = &r->warnings[r->nwarnings++];
        *w = t->warnings[i];
        if (!strcmp(w->code, "no-feasible-design"))
            name_breaking(S, QC_DESIGN_ROBUST, w);
        else if (!strcmp(w->code, "deterministic-design-infeasible"))
            name_breaking(S, QC_DESIGN_DETERMINISTIC, w);
        else if (!strcmp(w->code, "verification-failed"))
            append(w, " Each candidate's figures are those of its worst scenario.");
    }
    for (int s = 0; s < S->n; s++) {
        *t = *qc_pipeline_result(S->sub[s]);
        t->nwarnings = 0;
        qc_cons_verdict(&S->jobs[s], front_viol, nfront, a_index, 0, NULL, 0.0, t);
        for (int i = 0; i < t->nwarnings; i++) {
            if (strcmp(t->warnings[i].code, "robust-design-misses-target") != 0)
                continue;
            r->feasible = 0;
            add_named(r, S->job->scen[s].name, &t->warnings[i]);
        }
    }
    free(t);
    return QC_OK;
}

int qc_scen_finish(qc_scenset *S, const qc_job *job, const double *front_viol, size_t nfront,
                   long a_index, double pso_viol, qc_result *r, qc_error *err)
{
    for (int s = 0; s < S->n; s++)
        if (!qc_pipeline_result(S->sub[s]))
            return qc_fail(err, QC_EINVAL, "/scenarios", "scenario %d has no result", s);
    r->has_designs = 1;
    for (int d = 0; d < QC_NDESIGNS; d++) {
        mix_design(S, d, &r->designs[d]);
        int best = 0;
        for (int s = 1; s < S->n; s++)
            if (excess(S, s, d) > excess(S, best, d))
                best = s;
        r->scen_binding[d] = best;
    }
    if (pooled_histograms(S, r) != QC_OK || verdict(S, front_viol, nfront, a_index, pso_viol, r))
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the scenarios' result");
    (void)job;
    r->scen = S;
    return QC_OK;
}

/* ---- checkpoints ------------------------------------------------------------ */

int qc_scen_save(const qc_scenset *S, qc_buf *b)
{
    qc_buf_put_i64(b, S->mc_cur);
    for (int s = 0; s < S->n; s++) {
        qc_buf blob;
        qc_buf_init(&blob);
        int rc = qc_pipeline_save(S->sub[s], &blob);
        qc_buf_put_u64(b, blob.len);
        qc_buf_put(b, blob.data, blob.len);
        qc_buf_free(&blob);
        if (rc != QC_OK)
            return rc;
    }
    return b->failed ? QC_ENOMEM : QC_OK;
}

int qc_scen_load(qc_scenset *S, qc_reader *r, qc_error *err)
{
    const char *bad = "the checkpoint's scenario state is truncated or malformed";
    int64_t cur = qc_reader_i64(r);
    if (r->failed || cur < 0 || cur > S->n)
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    S->mc_cur = (int)cur;
    for (int s = 0; s < S->n; s++) {
        uint64_t len = qc_reader_u64(r);
        if (r->failed || len > r->len - r->pos)
            return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
        qc_pipeline *np;
        int rc = qc_pipeline_load(&S->jobs[s], S->exec, r->data + r->pos, (size_t)len, &np, err);
        if (rc != QC_OK)
            return scen_fail(err, rc, s);
        r->pos += (size_t)len;
        qc_pipeline_free(S->sub[s]);
        S->sub[s] = np;
    }
    return QC_OK;
}

int qc_scen_count(const qc_scenset *S)
{
    return S ? S->n : 0;
}

const qc_job *qc_scen_job_of(const qc_scenset *S, int s)
{
    return &S->jobs[s];
}

const qc_result *qc_scen_result_of(const qc_scenset *S, int s)
{
    return qc_pipeline_result(S->sub[s]);
}

/* ---- robust.verify ------------------------------------------------------------ */

/* The verification of the round in progress in scenario V->cur_s. */
static int verify_open(qc_scenset *S, qc_error *err)
{
    scen_verify *V = S->ver;
    V->vjob = S->jobs[V->cur_s]; /* shallow: borrowed while V->v lives */
    V->vjob.verify.candidates = (int)V->nround;
    V->vjob.verify.rounds = 1; /* the whole round, no early stop inside it */
    int rc = qc_verify_create(&V->vjob, qc_pipeline_ensemble(S->sub[V->cur_s]), V->cand + V->first,
                              V->nround, &V->v, err);
    return rc == QC_OK ? QC_OK : scen_fail(err, rc, V->cur_s);
}

static int verify_round(qc_scenset *S, size_t first, qc_error *err)
{
    scen_verify *V = S->ver;
    size_t per = (size_t)(S->job->verify.candidates > 0 ? S->job->verify.candidates : 1);
    V->first = first;
    V->nround = V->ncand - first < per ? V->ncand - first : per;
    V->cur_s = 0;
    return verify_open(S, err);
}

int qc_scen_verify_create(qc_scenset *S, const qc_verify_candidate *cand, size_t n, qc_error *err)
{
    if (n < 1 || n > QC_MAX_CANDIDATES)
        return qc_fail(err, QC_EINVAL, "/robust/verify/candidates", "candidates must be 1..%d",
                       QC_MAX_CANDIDATES);
    if (S->ver)
        qc_verify_free(S->ver->v);
    free(S->ver);
    S->ver = calloc(1, sizeof *S->ver);
    if (!S->ver)
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the verification");
    S->ver->ncand = n;
    memcpy(S->ver->cand, cand, n * sizeof *cand);
    return verify_round(S, 0, err);
}

/* Scenario cur_s has verified the round: fold its outcome in. */
static void verify_fold(qc_scenset *S)
{
    scen_verify *V = S->ver;
    const qc_verify_result *vr = qc_verify_result_of(V->v);
    const qc_job *j = &S->jobs[V->cur_s];
    for (size_t i = 0; i < V->nround && i < vr->ncand; i++) {
        size_t k = V->first + i;
        const qc_verify_candidate *c = &vr->cand[i];
        double ex = j->ncons ? qc_verify_excess(V->v, i) : c->mc.p_fail - (1.0 - j->reliability);
        if (V->cur_s == 0 || ex > V->excess[k]) {
            V->excess[k] = ex;
            V->cand[k].mc = c->mc;
        }
        V->passed[k] = (V->cur_s == 0 || V->passed[k]) && c->passed;
    }
    qc_verify_free(V->v);
    V->v = NULL;
}

/* Every round done or one passed: the choice, as qc_verify_choose with the
 * worst scenario deciding (no candidate passed: the least worst miss). */
static void verify_choose(const qc_scenset *S, qc_verify_result *out)
{
    const scen_verify *V = S->ver;
    size_t done = V->first + V->nround;
    memset(out, 0, sizeof *out);
    out->ncand = done;
    out->samples = S->job->verify.samples;
    out->target = 1.0 - S->job->reliability;
    for (size_t i = 0; i < done; i++) {
        out->cand[i] = V->cand[i];
        out->cand[i].passed = V->passed[i];
    }
    out->chosen = qc_verify_choose(out->cand, done, &out->any_passed);
    for (size_t i = 0; !out->any_passed && i < done; i++)
        if (i == 0 || V->excess[i] < V->excess[out->chosen])
            out->chosen = (long)i;
}

int qc_scen_verify_step(qc_scenset *S, const qc_exec *exec, long *sims, qc_verify_result *out,
                        qc_error *err)
{
    scen_verify *V = S->ver;
    int rc = qc_verify_step(V->v, exec, sims, err);
    if (rc != QC_OK)
        return rc == QC_CONTINUE ? rc : scen_fail(err, rc, V->cur_s);
    verify_fold(S);
    if (++V->cur_s < S->n) {
        rc = verify_open(S, err);
        return rc == QC_OK ? QC_CONTINUE : rc;
    }
    size_t done = V->first + V->nround;
    int any = 0;
    for (size_t i = 0; i < done; i++)
        any |= V->passed[i];
    if (!any && done < V->ncand) {
        rc = verify_round(S, done, err);
        return rc == QC_OK ? QC_CONTINUE : rc;
    }
    verify_choose(S, out);
    free(V);
    S->ver = NULL;
    return QC_OK;
}

long qc_scen_verify_remaining(const qc_scenset *S)
{
    const scen_verify *V = S->ver;
    if (!V)
        return 0;
    long later = (long)(S->n - V->cur_s - 1) * (long)V->nround +
                 (long)(V->ncand - V->first - V->nround) * S->n;
    return (V->v ? qc_verify_remaining(V->v) : 0) + later * S->job->verify.samples;
}

int qc_scen_verify_save(const qc_scenset *S, qc_buf *b)
{
    const scen_verify *V = S->ver;
    qc_buf_put_u64(b, V->ncand);
    qc_buf_put(b, V->cand, V->ncand * sizeof V->cand[0]);
    qc_buf_put_u64(b, V->first);
    qc_buf_put_u64(b, V->nround);
    qc_buf_put_i64(b, V->cur_s);
    for (size_t i = 0; i < V->ncand; i++) {
        qc_buf_put_i64(b, V->passed[i]);
        qc_buf_put_f64(b, V->excess[i]);
    }
    int rc = qc_verify_save(V->v, b);
    return rc != QC_OK ? rc : (b->failed ? QC_ENOMEM : QC_OK);
}

int qc_scen_verify_load(qc_scenset *S, qc_reader *r, qc_error *err)
{
    const char *bad = "the checkpoint's scenario verification is truncated or malformed";
    scen_verify *V = calloc(1, sizeof *V);
    if (!V)
        return qc_fail(err, QC_ENOMEM, NULL, "no memory for the verification");
    free(S->ver);
    S->ver = V;
    uint64_t n = qc_reader_u64(r);
    if (r->failed || n < 1 || n > QC_MAX_CANDIDATES)
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    V->ncand = (size_t)n;
    qc_reader_get(r, V->cand, V->ncand * sizeof V->cand[0]);
    uint64_t first = qc_reader_u64(r), nround = qc_reader_u64(r);
    int64_t cur = qc_reader_i64(r);
    if (r->failed || first >= n || nround < 1 || nround > n - first || cur < 0 || cur >= S->n)
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    V->first = (size_t)first;
    V->nround = (size_t)nround;
    V->cur_s = (int)cur;
    for (size_t i = 0; i < V->ncand; i++) {
        V->passed[i] = (int)qc_reader_i64(r);
        V->excess[i] = qc_reader_f64(r);
    }
    if (r->failed)
        return qc_fail(err, QC_EFORMAT, NULL, "%s", bad);
    V->vjob = S->jobs[V->cur_s];
    V->vjob.verify.candidates = (int)V->nround;
    V->vjob.verify.rounds = 1;
    int rc = qc_verify_load(&V->vjob, qc_pipeline_ensemble(S->sub[V->cur_s]), r, &V->v, err);
    return rc == QC_OK ? QC_OK : scen_fail(err, rc, V->cur_s);
}
