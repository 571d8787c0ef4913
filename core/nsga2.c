/*
 * nsga2.c - NSGA-II with Deb's constraint handling (nsga2.h), written from
 * the published descriptions (Deb et al. 2002; Deb 2000 for the constraint
 * rules; Deb & Agrawal 1995 for SBX; Deb & Goyal 1996 for the polynomial
 * mutation).
 *
 * One generation. The population P (N points, with their objectives,
 * violations and aux values) breeds N offspring Q, which the caller
 * evaluates; tell then keeps the best N of P + Q:
 *
 * Survival ((mu + lambda), elitist). The 2N points of P (slots 0..N-1) and Q
 * (N..2N-1) are sorted into fronts by the fast non-dominated sort under
 * constrained domination (qc_pareto_dominates: feasible beats infeasible, the
 * smaller violation wins among infeasible, Pareto domination among feasible
 * or equally violating points). Whole fronts are kept while they fit; of the
 * front that does not, the members with the largest crowding distance
 * (computed within that front; ties: the lower slot, so a parent before an
 * offspring) fill the rest. Survivors keep their slot order. The first tell
 * has no P: the initial population becomes P as it is.
 *
 * Ranks and crowding of P. After survival the rank and the crowding distance
 * (within each front, qc_pareto_crowding: extremes INFINITY, objectives
 * normalised by the front's range) are recomputed on P alone. The ranks are
 * those of P + Q (a survivor is only dominated by points of earlier fronts,
 * all of which survived); the crowding of the front cut by the survival is
 * that of its survivors.
 *
 * Breeding. The offspring come in pairs, ceil(N/2) pairs (an odd N drops the
 * last pair's second child). Each parent is the winner of a constrained
 * binary tournament (qc_nsga2_tournament) between the next two entries of a
 * random permutation of P; the permutation is drawn afresh at the start of
 * each generation and whenever fewer than two entries remain. With N a
 * multiple of 4 this is Deb's scheme: two permutations per generation, every
 * member in exactly two tournaments. Each pair is crossed by SBX (eta_c,
 * p_c) and each child then mutated (eta_m, p_m).
 *
 * Randomness, in order. create: the initial population, point by point,
 * variable by variable, uniform in the bounds. tell (after survival, which
 * draws nothing): per pair, the permutation draws when one is due, the two
 * tournaments (each draws only on a full tie), the SBX draws, the first
 * child's mutation draws, then the second child's. Evaluation draws nothing.
 *
 * Archive. The rank-0 members of P after each tell, exact duplicates (equal
 * objectives and violation) dropped, in slot order. The population holds at
 * most N of them, so the front handed to the pipeline holds at most
 * robust.particles points (robust.archive is a MOQPSO setting).
 *
 * Checkpoint: P, the pending offspring, the generator and the counters;
 * ranks, crowding and the archive are functions of P and are recomputed on
 * load, which gives bit-identical values.
 *
 * Memory: everything is allocated at create (the domination matrix as bits,
 * 2N x 2N); tell allocates nothing. Not thread-safe per object; distinct
 * objects are independent.
 */
#include "nsga2.h"
#include "mutation.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "pareto.h"
#include "qc_limits.h"

#define MAX_AUX 8

static const char nsga2_magic[8] = "qcnsg-1"; /* checkpoint magic and version */

/* Workspace of the non-dominated sort and crowding over up to cap points. */
typedef struct sortws {
    size_t cap, words; /* words: 64-bit words per row of dom */
    uint64_t *dom;     /* cap x words: bit q of row p set when p dominates q */
    int *count;        /* cap: how many points dominate each one */
    size_t *cur, *next;
    double *ff;   /* 2 x cap: objectives of one front */
    double *fc;   /* cap: their crowding */
    size_t *fidx; /* cap: slot of each front member / crowding workspace */
    size_t *cidx; /* cap */
} sortws;

struct qc_nsga2 {
    qc_nsga2_params p; /* lo, hi point at the copies below */
    long max_gen;      /* generations evaluated in all */
    double *lo, *hi;   /* dim */

