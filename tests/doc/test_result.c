/*
 * test_result.c - the result document and the eval output (server/doc/result.c).
 *
 * Builds small qc_result values by hand (a suspension run and a zdt run),
 * renders them and checks key order and names, the values (including the
 * derived aw_std and reliability), NaN and Inf as null, byte-identical
 * output for identical input, and conformance to schema/result.schema.json
 * (and its #/$defs/eval for qc_eval_to_json); the importance factors in the
 * exact shape the page reads, feasible and warnings, and the verification
 * block (only when the job asked for it).
 */
#include "jobspec.h"
#include "jsonw.h"
#include "result.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "minischema.h"
#include "qctest.h"

#ifndef QCAR_SOURCE_DIR
#define QCAR_SOURCE_DIR "."
#endif

/* Storage for the hand-built results. */
typedef struct fixture {
    qc_result r;
    double px[3 * QC_NDESIGN], pf[3 * 2], pws[3 * 2], pviol[3];
    double edges_aw[4], edges_ws[4];
    long hist[QC_NDESIGNS][2][3];
    qc_history_row hist_rows[2];
} fixture;

static void fill_moments(qc_design_result *d, double base)
{
    const double share[QC_NX] = {0.5, 0.1, 0.0, 0.05, 0.05, 0.1, 0.2};
    for (int i = 0; i < QC_NX; i++) {
        d->importance.aw[i] = d->importance.ws[i] = share[i];
        d->mc_importance.aw[i] = d->mc_importance.ws[i] = share[i];
    }
    d->mc_r2[0] = 0.99;
    d->mc_r2[1] = 0.98;
    d->has_importance = 1;
    d->aw = base;
    d->ws_max = 0.28 + base / 100;
    d->taylor = (qc_moments){
        .aw_mean = base, .aw_std = base / 20, .ws_mean = 0.281, .ws_std = 0.0151, .p_fail = 0.1055};
    d->mc = (qc_mc_stats){.aw_mean = base * 1.001,
                          .aw_std = base / 19,
                          .ws_mean = 0.282,
                          .ws_std = 0.0155,
                          .p_fail = 0.1426,
                          .p_fail_lo = 0.1359,
                          .p_fail_hi = 0.1496,
                          .samples = 10000,
                          .failures = 1426,
                          .aw_min = base * 0.9,
                          .aw_max = base * 1.1,
                          .ws_min = 0.25,
                          .ws_max = 0.32};
}

static void make_suspension(fixture *f)
{
    memset(f, 0, sizeof *f);
    qc_result *r = &f->r;
    r->problem = QC_PROBLEM_SUSPENSION;
    r->dim = QC_NDESIGN;
    r->npareto = 3;
    const double x[3][4] = {
        {1500, 50000, 900, 29000}, {1800, 52000, 1000, 30000}, {2100, 55000, 1100, 31000}};
    for (int i = 0; i < 3; i++) {
        memcpy(f->px + 4 * i, x[i], sizeof x[i]);
        f->pf[2 * i] = 0.28 + 0.005 * i;
        f->pf[2 * i + 1] = 4e-4 - 5e-5 * i;
        f->pws[2 * i] = 0.28;
        f->pws[2 * i + 1] = 0.015;
        f->pviol[i] = 0;
    }
    f->pviol[2] = 1e-3;      /* infeasible */
    f->pws[2 * 2 + 1] = 0;   /* no spread: reliability 1 or 0 */
    f->pws[2 * 2] = 0.31;    /* above ws_crit: reliability 0 */
    f->pws[2 * 1 + 1] = NAN; /* unknown spread: reliability null */
    r->pareto_x = f->px;
    r->pareto_f = f->pf;
    r->pareto_ws = f->pws;
    r->pareto_viol = f->pviol;
    r->robust_index = 1;
    r->has_designs = 1;
    r->bins = 3;
    const double eaw[4] = {0.25, 0.3, 0.35, 0.4}, ews[4] = {0.25, 0.27, 0.29, 0.31};
    memcpy(f->edges_aw, eaw, sizeof eaw);
    memcpy(f->edges_ws, ews, sizeof ews);
    r->edges_aw = f->edges_aw;
    r->edges_ws = f->edges_ws;
    const double base[QC_NDESIGNS] = {0.3908, 0.2891, 0.2776};
    const double design[QC_NDESIGNS][4] = {
        {2500, 100000, 1250, 30000}, {1800, 52000, 1000, 30000}, {1700, 50000, 950, 29500}};
    for (int k = 0; k < QC_NDESIGNS; k++) {
        qc_design_result *d = &r->designs[k];
        memcpy(d->design, design[k], sizeof design[k]);
        fill_moments(d, base[k]);
        for (int b = 0; b < 3; b++) {
            f->hist[k][0][b] = 1000 * (k + 1) + b;
            f->hist[k][1][b] = 2000 * (k + 1) + b;
        }
        d->hist_aw = f->hist[k][0];
        d->hist_ws = f->hist[k][1];
        d->violation = k == QC_DESIGN_DETERMINISTIC ? 0.01 : 0;
    }
    r->designs[QC_DESIGN_ROBUST].utility = 0.25;
    r->feasible = 1;
    r->taylor_index = 1;
    r->pso_iterations = 123;
    r->pso_converged = 1;
    r->hypervolume = 0.75;
    r->hypervolume_ref[0] = 1.1;
    r->hypervolume_ref[1] = 1.1;
    r->igd = NAN;
    f->hist_rows[0] = (qc_history_row){1, 600, 0.5, 10};
    f->hist_rows[1] = (qc_history_row){2, 1200, 0.6, 12};
    r->history = f->hist_rows;
    r->nhistory = 2;
    r->simulations = 400920;
}

