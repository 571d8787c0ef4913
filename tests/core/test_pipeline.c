/*
 * test_pipeline.c - the whole pipeline: results independent of the thread
 * count, checkpoints restored at every phase finish with identical result
 * bytes, a cancelled step changes nothing, the benchmark path runs, and the
 * paper's case {} shows the pattern of the paper's Table 2. The evaluation
 * modes and moment methods (spectral, several roads, taylor_sigma,
 * unscented) pass the same thread, repeat, checkpoint and cancel tests, and
 * a spectral job gives the same front and designs whatever its road.seed;
 * and the same for
 * verification (robust.verify) and fresh-road Monte Carlo, checkpointed at
 * every step of those phases, with their numbers recomputed independently
 * (the documented streams and pool), and the verdict (feasible, warnings)
 * of an infeasible job.
 * Result documents are compared as rendered by server/doc/result.c with the
 * cost block zeroed (the only part allowed to differ between runs).
 */
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "evaluate.h"
#include "jobspec.h"
#include "constraints.h"
#include "model.h"
#include "pipeline.h"
#include "pool.h"
#include "rng.h"
#include "roadpool.h"
#include "qctest.h"
#include "jsonw.h"
#include "result.h"

static const char *SMALL = "{\"road\":{\"duration\":1},"
                           "\"robust\":{\"particles\":10,\"budget\":3000},"
                           "\"deterministic\":{\"particles\":10,\"budget\":2000},"
                           "\"monte_carlo\":{\"samples\":3000}}";

/* SMALL with verification (3 candidates x 600 samples) on fresh roads (a
 * pool of 16), and with verification on the job's road one candidate per
 * round, up to 5 rounds (its first candidate fails, the second passes). */
static const char *VERIFY_FRESH =
    "{\"road\":{\"duration\":1},"
    "\"robust\":{\"particles\":10,\"budget\":3000,\"verify\":{\"candidates\":3,\"samples\":600}},"
    "\"deterministic\":{\"particles\":10,\"budget\":2000},"
    "\"monte_carlo\":{\"samples\":1000,\"roads\":\"fresh\",\"road_pool\":16}}";
static const char *VERIFY_JOB = "{\"road\":{\"duration\":1},"
                                "\"robust\":{\"particles\":10,\"budget\":3000,"
                                "\"verify\":{\"candidates\":1,\"samples\":800,\"rounds\":5}},"
                                "\"deterministic\":{\"particles\":10,\"budget\":2000},"
                                "\"monte_carlo\":{\"samples\":1000}}";

static int parse(const char *text, qc_job *job)
{
    qc_spec_errors errs;
    int rc = qc_jobspec_parse(text, strlen(text), job, &errs);
    if (rc != 0)
        printf("job spec error: %s: %s\n", errs.n ? errs.e[0].path : "",
               errs.n ? errs.e[0].message : "");
    return rc;
}

static char *render(const qc_job *job, const qc_pipeline *p)
{
    const qc_result *r = qc_pipeline_result(p);
    if (!r)
        return NULL;
    qc_cost cost = {0};
    json_t *doc = qc_result_to_json(job, r, &cost);
    char *s = qcd_json_dump(doc);
    json_decref(doc);
    return s;
}

/* Run to the end; returns the rendered result (caller frees) or NULL. */
static char *run_to_end(qc_pipeline *p, const qc_job *job, long *steps)
{
    qc_error err;
    int rc;
    long n = 0;
    while ((rc = qc_pipeline_step(p, &err)) == QC_CONTINUE)
        n++;
    if (steps)
        *steps = n + 1;
    if (rc != QC_OK) {
        printf("pipeline error: %s (%s)\n", err.message, qc_strerror(rc));
        return NULL;
    }
    return render(job, p);
}

static char *run_job(const qc_job *job, int threads)
{
    qc_pool *pool = qc_pool_create(threads);
    qc_exec ex = qc_pool_exec(pool, NULL, NULL);
    qc_pipeline *p;
    qc_error err;
    char *s = NULL;
    if (qc_pipeline_create(job, &ex, &p, &err) == QC_OK) {
        s = run_to_end(p, job, NULL);
        qc_pipeline_free(p);
    }
    qc_pool_free(pool);
    return s;
}

static void test_threads_and_repeat(const qc_job *job, const char *label)
{
    char *a = run_job(job, 1), *b = run_job(job, 2), *c = run_job(job, 2);
    check(a && b && c, "%s: runs finish", label);
    if (a && b && c) {
        check(strcmp(a, b) == 0, "%s: 1 and 2 threads give identical result bytes", label);
        check(strcmp(b, c) == 0, "%s: the same job twice gives identical result bytes", label);
    }
    free(a);
    free(b);
    free(c);
}

/* The cancel callback runs on the pool's compute threads, several at once:
 * its counter is atomic (fire_at is only written between steps). */
typedef struct cancel_ctx {
    atomic_int calls;
    int fire_at;
} cancel_ctx;

static int cancel_cb(void *vp)
{
    cancel_ctx *c = vp;
    return ++c->calls >= c->fire_at;
}

/* Checkpoints spread over every phase, plus one after every step of the
 * phases in dense_mask (bit = qc_phase), each restored and finished. */
