/*
 * pareto.c - two-objective Pareto helpers: constrained domination, the 2-D
 * hypervolume, IGD and crowding distance.
 *
 * Design. Everything here works on caller arrays of n points stored row-wise
 * (f[2*i], f[2*i+1]) and keeps no state, so it is safe from any thread.
 *
 * Order. Hypervolume and crowding need the points in objective order. The
 * order is always the strict total order "(value, index)" (hypervolume:
 * (f1, f2, index)), so every way of walking it gives the same sequence and the
 * same floating-point sums. Two ways are used:
 *   - a heapsort of an index array: O(n log n), in place, no recursion;
 *   - a quadratic scan that finds each next element in order directly: no
 *     memory at all.
 * qc_pareto_crowding_ws always sorts, in the caller's workspace (the
 * optimizer calls it inside tell, where nothing may be allocated). The
 * convenience functions without a workspace scan small sets and sort larger
 * ones in a temporary index; if that allocation fails they fall back to the
 * scan, so they cannot fail, only slow down.
 *
 * Constrained domination (Deb 2000, "feasibility first"): feasible (viol <= 0)
 * beats infeasible; between infeasible points the smaller violation wins; equal
 * violations, and feasible pairs, fall back to Pareto domination.
 */
#include "pareto.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

/* Sets up to this size are scanned instead of sorted (no allocation). */
#define SCAN_MAX 64

int qc_pareto_dominates(const double *fa, double va, const double *fb, double vb)
{
    int a_ok = va <= 0, b_ok = vb <= 0;
    if (a_ok != b_ok)
        return a_ok;
    if (!a_ok && va != vb)
        return va < vb;
    return fa[0] <= fb[0] && fa[1] <= fb[1] && (fa[0] < fb[0] || fa[1] < fb[1]);
}

/* --- the orders ------------------------------------------------------------ */

typedef struct order {
    const double *f;
    int key; /* 0 or 1: by that objective then index; 2: by (f1, f2, index) */
} order;

static int before(const order *o, size_t a, size_t b)
{
    const double *fa = o->f + 2 * a, *fb = o->f + 2 * b;
    if (o->key == 2) {
        if (fa[0] != fb[0])
            return fa[0] < fb[0];
        if (fa[1] != fb[1])
            return fa[1] < fb[1];
        return a < b;
    }
    if (fa[o->key] != fb[o->key])
        return fa[o->key] < fb[o->key];
    return a < b;
}

static void sift_down(const order *o, size_t *idx, size_t root, size_t n)
{
    for (;;) {
        size_t child = 2 * root + 1;
        if (child >= n)
            return;
        if (child + 1 < n && before(o, idx[child], idx[child + 1]))
            child++;
        if (!before(o, idx[root], idx[child]))
            return;
        size_t t = idx[root];
        idx[root] = idx[child];
        idx[child] = t;
        root = child;
    }
}

static void sort_idx(const order *o, size_t *idx, size_t n)
{
    if (n < 2)
        return;
    for (size_t i = n / 2; i-- > 0;)
        sift_down(o, idx, i, n);
    for (size_t end = n - 1; end > 0; end--) {
        size_t t = idx[0];
        idx[0] = idx[end];
        idx[end] = t;
        sift_down(o, idx, 0, end);
    }
}

/* Next element after `prev` (SIZE_MAX: the first) in order o among the n
 * points, or among those strictly inside `box` when box is not NULL; SIZE_MAX
 * when there is none. O(n), no memory. */
static size_t scan_next(const order *o, size_t n, const double *box, size_t prev)
{
    size_t best = SIZE_MAX;
    for (size_t i = 0; i < n; i++) {
        if (box && !(o->f[2 * i] < box[0] && o->f[2 * i + 1] < box[1]))
            continue;
        if (prev != SIZE_MAX && !before(o, prev, i))
            continue;
        if (best == SIZE_MAX || before(o, i, best))
            best = i;
    }
    return best;
}

/* --- hypervolume ----------------------------------------------------------- */

/* One step of the sweep: in increasing f1, a point below the lowest f2 seen so
 * far adds the slab [f1, ref1] x [f2, lowest). Points not below it are
 * dominated (or duplicates) and add nothing. */
static void hv_step(const double *p, const double ref[2], double *low, double *hv)
{
    if (p[1] < *low) {
        *hv += (ref[0] - p[0]) * (*low - p[1]);
        *low = p[1];
    }
}

double qc_pareto_hypervolume(const double *f, size_t n, const double ref[2])
{
    order o = {f, 2};
    double hv = 0.0, low = ref[1];
    size_t *idx = n > SCAN_MAX ? malloc(n * sizeof *idx) : NULL;
    if (idx) {
        size_t m = 0;
        for (size_t i = 0; i < n; i++)
            if (f[2 * i] < ref[0] && f[2 * i + 1] < ref[1]) /* NaN fails too */
                idx[m++] = i;
        sort_idx(&o, idx, m);
        for (size_t j = 0; j < m; j++)
            hv_step(f + 2 * idx[j], ref, &low, &hv);
        free(idx);
        return hv;
    }
    for (size_t i = scan_next(&o, n, ref, SIZE_MAX); i != SIZE_MAX; i = scan_next(&o, n, ref, i))
        hv_step(f + 2 * i, ref, &low, &hv);
    return hv;
}