static void make_zdt(fixture *f, int dim)
{
    memset(f, 0, sizeof *f);
    qc_result *r = &f->r;
    r->problem = QC_PROBLEM_ZDT1;
    r->dim = dim;
    r->npareto = 2;
    double *x = calloc((size_t)(2 * dim), sizeof *x);
    x[0] = 0;
    x[dim] = 1;
    r->pareto_x = x;
    f->pf[0] = 0;
    f->pf[1] = 1;
    f->pf[2] = 1;
    f->pf[3] = 0;
    r->pareto_f = f->pf;
    r->robust_index = -1;
    r->hypervolume = 0.6;
    r->hypervolume_ref[0] = 1;
    r->hypervolume_ref[1] = 1;
    r->igd = 0.0123;
    r->simulations = 4000;
    r->feasible = 1;
}

static char *render(const qc_job *job, const qc_result *r, const qc_cost *c)
{
    json_t *v = qc_result_to_json(job, r, c);
    char *s = qcd_json_dump(v);
    json_decref(v);
    return s;
}

static int keys_are(const json_t *o, const char *const *keys, size_t n)
{
    if (!json_is_object(o) || json_object_size(o) != n)
        return 0;
    size_t i = 0;
    for (void *it = json_object_iter((json_t *)o); it; it = json_object_iter_next((json_t *)o, it))
        if (strcmp(json_object_iter_key(it), keys[i++]))
            return 0;
    return 1;
}
#define KEYS(o, ...)                                                                               \
    keys_are(o, (const char *const[]){__VA_ARGS__},                                                \
             sizeof((const char *const[]){__VA_ARGS__}) / sizeof(const char *))

static double num(const json_t *o, const char *k)
{
    return json_number_value(json_object_get(o, k));
}

