/*
 * test_scenario.c - operating scenarios (core/scenario.c, issue 21 §1):
 *   - one scenario without overrides gives the plain job's front, designs
 *     and Monte Carlo numbers bit for bit, in every evaluation mode, uq
 *     method and optimizer tried;
 *   - the combined robust objectives of every front point are the weighted
 *     sum (or, "worst", the max) of the same design evaluated on jobs whose
 *     overrides were applied by hand in their documents, and the violation
 *     the sum; the scenario blocks' Taylor and Monte Carlo numbers are
 *     those of a Monte Carlo run of the three designs on the hand-made jobs;
 *   - the design-level combinations (means, mixture std, Pf) against the
 *     scenario blocks, the binding scenario, and the warnings' names.
 * Thread-count, repeat, checkpoint and cancel tests of scenario jobs are in
 * test_pipeline.c (its MODES list).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jobspec.h"
#include "jsonw.h"
#include "pipeline.h"
#include "qctest.h"
#include "result.h"
#include "scenario.h"
#include "verify.h"

static int parse(const char *text, qc_job *job)
{
    qc_spec_errors errs;
    int rc = qc_jobspec_parse(text, strlen(text), job, &errs);
    if (rc != 0)
        printf("job spec error: %s: %s\n", errs.n ? errs.e[0].path : "",
               errs.n ? errs.e[0].message : "");
    return rc;
}

/* Run a job document to the end; *out: the pipeline (caller frees), its
 * job in *job (caller clears). */
static int run(const char *doc, qc_job *job, qc_pipeline **out)
{
    *out = NULL;
    if (parse(doc, job) != 0)
        return -1;
    qc_error err;
    int rc = qc_pipeline_create(job, NULL, out, &err);
    if (rc == QC_OK)
        while ((rc = qc_pipeline_step(*out, &err)) == QC_CONTINUE)
            ;
    if (rc != QC_OK)
        printf("pipeline error: %s: %s\n", err.path, err.message);
    return rc;
}

/* The result document without what may differ: the echoed job, the cost,
 * the warnings and each design's scenario blocks. New reference. */
static json_t *comparable(const qc_job *job, const qc_pipeline *p)
{
    json_t *doc = qc_result_to_json(job, qc_pipeline_result(p), NULL);
    json_object_del(doc, "job");
    json_object_del(doc, "cost");
    json_object_del(doc, "warnings");
    json_t *d = json_object_get(doc, "designs");
    const char *k;
    json_t *v;
    json_object_foreach(d, k, v)
    {
        json_object_del(v, "scenarios");
        json_object_del(v, "binding");
    }
    return doc;
}

#define SMALL_BODY                                                                                 \
    "\"road\":{\"duration\":1},\"robust\":{\"particles\":10,\"budget\":3000},"                     \
    "\"deterministic\":{\"particles\":10,\"budget\":2000},\"monte_carlo\":{\"samples\":600}"

#define SMALL_DET "\"deterministic\":{\"particles\":10,\"budget\":2000}"
static const char *const IDENTITY[][2] = {
    {"time", SMALL_BODY},
    {"spectral, moqpso2",
     "\"evaluation\":\"spectral\",\"road\":{\"duration\":1},\"robust\":{\"particles\":10,"
     "\"budget\":3000,\"algorithm\":\"moqpso2\"}," SMALL_DET ",\"monte_carlo\":{\"samples\":600}"},
    {"2 roads, unscented, nsga2",
     "\"road\":{\"duration\":1,\"realisations\":2},\"uq\":{\"method\":\"unscented\"},"
     "\"robust\":{\"particles\":10,\"budget\":6000,\"algorithm\":\"nsga2\"},"
     "\"deterministic\":{\"particles\":10,\"budget\":4000},\"monte_carlo\":{\"samples\":600}"},
    {"constraints, fresh roads",
     "\"road\":{\"duration\":1},\"robust\":{\"particles\":10,\"budget\":3000}," SMALL_DET
     ",\"constraints\":[{\"output\":\"ws_max\",\"max\":0.3},{\"output\":\"aw\",\"max\":0.6}],"
     "\"monte_carlo\":{\"samples\":600,\"roads\":\"fresh\",\"road_pool\":16}"},
    {"ride figures constrained",
     SMALL_BODY ",\"outputs\":{\"ride\":true},\"constraints\":[{\"output\":\"dtl\","
                "\"max\":0.2}]"},
};

