/*
 * test_nsga2.c - NSGA-II (core/nsga2.c): the non-dominated sort, crowding
 * distance and constrained tournament against small cases worked out by hand
 * (below each case), SBX and polynomial mutation stay within the bounds, a
 * checkpoint after every generation of a small ZDT1 run resumes to the
 * identical archive (memcmp), a refused tell changes nothing, the budget is
 * never exceeded, and the pipeline's results do not depend on the thread
 * count with robust.algorithm = nsga2.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "job.h"
#include "mutation.h"
#include "nsga2.h"
#include "pipeline.h"
#include "pool.h"
#include "qctest.h"
#include "rng.h"
#include "zdt.h"

/* --- hand-worked cases ------------------------------------------------------ */

/* Eight points, minimisation, violations in v:
 *
 *   A (1,5)  B (2,3)  C (4,1)   feasible, none dominates another   -> rank 0
 *   D (3,4)  dominated by B only (2<3, 3<4); A has 5>4, C has 4>3   -> rank 1
 *   F (4,2)  dominated by C only (4=4, 1<2); B has 3>2              -> rank 1
 *   E (5,5)  dominated by A (1<5, 5=5), B, C, D, F; D is rank 1     -> rank 2
 *   H (0,0) viol 0.2: infeasible, so every feasible point beats it  -> rank 3
 *   G (0,0) viol 0.5: every feasible point and H (less violation)   -> rank 4
 *
 * Five fronts. Crowding (objectives normalised by the front's range):
 *   front 0: A and C are the extremes -> INFINITY; B: f1 neighbours A (1) and
 *            C (4), (4-1)/(4-1) = 1; f2 neighbours C (1) and A (5),
 *            (5-1)/(5-1) = 1; B = 2.
 *   front 1: two points (D, F) -> both INFINITY; fronts 2, 3, 4: one point
 *            each -> INFINITY. */
static void test_sort_and_crowding(void)
{
    enum { A, B, C, D, E, F, G, H, M };
    const double f[2 * M] = {1, 5, 2, 3, 4, 1, 3, 4, 5, 5, 4, 2, 0, 0, 0, 0};
    const double v[M] = {0, 0, 0, 0, 0, 0, 0.5, 0.2};
    const int want[M] = {0, 0, 0, 1, 2, 1, 4, 3};
    int rank[M];
    double crowd[M];
    int fronts = qc_nsga2_rank(f, v, M, rank);
    check(fronts == 5, "sort: 5 fronts (got %d)", fronts);
    int same = 1;
    for (int i = 0; i < M; i++)
        same &= rank[i] == want[i];
    check(same, "sort: ranks A..H = 0 0 0 1 2 1 4 3 (got %d %d %d %d %d %d %d %d)", rank[0],
          rank[1], rank[2], rank[3], rank[4], rank[5], rank[6], rank[7]);
    check(qc_nsga2_crowding(f, rank, M, crowd) == 0, "crowding runs");
    check(isinf(crowd[A]) && isinf(crowd[C]), "crowding: the extremes of front 0 are infinite");
    check_abs(crowd[B], 2.0, 1e-15, "crowding of B = 1 + 1");
    int inf = 1;
    for (int i = D; i < M; i++)
        inf &= i == B || isinf(crowd[i]);
    check(inf, "crowding: fronts of one or two points are infinite");

    /* A front of four: P1 (0,4), P2 (1,2), P3 (3,1), P4 (4,0); both ranges 4.
     *   P2: f1 neighbours 0 and 3 -> 3/4; f2 neighbours 1 (P3) and 4 (P1) -> 3/4;
     *       1.5.
     *   P3: f1 neighbours 1 and 4 -> 3/4; f2 neighbours 0 (P4) and 2 (P2) -> 2/4;
     *       1.25.
     * P1 and P4 are the extremes. */
    const double g[8] = {0, 4, 1, 2, 3, 1, 4, 0}, gv[4] = {0, 0, 0, 0};
    int gr[4];
    double gc[4];
    check(qc_nsga2_rank(g, gv, 4, gr) == 1 && gr[0] == 0 && gr[3] == 0,
          "a front of four: one front");
    qc_nsga2_crowding(g, gr, 4, gc);
    check_abs(gc[1], 1.5, 1e-15, "crowding of P2");
    check_abs(gc[2], 1.25, 1e-15, "crowding of P3");
    check(isinf(gc[0]) && isinf(gc[3]), "crowding: P1 and P4 infinite");

    /* Duplicates do not dominate each other: two equal points share rank 0. */
    const double d[4] = {1, 1, 1, 1}, dv[2] = {0, 0};
    int dr[2];
    check(qc_nsga2_rank(d, dv, 2, dr) == 1 && dr[0] == 0 && dr[1] == 0, "equal points: one front");
}

