/*
 * test_moqpso.c - MOQPSO on the ZDT benchmarks (ANCHORS.md section 6.3
 * thresholds), on a constrained problem with a known front, and its
 * contracts: parameter checks, budget accounting, determinism, refused tells,
 * and checkpoints that resume bit-identically.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "job.h"
#include "moqpso.h"
#include "pareto.h"
#include "zdt.h"

#include "qctest.h"

#define NSEEDS 5

static qc_moqpso_spec default_spec(void)
{
    qc_job job;
    qc_job_defaults(&job);
    return job.robust;
}

/* --- problems -------------------------------------------------------------- */

typedef struct problem {
    qc_problem zdt; /* QC_PROBLEM_SUSPENSION: the constrained toy below */
    int dim;
    double need; /* toy: x + y >= need */
    double lo[QC_MAX_DIMENSIONS], hi[QC_MAX_DIMENSIONS];
} problem;

static problem make_zdt(qc_problem p, int dim)
{
    problem pr = {.zdt = p, .dim = dim};
    qc_zdt_bounds(p, dim, pr.lo, pr.hi);
    return pr;
}

/* min f1 = x + z, f2 = y + z, z = x3^2 + x4^2, subject to x + y >= need on
 * [0,1]^4: the front is f1 + f2 = need at z = 0, on the constraint (the
 * unconstrained optimum (0, 0) is infeasible). */
static problem make_toy(double need)
{
    problem pr = {.zdt = QC_PROBLEM_SUSPENSION, .dim = 4, .need = need};
    for (int d = 0; d < 4; d++) {
        pr.lo[d] = 0;
        pr.hi[d] = 1;
    }
    return pr;
}

static void evaluate(const problem *pr, const double *x, size_t n, double *f, double *viol,
                     double *aux, int naux)
{
    for (size_t i = 0; i < n; i++) {
        const double *xi = x + i * (size_t)pr->dim;
        if (pr->zdt == QC_PROBLEM_SUSPENSION) {
            double z = xi[2] * xi[2] + xi[3] * xi[3];
            f[2 * i] = xi[0] + z;
            f[2 * i + 1] = xi[1] + z;
            viol[i] = fmax(0.0, pr->need - xi[0] - xi[1]);
        } else {
            qc_zdt_eval(pr->zdt, pr->dim, xi, f + 2 * i);
            viol[i] = 0;
        }
        for (int a = 0; a < naux; a++)
            aux[i * (size_t)naux + a] = xi[0] * (a + 1) + xi[pr->dim - 1];
    }
}

static qc_moqpso_params make_params(const problem *pr, qc_moqpso_spec spec, int naux)
{
    qc_moqpso_params p = {
        .dim = pr->dim, .lo = pr->lo, .hi = pr->hi, .spec = spec, .cost = 1, .naux = naux};
    return p;
}

/* Run until done or until `stop_at` swarm evaluations were told (-1: never);
 * returns the last status. */
static int drive(qc_moqpso *o, const problem *pr, int naux, long stop_at)
{
    static double f[2 * QC_MAX_PARTICLES], viol[QC_MAX_PARTICLES], aux[8 * QC_MAX_PARTICLES];
    int rc = QC_CONTINUE;
    while (rc == QC_CONTINUE && qc_moqpso_iteration(o) != stop_at) {
        size_t n;
        const double *x = qc_moqpso_ask(o, &n);
        evaluate(pr, x, n, f, viol, aux, naux);
        rc = qc_moqpso_tell(o, f, viol, naux ? aux : NULL, NULL);
    }
    return rc;
}

/* No archive point constrained-dominates another. */
static int archive_nondominated(const qc_moqpso *o)
{
    size_t k = qc_moqpso_archive_size(o);
    const double *f = qc_moqpso_archive_f(o), *v = qc_moqpso_archive_viol(o);
    for (size_t i = 0; i < k; i++)
        for (size_t j = 0; j < k; j++)
            if (i != j && qc_pareto_dominates(f + 2 * j, v[j], f + 2 * i, v[i]))
                return 0;
    return 1;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return v[n / 2];
}

