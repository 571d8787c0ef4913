/*
 * test_zdt.c - the ZDT problems against the test vectors of ANCHORS.md
 * section 6.1 and their closed forms; the sampled true fronts against the
 * hypervolumes of section 6.2.
 */
#include <math.h>
#include <stdlib.h>

#include "pareto.h"
#include "zdt.h"

#include "qctest.h"

static void fill(double *x, int n, double x0, double rest)
{
    x[0] = x0;
    for (int i = 1; i < n; i++)
        x[i] = rest;
}

static void test_vectors(void)
{
    double x[30], f[2];
    /* ANCHORS.md 6.1, measured there with pymoo's definitions (7 digits). */
    fill(x, 30, 0.25, 0.0);
    qc_zdt_eval(QC_PROBLEM_ZDT1, 30, x, f);
    check_abs(f[0], 0.25, 1e-15, "ZDT1(0.25, 0..) f1");
    check_abs(f[1], 0.5, 1e-15, "ZDT1(0.25, 0..) f2");
    fill(x, 30, 0.25, 0.5);
    qc_zdt_eval(QC_PROBLEM_ZDT1, 30, x, f);
    check_rel(f[1], 4.327396, 1e-6, "ZDT1(0.25, 0.5..) f2");
    /* closed form: g = 5.5, f2 = g - sqrt(0.25 g) */
    check_rel(f[1], 5.5 - sqrt(0.25 * 5.5), 1e-14, "ZDT1(0.25, 0.5..) closed form");
    fill(x, 30, 0.5, 0.5);
    qc_zdt_eval(QC_PROBLEM_ZDT2, 30, x, f);
    check_abs(f[0], 0.5, 0, "ZDT2 f1");
    check_rel(f[1], 5.454545, 1e-6, "ZDT2(0.5, 0.5..) f2");
    check_rel(f[1], 5.5 - 0.25 / 5.5, 1e-14, "ZDT2 closed form g - f1^2/g");
    fill(x, 30, 0.5, 0.0);
    qc_zdt_eval(QC_PROBLEM_ZDT3, 30, x, f);
    check_rel(f[1], 0.292893, 1e-5, "ZDT3(0.5, 0..) f2");
    check_rel(f[1], 1.0 - sqrt(0.5) - 0.5 * sin(5.0 * 3.14159265358979323846), 1e-14,
              "ZDT3 closed form");
    fill(x, 10, 0.5, 1.0);
    qc_zdt_eval(QC_PROBLEM_ZDT4, 10, x, f);
    check_rel(f[1], 7.763932, 1e-6, "ZDT4(0.5, 1..) f2");
    /* g = 1 + 90 + 9 (1 - 10) = 10, f2 = 10 - sqrt(5) */
    check_rel(f[1], 10.0 - sqrt(5.0), 1e-14, "ZDT4 closed form");
    fill(x, 10, 0.5, 0.5);
    qc_zdt_eval(QC_PROBLEM_ZDT6, 10, x, f);
    check_abs(f[0], 1.0, 1e-12, "ZDT6(0.5, 0.5..) f1");
    check_rel(f[1], 8.451355, 1e-6, "ZDT6(0.5, 0.5..) f2");
    double g = 1.0 + 9.0 * pow(0.5, 0.25);
    check_rel(f[1], g - 1.0 / g, 1e-12, "ZDT6 closed form g - f1^2/g");

    /* On the optimal set (x_i = 0 for i >= 1; ZDT4 too) the fronts appear. */
    double e1 = 0, e2 = 0, e4 = 0, e6 = 0;
    for (int k = 0; k <= 100; k++) {
        double t = k / 100.0;
        fill(x, 30, t, 0.0);
        qc_zdt_eval(QC_PROBLEM_ZDT1, 30, x, f);
        e1 = fmax(e1, fabs(f[1] - (1.0 - sqrt(t))));
        qc_zdt_eval(QC_PROBLEM_ZDT2, 30, x, f);
        e2 = fmax(e2, fabs(f[1] - (1.0 - t * t)));
        qc_zdt_eval(QC_PROBLEM_ZDT4, 10, x, f);
        e4 = fmax(e4, fabs(f[1] - (1.0 - sqrt(t))));
        qc_zdt_eval(QC_PROBLEM_ZDT6, 10, x, f);
        e6 = fmax(e6, fabs(f[1] - (1.0 - f[0] * f[0])));
    }
    check_abs(e1, 0, 1e-15, "ZDT1 at x = (t, 0..): f2 = 1 - sqrt(t), max error");
    check_abs(e2, 0, 1e-15, "ZDT2 at x = (t, 0..): f2 = 1 - t^2, max error");
    check_abs(e4, 0, 1e-15, "ZDT4 at x = (t, 0..): f2 = 1 - sqrt(t), max error");
    check_abs(e6, 0, 1e-15, "ZDT6 at x = (t, 0..): f2 = 1 - f1^2, max error");

    /* ZDT6's f1 never goes below 0.2807753191 (its front's left end): a grid
     * over x0, then a ternary search around the grid's best point. */
    double best_x = 0, f1min = 2.0;
    for (int k = 0; k <= 10000; k++) {
        fill(x, 10, k / 10000.0, 0.0);
        qc_zdt_eval(QC_PROBLEM_ZDT6, 10, x, f);
        if (f[0] < f1min) {
            f1min = f[0];
            best_x = x[0];
        }
    }
    double a = best_x - 1e-4, b = best_x + 1e-4;
    for (int it = 0; it < 200; it++) {
        double fa[2], fb[2];
        fill(x, 10, a + (b - a) / 3, 0.0);
        qc_zdt_eval(QC_PROBLEM_ZDT6, 10, x, fa);
        fill(x, 10, b - (b - a) / 3, 0.0);
        qc_zdt_eval(QC_PROBLEM_ZDT6, 10, x, fb);
        if (fa[0] < fb[0])
            b = b - (b - a) / 3;
        else
            a = a + (b - a) / 3;
    }
    fill(x, 10, 0.5 * (a + b), 0.0);
    qc_zdt_eval(QC_PROBLEM_ZDT6, 10, x, f);
    check(f1min >= f[0], "ZDT6 grid minimum above the refined one");
    /* The published 0.2807753191 is 3e-10 above the minimum found here
     * (0.28077531881): still an attainable f1, so the sampled front starts
     * on the true front. */
    check_abs(f[0], 0.2807753191, 1e-9, "ZDT6 min f1 (front's left end)");
    check(f[0] <= 0.2807753191, "ZDT6 front's published left end is attainable");
}