    /* P + Q: slots [0, n) are P, [n, 2n) the offspring just told. */
    double *ux, *uf, *uv, *uaux; /* 2n rows of dim, 2, 1, naux */
    int *urank;
    double *ucrowd;
    unsigned char *keep;
    size_t *order;

    double *x; /* n x dim pending offspring (or the initial population) */

    int *rank;      /* n: of P */
    double *crowd;  /* n */
    size_t *perm;   /* n */
    size_t perm_at; /* next unused entry of perm */

    size_t k;                    /* archive size */
    double *ax, *af, *av, *aaux; /* n rows */

    sortws ws;
    long iter, sims;
    int done;
    qc_rng rng;
};

/* --- sorting and crowding ---------------------------------------------------- */

static void sortws_free(sortws *w)
{
    free(w->dom);
    free(w->count);
    free(w->cur);
    free(w->next);
    free(w->ff);
    free(w->fc);
    free(w->fidx);
    free(w->cidx);
    memset(w, 0, sizeof *w);
}

static int sortws_init(sortws *w, size_t cap)
{
    memset(w, 0, sizeof *w);
    w->cap = cap ? cap : 1;
    w->words = (w->cap + 63) / 64;
    w->dom = calloc(w->cap * w->words, sizeof *w->dom);
    w->count = calloc(w->cap, sizeof *w->count);
    w->cur = calloc(w->cap, sizeof *w->cur);
    w->next = calloc(w->cap, sizeof *w->next);
    w->ff = calloc(2 * w->cap, sizeof *w->ff);
    w->fc = calloc(w->cap, sizeof *w->fc);
    w->fidx = calloc(w->cap, sizeof *w->fidx);
    w->cidx = calloc(w->cap, sizeof *w->cidx);
    if (!w->dom || !w->count || !w->cur || !w->next || !w->ff || !w->fc || !w->fidx || !w->cidx) {
        sortws_free(w);
        return -1;
    }
    return 0;
}

/* Deb's fast non-dominated sort: O(m^2) comparisons, then each front peels
 * the next off by lowering the domination counts of those it dominates. */
static int sort_ws(const double *f, const double *v, size_t m, int *rank, sortws *w)
{
    const size_t words = w->words;
    memset(w->dom, 0, m * words * sizeof *w->dom);
    memset(w->count, 0, m * sizeof *w->count);
    for (size_t a = 0; a < m; a++)
        for (size_t b = a + 1; b < m; b++) {
            if (qc_pareto_dominates(f + 2 * a, v[a], f + 2 * b, v[b])) {
                w->dom[a * words + b / 64] |= UINT64_C(1) << (b % 64);
                w->count[b]++;
            } else if (qc_pareto_dominates(f + 2 * b, v[b], f + 2 * a, v[a])) {
                w->dom[b * words + a / 64] |= UINT64_C(1) << (a % 64);
                w->count[a]++;
            }
        }
    size_t nc = 0;
    for (size_t i = 0; i < m; i++)
        if (w->count[i] == 0) {
            rank[i] = 0;
            w->cur[nc++] = i;
        }
    int fronts = 0;
    while (nc > 0) {
        size_t nn = 0;
        for (size_t c = 0; c < nc; c++) {
            const uint64_t *row = w->dom + w->cur[c] * words;
            for (size_t q = 0; q < words; q++) {
                uint64_t bits = row[q];
                while (bits) {
                    size_t j = q * 64 + (size_t)__builtin_ctzll(bits);
                    bits &= bits - 1;
                    if (--w->count[j] == 0) {
                        rank[j] = fronts + 1;
                        w->next[nn++] = j;
                    }
                }
            }
        }
        fronts++;
        size_t *t = w->cur;
        w->cur = w->next;
        w->next = t;
        nc = nn;
    }
    return fronts;
}

/* Crowding within each of the `fronts` fronts given by rank. */
static void crowding_ws(const double *f, const int *rank, size_t m, int fronts, double *crowd,
                        sortws *w)
{
    for (int r = 0; r < fronts; r++) {
        size_t c = 0;
        for (size_t i = 0; i < m; i++)
            if (rank[i] == r) {
                w->fidx[c] = i;
                w->ff[2 * c] = f[2 * i];
                w->ff[2 * c + 1] = f[2 * i + 1];
                c++;
            }
        qc_pareto_crowding_ws(w->ff, c, w->fc, w->cidx);
        for (size_t j = 0; j < c; j++)
            crowd[w->fidx[j]] = w->fc[j];
    }
}