/* --- benchmarks ------------------------------------------------------------ */

static void test_zdt(qc_problem zp, int dim, int variant, double hv_min, double igd_max)
{
    const double ref[2] = {1, 1};
    static double front[2 * 1000];
    problem pr = make_zdt(zp, dim);
    qc_moqpso_spec spec = default_spec();
    spec.budget = 25000;
    qc_moqpso_params p = make_params(&pr, spec, 0);
    p.variant = variant;
    double hv[NSEEDS], igd[NSEEDS];
    qc_zdt_front(zp, 1000, front);
    printf("ZDT%d (n=%d, 25000 evaluations, 40 particles, archive 100, variant %d):\n", (int)zp,
           dim, variant);
    for (int s = 0; s < NSEEDS; s++) {
        qc_moqpso *o;
        qc_error err;
        int rc = qc_moqpso_create(&p, 1000 + (unsigned)s, &o, &err);
        check(rc == QC_OK, "ZDT%d create: %s", (int)zp, rc ? err.message : "ok");
        if (rc)
            return;
        rc = drive(o, &pr, 0, -1);
        size_t k = qc_moqpso_archive_size(o);
        hv[s] = qc_pareto_hypervolume(qc_moqpso_archive_f(o), k, ref);
        igd[s] = qc_pareto_igd(qc_moqpso_archive_f(o), k, front, 1000);
        printf("  seed %d: HV %.4f  IGD %.5f  archive %zu  simulations %ld\n", 1000 + s, hv[s],
               igd[s], k, qc_moqpso_simulations(o));
        check(rc == QC_OK, "ZDT%d seed %d finished", (int)zp, s);
        check(qc_moqpso_simulations(o) == 25000, "ZDT%d spends the budget", (int)zp);
        check(k >= 1 && k <= 100, "ZDT%d archive size %zu within the cap", (int)zp, k);
        check(archive_nondominated(o), "ZDT%d seed %d archive non-dominated", (int)zp, s);
        qc_moqpso_free(o);
    }
    double hv_med = median(hv, NSEEDS), igd_med = median(igd, NSEEDS);
    printf("  median HV %.4f  IGD %.5f\n", hv_med, igd_med);
    if (hv_min > 0)
        check(hv_med >= hv_min, "ZDT%d variant %d median HV >= %.4f (got %.4f)", (int)zp, variant,
              hv_min, hv_med);
    if (igd_max > 0)
        check(igd_med <= igd_max, "ZDT%d median IGD %.5f <= %g", (int)zp, igd_med, igd_max);
}

/* need = 1: half the box is feasible. need = 1.9: the feasible corner is
 * 0.5% of the box, so the swarm usually starts with no feasible point and
 * the archive holds the least-violating ones until it finds some. */