static void test_suspension(ms_ctx *ms, json_t *rs)
{
    qc_job job;
    qc_job_defaults(&job);
    fixture f;
    make_suspension(&f);
    qc_cost cost = {400950, 12.5, 2};

    json_t *v = qc_result_to_json(&job, &f.r, &cost);
    check(v != NULL, "suspension result renders");
    check(KEYS(v, "job", "pareto", "designs", "feasible", "warnings", "indicators", "history",
               "cost"),
          "top-level keys in order");
    check(json_is_true(json_object_get(v, "feasible")) &&
              json_array_size(json_object_get(v, "warnings")) == 0,
          "feasible: true, warnings: []");

    /* The job part is the normalised spec. */
    json_t *spec = qc_jobspec_to_json(&job);
    check(json_equal(json_object_get(v, "job"), spec), "job = qc_jobspec_to_json");
    json_decref(spec);

    json_t *pareto = json_object_get(v, "pareto");
    check(json_array_size(pareto) == 3, "three front points");
    json_t *p0 = json_array_get(pareto, 0), *p1 = json_array_get(pareto, 1),
           *p2 = json_array_get(pareto, 2);
    check(KEYS(p0, "design", "f1", "f2", "aw_std", "ws_mean", "ws_std", "reliability", "feasible"),
          "front point keys in order");
    check(KEYS(json_object_get(p0, "design"), "css", "kss", "cs1", "ks1"), "design keys in order");
    check(num(json_object_get(p0, "design"), "kss") == 50000, "front design values");
    check(num(p0, "f1") == 0.28 && num(p0, "f2") == 4e-4, "f1, f2");
    check_rel(num(p0, "aw_std"), 0.02, 1e-12, "aw_std = sqrt(f2)");
    /* Phi((0.3 - 0.28) / 0.015) = Phi(1.3333) */
    check_rel(num(p0, "reliability"), 0.90878878027413212, 1e-12, "reliability = Phi(z)");
    check(json_is_true(json_object_get(p0, "feasible")), "viol 0 -> feasible");
    check(json_is_null(json_object_get(p1, "ws_std")) &&
              json_is_null(json_object_get(p1, "reliability")),
          "NaN ws_std -> null, and its reliability null");
    check(num(p2, "reliability") == 0 && json_is_real(json_object_get(p2, "reliability")),
          "ws_std 0 above ws_crit -> reliability 0");
    check(json_is_false(json_object_get(p2, "feasible")), "viol > 0 -> infeasible");

    json_t *designs = json_object_get(v, "designs");
    check(KEYS(designs, "reference", "robust", "deterministic"), "designs keys in order");
    json_t *ref = json_object_get(designs, "reference");
    json_t *rob = json_object_get(designs, "robust");
    json_t *det = json_object_get(designs, "deterministic");
    check(KEYS(ref, "design", "aw", "ws_max", "taylor", "importance", "monte_carlo", "histograms"),
          "reference keys in order");
    check(KEYS(rob, "design", "utility", "front_index", "aw", "ws_max", "taylor", "importance",
               "monte_carlo", "histograms"),
          "robust keys in order");
    check(KEYS(det, "design", "iterations", "converged", "aw", "ws_max", "taylor", "importance",
               "monte_carlo", "histograms"),
          "deterministic keys in order");
    /* The importance factors in the shape the page is built against:
     * designs.<d>.importance = {"aw": {var: share}, "ws": {...}} and
     * designs.<d>.monte_carlo.importance = {"method", "aw", "ws"}. */
    json_t *imp = json_object_get(rob, "importance");
    check(KEYS(imp, "aw", "ws") &&
              KEYS(json_object_get(imp, "aw"), "ms", "mc", "kp1", "css", "kss", "cs1", "ks1") &&
              KEYS(json_object_get(imp, "ws"), "ms", "mc", "kp1", "css", "kss", "cs1", "ks1"),
          "importance: aw and ws, the seven variables in order");
    check(num(json_object_get(imp, "aw"), "ms") == 0.5 &&
              num(json_object_get(imp, "ws"), "ks1") == 0.2,
          "importance values");
    json_t *mimp = json_object_get(json_object_get(rob, "monte_carlo"), "importance");
    check(KEYS(mimp, "method", "aw", "ws") &&
              !strcmp(json_string_value(json_object_get(mimp, "method")), "src2") &&
              KEYS(json_object_get(mimp, "ws"), "ms", "mc", "kp1", "css", "kss", "cs1", "ks1"),
          "monte_carlo.importance: method src2, aw, ws");
    check(num(rob, "utility") == 0.25 &&
              json_integer_value(json_object_get(rob, "front_index")) == 1,
          "robust: utility and front index");
    check(json_integer_value(json_object_get(det, "iterations")) == 123 &&
              json_is_true(json_object_get(det, "converged")),
          "deterministic: iterations and converged");
    check(num(ref, "aw") == 0.3908 && num(json_object_get(ref, "design"), "ks1") == 30000,
          "reference values");
    json_t *ty = json_object_get(ref, "taylor");
    check(KEYS(ty, "aw_mean", "aw_std", "ws_mean", "ws_std", "p_fail"), "taylor keys in order");
    check(num(ty, "p_fail") == 0.1055, "taylor p_fail");
    json_t *mc = json_object_get(ref, "monte_carlo");
    check(KEYS(mc, "aw_mean", "aw_std", "ws_mean", "ws_std", "p_fail", "p_fail_ci", "samples",
               "failures", "importance", "importance_r2"),
          "monte_carlo keys in order");
    check(num(json_object_get(mc, "importance_r2"), "ws") == 0.98, "importance_r2 values");
    json_t *ci = json_object_get(mc, "p_fail_ci");
    check(json_array_size(ci) == 2 && json_real_value(json_array_get(ci, 0)) == 0.1359 &&
              json_real_value(json_array_get(ci, 1)) == 0.1496,
          "p_fail_ci = [lo, hi]");
    check(json_integer_value(json_object_get(mc, "samples")) == 10000 &&
              json_integer_value(json_object_get(mc, "failures")) == 1426,
          "samples and failures are integers");
    json_t *h = json_object_get(ref, "histograms");
    check(KEYS(h, "aw", "ws"), "histograms keys");
    json_t *haw = json_object_get(h, "aw");
    check(KEYS(haw, "edges", "counts"), "histogram keys");
    check(json_array_size(json_object_get(haw, "edges")) == 4 &&
              json_array_size(json_object_get(haw, "counts")) == 3,
          "bins + 1 edges, bins counts");
    check(json_integer_value(json_array_get(json_object_get(haw, "counts"), 2)) == 1002,
          "counts values");
    json_t *hws_det = json_object_get(json_object_get(det, "histograms"), "ws");
    check(json_real_value(json_array_get(json_object_get(hws_det, "edges"), 3)) == 0.31 &&
              json_integer_value(json_array_get(json_object_get(hws_det, "counts"), 0)) == 6000,
          "shared edges, per-design counts");

    json_t *ind = json_object_get(v, "indicators");
    check(KEYS(ind, "hypervolume", "hypervolume_reference", "front_size"),
          "suspension indicators: no igd");
    check(num(ind, "hypervolume") == 0.75 &&
              json_integer_value(json_object_get(ind, "front_size")) == 3,
          "indicator values");
    json_t *hist = json_object_get(v, "history");
    check(json_array_size(hist) == 2 && KEYS(json_array_get(hist, 0), "iteration", "simulations",
                                             "hypervolume", "front_size"),
          "history rows");
    check(json_integer_value(json_object_get(json_array_get(hist, 1), "simulations")) == 1200,
          "history values");
    json_t *c = json_object_get(v, "cost");
    check(KEYS(c, "simulations", "wall_seconds", "threads"), "cost keys");
    check(json_integer_value(json_object_get(c, "simulations")) == 400950 &&
              num(c, "wall_seconds") == 12.5 &&
              json_integer_value(json_object_get(c, "threads")) == 2,
          "cost values");

    check(ms_validate(ms, rs, rs, v), "suspension result fits result.schema.json %s", ms->where);
    json_decref(v);

    /* Same input, same bytes; and a different input, different bytes. */
    char *a = render(&job, &f.r, &cost), *b = render(&job, &f.r, &cost);
    check(a && b && strcmp(a, b) == 0, "identical bytes twice");
    check(a && a[strlen(a) - 1] == '\n' && strchr(a, '\n') == a + strlen(a) - 1,
          "one line and a final newline");
    check(a && strstr(a, "\"f1\":0.28,") != NULL,
          "shortest round-trip reals (0.28, not 17 digits)");
    check(a && strstr(a, "\"wall_seconds\":12.5,") != NULL, "compact output");
    free(b);
    f.r.designs[0].aw = 0.39080000000000004;
    b = render(&job, &f.r, &cost);
    check(b && strcmp(a, b) != 0, "the last bit of a double changes the bytes");
    free(a);
    free(b);

    /* Non-finite values anywhere render as null. */
    make_suspension(&f);
    f.r.designs[QC_DESIGN_DETERMINISTIC].mc.aw_std = NAN;
    f.r.designs[QC_DESIGN_DETERMINISTIC].taylor.ws_mean = INFINITY;
    f.r.designs[QC_DESIGN_REFERENCE].mc.p_fail_hi = -INFINITY;
    f.r.edges_aw[0] = NAN;
    f.r.hypervolume = NAN;
    f.pf[0] = NAN;
    f.r.history[0].hypervolume = NAN;
    v = qc_result_to_json(&job, &f.r, NULL);
    check(v != NULL, "non-finite values still render");
    det = json_object_get(json_object_get(v, "designs"), "deterministic");
    check(json_is_null(json_object_get(json_object_get(det, "monte_carlo"), "aw_std")) &&
              json_is_null(json_object_get(json_object_get(det, "taylor"), "ws_mean")),
          "NaN and Inf -> null");
    check(
        json_is_null(json_array_get(
            json_object_get(json_object_get(json_object_get(designs = json_object_get(v, "designs"),
                                                            "reference"),
                                            "monte_carlo"),
                            "p_fail_ci"),
            1)),
        "-Inf -> null");
    check(json_is_null(json_object_get(json_object_get(v, "indicators"), "hypervolume")),
          "NaN hypervolume -> null");
    check(json_is_null(json_object_get(json_array_get(json_object_get(v, "pareto"), 0), "f1")),
          "NaN f1 -> null");
    c = json_object_get(v, "cost");
    check(json_integer_value(json_object_get(c, "simulations")) == 400920 &&
              json_integer_value(json_object_get(c, "threads")) == 0,
          "no cost given: simulations from the result");
    check(ms_validate(ms, rs, rs, v), "result with nulls fits the schema %s", ms->where);
    a = qcd_json_dump(v);
    check(a && strstr(a, "nan") == NULL && strstr(a, "inf") == NULL, "no nan/inf tokens");
    free(a);
    json_decref(v);

    /* No histograms, no design A. */
    make_suspension(&f);
    f.r.bins = 0;
    f.r.robust_index = -1;
    v = qc_result_to_json(&job, &f.r, &cost);
    rob = json_object_get(json_object_get(v, "designs"), "robust");
    check(json_is_null(json_object_get(rob, "front_index")), "front_index -1 -> null");
    check(json_is_null(json_object_get(json_object_get(rob, "histograms"), "aw")),
          "no bins -> histogram null");
    check(ms_validate(ms, rs, rs, v), "result without histograms fits the schema %s", ms->where);
    json_decref(v);

    /* A suspension run without designs still has the key. */
    make_suspension(&f);
    f.r.has_designs = 0;
    v = qc_result_to_json(&job, &f.r, &cost);
    check(json_is_null(json_object_get(v, "designs")), "no designs -> \"designs\": null");
    check(ms_validate(ms, rs, rs, v), "designs null fits the schema %s", ms->where);
    json_decref(v);

    /* An empty front. */
    make_suspension(&f);
    f.r.npareto = 0;
    v = qc_result_to_json(&job, &f.r, &cost);
    check(json_array_size(json_object_get(v, "pareto")) == 0, "empty front renders []");
    check(ms_validate(ms, rs, rs, v), "empty front fits the schema %s", ms->where);
    json_decref(v);

    /* Fresh roads: the cluster interval after the Wilson one. */
    make_suspension(&f);
    f.r.designs[QC_DESIGN_ROBUST].mc.road_clusters = 256;
    f.r.designs[QC_DESIGN_ROBUST].mc.p_fail_lo_roads = 0.13;
    f.r.designs[QC_DESIGN_ROBUST].mc.p_fail_hi_roads = 0.16;
    v = qc_result_to_json(&job, &f.r, &cost);
    json_t *rmc =
        json_object_get(json_object_get(json_object_get(v, "designs"), "robust"), "monte_carlo");
    check(KEYS(rmc, "aw_mean", "aw_std", "ws_mean", "ws_std", "p_fail", "p_fail_ci",
               "p_fail_ci_roads", "samples", "failures", "importance", "importance_r2") &&
              json_real_value(json_array_get(json_object_get(rmc, "p_fail_ci_roads"), 1)) == 0.16,
          "fresh roads: p_fail_ci_roads after p_fail_ci");
    check(ms_validate(ms, rs, rs, v), "a fresh-road result fits the schema %s", ms->where);
    json_decref(v);

    /* Infeasible: the flag and the warnings, in order. */
    make_suspension(&f);
    f.r.feasible = 0;
    f.r.nwarnings = 2;
    strcpy(f.r.warnings[0].code, "no-feasible-design");
    strcpy(f.r.warnings[0].message, "no design on the robust front meets the constraint");
    strcpy(f.r.warnings[1].code, "robust-design-misses-target");
    strcpy(f.r.warnings[1].message, "17.3 % against 10 %");
    v = qc_result_to_json(&job, &f.r, &cost);
    json_t *w = json_object_get(v, "warnings");
    check(json_is_false(json_object_get(v, "feasible")) && json_array_size(w) == 2 &&
              KEYS(json_array_get(w, 0), "code", "message") &&
              !strcmp(json_string_value(json_object_get(json_array_get(w, 1), "code")),
                      "robust-design-misses-target"),
          "feasible false and the warnings in order");
    check(ms_validate(ms, rs, rs, v), "an infeasible result fits the schema %s", ms->where);
    json_decref(v);
    strcpy(f.r.warnings[1].code, "something-else");
    v = qc_result_to_json(&job, &f.r, &cost);
    check(!ms_validate(ms, rs, rs, v), "schema refuses an undocumented warning code");
    json_decref(v);

    /* With robust.verify: the verification block after the warnings. */
    make_suspension(&f);
    qc_job vj;
    qc_job_defaults(&vj);
    vj.verify.candidates = 2;
    vj.verify.samples = 500;
    f.r.has_verify = 1;
    f.r.taylor_index = 0;
    f.r.verify.ncand = 2;
    f.r.verify.samples = 500;
    f.r.verify.target = 0.1;
    for (int k = 0; k < 2; k++) {
        qc_verify_candidate *vc = &f.r.verify.cand[k];
        vc->front_index = k;
        memcpy(vc->design, f.px + 4 * k, sizeof vc->design);
        vc->utility = 0.2 + 0.01 * k;
        vc->taylor_p_fail = 0.09;
        vc->mc = f.r.designs[0].mc;
        vc->mc.p_fail = k ? 0.08 : 0.14;
        vc->passed = k == 1;
    }
    f.r.verify.chosen = 1;
    f.r.verify.any_passed = 1;
    v = qc_result_to_json(&vj, &f.r, &cost);
    check(KEYS(v, "job", "pareto", "designs", "feasible", "warnings", "verification", "indicators",
               "history", "cost"),
          "with verification: its block after the warnings");
    json_t *ver = json_object_get(v, "verification");
    check(KEYS(ver, "roads", "samples", "target", "taylor_choice", "choice", "any_passed",
               "candidates") &&
              json_integer_value(json_object_get(ver, "choice")) == 1 &&
              json_integer_value(
                  json_object_get(json_object_get(ver, "taylor_choice"), "front_index")) == 0 &&
              json_array_size(json_object_get(ver, "candidates")) == 2,
          "verification: the Taylor choice, the verified one, the candidates");
    json_t *c1 = json_array_get(json_object_get(ver, "candidates"), 1);
    check(KEYS(c1, "front_index", "design", "utility", "taylor_p_fail", "monte_carlo", "passed") &&
              json_is_true(json_object_get(c1, "passed")) &&
              !json_object_get(json_object_get(c1, "monte_carlo"), "importance"),
          "a candidate: its numbers and its Monte Carlo (without importance)");
    check(ms_validate(ms, rs, rs, v), "a verified result fits the schema %s", ms->where);
    json_decref(v);

    /* The schema notices a wrong document. */
    make_suspension(&f);
    v = qc_result_to_json(&job, &f.r, &cost);
    json_object_del(json_object_get(v, "designs"), "robust");
    check(!ms_validate(ms, rs, rs, v), "schema refuses a result without designs.robust");
    json_object_del(v, "designs");
    check(!ms_validate(ms, rs, rs, v), "schema refuses a suspension result without designs");
    json_decref(v);
    v = qc_result_to_json(&job, &f.r, &cost);
    json_object_set_new(json_object_get(v, "cost"), "extra", json_true());
    check(!ms_validate(ms, rs, rs, v), "schema refuses an extra key");
    json_decref(v);
    v = qc_result_to_json(&job, &f.r, &cost);
    json_object_del(json_object_get(json_object_get(v, "job"), "road"), "psd");
    check(!ms_validate(ms, rs, rs, v), "schema refuses a job part missing a field");
    json_decref(v);
}