int qc_nsga2_rank(const double *f, const double *viol, size_t m, int *rank)
{
    sortws w;
    if (sortws_init(&w, m) != 0)
        return -1;
    int fronts = sort_ws(f, viol, m, rank, &w);
    sortws_free(&w);
    return fronts;
}

int qc_nsga2_crowding(const double *f, const int *rank, size_t m, double *crowd)
{
    sortws w;
    if (sortws_init(&w, m) != 0)
        return -1;
    int fronts = 0;
    for (size_t i = 0; i < m; i++)
        if (rank[i] + 1 > fronts)
            fronts = rank[i] + 1;
    crowding_ws(f, rank, m, fronts, crowd, &w);
    sortws_free(&w);
    return 0;
}

/* --- operators --------------------------------------------------------------- */

size_t qc_nsga2_tournament(size_t a, size_t b, const double *viol, const int *rank,
                           const double *crowd, qc_rng *rng)
{
    const int fa = viol[a] <= 0, fb = viol[b] <= 0;
    if (fa != fb)
        return fa ? a : b;
    if (!fa && viol[a] != viol[b])
        return viol[a] < viol[b] ? a : b;
    if (rank[a] != rank[b])
        return rank[a] < rank[b] ? a : b;
    if (crowd[a] != crowd[b])
        return crowd[a] > crowd[b] ? a : b;
    return qc_rng_uniform(rng) < 0.5 ? a : b;
}

/* The spread factor of SBX for a random u, bounded so that the child stays
 * on its side within the distance `room` (in units of the parents' gap). */
static double sbx_betaq(double u, double room, double eta)
{
    double beta = 1.0 + 2.0 * room;
    double alpha = 2.0 - pow(beta, -(eta + 1.0));
    if (u <= 1.0 / alpha)
        return pow(u * alpha, 1.0 / (eta + 1.0));
    return pow(1.0 / (2.0 - u * alpha), 1.0 / (eta + 1.0));
}

static double clamp(double y, double lo, double hi)
{
    return y < lo ? lo : y > hi ? hi : y;
}

void qc_nsga2_sbx(const double *p1, const double *p2, const double *lo, const double *hi, int dim,
                  double eta_c, double p_c, qc_rng *rng, double *c1, double *c2)
{
    memcpy(c1, p1, (size_t)dim * sizeof *c1);
    memcpy(c2, p2, (size_t)dim * sizeof *c2);
    if (!(qc_rng_uniform(rng) < p_c))
        return;
    for (int d = 0; d < dim; d++) {
        if (!(qc_rng_uniform(rng) < 0.5) || !(fabs(p1[d] - p2[d]) > 1e-14))
            continue;
        const double y1 = fmin(p1[d], p2[d]), y2 = fmax(p1[d], p2[d]), gap = y2 - y1;
        const double u = qc_rng_uniform(rng);
        double a = 0.5 * ((y1 + y2) - sbx_betaq(u, (y1 - lo[d]) / gap, eta_c) * gap);
        double b = 0.5 * ((y1 + y2) + sbx_betaq(u, (hi[d] - y2) / gap, eta_c) * gap);
        a = clamp(a, lo[d], hi[d]);
        b = clamp(b, lo[d], hi[d]);
        if (qc_rng_uniform(rng) < 0.5) {
            c1[d] = a;
            c2[d] = b;
        } else {
            c1[d] = b;
            c2[d] = a;
        }
    }
}

void qc_nsga2_mutate(double *x, const double *lo, const double *hi, int dim, double eta_m,
                     double p_m, qc_rng *rng)
{
    for (int d = 0; d < dim; d++) {
        if (!(qc_rng_uniform(rng) < p_m))
            continue;
        x[d] = qc_mutation_poly(x[d], lo[d], hi[d], eta_m, qc_rng_uniform(rng));
    }
}