static void test_identity(void)
{
    for (size_t i = 0; i < sizeof IDENTITY / sizeof IDENTITY[0]; i++) {
        char a[2048], b[2048];
        snprintf(a, sizeof a, "{%s}", IDENTITY[i][1]);
        snprintf(b, sizeof b, "{%s,\"scenarios\":[{\"name\":\"only\",\"weight\":7}]}",
                 IDENTITY[i][1]);
        qc_job ja, jb;
        qc_pipeline *pa, *pb;
        int ra = run(a, &ja, &pa), rb = run(b, &jb, &pb);
        check(ra == QC_OK && rb == QC_OK, "%s: both runs finish", IDENTITY[i][0]);
        if (ra == QC_OK && rb == QC_OK) {
            json_t *da = comparable(&ja, pa), *db = comparable(&jb, pb);
            check(json_equal(da, db),
                  "%s: one scenario without overrides: identical front, "
                  "designs and Monte Carlo",
                  IDENTITY[i][0]);
            json_decref(da);
            json_decref(db);
            check(qc_pipeline_result(pa)->simulations == qc_pipeline_result(pb)->simulations,
                  "%s: and the same simulations", IDENTITY[i][0]);
        }
        qc_pipeline_free(pa);
        qc_pipeline_free(pb);
        qc_job_clear(&ja);
        qc_job_clear(&jb);
    }
}

/* The 2-scenario job and the same scenarios written out as plain jobs. */
#define BASE                                                                                       \
    "\"road\":{\"duration\":2},\"robust\":{\"particles\":10,\"budget\":3000},"                     \
    "\"deterministic\":{\"particles\":10,\"budget\":2000},\"monte_carlo\":{\"samples\":500}"
static const char *TWO =
    "{" BASE ",\"scenarios\":[{\"name\":\"city\",\"weight\":3,"
    "\"road_class\":\"C\",\"speed\":10},{\"name\":\"laden\",\"weight\":1,"
    "\"road_class\":\"D\",\"speed\":15,\"uncertain\":{\"ms\":{\"mean\":880}}}]";
static const char *HAND[2] = {"{" BASE ",\"road_class\":\"C\",\"speed\":10}",
                              "{" BASE ",\"road_class\":\"D\",\"speed\":15,"
                              "\"uncertain\":{\"ms\":{\"mean\":880}}}"};
static const double W[2] = {0.75, 0.25};