static void test_zdt(ms_ctx *ms, json_t *rs)
{
    qc_job job;
    qc_spec_errors e;
    const char *doc = "{\"problem\": \"zdt1\", \"dimensions\": 3}";
    check(qc_jobspec_parse(doc, strlen(doc), &job, &e) == 0, "zdt1 job");
    fixture f;
    make_zdt(&f, 3);
    json_t *v = qc_result_to_json(&job, &f.r, NULL);
    check(v != NULL, "zdt result renders");
    check(KEYS(v, "job", "pareto", "feasible", "warnings", "indicators", "history", "cost"),
          "zdt: no designs; feasible and warnings");
    json_t *p1 = json_array_get(json_object_get(v, "pareto"), 1);
    check(KEYS(p1, "x", "f1", "f2"), "zdt point keys");
    json_t *x = json_object_get(p1, "x");
    check(json_array_size(x) == 3 && json_real_value(json_array_get(x, 0)) == 1, "zdt x vector");
    json_t *ind = json_object_get(v, "indicators");
    check(KEYS(ind, "hypervolume", "hypervolume_reference", "front_size", "igd"),
          "zdt indicators with igd");
    check(num(ind, "igd") == 0.0123, "igd value");
    check(json_is_array(json_object_get(v, "history")) &&
              json_array_size(json_object_get(v, "history")) == 0,
          "empty history renders []");
    check(ms_validate(ms, rs, rs, v), "zdt result fits result.schema.json %s", ms->where);
    json_object_del(json_object_get(v, "indicators"), "igd");
    check(!ms_validate(ms, rs, rs, v), "schema wants igd for zdt");
    json_decref(v);
    free(f.r.pareto_x);
}