static void test_checkpoints(const qc_job *job, const char *label, unsigned dense_mask)
{
    qc_pool *pool = qc_pool_create(2);
    qc_exec ex = qc_pool_exec(pool, NULL, NULL);
    qc_pipeline *p;
    qc_error err;
    long total = 0;
    check(qc_pipeline_create(job, &ex, &p, &err) == QC_OK, "%s: create", label);
    /* The uninterrupted run, noting the phase after each step. */
    enum { MAXSTEPS = 4096, NCK = 8, MAXCK = 64 };
    static int phase_after[MAXSTEPS];
    int first_rc;
    while ((first_rc = qc_pipeline_step(p, &err)) == QC_CONTINUE && total < MAXSTEPS - 1)
        phase_after[++total] = qc_pipeline_progress(p).phase;
    total++;
    char *want = first_rc == QC_OK ? render(job, p) : NULL;
    qc_pipeline_free(p);
    check(want != NULL, "%s: uninterrupted run", label);

    long at[MAXCK];
    int nck = 0;
    for (int i = 0; i < NCK; i++)
        at[nck++] = 1 + (total - 2) * i / (NCK - 1);
    for (long s2 = 1; s2 < total && nck < MAXCK; s2++)
        if (dense_mask & (1u << phase_after[s2]))
            at[nck++] = s2;
    int phases_seen[5] = {0};
    int all_equal = 1, ok = 1;
    for (int i = 0; i < nck; i++) {
        qc_pipeline_create(job, &ex, &p, &err);
        for (long s = 0; s < at[i]; s++)
            qc_pipeline_step(p, &err);
        phases_seen[qc_pipeline_progress(p).phase] = 1;
        qc_buf b;
        qc_buf_init(&b);
        ok &= qc_pipeline_save(p, &b) == QC_OK;
        qc_pipeline_free(p);
        qc_pipeline *q;
        int rc = qc_pipeline_load(job, &ex, b.data, b.len, &q, &err);
        ok &= rc == QC_OK;
        if (rc == QC_OK) {
            char *got = run_to_end(q, job, NULL);
            all_equal &= got && strcmp(got, want) == 0;
            free(got);
            qc_pipeline_free(q);
        }
        /* A truncated checkpoint is refused, never half-loaded. */
        if (b.len > 16) {
            qc_pipeline *t = NULL;
            rc = qc_pipeline_load(job, &ex, b.data, b.len / 2, &t, &err);
            ok &= rc == QC_EFORMAT && t == NULL;
        }
        qc_buf_free(&b);
    }
    check(ok, "%s: checkpoints save and load; truncated ones are refused", label);
    check(all_equal, "%s: restored from %d checkpoints, every run ends with identical bytes", label,
          nck);
    check(phases_seen[0] && phases_seen[1] && phases_seen[2],
          "%s: checkpoints covered the robust, deterministic and Monte Carlo phases", label);
    if (dense_mask & (1u << QC_PHASE_VERIFY))
        check(phases_seen[QC_PHASE_VERIFY], "%s: checkpoints covered the verify phase", label);

    /* A checkpoint of another job is refused. */
    qc_job other;
    qc_job_copy(&other, job);
    other.seed += 1;
    qc_pipeline_create(job, &ex, &p, &err);
    qc_pipeline_step(p, &err);
    qc_buf b;
    qc_buf_init(&b);
    qc_pipeline_save(p, &b);
    qc_pipeline_free(p);
    qc_pipeline *t = NULL;
    check(qc_pipeline_load(&other, &ex, b.data, b.len, &t, &err) == QC_EFORMAT,
          "a checkpoint of another job is refused");
    qc_buf_free(&b);
    qc_job_clear(&other);

    /* Cancel while the road is built (before the first step): create
     * answers QC_ECANCELLED and leaves nothing behind. A spectral job builds
     * no road signal (its lines are set up in microseconds). */
    if (job->evaluation != QC_EVALUATION_SPECTRAL) {
        cancel_ctx cc = {0, 1};
        qc_exec cex = qc_pool_exec(pool, cancel_cb, &cc);
        qc_pipeline *c = NULL;
        int rc = qc_pipeline_create(job, &cex, &c, &err);
        check(rc == QC_ECANCELLED && c == NULL && cc.calls >= 1,
              "a cancel during the road build: create answers QC_ECANCELLED (%d)", rc);
    }

    /* Cancel inside a step: QC_ECANCELLED, state unchanged, then resume. */
    int cancelled_ok = 1;
    for (int fire = 1; fire <= 3; fire++) {
        cancel_ctx cc = {0, 1 << 30}; /* not during create: the road build polls it too */
        qc_exec cex = qc_pool_exec(pool, cancel_cb, &cc);
        qc_pipeline_create(job, &cex, &p, &err);
        int rc;
        long steps = 0;
        cc.fire_at = 1 << 30;
        while (steps < at[fire * 2] && (rc = qc_pipeline_step(p, &err)) == QC_CONTINUE)
            steps++;
        cc.calls = 0;
        cc.fire_at = 1;
        rc = qc_pipeline_step(p, &err);
        cancelled_ok &= rc == QC_ECANCELLED;
        qc_buf_init(&b);
        qc_pipeline_save(p, &b);
        qc_pipeline_free(p);
        qc_pipeline *q;
        if (qc_pipeline_load(job, &ex, b.data, b.len, &q, &err) == QC_OK) {
            char *got = run_to_end(q, job, NULL);
            cancelled_ok &= got && strcmp(got, want) == 0;
            free(got);
            qc_pipeline_free(q);
        } else {
            cancelled_ok = 0;
        }
        qc_buf_free(&b);
    }
    check(cancelled_ok, "%s: a cancelled step returns QC_ECANCELLED and changes nothing", label);
    free(want);
    qc_pool_free(pool);
}

