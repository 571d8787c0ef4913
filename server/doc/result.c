/*
 * result.c - the result document (ARCHITECTURE.md) and the eval output.
 *
 * Rendering only: every number comes from the qc_result the pipeline made,
 * except two values derived for the reader, each documented where it is
 * computed: aw_std = sqrt(f2) on the front and the normal-approximation
 * reliability Phi((ws_crit - ws_mean) / ws_std) of each front point.
 *
 * Key order is fixed (jansson keeps insertion order), non-finite doubles are
 * written as null (jansson cannot encode NaN or Inf), and qcd_json_dump uses
 * one set of flags, so the same inputs always give the same bytes, from qcar
 * and from qcard alike.
 *
 * Ownership: every function returns a new reference or NULL when out of
 * memory; inputs are borrowed. No global state.
 */
#include "result.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "jobspec.h"

static const char *const design_keys[QC_NDESIGN] = {"css", "kss", "cs1", "ks1"};
static const char *const x_keys[QC_NX] = {"ms", "mc", "kp1", "css", "kss", "cs1", "ks1"};

/* Builder: each set_* steals v; the first failure (v NULL or jansson out of
 * memory) marks the object bad and later calls do nothing. */
typedef struct jb {
    json_t *o;
    int bad;
} jb;

static jb jb_new(void)
{
    jb b = {json_object(), 0};
    b.bad = b.o == NULL;
    return b;
}

static void jb_set(jb *b, const char *key, json_t *v)
{
    if (b->bad || !v) {
        json_decref(v);
        b->bad = 1;
    } else if (json_object_set_new(b->o, key, v)) { /* releases v itself */
        b->bad = 1;
    }
}

/* Take the built object: NULL (and freed) if anything failed. */
static json_t *jb_take(jb *b)
{
    if (b->bad) {
        json_decref(b->o);
        return NULL;
    }
    return b->o;
}

static json_t *jreal(double x)
{
    return isfinite(x) ? json_real(x) : json_null();
}

static json_t *jreals(const double *x, size_t n)
{
    json_t *a = json_array();
    for (size_t i = 0; a && i < n; i++) {
        if (json_array_append_new(a, jreal(x[i]))) {
            json_decref(a);
            a = NULL;
        }
    }
    return a;
}

static json_t *jlongs(const long *x, size_t n)
{
    json_t *a = json_array();
    for (size_t i = 0; a && i < n; i++) {
        if (json_array_append_new(a, json_integer(x[i]))) {
            json_decref(a);
            a = NULL;
        }
    }
    return a;
}

static json_t *design_json(const double d[QC_NDESIGN])
{
    jb b = jb_new();
    for (int i = 0; i < QC_NDESIGN; i++)
        jb_set(&b, design_keys[i], jreal(d[i]));
    return jb_take(&b);
}

static json_t *taylor_json(const qc_moments *m)
{
    jb b = jb_new();
    jb_set(&b, "aw_mean", jreal(m->aw_mean));
    jb_set(&b, "aw_std", jreal(m->aw_std));
    jb_set(&b, "ws_mean", jreal(m->ws_mean));
    jb_set(&b, "ws_std", jreal(m->ws_std));
    jb_set(&b, "p_fail", jreal(m->p_fail));
    return jb_take(&b);
}

static json_t *shares_json(const double v[QC_NX])
{
    jb b = jb_new();
    for (int i = 0; i < QC_NX; i++)
        jb_set(&b, x_keys[i], jreal(v[i]));
    return jb_take(&b);
}

/* {"aw": {var: share}, "ws": {var: share}}, after "method" when given. */
static json_t *importance_json(const char *method, const qc_importance *imp)
{
    jb b = jb_new();
    if (method)
        jb_set(&b, "method", json_string(method));
    jb_set(&b, "aw", shares_json(imp->aw));
    jb_set(&b, "ws", shares_json(imp->ws));
    return jb_take(&b);
}

/* The Monte Carlo block; with d, also its importance factors and the R^2
 * of the fits behind them. */
static json_t *mc_json(const qc_mc_stats *m, const qc_design_result *d)
{
    double ci[2] = {m->p_fail_lo, m->p_fail_hi};
    jb b = jb_new();
    jb_set(&b, "aw_mean", jreal(m->aw_mean));
    jb_set(&b, "aw_std", jreal(m->aw_std));
    jb_set(&b, "ws_mean", jreal(m->ws_mean));
    jb_set(&b, "ws_std", jreal(m->ws_std));
    jb_set(&b, "p_fail", jreal(m->p_fail));
    jb_set(&b, "p_fail_ci", jreals(ci, 2));
    if (m->road_clusters > 0) { /* fresh roads only */
        double cr[2] = {m->p_fail_lo_roads, m->p_fail_hi_roads};
        jb_set(&b, "p_fail_ci_roads", jreals(cr, 2));
    }
    jb_set(&b, "samples", json_integer(m->samples));
    jb_set(&b, "failures", json_integer(m->failures));
    if (d) {
        jb_set(&b, "importance", importance_json(QC_IMPORTANCE_MC_METHOD, &d->mc_importance));
        jb r2 = jb_new();
        jb_set(&r2, "aw", jreal(d->mc_r2[0]));
        jb_set(&r2, "ws", jreal(d->mc_r2[1]));
        jb_set(&b, "importance_r2", jb_take(&r2));
    }
    return jb_take(&b);
}

