/*
 * test_pareto.c - constrained domination, 2-D hypervolume, IGD and crowding
 * distance against values worked out by hand.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "pareto.h"
#include "rng.h"

#include "qctest.h"

static void test_dominates(void)
{
    const double a[2] = {1, 2}, b[2] = {2, 3}, c[2] = {1, 3}, d[2] = {2, 2}, e[2] = {1, 2};
    check(qc_pareto_dominates(a, 0, b, 0) == 1, "feasible: (1,2) dominates (2,3)");
    check(qc_pareto_dominates(b, 0, a, 0) == 0, "feasible: (2,3) does not dominate (1,2)");
    check(qc_pareto_dominates(a, 0, c, 0) == 1, "feasible: equal f1, better f2 dominates");
    check(qc_pareto_dominates(c, 0, d, 0) == 0 && qc_pareto_dominates(d, 0, c, 0) == 0,
          "feasible: (1,3) and (2,2) are mutually non-dominated");
    check(qc_pareto_dominates(a, 0, e, 0) == 0, "a point does not dominate its copy");

    /* Feasible beats infeasible whatever the objectives. */
    check(qc_pareto_dominates(b, 0, a, 0.1) == 1, "feasible (2,3) dominates infeasible (1,2)");
    check(qc_pareto_dominates(a, 0.1, b, 0) == 0, "infeasible never dominates feasible");
    /* Among infeasible points the smaller violation wins. */
    check(qc_pareto_dominates(b, 0.5, a, 1.0) == 1, "viol 0.5 dominates viol 1.0");
    check(qc_pareto_dominates(a, 1.0, b, 0.5) == 0, "viol 1.0 does not dominate viol 0.5");
    /* Equal violations fall back to Pareto domination. */
    check(qc_pareto_dominates(a, 0.5, b, 0.5) == 1, "equal violation: Pareto decides");
    check(qc_pareto_dominates(c, 0.5, d, 0.5) == 0 && qc_pareto_dominates(d, 0.5, c, 0.5) == 0,
          "equal violation, mutually non-dominated");
}

static void test_hypervolume_small(void)
{
    const double ref[2] = {1, 1};
    const double one[2] = {0.5, 0.5};
    check_abs(qc_pareto_hypervolume(one, 1, ref), 0.25, 1e-15, "one point (0.5,0.5)");
    check_abs(qc_pareto_hypervolume(one, 0, ref), 0.0, 0, "empty set");

    /* (0.2,0.6) and (0.6,0.2): 0.8*0.4 + 0.4*0.8 - 0.4*0.4 = 0.48 */
    const double two[4] = {0.6, 0.2, 0.2, 0.6};
    check_abs(qc_pareto_hypervolume(two, 2, ref), 0.48, 1e-15, "two points");

    /* Add a dominated point, a duplicate, points outside or on the box. */
    const double many[] = {0.7, 0.7, /* dominated by both */
                           0.6, 0.2, /* duplicate */
                           1.5, 0.1, /* outside in f1 */
                           1.0, 0.0, /* on the box edge: not strictly better */
                           0.1, 1.0, /* on the box edge */
                           0.2, 0.6, 0.6, 0.2, 0.3, NAN};
    check_abs(qc_pareto_hypervolume(many, 8, ref), 0.48, 1e-15,
              "dominated, duplicate, out-of-box and NaN points ignored");

    /* Another reference point: (0.5,0.5) with ref (2,3): 1.5*2.5 */
    const double ref2[2] = {2, 3};
    check_abs(qc_pareto_hypervolume(one, 1, ref2), 3.75, 1e-15, "reference (2,3)");

    /* Three points of a staircase, by hand: (0.1,0.9) (0.4,0.5) (0.8,0.1)
     * 0.9*0.1 + 0.6*0.4 + 0.2*0.4 = 0.09 + 0.24 + 0.08 = 0.41 */
    const double stair[6] = {0.8, 0.1, 0.1, 0.9, 0.4, 0.5};
    check_abs(qc_pareto_hypervolume(stair, 3, ref), 0.41, 1e-15, "three-step staircase");
}