/* The same small job in every evaluation mode and moment method. */
static const char *const MODES[][2] = {
    {"spectral", "{\"evaluation\":\"spectral\",\"road\":{\"duration\":1},"
                 "\"robust\":{\"particles\":10,\"budget\":3000},"
                 "\"deterministic\":{\"particles\":10,\"budget\":2000},"
                 "\"monte_carlo\":{\"samples\":3000},\"outputs\":{\"response\":true}}"},
    {"3 roads", "{\"road\":{\"duration\":1,\"realisations\":3},"
                "\"robust\":{\"particles\":10,\"budget\":9000},"
                "\"deterministic\":{\"particles\":10,\"budget\":6000},"
                "\"monte_carlo\":{\"samples\":3000}}"},
    {"unscented", "{\"road\":{\"duration\":1},\"uq\":{\"method\":\"unscented\"},"
                  "\"robust\":{\"particles\":10,\"budget\":3000},"
                  "\"deterministic\":{\"particles\":10,\"budget\":2000},"
                  "\"monte_carlo\":{\"samples\":3000}}"},
    {"taylor_sigma", "{\"road\":{\"duration\":1},\"uq\":{\"method\":\"taylor_sigma\"},"
                     "\"robust\":{\"particles\":10,\"budget\":3000},"
                     "\"deterministic\":{\"particles\":10,\"budget\":2000},"
                     "\"monte_carlo\":{\"samples\":3000},\"outputs\":{\"second_order\":true}}"},
    /* outputs.ride (issue 20): the ride figures ride through the Monte Carlo
     * phase's steps and checkpoints (core/ridetrack.c). */
    {"ride, 3 roads", "{\"road\":{\"duration\":1,\"realisations\":3},"
                      "\"robust\":{\"particles\":10,\"budget\":9000},"
                      "\"deterministic\":{\"particles\":10,\"budget\":6000},"
                      "\"monte_carlo\":{\"samples\":3000},\"outputs\":{\"ride\":true}}"},
    {"ride, spectral", "{\"evaluation\":\"spectral\",\"road\":{\"duration\":1},"
                       "\"robust\":{\"particles\":10,\"budget\":3000},"
                       "\"deterministic\":{\"particles\":10,\"budget\":2000},"
                       "\"monte_carlo\":{\"samples\":3000},\"outputs\":{\"ride\":true}}"},
    /* "constraints" (issue 20 section 2): ride-kernel robust and PSO
     * evaluations, verification on every constraint (its checkpoint carries
     * the ride samples), each design's constraint block. */
    {"constraints, verify",
     "{\"road\":{\"duration\":1},"
     "\"robust\":{\"particles\":10,\"budget\":3000,\"verify\":{\"candidates\":2,"
     "\"samples\":600}},\"deterministic\":{\"particles\":10,\"budget\":2000},"
     "\"monte_carlo\":{\"samples\":1000},\"constraints\":[{\"output\":\"ws_max\",\"max\":0.3},"
     "{\"output\":\"dtl\",\"max\":0.09,\"reliability\":0.9}]}"},
    {"constraints, 2 roads",
     "{\"road\":{\"duration\":1,\"realisations\":2},"
     "\"robust\":{\"particles\":10,\"budget\":6000},"
     "\"deterministic\":{\"particles\":10,\"budget\":4000},"
     "\"monte_carlo\":{\"samples\":1000},\"constraints\":[{\"output\":\"aw\",\"max\":0.6},"
     "{\"output\":\"liftoff\",\"max\":0.01},{\"output\":\"vdv\",\"max\":2}]}"},
    /* Fresh roads: ws_max and aw constraints (a ride figure is refused there),
     * the road-cluster intervals and verification on the pool. */
    {"constraints, fresh roads",
     "{\"road\":{\"duration\":1},"
     "\"robust\":{\"particles\":10,\"budget\":3000,\"verify\":{\"candidates\":2,"
     "\"samples\":400}},\"deterministic\":{\"particles\":10,\"budget\":2000},"
     "\"monte_carlo\":{\"samples\":800,\"roads\":\"fresh\",\"road_pool\":16},"
     "\"constraints\":[{\"output\":\"ws_max\",\"max\":0.3},{\"output\":\"aw\",\"max\":0.5,"
     "\"reliability\":0.8}]}"},
    /* "scenarios" (issue 21): every scenario's evaluator and, in the Monte
     * Carlo phase, each scenario's own pipeline in the checkpoints. */
    {"scenarios, 2 roads",
     "{\"road\":{\"duration\":1,\"realisations\":2},"
     "\"robust\":{\"particles\":10,\"budget\":9000},"
     "\"deterministic\":{\"particles\":10,\"budget\":6000},\"monte_carlo\":{\"samples\":1500},"
     "\"scenarios\":[{\"name\":\"city\",\"road_class\":\"C\",\"speed\":10},{\"name\":"
     "\"laden\",\"weight\":0.5,\"uncertain\":{\"ms\":{\"mean\":880}},\"road\":{\"realisations\":1}}"
     "]}"},
    {"scenarios, verify, 3 rounds",
     "{\"road\":{\"duration\":1},"
     "\"robust\":{\"particles\":10,\"budget\":6000,\"verify\":{\"candidates\":1,\"samples\":300,"
     "\"rounds\":3}},\"deterministic\":{\"particles\":10,\"budget\":4000},"
     "\"monte_carlo\":{\"samples\":600,\"roads\":\"fresh\",\"road_pool\":16},"
     "\"scenarios\":[{\"name\":\"city\",\"road_class\":\"C\",\"speed\":10},{\"name\":\"laden\","
     "\"road_class\":\"D\",\"speed\":15,\"uncertain\":{\"ms\":{\"mean\":880}}}]}"},
    {"scenarios, worst, spectral, fresh roads, constraints",
     "{\"evaluation\":\"spectral\",\"road\":{\"duration\":1},"
     "\"robust\":{\"particles\":10,\"budget\":6000},"
     "\"deterministic\":{\"particles\":10,\"budget\":4000},"
     "\"monte_carlo\":{\"samples\":800,\"roads\":\"fresh\",\"road_pool\":16},"
     "\"constraints\":[{\"output\":\"ws_max\",\"max\":0.3},{\"output\":\"aw\",\"max\":0.9}],"
     "\"scenario_combine\":\"worst\",\"scenarios\":[{\"name\":\"motorway\",\"road_class\":\"A\","
     "\"speed\":33},{\"name\":\"rough\",\"road_class\":\"D\",\"speed\":15}]}"},
};