static void test_constrained(double need)
{
    const double ref[2] = {1, 1};
    problem pr = make_toy(need);
    qc_moqpso_spec spec = default_spec();
    spec.budget = 8000;
    qc_moqpso_params p = make_params(&pr, spec, 0);
    qc_moqpso *o;
    int rc = qc_moqpso_create(&p, 5, &o, NULL);
    check(rc == QC_OK, "toy create");
    if (rc)
        return;
    drive(o, &pr, 0, 1);
    if (need > 1.5) {
        /* Constrained domination keeps only the least violation: one point. */
        check(qc_moqpso_archive_size(o) == 1 && qc_moqpso_archive_viol(o)[0] > 0,
              "toy %.1f: no feasible start; archive = the least-violating point", need);
    }
    drive(o, &pr, 0, -1);
    size_t k = qc_moqpso_archive_size(o);
    const double *v = qc_moqpso_archive_viol(o), *f = qc_moqpso_archive_f(o);
    int feasible = 1;
    double worst = 0, mean = 0, f1min = INFINITY, f1max = -INFINITY;
    for (size_t i = 0; i < k; i++) {
        double off = f[2 * i] + f[2 * i + 1] - need; /* >= 0 when feasible */
        feasible = feasible && v[i] == 0 && off >= 0;
        worst = fmax(worst, off);
        mean += off / (double)k;
        f1min = fmin(f1min, f[2 * i]);
        f1max = fmax(f1max, f[2 * i]);
    }
    /* Distance to the front along the diagonal, mean and worst; HV of k
     * evenly spread front points is (k-1)/(2k) (need^2 (k-1)/(2k) shifted). */
    double span = 2.0 - need; /* the front runs over f1 in [need - 1, 1] */
    double hv = qc_pareto_hypervolume(f, k, ref), hv_front = 0.5 * span * span * 0.99;
    printf("constrained toy x + y >= %.1f: archive %zu, f1 + f2 - %.1f mean %.2e max %.2e, "
           "f1 in [%.3f, %.3f], HV %.4f (100 front points %.4f)\n",
           need, k, need, mean, worst, f1min, f1max, hv, hv_front);
    check(feasible, "toy %.1f: every archive point feasible", need);
    check(mean <= 0.02 * span && worst <= 0.1 * span,
          "toy %.1f: archive near the front (mean %.3g, max %.3g)", need, mean, worst);
    check(f1min <= need - 1 + 0.05 * span && f1max >= 1 - 0.05 * span,
          "toy %.1f: archive spans the front", need);
    check_rel(hv, hv_front, 0.05, "toy: HV within 5% of 100 front points");
    check(archive_nondominated(o), "toy %.1f: archive non-dominated", need);
    qc_moqpso_free(o);
}

/* --- contracts ------------------------------------------------------------- */

static void test_params(void)
{
    problem pr = make_zdt(QC_PROBLEM_ZDT1, 30);
    qc_moqpso_spec good = default_spec();
    qc_moqpso *o = (qc_moqpso *)&o;
    qc_error err;
    qc_moqpso_params p;

#define EXPECT_INVALID(setup, want_path)                                                           \
    do {                                                                                           \
        p = make_params(&pr, good, 0);                                                             \
        setup;                                                                                     \
        int rc_ = qc_moqpso_create(&p, 1, &o, &err);                                               \
        check(rc_ == QC_EINVAL && o == NULL && strcmp(err.path, want_path) == 0,                   \
              "invalid " #setup " -> QC_EINVAL at '%s' (got %d at '%s': %s)", want_path, rc_,      \
              rc_ ? err.path : "", rc_ ? err.message : "");                                        \
        if (rc_ == QC_OK)                                                                          \
            qc_moqpso_free(o);                                                                     \
    } while (0)

    EXPECT_INVALID(p.spec.particles = 0, "/robust/particles");
    EXPECT_INVALID(p.spec.particles = QC_MAX_PARTICLES + 1, "/robust/particles");
    EXPECT_INVALID(p.spec.archive = 0, "/robust/archive");
    EXPECT_INVALID(p.spec.archive = QC_MAX_ARCHIVE + 1, "/robust/archive");
    EXPECT_INVALID(p.spec.budget = 39, "/robust/budget");
    EXPECT_INVALID((p.spec.budget = 599, p.cost = 15), "/robust/budget");
    EXPECT_INVALID(p.spec.budget = QC_MAX_BUDGET + 1L, "/robust/budget");
    EXPECT_INVALID(p.spec.beta_min = 1.5, "/robust/beta_max");
    EXPECT_INVALID(p.spec.beta_min = -0.1, "/robust/beta_min");
    EXPECT_INVALID(p.spec.guide_perc = 1.5, "/robust/guide_perc");
    EXPECT_INVALID(p.spec.guide_prox = -0.1, "/robust/guide_prox");
    EXPECT_INVALID(p.spec.extreme_guide = NAN, "/robust/extreme_guide");
    EXPECT_INVALID((p.spec.extreme_guide = 0.6, p.spec.guide_prox = 0.5), "/robust/guide_prox");
    EXPECT_INVALID(p.spec.mutation = 1.01, "/robust/mutation");
    EXPECT_INVALID(p.spec.cluster_tol = -1, "/robust/cluster_tol");
    EXPECT_INVALID(p.dim = 0, "/dimensions");
    EXPECT_INVALID(p.dim = QC_MAX_DIMENSIONS + 1, "/dimensions");
    EXPECT_INVALID(p.lo = NULL, "/bounds");
    double lo2[30], hi2[30];
    memcpy(lo2, pr.lo, sizeof lo2);
    memcpy(hi2, pr.hi, sizeof hi2);
    lo2[3] = hi2[3];
    EXPECT_INVALID(p.lo = lo2, "/bounds");
    EXPECT_INVALID(p.cost = 0, "");
    EXPECT_INVALID(p.naux = 9, "");
#undef EXPECT_INVALID

    /* Edge values that are fine: zero fractions, a one-point archive, one particle. */
    p = make_params(&pr, good, 0);
    p.spec.guide_perc = p.spec.guide_prox = p.spec.extreme_guide = p.spec.mutation = 0;
    p.spec.archive = 1;
    p.spec.particles = 1;
    p.spec.budget = 50;
    int rc = qc_moqpso_create(&p, 1, &o, &err);
    check(rc == QC_OK, "edge parameters accepted");
    if (rc == QC_OK) {
        rc = drive(o, &pr, 0, -1);
        check(rc == QC_OK && qc_moqpso_archive_size(o) == 1 && qc_moqpso_iteration(o) == 50,
              "one particle, archive of one: runs 50 evaluations");
        qc_moqpso_free(o);
    }
    qc_moqpso_free(NULL);
}