/* Six contestants:
 *   slot  viol  rank  crowd
 *    0    0     0     1
 *    1    0     1     9
 *    2    0.3   5     0
 *    3    0.1   7     0
 *    4    0     0     2
 *    5    0     0     2
 * (0,2): 0 is feasible, 2 is not -> 0 (whatever the ranks).
 * (2,3): both infeasible, 3 violates less -> 3 (although its rank is worse).
 * (0,1): both feasible, rank 0 < 1 -> 0 (although its crowding is smaller).
 * (0,4): same rank, crowding 2 > 1 -> 4.
 * (4,5): a full tie -> one draw decides: a when it is < 0.5. */
static void test_tournament(void)
{
    const double viol[6] = {0, 0, 0.3, 0.1, 0, 0};
    const int rank[6] = {0, 1, 5, 7, 0, 0};
    const double crowd[6] = {1, 9, 0, 0, 2, 2};
    qc_rng r, r0;
    qc_rng_seed(&r, 7);
    r0 = r;
    check(qc_nsga2_tournament(0, 2, viol, rank, crowd, &r) == 0 &&
              qc_nsga2_tournament(2, 0, viol, rank, crowd, &r) == 0,
          "tournament: feasible beats infeasible");
    check(qc_nsga2_tournament(2, 3, viol, rank, crowd, &r) == 3 &&
              qc_nsga2_tournament(3, 2, viol, rank, crowd, &r) == 3,
          "tournament: the smaller violation wins among infeasible");
    check(qc_nsga2_tournament(0, 1, viol, rank, crowd, &r) == 0 &&
              qc_nsga2_tournament(1, 0, viol, rank, crowd, &r) == 0,
          "tournament: then the lower rank");
    check(qc_nsga2_tournament(0, 4, viol, rank, crowd, &r) == 4 &&
              qc_nsga2_tournament(4, 0, viol, rank, crowd, &r) == 4,
          "tournament: then the larger crowding distance");
    check(memcmp(&r, &r0, sizeof r) == 0, "tournament: no draw unless there is a full tie");
    qc_rng peek = r;
    size_t want = qc_rng_uniform(&peek) < 0.5 ? 4 : 5;
    size_t got = qc_nsga2_tournament(4, 5, viol, rank, crowd, &r);
    check(got == want && memcmp(&r, &peek, sizeof r) == 0,
          "tournament: a full tie takes exactly one draw (%zu)", got);
}

