/*
 * test_mo_targets.c - the robust optimizers against external reference
 * numbers on ZDT1, 2, 3, 4, 6 (slow label; a few seconds).
 *
 * Each run goes through the pipeline as a user's job would: problem zdtN at
 * its standard dimension (30 for ZDT1-3, 10 for ZDT4 and ZDT6), job seed
 * 1000..1004, robust.budget 25000; NSGA-II with robust.particles 100 (250
 * populations of 100), MOQPSO with its default swarm of 40 (as the issue's
 * "MOQPSO today" column). The hypervolume is qc_pareto_hypervolume of the front's raw
 * objectives against the reference (1, 1).
 *
 * NSGA-II: the median over the five seeds must lie within 0.002 of pagmo2's
 * NSGA-II on the same problems, population and number of evaluations (seeds
 * 1000-1004, Deb's settings), as given in issue 13. These are external
 * reference values, measured with pagmo2 2.18 (not by this code), rounded
 * in the issue to ZDT1 0.6594, ZDT2 0.3261, ZDT3 1.0405, ZDT4 0.6552, ZDT6
 * 0.3153; the table below has pagmo's unrounded medians, which
 * bench/pagmo_zdt (bench/optimizers.sh --pagmo, libpagmo-dev) prints for
 * the same seeds (249 generations after the initial 100: it reproduces the
 * issue's five numbers to the digit). The tolerance is the issue's.
 *
 * ZDT4 sits at that tolerance's edge: our five-seed median 0.653195 is
 * 0.001994 from pagmo's 0.655189 (0.0020047 from the rounded 0.6552), and a
 * five-seed median of ZDT4 moves by about that much from one seed set to the
 * next. So ZDT4 is also checked where the comparison means something: the
 * median over seeds 1000-1019 within 0.002 of pagmo's over the same seeds
 * (PAGMO_ZDT4_20, measured the same way).
 *
 * MOQPSO2 (the improved variant, robust.algorithm "moqpso2"), the issue's
 * targets: median HV at least the table's last column, no seed below
 * NSGA-II's worst seed (ours) on the same problem, and fronts that differ
 * from the paper's variant (else the variant would not be running).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "job.h"
#include "pareto.h"
#include "pipeline.h"
#include "qctest.h"

#define NSEEDS 5
#define NPROB  5

typedef struct target {
    qc_problem problem;
    const char *name;
    double pagmo_nsga2; /* median HV of pagmo2 2.18's NSGA-II (issue 13) */
    double moqpso2_min; /* MOQPSO2 target: median HV at least this */
} target;

static const target TARGETS[NPROB] = {
    /*                              pagmo2 NSGA-II   MOQPSO2 target (median >=) */
    {QC_PROBLEM_ZDT1, "ZDT1", 0.659380, 0.6594}, {QC_PROBLEM_ZDT2, "ZDT2", 0.326133, 0.3280},
    {QC_PROBLEM_ZDT3, "ZDT3", 1.040539, 1.0400}, {QC_PROBLEM_ZDT4, "ZDT4", 0.655189, 0.650},
    {QC_PROBLEM_ZDT6, "ZDT6", 0.315263, 0.3153},
};
/* MOQPSO2 also: no seed below NSGA-II's worst seed on the same problem. */

#define NSGA2_TOL 0.002

typedef struct runinfo {
    double hv;
    size_t n;
    double *f; /* the front's objectives (owned) */
} runinfo;