static void test_eval(ms_ctx *ms, json_t *rs)
{
    qc_job job;
    qc_job_defaults(&job);
    fixture f;
    make_suspension(&f);
    json_t *eval = json_object_get(json_object_get(rs, "$defs"), "eval");
    const qc_design_result *d = &f.r.designs[QC_DESIGN_REFERENCE];

    json_t *v = qc_eval_to_json(&job, d, 1, 1000, 1);
    check(KEYS(v, "design", "aw", "ws_max", "taylor", "importance", "monte_carlo", "conventions"),
          "eval keys with taylor and mc");
    check(json_object_get(json_object_get(v, "monte_carlo"), "importance") != NULL,
          "eval monte_carlo has its importance");
    json_t *mc = json_object_get(v, "monte_carlo");
    check(json_object_get(mc, "p_fail_ci") && json_object_get(mc, "samples"),
          "eval mc has p_fail_ci and samples");
    json_t *conv = qc_jobspec_conventions(&job);
    check(json_equal(json_object_get(v, "conventions"), conv), "eval conventions");
    json_decref(conv);
    check(ms_validate(ms, rs, eval, v), "eval fits #/$defs/eval %s", ms->where);
    json_decref(v);

    v = qc_eval_to_json(&job, d, 0, 0, 1);
    check(KEYS(v, "design", "aw", "ws_max", "conventions"), "eval without taylor and mc");
    check(ms_validate(ms, rs, eval, v), "plain eval fits #/$defs/eval %s", ms->where);
    json_decref(v);

    v = qc_eval_to_json(&job, d, 1, 0, 1);
    check(KEYS(v, "design", "aw", "ws_max", "taylor", "importance", "conventions"),
          "eval with taylor only");
    check(ms_validate(ms, rs, eval, v), "eval with taylor fits #/$defs/eval %s", ms->where);
    json_decref(v);
    v = qc_eval_to_json(&job, d, 0, 5, 1);
    check(KEYS(v, "design", "aw", "ws_max", "monte_carlo", "conventions"), "eval with mc only");
    json_decref(v);

    /* The ride figures (issue 20): beside aw, their moments in both blocks,
     * null where not available; in a result's designs only with
     * outputs.ride. */
    qc_design_result dr = *d;
    dr.ride.has = dr.ride.has_moments = dr.ride.has_mc = 1;
    dr.ride.fs = 8637.7;
    dr.ride.hours = 8;
    for (int i = 0; i < QC_RIDE_N; i++) {
        dr.ride.at_mean.v[i] = dr.ride.mean.v[i] = dr.ride.mc_mean.v[i] = 0.1 * (i + 1);
        dr.ride.std.v[i] = dr.ride.mc_std.v[i] = 0.01;
    }
    dr.ride.at_mean.v[QC_RIDE_MTVV] = NAN;
    v = qc_eval_to_json(&job, &dr, 1, 1000, 1);
    check(KEYS(v, "design", "aw", "ws_max", "dtl", "dtl_max", "liftoff", "vdv", "crest", "mtvv",
               "static_load", "iso2631", "taylor", "importance", "monte_carlo", "conventions"),
          "eval with the ride figures: their keys beside aw");
    check(json_is_null(json_object_get(v, "mtvv")) &&
              json_real_value(json_object_get(json_object_get(v, "taylor"), "vdv_mean")) == 0.4 &&
              json_real_value(json_object_get(json_object_get(v, "monte_carlo"), "crest_std")) ==
                  0.01,
          "eval ride: null mtvv, vdv_mean in taylor, crest_std in monte_carlo");
    check(ms_validate(ms, rs, eval, v), "eval with the ride figures fits #/$defs/eval %s",
          ms->where);
    json_decref(v);
    job.outputs.ride = 1;
    /* A run's designs also carry the figures' shares and histograms. */
    static const double edges[4] = {0.05, 0.06, 0.07, 0.08};
    static const long counts[3] = {10, 20, 5};
    dr.ride.has_importance = dr.ride.has_mc_importance = 1;
    dr.ride.bins = 3;
    for (int i = 0; i < QC_RIDE_N; i++) {
        for (int k = 0; k < QC_NX; k++)
            dr.ride.imp[i][k] = dr.ride.mc_imp[i][k] = 1.0 / QC_NX;
        dr.ride.edges[i] = i == QC_RIDE_MTVV ? NULL : edges;
        dr.ride.hist[i] = i == QC_RIDE_MTVV ? NULL : counts;
    }
    f.r.designs[QC_DESIGN_ROBUST].ride = dr.ride;
    f.r.designs[QC_DESIGN_REFERENCE].ride = dr.ride;
    f.r.designs[QC_DESIGN_DETERMINISTIC].ride = dr.ride;
    qc_cost cost = {123, 1.5, 2};
    v = qc_result_to_json(&job, &f.r, &cost);
    json_t *rob = json_object_get(json_object_get(v, "designs"), "robust");
    check(json_object_get(rob, "dtl") && json_object_get(rob, "iso2631") &&
              json_object_get(json_object_get(rob, "taylor"), "dtl_mean"),
          "outputs.ride: the designs carry the figures");
    json_t *rh = json_object_get(json_object_get(rob, "histograms"), "dtl");
    check(json_integer_value(json_array_get(json_object_get(rh, "counts"), 1)) == 20 &&
              json_is_null(json_object_get(json_object_get(rob, "histograms"), "mtvv")) &&
              json_object_get(json_object_get(rob, "importance"), "vdv") &&
              json_object_get(json_object_get(json_object_get(rob, "monte_carlo"), "importance"),
                              "crest"),
          "outputs.ride: histograms (mtvv null) and importance of the figures");
    check(ms_validate(ms, rs, rs, v), "a result with outputs.ride fits the schema %s", ms->where);
    json_object_set_new(json_object_get(json_object_get(rob, "iso2631"), "health"), "reading",
                        json_string("bogus"));
    check(!ms_validate(ms, rs, rs, v), "the schema refuses a design's unknown health reading");
    json_decref(v);
    job.outputs.ride = 0;
    memset(&f.r.designs[QC_DESIGN_ROBUST].ride, 0, sizeof dr.ride);
    memset(&f.r.designs[QC_DESIGN_REFERENCE].ride, 0, sizeof dr.ride);
    memset(&f.r.designs[QC_DESIGN_DETERMINISTIC].ride, 0, sizeof dr.ride);

    char *a, *b;
    v = qc_eval_to_json(&job, d, 1, 1000, 1);
    a = qcd_json_dump(v);
    json_decref(v);
    v = qc_eval_to_json(&job, d, 1, 1000, 1);
    b = qcd_json_dump(v);
    json_decref(v);
    check(a && b && strcmp(a, b) == 0, "eval: identical bytes twice");
    free(a);
    free(b);
}