/* N-1 points (i/N, 1 - i/N) under ref (1,1): (N-1)/(2N). */
static void test_hypervolume_large(void)
{
    const double ref[2] = {1, 1};
    static double f[2 * 800];
    for (int N = 50; N <= 400; N *= 2) { /* 49 points (scanned) up to 399 (sorted) */
        size_t n = 0;
        for (int i = 1; i < N; i++) {
            f[2 * n] = (double)i / N;
            f[2 * n + 1] = 1.0 - (double)i / N;
            n++;
        }
        /* and as many dominated copies, interleaved by a swap pattern */
        size_t m = n;
        for (size_t i = 0; i < m; i++) {
            f[2 * n] = f[2 * i] + 0.001;
            f[2 * n + 1] = f[2 * i + 1] + 0.001;
            n++;
        }
        for (size_t i = 0; i + 3 < n; i += 3) {
            double t0 = f[2 * i], t1 = f[2 * i + 1];
            f[2 * i] = f[2 * (n - 1 - i)];
            f[2 * i + 1] = f[2 * (n - 1 - i) + 1];
            f[2 * (n - 1 - i)] = t0;
            f[2 * (n - 1 - i) + 1] = t1;
        }
        char label[64];
        snprintf(label, sizeof label, "staircase N=%d (front only)", N);
        check_rel(qc_pareto_hypervolume(f, n, ref), (N - 1) / (2.0 * N), 1e-12, label);
    }

    /* The scan (n <= 64) and the sort (n > 64) agree on random sets: 60
     * random points, then the same plus 60 points each dominated by one. */
    qc_rng r;
    qc_rng_seed(&r, 7);
    for (int rep = 0; rep < 20; rep++) {
        for (int i = 0; i < 60; i++) {
            f[2 * i] = qc_rng_uniform(&r) * 1.1;
            f[2 * i + 1] = qc_rng_uniform(&r) * 1.1;
            f[2 * (60 + i)] = f[2 * i] + qc_rng_uniform(&r) * 0.1;
            f[2 * (60 + i) + 1] = f[2 * i + 1] + qc_rng_uniform(&r) * 0.1;
        }
        double a = qc_pareto_hypervolume(f, 60, ref), b = qc_pareto_hypervolume(f, 120, ref);
        check(a == b && a > 0, "scan and sort agree (rep %d): %.17g %.17g", rep, a, b);
    }
}

static void test_igd(void)
{
    const double front[6] = {0, 1, 0.5, 0.5, 1, 0};
    check_abs(qc_pareto_igd(front, 3, front, 3), 0.0, 0, "IGD of a front against itself");
    const double origin[2] = {0, 0}, p34[2] = {3, 4};
    check_abs(qc_pareto_igd(origin, 1, p34, 1), 5.0, 1e-15, "IGD (0,0) to (3,4)");
    const double two_ref[4] = {0, 0, 1, 0};
    check_abs(qc_pareto_igd(origin, 1, two_ref, 2), 0.5, 1e-15, "mean over reference points");
    /* Nearest point counts: {(0,0),(1,0)} against {(0,0),(1,0)} shifted by 0.1 in f2 */
    const double shifted[4] = {0, 0.1, 1, 0.1};
    check_abs(qc_pareto_igd(shifted, 2, two_ref, 2), 0.1, 1e-15, "nearest of several points");
    check(isinf(qc_pareto_igd(origin, 0, p34, 1)), "IGD of an empty set is infinite");
}