static void test_bounds(void)
{
    double lo[10], hi[10];
    qc_zdt_bounds(QC_PROBLEM_ZDT4, 10, lo, hi);
    check(lo[0] == 0 && hi[0] == 1, "ZDT4 x0 in [0,1]");
    int ok = 1;
    for (int i = 1; i < 10; i++)
        ok = ok && lo[i] == -5 && hi[i] == 5;
    check(ok, "ZDT4 x1.. in [-5,5]");
    const qc_problem others[4] = {QC_PROBLEM_ZDT1, QC_PROBLEM_ZDT2, QC_PROBLEM_ZDT3,
                                  QC_PROBLEM_ZDT6};
    for (int p = 0; p < 4; p++) {
        qc_zdt_bounds(others[p], 10, lo, hi);
        ok = 1;
        for (int i = 0; i < 10; i++)
            ok = ok && lo[i] == 0 && hi[i] == 1;
        check(ok, "ZDT%d in [0,1]^n", (int)others[p]);
    }
}

static double zdt3_curve(double f1)
{
    return 1.0 - sqrt(f1) - f1 * sin(10.0 * 3.14159265358979323846 * f1);
}

static void test_fronts(void)
{
    const qc_problem probs[5] = {QC_PROBLEM_ZDT1, QC_PROBLEM_ZDT2, QC_PROBLEM_ZDT3, QC_PROBLEM_ZDT4,
                                 QC_PROBLEM_ZDT6};
    /* Analytic or ANCHORS.md 6.2 (2-D sweep on 200 001 points, 4 decimals). */
    const double hv_true[5] = {2.0 / 3.0, 1.0 / 3.0, 1.0444, 2.0 / 3.0, 0.3260};
    const double ref[2] = {1, 1};
    const size_t big = 200001;
    double *f = malloc(2 * big * sizeof *f);
    if (!f) {
        check(0, "out of memory");
        return;
    }
    for (int p = 0; p < 5; p++) {
        int id = (int)probs[p];
        char label[80];
        qc_zdt_front(probs[p], 1000, f);
        snprintf(label, sizeof label, "ZDT%d 1000-point front HV within 0.5%%", id);
        check_rel(qc_pareto_hypervolume(f, 1000, ref), hv_true[p], 0.005, label);

        /* Every point on the curve, f1 increasing, mutually non-dominated. */
        int on = 1, inc = 1, nd = 1;
        for (size_t i = 0; i < 1000; i++) {
            double f1 = f[2 * i], want;
            if (probs[p] == QC_PROBLEM_ZDT1 || probs[p] == QC_PROBLEM_ZDT4)
                want = 1.0 - sqrt(f1);
            else if (probs[p] == QC_PROBLEM_ZDT3)
                want = zdt3_curve(f1);
            else
                want = 1.0 - f1 * f1;
            on = on && fabs(f[2 * i + 1] - want) <= 1e-15;
            if (i > 0)
                inc = inc && f[2 * i] > f[2 * i - 2];
            for (size_t j = 0; j < 1000 && nd; j++)
                nd = !qc_pareto_dominates(f + 2 * j, 0, f + 2 * i, 0);
        }
        check(on, "ZDT%d front points lie on the curve", id);
        check(inc, "ZDT%d front f1 strictly increasing", id);
        check(nd, "ZDT%d front points mutually non-dominated", id);
        check(f[0] == (probs[p] == QC_PROBLEM_ZDT6 ? 0.2807753191 : 0.0),
              "ZDT%d front starts at its left end", id);
        if (probs[p] != QC_PROBLEM_ZDT3)
            check(f[2 * 999] == 1.0, "ZDT%d front ends at f1 = 1", id);

        qc_zdt_front(probs[p], big, f);
        snprintf(label, sizeof label, "ZDT%d 200001-point front HV (4 decimals)", id);
        check_abs(qc_pareto_hypervolume(f, big, ref), hv_true[p], 5e-5, label);
    }

    /* ZDT3: only the five published parts, shared in proportion to length. */
    static const double parts[5][2] = {{0.0, 0.0830015349},
                                       {0.182228780, 0.2577623634},
                                       {0.4093136748, 0.4538821041},
                                       {0.6183967944, 0.6525117038},
                                       {0.8233317983, 0.8518328654}};
    qc_zdt_front(QC_PROBLEM_ZDT3, 1000, f);
    double total = 0;
    for (int j = 0; j < 5; j++)
        total += parts[j][1] - parts[j][0];
    int inside = 1;
    for (int j = 0; j < 5; j++) {
        size_t cnt = 0;
        for (size_t i = 0; i < 1000; i++) {
            double f1 = f[2 * i];
            int in_any = 0;
            for (int q = 0; q < 5; q++)
                in_any = in_any || (f1 >= parts[q][0] && f1 <= parts[q][1]);
            inside = inside && in_any;
            cnt += f1 >= parts[j][0] && f1 <= parts[j][1];
        }
        double want = 1000 * (parts[j][1] - parts[j][0]) / total;
        check(fabs((double)cnt - want) < 1.0, "ZDT3 part %d holds %zu points (%.2f by length)",
              j + 1, cnt, want);
    }
    check(inside, "ZDT3 front points all inside the parts");
    check_abs(f[2 * 999], 0.8518328654, 0, "ZDT3 front ends at the last part's right end");
    check_rel(f[2 * 999 + 1], -0.7733690123, 1e-9, "ZDT3 min f2");

    /* Small m still gives m valid points. */
    qc_zdt_front(QC_PROBLEM_ZDT3, 5, f);
    int nd = 1;
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 5; j++)
            nd = nd && !qc_pareto_dominates(f + 2 * j, 0, f + 2 * i, 0);
    check(nd, "ZDT3 5-point front non-dominated");
    qc_zdt_front(QC_PROBLEM_ZDT1, 1, f);
    check(f[0] == 0 && f[1] == 1, "ZDT1 1-point front is (0, 1)");
    free(f);
}

int main(void)
{
    test_vectors();
    test_bounds();
    test_fronts();
    return check_summary("zdt");
}
