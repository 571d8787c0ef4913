/*
 * test_objectives.c - core/objectives.c: names and units, the paper's pair
 * computed by the expressions the pipeline used before (bit for bit), each
 * stat of ws_max and aw from the moments, and when the ride kernel runs.
 */
#include "constraints.h"
#include "objectives.h"
#include "qctest.h"

#include <string.h>

static void test_names(void)
{
    char n[32], u[32];
    qc_objective o = {QC_OUT_AW, QC_STAT_VARIANCE};
    check(strcmp(qc_obj_name(&o, n, sizeof n), "aw_variance") == 0, "name %s", n);
    check(strcmp(qc_obj_unit(&o, u, sizeof u), "(m/s^2)^2") == 0, "unit %s", u);
    o = (qc_objective){QC_OUT_DTL_MAX, QC_STAT_VARIANCE};
    check(strcmp(qc_obj_name(&o, n, sizeof n), "dtl_max_variance") == 0, "name %s", n);
    check(strcmp(qc_obj_unit(&o, u, sizeof u), "") == 0, "a ratio's variance has no unit");
    o = (qc_objective){QC_OUT_VDV, QC_STAT_STD};
    check(strcmp(qc_obj_unit(&o, u, sizeof u), "m/s^1.75") == 0, "unit %s", u);
    check(qc_stat_by_name("variance") == QC_STAT_VARIANCE && qc_stat_by_name("p95") < 0,
          "stat names");
    check(qc_stat_name(3) == NULL, "no stat 3");
}

static void test_values(void)
{
    qc_job job;
    qc_job_defaults(&job);
    check(qc_obj_is_default(&job), "the defaults are the paper's pair");
    check(!qc_ride_needed(&job), "the paper's case runs the plain kernel");
    /* Values with inexact squares, so that another expression would differ. */
    qc_moments m = {
        .aw_mean = 0.4363117, .aw_std = 0.0194271, .ws_mean = 0.27806, .ws_std = 0.0171};
    double f[2];
    qc_obj_values(&job, NULL, NULL, NULL, 0, NULL, 0, &m, f);
    check(f[0] == m.aw_mean && f[1] == m.aw_std * m.aw_std, "paper's pair bit for bit");
    job.objectives[0] = (qc_objective){QC_OUT_WS_MAX, QC_STAT_STD};
    job.objectives[1] = (qc_objective){QC_OUT_AW, QC_STAT_STD};
    check(!qc_obj_is_default(&job), "another pair is not the default");
    qc_obj_values(&job, NULL, NULL, NULL, 0, NULL, 0, &m, f);
    check(f[0] == m.ws_std && f[1] == m.aw_std, "ws_max std, aw std");
    job.objectives[0] = (qc_objective){QC_OUT_WS_MAX, QC_STAT_MEAN};
    job.objectives[1] = (qc_objective){QC_OUT_WS_MAX, QC_STAT_VARIANCE};
    qc_obj_values(&job, NULL, NULL, NULL, 0, NULL, 0, &m, f);
    check(f[0] == m.ws_mean && f[1] == m.ws_std * m.ws_std, "ws_max mean, variance");
    check(!qc_ride_needed(&job), "ws_max and aw need no ride kernel");
    job.objectives[1] = (qc_objective){QC_OUT_LIFTOFF, QC_STAT_MEAN};
    check(qc_ride_needed(&job), "a ride figure as an objective needs the ride kernel");
}

int main(void)
{
    test_names();
    test_values();
    return check_summary("objectives");
}
