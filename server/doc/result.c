/*
 * result.c - the result document (ARCHITECTURE.md) and the eval output.
 *
 * Rendering only: every number comes from the qc_result the pipeline made,
 * except values derived for the reader, each documented where it is
 * computed: aw_std = sqrt(f2) on the front, the normal-approximation
 * reliability Phi((ws_crit - ws_mean) / ws_std) of each front point, and,
 * with outputs.response, each design's frequency responses and modes
 * (core/response.h: pure functions of the job and the design, nothing from
 * the run, so computing them here keeps them out of the checkpoints).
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
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jobspec.h"
#include "jsonw.h"
#include "sbuf.h"
#include "response.h"
#include "consdoc.h"
#include "objdoc.h"
#include "ridedoc.h"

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

static json_t *jreals(const double *x, size_t n)
{
    json_t *a = json_array();
    for (size_t i = 0; a && i < n; i++) {
        if (json_array_append_new(a, qcd_json_real(x[i]))) {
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
        jb_set(&b, design_keys[i], qcd_json_real(d[i]));
    return jb_take(&b);
}

static const char *const uq_method_names[] = {"taylor", "taylor_sigma", "unscented"};

/* The job spreads ws_max over roads (K > 1 roads, or the spectral
 * road-to-road model): then the documents say how much of ws_std that is. */
static int road_spread(const qc_job *job)
{
    return job->evaluation == QC_EVALUATION_SPECTRAL || job->road.realisations > 1;
}

/* Where a design's moments live: "taylor" for the paper's first-order
 * Taylor (uq.method "taylor", so {} keeps its bytes), "uq" for every other
 * uq.method, whose block then says which in its "method" (issue 25: the
 * name says what the block holds). */
static const char *moments_key(const qc_job *job)
{
    return job->uq.method == QC_UQ_TAYLOR ? "taylor" : "uq";
}

/* The moment block. The keys after p_fail appear only when the job asks for
 * something the paper's document does not have (another uq method, the
 * second-order means, several roads or the spectral evaluation), so that
 * the paper's document keeps its bytes. */
static json_t *taylor_json(const qc_job *job, const qc_moments *m)
{
    jb b = jb_new();
    jb_set(&b, "aw_mean", qcd_json_real(m->aw_mean));
    jb_set(&b, "aw_std", qcd_json_real(m->aw_std));
    jb_set(&b, "ws_mean", qcd_json_real(m->ws_mean));
    jb_set(&b, "ws_std", qcd_json_real(m->ws_std));
    jb_set(&b, "p_fail", qcd_json_real(m->p_fail));
    if (job->uq.method != QC_UQ_TAYLOR)
        jb_set(&b, "method", json_string(uq_method_names[job->uq.method]));
    if (job->uq.method != QC_UQ_TAYLOR || job->outputs.second_order) {
        jb_set(&b, "aw_mean_2nd", qcd_json_real(m->aw_mean_2nd));
        jb_set(&b, "ws_mean_2nd", qcd_json_real(m->ws_mean_2nd));
    }
    if (road_spread(job))
        jb_set(&b, "ws_road_std", qcd_json_real(m->ws_road_std));
    return jb_take(&b);
}

/* outputs.response: the curves of response.h on its fixed grid. */
static json_t *response_json(const qc_job *job, const double design[QC_NDESIGN])
{
    qc_response r;
    qc_response_curves(job, design, &r);
    jb b = jb_new();
    jb_set(&b, "f", jreals(r.f, QC_RESPONSE_POINTS));
    jb_set(&b, "seat", jreals(r.seat, QC_RESPONSE_POINTS));
    jb_set(&b, "seat_wk", jreals(r.seat_wk, QC_RESPONSE_POINTS));
    jb_set(&b, "ws", jreals(r.ws, QC_RESPONSE_POINTS));
    jb_set(&b, "wk", jreals(r.wk, QC_RESPONSE_POINTS));
    jb_set(&b, "road_psd", r.has_psd ? jreals(r.road_psd, QC_RESPONSE_POINTS) : json_null());
    return jb_take(&b);
}

