/*
 * pso.c - single-objective constrained PSO for the deterministic design
 * (NUMERICS.md section 5, ANCHORS.md section 2), as an ask/tell object.
 *
 * Update, per particle i and dimension d (global-best topology):
 *     v <- chi * (w v + c1 r1 (pbest - x) + c2 r2 (gbest - x)),  r1, r2 ~ U(0,1)
 *     stalled particles: v <- v + alpha_k r (ub - lb),         r ~ U(-1,1)
 *     v <- clamp(v, -(ub - lb), ub - lb);  x <- x + v
 *     x outside [lb, ub]: x <- the bound, v <- 0 (on that dimension only)
 * chi is Clerc & Kennedy's constriction 2 / |2 - phi - sqrt(phi^2 - 4 phi)| for
 * phi = c1 + c2 > 4 (0.868 for the paper's 2.01 + 2.01), and 1 for phi <= 4
 * (the formula has no real value there). It multiplies the inertia too: the
 * paper's w = 0.9 with c1 = c2 = 2.01 diverges without it.
 *
 * Turbulence (our reading of the paper's "turbulence generator 0.8, decay
 * 0.99"): alpha_k = turbulence * turbulence_decay^k, k the number of swarm
 * evaluations so far. A particle whose personal best has not improved for
 * `stall` consecutive evaluations gets the kick on every dimension and its
 * stall count restarts, so a particle that stays stuck is kicked again every
 * `stall` iterations, with a smaller amplitude each time.
 *
 * Ranking is the feasibility rule: feasible (viol = 0) beats infeasible, two
 * feasible points compare by objective, two infeasible ones by violation.
 * "Improved" means strictly better under that rule.
 *
 * Stop: after every swarm evaluation t the best objective is recorded (NaN
 * while no feasible point is known). The run converges at t when the value
 * recorded at t - tol_window is feasible and |best_t - best_{t-W}| <
 * tol |best_{t-W}| (strictly: tol = 0 never stops early). It also stops when
 * the next swarm evaluation would exceed the budget. The record is a ring of
 * min(W, T) + 1 values, T the most swarm evaluations the budget allows (a
 * window longer than the run can never complete, so no more is kept).
 * Caution, measured: with the paper's turbulence the best can stand still
 * for 50 iterations while the kicks are still large (alpha_k (ub - lb) is
 * half the range at k = 50), so the default tol 1e-3 over 50 may stop a run
 * early (tests/core/test_pso.c, test_paper_settings).
 *
 * Initial swarm: x ~ U(lb, ub); v = (U(lb, ub) - x) / 2 (SPSO 2007), so the
 * first move stays inside the box.
 *
 * Randomness: all draws come from the object's qc_rng in a fixed order: in
 * create, x then v, particle by particle, dimension by dimension; in tell,
 * per particle, r1 and r2 per dimension, then the kick draws if it stalls.
 * Evaluation draws nothing, so how the caller evaluates is irrelevant.
 *
 * Memory: every array is allocated in create (or load); tell allocates
 * nothing. Not thread-safe per object; distinct objects are independent.
 */
#include "pso.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "qc_limits.h"
#include "rng.h"

static const char pso_magic[8] = "qcpso-1"; /* checkpoint magic and version */

struct qc_pso {
    int dim, n;
    qc_pso_spec spec;
    long cost;
    long max_iter; /* T: swarm evaluations the budget allows */
    double chi;
    double *lo, *hi; /* dim */
    double *x, *v;   /* n x dim: pending positions and their velocities */
    double *px;      /* n x dim personal bests */
    double *pf, *pv; /* n: personal best objective and violation */
    int64_t *stall;  /* n: evaluations since the personal best last improved */
    double *gx;      /* dim: global best */
    double gf, gv;
    int has_best;
    double *ring; /* ring_len: best feasible objective after each evaluation */
    size_t ring_len;
    long iter, sims;
    int done, converged;
    qc_rng rng;
};

/* --- parameters ------------------------------------------------------------ */

static int finite_in(double v, double a, double b)
{
    return isfinite(v) && v >= a && v <= b;
}