/* --- parameters and allocation ---------------------------------------------- */

qc_nsga2_params qc_nsga2_deb(int dim, const double *lo, const double *hi)
{
    qc_nsga2_params p = {.dim = dim,
                         .lo = lo,
                         .hi = hi,
                         .cost = 1,
                         .eta_c = 20.0,
                         .p_c = 0.9,
                         .eta_m = 20.0,
                         .p_m = dim > 0 ? 1.0 / dim : 1.0};
    return p;
}

static int in01(double v)
{
    return isfinite(v) && v >= 0.0 && v <= 1.0;
}

static int validate(const qc_nsga2_params *p, qc_error *err)
{
    if (!p)
        return qc_fail(err, QC_EINVAL, NULL, "no parameters");
    if (p->dim < 1 || p->dim > QC_MAX_DIMENSIONS)
        return qc_fail(err, QC_EINVAL, "/dimensions", "dimensions must be 1..%d, got %d",
                       QC_MAX_DIMENSIONS, p->dim);
    if (!p->lo || !p->hi)
        return qc_fail(err, QC_EINVAL, "/bounds", "bounds are missing");
    for (int d = 0; d < p->dim; d++)
        if (!isfinite(p->lo[d]) || !isfinite(p->hi[d]) || !(p->lo[d] < p->hi[d]))
            return qc_fail(err, QC_EINVAL, "/bounds",
                           "bounds of variable %d must be finite with lo < hi", d);
    if (p->population < 2 || p->population > QC_MAX_PARTICLES)
        return qc_fail(err, QC_EINVAL, "/robust/particles", "population must be 2..%d",
                       QC_MAX_PARTICLES);
    if (p->cost < 1 || p->cost > QC_MAX_BUDGET)
        return qc_fail(err, QC_EINVAL, NULL, "cost per evaluation must be 1..%d simulations",
                       QC_MAX_BUDGET);
    if (p->naux < 0 || p->naux > MAX_AUX)
        return qc_fail(err, QC_EINVAL, NULL, "naux must be 0..%d", MAX_AUX);
    if (p->budget > QC_MAX_BUDGET)
        return qc_fail(err, QC_EINVAL, "/robust/budget", "budget must be at most %d",
                       QC_MAX_BUDGET);
    if ((long long)p->budget < (long long)p->cost * p->population)
        return qc_fail(err, QC_EINVAL, "/robust/budget",
                       "budget %ld is less than one generation (%lld simulations)", p->budget,
                       (long long)p->cost * p->population);
    if (!isfinite(p->eta_c) || p->eta_c < 0 || p->eta_c > 1000 || !isfinite(p->eta_m) ||
        p->eta_m < 0 || p->eta_m > 1000)
        return qc_fail(err, QC_EINVAL, NULL, "distribution indices must be in [0, 1000]");
    if (!in01(p->p_c) || !in01(p->p_m))
        return qc_fail(err, QC_EINVAL, NULL, "probabilities must be in [0, 1]");
    return QC_OK;
}

void qc_nsga2_free(qc_nsga2 *o)
{
    if (!o)
        return;
    free(o->lo);
    free(o->hi);
    free(o->ux);
    free(o->uf);
    free(o->uv);
    free(o->uaux);
    free(o->urank);
    free(o->ucrowd);
    free(o->keep);
    free(o->order);
    free(o->x);
    free(o->rank);
    free(o->crowd);
    free(o->perm);
    free(o->ax);
    free(o->af);
    free(o->av);
    free(o->aaux);
    sortws_free(&o->ws);
    free(o);
}