static json_t *modes_json(const qc_job *job, const double design[QC_NDESIGN])
{
    qc_mode m[3];
    qc_response_modes(job, design, m);
    json_t *a = json_array();
    for (int i = 0; a && i < 3; i++) {
        jb b = jb_new();
        jb_set(&b, "f", qcd_json_real(m[i].f));
        jb_set(&b, "zeta", qcd_json_real(m[i].zeta));
        if (json_array_append_new(a, jb_take(&b))) {
            json_decref(a);
            a = NULL;
        }
    }
    return a;
}

static json_t *shares_json(const double v[QC_NX])
{
    jb b = jb_new();
    for (int i = 0; i < QC_NX; i++)
        jb_set(&b, x_keys[i], qcd_json_real(v[i]));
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
    jb_set(&b, "aw_mean", qcd_json_real(m->aw_mean));
    jb_set(&b, "aw_std", qcd_json_real(m->aw_std));
    jb_set(&b, "ws_mean", qcd_json_real(m->ws_mean));
    jb_set(&b, "ws_std", qcd_json_real(m->ws_std));
    jb_set(&b, "p_fail", qcd_json_real(m->p_fail));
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
        jb_set(&r2, "aw", qcd_json_real(d->mc_r2[0]));
        jb_set(&r2, "ws", qcd_json_real(d->mc_r2[1]));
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

/* D of the brief: design, [extras], aw, ws_max, [ws_max_std], taylor,
 * monte_carlo, histograms, [response, modes]. which selects the extras
 * (utility and front_index for the robust design, iterations and converged
 * for the deterministic one). */
static json_t *design_result_json(const qc_job *job, const qc_result *r, int which)
{
    const qc_design_result *d = &r->designs[which];
    jb b = jb_new();
    jb_set(&b, "design", design_json(d->design));
    if (which == QC_DESIGN_ROBUST) {
        jb_set(&b, "utility", qcd_json_real(d->utility));
        jb_set(&b, "front_index",
               r->robust_index >= 0 ? json_integer(r->robust_index) : json_null());
    } else if (which == QC_DESIGN_DETERMINISTIC) {
        jb_set(&b, "iterations", json_integer(r->pso_iterations));
        jb_set(&b, "converged", json_boolean(r->pso_converged));
    }
    jb_set(&b, "aw", qcd_json_real(d->aw));
    jb_set(&b, "ws_max", qcd_json_real(d->ws_max));
    if (road_spread(job))
        jb_set(&b, "ws_max_std", qcd_json_real(d->ws_max_std));
    if (d->ride.has && !b.bad && qc_ridedoc_figures(b.o, &d->ride, d->aw, job->exposure_hours))
        b.bad = 1; /* outputs.ride only */
    if (!b.bad && qc_consdoc_design(b.o, job, &d->cons))
        b.bad = 1; /* "constraints" only */
    json_t *t = taylor_json(job, &d->taylor), *m = mc_json(&d->mc, d);
    if (t && d->ride.has_moments && qc_ridedoc_moments(t, &d->ride.mean, &d->ride.std))
        b.bad = 1;
    if (m && d->ride.has_mc && qc_ridedoc_moments(m, &d->ride.mc_mean, &d->ride.mc_std))
        b.bad = 1;
    json_t *imp = importance_json(NULL, &d->importance), *mimp = json_object_get(m, "importance");
    if (imp && d->ride.has_importance && qc_ridedoc_shares(imp, d->ride.imp))
        b.bad = 1;
    if (mimp && d->ride.has_mc_importance && qc_ridedoc_shares(mimp, d->ride.mc_imp))
        b.bad = 1;
    jb_set(&b, moments_key(job), t);
    jb_set(&b, "importance", imp);
    jb_set(&b, "monte_carlo", m);
    jb hist = jb_new();
    jb_set(&hist, "aw", hist_json(r->edges_aw, d->hist_aw, r->bins));
    jb_set(&hist, "ws", hist_json(r->edges_ws, d->hist_ws, r->bins));
    if (d->ride.has_mc && !hist.bad && qc_ridedoc_histograms(hist.o, &d->ride))
        hist.bad = 1;
    jb_set(&b, "histograms", jb_take(&hist));
    if (job->outputs.response) {
        json_t *resp = response_json(job, d->design);
        if (resp && job->outputs.ride && qc_ridedoc_tyre_curve(resp, job, d->design))
            b.bad = 1;
        jb_set(&b, "response", resp);
        jb_set(&b, "modes", modes_json(job, d->design));
    }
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
    return qcd_json_real(0.5 * erfc(-((crit - mean) / std) / sqrt(2.0)));
}

static json_t *pareto_json(const qc_job *job, const qc_result *r)
{
    json_t *a = json_array();
    int susp = r->problem == QC_PROBLEM_SUSPENSION;
    /* The paper's pair keeps its keys (f2 is Var a_w, so aw_std = sqrt f2);
     * other objectives are also given under their names. */
    int named = susp && !qc_obj_is_default(job);
    char names[2][32];
    for (int o = 0; o < 2; o++)
        qc_obj_name(&job->objectives[o], names[o], sizeof names[o]);
    for (size_t i = 0; a && i < r->npareto; i++) {
        const double *f = r->pareto_f + 2 * i;
        jb b = jb_new();
        if (susp) {
            jb_set(&b, "design", design_json(r->pareto_x + (size_t)QC_NDESIGN * i));
        } else {
            jb_set(&b, "x", jreals(r->pareto_x + (size_t)r->dim * i, (size_t)r->dim));
        }
        jb_set(&b, "f1", qcd_json_real(f[0]));
        jb_set(&b, "f2", qcd_json_real(f[1]));
        if (susp) {
            double wm = r->pareto_ws ? r->pareto_ws[2 * i] : NAN;
            double ws = r->pareto_ws ? r->pareto_ws[2 * i + 1] : NAN;
            double viol = r->pareto_viol ? r->pareto_viol[i] : NAN;
            if (named) {
                jb_set(&b, names[0], qcd_json_real(f[0]));
                jb_set(&b, names[1], qcd_json_real(f[1]));
            } else {
                jb_set(&b, "aw_std", f[1] >= 0 ? qcd_json_real(sqrt(f[1])) : json_null());
            }
            jb_set(&b, "ws_mean", qcd_json_real(wm));
            jb_set(&b, "ws_std", qcd_json_real(ws));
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
        jb_set(&b, "hypervolume", qcd_json_real(h->hypervolume));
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
        jb_set(&b, "utility", qcd_json_real(c->utility));
        jb_set(&b, "taylor_p_fail", qcd_json_real(c->taylor_p_fail));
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
    jb_set(&b, "target", qcd_json_real(1.0 - job->reliability));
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
    json_t *objectives = qc_objdoc_result(job);
    if (objectives)
        jb_set(&b, "objectives", objectives);
    jb_set(&b, "pareto", pareto_json(job, res));
    if (susp && res->has_designs) {
        jb d = jb_new();
        jb_set(&d, "reference", design_result_json(job, res, QC_DESIGN_REFERENCE));
        jb_set(&d, "robust", design_result_json(job, res, QC_DESIGN_ROBUST));
        jb_set(&d, "deterministic", design_result_json(job, res, QC_DESIGN_DETERMINISTIC));
        jb_set(&b, "designs", jb_take(&d));
    } else if (susp) {
        jb_set(&b, "designs", json_null()); /* the key is always there for the suspension */
    }
    jb_set(&b, "feasible", json_boolean(res->feasible));
    jb_set(&b, "warnings", warnings_json(res));
    if (susp && res->has_verify)
        jb_set(&b, "verification", verification_json(job, res));
    jb ind = jb_new();
    jb_set(&ind, "hypervolume", qcd_json_real(res->hypervolume));
    jb_set(&ind, "hypervolume_reference", jreals(res->hypervolume_ref, 2));
    jb_set(&ind, "front_size", json_integer((json_int_t)res->npareto));
    if (!susp)
        jb_set(&ind, "igd", qcd_json_real(res->igd));
    jb_set(&b, "indicators", jb_take(&ind));
    jb_set(&b, "history", history_json(res));
    jb c = jb_new();
    jb_set(&c, "simulations", json_integer(cost ? cost->simulations : res->simulations));
    jb_set(&c, "wall_seconds", qcd_json_real(cost ? cost->wall_seconds : 0.0));
    jb_set(&c, "threads", json_integer(cost ? cost->threads : 0));
    jb_set(&b, "cost", jb_take(&c));
    return jb_take(&b);
}

json_t *qc_eval_to_json(const qc_job *job, const qc_design_result *d, int taylor, long mc,
                        int conventions)
{
    jb b = jb_new();
    jb_set(&b, "design", design_json(d->design));
    jb_set(&b, "aw", qcd_json_real(d->aw));
    jb_set(&b, "ws_max", qcd_json_real(d->ws_max));
    if (road_spread(job))
        jb_set(&b, "ws_max_std", qcd_json_real(d->ws_max_std));
    if (d->ride.has && !b.bad && qc_ridedoc_figures(b.o, &d->ride, d->aw, d->ride.hours))
        b.bad = 1;
    if (taylor) {
        json_t *t = taylor_json(job, &d->taylor);
        if (t && d->ride.has_moments && qc_ridedoc_moments(t, &d->ride.mean, &d->ride.std))
            b.bad = 1;
        jb_set(&b, moments_key(job), t);
        jb_set(&b, "importance", importance_json(NULL, &d->importance));
    }
    if (mc > 0) {
        json_t *m = mc_json(&d->mc, d);
        if (m && d->ride.has_mc && qc_ridedoc_moments(m, &d->ride.mc_mean, &d->ride.mc_std))
            b.bad = 1;
        jb_set(&b, "monte_carlo", m);
    }
    if (job->outputs.response) {
        json_t *resp = response_json(job, d->design);
        if (resp && d->ride.has && qc_ridedoc_tyre_curve(resp, job, d->design))
            b.bad = 1;
        jb_set(&b, "response", resp);
        jb_set(&b, "modes", modes_json(job, d->design));
    }
    if (conventions)
        jb_set(&b, "conventions", qc_jobspec_conventions(job));
    return jb_take(&b);
}

/* ---- CSV ------------------------------------------------------------------- */

typedef qcd_sbuf csvbuf;
#define csv_put qcd_sbuf_put

static void csv_value(csvbuf *b, const json_t *v, int first)
{
    if (!first)
        csv_put(b, ",", 1);
    char t[40];
    if (json_is_real(v) && isfinite(json_real_value(v)))
        csv_put(b, t, (size_t)qcd_json_format_real(json_real_value(v), t));
    else if (json_is_integer(v))
        csv_put(b, t,
                (size_t)snprintf(t, sizeof t, "%" JSON_INTEGER_FORMAT, json_integer_value(v)));
    else if (json_is_boolean(v))
        csv_put(b, json_is_true(v) ? "true" : "false", json_is_true(v) ? 4 : 5);
}

char *qc_pareto_csv(const json_t *doc)
{
    static const char *const susp_cols[][2] = {
        {"css", "css [N s/m]"},       {"kss", "kss [N/m]"},
        {"cs1", "cs1 [N s/m]"},       {"ks1", "ks1 [N/m]"},
        {"f1", "aw_mean [m/s^2]"},    {"f2", "aw_variance [(m/s^2)^2]"},
        {"aw_std", "aw_std [m/s^2]"}, {"ws_mean", "ws_mean [m]"},
        {"ws_std", "ws_std [m]"},     {"reliability", "reliability [1]"},
        {"feasible", "feasible"}};
    enum { NCOLS = sizeof susp_cols / sizeof susp_cols[0], AW_STD = 6 };
    const json_t *front = json_object_get(doc, "pareto");
    csvbuf b = {0};
    const json_t *first = json_array_get(front, 0);
    int susp = !first || json_object_get(first, "design") != NULL;
    size_t dim = susp ? 0 : json_array_size(json_object_get(first, "x"));
    /* Objectives of the engineer's choice head f1 and f2 with their names
     * and units; their front has no aw_std. */
    const json_t *obj = json_object_get(doc, "objectives");
    char head[2][96];
    for (int o = 0; o < 2; o++) {
        const json_t *e = json_array_get(obj, (size_t)o);
        const char *u = json_string_value(json_object_get(e, "unit"));
        if (e)
            snprintf(head[o], sizeof head[o], "%s [%s]",
                     json_string_value(json_object_get(e, "name")), u && *u ? u : "1");
        else
            snprintf(head[o], sizeof head[o], "%s", susp_cols[4 + o][1]);
    }
    if (susp) {
        for (size_t c = 0; c < NCOLS; c++) {
            if (c == AW_STD && obj)
                continue;
            const char *h = c == 4 || c == 5 ? head[c - 4] : susp_cols[c][1];
            if (c)
                csv_put(&b, ",", 1);
            csv_put(&b, h, strlen(h));
        }
    } else {
        char t[32];
        for (size_t k = 0; k < dim; k++)
            csv_put(&b, t, (size_t)snprintf(t, sizeof t, "x%zu,", k + 1));
        csv_put(&b, "f1,f2", 5);
    }
    csv_put(&b, "\r\n", 2);
    for (size_t i = 0; i < json_array_size(front); i++) {
        const json_t *p = json_array_get(front, i);
        if (susp) {
            const json_t *d = json_object_get(p, "design");
            for (size_t c = 0; c < NCOLS; c++)
                if (c != AW_STD || !obj)
                    csv_value(&b,
                              c < 4 ? json_object_get(d, susp_cols[c][0])
                                    : json_object_get(p, susp_cols[c][0]),
                              c == 0);
        } else {
            const json_t *x = json_object_get(p, "x");
            for (size_t k = 0; k < dim; k++)
                csv_value(&b, json_array_get(x, k), k == 0);
            csv_value(&b, json_object_get(p, "f1"), dim == 0);
            csv_value(&b, json_object_get(p, "f2"), 0);
        }
        csv_put(&b, "\r\n", 2);
    }
    return qcd_sbuf_take(&b, NULL);
}

json_t *qc_series_to_json(const qc_series *s)
{
    jb b = jb_new();
    /* The series is always a time-domain simulation, whatever the job's
     * evaluation: with "spectral" its aw and ws_max are not the document's
     * (issue 26). */
    jb_set(&b, "model", json_string("time"));
    jb_set(&b, "dt", qcd_json_real(s->dt));
    jb_set(&b, "t", jreals(s->t, s->n));
    jb_set(&b, "road", jreals(s->xi, s->n));
    jb_set(&b, "aw_wk", jreals(s->aw, s->n));
    jb_set(&b, "seat", jreals(s->seat, s->n));
    jb_set(&b, "ws", jreals(s->ws, s->n));
    jb_set(&b, "tyre_force", jreals(s->tyre, s->n));
    jb_set(&b, "aw", qcd_json_real(s->aw_rms));
    jb_set(&b, "ws_max", qcd_json_real(s->ws_max));
    if (s->npsd) {
        jb p = jb_new();
        jb_set(&p, "n", jreals(s->n_psd, s->npsd));
        jb_set(&p, "gd", jreals(s->gd, s->npsd));
        jb_set(&p, "class_lower", jreals(s->gd_lo, s->npsd));
        jb_set(&p, "class_upper", jreals(s->gd_hi, s->npsd));
        jb_set(&b, "road_psd", jb_take(&p));
    } else {
        jb_set(&b, "road_psd", json_null());
    }
    return jb_take(&b);
}
