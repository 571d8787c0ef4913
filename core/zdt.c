/*
 * zdt.c - ZDT1, 2, 3, 4 and 6 (Zitzler, Deb & Thiele 2000), written as in
 * pymoo's pymoo/problems/multi/zdt.py (ANCHORS.md section 6.1), and samplers
 * of their true Pareto fronts for the hypervolume and IGD checks.
 *
 * With one variable the distance function g has no terms and is taken as its
 * optimum (1), so every n >= 1 is defined. A problem that is not a ZDT one
 * (QC_PROBLEM_SUSPENSION) is treated as ZDT1.
 *
 * True fronts (g = 1):
 *   ZDT1, ZDT4  f2 = 1 - sqrt(f1),            f1 in [0, 1]
 *   ZDT2        f2 = 1 - f1^2,                f1 in [0, 1]
 *   ZDT6        f2 = 1 - f1^2,                f1 in [0.2807753191, 1]
 *   ZDT3        f2 = 1 - sqrt(f1) - f1 sin(10 pi f1), on five disjoint parts.
 * ZDT3's part boundaries are the published 10-digit values. The left end of
 * parts 3 to 5 lies about 1e-10 above the right end of the part before it in
 * f2, i.e. it is (barely) dominated, so those parts are sampled without their
 * left end: every sampled point is then non-dominated. Points go to the parts
 * in proportion to their length (largest remainder), evenly spaced inside a
 * part; the first part keeps both ends, so the extreme (0, 1) is included.
 */
#include "zdt.h"

#include <math.h>

static const double zdt3_parts[5][2] = {{0.0, 0.0830015349},
                                        {0.182228780, 0.2577623634},
                                        {0.4093136748, 0.4538821041},
                                        {0.6183967944, 0.6525117038},
                                        {0.8233317983, 0.8518328654}};

#define ZDT6_F1_MIN 0.2807753191
#define PI          3.14159265358979323846 /* M_PI is not in strict C11 */

void qc_zdt_bounds(qc_problem p, int n, double *lo, double *hi)
{
    for (int i = 0; i < n; i++) {
        int wide = p == QC_PROBLEM_ZDT4 && i > 0;
        lo[i] = wide ? -5.0 : 0.0;
        hi[i] = wide ? 5.0 : 1.0;
    }
}

/* Mean of x[1..n-1], 0 when there are none. */
static double tail_mean(int n, const double *x)
{
    if (n < 2)
        return 0.0;
    double s = 0.0;
    for (int i = 1; i < n; i++)
        s += x[i];
    return s / (n - 1);
}

static double zdt3_f2(double f1)
{
    return 1.0 - sqrt(f1) - f1 * sin(10.0 * PI * f1);
}

void qc_zdt_eval(qc_problem p, int n, const double *x, double f[2])
{
    double f1 = x[0], g, h;
    switch (p) {
    case QC_PROBLEM_ZDT4:
        g = 1.0 + 10.0 * (n - 1);
        for (int i = 1; i < n; i++)
            g += x[i] * x[i] - 10.0 * cos(4.0 * PI * x[i]);
        h = 1.0 - sqrt(f1 / g);
        break;
    case QC_PROBLEM_ZDT6:
        f1 = 1.0 - exp(-4.0 * x[0]) * pow(sin(6.0 * PI * x[0]), 6.0);
        g = 1.0 + 9.0 * pow(tail_mean(n, x), 0.25);
        h = 1.0 - (f1 / g) * (f1 / g);
        break;
    case QC_PROBLEM_ZDT2:
        g = 1.0 + 9.0 * tail_mean(n, x);
        h = 1.0 - (f1 / g) * (f1 / g);
        break;
    case QC_PROBLEM_ZDT3:
        g = 1.0 + 9.0 * tail_mean(n, x);
        h = 1.0 - sqrt(f1 / g) - (f1 / g) * sin(10.0 * PI * f1);
        break;
    case QC_PROBLEM_ZDT1:
    default:
        g = 1.0 + 9.0 * tail_mean(n, x);
        h = 1.0 - sqrt(f1 / g);
        break;
    }
    f[0] = f1;
    f[1] = g * h;
}

/* m points with f1 evenly spaced over [a, b] (both ends; m = 1: a). */
static void sample_closed(double a, double b, size_t m, double *f, double (*front)(double))
{
    for (size_t i = 0; i < m; i++) {
        double f1 = m > 1 ? a + (b - a) * (double)i / (double)(m - 1) : a;
        f[2 * i] = f1;
        f[2 * i + 1] = front(f1);
    }
}

static double front_sqrt(double f1)
{
    return 1.0 - sqrt(f1);
}

static double front_square(double f1)
{
    return 1.0 - f1 * f1;
}

static void zdt3_front(size_t m, double *f)
{
    double len[5], total = 0.0;
    size_t count[5], given = 0;
    for (int j = 0; j < 5; j++) {
        len[j] = zdt3_parts[j][1] - zdt3_parts[j][0];
        total += len[j];
    }
    for (int j = 0; j < 5; j++) {
        count[j] = (size_t)floor((double)m * len[j] / total);
        given += count[j];
    }
    /* Largest remainder; ties go to the earlier part. */
    while (given < m) {
        int best = 0;
        double best_rem = -1.0;
        for (int j = 0; j < 5; j++) {
            double rem = (double)m * len[j] / total - (double)count[j];
            if (rem > best_rem) {
                best_rem = rem;
                best = j;
            }
        }
        count[best]++;
        given++;
    }
    size_t k = 0;
    sample_closed(zdt3_parts[0][0], zdt3_parts[0][1], count[0], f, zdt3_f2);
    k += count[0];
    for (int j = 1; j < 5; j++) {
        double a = zdt3_parts[j][0], b = zdt3_parts[j][1];
        for (size_t i = 0; i < count[j]; i++, k++) {
            double f1 = a + (b - a) * (double)(i + 1) / (double)count[j]; /* (a, b] */
            f[2 * k] = f1;
            f[2 * k + 1] = zdt3_f2(f1);
        }
    }
}

void qc_zdt_front(qc_problem p, size_t m, double *f)
{
    switch (p) {
    case QC_PROBLEM_ZDT2:
        sample_closed(0.0, 1.0, m, f, front_square);
        break;
    case QC_PROBLEM_ZDT6:
        sample_closed(ZDT6_F1_MIN, 1.0, m, f, front_square);
        break;
    case QC_PROBLEM_ZDT3:
        zdt3_front(m, f);
        break;
    case QC_PROBLEM_ZDT1:
    case QC_PROBLEM_ZDT4:
    default:
        sample_closed(0.0, 1.0, m, f, front_sqrt);
        break;
    }
}