/* The part of a result document after "job": the front and the designs. */
static const char *after_job(const char *doc)
{
    const char *p = doc ? strstr(doc, "\"pareto\":") : NULL;
    return p ? p : "";
}

static void test_modes(void)
{
    for (size_t i = 0; i < sizeof MODES / sizeof MODES[0]; i++) {
        qc_job job;
        if (parse(MODES[i][1], &job) != 0) {
            check(0, "%s: job parses", MODES[i][0]);
            continue;
        }
        test_threads_and_repeat(&job, MODES[i][0]);
        /* Scenarios: a checkpoint after every verify and Monte Carlo step. */
        unsigned dense = strncmp(MODES[i][0], "scenarios", 9) ? 0 : 1u << QC_PHASE_MONTE_CARLO;
        if (dense && strstr(MODES[i][0], "verify"))
            dense |= 1u << QC_PHASE_VERIFY;
        test_checkpoints(&job, MODES[i][0], dense);
        qc_job_clear(&job);
    }
    /* Spectral: no road seed enters, so another road.seed changes only the
     * echoed job. The time domain on one road does move. */
    qc_job a, b;
    parse(MODES[0][1], &a);
    qc_job_copy(&b, &a);
    b.road.seed = 7;
    char *ra = run_job(&a, 2), *rb = run_job(&b, 2);
    check(ra && rb && strcmp(ra, rb) != 0 && strcmp(after_job(ra), after_job(rb)) == 0,
          "spectral: road.seed 1 and 7 give the same front, designs and statistics");
    check(ra && strstr(ra, "\"response\":{\"f\":[") && strstr(ra, "\"modes\":[{\"f\":"),
          "spectral job with outputs.response: response and modes in the designs");
    free(ra);
    free(rb);
    qc_job_clear(&a);
    qc_job_clear(&b);
    parse(SMALL, &a);
    qc_job_copy(&b, &a);
    b.road.seed = 7;
    ra = run_job(&a, 2);
    rb = run_job(&b, 2);
    check(ra && rb && strcmp(after_job(ra), after_job(rb)) != 0,
          "time domain: road.seed 1 and 7 give different results (the check can fail)");
    free(ra);
    free(rb);
    qc_job_clear(&a);
    qc_job_clear(&b);
}

/* The verdict follows its documented rule (pipeline.c, verdict()). */
static int has_warning(const qc_result *r, const char *code)
{
    for (int i = 0; i < r->nwarnings; i++)
        if (strcmp(r->warnings[i].code, code) == 0)
            return 1;
    return 0;
}

static void check_verdict(const qc_job *job, const qc_result *r, const char *label)
{
    double target = 1.0 - job->reliability;
    int any = 0;
    for (size_t i = 0; i < r->npareto; i++)
        any |= r->pareto_viol[i] == 0;
    const qc_design_result *A = &r->designs[QC_DESIGN_ROBUST];
    /* On fresh roads the interval that counts a road's samples as a cluster. */
    double lo = job->monte_carlo.roads == QC_ROADS_FRESH ? A->mc.p_fail_lo_roads : A->mc.p_fail_lo;
    int misses = lo > target;
    check(r->feasible == (any && !misses), "%s: feasible = %d (feasible front %d, A misses %d)",
          label, r->feasible, any, misses);
    check(has_warning(r, "no-feasible-design") == !any, "%s: no-feasible-design iff none", label);
    check(has_warning(r, "robust-design-misses-target") == misses,
          "%s: robust-design-misses-target iff the lower bound %.4f > %.2f", label, lo, target);
    check(has_warning(r, "verification-failed") ==
              (r->has_verify && r->verify.ncand > 0 && !r->verify.any_passed),
          "%s: verification-failed iff no candidate passed", label);
}