static void test_operators_in_bounds(void)
{
    enum { DIM = 6 };
    const double lo[DIM] = {0, -5, -5, 1e-3, 10, -1}, hi[DIM] = {1, 5, 5, 2e-3, 1e6, 1};
    qc_rng r;
    qc_rng_seed(&r, 99);
    int inside = 1, moved = 0;
    const double etas[3] = {0, 1, 20};
    for (int t = 0; t < 20000; t++) {
        double p1[DIM], p2[DIM], c1[DIM], c2[DIM];
        for (int d = 0; d < DIM; d++) {
            /* Parents sometimes sit on a bound (ZDT's optima do). */
            double u1 = qc_rng_uniform(&r), u2 = qc_rng_uniform(&r);
            p1[d] = t % 5 == 0 ? lo[d] : t % 7 == 0 ? hi[d] : lo[d] + u1 * (hi[d] - lo[d]);
            p2[d] = lo[d] + u2 * (hi[d] - lo[d]);
        }
        double eta = etas[t % 3];
        qc_nsga2_sbx(p1, p2, lo, hi, DIM, eta, 0.9, &r, c1, c2);
        for (int d = 0; d < DIM; d++) {
            inside &= c1[d] >= lo[d] && c1[d] <= hi[d] && c2[d] >= lo[d] && c2[d] <= hi[d];
            moved |= c1[d] != p1[d] && c1[d] != p2[d];
        }
        qc_nsga2_mutate(c1, lo, hi, DIM, eta, 1.0, &r);
        qc_nsga2_mutate(c2, lo, hi, DIM, eta, 0.5, &r);
        for (int d = 0; d < DIM; d++)
            inside &= c1[d] >= lo[d] && c1[d] <= hi[d] && c2[d] >= lo[d] && c2[d] <= hi[d];
    }
    check(inside, "SBX and polynomial mutation keep 20000 children within the bounds");
    check(moved, "SBX makes new values");

    double p1[DIM], p2[DIM], c1[DIM], c2[DIM], m[DIM];
    for (int d = 0; d < DIM; d++) {
        p1[d] = lo[d] + 0.25 * (hi[d] - lo[d]);
        p2[d] = lo[d] + 0.75 * (hi[d] - lo[d]);
        m[d] = p1[d];
    }
    qc_nsga2_sbx(p1, p2, lo, hi, DIM, 20, 0.0, &r, c1, c2);
    check(memcmp(c1, p1, sizeof c1) == 0 && memcmp(c2, p2, sizeof c2) == 0,
          "SBX with p_c = 0 copies the parents");
    qc_nsga2_mutate(m, lo, hi, DIM, 20, 0.0, &r);
    check(memcmp(m, p1, sizeof m) == 0, "mutation with p_m = 0 changes nothing");
}

/* qc_mutation_poly against its closed form at the points where it is exact:
 * u = 1/2 leaves y where it is (dq = 0); u = 0 gives dq = -(y - lo)/w, so
 * exactly lo; u -> 1 gives hi; between, it is monotone in u. And one value
 * worked by hand: y = 0.5 on [0, 1], eta = 1, u = 1/4: (1/2 + 1/2 * 1/4)^(1/2)
 * - 1 = sqrt(5/8) - 1, so y + dq = sqrt(5/8) - 1/2. */
static void test_polynomial_mutation(void)
{
    check(qc_mutation_poly(0.3, -1.0, 2.0, 20.0, 0.5) == 0.3, "u = 1/2: no move");
    check(qc_mutation_poly(0.3, -1.0, 2.0, 20.0, 0.0) == -1.0, "u = 0: the lower bound");
    /* u = 1 - e: z = hi - w t (2e / t^21) / 21 to first order (w = 3,
     * t = 1 - 1.7/3 = 0.433): about 5e-9 for e = 1e-15. */
    check(fabs(qc_mutation_poly(0.3, -1.0, 2.0, 20.0, 1.0 - 1e-15) - 2.0) < 1e-8,
          "u -> 1: the upper bound");
    double prev = -INFINITY;
    int monotone = 1;
    for (int i = 0; i <= 1000; i++) {
        double z = qc_mutation_poly(0.3, -1.0, 2.0, 15.0, i / 1000.0 * (1.0 - 1e-12));
        monotone &= z >= prev;
        prev = z;
    }
    check(monotone, "monotone in u");
    check(fabs(qc_mutation_poly(0.5, 0.0, 1.0, 1.0, 0.25) - (sqrt(5.0 / 8.0) - 0.5)) < 1e-15,
          "eta 1, u 1/4 at the middle: sqrt(5/8) - 1/2");
}

