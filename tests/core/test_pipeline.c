/*
 * test_pipeline.c - the whole pipeline: results independent of the thread
 * count, checkpoints restored at every phase finish with identical result
 * bytes, a cancelled step changes nothing, the benchmark path runs, and the
 * paper's case {} shows the pattern of the paper's Table 2.
 * Result documents are compared as rendered by server/doc/result.c with the
 * cost block zeroed (the only part allowed to differ between runs).
 */
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jobspec.h"
#include "pipeline.h"
#include "pool.h"
#include "qctest.h"
#include "jsonw.h"
#include "result.h"

static const char *SMALL = "{\"road\":{\"duration\":1},"
                           "\"robust\":{\"particles\":10,\"budget\":3000},"
                           "\"deterministic\":{\"particles\":10,\"budget\":2000},"
                           "\"monte_carlo\":{\"samples\":3000}}";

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

static void test_checkpoints(const qc_job *job)
{
    qc_pool *pool = qc_pool_create(2);
    qc_exec ex = qc_pool_exec(pool, NULL, NULL);
    qc_pipeline *p;
    qc_error err;
    long total;
    check(qc_pipeline_create(job, &ex, &p, &err) == QC_OK, "create");
    char *want = run_to_end(p, job, &total);
    qc_pipeline_free(p);
    check(want != NULL, "uninterrupted run");

    /* Checkpoints at steps spread over every phase, each restored and finished. */
    enum { NCK = 8 };
    long at[NCK];
    for (int i = 0; i < NCK; i++)
        at[i] = 1 + (total - 2) * i / (NCK - 1);
    int phases_seen[4] = {0};
    int all_equal = 1, ok = 1;
    for (int i = 0; i < NCK; i++) {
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
    check(ok, "checkpoints save and load; truncated ones are refused");
    check(all_equal, "restored from %d checkpoints, every run ends with identical bytes", NCK);
    check(phases_seen[0] && phases_seen[1] && phases_seen[2],
          "checkpoints covered the robust, deterministic and Monte Carlo phases");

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
     * answers QC_ECANCELLED and leaves nothing behind. */
    {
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
    check(cancelled_ok, "a cancelled step returns QC_ECANCELLED and changes nothing");
    free(want);
    qc_pool_free(pool);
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

int main(void)
{
    qc_job job;
    if (parse(SMALL, &job) != 0)
        return 1;
    test_threads_and_repeat(&job, "small suspension job");
    test_checkpoints(&job);
    qc_job_clear(&job);
    test_zdt();
    test_paper_case();
    return check_summary("pipeline");
}