/* The object for valid params, every array allocated and zeroed. */
static qc_nsga2 *alloc_state(const qc_nsga2_params *p)
{
    qc_nsga2 *o = calloc(1, sizeof *o);
    if (!o)
        return NULL;
    const size_t dim = (size_t)p->dim, n = (size_t)p->population, na = (size_t)p->naux;
    o->p = *p;
    o->max_gen = p->budget / (p->cost * p->population);
    o->lo = calloc(dim, sizeof *o->lo);
    o->hi = calloc(dim, sizeof *o->hi);
    o->ux = calloc(2 * n * dim, sizeof *o->ux);
    o->uf = calloc(4 * n, sizeof *o->uf);
    o->uv = calloc(2 * n, sizeof *o->uv);
    o->uaux = na ? calloc(2 * n * na, sizeof *o->uaux) : NULL;
    o->urank = calloc(2 * n, sizeof *o->urank);
    o->ucrowd = calloc(2 * n, sizeof *o->ucrowd);
    o->keep = calloc(2 * n, sizeof *o->keep);
    o->order = calloc(2 * n, sizeof *o->order);
    o->x = calloc(n * dim, sizeof *o->x);
    o->rank = calloc(n, sizeof *o->rank);
    o->crowd = calloc(n, sizeof *o->crowd);
    o->perm = calloc(n, sizeof *o->perm);
    o->ax = calloc(n * dim, sizeof *o->ax);
    o->af = calloc(2 * n, sizeof *o->af);
    o->av = calloc(n, sizeof *o->av);
    o->aaux = na ? calloc(n * na, sizeof *o->aaux) : NULL;
    int ws = sortws_init(&o->ws, 2 * n);
    if (ws != 0 || !o->lo || !o->hi || !o->ux || !o->uf || !o->uv || (na && !o->uaux) ||
        !o->urank || !o->ucrowd || !o->keep || !o->order || !o->x || !o->rank || !o->crowd ||
        !o->perm || !o->ax || !o->af || !o->av || (na && !o->aaux)) {
        qc_nsga2_free(o);
        return NULL;
    }
    memcpy(o->lo, p->lo, dim * sizeof *o->lo);
    memcpy(o->hi, p->hi, dim * sizeof *o->hi);
    o->p.lo = o->lo;
    o->p.hi = o->hi;
    return o;
}

int qc_nsga2_create(const qc_nsga2_params *p, unsigned long long seed, qc_nsga2 **out,
                    qc_error *err)
{
    int rc = validate(p, err);
    *out = NULL;
    if (rc != QC_OK)
        return rc;
    qc_nsga2 *o = alloc_state(p);
    if (!o)
        return qc_fail(err, QC_ENOMEM, NULL, "out of memory for a population of %d", p->population);
    qc_rng_seed(&o->rng, seed);
    const int dim = p->dim;
    for (int i = 0; i < p->population; i++)
        for (int d = 0; d < dim; d++)
            o->x[(size_t)i * dim + d] = o->lo[d] + qc_rng_uniform(&o->rng) * (o->hi[d] - o->lo[d]);
    *out = o;
    return QC_OK;
}

/* --- one generation ---------------------------------------------------------- */

static void copy_row(qc_nsga2 *o, size_t to, size_t from)
{
    const size_t dim = (size_t)o->p.dim, na = (size_t)o->p.naux;
    if (to == from)
        return;
    memcpy(o->ux + to * dim, o->ux + from * dim, dim * sizeof *o->ux);
    o->uf[2 * to] = o->uf[2 * from];
    o->uf[2 * to + 1] = o->uf[2 * from + 1];
    o->uv[to] = o->uv[from];
    if (na)
        memcpy(o->uaux + to * na, o->uaux + from * na, na * sizeof *o->uaux);
}

/* Keep the best n of the m = 2n union slots, compacted into [0, n). */
static void survive(qc_nsga2 *o, size_t m)
{
    const size_t n = (size_t)o->p.population;
    int fronts = sort_ws(o->uf, o->uv, m, o->urank, &o->ws);
    size_t kept = 0;
    memset(o->keep, 0, m * sizeof *o->keep);
    for (int r = 0; r < fronts && kept < n; r++) {
        size_t c = 0;
        for (size_t i = 0; i < m; i++)
            if (o->urank[i] == r)
                o->order[c++] = i;
        if (kept + c <= n) {
            for (size_t j = 0; j < c; j++)
                o->keep[o->order[j]] = 1;
            kept += c;
            continue;
        }
        /* The cut front: crowding within it, the largest first. */
        for (size_t j = 0; j < c; j++) {
            o->ws.ff[2 * j] = o->uf[2 * o->order[j]];
            o->ws.ff[2 * j + 1] = o->uf[2 * o->order[j] + 1];
        }
        qc_pareto_crowding_ws(o->ws.ff, c, o->ws.fc, o->ws.cidx);
        while (kept < n) {
            size_t best = SIZE_MAX;
            for (size_t j = 0; j < c; j++)
                if (!o->keep[o->order[j]] && (best == SIZE_MAX || o->ws.fc[j] > o->ws.fc[best]))
                    best = j;
            o->keep[o->order[best]] = 1;
            kept++;
        }
    }
    size_t s = 0;
    for (size_t i = 0; i < m; i++)
        if (o->keep[i])
            copy_row(o, s++, i);
}