static void test_budget(void)
{
    problem pr = make_zdt(QC_PROBLEM_ZDT1, 4);
    qc_moqpso_spec spec = default_spec(); /* 40 particles, budget 200460 */
    qc_moqpso_params p = make_params(&pr, spec, 0);
    p.cost = 15; /* 600 simulations per swarm: 334 evaluations, 200400 simulations */
    qc_moqpso *o;
    if (qc_moqpso_create(&p, 3, &o, NULL) != QC_OK) {
        check(0, "budget create");
        return;
    }
    check(qc_moqpso_budget_used_max(o) == 200400, "budget_used_max = 334 x 600 (%ld)",
          qc_moqpso_budget_used_max(o));
    size_t n;
    check(qc_moqpso_ask(o, &n) != NULL && n == 40, "the initial swarm is the first ask");
    long tells = 0;
    int rc = QC_CONTINUE, mono = 1;
    static double f[80], viol[40];
    while (rc == QC_CONTINUE) {
        const double *x = qc_moqpso_ask(o, &n);
        evaluate(&pr, x, n, f, viol, NULL, 0);
        long before = qc_moqpso_simulations(o);
        rc = qc_moqpso_tell(o, f, viol, NULL, NULL);
        tells++;
        mono = mono && qc_moqpso_simulations(o) == before + 600;
    }
    check(rc == QC_OK && tells == 334 && qc_moqpso_iteration(o) == 334,
          "334 swarm evaluations (%ld)", tells);
    check(mono && qc_moqpso_simulations(o) == 200400, "600 simulations per evaluation");
    check(qc_moqpso_ask(o, &n) == NULL && n == 0, "nothing asked once done");
    check(qc_moqpso_tell(o, f, viol, NULL, NULL) == QC_EINVAL, "tell after done refused");
    /* Positions always inside the bounds. */
    const double *ax = qc_moqpso_archive_x(o);
    int inside = 1;
    for (size_t i = 0; i < qc_moqpso_archive_size(o) * 4; i++)
        inside = inside && ax[i] >= pr.lo[i % 4] && ax[i] <= pr.hi[i % 4];
    check(inside, "archive positions inside the bounds");
    qc_moqpso_free(o);
}

/* Byte-identical archives (x, f, viol, aux). */
static int same_archive(const qc_moqpso *a, const qc_moqpso *b, int dim, int naux)
{
    size_t k = qc_moqpso_archive_size(a);
    if (k != qc_moqpso_archive_size(b))
        return 0;
    return memcmp(qc_moqpso_archive_x(a), qc_moqpso_archive_x(b), k * dim * sizeof(double)) == 0 &&
           memcmp(qc_moqpso_archive_f(a), qc_moqpso_archive_f(b), k * 2 * sizeof(double)) == 0 &&
           memcmp(qc_moqpso_archive_viol(a), qc_moqpso_archive_viol(b), k * sizeof(double)) == 0 &&
           (naux == 0 || memcmp(qc_moqpso_archive_aux(a), qc_moqpso_archive_aux(b),
                                k * naux * sizeof(double)) == 0);
}

