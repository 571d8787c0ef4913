/*
 * importance.c - variance shares, first-order and by regression.
 *
 * The first-order shares are the terms of the Taylor variance (eq. 13), so
 * they take the same offsets as the moments did: any layout of one centre
 * and a +-h_i pair per variable works (the Taylor step of today, or another
 * method's sigma-sized offsets), since only the central difference is used.
 *
 * The Monte Carlo shares come from a linear fit rather than from rank
 * correlations: for a linear output the squared standardised regression
 * coefficients are exactly the first-order shares, so the two columns of a
 * result are the same quantity measured two ways, and where they differ the
 * output is not linear over the sampled spread (or something unmodelled,
 * such as the road, moves it). The fit works on centred data (means first,
 * then the covariances), which keeps the normal equations well conditioned:
 * Latin-hypercube inputs are nearly uncorrelated, so the matrix is close to
 * the identity.
 */
#include "importance.h"

#include <math.h>
#include <string.h>

static void shares(const double *v, double *out)
{
    double s = 0;
    for (int i = 0; i < QC_NX; i++)
        s += v[i];
    for (int i = 0; i < QC_NX; i++)
        out[i] = s > 0 && isfinite(s) ? v[i] / s : NAN;
}

void qc_importance_first_order(const double sd[QC_NX], const double h[QC_NX], const double *aw,
                               const double *ws, qc_importance *out)
{
    double ta[QC_NX], tw[QC_NX];
    for (int i = 0; i < QC_NX; i++) {
        ta[i] = tw[i] = 0;
        if (!(h[i] > 0) || !(sd[i] > 0))
            continue;
        double ga = (aw[1 + 2 * i] - aw[2 + 2 * i]) / (2 * h[i]);
        double gw = (ws[1 + 2 * i] - ws[2 + 2 * i]) / (2 * h[i]);
        ta[i] = sd[i] * sd[i] * ga * ga;
        tw[i] = sd[i] * sd[i] * gw * gw;
    }
    shares(ta, out->aw);
    shares(tw, out->ws);
}

/* Cholesky solve of the k x k SPD system A b = c (A overwritten); -1 when
 * A is not positive definite (collinear or constant inputs). */
static int cholesky_solve(double A[QC_NX][QC_NX], int k, const double *c, double *b)
{
    for (int j = 0; j < k; j++) {
        double d = A[j][j];
        for (int q = 0; q < j; q++)
            d -= A[j][q] * A[j][q];
        if (!(d > 0))
            return -1;
        A[j][j] = sqrt(d);
        for (int i = j + 1; i < k; i++) {
            double s = A[i][j];
            for (int q = 0; q < j; q++)
                s -= A[i][q] * A[j][q];
            A[i][j] = s / A[j][j];
        }
    }
    double y[QC_NX];
    for (int i = 0; i < k; i++) {
        double s = c[i];
        for (int q = 0; q < i; q++)
            s -= A[i][q] * y[q];
        y[i] = s / A[i][i];
    }
    for (int i = k - 1; i >= 0; i--) {
        double s = y[i];
        for (int q = i + 1; q < k; q++)
            s -= A[q][i] * b[q];
        b[i] = s / A[i][i];
    }
    return 0;
}

/* Shares of one output y against the k used columns col[] of z. */
static void src_one(const double *z, size_t n, const int *col, int k, const double *zm,
                    const double C[QC_NX][QC_NX], const double *y, double *out, double *r2)
{
    for (int i = 0; i < QC_NX; i++)
        out[i] = NAN;
    *r2 = NAN;
    double ym = 0;
    for (size_t s = 0; s < n; s++)
        ym += y[s];
    ym /= (double)n;
    double vy = 0, c[QC_NX] = {0};
    for (size_t s = 0; s < n; s++) {
        double dy = y[s] - ym;
        vy += dy * dy;
        for (int a = 0; a < k; a++)
            c[a] += (z[s * QC_NX + (size_t)col[a]] - zm[a]) * dy;
    }
    if (!(vy > 0) || !isfinite(vy) || k == 0 || n <= (size_t)k + 1)
        return;
    double A[QC_NX][QC_NX], b[QC_NX];
    memcpy(A, C, sizeof A);
    if (cholesky_solve(A, k, c, b) != 0)
        return;
    double src2[QC_NX] = {0}, fit = 0;
    for (int a = 0; a < k; a++) {
        /* SRC_a = b_a sd(z_a) / sd(y); the sums of squares share the 1/(n-1). */
        src2[col[a]] = b[a] * b[a] * C[a][a] / vy;
        fit += b[a] * c[a];
    }
    shares(src2, out);
    *r2 = fit / vy;
}

void qc_importance_src(const double *z, const double sd[QC_NX], size_t n, const double *aw,
                       const double *ws, qc_importance *out, double r2[2])
{
    int col[QC_NX], k = 0;
    for (int i = 0; i < QC_NX; i++)
        if (sd[i] > 0)
            col[k++] = i;
    double zm[QC_NX] = {0}, C[QC_NX][QC_NX] = {{0}};
    for (size_t s = 0; s < n; s++)
        for (int a = 0; a < k; a++)
            zm[a] += z[s * QC_NX + (size_t)col[a]];
    for (int a = 0; a < k; a++)
        zm[a] /= n ? (double)n : 1.0;
    for (size_t s = 0; s < n; s++) {
        double d[QC_NX];
        for (int a = 0; a < k; a++)
            d[a] = z[s * QC_NX + (size_t)col[a]] - zm[a];
        for (int a = 0; a < k; a++)
            for (int q = 0; q <= a; q++)
                C[a][q] += d[a] * d[q];
    }
    for (int a = 0; a < k; a++)
        for (int q = a + 1; q < k; q++)
            C[a][q] = C[q][a];
    double ra, rw;
    src_one(z, n, col, k, zm, C, aw, out->aw, &ra);
    src_one(z, n, col, k, zm, C, ws, out->ws, &rw);
    if (r2) {
        r2[0] = ra;
        r2[1] = rw;
    }
}