/* The opt-in keys (issues 11 and 12): absent for the paper's job, present
 * and schema-valid when the job asks for them. */
static void test_extras(ms_ctx *ms, json_t *rs)
{
    qc_job job;
    qc_job_defaults(&job);
    fixture f;
    make_suspension(&f);
    json_t *eval = json_object_get(json_object_get(rs, "$defs"), "eval");
    qc_design_result *d = &f.r.designs[QC_DESIGN_REFERENCE];
    d->ws_max_std = 0.004;
    d->taylor.aw_mean_2nd = 0.3912;
    d->taylor.ws_mean_2nd = 0.2831;
    d->taylor.ws_road_std = 0.003;
    json_t *v = qc_result_to_json(&job, &f.r, NULL);
    json_t *ref = json_object_get(json_object_get(v, "designs"), "reference");
    check(KEYS(ref, "design", "aw", "ws_max", "taylor", "importance", "monte_carlo", "histograms"),
          "paper's job: no opt-in key in a design (importance is always there)");
    check(KEYS(json_object_get(ref, "taylor"), "aw_mean", "aw_std", "ws_mean", "ws_std", "p_fail"),
          "paper's job: the moment block as before");
    json_decref(v);

    job.evaluation = QC_EVALUATION_SPECTRAL;
    job.uq.method = QC_UQ_UNSCENTED;
    job.outputs.response = 1;
    v = qc_result_to_json(&job, &f.r, NULL);
    check(ms_validate(ms, rs, rs, v), "spectral + unscented + response fits result.schema.json %s",
          ms->where);
    ref = json_object_get(json_object_get(v, "designs"), "reference");
    check(KEYS(ref, "design", "aw", "ws_max", "ws_max_std", "uq", "importance", "monte_carlo",
               "histograms", "response", "modes"),
          "design keys with every extra, in order (unscented moments under \"uq\")");
    json_t *t = json_object_get(ref, "uq");
    check(json_object_get(ref, "taylor") == NULL &&
              !strcmp(json_string_value(json_object_get(t, "method")), "unscented"),
          "no \"taylor\" block when uq.method is unscented; uq names its method");
    check(KEYS(t, "aw_mean", "aw_std", "ws_mean", "ws_std", "p_fail", "method", "aw_mean_2nd",
               "ws_mean_2nd", "ws_road_std"),
          "moment block with the method, second-order means and road part");
    check(num(t, "aw_mean_2nd") == 0.3912 && num(ref, "ws_max_std") == 0.004, "extras' values");
    json_t *resp = json_object_get(ref, "response");
    check(KEYS(resp, "f", "seat", "seat_wk", "ws", "wk", "road_psd") &&
              json_array_size(json_object_get(resp, "f")) == 100,
          "response: six curves of 100 points");
    json_t *modes = json_object_get(ref, "modes");
    check(json_array_size(modes) == 3 &&
              num(json_array_get(modes, 0), "f") < num(json_array_get(modes, 1), "f"),
          "three modes sorted by f");
    json_decref(v);

    v = qc_eval_to_json(&job, d, 1, 1000, 1);
    check(KEYS(v, "design", "aw", "ws_max", "ws_max_std", "uq", "importance", "monte_carlo",
               "response", "modes", "conventions"),
          "eval keys with every extra (unscented moments under \"uq\")");
    check(ms_validate(ms, rs, eval, v), "eval with extras fits #/$defs/eval %s", ms->where);
    json_decref(v);

    qc_job_defaults(&job);
    job.outputs.second_order = 1;
    v = qc_eval_to_json(&job, d, 1, 0, 1);
    check(KEYS(json_object_get(v, "taylor"), "aw_mean", "aw_std", "ws_mean", "ws_std", "p_fail",
               "aw_mean_2nd", "ws_mean_2nd"),
          "outputs.second_order alone adds the second-order means");
    json_decref(v);
}

