/*
 * test_pso.c - the constrained PSO: optima with a known answer (on a
 * constraint, Rosenbrock's valley), the constriction and turbulence rules
 * checked exactly on one-particle swarms, the stop tolerance, budget
 * accounting, parameter checks and bit-identical checkpoints.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "job.h"
#include "pso.h"

#include "qctest.h"

static qc_pso_spec default_spec(void)
{
    qc_job job;
    qc_job_defaults(&job);
    return job.deterministic;
}

typedef enum { SPHERE_CONSTRAINED, ROSENBROCK, SPHERE } problem;

static void evaluate(problem pr, int dim, const double *x, size_t n, double *f, double *viol)
{
    for (size_t i = 0; i < n; i++) {
        const double *xi = x + i * (size_t)dim;
        double s = 0;
        switch (pr) {
        case ROSENBROCK:
            s = 100.0 * (xi[1] - xi[0] * xi[0]) * (xi[1] - xi[0] * xi[0]) +
                (1.0 - xi[0]) * (1.0 - xi[0]);
            viol[i] = 0;
            break;
        case SPHERE_CONSTRAINED: /* min sum x^2 s.t. x0 >= 1: optimum (1, 0, ...), f = 1 */
        case SPHERE:
            for (int d = 0; d < dim; d++)
                s += xi[d] * xi[d];
            viol[i] = pr == SPHERE_CONSTRAINED ? fmax(0.0, 1.0 - xi[0]) : 0.0;
            break;
        }
        f[i] = s;
    }
}

static qc_pso_params make_params(int dim, const double *lo, const double *hi, qc_pso_spec spec)
{
    qc_pso_params p = {.dim = dim, .lo = lo, .hi = hi, .spec = spec, .cost = 1};
    return p;
}

static int drive(qc_pso *o, problem pr, int dim, long stop_at)
{
    static double f[QC_MAX_PARTICLES], viol[QC_MAX_PARTICLES];
    int rc = QC_CONTINUE;
    while (rc == QC_CONTINUE && qc_pso_iteration(o) != stop_at) {
        size_t n;
        const double *x = qc_pso_ask(o, &n);
        evaluate(pr, dim, x, n, f, viol);
        rc = qc_pso_tell(o, f, viol, NULL);
    }
    return rc;
}

static void test_constrained_sphere(void)
{
    enum { DIM = 5 };
    double lo[DIM], hi[DIM];
    for (int d = 0; d < DIM; d++) {
        lo[d] = -5;
        hi[d] = 5;
    }
    /* The paper's swarm (100 particles, w 0.9, c 2.01, turbulence 0.8 x 0.99^k),
     * run for its whole budget: the kicks keep it exploring for the first few
     * hundred iterations (alpha_k (ub - lb) is still 1.3 at k = 200). */
    qc_pso_spec spec = default_spec();
    spec.tol = 0;
    spec.budget = 100 * 1500;
    qc_pso_params p = make_params(DIM, lo, hi, spec);
    for (unsigned seed = 1; seed <= 3; seed++) {
        qc_pso *o;
        if (qc_pso_create(&p, seed, &o, NULL) != QC_OK) {
            check(0, "create");
            return;
        }
        int rc = drive(o, SPHERE_CONSTRAINED, DIM, -1);
        double f, v;
        const double *x = qc_pso_best(o, &f, &v);
        double others = 0;
        for (int d = 1; d < DIM; d++)
            others = fmax(others, fabs(x[d]));
        printf("constrained sphere seed %u: f %.8f x0 %.8f max|x_i>0| %.2e after %ld "
               "iterations (converged %d)\n",
               seed, f, x[0], others, qc_pso_iteration(o), qc_pso_converged(o));
        check(rc == QC_OK, "constrained sphere finished");
        check(v == 0, "best point is feasible");
        check(x[0] >= 1.0, "best point satisfies x0 >= 1 (%.17g)", x[0]);
        check_abs(x[0], 1.0, 1e-6, "x0 on the constraint");
        check_abs(f, 1.0, 1e-6, "f at the constrained optimum 1");
        check_abs(others, 0.0, 1e-3, "free coordinates near 0");
        qc_pso_free(o);
    }
}

/* The paper's settings as they stand, stop rule included: while the kicks are
 * still large (alpha_k (ub - lb) = 4.9 at k = 50 here) the best can sit still
 * for 50 iterations, and the run stops there, a few per cent above the
 * optimum. Printed for the record; only the contract is checked. */