static int validate(const qc_pso_params *p, qc_error *err)
{
    const qc_pso_spec *s;
    if (!p)
        return qc_fail(err, QC_EINVAL, NULL, "no parameters");
    s = &p->spec;
    if (p->dim < 1 || p->dim > QC_MAX_DIMENSIONS)
        return qc_fail(err, QC_EINVAL, "/dimensions", "dimensions must be 1..%d, got %d",
                       QC_MAX_DIMENSIONS, p->dim);
    if (!p->lo || !p->hi)
        return qc_fail(err, QC_EINVAL, "/bounds", "bounds are missing");
    for (int d = 0; d < p->dim; d++)
        if (!isfinite(p->lo[d]) || !isfinite(p->hi[d]) || !(p->lo[d] < p->hi[d]))
            return qc_fail(err, QC_EINVAL, "/bounds",
                           "bounds of variable %d must be finite with lo < hi", d);
    if (p->cost < 1 || p->cost > QC_MAX_BUDGET)
        return qc_fail(err, QC_EINVAL, NULL, "cost per evaluation must be 1..%d simulations",
                       QC_MAX_BUDGET);
    if (s->particles < 1 || s->particles > QC_MAX_PARTICLES)
        return qc_fail(err, QC_EINVAL, "/deterministic/particles", "particles must be 1..%d",
                       QC_MAX_PARTICLES);
    if (s->budget > QC_MAX_BUDGET)
        return qc_fail(err, QC_EINVAL, "/deterministic/budget", "budget must be at most %d",
                       QC_MAX_BUDGET);
    if ((long long)s->budget < (long long)p->cost * s->particles)
        return qc_fail(err, QC_EINVAL, "/deterministic/budget",
                       "budget %ld is less than one swarm evaluation (%lld simulations)", s->budget,
                       (long long)p->cost * s->particles);
    if (!finite_in(s->inertia, 0.0, 1e6))
        return qc_fail(err, QC_EINVAL, "/deterministic/inertia", "inertia must be >= 0");
    if (!finite_in(s->c1, 0.0, 1e6))
        return qc_fail(err, QC_EINVAL, "/deterministic/c1", "c1 must be >= 0");
    if (!finite_in(s->c2, 0.0, 1e6))
        return qc_fail(err, QC_EINVAL, "/deterministic/c2", "c2 must be >= 0");
    if (!finite_in(s->turbulence, 0.0, 1e6))
        return qc_fail(err, QC_EINVAL, "/deterministic/turbulence", "turbulence must be >= 0");
    if (!finite_in(s->turbulence_decay, 0.0, 1.0))
        return qc_fail(err, QC_EINVAL, "/deterministic/turbulence_decay",
                       "turbulence_decay must be in [0, 1]");
    if (!finite_in(s->tol, 0.0, 1e6))
        return qc_fail(err, QC_EINVAL, "/deterministic/tol", "tol must be >= 0");
    if (s->tol_window < 1)
        return qc_fail(err, QC_EINVAL, "/deterministic/tol_window", "tol_window must be >= 1");
    if (s->stall < 1)
        return qc_fail(err, QC_EINVAL, "/deterministic/stall", "stall must be >= 1");
    return QC_OK;
}

/* Clerc-Kennedy constriction for phi = c1 + c2; 1 when phi <= 4. */
static double constriction(double c1, double c2)
{
    double phi = c1 + c2;
    if (phi <= 4.0)
        return 1.0;
    return 2.0 / fabs(2.0 - phi - sqrt(phi * phi - 4.0 * phi));
}

/* --- allocation ------------------------------------------------------------ */

void qc_pso_free(qc_pso *o)
{
    if (!o)
        return;
    free(o->lo);
    free(o->hi);
    free(o->x);
    free(o->v);
    free(o->px);
    free(o->pf);
    free(o->pv);
    free(o->stall);
    free(o->gx);
    free(o->ring);
    free(o);
}

/* The object for valid params with every array allocated (contents: bounds
 * and derived constants only). NULL when out of memory. */