static void test_dump(void)
{
    check(qcd_json_dump(NULL) == NULL, "dump(NULL) = NULL");
    json_t *v = json_pack("{s:f,s:i,s:n,s:[f]}", "a", 0.1, "b", 3, "c", "d", 1e300);
    char *s = qcd_json_dump(v);
    check(s && strcmp(s, "{\"a\":0.1,\"b\":3,\"c\":null,\"d\":[1e+300]}\n") == 0,
          "dump: compact, insertion order, shortest reals, newline (%s)", s ? s : "NULL");
    /* Every real reads back to the same double, and integral reals stay reals. */
    const double awkward[] = {0.1 + 0.2,
                              1.0 / 3.0,
                              2000.0,
                              -0.0,
                              5e-324,
                              1.7976931348623157e308,
                              0.28000000000000003,
                              123456789012345680.0,
                              1e-7};
    int rt = 1;
    for (size_t i = 0; i < sizeof awkward / sizeof awkward[0]; i++) {
        json_t *r = json_pack("[f]", awkward[i]);
        char *t = qcd_json_dump(r);
        json_t *back = t ? json_loads(t, 0, NULL) : NULL;
        json_t *x = back ? json_array_get(back, 0) : NULL;
        rt &= x && json_is_real(x) &&
              memcmp(&(double){json_real_value(x)}, &awkward[i], sizeof(double)) == 0;
        json_decref(back);
        json_decref(r);
        free(t);
    }
    check(rt, "dump: every real round-trips bit for bit and stays a real");
    free(s);
    json_decref(v);
    v = json_real(2.5);
    s = qcd_json_dump(v);
    check(s && strcmp(s, "2.5\n") == 0, "dump of a bare value");
    free(s);
    json_decref(v);
}

/* Every key the result schema names for the conventions is what the
 * renderer gives, in order: the mandatory ones for the paper's case (in
 * `required`, without "$comment": "opt-in ..."), all of them for a job that
 * uses every mode with a convention of its own. */
static int conventions_match(json_t *props, json_t *required, json_t *c, int all)
{
    int ok = 1;
    void *it = json_object_iter(c);
    const char *k;
    json_t *p;
    size_t n = 0;
    json_object_foreach(props, k, p)
    {
        int req = 0;
        for (size_t i = 0; i < json_array_size(required); i++)
            req |= !strcmp(json_string_value(json_array_get(required, i)), k);
        const char *cm = json_string_value(json_object_get(p, "$comment"));
        if (cm && !strncmp(cm, "opt-in", 6))
            req = 0;
        /* Written by the evaluation document, not by the job's renderer. */
        if (cm && !strncmp(cm, "evaluation documents only", 25))
            continue;
        if (!req && !all)
            continue;
        ok &= it && strcmp(json_object_iter_key(it), k) == 0;
        it = it ? json_object_iter_next(c, it) : NULL;
        n++;
    }
    return ok && n == json_object_size(c);
}

