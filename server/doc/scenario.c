/*
 * scenario.c - "scenarios" in the job document (see scendoc.h; the
 * numbers are core/scenario.c's).
 *
 * DESIGN. A scenario's overrides are checked by the job parser itself: the
 * job document with the scenario's fields laid over it (road and uncertain
 * merged key by key) is parsed as a job, and the scenario keeps that job's
 * road and uncertain parameters. So an override obeys exactly the rules the
 * same field obeys in a job (ranges, a profile with the spectral
 * evaluation, the total-work cap, ...), and the rules live in one place.
 */
#include "scendoc.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jsonw.h"
#include "qc_limits.h"
#include "scenario.h"
#include "verify.h"

static const char *const scen_keys[] = {"name",  "weight", "road_class",
                                        "speed", "road",   "uncertain"};
static const char *const unc_keys[] = {"ms", "mc", "kp1"};

static int known(const char *key, const char *const *keys, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!strcmp(key, keys[i]))
            return 1;
    return 0;
}

/* Characters (code points) of a UTF-8 string. */
static size_t utf8_len(const char *s)
{
    size_t n = 0;
    for (; *s; s++)
        n += ((unsigned char)*s & 0xC0) != 0x80;
    return n;
}

/* The shape of scenario i (its values are checked by the job parser
 * later): keys, name, weight, and which fields it overrides. */
static void parse_shape(const json_t *e, size_t i, const qc_scenario *prev, qc_scenario *sc,
                        qc_spec_errors *errs)
{
    char path[64], p[160];
    snprintf(path, sizeof path, "/scenarios/%zu", i);
    if (!json_is_object(e)) {
        qc_spec_errors_add(errs, path, "must be an object {\"name\", \"weight\", ...overrides}");
        return;
    }
    const char *key;
    json_t *val;
    json_object_foreach((json_t *)e, key, val)
    {
        if (!known(key, scen_keys, sizeof scen_keys / sizeof scen_keys[0])) {
            snprintf(p, sizeof p, "%s/%.64s", path, key);
            qc_spec_errors_add(errs, p,
                               "unknown field (a scenario has name, weight, road_class, speed, "
                               "road and uncertain)");
        }
    }
    const json_t *name = json_object_get(e, "name"), *w = json_object_get(e, "weight");
    snprintf(p, sizeof p, "%s/name", path);
    if (!name) {
        qc_spec_errors_add(errs, p, "is required");
    } else if (!json_is_string(name) || utf8_len(json_string_value(name)) < 1 ||
               utf8_len(json_string_value(name)) > QC_MAX_SCEN_NAME) {
        qc_spec_errors_add(errs, p, "must be a string of 1 to %d characters", QC_MAX_SCEN_NAME);
    } else {
        snprintf(sc->name, sizeof sc->name, "%s", json_string_value(name));
        for (size_t k = 0; k < i; k++)
            if (!strcmp(prev[k].name, sc->name))
                qc_spec_errors_add(errs, p, "must be unique: scenario %zu has the same name", k);
    }
    snprintf(p, sizeof p, "%s/weight", path);
    sc->weight = 1.0;
    if (w && (!json_is_number(w) || !isfinite(json_number_value(w)) ||
              !(json_number_value(w) > 0 && json_number_value(w) <= 1e6)))
        qc_spec_errors_add(errs, p, "must be a number > 0 and <= 1e6");
    else if (w)
        sc->weight = json_number_value(w);
    sc->overrides |= json_object_get(e, "road_class") ? QC_SCEN_ROAD_CLASS : 0;
    sc->overrides |= json_object_get(e, "speed") ? QC_SCEN_SPEED : 0;
    const json_t *road = json_object_get(e, "road"), *unc = json_object_get(e, "uncertain");
    if (road) {
        sc->overrides |= QC_SCEN_ROAD;
        snprintf(p, sizeof p, "%s/road", path);
        if (!json_is_object(road))
            qc_spec_errors_add(errs, p, "must be an object of the job's road fields");
    }
    if (!unc)
        return;
    snprintf(p, sizeof p, "%s/uncertain", path);
    if (!json_is_object(unc)) {
        qc_spec_errors_add(errs, p, "must be an object {\"ms\", \"mc\", \"kp1\"}");
        return;
    }
    json_object_foreach((json_t *)unc, key, val)
    {
        snprintf(p, sizeof p, "%s/uncertain/%.32s", path, key);
        if (!known(key, unc_keys, 3)) {
            qc_spec_errors_add(errs, p, "unknown field (a scenario may override ms, mc and kp1)");
            continue;
        }
        if (!json_is_object(val)) {
            qc_spec_errors_add(errs, p, "must be an object {\"mean\", \"std\"}");
            continue;
        }
        sc->overrides |= !strcmp(key, "ms")   ? QC_SCEN_MS
                         : !strcmp(key, "mc") ? QC_SCEN_MC
                                              : QC_SCEN_KP1;
        const char *k2;
        json_t *v2;
        json_object_foreach(val, k2, v2)
        {
            if (strcmp(k2, "mean") && strcmp(k2, "std")) {
                char q[200];
                snprintf(q, sizeof q, "%s/%.32s", p, k2);
                qc_spec_errors_add(errs, q, "unknown field (mean and std)");
            }
        }
    }
}