/* The candidates' Monte Carlo recomputed from the documented streams: the
 * verification's own Latin hypercube (QC_STREAM_VERIFY) on the job's road
 * or on its own pool (QC_STREAM_VERIFY_ROADS). */
static void check_verification(const qc_job *job, const qc_result *r, const char *label)
{
    const qc_verify_result *v = &r->verify;
    size_t feasible = 0, round = (size_t)job->verify.candidates;
    for (size_t i = 0; i < r->npareto; i++)
        feasible += r->pareto_viol[i] == 0;
    size_t listed = round * (size_t)job->verify.rounds;
    listed = listed < feasible ? listed : feasible;
    /* Rounds: the verification stops at the end of the first round with a
     * passing candidate, else it verifies every listed one. */
    size_t first = v->ncand;
    for (size_t i = 0; i < v->ncand && first == v->ncand; i++)
        if (v->cand[i].passed)
            first = i;
    size_t nwant = first < v->ncand ? (first / round + 1) * round : listed;
    nwant = nwant < listed ? nwant : listed;
    check(r->has_verify && v->ncand == nwant && v->ncand > 0,
          "%s: %zu candidates verified (%zu a round, first pass at %zu)", label, v->ncand, round,
          first);
    if (!v->ncand)
        return;
    long want = -1;
    for (size_t i = 0; i < v->ncand && want < 0; i++)
        if (v->cand[i].mc.p_fail <= v->target * (1 + 1e-12))
            want = (long)i;
    if (want < 0) {
        want = 0;
        for (size_t i = 1; i < v->ncand; i++)
            if (v->cand[i].mc.p_fail < v->cand[want].mc.p_fail)
                want = (long)i;
    }
    int sorted = 1, passed = 1;
    for (size_t i = 0; i < v->ncand; i++) {
        sorted &= i == 0 || v->cand[i - 1].utility <= v->cand[i].utility;
        passed &= v->cand[i].passed == (v->cand[i].mc.p_fail <= v->target * (1 + 1e-12));
    }
    check(sorted && passed, "%s: candidates by utility, passed = (Pf <= 1 - reliability)", label);
    const qc_verify_candidate *c = &v->cand[want];
    check(v->chosen == want && r->robust_index == c->front_index &&
              memcmp(r->designs[QC_DESIGN_ROBUST].design, c->design, sizeof c->design) == 0,
          "%s: A is candidate %ld (front %ld) by the rule", label, want, c->front_index);
    check(r->taylor_index == v->cand[0].front_index,
          "%s: the Taylor choice is the best-utility candidate", label);

    qc_error err;
    qc_model m;
    qc_model_init(&m, job, &err);
    qc_roadpool *vp = NULL;
    int fresh = job->monte_carlo.roads == QC_ROADS_FRESH;
    if (fresh)
        qc_roadpool_create(job, job->monte_carlo.road_pool,
                           qc_rng_stream_seed(job->seed, QC_STREAM_VERIFY_ROADS), NULL, &vp, &err);
    size_t n = (size_t)job->verify.samples;
    double *z = malloc(n * QC_NX * sizeof *z), *x = malloc(n * QC_NX * sizeof *x);
    double *aw = malloc(n * sizeof *aw), *ws = malloc(n * sizeof *ws);
    qc_rng rg;
    qc_rng_seed(&rg, qc_rng_stream_seed(job->seed, QC_STREAM_VERIFY));
    qc_uq_sample(&rg, job->monte_carlo.sampling, n, QC_NX, z);
    int same = 1;
    for (size_t k = 0; k < v->ncand; k++) {
        double mu[QC_NX], sd[QC_NX];
        qc_uq_mean_std(job, v->cand[k].design, mu, sd);
        for (size_t i = 0; i < n; i++)
            for (int j = 0; j < QC_NX; j++)
                x[i * QC_NX + j] = mu[j] + sd[j] * z[i * QC_NX + j];
        if (vp)
            qc_roadpool_simulate(vp, NULL, 0, n, x, aw, ws);
        else
            qc_model_simulate(&m, NULL, n, x, aw, ws);
        qc_mc_stats st;
        qc_mc_stats_compute(aw, ws, n, job->ws_crit, &st);
        if (vp)
            qc_roadpool_cluster_ci(ws, n, job->monte_carlo.road_pool, job->ws_crit, &st);
        same &= memcmp(&st, &v->cand[k].mc, sizeof st) == 0;
    }
    check(same, "%s: every candidate's numbers recomputed from the verification streams", label);
    /* The validation of A is on its own samples (and roads): `eval --mc` of
     * A reproduces it, and it is not the verification's. */
    qc_design_result d;
    qc_evaluate_design(job, NULL, r->designs[QC_DESIGN_ROBUST].design, 0, job->monte_carlo.samples,
                       &d, &err);
    check(memcmp(&d.mc, &r->designs[QC_DESIGN_ROBUST].mc, sizeof d.mc) == 0,
          "%s: A's validation = qcar eval of A (same stream%s)", label,
          fresh ? ", same fresh roads" : "");
    check(d.mc.p_fail != c->mc.p_fail || d.mc.aw_mean != c->mc.aw_mean,
          "%s: ... and not the verification's sample", label);
    free(z);
    free(x);
    free(aw);
    free(ws);
    qc_roadpool_free(vp);
    qc_model_free(&m);
}