static void test_paper_settings(void)
{
    enum { DIM = 5 };
    double lo[DIM], hi[DIM];
    for (int d = 0; d < DIM; d++) {
        lo[d] = -5;
        hi[d] = 5;
    }
    qc_pso_spec spec = default_spec();
    qc_pso_params p = make_params(DIM, lo, hi, spec);
    qc_pso *o;
    if (qc_pso_create(&p, 1, &o, NULL) != QC_OK) {
        check(0, "create");
        return;
    }
    int rc = drive(o, SPHERE_CONSTRAINED, DIM, -1);
    double f, v;
    const double *x = qc_pso_best(o, &f, &v);
    printf("constrained sphere, paper settings (tol 1e-3 over 50): f %.6f x0 %.6f, stopped "
           "after %ld of %ld iterations (converged %d)\n",
           f, x[0], qc_pso_iteration(o), qc_pso_budget_used_max(o) / 100, qc_pso_converged(o));
    check(rc == QC_OK && v == 0 && x[0] >= 1.0, "paper settings: feasible best");
    check(qc_pso_converged(o) == 1 && qc_pso_iteration(o) > 50,
          "paper settings: stopped by the tolerance, after the first window");
    qc_pso_free(o);
}

static void test_rosenbrock(void)
{
    const double lo[2] = {-2, -2}, hi[2] = {2, 2};
    qc_pso_spec spec = default_spec();
    spec.tol = 0; /* run the whole budget */
    spec.budget = 100 * 1500;
    qc_pso_params p = make_params(2, lo, hi, spec);
    qc_pso *o;
    if (qc_pso_create(&p, 7, &o, NULL) != QC_OK) {
        check(0, "create");
        return;
    }
    drive(o, ROSENBROCK, 2, -1);
    double f, v;
    const double *x = qc_pso_best(o, &f, &v);
    printf("rosenbrock: f %.3e at (%.8f, %.8f) after %ld iterations\n", f, x[0], x[1],
           qc_pso_iteration(o));
    check_abs(x[0], 1.0, 1e-4, "Rosenbrock x near 1");
    check_abs(x[1], 1.0, 2e-4, "Rosenbrock y near 1");
    check_abs(f, 0.0, 1e-8, "Rosenbrock f near 0");
    check(qc_pso_converged(o) == 0 && qc_pso_iteration(o) == 1500,
          "tol = 0 never converges: whole budget (1500 iterations)");
    check(qc_pso_simulations(o) == 150000 && qc_pso_budget_used_max(o) == 150000,
          "simulations = budget");
    size_t n;
    check(qc_pso_ask(o, &n) == NULL && n == 0, "nothing asked once done");
    static double fs[100], vs[100];
    check(qc_pso_tell(o, fs, vs, NULL) == QC_EINVAL, "tell after done refused");
    qc_pso_free(o);
}

static void test_stop_tolerance(void)
{
    enum { DIM = 3 };
    const double lo[DIM] = {-1, -1, -1}, hi[DIM] = {2, 2, 2};
    qc_pso_spec spec = default_spec();
    spec.budget = 100 * 2000;
    qc_pso_params p = make_params(DIM, lo, hi, spec);
    p.cost = 3; /* budget 200000: 666 evaluations of 300 simulations */
    p.spec.budget = 200000;
    qc_pso *o;
    if (qc_pso_create(&p, 11, &o, NULL) != QC_OK) {
        check(0, "create");
        return;
    }
    check(qc_pso_budget_used_max(o) == 666L * 300, "budget_used_max = 666 x 300");
    /* Track the best after every tell to check the stop rule from outside. */
    static double hist[700];
    static double f[100], viol[100];
    int rc = QC_CONTINUE;
    while (rc == QC_CONTINUE) {
        size_t n;
        const double *x = qc_pso_ask(o, &n);
        evaluate(SPHERE, DIM, x, n, f, viol);
        rc = qc_pso_tell(o, f, viol, NULL);
        qc_pso_best(o, &hist[qc_pso_iteration(o)], NULL);
    }
    long t = qc_pso_iteration(o);
    printf("sphere: converged %d after %ld iterations, best %.3e\n", qc_pso_converged(o), t,
           hist[t]);
    check(rc == QC_OK && qc_pso_converged(o) == 1, "easy problem stops by the tolerance");
    check(t < 666 && qc_pso_simulations(o) == t * 300, "before the budget (%ld of 666)", t);
    check(t > 50, "not before the window is full");
    check(fabs(hist[t] - hist[t - 50]) < 1e-3 * fabs(hist[t - 50]),
          "stop rule holds at the stop: |b_t - b_{t-50}| < tol |b_{t-50}|");
    int earlier = 0;
    for (long s = 51; s < t; s++)
        earlier = earlier || fabs(hist[s] - hist[s - 50]) < 1e-3 * fabs(hist[s - 50]);
    check(!earlier, "and held at no earlier iteration");
    qc_pso_free(o);
}

