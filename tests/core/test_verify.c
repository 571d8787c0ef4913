/*
 * test_verify.c - the verification's rules on hand-made fronts and
 * candidates: which designs are picked (the best utilities among the
 * feasible, ties to the lower index, never more than asked), which one is
 * chosen (the first that passed, else the lowest Pf, ties to the better
 * utility), the pass rule at exactly the target, and the planned cost.
 * The Monte Carlo itself is checked end to end in test_pipeline.c.
 */
#include <math.h>
#include <string.h>

#include "job.h"
#include "qctest.h"
#include "verify.h"

static void test_pick(void)
{
    /* Six front members; 2 and 4 infeasible, 1 and 5 tie. */
    const double u[6] = {0.30, 0.20, 0.05, 0.25, 0.01, 0.20};
    const double viol[6] = {0, 0, 1e-3, 0, 2e-3, 0};
    long idx[6];
    size_t n = qc_verify_pick(u, viol, 6, 3, idx);
    check(n == 3 && idx[0] == 1 && idx[1] == 5 && idx[2] == 3,
          "the 3 best feasible by utility, ties to the lower index (got %zu: %ld %ld %ld)", n,
          idx[0], idx[1], idx[2]);
    n = qc_verify_pick(u, viol, 6, 10, idx);
    check(n == 4 && idx[3] == 0, "asking for more than there are gives every feasible one");
    const double none[6] = {1, 1, 1, 1, 1, 1};
    check(qc_verify_pick(u, none, 6, 3, idx) == 0, "no feasible member: nothing to verify");
}

static qc_verify_candidate cand(double pf, int passed)
{
    qc_verify_candidate c;
    memset(&c, 0, sizeof c);
    c.mc.p_fail = pf;
    c.passed = passed;
    return c;
}

static void test_choose(void)
{
    qc_verify_candidate c[4] = {cand(0.12, 0), cand(0.09, 1), cand(0.05, 1), cand(0.11, 0)};
    int any;
    check(qc_verify_choose(c, 4, &any) == 1 && any, "the first that passed, not the lowest Pf");
    c[1] = cand(0.13, 0);
    c[2] = cand(0.105, 0);
    c[3] = cand(0.105, 0);
    check(qc_verify_choose(c, 4, &any) == 2 && !any,
          "none passed: the lowest Pf, ties to the better utility");
    check(qc_verify_choose(c, 0, &any) == -1 && !any, "no candidate: -1");
}

static void test_pass_rule(void)
{
    double target = 1.0 - 0.9; /* 0.09999999999999998 */
    check(target < 0.1 && qc_verify_passes(500.0 / 5000.0, target),
          "500 failures in 5000 samples pass a 10 %% target despite 1 - 0.9 < 0.1");
    check(!qc_verify_passes(501.0 / 5000.0, target), "501 in 5000 do not");
    check(qc_verify_passes(0.0, target), "no failure passes");
}

static void test_planned(void)
{
    qc_job job;
    qc_job_defaults(&job);
    check(qc_verify_planned(&job) == 0, "off by default: nothing planned");
    job.verify.candidates = 8;
    check(qc_verify_planned(&job) == 8 * 5000, "one round of 8 x 5000");
    job.verify.rounds = 12;
    check(qc_verify_planned(&job) == 96 * 5000, "12 rounds of 8: 96 x 5000");
    job.verify.rounds = 20;
    check(qc_verify_planned(&job) == 100L * 5000, "capped at %d candidates", QC_MAX_CANDIDATES);
}

int main(void)
{
    test_pick();
    test_choose();
    test_pass_rule();
    test_planned();
    return check_summary("verify");
}