/* dst <- src key by key, objects merged recursively (src borrowed). */
static int merge(json_t *dst, const json_t *src)
{
    const char *key;
    json_t *v;
    json_object_foreach((json_t *)src, key, v)
    {
        json_t *d = json_object_get(dst, key);
        if (json_is_object(d) && json_is_object(v)) {
            if (merge(d, v))
                return -1;
        } else if (json_object_set_new(dst, key, json_deep_copy(v))) {
            return -1;
        }
    }
    return 0;
}

/* The job document with scenario e's overrides laid over it (new). When
 * the scenario changes road_class, a road.psd.gd_n0 that the job holds at
 * its own class's value (as every normalised job does) goes first, so that
 * the scenario's class sets the level; a level the job pinned to another
 * value (gd_n0_set) stays, as it would in a job. */
static json_t *overlay(const json_t *doc, const json_t *e, int gd_n0_set)
{
    json_t *o = json_deep_copy(doc);
    if (!o)
        return NULL;
    json_object_del(o, "scenarios");
    json_object_del(o, "scenario_combine");
    if (json_object_get(e, "road_class") && !gd_n0_set)
        json_object_del(json_object_get(json_object_get(o, "road"), "psd"), "gd_n0");
    static const char *const top[] = {"road_class", "speed"};
    for (int k = 0; k < 2; k++) {
        const json_t *v = json_object_get(e, top[k]);
        if (v && json_object_set_new(o, top[k], json_deep_copy(v)))
            goto fail;
    }
    static const char *const objs[] = {"road", "uncertain"};
    for (int k = 0; k < 2; k++) {
        const json_t *v = json_object_get(e, objs[k]);
        if (!v)
            continue;
        json_t *d = json_object_get(o, objs[k]);
        if (!json_is_object(d)) {
            d = json_object();
            if (!d || json_object_set_new(o, objs[k], d))
                goto fail;
        }
        if (merge(d, v))
            goto fail;
    }
    return o;
fail:
    json_decref(o);
    return NULL;
}

/* Report the scenario job's errors under /scenarios/i: a field the
 * scenario overrides at its own path there, another (a rule that ties it
 * to the job's other fields) at the scenario with the field named. */
static void map_errors(const qc_spec_errors *se, size_t i, qc_spec_errors *errs)
{
    static const char *const own[] = {"/road_class", "/speed", "/road", "/uncertain"};
    for (size_t k = 0; k < se->n; k++) {
        const char *ep = se->e[k].path;
        int mine = 0;
        for (int j = 0; j < 4; j++) {
            size_t l = strlen(own[j]);
            mine |= !strncmp(ep, own[j], l) && (ep[l] == '\0' || ep[l] == '/');
        }
        char p[160];
        snprintf(p, sizeof p, "/scenarios/%zu%.120s", i, mine ? ep : "");
        if (mine)
            qc_spec_errors_add(errs, p, "%s", se->e[k].message);
        else
            qc_spec_errors_add(errs, p, "with this scenario's overrides, %.100s: %.120s",
                               *ep ? ep : "the job", se->e[k].message);
    }
}

static void free_scen(qc_scenario *sc, size_t n)
{
    for (size_t i = 0; sc && i < n; i++)
        qc_road_clear(&sc[i].road);
    free(sc);
}

/* scenario_combine: "weighted" (default) or "worst". */
static void parse_combine(const json_t *doc, qc_job *job, qc_spec_errors *errs)
{
    const json_t *c = json_object_get(doc, "scenario_combine");
    if (!c)
        return;
    const char *s = json_string_value(c);
    if (!json_object_get(doc, "scenarios"))
        qc_spec_errors_add(errs, "/scenario_combine", "needs \"scenarios\"");
    else if (!s || (strcmp(s, "weighted") && strcmp(s, "worst")))
        qc_spec_errors_add(errs, "/scenario_combine", "must be \"weighted\" or \"worst\"");
    else
        job->scen_worst = !strcmp(s, "worst");
}