/* --- a ZDT1 run ----------------------------------------------------------------- */

enum { ZDIM = 10, NAUX = 2 };

static qc_nsga2_params zdt_params(double *lo, double *hi, int pop, long budget)
{
    qc_zdt_bounds(QC_PROBLEM_ZDT1, ZDIM, lo, hi);
    qc_nsga2_params p = qc_nsga2_deb(ZDIM, lo, hi);
    p.population = pop;
    p.budget = budget;
    p.naux = NAUX;
    return p;
}

/* Evaluate ZDT1, with a made-up violation (x2 > 0.9 is infeasible) so the
 * constraint paths run, and aux = (x0 + x1, x3). */
static void zdt_eval(const double *x, size_t n, double *f, double *v, double *aux)
{
    for (size_t i = 0; i < n; i++) {
        const double *xi = x + i * ZDIM;
        qc_zdt_eval(QC_PROBLEM_ZDT1, ZDIM, xi, f + 2 * i);
        v[i] = xi[2] > 0.9 ? xi[2] - 0.9 : 0.0;
        aux[NAUX * i] = xi[0] + xi[1];
        aux[NAUX * i + 1] = xi[3];
    }
}

/* Tell until done or `stop` generations were told; returns the last rc. */
static int drive(qc_nsga2 *o, long stop)
{
    double f[2 * 64], v[64], aux[NAUX * 64];
    qc_error err;
    int rc = QC_CONTINUE;
    while (rc == QC_CONTINUE && qc_nsga2_iteration(o) < stop) {
        size_t n;
        const double *x = qc_nsga2_ask(o, &n);
        if (n == 0)
            return QC_OK; /* finished (a checkpoint of a finished run) */
        zdt_eval(x, n, f, v, aux);
        rc = qc_nsga2_tell(o, f, v, aux, &err);
    }
    return rc;
}

static int same_archive(const qc_nsga2 *a, const qc_nsga2 *b)
{
    size_t k = qc_nsga2_archive_size(a);
    return k == qc_nsga2_archive_size(b) &&
           memcmp(qc_nsga2_archive_x(a), qc_nsga2_archive_x(b), k * ZDIM * sizeof(double)) == 0 &&
           memcmp(qc_nsga2_archive_f(a), qc_nsga2_archive_f(b), k * 2 * sizeof(double)) == 0 &&
           memcmp(qc_nsga2_archive_viol(a), qc_nsga2_archive_viol(b), k * sizeof(double)) == 0 &&
           memcmp(qc_nsga2_archive_aux(a), qc_nsga2_archive_aux(b), k * NAUX * sizeof(double)) == 0;
}