static void test_verify_fresh(void)
{
    const char *specs[2] = {VERIFY_FRESH, VERIFY_JOB};
    const char *labels[2] = {"verify + fresh roads", "verify on the job's road"};
    for (int k = 0; k < 2; k++) {
        qc_job job;
        if (parse(specs[k], &job) != 0)
            continue;
        test_threads_and_repeat(&job, labels[k]);
        if (k == 0)
            test_checkpoints(&job, labels[k],
                             (1u << QC_PHASE_VERIFY) | (1u << QC_PHASE_MONTE_CARLO));
        qc_pool *pool = qc_pool_create(2);
        qc_exec ex = qc_pool_exec(pool, NULL, NULL);
        qc_pipeline *p;
        qc_error err;
        qc_pipeline_create(&job, &ex, &p, &err);
        char *s = run_to_end(p, &job, NULL);
        const qc_result *r = qc_pipeline_result(p);
        if (r) {
            check_verification(&job, r, labels[k]);
            check_verdict(&job, r, labels[k]);
            check(qc_pipeline_progress(p).budget == r->simulations,
                  "%s: the plan is exact at the end (%ld simulations)", labels[k], r->simulations);
        }
        if (r && k == 1)
            check(r->verify.ncand == 2 && r->verify.chosen == 1 && r->verify.any_passed,
                  "%s: round 1 fails, round 2 passes: A is the second candidate", labels[k]);
        if (r && k == 0) {
            /* Fresh roads: the reference's table is `eval --mc` of the
             * nominal design on the same pool (common random numbers). */
            qc_design_result d;
            qc_evaluate_design(&job, NULL, job.nominal, 1, job.monte_carlo.samples, &d, &err);
            check(memcmp(&d.mc, &r->designs[QC_DESIGN_REFERENCE].mc, sizeof d.mc) == 0,
                  "fresh roads: the reference's Monte Carlo = eval --mc at the nominal design");
            /* On the job's road instead, the same samples give other numbers. */
            qc_job jr;
            qc_job_copy(&jr, &job);
            jr.monte_carlo.roads = QC_ROADS_JOB;
            qc_design_result dj;
            qc_evaluate_design(&jr, NULL, job.nominal, 0, job.monte_carlo.samples, &dj, &err);
            check(dj.mc.ws_std < d.mc.ws_std,
                  "fresh roads spread ws_max more than the job's road (%.4f > %.4f m)", d.mc.ws_std,
                  dj.mc.ws_std);
            qc_job_clear(&jr);
        }
        free(s);
        qc_pipeline_free(p);
        qc_pool_free(pool);
        qc_job_clear(&job);
    }
}

/* The paper's printed ks1 bounds leave no feasible design: the job succeeds
 * and says so. */
static void test_verdict(void)
{
    qc_job job;
    if (parse("{\"bounds\":{\"ks1\":[10000,20000]},\"road\":{\"duration\":1},"
              "\"robust\":{\"particles\":10,\"budget\":3000},"
              "\"deterministic\":{\"particles\":10,\"budget\":2000},"
              "\"monte_carlo\":{\"samples\":1000}}",
              &job) != 0)
        return;
    qc_pipeline *p;
    qc_error err;
    qc_pipeline_create(&job, NULL, &p, &err);
    char *s = run_to_end(p, &job, NULL);
    const qc_result *r = qc_pipeline_result(p);
    check(r != NULL, "printed ks1 bounds: the job still succeeds");
    if (r) {
        check(!r->feasible && has_warning(r, "no-feasible-design"),
              "printed ks1 bounds: feasible = false, no-feasible-design");
        check(has_warning(r, "deterministic-design-infeasible"),
              "printed ks1 bounds: B is infeasible too, and said so");
        check_verdict(&job, r, "printed ks1 bounds");
        check(s && strstr(s, "\"feasible\":false") && strstr(s, "\"code\":\"no-feasible-design\""),
              "printed ks1 bounds: the document says feasible false and why");
    }
    free(s);
    qc_pipeline_free(p);
    qc_job_clear(&job);
}

static void test_zdt(void)
{
    qc_job job;
    check(parse("{\"problem\":\"zdt1\",\"robust\":{\"budget\":6000}}", &job) == 0, "zdt1 job");
    test_threads_and_repeat(&job, "zdt1");
    qc_pipeline *p;
    qc_error err;
    qc_pipeline_create(&job, NULL, &p, &err);
    char *s = run_to_end(p, &job, NULL);
    const qc_result *r = qc_pipeline_result(p);
    check(r && !r->has_designs && r->npareto > 10, "zdt1: a front and no designs");
    if (r) {
        check(r->hypervolume > 0.5 && r->hypervolume < 2.0 / 3.0, "zdt1: HV %.4f in (0.5, 2/3)",
              r->hypervolume);
        check(r->igd > 0 && r->igd < 0.1, "zdt1: IGD %.4f small", r->igd);
        check(r->simulations <= 6000 && r->simulations > 5000, "zdt1: budget used %ld",
              r->simulations);
    }
    free(s);
    qc_pipeline_free(p);
    qc_job_clear(&job);
}