/* Every front point's f and violation against the hand-made jobs'. */
static void check_front(const qc_result *r, int worst, const char *const hand[2], const char *label)
{
    qc_job hj[2];
    qc_pipeline *ev[2];
    qc_error err;
    int ok = 1, nonzero = 0;
    for (int s = 0; s < 2; s++) {
        parse(hand[s], &hj[s]);
        ok &= qc_pipeline_create_evaluator(&hj[s], NULL, &ev[s], &err) == QC_OK;
    }
    double maxrel = 0;
    for (size_t i = 0; ok && i < r->npareto; i++) {
        double f[2][2], v[2];
        for (int s = 0; s < 2; s++) {
            const double *fs, *vs, *as;
            ok &= qc_pipeline_eval(ev[s], 0, r->pareto_x + 4 * i, 1, &fs, &vs, &as, &err) == QC_OK;
            f[s][0] = fs[0];
            f[s][1] = fs[1];
            v[s] = vs[0];
        }
        for (int o = 0; o < 2; o++) {
            double want = worst ? fmax(f[0][o], f[1][o]) : W[0] * f[0][o] + W[1] * f[1][o];
            maxrel = fmax(maxrel, fabs(r->pareto_f[2 * i + o] - want) / fabs(want));
        }
        double vw = v[0] + v[1];
        maxrel = fmax(maxrel, fabs(r->pareto_viol[i] - vw) / fmax(fabs(vw), 1e-300));
        nonzero |= f[0][0] != f[1][0];
    }
    check(ok && r->npareto > 0, "%s: front evaluated again on the hand-made jobs", label);
    check(maxrel <= 1e-12, "%s: f = %s of the scenarios', violation the sum (max rel %.2g)", label,
          worst ? "max" : "weighted sum", maxrel);
    check(nonzero, "%s: the scenarios differ (the check can fail)", label);
    for (int s = 0; s < 2; s++) {
        qc_pipeline_free(ev[s]);
        qc_job_clear(&hj[s]);
    }
}

/* The scenario blocks of the three designs against a Monte Carlo run of
 * them on the hand-made jobs, and the design-level combinations. */
static void check_designs(const qc_job *job, const qc_result *r, const char *label)
{
    double des[QC_NDESIGNS][QC_NDESIGN];
    for (int d = 0; d < QC_NDESIGNS; d++)
        memcpy(des[d], r->designs[d].design, sizeof des[d]);
    int same = 1;
    for (int s = 0; s < 2; s++) {
        qc_job hj;
        qc_pipeline *ev;
        qc_error err;
        parse(HAND[s], &hj);
        int rc = qc_pipeline_create_evaluator(&hj, NULL, &ev, &err);
        if (rc == QC_OK)
            rc = qc_pipeline_start_mc(ev, des, &err);
        while (rc == QC_CONTINUE)
            rc = qc_pipeline_step(ev, &err);
        const qc_result *hr = rc == QC_OK ? qc_pipeline_result(ev) : NULL;
        const qc_result *sr = qc_scen_result_of(r->scen, s);
        for (int d = 0; hr && d < QC_NDESIGNS; d++) {
            const qc_design_result *a = &hr->designs[d], *b = &sr->designs[d];
            same &= !memcmp(&a->taylor, &b->taylor, sizeof a->taylor) &&
                    !memcmp(&a->mc, &b->mc, sizeof a->mc) && a->aw == b->aw &&
                    a->ws_max == b->ws_max;
        }
        same &= hr != NULL;
        qc_pipeline_free(ev);
        qc_job_clear(&hj);
    }
    check(same, "%s: each scenario's moments and Monte Carlo are a hand-made job's, bit for bit",
          label);
    double worst_rel = 0;
    for (int d = 0; d < QC_NDESIGNS; d++) {
        const qc_design_result *c = &r->designs[d];
        const qc_design_result *s0 = &qc_scen_result_of(r->scen, 0)->designs[d];
        const qc_design_result *s1 = &qc_scen_result_of(r->scen, 1)->designs[d];
        double pairs[][2] = {
            {c->aw, W[0] * s0->aw + W[1] * s1->aw},
            {c->taylor.aw_mean, W[0] * s0->taylor.aw_mean + W[1] * s1->taylor.aw_mean},
            {c->mc.aw_mean, W[0] * s0->mc.aw_mean + W[1] * s1->mc.aw_mean},
            {c->mc.p_fail + 1, W[0] * s0->mc.p_fail + W[1] * s1->mc.p_fail + 1},
        };
        for (size_t k = 0; k < sizeof pairs / sizeof pairs[0]; k++)
            worst_rel = fmax(worst_rel, fabs(pairs[k][0] - pairs[k][1]) / fabs(pairs[k][1]));
        double m = c->mc.aw_mean;
        double var = W[0] * (s0->mc.aw_std * s0->mc.aw_std + pow(s0->mc.aw_mean - m, 2)) +
                     W[1] * (s1->mc.aw_std * s1->mc.aw_std + pow(s1->mc.aw_mean - m, 2));
        worst_rel = fmax(worst_rel, fabs(c->mc.aw_std - sqrt(var)) / sqrt(var));
        check(c->mc.samples == 2 * job->monte_carlo.samples, "%s: design %d pools 2 x %ld samples",
              label, d, job->monte_carlo.samples);
    }
    check(worst_rel <= 1e-12, "%s: combined a_w, means, mixture std and Pf (max rel %.2g)", label,
          worst_rel);
    check(r->scen_binding[QC_DESIGN_ROBUST] == 1, "%s: the laden scenario binds A", label);
}