static void test_zdt_run_and_checkpoints(void)
{
    enum { POP = 21 }; /* odd: the last pair's second child is dropped */
    const long budget = POP * 30 + 7;
    double lo[ZDIM], hi[ZDIM];
    qc_nsga2_params p = zdt_params(lo, hi, POP, budget);
    qc_nsga2 *ref, *o;
    qc_error err;
    check(qc_nsga2_create(&p, 1234, &ref, &err) == QC_OK, "create");
    int rc = drive(ref, 1000);
    check(rc == QC_OK && qc_nsga2_iteration(ref) == 30, "30 generations (%ld)",
          qc_nsga2_iteration(ref));
    check(qc_nsga2_simulations(ref) == POP * 30 && qc_nsga2_simulations(ref) <= budget &&
              qc_nsga2_budget_used_max(ref) == POP * 30,
          "the budget: %ld of %ld simulations", qc_nsga2_simulations(ref), budget);
    size_t n;
    check(qc_nsga2_ask(ref, &n) == NULL && n == 0, "nothing asked once finished");
    double f[2 * POP] = {0}, v[POP] = {0}, aux[NAUX * POP] = {0};
    check(qc_nsga2_tell(ref, f, v, aux, &err) == QC_EINVAL, "a tell after the end is refused");

    /* The archive: feasible, mutually non-dominated, no duplicates, aux
     * travels with x, and x within the bounds. */
    size_t k = qc_nsga2_archive_size(ref);
    const double *ax = qc_nsga2_archive_x(ref), *af = qc_nsga2_archive_f(ref);
    const double *av = qc_nsga2_archive_viol(ref), *aa = qc_nsga2_archive_aux(ref);
    int ok = k > 1 && k <= POP;
    for (size_t i = 0; i < k; i++) {
        ok &= av[i] == 0 && aa[NAUX * i] == ax[i * ZDIM] + ax[i * ZDIM + 1] &&
              aa[NAUX * i + 1] == ax[i * ZDIM + 3];
        for (size_t j = 0; j < k; j++)
            ok &= i == j || (!(af[2 * i] <= af[2 * j] && af[2 * i + 1] <= af[2 * j + 1]));
        for (int d = 0; d < ZDIM; d++)
            ok &= ax[i * ZDIM + d] >= lo[d] && ax[i * ZDIM + d] <= hi[d];
    }
    check(ok, "the archive (%zu points) is feasible, non-dominated, distinct, aux with x", k);

    /* Checkpoint after every generation (0 = before the first tell). */
    int all_same = 1, all_loaded = 1;
    for (long g = 0; g <= 30; g++) {
        qc_nsga2_create(&p, 1234, &o, &err);
        drive(o, g);
        qc_buf b;
        qc_buf_init(&b);
        qc_nsga2_save(o, &b);
        qc_nsga2_free(o);
        qc_reader r;
        qc_reader_init(&r, b.data, b.len);
        qc_nsga2 *q = NULL;
        if (qc_nsga2_load(&p, &r, &q, &err) != QC_OK) {
            all_loaded = 0;
            printf("generation %ld: %s\n", g, err.message);
        } else {
            rc = drive(q, 1000);
            all_same &= rc == QC_OK && same_archive(q, ref) &&
                        qc_nsga2_simulations(q) == qc_nsga2_simulations(ref);
            qc_nsga2_free(q);
        }
        if (g == 5) {
            /* Another population, or a truncated blob, is refused. */
            qc_nsga2_params other = p;
            other.population = POP + 1;
            qc_reader_init(&r, b.data, b.len);
            check(qc_nsga2_load(&other, &r, &q, &err) == QC_EFORMAT && q == NULL,
                  "a checkpoint of other params is refused");
            qc_reader_init(&r, b.data, b.len - 9);
            check(qc_nsga2_load(&p, &r, &q, &err) == QC_EFORMAT && q == NULL,
                  "a truncated checkpoint is refused");
        }
        qc_buf_free(&b);
    }
    check(all_loaded, "every checkpoint loads");
    check(all_same, "resumed after every generation: the identical archive (memcmp)");

    /* A refused tell (a NaN) leaves the state as it was: same bytes. */
    qc_nsga2_create(&p, 1234, &o, &err);
    drive(o, 3);
    qc_buf b1, b2;
    qc_buf_init(&b1);
    qc_buf_init(&b2);
    qc_nsga2_save(o, &b1);
    const double *x = qc_nsga2_ask(o, &n);
    zdt_eval(x, n, f, v, aux);
    f[7] = NAN;
    check(qc_nsga2_tell(o, f, v, aux, &err) == QC_ENUMERIC, "a NaN objective: QC_ENUMERIC");
    v[3] = -1;
    f[7] = 0;
    check(qc_nsga2_tell(o, f, v, aux, &err) == QC_EINVAL, "a negative violation: QC_EINVAL");
    qc_nsga2_save(o, &b2);
    check(b1.len == b2.len && memcmp(b1.data, b2.data, b1.len) == 0,
          "a refused tell changes nothing");
    qc_buf_free(&b1);
    qc_buf_free(&b2);
    qc_nsga2_free(o);

    /* Bad parameters. */
    qc_nsga2_params bad = p;
    bad.budget = POP - 1;
    check(qc_nsga2_create(&bad, 1, &o, &err) == QC_EINVAL && o == NULL,
          "a budget below one generation is refused");
    bad = p;
    bad.population = 1;
    check(qc_nsga2_create(&bad, 1, &o, &err) == QC_EINVAL &&
              strcmp(err.path, "/robust/particles") == 0,
          "a population of 1 is refused at /robust/particles");
    qc_nsga2_free(NULL);
    qc_nsga2_free(ref);
}

