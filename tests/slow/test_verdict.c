/*
 * test_verdict.c - the verdict on two paper-sized jobs (slow: two full runs
 * of the paper's budgets, about 5 s of CPU; ctest label "slow"):
 *   - the paper's printed ks1 bounds ({"bounds":{"ks1":[10000,20000]}})
 *     leave no feasible design: the job succeeds with feasible = false and
 *     no-feasible-design;
 *   - road seed 8 ({"road":{"seed":8}}, no verification): Taylor promises a
 *     failure probability under 10 % for A and the Monte Carlo measures
 *     about 17 %, significantly above (Wilson lower bound > 10 %):
 *     robust-design-misses-target with both numbers in its message.
 */
#include <stdio.h>
#include <string.h>

#include "jobspec.h"
#include "pipeline.h"
#include "pool.h"
#include "qctest.h"

static int has_warning(const qc_result *r, const char *code)
{
    for (int i = 0; i < r->nwarnings; i++)
        if (strcmp(r->warnings[i].code, code) == 0)
            return 1;
    return 0;
}

static void run(const char *spec, void (*verify)(const qc_result *))
{
    qc_job job;
    qc_spec_errors errs;
    if (qc_jobspec_parse(spec, strlen(spec), &job, &errs) != 0) {
        check(0, "%s parses", spec);
        return;
    }
    qc_pool *pool = qc_pool_create(2);
    qc_exec ex = qc_pool_exec(pool, NULL, NULL);
    qc_pipeline *p;
    qc_error err;
    int rc = qc_pipeline_create(&job, &ex, &p, &err);
    if (rc == QC_OK)
        while ((rc = qc_pipeline_step(p, &err)) == QC_CONTINUE)
            ;
    check(rc == QC_OK, "%s: the job succeeds", spec);
    const qc_result *r = rc == QC_OK ? qc_pipeline_result(p) : NULL;
    if (r) {
        for (int i = 0; i < r->nwarnings; i++)
            printf("  %s: %s\n", r->warnings[i].code, r->warnings[i].message);
        verify(r);
    }
    qc_pipeline_free(p);
    qc_pool_free(pool);
    qc_job_clear(&job);
}

static void printed_bounds(const qc_result *r)
{
    check(!r->feasible, "printed ks1 bounds: feasible = false");
    check(has_warning(r, "no-feasible-design"), "printed ks1 bounds: no-feasible-design");
    int any = 0;
    for (size_t i = 0; i < r->npareto; i++)
        any |= r->pareto_viol[i] == 0;
    check(!any, "printed ks1 bounds: indeed no front member is feasible");
}

static void seed8(const qc_result *r)
{
    const qc_design_result *A = &r->designs[QC_DESIGN_ROBUST];
    printf("  seed 8: Taylor Pf(A) %.2f %%, Monte Carlo %.2f %% [%.2f, %.2f]\n",
           100 * A->taylor.p_fail, 100 * A->mc.p_fail, 100 * A->mc.p_fail_lo,
           100 * A->mc.p_fail_hi);
    check(A->taylor.p_fail <= 0.10, "seed 8: Taylor promises Pf(A) <= 10 %%");
    check(A->mc.p_fail_lo > 0.10, "seed 8: the Monte Carlo lower bound is above 10 %%");
    check(!r->feasible && has_warning(r, "robust-design-misses-target"),
          "seed 8: feasible = false, robust-design-misses-target");
    check(!has_warning(r, "no-feasible-design"), "seed 8: the front itself is feasible");
}

int main(void)
{
    run("{\"bounds\":{\"ks1\":[10000,20000]}}", printed_bounds);
    run("{\"road\":{\"seed\":8}}", seed8);
    return check_summary("verdict");
}