static json_t *hist_json(const double *edges, const long *counts, int bins)
{
    if (bins < 1 || !edges || !counts)
        return json_null();
    jb b = jb_new();
    jb_set(&b, "edges", jreals(edges, (size_t)bins + 1));
    jb_set(&b, "counts", jlongs(counts, (size_t)bins));
    return jb_take(&b);
}

/* D of the brief: design, [extras], aw, ws_max, taylor, monte_carlo,
 * histograms. which selects the extras (utility and front_index for the
 * robust design, iterations and converged for the deterministic one). */
static json_t *design_result_json(const qc_result *r, int which)
{
    const qc_design_result *d = &r->designs[which];
    jb b = jb_new();
    jb_set(&b, "design", design_json(d->design));
    if (which == QC_DESIGN_ROBUST) {
        jb_set(&b, "utility", jreal(d->utility));
        jb_set(&b, "front_index",
               r->robust_index >= 0 ? json_integer(r->robust_index) : json_null());
    } else if (which == QC_DESIGN_DETERMINISTIC) {
        jb_set(&b, "iterations", json_integer(r->pso_iterations));
        jb_set(&b, "converged", json_boolean(r->pso_converged));
    }
    jb_set(&b, "aw", jreal(d->aw));
    jb_set(&b, "ws_max", jreal(d->ws_max));
    jb_set(&b, "taylor", taylor_json(&d->taylor));
    jb_set(&b, "importance", importance_json(NULL, &d->importance));
    jb_set(&b, "monte_carlo", mc_json(&d->mc, d));
    jb hist = jb_new();
    jb_set(&hist, "aw", hist_json(r->edges_aw, d->hist_aw, r->bins));
    jb_set(&hist, "ws", hist_json(r->edges_ws, d->hist_ws, r->bins));
    jb_set(&b, "histograms", jb_take(&hist));
    return jb_take(&b);
}

/* Normal-approximation P(ws_max <= ws_crit) of a front point: 1 or 0 when its
 * spread is 0, null when the moments are not finite. */
static json_t *reliability_json(double crit, double mean, double std)
{
    if (!isfinite(mean) || !isfinite(std) || std < 0)
        return json_null();
    if (std == 0)
        return json_real(mean <= crit ? 1.0 : 0.0);
    return jreal(0.5 * erfc(-((crit - mean) / std) / sqrt(2.0)));
}

static json_t *pareto_json(const qc_job *job, const qc_result *r)
{
    json_t *a = json_array();
    int susp = r->problem == QC_PROBLEM_SUSPENSION;
    for (size_t i = 0; a && i < r->npareto; i++) {
        const double *f = r->pareto_f + 2 * i;
        jb b = jb_new();
        if (susp) {
            jb_set(&b, "design", design_json(r->pareto_x + (size_t)QC_NDESIGN * i));
        } else {
            jb_set(&b, "x", jreals(r->pareto_x + (size_t)r->dim * i, (size_t)r->dim));
        }
        jb_set(&b, "f1", jreal(f[0]));
        jb_set(&b, "f2", jreal(f[1]));
        if (susp) {
            double wm = r->pareto_ws ? r->pareto_ws[2 * i] : NAN;
            double ws = r->pareto_ws ? r->pareto_ws[2 * i + 1] : NAN;
            double viol = r->pareto_viol ? r->pareto_viol[i] : NAN;
            jb_set(&b, "aw_std", f[1] >= 0 ? jreal(sqrt(f[1])) : json_null());
            jb_set(&b, "ws_mean", jreal(wm));
            jb_set(&b, "ws_std", jreal(ws));
            jb_set(&b, "reliability", reliability_json(job->ws_crit, wm, ws));
            jb_set(&b, "feasible", isnan(viol) ? json_null() : json_boolean(viol == 0));
        }
        if (json_array_append_new(a, jb_take(&b))) {
            json_decref(a);
            a = NULL;
        }
    }
    return a;
}

static json_t *history_json(const qc_result *r)
{
    json_t *a = json_array();
    for (size_t i = 0; a && i < r->nhistory; i++) {
        const qc_history_row *h = &r->history[i];
        jb b = jb_new();
        jb_set(&b, "iteration", json_integer(h->iteration));
        jb_set(&b, "simulations", json_integer(h->simulations));
        jb_set(&b, "hypervolume", jreal(h->hypervolume));
        jb_set(&b, "front_size", json_integer(h->front_size));
        if (json_array_append_new(a, jb_take(&b))) {
            json_decref(a);
            a = NULL;
        }
    }
    return a;
}

