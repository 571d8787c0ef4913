/*
 * constraints.c - "constraints" in the job and result documents (see
 * consdoc.h; the numbers are core/constraints.c's).
 */
#include "consdoc.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "jsonw.h"
#include "ride.h"

#define DEFAULT_RELIABILITY 0.9
#define MIN_RELIABILITY     0.5
#define MAX_RELIABILITY     0.999999

/* 1 and *x when v is a finite JSON number, else 0. */
static int real_of(const json_t *v, double *x)
{
    if (!json_is_number(v))
        return 0;
    *x = json_number_value(v);
    return isfinite(*x);
}

static void parse_entry(const json_t *e, size_t i, const qc_job *job, qc_constraint *out,
                        qc_spec_errors *errs)
{
    char path[64];
    snprintf(path, sizeof path, "/constraints/%zu", i);
    if (!json_is_object(e)) {
        qc_spec_errors_add(errs, path, "must be an object {\"output\", \"max\", \"reliability\"}");
        return;
    }
    const char *key;
    json_t *val;
    json_object_foreach((json_t *)e, key, val)
    {
        if (strcmp(key, "output") && strcmp(key, "max") && strcmp(key, "reliability")) {
            char p[128];
            snprintf(p, sizeof p, "%s/%s", path, key); /* keys with '/' or '~' are unknown anyway */
            qc_spec_errors_add(errs, p, "unknown field");
        }
    }
    const json_t *o = json_object_get(e, "output"), *m = json_object_get(e, "max"),
                 *r = json_object_get(e, "reliability");
    char p[96];
    out->output = -1;
    snprintf(p, sizeof p, "%s/output", path);
    if (!o) {
        qc_spec_errors_add(errs, p, "is required");
    } else if ((out->output = qc_output_by_name(json_string_value(o))) < 0) {
        qc_spec_errors_add(errs, p,
                           "must be one of \"ws_max\", \"dtl\", \"dtl_max\", \"liftoff\", \"aw\", "
                           "\"vdv\", \"mtvv\", \"crest\"");
    } else if (out->output == QC_OUT_MTVV && job->evaluation == QC_EVALUATION_SPECTRAL) {
        qc_spec_errors_add(errs, p,
                           "mtvv has no spectral form: constrain it with evaluation \"time\"");
    } else if (out->output == QC_OUT_MTVV && job->road.duration < QC_RIDE_TAU) {
        qc_spec_errors_add(errs, p, "mtvv needs road.duration >= %g s (its window)", QC_RIDE_TAU);
    }
    snprintf(p, sizeof p, "%s/max", path);
    double hi = out->output == QC_OUT_LIFTOFF ? 1 : 1e9;
    if (!m)
        qc_spec_errors_add(errs, p, "is required");
    else if (!real_of(m, &out->max) || !(out->max > 0 && out->max <= hi))
        qc_spec_errors_add(errs, p, "must be > 0 and <= %g (%s)", hi,
                           out->output >= 0 && *qc_output_unit(out->output)
                               ? qc_output_unit(out->output)
                               : "the output's unit");
    snprintf(p, sizeof p, "%s/reliability", path);
    out->reliability = DEFAULT_RELIABILITY;
    if (r && (!real_of(r, &out->reliability) ||
              !(out->reliability >= MIN_RELIABILITY && out->reliability <= MAX_RELIABILITY)))
        qc_spec_errors_add(errs, p, "must be >= %g and <= %g", MIN_RELIABILITY, MAX_RELIABILITY);
}