static void test_conventions_schema(ms_ctx *ms, json_t *rs)
{
    json_t *cs = json_object_get(json_object_get(rs, "$defs"), "conventions");
    json_t *props = json_object_get(cs, "properties"), *req = json_object_get(cs, "required");
    qc_job job;
    qc_job_defaults(&job);
    json_t *c = qc_jobspec_conventions(&job);
    check(conventions_match(props, req, c, 0),
          "conventions keys = result.schema.json $defs/conventions (mandatory), in order");
    check(ms_validate(ms, rs, cs, c), "defaults: conventions fit the schema %s", ms->where);
    json_decref(c);
    job.evaluation = QC_EVALUATION_SPECTRAL;
    job.uq.method = QC_UQ_UNSCENTED;
    job.monte_carlo.roads = QC_ROADS_FRESH;
    job.verify.candidates = 8;
    job.road.duration = 0.5; /* below the spectral peak factor's floor */
    job.ride_spread = 1;
    c = qc_jobspec_conventions(&job);
    check(conventions_match(props, req, c, 1),
          "spectral + unscented + fresh roads + verification: every conventions key, in order");
    check(ms_validate(ms, rs, cs, c), "every mode: conventions fit the schema %s", ms->where);
    json_decref(c);
}

/* "constraints": each design's block, in the job's order, fits the schema;
 * without constraints no such key. */
static void test_constraints(ms_ctx *ms, json_t *rs)
{
    qc_job job;
    qc_job_defaults(&job);
    job.ncons = 2;
    job.cons[0] = (qc_constraint){QC_OUT_WS_MAX, 0.3, 0.9};
    job.cons[1] = (qc_constraint){QC_OUT_DTL, 0.08, 0.95};
    fixture f;
    make_suspension(&f);
    for (int d = 0; d < QC_NDESIGNS; d++) {
        qc_cons_design *c = &f.r.designs[d].cons;
        c->n = 2;
        for (int i = 0; i < 2; i++)
            c->c[i] = (qc_cons_result){.mean = 0.07 + 0.1 * i,
                                       .std = 0.01,
                                       .taylor_p_fail = 0.05,
                                       .violation = 0.001 * i,
                                       .samples = 1000,
                                       .failures = 60,
                                       .mc_p_fail = 0.06,
                                       .mc_lo = 0.047,
                                       .mc_hi = 0.077};
        c->sys_failures = 100;
        c->sys_p_fail = 0.1;
        c->sys_lo = 0.083;
        c->sys_hi = 0.12;
    }
    json_t *v = qc_result_to_json(&job, &f.r, NULL);
    check(ms_validate(ms, rs, rs, v), "a constraints result fits result.schema.json %s", ms->where);
    const char *names[] = {"reference", "robust", "deterministic"};
    for (int d = 0; d < QC_NDESIGNS; d++) {
        json_t *dj = json_object_get(json_object_get(v, "designs"), names[d]);
        json_t *a = json_object_get(dj, "constraints");
        check(json_array_size(a) == 2, "%s: two constraint entries", names[d]);
        json_t *e = json_array_get(a, 1);
        check(KEYS(e, "output", "max", "reliability", "mean", "std", "violation", "taylor_p_fail",
                   "mc_p_fail", "mc_p_fail_ci", "mc_failures"),
              "%s: a constraint entry's keys, in order", names[d]);
        check(!strcmp(json_string_value(json_object_get(e, "output")), "dtl") &&
                  num(e, "max") == 0.08 && num(e, "reliability") == 0.95 &&
                  num(e, "mc_p_fail") == 0.06,
              "%s: the entry's values", names[d]);
        check(num(json_object_get(dj, "constraints_any"), "mc_p_fail") == 0.1,
              "%s: the system probability", names[d]);
    }
    json_decref(v);
    job.ncons = 0;
    for (int d = 0; d < QC_NDESIGNS; d++)
        f.r.designs[d].cons.n = 0;
    v = qc_result_to_json(&job, &f.r, NULL);
    json_t *ref = json_object_get(json_object_get(v, "designs"), "reference");
    check(!json_object_get(ref, "constraints") && !json_object_get(ref, "constraints_any"),
          "no constraints block without constraints");
    json_decref(v);
    /* The schema refuses an entry without its probability. */
    job.ncons = 1;
    f.r.designs[0].cons.n = 1;
    v = qc_result_to_json(&job, &f.r, NULL);
    json_t *e = json_array_get(
        json_object_get(json_object_get(json_object_get(v, "designs"), "reference"), "constraints"),
        0);
    json_object_del(e, "mc_p_fail");
    check(!ms_validate(ms, rs, rs, v), "the schema refuses a constraint without mc_p_fail");
    json_decref(v);
}

int main(void)
{
    ms_ctx ms = {.ndocs = 0};
    json_t *js = ms_load(QCAR_SOURCE_DIR "/schema/job.schema.json");
    json_t *rs = ms_load(QCAR_SOURCE_DIR "/schema/result.schema.json");
    check(js && rs, "schemas load");
    if (!js || !rs)
        return check_summary("test_result");
    ms_add(&ms, js);
    ms_add(&ms, rs);
    test_suspension(&ms, rs);
    test_zdt(&ms, rs);
    test_eval(&ms, rs);
    test_extras(&ms, rs);
    test_constraints(&ms, rs);
    test_dump();
    test_conventions_schema(&ms, rs);
    json_decref(js);
    json_decref(rs);
    return check_summary("test_result");
}