/* The paper's case: NUMERICS.md section 6 and the paper's Table 2 pattern. */
static void test_paper_case(void)
{
    qc_job job;
    check(parse("{}", &job) == 0, "{} parses");
    qc_pool *pool = qc_pool_create(2);
    qc_exec ex = qc_pool_exec(pool, NULL, NULL);
    qc_pipeline *p;
    qc_error err;
    qc_pipeline_create(&job, &ex, &p, &err);
    char *s = run_to_end(p, &job, NULL);
    const qc_result *r = qc_pipeline_result(p);
    check(r != NULL, "paper case finishes");
    if (r) {
        const qc_design_result *R = &r->designs[QC_DESIGN_REFERENCE];
        const qc_design_result *A = &r->designs[QC_DESIGN_ROBUST];
        const qc_design_result *B = &r->designs[QC_DESIGN_DETERMINISTIC];
        printf("paper case (10,000 LHS samples):\n"
               "              Pf %%    mu(aw)  sigma(aw)  mu(ws)  sigma(ws)   Taylor Pf %%\n");
        const char *names[3] = {"reference", "robust A", "determ. B"};
        for (int d = 0; d < 3; d++) {
            const qc_design_result *D = &r->designs[d];
            printf("%-12s %6.2f  %7.4f  %7.4f   %7.4f  %7.4f    %6.2f\n", names[d],
                   100 * D->mc.p_fail, D->mc.aw_mean, D->mc.aw_std, D->mc.ws_mean, D->mc.ws_std,
                   100 * D->taylor.p_fail);
        }
        check(B->mc.p_fail > 0.40 && B->mc.p_fail < 0.60, "Pf(B) %.3f near 50 %%", B->mc.p_fail);
        check(A->mc.p_fail > 0.05 && A->mc.p_fail < 0.15, "Pf(A) %.3f near 10 %%", A->mc.p_fail);
        check(A->mc.aw_mean < 0.92 * R->mc.aw_mean && B->mc.aw_mean < 0.92 * R->mc.aw_mean,
              "a_w of A and B clearly below the nominal design's");
        double above = A->mc.aw_mean / B->mc.aw_mean - 1;
        check(above > 0 && above < 0.10, "A a few %% above B (%.1f %%)", 100 * above);
        check(fabs(A->taylor.p_fail - A->mc.p_fail) < 0.03, "Taylor Pf(A) within 3 points of MC");
        check(B->design[1] < 51000, "kss of B at its lower bound (%.0f)", B->design[1]);
        check(B->mc.ws_mean > 0.29 && B->mc.ws_mean < 0.31, "B on the constraint: mu(ws) %.4f",
              B->mc.ws_mean);
    }
    free(s);
    qc_pipeline_free(p);
    qc_pool_free(pool);
    qc_job_clear(&job);
}

/* Run a job; the pipeline's result is handed to f before it is freed. */
static int run_result(const char *doc, void (*f)(const qc_job *, const qc_result *, void *),
                      void *ctx)
{
    qc_job job;
    if (parse(doc, &job) != 0)
        return -1;
    qc_pipeline *p;
    qc_error err;
    int rc = qc_pipeline_create(&job, NULL, &p, &err);
    if (rc == QC_OK) {
        while ((rc = qc_pipeline_step(p, &err)) == QC_CONTINUE)
            ;
        if (rc == QC_OK)
            f(&job, qc_pipeline_result(p), ctx);
        qc_pipeline_free(p);
    }
    qc_job_clear(&job);
    return rc;
}

typedef struct cons_out {
    double design[QC_NDESIGN], dtl_mean, dtl_p, aw;
    int feasible, ncons;
    qc_cons_design cons;
    size_t npareto;
    double pareto0[QC_NDESIGN];
} cons_out;

static void keep_a(const qc_job *job, const qc_result *r, void *ctx)
{
    (void)job;
    cons_out *o = ctx;
    const qc_design_result *a = &r->designs[QC_DESIGN_ROBUST];
    memcpy(o->design, a->design, sizeof o->design);
    o->dtl_mean = a->ride.mean.v[QC_RIDE_DTL];
    o->aw = a->aw;
    o->feasible = r->feasible;
    o->cons = a->cons;
    o->npareto = r->npareto;
    memcpy(o->pareto0, r->pareto_x, sizeof o->pareto0);
}

#define SPECTRAL_SMALL                                                                             \
    "\"evaluation\":\"spectral\",\"road\":{\"duration\":1},"                                       \
    "\"robust\":{\"particles\":10,\"budget\":3000},"                                               \
    "\"deterministic\":{\"particles\":10,\"budget\":2000},\"monte_carlo\":{\"samples\":2000}"