/* One particle told ever better values: pbest = gbest = x after each tell,
 * so v_{t+1} = chi w v_t exactly (no attraction, no stall). */
static void test_constriction(void)
{
    const double lo[2] = {-100, -100}, hi[2] = {100, 100};
    const struct {
        double c1, c2, w, chi;
    } cases[3] = {
        {2.01, 2.01, 0.9, 0.0}, /* chi from Clerc's formula below */
        {1.0, 1.0, 0.7, 1.0},   /* phi <= 4: no constriction */
        {2.05, 2.05, 1.0, 0.0},
    };
    for (int c = 0; c < 3; c++) {
        qc_pso_spec spec = default_spec();
        spec.particles = 1;
        spec.c1 = cases[c].c1;
        spec.c2 = cases[c].c2;
        spec.inertia = cases[c].w;
        spec.budget = 10;
        double phi = cases[c].c1 + cases[c].c2;
        double chi =
            cases[c].chi > 0 ? cases[c].chi : 2.0 / fabs(2.0 - phi - sqrt(phi * phi - 4.0 * phi));
        qc_pso_params p = make_params(2, lo, hi, spec);
        qc_pso *o;
        qc_pso_create(&p, 5, &o, NULL);
        double xs[4][2];
        for (int t = 0; t < 4; t++) {
            size_t n;
            const double *x = qc_pso_ask(o, &n);
            memcpy(xs[t], x, sizeof xs[t]);
            double f = -t, v = 0;
            qc_pso_tell(o, &f, &v, NULL);
        }
        char label[96];
        for (int t = 1; t < 3; t++) {
            double r = (xs[t + 1][0] - xs[t][0]) / (xs[t][0] - xs[t - 1][0]);
            snprintf(label, sizeof label, "c=%.2f w=%.1f: step ratio = chi w (t=%d)", cases[c].c1,
                     cases[c].w, t);
            check_rel(r, chi * cases[c].w, 1e-9, label);
        }
        if (c == 0)
            check_abs(chi, 0.868, 5e-4, "Clerc's chi for phi = 4.02 is 0.868");
        qc_pso_free(o);
    }
}

/* w = c1 = c2 = 0: the particle moves only when kicked. With stall = 3 it
 * is kicked at every third non-improving evaluation, by at most
 * alpha_k (ub - lb), alpha_k = turbulence decay^k. */
static void test_turbulence(void)
{
    const double lo[1] = {-1000}, hi[1] = {1000};
    qc_pso_spec spec = default_spec();
    spec.particles = 1;
    spec.inertia = spec.c1 = spec.c2 = 0;
    spec.turbulence = 0.001;
    spec.turbulence_decay = 0.99;
    spec.stall = 3;
    spec.tol = 0;
    spec.budget = 200;
    qc_pso_params p = make_params(1, lo, hi, spec);
    qc_pso *o;
    qc_pso_create(&p, 3, &o, NULL);
    int pattern = 1, bounded = 1, kicks = 0;
    double largest = 0, prev;
    size_t n;
    prev = qc_pso_ask(o, &n)[0];
    for (long k = 1; k < 200; k++) {
        double f = 1.0, v = 0; /* never improves after the first */
        if (qc_pso_tell(o, &f, &v, NULL) != QC_CONTINUE)
            break;
        double x = qc_pso_ask(o, &n)[0], dx = fabs(x - prev);
        /* After evaluation k the particle has stalled k - 1 times; the count
         * restarts at each kick, so kicks come at k = 4, 7, 10, ... */
        int kick = k >= 4 && (k - 4) % 3 == 0;
        double amp = spec.turbulence * pow(spec.turbulence_decay, (double)k) * 2000.0;
        pattern = pattern && (kick ? dx > 0 : dx == 0);
        bounded = bounded && dx <= amp * (1 + 1e-12);
        if (kick) {
            kicks++;
            largest = fmax(largest, dx / amp);
        }
        prev = x;
    }
    check(pattern, "moves exactly at the kicks (every %d stalled evaluations)", spec.stall);
    check(bounded, "each kick at most alpha_k (ub - lb)");
    printf("turbulence: %d kicks, largest %.4f of alpha_k (ub - lb)\n", kicks, largest);
    check(kicks == 66 && largest > 0.9, "66 kicks, the largest %.3f of the bound", largest);
    qc_pso_free(o);
}