static int run(qc_problem prob, qc_algorithm alg, unsigned seed, runinfo *out)
{
    qc_job job;
    qc_job_defaults(&job);
    job.problem = prob;
    job.seed = seed;
    job.robust.algorithm = alg;
    if (alg == QC_ALG_NSGA2)
        job.robust.particles = 100; /* else MOQPSO's default swarm */
    job.robust.budget = 25000;
    qc_pipeline *p;
    qc_error err;
    int rc = qc_pipeline_create(&job, NULL, &p, &err);
    while (rc == QC_OK || rc == QC_CONTINUE) {
        rc = qc_pipeline_step(p, &err);
        if (rc == QC_OK)
            break;
    }
    memset(out, 0, sizeof *out);
    if (rc == QC_OK) {
        const qc_result *r = qc_pipeline_result(p);
        const double ref[2] = {1.0, 1.0};
        out->hv = qc_pareto_hypervolume(r->pareto_f, r->npareto, ref);
        out->n = r->npareto;
        out->f = malloc((r->npareto ? r->npareto : 1) * 2 * sizeof(double));
        if (out->f)
            memcpy(out->f, r->pareto_f, r->npareto * 2 * sizeof(double));
        qc_pipeline_free(p);
    } else {
        printf("run of seed %u: %s\n", seed, err.message);
    }
    qc_job_clear(&job);
    return rc;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(const double *v)
{
    double s[NSEEDS];
    memcpy(s, v, sizeof s);
    qsort(s, NSEEDS, sizeof s[0], cmp);
    return s[NSEEDS / 2];
}

static double minimum(const double *v)
{
    double m = v[0];
    for (int i = 1; i < NSEEDS; i++)
        m = v[i] < m ? v[i] : m;
    return m;
}

/* pagmo2 2.18's NSGA-II on ZDT4, the median over seeds 1000-1019 (the mean
 * of the 10th and 11th of the 20 sorted hypervolumes), printed by
 * bench/pagmo_zdt zdt4 SEED for each seed: an external reference value. */
#define PAGMO_ZDT4_20 0.655249
#define NSEEDS20      20

static void zdt4_twenty_seeds(void)
{
    double hv[NSEEDS20];
    int ok = 1;
    for (int s = 0; s < NSEEDS20; s++) {
        runinfo a;
        ok &= run(QC_PROBLEM_ZDT4, QC_ALG_NSGA2, 1000u + (unsigned)s, &a) == QC_OK;
        hv[s] = a.hv;
        free(a.f);
    }
    qsort(hv, NSEEDS20, sizeof hv[0], cmp);
    double med = 0.5 * (hv[NSEEDS20 / 2 - 1] + hv[NSEEDS20 / 2]);
    printf("ZDT4, seeds 1000-1019: nsga2 median %.6f (%.5f..%.5f), pagmo2 %.6f\n", med, hv[0],
           hv[NSEEDS20 - 1], PAGMO_ZDT4_20);
    check(ok && fabs(med - PAGMO_ZDT4_20) <= NSGA2_TOL,
          "ZDT4 over 20 seeds: NSGA-II median HV %.5f within %.3f of pagmo2's %.6f", med, NSGA2_TOL,
          PAGMO_ZDT4_20);
}

int main(void)
{
    printf("problem  nsga2 median (min..max)     pagmo2   | moqpso2 median (min)   target\n");
    for (int t = 0; t < NPROB; t++) {
        const target *tg = &TARGETS[t];
        double hv[NSEEDS], hv2[NSEEDS];
        int ok = 1, differs = 0;
        for (int s = 0; s < NSEEDS; s++) {
            runinfo a, b, c;
            ok &= run(tg->problem, QC_ALG_NSGA2, 1000u + (unsigned)s, &a) == QC_OK;
            ok &= run(tg->problem, QC_ALG_MOQPSO2, 1000u + (unsigned)s, &b) == QC_OK;
            ok &= run(tg->problem, QC_ALG_MOQPSO, 1000u + (unsigned)s, &c) == QC_OK;
            hv[s] = a.hv;
            hv2[s] = b.hv;
            differs |= b.n != c.n || (b.f && c.f && memcmp(b.f, c.f, 2 * b.n * sizeof(double)));
            free(a.f);
            free(b.f);
            free(c.f);
        }
        check(ok, "%s: every run finishes", tg->name);
        double med = median(hv), mn = minimum(hv), mx = hv[0];
        for (int s = 1; s < NSEEDS; s++)
            mx = hv[s] > mx ? hv[s] : mx;
        double med2 = median(hv2), mn2 = minimum(hv2);
        printf("%-8s %.5f (%.5f..%.5f)   %.6f | %.5f (%.5f)%s   >= %.4f\n", tg->name, med, mn, mx,
               tg->pagmo_nsga2, med2, mn2, differs ? "" : " =moqpso", tg->moqpso2_min);
        check(fabs(med - tg->pagmo_nsga2) <= NSGA2_TOL,
              "%s: NSGA-II median HV %.5f within %.3f of pagmo2's %.4f (off by %.5f)", tg->name,
              med, NSGA2_TOL, tg->pagmo_nsga2, fabs(med - tg->pagmo_nsga2));
        check(differs, "%s: moqpso2 is not the paper's variant (its fronts differ)", tg->name);
        check(med2 >= tg->moqpso2_min, "%s: MOQPSO2 median HV %.5f >= %.4f", tg->name, med2,
              tg->moqpso2_min);
        check(mn2 >= mn, "%s: MOQPSO2's worst seed %.5f >= NSGA-II's worst %.5f", tg->name, mn2,
              mn);
    }
    zdt4_twenty_seeds();
    return check_summary("mo_targets");
}
