/*
 * moqpso_zdt.c - MOQPSO on ZDT1,2,3,4,6 at the bar: 25,000
 * evaluations, the default robust spec (40 particles, archive 100), seeds
 * 1000-1004 used directly as the optimizer's seed, hypervolume of the final
 * archive against (1, 1) on the raw objectives (qc_pareto_hypervolume).
 * Prints one row per problem: HV per seed, median, minimum.
 *
 *     build/tests/moqpso_zdt [-v VARIANT] [-a MASK] [-b BUDGET] [-p 12346] [-n SEEDS]
 *
 * -a toggles variant-2 mechanisms (the ABL_* bits of core/moqpso.c: 1 no
 * scouts, 2 nearer extreme, 4 blended attractor, 8 add the fading mutation,
 * 16 guide-set extremes, 32 no extreme scouts, 64 no boundary scouts, which
 * only run on constrained problems and so never on ZDT): this program links
 * its own copy of moqpso.c built with QC_MOQPSO_ABLATION, so the opening
 * comment's ablation table can be re-measured. MASK 0 is exactly the
 * library's code path. The constant sweep needs a build with QC_MOQPSO_TUNE as well, e.g.
 *
 *     gcc -O2 -DQC_MOQPSO_ABLATION -DQC_MOQPSO_TUNE -Icore bench/moqpso_zdt.c \
 *         core/moqpso.c build/core/libqccore.a -lm -o /tmp/tz
 *     TUNE=0.4,15,2 /tmp/tz -p 4 -n 15     # scout fraction, PM index, extreme scouts
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "job.h"
#include "moqpso.h"
#include "pareto.h"
#include "zdt.h"

unsigned qc_moqpso_ablation;
#ifdef QC_MOQPSO_TUNE
double qc_moqpso_tune[3] = {0.4, 15, 2};
#endif

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double run(qc_problem zp, int dim, const qc_moqpso_spec *spec, int variant,
                  unsigned long long seed)
{
    static double f[2 * QC_MAX_PARTICLES], viol[QC_MAX_PARTICLES];
    double lo[QC_MAX_DIMENSIONS], hi[QC_MAX_DIMENSIONS];
    const double ref[2] = {1, 1};
    qc_zdt_bounds(zp, dim, lo, hi);
    qc_moqpso_params p = {
        .dim = dim, .lo = lo, .hi = hi, .spec = *spec, .cost = 1, .variant = variant};
    qc_moqpso *o;
    qc_error err;
    if (qc_moqpso_create(&p, seed, &o, &err) != QC_OK) {
        fprintf(stderr, "create: %s\n", err.message);
        exit(1);
    }
    int rc = QC_CONTINUE;
    while (rc == QC_CONTINUE) {
        size_t n;
        const double *x = qc_moqpso_ask(o, &n);
        for (size_t i = 0; i < n; i++) {
            qc_zdt_eval(zp, dim, x + i * (size_t)dim, f + 2 * i);
            viol[i] = 0;
        }
        rc = qc_moqpso_tell(o, f, viol, NULL, &err);
    }
    if (rc != QC_OK) {
        fprintf(stderr, "tell: %s\n", err.message);
        exit(1);
    }
    double hv = qc_pareto_hypervolume(qc_moqpso_archive_f(o), qc_moqpso_archive_size(o), ref);
    qc_moqpso_free(o);
    return hv;
}

int main(int argc, char **argv)
{
    int variant = QC_MOQPSO_IMPROVED, nseeds = 5, opt;
    const char *problems = "12346";
    qc_job job;
    qc_job_defaults(&job);
    qc_moqpso_spec spec = job.robust;
    spec.budget = 25000;
#ifdef QC_MOQPSO_TUNE
    if (getenv("TUNE"))
        sscanf(getenv("TUNE"), "%lf,%lf,%lf", &qc_moqpso_tune[0], &qc_moqpso_tune[1],
               &qc_moqpso_tune[2]);
#endif
    while ((opt = getopt(argc, argv, "v:a:b:p:n:")) != -1) {
        switch (opt) {
        case 'v':
            variant = atoi(optarg);
            break;
        case 'a':
            qc_moqpso_ablation = (unsigned)strtoul(optarg, NULL, 0);
            break;
        case 'b':
            spec.budget = atol(optarg);
            break;
        case 'p':
            problems = optarg;
            break;
        case 'n':
            nseeds = atoi(optarg);
            break;
        default:
            fprintf(stderr, "usage: %s [-v VARIANT] [-a MASK] [-b BUDGET] [-p 12346] [-n SEEDS]\n",
                    argv[0]);
            return 2;
        }
    }
    if (nseeds < 1 || nseeds > 64)
        nseeds = 5;
    printf("variant %d, ablation mask %u, budget %ld, %d particles, archive %d\n", variant,
           qc_moqpso_ablation, spec.budget, spec.particles, spec.archive);
    for (const char *c = problems; *c; c++) {
        qc_problem zp = (qc_problem)(*c - '0');
        int dim = zp == QC_PROBLEM_ZDT4 || zp == QC_PROBLEM_ZDT6 ? 10 : 30;
        double hv[64], sorted[64];
        printf("ZDT%d", (int)zp);
        for (int s = 0; s < nseeds; s++) {
            hv[s] = run(zp, dim, &spec, variant, 1000 + (unsigned long long)s);
            printf("  %.4f", hv[s]);
            fflush(stdout);
        }
        memcpy(sorted, hv, sizeof(double) * (size_t)nseeds);
        qsort(sorted, (size_t)nseeds, sizeof *sorted, cmp_double);
        printf("  | median %.4f  min %.4f\n", sorted[nseeds / 2], sorted[0]);
    }
    return 0;
}
