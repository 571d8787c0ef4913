/*
 * objdoc.c - robust.objectives in the job and result documents (see
 * objdoc.h; the numbers are core/objectives.c's).
 */
#include "objdoc.h"

#include <stdio.h>
#include <string.h>

#include "constraints.h"
#include "jsonw.h"
#include "ride.h"

static void parse_entry(const json_t *e, size_t i, const qc_job *job, qc_objective *out,
                        qc_spec_errors *errs)
{
    char path[64], p[128];
    snprintf(path, sizeof path, "/robust/objectives/%zu", i);
    out->output = -1;
    out->stat = QC_STAT_MEAN;
    if (!json_is_object(e)) {
        qc_spec_errors_add(errs, path, "must be an object {\"output\", \"stat\"}");
        return;
    }
    const char *key;
    json_t *val;
    json_object_foreach((json_t *)e, key, val)
    {
        if (strcmp(key, "output") && strcmp(key, "stat")) {
            snprintf(p, sizeof p, "%s/%s", path, key);
            qc_spec_errors_add(errs, p, "unknown field");
        }
    }
    const json_t *o = json_object_get(e, "output"), *s = json_object_get(e, "stat");
    snprintf(p, sizeof p, "%s/output", path);
    if (!o)
        qc_spec_errors_add(errs, p, "is required");
    else if ((out->output = qc_output_by_name(json_string_value(o))) < 0)
        qc_spec_errors_add(errs, p,
                           "must be one of \"ws_max\", \"dtl\", \"dtl_max\", \"liftoff\", \"aw\", "
                           "\"vdv\", \"mtvv\", \"crest\"");
    else if (out->output == QC_OUT_MTVV && job->evaluation == QC_EVALUATION_SPECTRAL)
        qc_spec_errors_add(errs, p, "mtvv has no spectral form: use it with evaluation \"time\"");
    else if (out->output == QC_OUT_MTVV && job->road.duration < QC_RIDE_TAU)
        qc_spec_errors_add(errs, p, "mtvv needs road.duration >= %g s (its window)", QC_RIDE_TAU);
    snprintf(p, sizeof p, "%s/stat", path);
    int st = s ? qc_stat_by_name(json_string_value(s)) : QC_STAT_MEAN;
    if (st < 0)
        qc_spec_errors_add(errs, p, "must be one of \"mean\", \"std\", \"variance\"");
    else
        out->stat = (qc_stat)st;
}

void qc_objdoc_parse(const json_t *doc, qc_job *job, qc_spec_errors *errs)
{
    const json_t *r = json_is_object(doc) ? json_object_get(doc, "robust") : NULL;
    const json_t *list = json_is_object(r) ? json_object_get(r, "objectives") : NULL;
    if (!list)
        return;
    if (!json_is_array(list) || json_array_size(list) != 2) {
        qc_spec_errors_add(errs, "/robust/objectives",
                           "must be a list of exactly 2 objectives {\"output\", \"stat\"}");
        return;
    }
    if (job->problem != QC_PROBLEM_SUSPENSION) {
        qc_spec_errors_add(errs, "/robust/objectives", "only for the suspension problem");
        return;
    }
    size_t before = errs->n + errs->dropped;
    qc_objective o[2];
    for (size_t i = 0; i < 2; i++)
        parse_entry(json_array_get(list, i), i, job, &o[i], errs);
    if (errs->n + errs->dropped != before)
        return;
    if (o[0].output == o[1].output && o[0].stat == o[1].stat) {
        qc_spec_errors_add(errs, "/robust/objectives/1",
                           "must differ from /robust/objectives/0: a front needs two objectives");
        return;
    }
    /* std and variance of one output order designs alike: no trade-off. */
    if (o[0].output == o[1].output && o[0].stat != QC_STAT_MEAN && o[1].stat != QC_STAT_MEAN) {
        qc_spec_errors_add(errs, "/robust/objectives/1",
                           "std and variance of the same output are one objective: choose "
                           "another output or its mean");
        return;
    }
    job->objectives[0] = o[0];
    job->objectives[1] = o[1];
}

int qcd_obj_present(const qc_job *job)
{
    return job->problem == QC_PROBLEM_SUSPENSION && !qc_obj_is_default(job);
}

json_t *qcd_obj_emit(const void *base, const qc_job *job)
{
    (void)base;
    json_t *a = json_array();
    for (int i = 0; a && i < 2; i++) {
        const qc_objective *k = &job->objectives[i];
        if (json_array_append_new(a, json_pack("{s:s,s:s}", "output", qc_output_name(k->output),
                                               "stat", qc_stat_name((int)k->stat)))) {
            json_decref(a);
            return NULL;
        }
    }
    return a;
}

json_t *qc_objdoc_result(const qc_job *job)
{
    if (!qcd_obj_present(job))
        return NULL;
    json_t *a = json_array();
    for (int i = 0; a && i < 2; i++) {
        const qc_objective *k = &job->objectives[i];
        char name[32], unit[32];
        if (json_array_append_new(
                a, json_pack("{s:s,s:s,s:s,s:s}", "output", qc_output_name(k->output), "stat",
                             qc_stat_name((int)k->stat), "name", qc_obj_name(k, name, sizeof name),
                             "unit", qc_obj_unit(k, unit, sizeof unit)))) {
            json_decref(a);
            return NULL;
        }
    }
    return a;
}