/* --- IGD ------------------------------------------------------------------- */

double qc_pareto_igd(const double *f, size_t n, const double *ref_front, size_t m)
{
    if (m == 0)
        return 0.0;
    if (n == 0)
        return INFINITY;
    double sum = 0.0;
    for (size_t j = 0; j < m; j++) {
        double best = INFINITY;
        for (size_t i = 0; i < n; i++) {
            double d0 = f[2 * i] - ref_front[2 * j], d1 = f[2 * i + 1] - ref_front[2 * j + 1];
            double d = d0 * d0 + d1 * d1;
            if (d < best)
                best = d;
        }
        sum += sqrt(best);
    }
    return sum / (double)m;
}

/* --- crowding distance ----------------------------------------------------- */

/* Add objective k's share to out[] given the points in order: the first and
 * last get INFINITY, an inner point the gap between its neighbours over the
 * range. A zero range (all equal in k) adds nothing, extremes included: there
 * is no spread along k to protect. */
static void crowd_add(const double *f, int k, const size_t *seq, size_t n, double *out)
{
    double range = f[2 * seq[n - 1] + k] - f[2 * seq[0] + k];
    if (!(range > 0))
        return;
    out[seq[0]] = INFINITY;
    out[seq[n - 1]] = INFINITY;
    for (size_t j = 1; j + 1 < n; j++)
        out[seq[j]] += (f[2 * seq[j + 1] + k] - f[2 * seq[j - 1] + k]) / range;
}

void qc_pareto_crowding_ws(const double *f, size_t n, double *out, size_t *idx)
{
    for (size_t i = 0; i < n; i++)
        out[i] = n <= 2 ? INFINITY : 0.0;
    if (n <= 2)
        return;
    for (int k = 0; k < 2; k++) {
        order o = {f, k};
        for (size_t i = 0; i < n; i++)
            idx[i] = i;
        sort_idx(&o, idx, n);
        crowd_add(f, k, idx, n, out);
    }
}

void qc_pareto_crowding(const double *f, size_t n, double *out)
{
    size_t *idx = n > SCAN_MAX ? malloc(n * sizeof *idx) : NULL;
    if (idx) {
        qc_pareto_crowding_ws(f, n, out, idx);
        free(idx);
        return;
    }
    for (size_t i = 0; i < n; i++)
        out[i] = n <= 2 ? INFINITY : 0.0;
    if (n <= 2)
        return;
    for (int k = 0; k < 2; k++) {
        order o = {f, k};
        size_t first = scan_next(&o, n, NULL, SIZE_MAX), last = first, j;
        while ((j = scan_next(&o, n, NULL, last)) != SIZE_MAX)
            last = j;
        double range = f[2 * last + k] - f[2 * first + k];
        if (!(range > 0))
            continue;
        out[first] = INFINITY;
        out[last] = INFINITY;
        /* Walk the order with a window of three: prev, cur, next. */
        size_t prev = first, cur = scan_next(&o, n, NULL, first);
        while (cur != last) {
            size_t next = scan_next(&o, n, NULL, cur);
            out[cur] += (f[2 * next + k] - f[2 * prev + k]) / range;
            prev = cur;
            cur = next;
        }
    }
}

double qc_pareto_hypervolume_scaled(const double *f, const double *viol, size_t n,
                                    const double lo[2], const double scale[2], const double ref[2])
{
    double *g = malloc((n ? n : 1) * 2 * sizeof *g);
    if (!g)
        return NAN;
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        if (viol[i] > 0)
            continue;
        g[2 * k] = (f[2 * i] - lo[0]) / scale[0];
        g[2 * k + 1] = (f[2 * i + 1] - lo[1]) / scale[1];
        k++;
    }
    double hv = qc_pareto_hypervolume(g, k, ref);
    free(g);
    return hv;
}

void qc_pareto_feasible_range(const double *f, const double *viol, size_t n, double lo[2],
                              double scale[2], int *any)
{
    double hi[2] = {-INFINITY, -INFINITY};
    lo[0] = lo[1] = INFINITY;
    *any = 0;
    for (size_t i = 0; i < n; i++) {
        if (viol[i] > 0)
            continue;
        *any = 1;
        for (int o = 0; o < 2; o++) {
            lo[o] = fmin(lo[o], f[2 * i + o]);
            hi[o] = fmax(hi[o], f[2 * i + o]);
        }
    }
    for (int o = 0; o < 2; o++) {
        scale[o] = hi[o] - lo[o];
        if (!(scale[o] > 0))
            scale[o] = fabs(lo[o]) > 0 ? fabs(lo[o]) : 1.0;
    }
}