static void test_combination(void)
{
    for (int worst = 0; worst < 2; worst++) {
        char doc[2048];
        snprintf(doc, sizeof doc, "%s%s}", TWO, worst ? ",\"scenario_combine\":\"worst\"" : "");
        const char *label = worst ? "worst" : "weighted";
        qc_job job;
        qc_pipeline *p;
        int rc = run(doc, &job, &p);
        check(rc == QC_OK, "%s: the 2-scenario job runs", label);
        if (rc == QC_OK) {
            const qc_result *r = qc_pipeline_result(p);
            check(job.scen[0].weight == 0.75 && job.scen[1].weight == 0.25,
                  "%s: weights 3 and 1 normalised to 0.75 and 0.25", label);
            check_front(r, worst, HAND, label);
            if (!worst)
                check_designs(&job, r, label);
            /* Every warning about A's target names its scenario. */
            int named = 1;
            for (int i = 0; i < r->nwarnings; i++)
                if (!strcmp(r->warnings[i].code, "robust-design-misses-target"))
                    named &= !strncmp(r->warnings[i].message, "scenario \"", 10);
            check(named, "%s: warnings on A's target name their scenario", label);
        }
        qc_pipeline_free(p);
        qc_job_clear(&job);
    }
}

/* robust.objectives (issue 20 section 3): each scenario's own pair, combined. */
#define OBJ_BASE                                                                                   \
    "\"evaluation\":\"spectral\",\"road\":{\"duration\":1},\"robust\":{\"particles\":10,"          \
    "\"budget\":3000,\"objectives\":[{\"output\":\"aw\",\"stat\":\"mean\"},{\"output\":\"dtl\","   \
    "\"stat\":\"mean\"}]},\"deterministic\":{\"particles\":10,\"budget\":2000},"                   \
    "\"monte_carlo\":{\"samples\":300}"
static const char *OBJ_HAND[2] = {"{" OBJ_BASE ",\"road_class\":\"C\",\"speed\":10}",
                                  "{" OBJ_BASE ",\"road_class\":\"D\",\"speed\":15,"
                                  "\"uncertain\":{\"ms\":{\"mean\":880}}}"};

static void test_objectives(void)
{
    const char *doc = "{" OBJ_BASE ",\"scenarios\":[{\"name\":\"city\",\"weight\":3,"
                      "\"road_class\":\"C\",\"speed\":10},{\"name\":\"laden\",\"road_class\":"
                      "\"D\",\"speed\":15,\"uncertain\":{\"ms\":{\"mean\":880}}}]}";
    qc_job job;
    qc_pipeline *p;
    if (run(doc, &job, &p) == QC_OK)
        check_front(qc_pipeline_result(p), 0, OBJ_HAND, "objectives aw mean, dtl mean");
    else
        check(0, "the objectives job runs");
    qc_pipeline_free(p);
    qc_job_clear(&job);
}

/* robust.verify: each candidate's pass is the AND of a plain verification
 * of the listed candidates on each hand-made job, and A the first that
 * passes (the verification's own samples and streams). */