/* Each scenario's road and uncertain parameters from its overlaid job;
 * 0, or -1 with errs filled. */
static int parse_overlays(const json_t *doc, const json_t *list, const qc_job *job, qc_scenario *sc,
                          qc_spec_errors *errs)
{
    int bad = 0;
    qc_spec_errors *se = malloc(sizeof *se);
    if (!se) {
        qc_spec_errors_add(errs, "/scenarios", "out of memory");
        return -1;
    }
    for (size_t i = 0; i < json_array_size(list); i++) {
        json_t *o = overlay(doc, json_array_get(list, i), job->road.psd.gd_n0_set);
        qc_job sj;
        if (!o) {
            qc_spec_errors_add(errs, "/scenarios", "out of memory");
            bad = 1;
            break;
        }
        int rc = qc_jobspec_from_json(o, &sj, se);
        json_decref(o);
        if (rc != 0) {
            map_errors(se, i, errs);
            bad = 1;
            continue;
        }
        sc[i].road = sj.road; /* taken: sj no longer owns the arrays */
        sj.road.lines = NULL;
        sj.road.profile.z = NULL;
        sc[i].ms = sj.ms;
        sc[i].mc = sj.mc;
        sc[i].kp1 = sj.kp1;
        qc_job_clear(&sj);
    }
    free(se);
    return bad ? -1 : 0;
}

/* The caps of the whole set: the scenarios' road samples together
 * (QC_MAX_SCEN_ROAD_SAMPLES), and the total-work cap of the job (jobspec.c): the
 * optimizers' budgets (shared by the scenarios: a point costs the sum) and
 * every scenario's Taylor and Monte Carlo runs of the three designs, each
 * simulation at the dearest scenario's unit (time steps or road lines). */
static void check_work(const qc_job *job, const qc_scenario *sc, size_t n, qc_spec_errors *errs)
{
    double unit = 0, mc = 0, road = 0;
    long cost = 0; /* simulations of one point in every scenario */
    for (size_t i = 0; i < n; i++) {
        qc_job t = *job;
        t.road = sc[i].road;
        if (job->evaluation == QC_EVALUATION_TIME && !t.road.profile.z)
            road += (double)t.road.realisations * (double)(qc_job_steps(&t) + 1);
        double u = job->evaluation == QC_EVALUATION_SPECTRAL
                       ? (double)(t.road.lines ? t.road.nlines : (size_t)t.road.psd.lines)
                       : (double)qc_job_steps(&t);
        long k = job->evaluation == QC_EVALUATION_SPECTRAL ? 1 : t.road.realisations;
        unit = fmax(unit, u);
        cost += k;
        mc += (3.0 * ((double)job->monte_carlo.samples + 15.0 * (double)k) +
               (double)qc_verify_planned(job)) *
              u;
    }
    /* The job's own rule, 2 swarm evaluations in the budget, at a point's
     * cost in every scenario. */
    long rmin = 2L * job->robust.particles * 15 * cost,
         dmin = 2L * job->deterministic.particles * cost;
    if (job->robust.budget < rmin)
        qc_spec_errors_add(errs, "/robust/budget",
                           "robust.budget must be >= %ld with these scenarios: 2 swarm evaluations "
                           "of %d particles x 15 simulations x %ld (a point in every scenario)",
                           rmin, job->robust.particles, cost);
    if (job->deterministic.budget < dmin)
        qc_spec_errors_add(errs, "/deterministic/budget",
                           "deterministic.budget must be >= %ld with these scenarios: 2 swarm "
                           "evaluations of %d particles x %ld (a point in every scenario)",
                           dmin, job->deterministic.particles, cost);
    if (road > QC_MAX_SCEN_ROAD_SAMPLES)
        qc_spec_errors_add(errs, "/scenarios",
                           "the scenarios' roads hold %.4g samples in all (sum of realisations x "
                           "(time steps + 1)), past the cap of %.4g: fewer scenarios, shorter "
                           "roads or fewer realisations",
                           road, (double)QC_MAX_SCEN_ROAD_SAMPLES);
    double work = ((double)job->robust.budget + (double)job->deterministic.budget) * unit + mc;
    if (work > QC_MAX_WORK_PER_SIMS)
        qc_spec_errors_add(errs, "/scenarios",
                           "total work of the scenarios (the budgets at the dearest scenario's "
                           "time steps or road lines, plus 3 x (monte_carlo.samples + Taylor "
                           "points) and robust.verify's samples per scenario) = %.4g exceeds the "
                           "cap of %.4g",
                           work, (double)QC_MAX_WORK_PER_SIMS);
}