static qc_pso *alloc_state(const qc_pso_params *p)
{
    qc_pso *o = calloc(1, sizeof *o);
    if (!o)
        return NULL;
    size_t dim = (size_t)p->dim, n = (size_t)p->spec.particles;
    o->dim = p->dim;
    o->n = p->spec.particles;
    o->spec = p->spec;
    o->cost = p->cost;
    o->max_iter = p->spec.budget / (p->cost * p->spec.particles);
    o->chi = constriction(p->spec.c1, p->spec.c2);
    o->ring_len = (size_t)(p->spec.tol_window < o->max_iter ? p->spec.tol_window : o->max_iter) + 1;
    o->lo = malloc(dim * sizeof *o->lo);
    o->hi = malloc(dim * sizeof *o->hi);
    o->x = calloc(n * dim, sizeof *o->x);
    o->v = calloc(n * dim, sizeof *o->v);
    o->px = calloc(n * dim, sizeof *o->px);
    o->pf = calloc(n, sizeof *o->pf);
    o->pv = calloc(n, sizeof *o->pv);
    o->stall = calloc(n, sizeof *o->stall);
    o->gx = calloc(dim, sizeof *o->gx);
    o->ring = malloc(o->ring_len * sizeof *o->ring);
    if (!o->lo || !o->hi || !o->x || !o->v || !o->px || !o->pf || !o->pv || !o->stall || !o->gx ||
        !o->ring) {
        qc_pso_free(o);
        return NULL;
    }
    memcpy(o->lo, p->lo, dim * sizeof *o->lo);
    memcpy(o->hi, p->hi, dim * sizeof *o->hi);
    for (size_t k = 0; k < o->ring_len; k++)
        o->ring[k] = NAN;
    o->gf = NAN;
    o->gv = NAN;
    return o;
}

int qc_pso_create(const qc_pso_params *p, unsigned long long seed, qc_pso **out, qc_error *err)
{
    int rc = validate(p, err);
    *out = NULL;
    if (rc != QC_OK)
        return rc;
    qc_pso *o = alloc_state(p);
    if (!o)
        return qc_fail(err, QC_ENOMEM, NULL, "out of memory for a swarm of %d particles",
                       p->spec.particles);
    qc_rng_seed(&o->rng, seed);
    for (int i = 0; i < o->n; i++)
        for (int d = 0; d < o->dim; d++)
            o->x[i * o->dim + d] = o->lo[d] + qc_rng_uniform(&o->rng) * (o->hi[d] - o->lo[d]);
    for (int i = 0; i < o->n; i++)
        for (int d = 0; d < o->dim; d++) {
            double y = o->lo[d] + qc_rng_uniform(&o->rng) * (o->hi[d] - o->lo[d]);
            o->v[i * o->dim + d] = 0.5 * (y - o->x[i * o->dim + d]);
        }
    *out = o;
    return QC_OK;
}

/* --- ask / tell ------------------------------------------------------------ */

const double *qc_pso_ask(const qc_pso *o, size_t *n)
{
    if (o->done) {
        *n = 0;
        return NULL;
    }
    *n = (size_t)o->n;
    return o->x;
}

/* a strictly better than b under the feasibility rule. */
static int better(double fa, double va, double fb, double vb)
{
    int a_ok = va <= 0, b_ok = vb <= 0;
    if (a_ok != b_ok)
        return a_ok;
    return a_ok ? fa < fb : va < vb;
}

/* Move every particle (the draws of one iteration, in their fixed order). */
static void move_swarm(qc_pso *o)
{
    const int dim = o->dim;
    const double w = o->spec.inertia, c1 = o->spec.c1, c2 = o->spec.c2, chi = o->chi;
    const double alpha = o->spec.turbulence * pow(o->spec.turbulence_decay, (double)o->iter);
    for (int i = 0; i < o->n; i++) {
        double *x = o->x + (size_t)i * dim, *v = o->v + (size_t)i * dim;
        const double *pb = o->px + (size_t)i * dim;
        for (int d = 0; d < dim; d++) {
            double r1 = qc_rng_uniform(&o->rng), r2 = qc_rng_uniform(&o->rng);
            v[d] = chi * (w * v[d] + c1 * r1 * (pb[d] - x[d]) + c2 * r2 * (o->gx[d] - x[d]));
        }
        if (o->stall[i] >= o->spec.stall) {
            for (int d = 0; d < dim; d++) {
                double r = 2.0 * qc_rng_uniform(&o->rng) - 1.0;
                v[d] += alpha * r * (o->hi[d] - o->lo[d]);
            }
            o->stall[i] = 0;
        }
        for (int d = 0; d < dim; d++) {
            double range = o->hi[d] - o->lo[d];
            if (v[d] > range)
                v[d] = range;
            else if (v[d] < -range)
                v[d] = -range;
            x[d] += v[d];
            if (x[d] < o->lo[d]) {
                x[d] = o->lo[d];
                v[d] = 0.0;
            } else if (x[d] > o->hi[d]) {
                x[d] = o->hi[d];
                v[d] = 0.0;
            }
        }
    }
}