static void test_constraints(void)
{
    /* The sum of violations, and the paper's expressions without constraints. */
    qc_job job;
    qc_job_defaults(&job);
    qc_moments m = {.aw_mean = 0.5, .aw_std = 0.1, .ws_mean = 0.28, .ws_std = 0.02};
    double z = qc_normal_ppf(0.9);
    check(qc_cons_robust_violation(&job, NULL, NULL, NULL, 0, NULL, 0, &m, z) ==
              qc_taylor_violation(&m, z, 0.3),
          "no constraints: the paper's Taylor violation");
    check(qc_cons_mean_violation(&job, 0.5, 0.31, NULL) == 0.31 - 0.3,
          "no constraints: ws_max - ws_crit at the mean");
    job.ncons = 2;
    job.cons[0] = (qc_constraint){QC_OUT_WS_MAX, 0.3, 0.9};
    job.cons[1] = (qc_constraint){QC_OUT_AW, 0.55, 0.95};
    double v1 = 0.28 + z * 0.02 - 0.3, v2 = 0.5 + qc_normal_ppf(0.95) * 0.1 - 0.55;
    check_rel(qc_cons_robust_violation(&job, NULL, NULL, NULL, 0, NULL, 0, &m, z), v1 + v2, 1e-15,
              "two constraints: the sum of the violations");
    job.cons[0].max = 0.4;
    check_rel(qc_cons_robust_violation(&job, NULL, NULL, NULL, 0, NULL, 0, &m, z), v2, 1e-15,
              "a constraint that holds adds nothing");
    qc_ride r = {{0}};
    r.v[QC_RIDE_DTL] = 0.12;
    job.cons[0] = (qc_constraint){QC_OUT_DTL, 0.1, 0.9};
    check_rel(qc_cons_mean_violation(&job, 0.6, 0.2, &r), (0.12 - 0.1) + (0.6 - 0.55), 1e-15,
              "at the mean: the sum of value - max");

    /* Monte Carlo: 10 samples, ws_max fails in 2, aw in 1. */
    double aws[10] = {0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.7};
    double wss[10] = {0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.35, 0.31};
    job.cons[0] = (qc_constraint){QC_OUT_WS_MAX, 0.3, 0.9};
    job.cons[1] = (qc_constraint){QC_OUT_AW, 0.6, 0.95};
    check(!qc_cons_mc_pass(&job, aws, wss, NULL, 10), "2 of 10 above 0.3 m misses 0.9");
    check_rel(qc_cons_mc_excess(&job, aws, wss, NULL, 10), 0.2 - 0.1, 1e-12,
              "the worst miss: ws_max, 0.2 - 0.1 (aw: 0.1 - 0.05)");
    job.cons[0].reliability = 0.8;
    job.cons[1].reliability = 0.9;
    check(qc_cons_mc_pass(&job, aws, wss, NULL, 10), "at 0.8 and 0.9 both hold");
    qc_cons_design cd;
    qc_cons_design_result(&job, &m, NULL, aws, wss, NULL, 10, 0, &cd);
    check(cd.n == 2 && cd.c[0].failures == 2 && cd.c[1].failures == 1 && cd.sys_failures == 2,
          "per-constraint and system failure counts (the aw failure shares a sample)");
    check(cd.c[0].mc_lo < 0.2 && cd.c[0].mc_hi > 0.2 && cd.c[0].mean == m.ws_mean &&
              cd.c[1].std == m.aw_std,
          "Wilson interval around the Pf; moments from the job's own");

    /* A single ws_max constraint is the paper's: the same front and designs. */
    cons_out a = {0}, b = {0}, c = {0}, d = {0};
    run_result("{" SPECTRAL_SMALL "}", keep_a, &a);
    run_result("{" SPECTRAL_SMALL ",\"constraints\":[{\"output\":\"ws_max\",\"max\":0.3}]}", keep_a,
               &b);
    check(a.npareto == b.npareto && !memcmp(a.design, b.design, sizeof a.design) &&
              !memcmp(a.pareto0, b.pareto0, sizeof a.pareto0),
          "a ws_max constraint at ws_crit/reliability gives the paper's front and design A");
    check(b.cons.n == 1 && b.cons.c[0].samples == 2000, "its block: one constraint, 2000 samples");
    /* A dtl constraint that binds moves A and lowers its dtl. */
    run_result("{" SPECTRAL_SMALL ",\"outputs\":{\"ride\":true}}", keep_a, &c);
    run_result("{" SPECTRAL_SMALL ",\"constraints\":[{\"output\":\"ws_max\",\"max\":0.3},"
               "{\"output\":\"dtl\",\"max\":0.08}]}",
               keep_a, &d);
    check(memcmp(c.design, d.design, sizeof c.design) != 0, "a binding dtl constraint moves A");
    check(d.dtl_mean < c.dtl_mean, "A's dtl mean falls: %.5f with, %.5f without", d.dtl_mean,
          c.dtl_mean);
    check(d.cons.n == 2 && d.cons.c[1].violation == 0 &&
              d.cons.c[1].mean + qc_normal_ppf(0.9) * d.cons.c[1].std <= 0.08 + 1e-12,
          "A meets the dtl constraint under the approximation (mean %.5f, std %.5f)",
          d.cons.c[1].mean, d.cons.c[1].std);
    check(d.aw > c.aw, "and pays in comfort: a_w %.5f against %.5f", d.aw, c.aw);
    check(d.cons.sys_failures >= d.cons.c[0].failures &&
              d.cons.sys_failures >= d.cons.c[1].failures &&
              d.cons.sys_failures <= d.cons.c[0].failures + d.cons.c[1].failures,
          "the system count lies between the largest and the sum of the constraint counts");
}

int main(void)
{
    qc_job job;
    if (parse(SMALL, &job) != 0)
        return 1;
    test_threads_and_repeat(&job, "small suspension job");
    test_checkpoints(&job, "small job", 0);
    qc_job_clear(&job);
    test_modes();
    test_verify_fresh();
    test_verdict();
    test_constraints();
    test_zdt();
    test_paper_case();
    return check_summary("pipeline");
}