/* Ranks, crowding and archive of P = union slots [0, n). */
static void describe_population(qc_nsga2 *o)
{
    const size_t n = (size_t)o->p.population, dim = (size_t)o->p.dim, na = (size_t)o->p.naux;
    int fronts = sort_ws(o->uf, o->uv, n, o->rank, &o->ws);
    crowding_ws(o->uf, o->rank, n, fronts, o->crowd, &o->ws);
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        if (o->rank[i] != 0)
            continue;
        int dup = 0;
        for (size_t j = 0; j < k && !dup; j++)
            dup = o->af[2 * j] == o->uf[2 * i] && o->af[2 * j + 1] == o->uf[2 * i + 1] &&
                  o->av[j] == o->uv[i];
        if (dup)
            continue;
        memcpy(o->ax + k * dim, o->ux + i * dim, dim * sizeof *o->ax);
        o->af[2 * k] = o->uf[2 * i];
        o->af[2 * k + 1] = o->uf[2 * i + 1];
        o->av[k] = o->uv[i];
        if (na)
            memcpy(o->aaux + k * na, o->uaux + i * na, na * sizeof *o->aaux);
        k++;
    }
    o->k = k;
}

/* The next entry of the tournament permutation, drawing a fresh one when
 * fewer than two remain (Fisher-Yates from the identity). */
static size_t next_pair_start(qc_nsga2 *o)
{
    const size_t n = (size_t)o->p.population;
    if (o->perm_at + 2 > n) {
        for (size_t i = 0; i < n; i++)
            o->perm[i] = i;
        for (size_t i = n - 1; i > 0; i--) {
            size_t j = (size_t)qc_rng_below(&o->rng, i + 1);
            size_t t = o->perm[i];
            o->perm[i] = o->perm[j];
            o->perm[j] = t;
        }
        o->perm_at = 0;
    }
    size_t at = o->perm_at;
    o->perm_at += 2;
    return at;
}

static size_t select_parent(qc_nsga2 *o)
{
    size_t at = next_pair_start(o);
    return qc_nsga2_tournament(o->perm[at], o->perm[at + 1], o->uv, o->rank, o->crowd, &o->rng);
}

static void breed(qc_nsga2 *o)
{
    const size_t n = (size_t)o->p.population, dim = (size_t)o->p.dim;
    double *c1 = o->ux + n * dim, *c2 = c1 + dim; /* union slots n, n + 1: free scratch now */
    o->perm_at = n;                               /* a fresh permutation each generation */
    for (size_t pair = 0; 2 * pair < n; pair++) {
        size_t a = select_parent(o), b = select_parent(o);
        qc_nsga2_sbx(o->ux + a * dim, o->ux + b * dim, o->lo, o->hi, o->p.dim, o->p.eta_c, o->p.p_c,
                     &o->rng, c1, c2);
        qc_nsga2_mutate(c1, o->lo, o->hi, o->p.dim, o->p.eta_m, o->p.p_m, &o->rng);
        qc_nsga2_mutate(c2, o->lo, o->hi, o->p.dim, o->p.eta_m, o->p.p_m, &o->rng);
        memcpy(o->x + 2 * pair * dim, c1, dim * sizeof *c1);
        if (2 * pair + 1 < n)
            memcpy(o->x + (2 * pair + 1) * dim, c2, dim * sizeof *c2);
    }
}

/* --- ask / tell -------------------------------------------------------------- */