void qcd_scen_parse(const json_t *doc, qc_job *job, qc_spec_errors *errs)
{
    parse_combine(doc, job, errs);
    const json_t *list = json_object_get(doc, "scenarios");
    if (!list)
        return;
    size_t n = json_array_size(list);
    if (!json_is_array(list) || n < 1 || n > QC_MAX_SCENARIOS) {
        qc_spec_errors_add(errs, "/scenarios", "must be a list of 1 to %d scenarios",
                           QC_MAX_SCENARIOS);
        return;
    }
    if (job->problem != QC_PROBLEM_SUSPENSION) {
        qc_spec_errors_add(errs, "/scenarios", "only for the suspension problem");
        return;
    }
    qc_scenario *sc = calloc(n, sizeof *sc);
    if (!sc) {
        qc_spec_errors_add(errs, "/scenarios", "out of memory");
        return;
    }
    for (size_t i = 0; i < n; i++)
        parse_shape(json_array_get(list, i), i, sc, &sc[i], errs);
    /* The overlays only for a job that is otherwise valid: an error of the
     * job's own would be reported once per scenario. */
    if (errs->n + errs->dropped > 0 || parse_overlays(doc, list, job, sc, errs) != 0) {
        free_scen(sc, n);
        return;
    }
    check_work(job, sc, n, errs);
    if (errs->n + errs->dropped > 0) {
        free_scen(sc, n);
        return;
    }
    double total = 0;
    for (size_t i = 0; i < n; i++)
        total += sc[i].weight;
    for (size_t i = 0; i < n && total != 1.0; i++) /* a normalised list stays as it is */
        sc[i].weight /= total;
    job->scen = sc;
    job->nscen = (int)n;
}

int qcd_scen_present(const qc_job *job)
{
    return job->nscen > 0;
}

/* Scenario s as the normalised job shows it: name, weight, then each
 * overridden field with the value the scenario's own job has. */
static json_t *emit_one(const qc_job *job, int s)
{
    const qc_scenario *sc = &job->scen[s];
    qc_job sj;
    if (qc_scen_job(job, s, &sj) != 0)
        return NULL;
    json_t *full = qc_jobspec_to_json(&sj);
    qc_job_clear(&sj);
    json_t *o = json_object();
    int bad = !full || !o;
    bad = bad || json_object_set_new(o, "name", json_string(sc->name));
    bad = bad || json_object_set_new(o, "weight", qcd_json_real(sc->weight));
    static const char *const top[] = {"road_class", "speed", "road"};
    static const unsigned flag[] = {QC_SCEN_ROAD_CLASS, QC_SCEN_SPEED, QC_SCEN_ROAD};
    for (int k = 0; !bad && k < 3; k++)
        if (sc->overrides & flag[k])
            bad = json_object_set(o, top[k], json_object_get(full, top[k]));
    if (!bad && (sc->overrides & (QC_SCEN_MS | QC_SCEN_MC | QC_SCEN_KP1))) {
        json_t *u = json_object(), *fu = json_object_get(full, "uncertain");
        static const unsigned uf[] = {QC_SCEN_MS, QC_SCEN_MC, QC_SCEN_KP1};
        bad = !u || json_object_set_new(o, "uncertain", u);
        for (int k = 0; !bad && k < 3; k++)
            if (sc->overrides & uf[k])
                bad = json_object_set(u, unc_keys[k], json_object_get(fu, unc_keys[k]));
    }
    json_decref(full);
    if (bad) {
        json_decref(o);
        return NULL;
    }
    return o;
}

json_t *qcd_scen_emit(const void *base, const qc_job *job)
{
    (void)base;
    json_t *a = json_array();
    for (int s = 0; a && s < job->nscen; s++)
        if (json_array_append_new(a, emit_one(job, s))) {
            json_decref(a);
            a = NULL;
        }
    return a;
}

json_t *qcd_combine_emit(const void *base, const qc_job *job)
{
    (void)base;
    return json_string(job->scen_worst ? "worst" : "weighted");
}