int qc_pso_tell(qc_pso *o, const double *f, const double *viol, qc_error *err)
{
    const size_t n = (size_t)o->n, dim = (size_t)o->dim;
    if (o->done)
        return qc_fail(err, QC_EINVAL, NULL, "the optimizer has finished; nothing was asked");
    if (!f || !viol)
        return qc_fail(err, QC_EINVAL, NULL, "objectives or violations missing");
    /* Check everything first so that a refused tell leaves the state as it was. */
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(f[i]) || isnan(viol[i]) || isinf(viol[i]))
            return qc_fail(err, QC_ENUMERIC, NULL, "evaluation %zu is not finite (f %g, viol %g)",
                           i, f[i], viol[i]);
        if (viol[i] < 0)
            return qc_fail(err, QC_EINVAL, NULL, "evaluation %zu has a negative violation %g", i,
                           viol[i]);
    }

    for (size_t i = 0; i < n; i++) {
        if (o->iter == 0 || better(f[i], viol[i], o->pf[i], o->pv[i])) {
            memcpy(o->px + i * dim, o->x + i * dim, dim * sizeof *o->px);
            o->pf[i] = f[i];
            o->pv[i] = viol[i];
            o->stall[i] = 0;
        } else {
            o->stall[i]++;
        }
        if (!o->has_best || better(o->pf[i], o->pv[i], o->gf, o->gv)) {
            memcpy(o->gx, o->px + i * dim, dim * sizeof *o->gx);
            o->gf = o->pf[i];
            o->gv = o->pv[i];
            o->has_best = 1;
        }
    }
    o->iter++;
    o->sims += o->cost * o->n;

    o->ring[(size_t)o->iter % o->ring_len] = o->gv <= 0 ? o->gf : NAN;
    if (o->iter > o->spec.tol_window) {
        double old = o->ring[(size_t)(o->iter - o->spec.tol_window) % o->ring_len];
        if (!isnan(old) && fabs(o->gf - old) < o->spec.tol * fabs(old)) {
            o->converged = 1;
            o->done = 1;
            return QC_OK;
        }
    }
    if (o->iter >= o->max_iter) {
        o->done = 1;
        return QC_OK;
    }
    move_swarm(o);
    return QC_CONTINUE;
}

/* --- queries --------------------------------------------------------------- */

long qc_pso_iteration(const qc_pso *o)
{
    return o->iter;
}

long qc_pso_simulations(const qc_pso *o)
{
    return o->sims;
}

long qc_pso_budget_used_max(const qc_pso *o)
{
    return o->max_iter * o->n * o->cost;
}

const double *qc_pso_best(const qc_pso *o, double *f, double *viol)
{
    if (f)
        *f = o->gf;
    if (viol)
        *viol = o->gv;
    return o->has_best ? o->gx : NULL;
}

int qc_pso_converged(const qc_pso *o)
{
    return o->converged;
}

/* --- checkpoints ----------------------------------------------------------- */

/* The parameters as bytes: saved first, and compared byte for byte on load so
 * that a checkpoint only resumes the run it came from. */
static void put_params(qc_buf *b, const qc_pso_params *p)
{
    const qc_pso_spec *s = &p->spec;
    qc_buf_put_i64(b, p->dim);
    qc_buf_put_f64s(b, p->lo, (size_t)p->dim);
    qc_buf_put_f64s(b, p->hi, (size_t)p->dim);
    qc_buf_put_i64(b, p->cost);
    qc_buf_put_i64(b, s->particles);
    qc_buf_put_i64(b, s->budget);
    qc_buf_put_f64(b, s->inertia);
    qc_buf_put_f64(b, s->c1);
    qc_buf_put_f64(b, s->c2);
    qc_buf_put_f64(b, s->turbulence);
    qc_buf_put_f64(b, s->turbulence_decay);
    qc_buf_put_f64(b, s->tol);
    qc_buf_put_i64(b, s->tol_window);
    qc_buf_put_i64(b, s->stall);
}

static qc_pso_params params_of(const qc_pso *o)
{
    qc_pso_params p = {.dim = o->dim, .lo = o->lo, .hi = o->hi, .spec = o->spec, .cost = o->cost};
    return p;
}