static void test_determinism_and_checkpoints(int variant)
{
    const int naux = 2;
    problem pr = make_toy(1.9); /* starts infeasible: exercises violations too */
    qc_moqpso_spec spec = default_spec();
    spec.budget = 4000; /* 100 evaluations */
    spec.archive = 30;  /* the cap is active */
    qc_moqpso_params p = make_params(&pr, spec, naux);
    p.variant = variant;
    printf("checkpoints, variant %d\n", variant);
    qc_moqpso *ref, *again, *other;
    qc_moqpso_create(&p, 42, &ref, NULL);
    qc_moqpso_create(&p, 42, &again, NULL);
    qc_moqpso_create(&p, 43, &other, NULL);
    drive(ref, &pr, naux, -1);
    drive(again, &pr, naux, -1);
    drive(other, &pr, naux, -1);
    check(same_archive(ref, again, pr.dim, naux), "same seed twice: identical archives");
    check(!same_archive(ref, other, pr.dim, naux), "another seed: another archive");
    check(qc_moqpso_archive_size(ref) <= 30, "archive capped at 30");
    /* aux travelled with its point */
    const double *ax = qc_moqpso_archive_x(ref), *aa = qc_moqpso_archive_aux(ref);
    int aux_ok = 1;
    for (size_t i = 0; i < qc_moqpso_archive_size(ref); i++)
        for (int a = 0; a < naux; a++)
            aux_ok = aux_ok && aa[i * naux + a] == ax[i * 4] * (a + 1) + ax[i * 4 + 3];
    check(aux_ok, "aux values stay with their archive point");

    const long stops[5] = {0, 1, 2, 37, 99};
    for (int s = 0; s < 5; s++) {
        qc_moqpso *o;
        qc_moqpso_create(&p, 42, &o, NULL);
        drive(o, &pr, naux, stops[s]);
        qc_buf b;
        qc_buf_init(&b);
        check(qc_moqpso_save(o, &b) == QC_OK, "save at %ld", stops[s]);
        qc_moqpso_free(o);
        qc_buf_put_u64(&b, 0xABCDu); /* trailing bytes belong to the caller */

        qc_reader r;
        qc_error err;
        qc_reader_init(&r, b.data, b.len);
        int rc = qc_moqpso_load(&p, &r, &o, &err);
        check(rc == QC_OK, "load at %ld: %s", stops[s], rc ? err.message : "ok");
        if (rc == QC_OK) {
            check(r.len - r.pos == 8, "load consumed exactly its bytes");
            check(qc_moqpso_iteration(o) == stops[s], "resumed at iteration %ld", stops[s]);
            drive(o, &pr, naux, -1);
            check(same_archive(ref, o, pr.dim, naux) &&
                      qc_moqpso_simulations(o) == qc_moqpso_simulations(ref),
                  "interrupted at %ld and resumed: identical archive", stops[s]);
            qc_moqpso_free(o);
        }

        /* Truncations. */
        const size_t cuts[4] = {0, 7, b.len / 2, b.len - 9};
        for (int c = 0; c < 4; c++) {
            qc_reader_init(&r, b.data, cuts[c]);
            o = (qc_moqpso *)&o;
            rc = qc_moqpso_load(&p, &r, &o, &err);
            check(rc == QC_EFORMAT && o == NULL, "truncated to %zu bytes -> QC_EFORMAT (%d)",
                  cuts[c], rc);
        }
        /* Mismatched parameters. */
        qc_moqpso_params q = p;
        q.spec.mutation = 0.13;
        qc_reader_init(&r, b.data, b.len);
        rc = qc_moqpso_load(&q, &r, &o, &err);
        check(rc == QC_EFORMAT && o == NULL, "other mutation -> QC_EFORMAT");
        q = p;
        double hi2[4] = {1, 1, 1, 2};
        q.hi = hi2;
        qc_reader_init(&r, b.data, b.len);
        rc = qc_moqpso_load(&q, &r, &o, &err);
        check(rc == QC_EFORMAT && o == NULL, "other bounds -> QC_EFORMAT");
        q = p;
        q.cost = 2;
        q.spec.budget = 8000;
        qc_reader_init(&r, b.data, b.len);
        rc = qc_moqpso_load(&q, &r, &o, &err);
        check(rc == QC_EFORMAT && o == NULL, "other cost -> QC_EFORMAT");
        q = p;
        q.variant = variant == QC_MOQPSO_PAPER ? QC_MOQPSO_IMPROVED : QC_MOQPSO_PAPER;
        qc_reader_init(&r, b.data, b.len);
        rc = qc_moqpso_load(&q, &r, &o, &err);
        check(rc == QC_EFORMAT && o == NULL, "other variant -> QC_EFORMAT");
        /* Corruption of the magic. */
        b.data[0] ^= 1;
        qc_reader_init(&r, b.data, b.len);
        rc = qc_moqpso_load(&p, &r, &o, &err);
        check(rc == QC_EFORMAT && o == NULL, "bad magic -> QC_EFORMAT");
        qc_buf_free(&b);
    }
    qc_moqpso_free(ref);
    qc_moqpso_free(again);
    qc_moqpso_free(other);
}