#define VER_BASE                                                                                   \
    "\"road\":{\"duration\":2},\"robust\":{\"particles\":10,\"budget\":3000,\"verify\":{"          \
    "\"candidates\":3,\"samples\":400}},\"deterministic\":{\"particles\":10,\"budget\":2000},"     \
    "\"monte_carlo\":{\"samples\":300}"
static const char *VER_HAND[2] = {"{" VER_BASE ",\"road_class\":\"C\",\"speed\":10}",
                                  "{" VER_BASE ",\"road_class\":\"D\",\"speed\":15,"
                                  "\"uncertain\":{\"ms\":{\"mean\":880}}}"};

static void test_verify(void)
{
    const char *doc = "{" VER_BASE ",\"scenarios\":[{\"name\":\"city\",\"road_class\":\"C\","
                      "\"speed\":10},{\"name\":\"laden\",\"road_class\":\"D\",\"speed\":15,"
                      "\"uncertain\":{\"ms\":{\"mean\":880}}}]}";
    qc_job job;
    qc_pipeline *p;
    if (run(doc, &job, &p) != QC_OK) {
        check(0, "the verify job runs");
        qc_pipeline_free(p);
        qc_job_clear(&job);
        return;
    }
    const qc_verify_result *vr = &qc_pipeline_result(p)->verify;
    int pass[QC_MAX_CANDIDATES], ok = vr->ncand > 0, differ = 0;
    for (size_t i = 0; i < vr->ncand; i++)
        pass[i] = 1;
    double worst_pf[QC_MAX_CANDIDATES] = {0};
    for (int s = 0; s < 2 && ok; s++) {
        qc_job hj;
        qc_pipeline *ev;
        qc_verify *v;
        qc_error err;
        parse(VER_HAND[s], &hj);
        hj.verify.candidates = (int)vr->ncand; /* all of them in one round */
        ok &= qc_pipeline_create_evaluator(&hj, NULL, &ev, &err) == QC_OK;
        ok &=
            qc_verify_create(&hj, qc_pipeline_ensemble(ev), vr->cand, vr->ncand, &v, &err) == QC_OK;
        int rc;
        long sims = 0;
        while (ok && (rc = qc_verify_step(v, NULL, &sims, &err)) == QC_CONTINUE)
            ;
        const qc_verify_result *h = qc_verify_result_of(v);
        for (size_t i = 0; ok && i < vr->ncand; i++) {
            pass[i] &= h->cand[i].passed;
            differ |= h->cand[i].passed != vr->cand[i].passed;
            worst_pf[i] = fmax(worst_pf[i], h->cand[i].mc.p_fail);
        }
        qc_verify_free(v);
        qc_pipeline_free(ev);
        qc_job_clear(&hj);
    }
    int same = ok;
    long first = -1;
    for (size_t i = 0; ok && i < vr->ncand; i++) {
        same &= pass[i] == vr->cand[i].passed && worst_pf[i] == vr->cand[i].mc.p_fail;
        if (first < 0 && pass[i])
            first = (long)i;
    }
    check(same, "verify: every candidate passes iff it passes on each hand-made job; its Pf is "
                "the worst scenario's");
    check(!vr->any_passed || vr->chosen == first, "verify: A is the first that passes (%ld)",
          vr->chosen);
    int npass = 0;
    for (size_t i = 0; i < vr->ncand; i++)
        npass += vr->cand[i].passed;
    check(npass > 0 && npass < (int)vr->ncand,
          "verify: some candidates pass and some fail (%d of %zu; the checks above can fail)",
          npass, vr->ncand);
    (void)differ;
    qc_pipeline_free(p);
    qc_job_clear(&job);
}