const double *qc_nsga2_ask(const qc_nsga2 *o, size_t *n)
{
    if (o->done) {
        *n = 0;
        return NULL;
    }
    *n = (size_t)o->p.population;
    return o->x;
}

int qc_nsga2_tell(qc_nsga2 *o, const double *f, const double *viol, const double *aux,
                  qc_error *err)
{
    const size_t n = (size_t)o->p.population, dim = (size_t)o->p.dim, na = (size_t)o->p.naux;
    if (o->done)
        return qc_fail(err, QC_EINVAL, NULL, "the optimizer has finished; nothing was asked");
    if (!f || !viol || (na && !aux))
        return qc_fail(err, QC_EINVAL, NULL, "objectives, violations or aux values missing");
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(f[2 * i]) || !isfinite(f[2 * i + 1]) || !isfinite(viol[i]))
            return qc_fail(err, QC_ENUMERIC, NULL,
                           "evaluation %zu is not finite (f %g %g, viol %g)", i, f[2 * i],
                           f[2 * i + 1], viol[i]);
        if (viol[i] < 0)
            return qc_fail(err, QC_EINVAL, NULL, "evaluation %zu has a negative violation %g", i,
                           viol[i]);
    }
    /* The told points go to the offspring slots [n, 2n) (the initial
     * population straight to [0, n)). */
    const size_t base = o->iter == 0 ? 0 : n;
    memcpy(o->ux + base * dim, o->x, n * dim * sizeof *o->ux);
    memcpy(o->uf + 2 * base, f, 2 * n * sizeof *o->uf);
    memcpy(o->uv + base, viol, n * sizeof *o->uv);
    if (na)
        memcpy(o->uaux + base * na, aux, n * na * sizeof *o->uaux);
    if (o->iter > 0)
        survive(o, 2 * n);
    describe_population(o);
    o->iter++;
    o->sims += o->p.cost * o->p.population;
    if (o->iter >= o->max_gen) {
        o->done = 1;
        return QC_OK;
    }
    breed(o);
    return QC_CONTINUE;
}

/* --- queries ----------------------------------------------------------------- */

long qc_nsga2_iteration(const qc_nsga2 *o)
{
    return o->iter;
}

long qc_nsga2_simulations(const qc_nsga2 *o)
{
    return o->sims;
}

long qc_nsga2_budget_used_max(const qc_nsga2 *o)
{
    return o->max_gen * o->p.population * o->p.cost;
}

size_t qc_nsga2_archive_size(const qc_nsga2 *o)
{
    return o->k;
}

const double *qc_nsga2_archive_x(const qc_nsga2 *o)
{
    return o->ax;
}

const double *qc_nsga2_archive_f(const qc_nsga2 *o)
{
    return o->af;
}

const double *qc_nsga2_archive_viol(const qc_nsga2 *o)
{
    return o->av;
}

const double *qc_nsga2_archive_aux(const qc_nsga2 *o)
{
    return o->aaux;
}

/* --- checkpoints ------------------------------------------------------------- */

static void put_params(qc_buf *b, const qc_nsga2_params *p)
{
    qc_buf_put_i64(b, p->dim);
    qc_buf_put_f64s(b, p->lo, (size_t)p->dim);
    qc_buf_put_f64s(b, p->hi, (size_t)p->dim);
    qc_buf_put_i64(b, p->population);
    qc_buf_put_i64(b, p->budget);
    qc_buf_put_i64(b, p->cost);
    qc_buf_put_i64(b, p->naux);
    qc_buf_put_f64(b, p->eta_c);
    qc_buf_put_f64(b, p->p_c);
    qc_buf_put_f64(b, p->eta_m);
    qc_buf_put_f64(b, p->p_m);
}