void qc_consdoc_parse(const json_t *doc, qc_job *job, qc_spec_errors *errs)
{
    const json_t *list = json_is_object(doc) ? json_object_get(doc, "constraints") : NULL;
    if (!list)
        return;
    size_t n = json_is_array(list) ? json_array_size(list) : 0;
    if (n < 1 || n > QC_MAX_CONSTRAINTS) {
        qc_spec_errors_add(errs, "/constraints", "must be a list of 1 to %d constraints",
                           QC_MAX_CONSTRAINTS);
        return;
    }
    if (job->problem != QC_PROBLEM_SUSPENSION) {
        qc_spec_errors_add(errs, "/constraints", "only for the suspension problem");
        return;
    }
    size_t before = errs->n + errs->dropped;
    qc_constraint c[QC_MAX_CONSTRAINTS];
    for (size_t i = 0; i < n; i++)
        parse_entry(json_array_get(list, i), i, job, &c[i], errs);
    if (errs->n + errs->dropped != before)
        return;
    /* The paper's pair follows the first ws_max entry (or its defaults). */
    double crit = 0.3, rel = DEFAULT_RELIABILITY;
    long first = -1;
    for (size_t i = 0; i < n && first < 0; i++)
        if (c[i].output == QC_OUT_WS_MAX)
            first = (long)i;
    if (first >= 0) {
        crit = c[first].max;
        rel = c[first].reliability;
    }
    const json_t *wc = json_object_get(doc, "ws_crit"), *wr = json_object_get(doc, "reliability");
    if (json_is_number(wc) && json_number_value(wc) != crit) {
        if (first >= 0)
            qc_spec_errors_add(errs, "/ws_crit",
                               "must equal /constraints/%ld/max (%.10g) when both are given: "
                               "the constraints list decides",
                               first, crit);
        else
            qc_spec_errors_add(errs, "/ws_crit",
                               "constrains nothing beside /constraints, which has no ws_max "
                               "entry: drop it, or add {\"output\": \"ws_max\"} there");
    }
    if (json_is_number(wr) && json_number_value(wr) != rel) {
        if (first >= 0)
            qc_spec_errors_add(errs, "/reliability",
                               "must equal /constraints/%ld/reliability (%.10g) when both are "
                               "given: the constraints list decides",
                               first, rel);
        else
            qc_spec_errors_add(errs, "/reliability",
                               "is the reliability of ws_max, which /constraints does not "
                               "constrain: drop it, or give each entry its reliability");
    }
    job->ncons = (int)n;
    memcpy(job->cons, c, n * sizeof c[0]);
    job->ws_crit = crit;
    job->reliability = rel;
}

int qcd_cons_present(const qc_job *job)
{
    return job->ncons > 0;
}

json_t *qcd_cons_emit(const void *base, const qc_job *job)
{
    (void)base;
    json_t *a = json_array();
    for (int i = 0; a && i < job->ncons; i++) {
        const qc_constraint *k = &job->cons[i];
        json_t *e = json_object();
        if (!e || json_array_append_new(a, e) ||
            json_object_set_new(e, "output", json_string(qc_output_name(k->output))) ||
            json_object_set_new(e, "max", qcd_json_real(k->max)) ||
            json_object_set_new(e, "reliability", qcd_json_real(k->reliability))) {
            json_decref(a);
            return NULL;
        }
    }
    return a;
}

static json_t *interval(double lo, double hi)
{
    json_t *a = json_array();
    if (a && (json_array_append_new(a, qcd_json_real(lo)) ||
              json_array_append_new(a, qcd_json_real(hi)))) {
        json_decref(a);
        return NULL;
    }
    return a;
}

int qc_consdoc_design(json_t *obj, const qc_job *job, const qc_cons_design *c)
{
    if (c->n <= 0)
        return 0;
    json_t *a = json_array();
    if (!a || json_object_set_new(obj, "constraints", a))
        return -1;
    int bad = 0;
    for (int i = 0; i < c->n && i < job->ncons; i++) {
        const qc_cons_result *r = &c->c[i];
        const qc_constraint *k = &job->cons[i];
        json_t *e = json_object();
        if (!e || json_array_append_new(a, e))
            return -1;
        bad |= json_object_set_new(e, "output", json_string(qc_output_name(k->output)));
        bad |= json_object_set_new(e, "max", qcd_json_real(k->max));
        bad |= json_object_set_new(e, "reliability", qcd_json_real(k->reliability));
        bad |= json_object_set_new(e, "mean", qcd_json_real(r->mean));
        bad |= json_object_set_new(e, "std", qcd_json_real(r->std));
        bad |= json_object_set_new(e, "violation", qcd_json_real(r->violation));
        bad |= json_object_set_new(e, "taylor_p_fail", qcd_json_real(r->taylor_p_fail));
        bad |= json_object_set_new(e, "mc_p_fail", qcd_json_real(r->mc_p_fail));
        bad |= json_object_set_new(e, "mc_p_fail_ci", interval(r->mc_lo, r->mc_hi));
        bad |= json_object_set_new(e, "mc_failures", json_integer(r->failures));
    }
    json_t *any = json_object();
    if (!any || json_object_set_new(obj, "constraints_any", any))
        return -1;
    bad |= json_object_set_new(any, "mc_p_fail", qcd_json_real(c->sys_p_fail));
    bad |= json_object_set_new(any, "mc_p_fail_ci", interval(c->sys_lo, c->sys_hi));
    bad |= json_object_set_new(any, "mc_failures", json_integer(c->sys_failures));
    return bad ? -1 : 0;
}