static void test_params(void)
{
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    qc_pso_spec good = default_spec();
    qc_pso *o = (qc_pso *)&o;
    qc_error err;
    qc_pso_params p;
#define EXPECT_INVALID(setup, want_path)                                                           \
    do {                                                                                           \
        p = make_params(3, lo, hi, good);                                                          \
        setup;                                                                                     \
        int rc_ = qc_pso_create(&p, 1, &o, &err);                                                  \
        check(rc_ == QC_EINVAL && o == NULL && strcmp(err.path, want_path) == 0,                   \
              "invalid " #setup " -> QC_EINVAL at '%s' (got %d at '%s')", want_path, rc_,          \
              rc_ ? err.path : "");                                                                \
        if (rc_ == QC_OK)                                                                          \
            qc_pso_free(o);                                                                        \
    } while (0)
    EXPECT_INVALID(p.spec.particles = 0, "/deterministic/particles");
    EXPECT_INVALID(p.spec.particles = QC_MAX_PARTICLES + 1, "/deterministic/particles");
    EXPECT_INVALID(p.spec.budget = 99, "/deterministic/budget");
    EXPECT_INVALID(p.spec.budget = QC_MAX_BUDGET + 1L, "/deterministic/budget");
    EXPECT_INVALID(p.spec.inertia = -0.1, "/deterministic/inertia");
    EXPECT_INVALID(p.spec.c1 = NAN, "/deterministic/c1");
    EXPECT_INVALID(p.spec.c2 = -1, "/deterministic/c2");
    EXPECT_INVALID(p.spec.turbulence = -1, "/deterministic/turbulence");
    EXPECT_INVALID(p.spec.turbulence_decay = 1.5, "/deterministic/turbulence_decay");
    EXPECT_INVALID(p.spec.tol = -1e-3, "/deterministic/tol");
    EXPECT_INVALID(p.spec.tol_window = 0, "/deterministic/tol_window");
    EXPECT_INVALID(p.spec.stall = 0, "/deterministic/stall");
    EXPECT_INVALID(p.dim = 0, "/dimensions");
    EXPECT_INVALID(p.hi = NULL, "/bounds");
    EXPECT_INVALID(p.cost = 0, "");
#undef EXPECT_INVALID
    double bad_hi[3] = {1, -1, 1};
    p = make_params(3, lo, bad_hi, good);
    check(qc_pso_create(&p, 1, &o, &err) == QC_EINVAL && strcmp(err.path, "/bounds") == 0,
          "hi < lo refused");
    qc_pso_free(NULL);
}

static int same_state(const qc_pso *a, const qc_pso *b, int dim)
{
    double fa, va, fb, vb;
    const double *xa = qc_pso_best(a, &fa, &va), *xb = qc_pso_best(b, &fb, &vb);
    return qc_pso_iteration(a) == qc_pso_iteration(b) &&
           qc_pso_simulations(a) == qc_pso_simulations(b) &&
           qc_pso_converged(a) == qc_pso_converged(b) && memcmp(&fa, &fb, sizeof fa) == 0 &&
           memcmp(&va, &vb, sizeof va) == 0 && memcmp(xa, xb, (size_t)dim * sizeof *xa) == 0;
}