int qc_pso_save(const qc_pso *o, qc_buf *b)
{
    const size_t n = (size_t)o->n, dim = (size_t)o->dim;
    qc_pso_params p = params_of(o);
    qc_buf_put(b, pso_magic, sizeof pso_magic);
    put_params(b, &p);
    qc_buf_put_i64(b, o->iter);
    qc_buf_put_i64(b, o->sims);
    qc_buf_put_i64(b, o->done);
    qc_buf_put_i64(b, o->converged);
    qc_buf_put_i64(b, o->has_best);
    for (int k = 0; k < 4; k++)
        qc_buf_put_u64(b, o->rng.s[k]);
    qc_buf_put_f64s(b, o->x, n * dim);
    qc_buf_put_f64s(b, o->v, n * dim);
    qc_buf_put_f64s(b, o->px, n * dim);
    qc_buf_put_f64s(b, o->pf, n);
    qc_buf_put_f64s(b, o->pv, n);
    for (size_t i = 0; i < n; i++)
        qc_buf_put_i64(b, o->stall[i]);
    qc_buf_put_f64s(b, o->gx, dim);
    qc_buf_put_f64(b, o->gf);
    qc_buf_put_f64(b, o->gv);
    qc_buf_put_f64s(b, o->ring, o->ring_len);
    return b->failed ? QC_ENOMEM : QC_OK;
}

/* Compare the next bytes of r with the parameter echo of p. */
static int check_params(const qc_pso_params *p, qc_reader *r, qc_error *err)
{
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
                       "the PSO checkpoint was made with other parameters (or is truncated)");
    return QC_OK;
}

int qc_pso_load(const qc_pso_params *p, qc_reader *r, qc_pso **out, qc_error *err)
{
    char magic[sizeof pso_magic];
    int rc = validate(p, err);
    *out = NULL;
    if (rc != QC_OK)
        return rc;
    qc_reader_get(r, magic, sizeof magic);
    if (r->failed || memcmp(magic, pso_magic, sizeof magic) != 0)
        return qc_fail(err, QC_EFORMAT, NULL, "not a PSO checkpoint of this version");
    rc = check_params(p, r, err);
    if (rc != QC_OK)
        return rc;
    qc_pso *o = alloc_state(p);
    if (!o)
        return qc_fail(err, QC_ENOMEM, NULL, "out of memory loading a PSO checkpoint");
    const size_t n = (size_t)o->n, dim = (size_t)o->dim;
    int64_t iter = qc_reader_i64(r), sims = qc_reader_i64(r);
    int64_t done = qc_reader_i64(r), converged = qc_reader_i64(r), has_best = qc_reader_i64(r);
    for (int k = 0; k < 4; k++)
        o->rng.s[k] = qc_reader_u64(r);
    qc_reader_f64s(r, o->x, n * dim);
    qc_reader_f64s(r, o->v, n * dim);
    qc_reader_f64s(r, o->px, n * dim);
    qc_reader_f64s(r, o->pf, n);
    qc_reader_f64s(r, o->pv, n);
    int stall_ok = 1;
    for (size_t i = 0; i < n; i++) {
        o->stall[i] = qc_reader_i64(r);
        stall_ok = stall_ok && o->stall[i] >= 0;
    }
    qc_reader_f64s(r, o->gx, dim);
    o->gf = qc_reader_f64(r);
    o->gv = qc_reader_f64(r);
    qc_reader_f64s(r, o->ring, o->ring_len);
    if (r->failed) {
        qc_pso_free(o);
        return qc_fail(err, QC_EFORMAT, NULL, "the PSO checkpoint is truncated");
    }
    int ok = stall_ok && iter >= 0 && iter <= o->max_iter && sims == iter * o->n * o->cost &&
             (done == 0 || done == 1) && (converged == 0 || (converged == 1 && done == 1)) &&
             has_best == (iter > 0) && (o->rng.s[0] | o->rng.s[1] | o->rng.s[2] | o->rng.s[3]);
    for (size_t k = 0; ok && k < n * dim; k++)
        ok = isfinite(o->x[k]) && isfinite(o->v[k]);
    if (!ok) {
        qc_pso_free(o);
        return qc_fail(err, QC_EFORMAT, NULL, "the PSO checkpoint is inconsistent");
    }
    o->iter = (long)iter;
    o->sims = (long)sims;
    o->done = (int)done;
    o->converged = (int)converged;
    o->has_best = (int)has_best;
    *out = o;
    return QC_OK;
}