/* A refused tell changes nothing: the run continues as if it never happened. */
static void test_refused_tell(void)
{
    problem pr = make_zdt(QC_PROBLEM_ZDT2, 6);
    qc_moqpso_spec spec = default_spec();
    spec.budget = 2000;
    qc_moqpso_params p = make_params(&pr, spec, 0);
    qc_moqpso *ref, *o;
    qc_moqpso_create(&p, 9, &ref, NULL);
    qc_moqpso_create(&p, 9, &o, NULL);
    drive(ref, &pr, 0, -1);
    drive(o, &pr, 0, 10);
    static double f[80], viol[40];
    size_t n;
    const double *x = qc_moqpso_ask(o, &n);
    evaluate(&pr, x, n, f, viol, NULL, 0);
    qc_error err;
    double keep = f[17];
    f[17] = NAN;
    check(qc_moqpso_tell(o, f, viol, NULL, &err) == QC_ENUMERIC, "NaN objective -> QC_ENUMERIC");
    f[17] = keep;
    viol[3] = -1;
    check(qc_moqpso_tell(o, f, viol, NULL, &err) == QC_EINVAL, "negative violation -> QC_EINVAL");
    viol[3] = INFINITY;
    check(qc_moqpso_tell(o, f, viol, NULL, &err) == QC_ENUMERIC,
          "infinite violation -> QC_ENUMERIC");
    viol[3] = 0;
    check(qc_moqpso_iteration(o) == 10, "refused tells do not count");
    drive(o, &pr, 0, -1);
    check(same_archive(ref, o, pr.dim, 0), "after refused tells the run is unchanged");
    qc_moqpso_free(ref);
    qc_moqpso_free(o);
}

/* Variant 2: the ask stays n = particles, every asked position (scouts
 * included) is inside the bounds, and the run is not variant 0's. ZDT4's
 * [-5, 5] bounds and x1 in [0, 1] get mutations pushed against them. */