/* An infeasible laden scenario: the verdict and its warning name it. */
static void test_verdict(void)
{
    const char *doc = "{" BASE ",\"ws_crit\":0.25,\"scenarios\":[{\"name\":\"city\","
                      "\"road_class\":\"B\",\"speed\":10},{\"name\":\"laden\",\"road_class\":\"D\","
                      "\"speed\":20,\"uncertain\":{\"ms\":{\"mean\":1000}}}]}";
    qc_job job;
    qc_pipeline *p;
    if (run(doc, &job, &p) == QC_OK) {
        const qc_result *r = qc_pipeline_result(p);
        int laden = 0;
        for (int i = 0; i < r->nwarnings; i++)
            laden |= strstr(r->warnings[i].message, "scenario \"laden\"") != NULL;
        check(!r->feasible, "too hard a laden scenario: not feasible");
        check(laden, "and a warning names the laden scenario (%d warnings: %s)", r->nwarnings,
              r->nwarnings ? r->warnings[0].message : "");
        check(!qc_scen_feasible(r->scen, 1, QC_DESIGN_ROBUST) ||
                  !qc_scen_feasible(r->scen, 1, QC_DESIGN_DETERMINISTIC),
              "laden: a design is infeasible there");
    } else {
        check(0, "the infeasible job runs");
    }
    qc_pipeline_free(p);
    qc_job_clear(&job);
}

/* The normalised job: weights normalised, only the overrides shown, and
 * parsing it back gives the same bytes (the job spec's round trip). */
static void test_normalised(void)
{
    const char *doc =
        "{\"scenarios\":[{\"name\":\"a\",\"weight\":1},{\"name\":\"b\",\"weight\":2,"
        "\"road\":{\"duration\":50,\"psd\":{\"lines\":500}},\"uncertain\":{\"kp1\":{\"std\":2000}}}"
        ","
        "{\"name\":\"c\",\"road_class\":\"E\",\"speed\":7}],\"scenario_combine\":\"worst\"}";
    qc_job j1, j2;
    if (parse(doc, &j1) != 0) {
        check(0, "the scenarios job parses");
        return;
    }
    json_t *n1 = qc_jobspec_to_json(&j1);
    char *t1 = qcd_json_dump(n1);
    check(parse(t1, &j2) == 0, "the normalised job parses");
    json_t *n2 = qc_jobspec_to_json(&j2);
    char *t2 = qcd_json_dump(n2);
    json_decref(n1);
    json_decref(n2);
    check(!strcmp(t1, t2), "and renders to the same bytes");
    check(fabs(j1.scen[0].weight + j1.scen[1].weight + j1.scen[2].weight - 1) < 1e-15 &&
              j1.scen[1].weight == 0.5,
          "weights normalised (1, 2, 1 -> 0.25, 0.5, 0.25)");
    check(j1.scen_worst == 1 && j1.scen[1].road.duration == 50 &&
              j1.scen[1].road.psd.lines == 500 && j1.scen[1].kp1.std == 2000 &&
              j1.scen[1].kp1.mean == j1.kp1.mean && j1.scen[2].road.road_class == 'E' &&
              j1.scen[2].road.speed == 7 && j1.scen[2].road.duration == j1.road.duration,
          "each scenario's road and parameters: its overrides over the job's");
    check(strstr(t1, "{\"name\":\"a\",\"weight\":0.25}") != NULL,
          "a scenario without overrides shows only its name and weight");
    check(qc_job_hash(&j1) == qc_job_hash(&j2), "the same hash after the round trip");
    check(j2.scen[2].road.psd.gd_n0 == qc_road_class_gd('E') && !j2.scen[2].road.psd.gd_n0_set,
          "a class override keeps its class's level through the normalised job's gd_n0");
    j2.scen[2].road.speed = 8;
    check(qc_job_hash(&j1) != qc_job_hash(&j2), "a scenario's speed enters the hash");
    free(t1);
    free(t2);
    qc_job_clear(&j1);
    qc_job_clear(&j2);
}

int main(void)
{
    test_normalised();
    test_identity();
    test_combination();
    test_objectives();
    test_verify();
    test_verdict();
    return check_summary("scenario");
}