static void test_crowding(void)
{
    double out[8];
    /* Five points evenly on f1 + f2 = 1: inner points 0.5 + 0.5 */
    const double line[10] = {0.5, 0.5, 0, 1, 1, 0, 0.25, 0.75, 0.75, 0.25};
    qc_pareto_crowding(line, 5, out);
    check(isinf(out[1]) && out[1] > 0 && isinf(out[2]), "extremes get +INFINITY");
    check_abs(out[0], 1.0, 1e-15, "middle point: 0.5/1 + 0.5/1");
    check_abs(out[3], 1.0, 1e-15, "inner point 0.25");
    check_abs(out[4], 1.0, 1e-15, "inner point 0.75");

    /* Uneven spacing: f1 = 0, 0.1, 0.4, 1 on f2 = 1 - f1 (range 1 both). */
    const double uneven[8] = {0, 1, 0.1, 0.9, 0.4, 0.6, 1, 0};
    qc_pareto_crowding(uneven, 4, out);
    check_abs(out[1], 2 * 0.4, 1e-15, "uneven: point 0.1 gets 2 * (0.4 - 0)");
    check_abs(out[2], 2 * 0.9, 1e-15, "uneven: point 0.4 gets 2 * (1 - 0.1)");

    /* Normalised by the range: scaling one objective changes nothing. */
    const double scaled[10] = {0.5, 50, 0, 100, 1, 0, 0.25, 75, 0.75, 25};
    qc_pareto_crowding(scaled, 5, out);
    check_abs(out[0], 1.0, 1e-15, "normalised by range");

    /* A degenerate objective contributes 0. */
    const double flat[6] = {0.5, 0.25, 0.5, 0, 0.5, 1};
    qc_pareto_crowding(flat, 3, out);
    check(isinf(out[1]) && isinf(out[2]), "flat f1: extremes of f2 infinite");
    check_abs(out[0], 1.0, 1e-15, "flat f1 adds nothing: (1 - 0)/1 from f2 only");
    const double same[6] = {0.3, 0.3, 0.3, 0.3, 0.3, 0.3};
    qc_pareto_crowding(same, 3, out);
    check(out[0] == 0 && out[1] == 0 && out[2] == 0, "identical points: all 0");
    qc_pareto_crowding(line, 2, out);
    check(isinf(out[0]) && isinf(out[1]), "two points: both infinite");

    /* Scan (n <= 64), sort with malloc (n > 64) and caller workspace agree
     * exactly, ties included. */
    static double f[2 * 200], a[200], b[200];
    static size_t idx[200];
    qc_rng r;
    qc_rng_seed(&r, 11);
    const int sizes[3] = {10, 60, 200};
    for (int t = 0; t < 3; t++) {
        int n = sizes[t];
        for (int i = 0; i < n; i++) {
            f[2 * i] = (double)qc_rng_below(&r, 20) / 19.0; /* many ties */
            f[2 * i + 1] = qc_rng_uniform(&r);
        }
        qc_pareto_crowding(f, (size_t)n, a);
        qc_pareto_crowding_ws(f, (size_t)n, b, idx);
        check(memcmp(a, b, (size_t)n * sizeof *a) == 0, "crowding paths agree, n = %d", n);
    }
}

/* The pipeline's indicator: the feasible points' range, and the hypervolume
 * after scaling to it, against the plain hypervolume of points scaled by
 * hand (an infeasible point outside the range must change neither). */
static void test_scaled(void)
{
    const double f[] = {1, 9, 3, 5, 7, 1, 0, 0}, viol[] = {0, 0, 0, 0.5};
    double lo[2], sc[2];
    int any;
    qc_pareto_feasible_range(f, viol, 4, lo, sc, &any);
    check(any && lo[0] == 1 && lo[1] == 1 && sc[0] == 6 && sc[1] == 8,
          "feasible range: lo (1, 1), scale (6, 8), the infeasible (0, 0) left out");
    const double g[] = {0, 1, 2.0 / 6, 0.5, 1, 0}, ref[] = {1.1, 1.1};
    check_rel(qc_pareto_hypervolume_scaled(f, viol, 4, lo, sc, ref),
              qc_pareto_hypervolume(g, 3, ref), 1e-15,
              "scaled hypervolume = that of the scaled points");
    const double none[] = {0.5, 0.5};
    qc_pareto_feasible_range(f, none, 2, lo, sc, &any);
    check(!any, "no feasible point: any = 0");
}

int main(void)
{
    test_scaled();
    test_dominates();
    test_hypervolume_small();
    test_hypervolume_large();
    test_igd();
    test_crowding();
    return check_summary("pareto");
}