int qc_nsga2_save(const qc_nsga2 *o, qc_buf *b)
{
    const size_t n = (size_t)o->p.population, dim = (size_t)o->p.dim, na = (size_t)o->p.naux;
    qc_buf_put(b, nsga2_magic, sizeof nsga2_magic);
    put_params(b, &o->p);
    qc_buf_put_i64(b, o->iter);
    qc_buf_put_i64(b, o->sims);
    qc_buf_put_i64(b, o->done);
    for (int j = 0; j < 4; j++)
        qc_buf_put_u64(b, o->rng.s[j]);
    qc_buf_put_f64s(b, o->x, n * dim);
    if (o->iter > 0) {
        qc_buf_put_f64s(b, o->ux, n * dim);
        qc_buf_put_f64s(b, o->uf, 2 * n);
        qc_buf_put_f64s(b, o->uv, n);
        if (na)
            qc_buf_put_f64s(b, o->uaux, n * na);
    }
    return b->failed ? QC_ENOMEM : QC_OK;
}

static int all_finite(const double *v, size_t n)
{
    for (size_t j = 0; j < n; j++)
        if (!isfinite(v[j]))
            return 0;
    return 1;
}

static int all_within(const double *x, size_t n, int dim, const double *lo, const double *hi)
{
    for (size_t i = 0; i < n; i++)
        for (int d = 0; d < dim; d++) {
            double v = x[i * (size_t)dim + d];
            if (!(v >= lo[d] && v <= hi[d]))
                return 0;
        }
    return 1;
}

int qc_nsga2_load(const qc_nsga2_params *p, qc_reader *r, qc_nsga2 **out, qc_error *err)
{
    char magic[sizeof nsga2_magic];
    int rc = validate(p, err);
    *out = NULL;
    if (rc != QC_OK)
        return rc;
    qc_reader_get(r, magic, sizeof magic);
    if (r->failed || memcmp(magic, nsga2_magic, sizeof magic) != 0)
        return qc_fail(err, QC_EFORMAT, NULL, "not an NSGA-II checkpoint of this version");
    qc_buf echo;
    qc_buf_init(&echo);
    put_params(&echo, p);
    if (echo.failed) {
        qc_buf_free(&echo);
        return qc_fail(err, QC_ENOMEM, NULL, "out of memory checking a checkpoint");
    }
    int same = r->len - r->pos >= echo.len && memcmp(r->data + r->pos, echo.data, echo.len) == 0;
    if (same)
        r->pos += echo.len;
    qc_buf_free(&echo);
    if (!same)
        return qc_fail(err, QC_EFORMAT, NULL,
                       "the NSGA-II checkpoint was made with other parameters (or is truncated)");
    qc_nsga2 *o = alloc_state(p);
    if (!o)
        return qc_fail(err, QC_ENOMEM, NULL, "out of memory loading an NSGA-II checkpoint");
    const size_t n = (size_t)p->population, dim = (size_t)p->dim, na = (size_t)p->naux;
    int64_t iter = qc_reader_i64(r), sims = qc_reader_i64(r), done = qc_reader_i64(r);
    for (int j = 0; j < 4; j++)
        o->rng.s[j] = qc_reader_u64(r);
    qc_reader_f64s(r, o->x, n * dim);
    if (!r->failed && iter > 0) {
        qc_reader_f64s(r, o->ux, n * dim);
        qc_reader_f64s(r, o->uf, 2 * n);
        qc_reader_f64s(r, o->uv, n);
        if (na)
            qc_reader_f64s(r, o->uaux, n * na);
    }
    int ok = !r->failed && iter >= 0 && iter <= o->max_gen &&
             sims == iter * p->population * p->cost && done == (iter == o->max_gen) &&
             (o->rng.s[0] | o->rng.s[1] | o->rng.s[2] | o->rng.s[3]) &&
             all_within(o->x, n, p->dim, o->lo, o->hi) &&
             (iter == 0 || all_within(o->ux, n, p->dim, o->lo, o->hi)) &&
             all_finite(o->uf, 2 * n) && all_finite(o->uv, n);
    for (size_t i = 0; ok && i < n; i++)
        ok = o->uv[i] >= 0;
    if (!ok) {
        qc_nsga2_free(o);
        return qc_fail(err, QC_EFORMAT, NULL,
                       "the NSGA-II checkpoint is truncated or inconsistent");
    }
    o->iter = (long)iter;
    o->sims = (long)sims;
    o->done = (int)done;
    if (o->iter > 0)
        describe_population(o);
    *out = o;
    return QC_OK;
}