static json_t *warnings_json(const qc_result *r)
{
    json_t *a = json_array();
    for (int i = 0; a && i < r->nwarnings; i++) {
        jb b = jb_new();
        jb_set(&b, "code", json_string(r->warnings[i].code));
        jb_set(&b, "message", json_string(r->warnings[i].message));
        if (json_array_append_new(a, jb_take(&b))) {
            json_decref(a);
            a = NULL;
        }
    }
    return a;
}

/* robust.verify: the candidates with their Monte Carlo numbers, the Taylor
 * choice and the verified one. */
static json_t *verification_json(const qc_job *job, const qc_result *r)
{
    const qc_verify_result *v = &r->verify;
    json_t *cands = json_array();
    for (size_t i = 0; cands && i < v->ncand; i++) {
        const qc_verify_candidate *c = &v->cand[i];
        jb b = jb_new();
        jb_set(&b, "front_index", json_integer(c->front_index));
        jb_set(&b, "design", design_json(c->design));
        jb_set(&b, "utility", jreal(c->utility));
        jb_set(&b, "taylor_p_fail", jreal(c->taylor_p_fail));
        jb_set(&b, "monte_carlo", mc_json(&c->mc, NULL));
        jb_set(&b, "passed", json_boolean(c->passed));
        if (json_array_append_new(cands, jb_take(&b))) {
            json_decref(cands);
            cands = NULL;
        }
    }
    jb b = jb_new();
    jb_set(&b, "roads", json_string(job->monte_carlo.roads == QC_ROADS_FRESH ? "fresh" : "job"));
    jb_set(&b, "samples", json_integer(job->verify.samples));
    jb_set(&b, "target", jreal(1.0 - job->reliability));
    if (v->ncand > 0 && r->taylor_index >= 0 && (size_t)r->taylor_index < r->npareto) {
        jb t = jb_new();
        jb_set(&t, "front_index", json_integer(r->taylor_index));
        jb_set(&t, "design", design_json(r->pareto_x + (size_t)QC_NDESIGN * r->taylor_index));
        jb_set(&b, "taylor_choice", jb_take(&t));
    } else {
        jb_set(&b, "taylor_choice", json_null());
    }
    jb_set(&b, "choice", v->ncand && v->chosen >= 0 ? json_integer(v->chosen) : json_null());
    jb_set(&b, "any_passed", json_boolean(v->any_passed));
    jb_set(&b, "candidates", cands);
    return jb_take(&b);
}

json_t *qc_result_to_json(const qc_job *job, const qc_result *res, const qc_cost *cost)
{
    int susp = res->problem == QC_PROBLEM_SUSPENSION;
    jb b = jb_new();
    jb_set(&b, "job", qc_jobspec_to_json(job));
    jb_set(&b, "pareto", pareto_json(job, res));
    if (susp && res->has_designs) {
        jb d = jb_new();
        jb_set(&d, "reference", design_result_json(res, QC_DESIGN_REFERENCE));
        jb_set(&d, "robust", design_result_json(res, QC_DESIGN_ROBUST));
        jb_set(&d, "deterministic", design_result_json(res, QC_DESIGN_DETERMINISTIC));
        jb_set(&b, "designs", jb_take(&d));
    } else if (susp) {
        jb_set(&b, "designs", json_null()); /* the key is always there for the suspension */
    }
    jb_set(&b, "feasible", json_boolean(res->feasible));
    jb_set(&b, "warnings", warnings_json(res));
    if (susp && res->has_verify)
        jb_set(&b, "verification", verification_json(job, res));
    jb ind = jb_new();
    jb_set(&ind, "hypervolume", jreal(res->hypervolume));
    jb_set(&ind, "hypervolume_reference", jreals(res->hypervolume_ref, 2));
    jb_set(&ind, "front_size", json_integer((json_int_t)res->npareto));
    if (!susp)
        jb_set(&ind, "igd", jreal(res->igd));
    jb_set(&b, "indicators", jb_take(&ind));
    jb_set(&b, "history", history_json(res));
    jb c = jb_new();
    jb_set(&c, "simulations", json_integer(cost ? cost->simulations : res->simulations));
    jb_set(&c, "wall_seconds", jreal(cost ? cost->wall_seconds : 0.0));
    jb_set(&c, "threads", json_integer(cost ? cost->threads : 0));
    jb_set(&b, "cost", jb_take(&c));
    return jb_take(&b);
}

json_t *qc_eval_to_json(const qc_job *job, const qc_design_result *d, int taylor, long mc)
{
    jb b = jb_new();
    jb_set(&b, "design", design_json(d->design));
    jb_set(&b, "aw", jreal(d->aw));
    jb_set(&b, "ws_max", jreal(d->ws_max));
    if (taylor) {
        jb_set(&b, "taylor", taylor_json(&d->taylor));
        jb_set(&b, "importance", importance_json(NULL, &d->importance));
    }
    if (mc > 0)
        jb_set(&b, "monte_carlo", mc_json(&d->mc, d));
    jb_set(&b, "conventions", qc_jobspec_conventions(job));
    return jb_take(&b);
}