static void test_checkpoints(void)
{
    enum { DIM = 4 };
    double lo[DIM], hi[DIM];
    for (int d = 0; d < DIM; d++) {
        lo[d] = -3;
        hi[d] = 3;
    }
    qc_pso_spec spec = default_spec();
    spec.particles = 30;
    spec.budget = 30 * 120;
    spec.stall = 2; /* turbulence fires often */
    qc_pso_params p = make_params(DIM, lo, hi, spec);
    qc_pso *ref, *again, *other;
    qc_pso_create(&p, 21, &ref, NULL);
    qc_pso_create(&p, 21, &again, NULL);
    qc_pso_create(&p, 22, &other, NULL);
    drive(ref, SPHERE_CONSTRAINED, DIM, -1);
    drive(again, SPHERE_CONSTRAINED, DIM, -1);
    drive(other, SPHERE_CONSTRAINED, DIM, -1);
    check(same_state(ref, again, DIM), "same seed twice: identical result");
    check(!same_state(ref, other, DIM), "another seed: another result");

    const long stops[5] = {0, 1, 2, 45, 119};
    for (int s = 0; s < 5; s++) {
        qc_pso *o;
        qc_pso_create(&p, 21, &o, NULL);
        drive(o, SPHERE_CONSTRAINED, DIM, stops[s]);
        qc_buf b;
        qc_buf_init(&b);
        check(qc_pso_save(o, &b) == QC_OK, "save at %ld", stops[s]);
        qc_pso_free(o);
        qc_buf_put_u64(&b, 77); /* the caller's trailing bytes */
        qc_reader r;
        qc_error err;
        qc_reader_init(&r, b.data, b.len);
        int rc = qc_pso_load(&p, &r, &o, &err);
        check(rc == QC_OK, "load at %ld: %s", stops[s], rc ? err.message : "ok");
        if (rc == QC_OK) {
            check(r.len - r.pos == 8, "load consumed exactly its bytes");
            drive(o, SPHERE_CONSTRAINED, DIM, -1);
            check(same_state(ref, o, DIM), "interrupted at %ld and resumed: identical result",
                  stops[s]);
            qc_pso_free(o);
        }
        const size_t cuts[4] = {0, 5, b.len / 2, b.len - 9};
        for (int c = 0; c < 4; c++) {
            qc_reader_init(&r, b.data, cuts[c]);
            o = (qc_pso *)&o;
            rc = qc_pso_load(&p, &r, &o, &err);
            check(rc == QC_EFORMAT && o == NULL, "truncated to %zu bytes -> QC_EFORMAT", cuts[c]);
        }
        qc_pso_params q = p;
        q.spec.c1 = 2.0;
        qc_reader_init(&r, b.data, b.len);
        check(qc_pso_load(&q, &r, &o, &err) == QC_EFORMAT && o == NULL, "other c1 -> QC_EFORMAT");
        q = p;
        q.spec.tol_window = 49;
        qc_reader_init(&r, b.data, b.len);
        check(qc_pso_load(&q, &r, &o, &err) == QC_EFORMAT, "other tol_window -> QC_EFORMAT");
        b.data[3] ^= 0x10;
        qc_reader_init(&r, b.data, b.len);
        check(qc_pso_load(&p, &r, &o, &err) == QC_EFORMAT, "bad magic -> QC_EFORMAT");
        qc_buf_free(&b);
    }
    qc_pso_free(ref);
    qc_pso_free(again);
    qc_pso_free(other);
}

static void test_refused_tell(void)
{
    const double lo[2] = {-1, -1}, hi[2] = {1, 1};
    qc_pso_spec spec = default_spec();
    spec.particles = 10;
    spec.budget = 10 * 40;
    qc_pso_params p = make_params(2, lo, hi, spec);
    qc_pso *ref, *o;
    qc_pso_create(&p, 4, &ref, NULL);
    qc_pso_create(&p, 4, &o, NULL);
    drive(ref, SPHERE_CONSTRAINED, 2, -1);
    drive(o, SPHERE_CONSTRAINED, 2, 5);
    double f[10], v[10];
    size_t n;
    const double *x = qc_pso_ask(o, &n);
    evaluate(SPHERE_CONSTRAINED, 2, x, n, f, v);
    double keep = f[4];
    f[4] = INFINITY;
    check(qc_pso_tell(o, f, v, NULL) == QC_ENUMERIC, "infinite objective -> QC_ENUMERIC");
    f[4] = keep;
    v[2] = -0.5;
    check(qc_pso_tell(o, f, v, NULL) == QC_EINVAL, "negative violation -> QC_EINVAL");
    check(qc_pso_iteration(o) == 5, "refused tells do not count");
    drive(o, SPHERE_CONSTRAINED, 2, -1);
    check(same_state(ref, o, 2), "after refused tells the run is unchanged");
    qc_pso_free(ref);
    qc_pso_free(o);
}

int main(void)
{
    test_params();
    test_constriction();
    test_turbulence();
    test_constrained_sphere();
    test_paper_settings();
    test_rosenbrock();
    test_stop_tolerance();
    test_checkpoints();
    test_refused_tell();
    return check_summary("pso");
}