/* --- through the pipeline ------------------------------------------------------- */

static int run(const qc_job *job, int threads, qc_result *copy, double **front)
{
    qc_pool *pool = qc_pool_create(threads);
    qc_exec ex = qc_pool_exec(pool, NULL, NULL);
    qc_pipeline *p;
    qc_error err;
    int rc = qc_pipeline_create(job, &ex, &p, &err);
    while (rc == QC_OK || rc == QC_CONTINUE) {
        rc = qc_pipeline_step(p, &err);
        if (rc == QC_OK)
            break;
    }
    if (rc == QC_OK) {
        const qc_result *r = qc_pipeline_result(p);
        *copy = *r;
        size_t len = r->npareto * ((size_t)r->dim + 2 + 1 + 2);
        *front = malloc(len * sizeof(double));
        memcpy(*front, r->pareto_x, r->npareto * (size_t)r->dim * sizeof(double));
        memcpy(*front + r->npareto * r->dim, r->pareto_f, r->npareto * 2 * sizeof(double));
        memcpy(*front + r->npareto * (r->dim + 2), r->pareto_viol, r->npareto * sizeof(double));
        memcpy(*front + r->npareto * (r->dim + 3), r->pareto_ws, r->npareto * 2 * sizeof(double));
        qc_pipeline_free(p);
    } else {
        printf("pipeline: %s\n", err.message);
    }
    qc_pool_free(pool);
    return rc;
}

static void test_threads(void)
{
    qc_job job;
    qc_job_defaults(&job);
    job.road.duration = 1;
    job.robust.algorithm = QC_ALG_NSGA2;
    job.robust.particles = 10;
    job.robust.budget = 3000;
    job.deterministic.particles = 10;
    job.deterministic.budget = 2000;
    job.monte_carlo.samples = 1000;
    qc_result a, b;
    double *fa = NULL, *fb = NULL;
    int ra = run(&job, 1, &a, &fa), rb = run(&job, 2, &b, &fb);
    check(ra == QC_OK && rb == QC_OK, "nsga2 suspension job runs on 1 and 2 threads");
    if (ra == QC_OK && rb == QC_OK) {
        size_t len = a.npareto * ((size_t)a.dim + 5) * sizeof(double);
        check(a.npareto == b.npareto && a.npareto > 0 && memcmp(fa, fb, len) == 0,
              "1 and 2 threads: the identical front (%zu points)", a.npareto);
        int same = a.simulations == b.simulations && a.robust_index == b.robust_index;
        for (int d = 0; d < QC_NDESIGNS; d++)
            same &=
                memcmp(a.designs[d].design, b.designs[d].design, sizeof a.designs[d].design) == 0 &&
                memcmp(&a.designs[d].mc, &b.designs[d].mc, sizeof a.designs[d].mc) == 0;
        check(same, "1 and 2 threads: the identical designs and Monte Carlo statistics");
        check(a.simulations <= 3000 + 2000 + 3 * (15 + 1000) && a.npareto <= 10,
              "robust budget kept, front <= population (%zu)", a.npareto);
    }
    free(fa);
    free(fb);
    qc_job_clear(&job);
}

int main(void)
{
    test_sort_and_crowding();
    test_tournament();
    test_operators_in_bounds();
    test_polynomial_mutation();
    test_zdt_run_and_checkpoints();
    test_threads();
    return check_summary("nsga2");
}