static void test_improved(void)
{
    problem pr = make_zdt(QC_PROBLEM_ZDT4, 10);
    qc_moqpso_spec spec = default_spec();
    spec.budget = 8000; /* 200 evaluations */
    qc_moqpso_params p = make_params(&pr, spec, 0);
    qc_moqpso *o0, *o2;
    qc_moqpso_create(&p, 7, &o0, NULL);
    p.variant = QC_MOQPSO_IMPROVED;
    int rc = qc_moqpso_create(&p, 7, &o2, NULL);
    check(rc == QC_OK, "variant 2 create");
    if (rc)
        return;
    size_t n0, n2;
    const double *x0 = qc_moqpso_ask(o0, &n0), *x2 = qc_moqpso_ask(o2, &n2);
    check(n0 == 40 && n2 == 40 && memcmp(x0, x2, 40 * 10 * sizeof(double)) == 0,
          "both variants draw the same initial swarm of 40");
    static double f[80], viol[40];
    int inside = 1, sizes = 1;
    rc = QC_CONTINUE;
    while (rc == QC_CONTINUE) {
        x2 = qc_moqpso_ask(o2, &n2);
        sizes = sizes && n2 == 40;
        for (size_t i = 0; i < n2 * 10; i++)
            inside = inside && x2[i] >= pr.lo[i % 10] && x2[i] <= pr.hi[i % 10];
        evaluate(&pr, x2, n2, f, viol, NULL, 0);
        rc = qc_moqpso_tell(o2, f, viol, NULL, NULL);
    }
    drive(o0, &pr, 0, -1);
    check(rc == QC_OK && qc_moqpso_simulations(o2) == 8000 && qc_moqpso_iteration(o2) == 200,
          "variant 2 spends the budget as variant 0 (%ld simulations)", qc_moqpso_simulations(o2));
    check(sizes, "variant 2 asks 40 positions every time");
    check(inside, "variant 2: every asked position inside the bounds");
    check(archive_nondominated(o2), "variant 2 archive non-dominated");
    check(!same_archive(o0, o2, 10, 0), "variant 2 is not variant 0");
    qc_moqpso_free(o0);
    qc_moqpso_free(o2);

    /* One particle: no room for a scout, the swarm is that particle. */
    p = make_params(&pr, spec, 0);
    p.variant = QC_MOQPSO_IMPROVED;
    p.spec.particles = 1;
    p.spec.archive = 1;
    p.spec.budget = 50;
    rc = qc_moqpso_create(&p, 1, &o2, NULL);
    check(rc == QC_OK && drive(o2, &pr, 0, -1) == QC_OK && qc_moqpso_iteration(o2) == 50,
          "variant 2 with one particle runs 50 evaluations");
    qc_moqpso_free(o2);
}

int main(void)
{
    test_params();
    test_budget();
    test_refused_tell();
    test_determinism_and_checkpoints(QC_MOQPSO_PAPER);
    test_determinism_and_checkpoints(QC_MOQPSO_IMPROVED);
    test_improved();
    test_constrained(1.0);
    test_constrained(1.9);
    test_zdt(QC_PROBLEM_ZDT1, 30, QC_MOQPSO_PAPER, 0.65, 0.01);
    test_zdt(QC_PROBLEM_ZDT2, 30, QC_MOQPSO_PAPER, 0.32, 0);
    test_zdt(QC_PROBLEM_ZDT3, 30, QC_MOQPSO_PAPER, 1.03, 0);
    test_zdt(QC_PROBLEM_ZDT6, 10, QC_MOQPSO_PAPER, 0.31, 0);
    /* ZDT4 is only reported: its 21^9 local fronts trap PSO-type swarms
     * (the reason SMPSO exists, ANCHORS.md 1.3); this one stalls on a local
     * front, and no threshold would say anything useful. */
    test_zdt(QC_PROBLEM_ZDT4, 10, QC_MOQPSO_PAPER, 0, 0);
    /* Variant 2 at the bar (medians; bench/moqpso_zdt prints more). */
    test_zdt(QC_PROBLEM_ZDT1, 30, QC_MOQPSO_IMPROVED, 0.6594, 0);
    test_zdt(QC_PROBLEM_ZDT2, 30, QC_MOQPSO_IMPROVED, 0.3280, 0);
    test_zdt(QC_PROBLEM_ZDT3, 30, QC_MOQPSO_IMPROVED, 1.0400, 0);
    test_zdt(QC_PROBLEM_ZDT4, 10, QC_MOQPSO_IMPROVED, 0.650, 0);
    test_zdt(QC_PROBLEM_ZDT6, 10, QC_MOQPSO_IMPROVED, 0.3153, 0);
    return check_summary("moqpso");
}
