/*
 * moqpso.c - multi-objective quantum-behaved PSO with an external archive
 * (NUMERICS.md section 5; ANCHORS.md section 1.4 is the reading followed).
 *
 * Grotti et al.'s exact rules are not public: the QPSO core below is the
 * standard one (Sun et al.), the guide, archive and mutation rules are our
 * reading of the paper's parameter names. In full:
 *
 * Evaluations. The initial swarm x ~ U(lb, ub) is drawn in create and is the
 * first ask. Each swarm evaluation told costs particles x cost simulations;
 * T = floor(budget / (particles x cost)) evaluations are run in all (the
 * last one may leave part of the budget unused: a partial swarm is never
 * asked).
 *
 * Personal bests. The first evaluation sets them. Afterwards the new point
 * replaces pbest if it constrained-dominates it, is ignored if pbest
 * dominates it, and replaces it with probability 1/2 otherwise (one draw per
 * such particle, in particle order).
 *
 * Archive. Holds the points evaluated so far that no other kept point
 * constrained-dominates (qc_pareto_dominates), in insertion order. After each
 * evaluation the swarm's points are appended to the members, then:
 *   1. every point dominated by another of that union is dropped;
 *   2. a feasible point is dropped when another feasible survivor of step 1
 *      "eps-dominates" it: is within eps of it in one objective and better
 *      by more than eps in the other (both normalised by the survivors'
 *      range), eps = ARCHIVE_EPS / archive, a tenth of the spacing of a full
 *      archive. Why: where an objective has a flat minimum at the end of its
 *      range (ZDT6's f1 = 0.2807753 at x1 = 0.0817), points that beat each
 *      other by 1e-7 in that objective while differing by whole units in the
 *      other are all Pareto-optimal. Such "dominance-resistant" points are
 *      spread along one objective only, so they look uncrowded, become
 *      extremes and front guides, and pull a third of the swarm towards
 *      poorly converged designs (ZDT6, median of 5 seeds: HV 0.03 without
 *      this step and the guide set below, 0.315 with them). A dropped point
 *      lies within 2 eps of a kept one;
 *   3. cluster merge: objectives normalised by the remaining range (a zero
 *      range by 1); in order (members first) a point within cluster_tol
 *      (Euclidean, <=, so exact duplicates always merge) of an earlier kept
 *      point is dropped: members win over newcomers;
 *   4. while more than `archive` remain, the one with the smallest crowding
 *      distance (qc_pareto_crowding_ws, recomputed after every removal; ties
 *      drop the later point) is dropped. The extremes have infinite crowding
 *      and go only when nothing else is left to drop.
 * The union never holds more than archive + particles points, so every array
 * is sized at create and tell allocates nothing. Infeasible points are never
 * eps-filtered: while nothing feasible is known, the archive is the set of
 * least-violating points (usually one).
 *
 * Guides, per iteration. The guide set is the archive members that no other
 * member eps-dominates at the coarser GUIDE_EPS / archive (one archive
 * spacing): the archive keeps fine detail for the result, guidance ignores
 * it. Objectives are normalised by the guide set's range (zero range: 1).
 * Roles are fixed by particle index, as OMOPSO's fixed sub-swarms: the first
 * round(extreme_guide N) particles follow an extreme of the guide set, the
 * one (argmin f1 or argmin f2) nearer to their personal best's objectives;
 * the next round(guide_prox N) follow the guide-set member nearest to their
 * personal best's objectives (normalised, Euclidean; ties: the earlier);
 * the rest a random member (one draw each) of the "front guides", the
 * ceil(guide_perc |G|) members (at least one) of the guide set with the
 * largest crowding distance, i.e. the least crowded, extremes first.
 * extreme_guide + guide_prox must not exceed 1. Measured (ZDT3, 24 seeds):
 * fixed roles add about 0.001 HV and the nearer extreme 0.005 over a
 * reshuffle every iteration and a random extreme; a particle that keeps its
 * role keeps its personal best near the part of the front it serves.
 *
 * Move, per particle i and dimension d:
 *     mbest_d = mean over particles of pbest_d
 *     p = phi pbest_d + (1 - phi) guide_d,              phi ~ U(0,1)
 *     x_d <- p +/- beta |mbest_d - x_d| ln(1/u),        u ~ U(0,1], sign ~ 1/2
 *     x_d clipped into [lb_d, ub_d]
 * beta falls linearly from beta_max, for the first moved swarm (evaluation
 * 2), to beta_min, for the last (evaluation T). Clipping rather than
 * reflecting keeps bound optima (ZDT's x_i = 0) reachable exactly.
 *
 * Mutation. Then, with probability mutation (1 - t/T)^MUTATION_FADE, t the
 * evaluations told so far, one coordinate (uniform index) is redrawn
 * uniformly in its bounds. `mutation` is thus the initial rate; it halves
 * by 8 % of the budget and is negligible after 40 %. Why fade: a redrawn
 * coordinate that a personal best accepts (probability 1/2 when it is
 * non-dominated) moves mbest, i.e. every particle's step, by (ub - lb) / N
 * in that dimension, which caps the precision the swarm can reach (at a
 * constant 0.12: ZDT1 HV 0.647, ZDT6 0.13, against 0.658 and 0.315 with the
 * fade). Without mutation, ZDT2's front collapses onto its f1 = 0 end (HV
 * 0.11): early on a point at the clipped bound x1 = 0 dominates everything. A fade exponent of 14
 * lets that happen on some seeds, 5 leaves too much late noise for ZDT6; 8 sits between.
 *
 * Variant 2 (QC_MOQPSO_IMPROVED, robust.algorithm "moqpso2"). Everything
 * above holds (QPSO move, archive, guide set, pbest rule, beta schedule,
 * budget: still N = particles positions per ask, N x cost simulations per
 * tell) except for five changes. What each one answers, in the issue's
 * reading of variant 0's weaknesses: the QPSO step beta |mbest - x| ln(1/u)
 * shrinks with the swarm, so nothing makes basin-sized jumps once it has
 * converged (ZDT4: HV 0 on every seed); the fading mutation is negligible
 * after 40 % of the budget; only 12 of 40 particles follow an extreme, each
 * the nearer of the two; and the guide set's extremes can sit one GUIDE_EPS
 * spacing (1 % of the range) inside the archive's, which on the suspension
 * problem is the 5e-4 of mu(a_w) between variant 0's 0.3980 and 0.3975;
 * and a 1/dim polynomial mutation mostly moves one coordinate, which cannot
 * follow a constraint boundary that needs several to move together.
 *   1. Scouts. The last round(SCOUT_FRAC N) = 16 of 40 positions are not
 *      particles: each is a polynomial mutation (Deb's bounded form, index
 *      PM_ETA = 15, each coordinate with probability 1/dim, one uniformly
 *      drawn coordinate when none was picked) of an archive member: the
 *      first SCOUT_EXT = 2 scouts mutate the archive's two extremes (argmin
 *      f1, argmin f2), the others a random front guide (the least-crowded
 *      members, as above). Scouts have no personal best: their points only
 *      go to the archive, and mbest averages the nq = N - scouts particles
 *      (24 of 40), among which the guide roles (extreme_guide, guide_prox,
 *      the rest) are shared out as above.
 *      At index 15 a mutated coordinate moves by about 5 % of its range
 *      (0.5 of ZDT4's [-5, 5], one basin of its cos(4 pi x)), at every
 *      point of the run, not only early.
 *   2. Split extreme followers. The first round(extreme_guide nq) particles
 *      follow an extreme by index, the first half (rounded up) the low-f1
 *      end, the others the low-f2 end, instead of each the nearer one.
 *   3. The archive's own extremes (argmin f1, argmin f2 over the archive,
 *      ties as in the guide set) are what the extreme followers and the two
 *      extreme scouts use, not the guide set's. The archive is all-feasible
 *      once a feasible point is known (constrained domination), so on a
 *      constrained problem these are the feasible extremes: the sub-swarm
 *      and scouts refining min f1 sit on the constraint's best feasible
 *      design.
 *   4. Discrete attractor: p_d = pbest_d when phi < 1/2, else guide_d
 *      (the same phi draw), instead of the blend phi pbest_d + (1 - phi)
 *      guide_d; and no fading one-coordinate mutation (the scouts replace
 *      it).
 *   5. Boundary scouts, on a constrained problem only (once some told point
 *      was infeasible: a flag, saved in the checkpoint). The DE_SCOUTS = 4
 *      scouts after the two extreme scouts are differential moves at the
 *      archive's low-f1 extreme e instead of front-guide mutations:
 *          x = e + F (a - b),  F ~ U(-1, 1),
 *      a one of the DE_K = 20 archive members nearest to e (objectives
 *      normalised by the archive's range; ties: the earlier), b another of
 *      them, or e itself when b's draw repeats a's; x clipped into the
 *      bounds (no neighbour: a polynomial mutation of e). The archive's
 *      low-f1 end lies on the constraint boundary, so its members'
 *      differences are chords of it: the move changes all coordinates
 *      together, in the proportions the boundary allows. Why: on the
 *      suspension problem the low-mean end (design A) is on
 *      mu_ws + z sigma_ws = ws_crit, along which cs1 moves by 5 % of its
 *      range only with ks1 moving by 0.2 % of its own; the one-coordinate
 *      mutations left A at cs1 1423.5, css 2627.7, mu 0.39804 on the
 *      default job seed 1 (NSGA-II, whose SBX between two near-boundary
 *      parents makes such moves: cs1 1350, 0.39704). Job seeds 1-20 and
 *      1000-1004 (monte_carlo.samples 100), median / worst: 0.39722 /
 *      0.39804 before (seeds 1 and 19 above 0.3975), 0.39708 / 0.39727 with
 *      them; seeds 21-40, not used to choose the constants: 0.39722 /
 *      0.39748 before, 0.39710 / 0.39735. Extrapolation from one neighbour
 *      through e (x = e + F (e - a), F ~ U(0, 1)), SBX between e and a
 *      neighbour, and a polynomial mutation of e on each coordinate with
 *      probability 1/2 each left one to five of the 25 seeds above 0.3975;
 *      DE_K 5 / 10 / 20 / 30 / 100 with 2 to 8 scouts gave medians
 *      0.3970-0.3972, 4 and 20 about the best worst seed over both sets.
 *      Not on unconstrained problems: on ZDT the same move at f1's extreme
 *      leaves more of ZDT4's seeds on a local front (seeds 1000-1039: 13
 *      below HV 0.652, the worst 0.27, against 1 and 0.61 without), so the
 *      ZDT numbers below are unchanged by it.
 * Measured (bench/moqpso_zdt: ZDT1,2,3 n = 30, ZDT4,6 n = 10, 25000
 * evaluations, 40 particles, archive 100, seeds 1000-1004 as the seed, HV
 * against (1, 1); ZDT4 also over seeds 1000-1014; suspension: best feasible
 * mu(a_w) of `qcar run` on {"seed": S}, S = 1000..1004, road seed 1,
 * default budget), HV median / minimum, each row variant 2 with one
 * mechanism switched off (bench -a MASK; the boundary scouts, -a 64, never
 * run on ZDT; the suspension column of rows 1-32 was measured before they
 * were added):
 *
 *   HV median/min     ZDT1       ZDT2       ZDT3        ZDT4       ZDT6
 *   variant 0      .6577/.6573 .3283/.3281 1.0313/1.0303   0/0     .3147/.3103
 *   variant 2      .6618/.6617 .3287/.3287 1.0413/1.0411 .6614/.6599 .3222/.3221
 *   - scouts      1 .6608/.6605 .3285/.3284 1.0381/1.0369   0/0     .3207/.3178
 *   - split       2 .6615/.6613 .3287/.3286 1.0412/1.0408 .6575/.6444 .3222/.3222
 *   - discrete    4 .6619/.6618 .3287/.3287 1.0415/1.0414 .6505/.6208 .3221/.3221
 *   + fade        8 .6618/.6618 .3287/.3287 1.0414/1.0410 .6613/.6563 .3223/.3222
 *   - archive ext 16 .6615/.6613 .3287/.3287 1.0413/1.0411 .6604/.6310 .3223/.3222
 *   - ext scouts 32 .6617/.6615 .3287/.3287 1.0413/1.0409 .6614/.6589 .3223/.3221
 *
 *                    ZDT4 x15 seeds   suspension: median (range), bar <= .3975 each
 *   variant 0            0/0          .39829 (.39719-.39995)
 *   variant 2        .6614/.6599      .39705 (.39694-.39727)
 *   - boundary    64 .6614/.6599      .39717 (.39703-.39726)
 *   - scouts      1      0/0          .39714 (.39696-.39743)
 *   - split       2  .6597/.6444      .39709 (.39699-.39762)
 *   - discrete    4  .6505/.5501      .39709 (.39699-.39724)
 *   + fade        8  .6612/.4712      .39713 (.39697-.39717)
 *   - archive ext 16 .6604/.6310      .39712 (.39695-.39767)
 *   - ext scouts 32 .6614/.6589      .39757 (.39713-.39784)
 *
 * Scouts carry ZDT3 and ZDT4; split followers, the archive's extremes and
 * the extreme scouts each keep one to three suspension seeds under 0.3975
 * and ZDT4's worst seed up; the discrete attractor costs ZDT3 0.0002 and
 * lifts ZDT4's worst seed by 0.04 (5 seeds) and 0.11 (15); the fading mutation, kept on top,
 * drops one ZDT4 seed of 15 to 0.47. Sweeps (TUNE in the bench, made while
 * a restart, below, was still on): at index 20, scouts 20 / 30 / 40 / 50 %
 * gave ZDT4 x15 minima 0.17 / 0.29 / 0.65 / 0.65; at 20 % scouts, index
 * 5 / 10 / 20 gave medians 0.29 / 0.66 / 0.47; at 40 %, index 12 / 15 / 20
 * gave minima 0.6602 / 0.6600 / 0.6549 (15 kept, the other problems equal
 * within 0.0003). A restart of particles whose pbest had not improved for
 * 120 evaluations (to a mutated front guide, or a uniform point) was tried
 * and dropped: with the discrete attractor it moved ZDT4's minimum by 0.0001
 * and the suspension seeds by at most 0.0002, in either direction.
 *
 * Randomness. One qc_rng per object; draws happen only in create (initial
 * swarm, particle by particle, dimension by dimension) and in tell, in this
 * order: pbest ties (particle order), front-guide draws (particle order),
 * then per particle: per dimension phi, u, sign; then the mutation draws.
 * Variant 2: pbest ties and front-guide draws over the nq particles, per
 * particle per dimension phi, u, sign, then the scouts in order: a parent
 * draw (not for the two extreme scouts), then per coordinate the pick draw,
 * followed at once by the mutation draw of a picked coordinate (and, when
 * none was picked, an index draw and its mutation draw); a boundary scout
 * draws a, b (each below the number of neighbours), then F. Evaluation
 * consumes none, so results do not depend on how the caller evaluates.
 *
 * Not thread-safe per object; distinct objects are independent.
 */
#include "moqpso.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "qc_limits.h"
#include "mutation.h"
#include "pareto.h"
#include "rng.h"

#define MAX_AUX 8

/* Design constants (see the opening comment): eps-dominance tolerances as
 * fractions of the mean spacing 1/archive of a full archive on a unit
 * front, and the exponent of the mutation fade. */
#define ARCHIVE_EPS   0.1
#define GUIDE_EPS     1.0
#define MUTATION_FADE 8.0

/* Variant 2 constants (see the opening comment). */
#ifdef QC_MOQPSO_TUNE
extern double qc_moqpso_tune[3]; /* bench/moqpso_zdt.c's TUNE: the sweep */
#define SCOUT_FRAC qc_moqpso_tune[0]
#define PM_ETA     qc_moqpso_tune[1]
#define SCOUT_EXT  ((size_t)qc_moqpso_tune[2])
#else
#define SCOUT_FRAC 0.4  /* fraction of each swarm spent on scouts */
#define PM_ETA     15.0 /* polynomial mutation distribution index */
#define SCOUT_EXT  2    /* scouts that mutate the archive's two extremes */
#endif
#define DE_SCOUTS 4  /* boundary scouts (constrained problems only) */
#define DE_K      20 /* their neighbourhood: the low-f1 extreme's nearest members */

/* Ablation switches for bench/moqpso_zdt.c (built with QC_MOQPSO_ABLATION, it
 * links its own copy of this file): each bit turns one variant-2 mechanism
 * off. Never set in the library. */
enum {
    ABL_SCOUTS = 1, /* no scouts: every particle moves by QPSO */
    ABL_SPLIT = 2,  /* extreme followers take the nearer extreme (variant 0) */
    ABL_ATTR = 4,   /* attractor blended on every coordinate (variant 0) */
    ABL_FADE = 8,   /* keep variant 0's fading one-coordinate mutation */
    ABL_AEXT = 16,  /* extreme followers follow the guide set's extremes, not the archive's */
    ABL_SCEXT = 32, /* no scouts dedicated to the archive's extremes */
    ABL_DE = 64,    /* no boundary scouts: front-guide scouts instead */
};
#ifdef QC_MOQPSO_ABLATION
extern unsigned qc_moqpso_ablation;
#define ABLATED(bit) ((qc_moqpso_ablation & (bit)) != 0)
#else
#define ABLATED(bit) 0
#endif

static const char moqpso_magic[8] = "qcmoq-3"; /* checkpoint magic and version */

struct qc_moqpso {
    int dim, n, naux;
    int variant; /* QC_MOQPSO_PAPER or QC_MOQPSO_IMPROVED */
    qc_moqpso_spec spec;
    long cost;
    long max_iter;   /* T */
    double *lo, *hi; /* dim */
    double *x;       /* n x dim: pending (asked) positions */
    double *px;      /* n x dim personal bests */
    double *pf;      /* n x 2 */
    double *pv;      /* n */
    double *mbest;   /* dim */

    /* Archive: members in slots [0, k); slots up to cap + n during an update. */
    size_t cap, k;
    double *ax, *af, *av, *aaux; /* rows of dim, 2, 1, naux (aaux NULL if naux = 0) */

    /* Workspace, cap + n entries unless noted. */
    double *crowd;
    size_t *idx;
    unsigned char *keep, *mark;
    double *gf;     /* 2 x cap: objectives of the guide set */
    size_t *gmap;   /* cap: guide-set slot -> archive slot */
    size_t *front;  /* front guides (guide-set slots) */
    size_t *guide;  /* n: archive slot guiding each particle */
    size_t nfront;  /* front guides of the last choose_guides */
    size_t aext[2]; /* archive slots of the archive's extremes (argmin f1, f2) */

    /* Variant 2: the first nq particles move by QPSO, the other n - nq are
     * scouts (variant 0: nq = n). */
    int nq;
    /* Some told point was infeasible (saved: it turns the boundary scouts on). */
    int constrained;

    long iter, sims;
    int done;
    qc_rng rng;
};

/* --- parameters ------------------------------------------------------------ */

static int unit_fraction(double v)
{
    return isfinite(v) && v >= 0.0 && v <= 1.0;
}

static int validate(const qc_moqpso_params *p, qc_error *err)
{
    const qc_moqpso_spec *s;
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
    if (p->naux < 0 || p->naux > MAX_AUX)
        return qc_fail(err, QC_EINVAL, NULL, "naux must be 0..%d", MAX_AUX);
    if (p->variant != QC_MOQPSO_PAPER && p->variant != QC_MOQPSO_IMPROVED)
        return qc_fail(err, QC_EINVAL, "/robust/algorithm", "unknown MOQPSO variant %d",
                       p->variant);
    if (s->particles < 1 || s->particles > QC_MAX_PARTICLES)
        return qc_fail(err, QC_EINVAL, "/robust/particles", "particles must be 1..%d",
                       QC_MAX_PARTICLES);
    if (s->archive < 1 || s->archive > QC_MAX_ARCHIVE)
        return qc_fail(err, QC_EINVAL, "/robust/archive", "archive must be 1..%d", QC_MAX_ARCHIVE);
    if (s->budget > QC_MAX_BUDGET)
        return qc_fail(err, QC_EINVAL, "/robust/budget", "budget must be at most %d",
                       QC_MAX_BUDGET);
    if ((long long)s->budget < (long long)p->cost * s->particles)
        return qc_fail(err, QC_EINVAL, "/robust/budget",
                       "budget %ld is less than one swarm evaluation (%lld simulations)", s->budget,
                       (long long)p->cost * s->particles);
    if (!isfinite(s->beta_min) || s->beta_min < 0)
        return qc_fail(err, QC_EINVAL, "/robust/beta_min", "beta_min must be >= 0");
    if (!isfinite(s->beta_max) || s->beta_max < s->beta_min)
        return qc_fail(err, QC_EINVAL, "/robust/beta_max", "beta_max must be >= beta_min");
    if (!unit_fraction(s->guide_perc))
        return qc_fail(err, QC_EINVAL, "/robust/guide_perc", "guide_perc must be in [0, 1]");
    if (!unit_fraction(s->guide_prox))
        return qc_fail(err, QC_EINVAL, "/robust/guide_prox", "guide_prox must be in [0, 1]");
    if (!unit_fraction(s->extreme_guide))
        return qc_fail(err, QC_EINVAL, "/robust/extreme_guide", "extreme_guide must be in [0, 1]");
    if (s->extreme_guide + s->guide_prox > 1.0)
        return qc_fail(err, QC_EINVAL, "/robust/guide_prox",
                       "extreme_guide + guide_prox must not exceed 1");
    if (!unit_fraction(s->mutation))
        return qc_fail(err, QC_EINVAL, "/robust/mutation", "mutation must be in [0, 1]");
    if (!isfinite(s->cluster_tol) || s->cluster_tol < 0)
        return qc_fail(err, QC_EINVAL, "/robust/cluster_tol", "cluster_tol must be >= 0");
    return QC_OK;
}

/* --- allocation ------------------------------------------------------------ */

void qc_moqpso_free(qc_moqpso *o)
{
    if (!o)
        return;
    free(o->lo);
    free(o->hi);
    free(o->x);
    free(o->px);
    free(o->pf);
    free(o->pv);
    free(o->mbest);
    free(o->ax);
    free(o->af);
    free(o->av);
    free(o->aaux);
    free(o->crowd);
    free(o->idx);
    free(o->keep);
    free(o->mark);
    free(o->gf);
    free(o->gmap);
    free(o->front);
    free(o->guide);
    free(o);
}

/* The object for valid params, every array allocated and zeroed (so that a
 * checkpoint taken before the first tell holds no indeterminate bytes). */
static qc_moqpso *alloc_state(const qc_moqpso_params *p)
{
    qc_moqpso *o = calloc(1, sizeof *o);
    if (!o)
        return NULL;
    size_t dim = (size_t)p->dim, n = (size_t)p->spec.particles;
    o->dim = p->dim;
    o->n = p->spec.particles;
    o->naux = p->naux;
    o->variant = p->variant;
    o->spec = p->spec;
    o->cost = p->cost;
    o->max_iter = p->spec.budget / (p->cost * p->spec.particles);
    o->cap = (size_t)p->spec.archive;
    o->nq = o->n;
    if (o->variant == QC_MOQPSO_IMPROVED && !ABLATED(ABL_SCOUTS)) {
        int scouts = (int)lround(SCOUT_FRAC * (double)o->n);
        o->nq = o->n - (scouts >= o->n ? o->n - 1 : scouts);
    }
    size_t room = o->cap + n;
    o->lo = calloc(dim, sizeof *o->lo);
    o->hi = calloc(dim, sizeof *o->hi);
    o->x = calloc(n * dim, sizeof *o->x);
    o->px = calloc(n * dim, sizeof *o->px);
    o->pf = calloc(2 * n, sizeof *o->pf);
    o->pv = calloc(n, sizeof *o->pv);
    o->mbest = calloc(dim, sizeof *o->mbest);
    o->ax = calloc(room * dim, sizeof *o->ax);
    o->af = calloc(2 * room, sizeof *o->af);
    o->av = calloc(room, sizeof *o->av);
    o->aaux = o->naux ? calloc(room * (size_t)o->naux, sizeof *o->aaux) : NULL;
    o->crowd = calloc(room, sizeof *o->crowd);
    o->idx = calloc(room, sizeof *o->idx);
    o->keep = calloc(room, sizeof *o->keep);
    o->mark = calloc(room, sizeof *o->mark);
    o->gf = calloc(2 * o->cap, sizeof *o->gf);
    o->gmap = calloc(o->cap, sizeof *o->gmap);
    o->front = calloc(o->cap, sizeof *o->front);
    o->guide = calloc(n, sizeof *o->guide);
    if (!o->lo || !o->hi || !o->x || !o->px || !o->pf || !o->pv || !o->mbest || !o->ax || !o->af ||
        !o->av || (o->naux && !o->aaux) || !o->crowd || !o->idx || !o->keep || !o->mark || !o->gf ||
        !o->gmap || !o->front || !o->guide) {
        qc_moqpso_free(o);
        return NULL;
    }
    memcpy(o->lo, p->lo, dim * sizeof *o->lo);
    memcpy(o->hi, p->hi, dim * sizeof *o->hi);
    return o;
}

int qc_moqpso_create(const qc_moqpso_params *p, unsigned long long seed, qc_moqpso **out,
                     qc_error *err)
{
    int rc = validate(p, err);
    *out = NULL;
    if (rc != QC_OK)
        return rc;
    qc_moqpso *o = alloc_state(p);
    if (!o)
        return qc_fail(err, QC_ENOMEM, NULL, "out of memory for a swarm of %d particles",
                       p->spec.particles);
    qc_rng_seed(&o->rng, seed);
    for (int i = 0; i < o->n; i++)
        for (int d = 0; d < o->dim; d++)
            o->x[(size_t)i * o->dim + d] =
                o->lo[d] + qc_rng_uniform(&o->rng) * (o->hi[d] - o->lo[d]);
    *out = o;
    return QC_OK;
}

/* --- archive --------------------------------------------------------------- */

static void copy_slot(qc_moqpso *o, size_t to, size_t from)
{
    const size_t dim = (size_t)o->dim, na = (size_t)o->naux;
    if (to == from)
        return;
    memcpy(o->ax + to * dim, o->ax + from * dim, dim * sizeof *o->ax);
    o->af[2 * to] = o->af[2 * from];
    o->af[2 * to + 1] = o->af[2 * from + 1];
    o->av[to] = o->av[from];
    if (na)
        memcpy(o->aaux + to * na, o->aaux + from * na, na * sizeof *o->aaux);
}

/* Keep the slots [0, s) with keep[] set, in order; returns how many. */
static size_t compact(qc_moqpso *o, size_t s)
{
    size_t k = 0;
    for (size_t j = 0; j < s; j++)
        if (o->keep[j])
            copy_slot(o, k++, j);
    return k;
}

/* Per-objective scale mapping the n points f (those with keep[] set, all
 * when keep is NULL) onto a unit range; a zero range gets scale 1. */
static void objective_scale(const double *f, size_t n, const unsigned char *keep, double scale[2])
{
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (size_t j = 0; j < n; j++) {
        if (keep && !keep[j])
            continue;
        for (int m = 0; m < 2; m++) {
            lo[m] = fmin(lo[m], f[2 * j + m]);
            hi[m] = fmax(hi[m], f[2 * j + m]);
        }
    }
    for (int m = 0; m < 2; m++)
        scale[m] = hi[m] > lo[m] ? 1.0 / (hi[m] - lo[m]) : 1.0;
}

static double scaled_dist(const double *a, const double *b, const double scale[2])
{
    double d0 = (a[0] - b[0]) * scale[0], d1 = (a[1] - b[1]) * scale[1];
    return sqrt(d0 * d0 + d1 * d1);
}

/* a beats b by more than tol in one objective and is within tol of it in the
 * other (tol in objective units). tol = 0 is Pareto domination. */
static int eps_dominates(const double *a, const double *b, const double tol[2])
{
    return a[0] <= b[0] + tol[0] && a[1] <= b[1] + tol[1] &&
           (a[0] < b[0] - tol[0] || a[1] < b[1] - tol[1]);
}

/* Tolerances of `frac` of the normalised range, in objective units. */
static void eps_of(double frac, const double scale[2], double tol[2])
{
    tol[0] = frac / scale[0];
    tol[1] = frac / scale[1];
}

/* Merge the told swarm into the archive (steps 1-4 of the opening comment). */
static void archive_update(qc_moqpso *o, const double *f, const double *viol, const double *aux)
{
    const size_t dim = (size_t)o->dim, na = (size_t)o->naux, n = (size_t)o->n;
    size_t s = o->k;
    for (size_t i = 0; i < n; i++, s++) {
        memcpy(o->ax + s * dim, o->x + i * dim, dim * sizeof *o->ax);
        o->af[2 * s] = f[2 * i];
        o->af[2 * s + 1] = f[2 * i + 1];
        o->av[s] = viol[i];
        if (na)
            memcpy(o->aaux + s * na, aux + i * na, na * sizeof *o->aaux);
    }

    /* 1. Non-dominated filter. Constrained domination is transitive, so
     * testing against every point (dropped or not) gives the same set. */
    for (size_t j = 0; j < s; j++) {
        o->keep[j] = 1;
        for (size_t i = 0; i < s; i++)
            if (i != j && qc_pareto_dominates(o->af + 2 * i, o->av[i], o->af + 2 * j, o->av[j])) {
                o->keep[j] = 0;
                break;
            }
    }

    /* 2. Drop points that another feasible survivor eps-dominates. The
     * marks go to a second array so the test only sees step 1's survivors
     * and does not depend on the order. */
    double scale[2], tol[2];
    objective_scale(o->af, s, o->keep, scale);
    eps_of(ARCHIVE_EPS / (double)o->cap, scale, tol);
    for (size_t j = 0; j < s; j++) {
        o->mark[j] = o->keep[j];
        if (!o->keep[j] || o->av[j] > 0)
            continue;
        for (size_t i = 0; i < s; i++)
            if (i != j && o->keep[i] && o->av[i] <= 0 &&
                eps_dominates(o->af + 2 * i, o->af + 2 * j, tol)) {
                o->mark[j] = 0;
                break;
            }
    }
    memcpy(o->keep, o->mark, s * sizeof *o->keep);

    /* 3. Cluster merge in normalised objective space. */
    objective_scale(o->af, s, o->keep, scale);
    for (size_t j = 0; j < s; j++) {
        if (!o->keep[j])
            continue;
        for (size_t i = 0; i < j; i++)
            if (o->keep[i] &&
                scaled_dist(o->af + 2 * i, o->af + 2 * j, scale) <= o->spec.cluster_tol) {
                o->keep[j] = 0;
                break;
            }
    }
    s = compact(o, s);

    /* 4. Cap by crowding, recomputed after each removal. */
    while (s > o->cap) {
        qc_pareto_crowding_ws(o->af, s, o->crowd, o->idx);
        size_t worst = 0;
        for (size_t j = 1; j < s; j++)
            if (o->crowd[j] <= o->crowd[worst])
                worst = j;
        for (size_t j = 0; j < s; j++)
            o->keep[j] = j != worst;
        s = compact(o, s);
    }
    o->k = s;
}

/* --- the next swarm -------------------------------------------------------- */

/* Slot (in the guide set gf[0..g)) with the smallest objective m; ties: the
 * smaller other objective, then the earlier slot. */
static size_t extreme(const double *gf, size_t g, int m)
{
    size_t best = 0;
    for (size_t j = 1; j < g; j++) {
        const double *a = gf + 2 * j, *b = gf + 2 * best;
        if (a[m] < b[m] || (a[m] == b[m] && a[1 - m] < b[1 - m]))
            best = j;
    }
    return best;
}

/* Number of front guides: ceil(guide_perc g), 1..g. The small slack keeps
 * 0.15 x 100 (15.000000000000002 in binary) at 15. */
static size_t front_size(double perc, size_t g)
{
    double want = ceil(perc * (double)g - 1e-9);
    size_t m = want < 1.0 ? 1 : (size_t)want;
    return m > g ? g : m;
}

/* Guide-set slot nearest to the objectives f (normalised; ties: earlier). */
static size_t nearest(const double *gf, size_t g, const double *f, const double scale[2])
{
    size_t best = 0;
    double best_d = INFINITY;
    for (size_t j = 0; j < g; j++) {
        double d = scaled_dist(gf + 2 * j, f, scale);
        if (d < best_d) {
            best_d = d;
            best = j;
        }
    }
    return best;
}

/* Fill o->guide[] (archive slots) for the coming move: the guide rules of
 * the opening comment. */
static void choose_guides(qc_moqpso *o)
{
    const size_t k = o->k, n = (size_t)o->nq;
    double scale[2], tol[2];

    /* The guide set: members no other member eps-dominates at the coarser
     * GUIDE_EPS. eps-domination has no cycles (it lowers f1 + f2), so at
     * least one member qualifies. gmap[] maps guide-set slots to archive
     * slots, gf[] holds their objectives. */
    objective_scale(o->af, k, NULL, scale);
    eps_of(GUIDE_EPS / (double)o->cap, scale, tol);
    size_t g = 0;
    for (size_t j = 0; j < k; j++) {
        int beaten = 0;
        if (o->av[j] <= 0)
            for (size_t i = 0; i < k && !beaten; i++)
                beaten =
                    i != j && o->av[i] <= 0 && eps_dominates(o->af + 2 * i, o->af + 2 * j, tol);
        if (!beaten) {
            o->gmap[g] = j;
            o->gf[2 * g] = o->af[2 * j];
            o->gf[2 * g + 1] = o->af[2 * j + 1];
            g++;
        }
    }
    objective_scale(o->gf, g, NULL, scale);
    const size_t ext[2] = {extreme(o->gf, g, 0), extreme(o->gf, g, 1)};

    /* Front guides: the m largest crowding distances, ties to the earlier slot. */
    qc_pareto_crowding_ws(o->gf, g, o->crowd, o->idx);
    const size_t m = front_size(o->spec.guide_perc, g);
    memset(o->mark, 0, g * sizeof *o->mark);
    for (size_t r = 0; r < m; r++) {
        size_t best = SIZE_MAX;
        for (size_t j = 0; j < g; j++)
            if (!o->mark[j] && (best == SIZE_MAX || o->crowd[j] > o->crowd[best]))
                best = j;
        o->mark[best] = 1;
        o->front[r] = best;
    }

    o->nfront = m;
    o->aext[0] = extreme(o->af, k, 0);
    o->aext[1] = extreme(o->af, k, 1);

    /* Roles among the QPSO particles (all n in variant 0). */
    size_t n_ext = (size_t)lround(o->spec.extreme_guide * (double)n);
    size_t n_prox = (size_t)lround(o->spec.guide_prox * (double)n);
    const int split = o->variant == QC_MOQPSO_IMPROVED && !ABLATED(ABL_SPLIT);
    if (n_ext > n)
        n_ext = n;
    if (n_prox > n - n_ext)
        n_prox = n - n_ext;
    for (size_t i = 0; i < n; i++) {
        size_t slot;
        const double *pf = o->pf + 2 * i;
        if (i < n_ext && split) {
            int end = i < (n_ext + 1) / 2 ? 0 : 1;
            if (ABLATED(ABL_AEXT)) {
                slot = ext[end];
            } else {
                o->guide[i] = o->aext[end];
                continue;
            }
        } else if (i < n_ext) {
            double d0 = scaled_dist(o->gf + 2 * ext[0], pf, scale);
            double d1 = scaled_dist(o->gf + 2 * ext[1], pf, scale);
            slot = d1 < d0 ? ext[1] : ext[0];
        } else if (i < n_ext + n_prox) {
            slot = nearest(o->gf, g, pf, scale);
        } else {
            slot = o->front[qc_rng_below(&o->rng, m)];
        }
        o->guide[i] = o->gmap[slot];
    }
}

/* beta for the swarm of evaluation number e (2..T): beta_max at 2, beta_min
 * at T. */
static double beta_at(const qc_moqpso *o, long e)
{
    double frac = o->max_iter > 2 ? (double)(e - 2) / (double)(o->max_iter - 2) : 0.0;
    return o->spec.beta_max - (o->spec.beta_max - o->spec.beta_min) * frac;
}

/* mbest: the mean personal best of the first count particles (the QPSO
 * particles; variant 2's scouts have none). */
static void set_mbest(qc_moqpso *o, size_t count)
{
    const size_t dim = (size_t)o->dim;
    for (size_t d = 0; d < dim; d++) {
        double s = 0.0;
        for (size_t i = 0; i < count; i++)
            s += o->px[i * dim + d];
        o->mbest[d] = s / (double)count;
    }
}

/* The quantum-behaved move of particle i, coordinate by coordinate (three
 * draws each: phi, u, the sign): x_d = p_d +- beta |mbest_d - x_d| ln(1/u),
 * clipped to the bounds, around the attractor p_d, the blend phi pbest_d +
 * (1 - phi) guide_d (variant 0), or with discrete set pbest_d when phi < 1/2
 * and guide_d otherwise (variant 2). */
static void qpso_move(qc_moqpso *o, size_t i, double beta, int discrete)
{
    const size_t dim = (size_t)o->dim;
    double *x = o->x + i * dim;
    const double *pb = o->px + i * dim, *g = o->ax + o->guide[i] * dim;
    for (size_t d = 0; d < dim; d++) {
        double phi = qc_rng_uniform(&o->rng);
        double u = qc_rng_uniform_pos(&o->rng);
        double step = beta * fabs(o->mbest[d] - x[d]) * -log(u);
        double p = discrete ? (phi < 0.5 ? pb[d] : g[d]) : phi * pb[d] + (1.0 - phi) * g[d];
        double y = qc_rng_uniform(&o->rng) < 0.5 ? p + step : p - step;
        x[d] = y < o->lo[d] ? o->lo[d] : y > o->hi[d] ? o->hi[d] : y;
    }
}

static void move_swarm(qc_moqpso *o)
{
    const size_t n = (size_t)o->n, dim = (size_t)o->dim;
    choose_guides(o);
    set_mbest(o, n);
    const double beta = beta_at(o, o->iter + 1);
    const double pmut =
        o->spec.mutation * pow(1.0 - (double)o->iter / (double)o->max_iter, MUTATION_FADE);
    for (size_t i = 0; i < n; i++) {
        double *x = o->x + i * dim;
        qpso_move(o, i, beta, 0);
        if (qc_rng_uniform(&o->rng) < pmut) {
            size_t d = (size_t)qc_rng_below(&o->rng, dim);
            x[d] = o->lo[d] + qc_rng_uniform(&o->rng) * (o->hi[d] - o->lo[d]);
        }
    }
}

/* --- variant 2 ------------------------------------------------------------- */

/* Deb's bounded polynomial mutation of coordinate d of x (index PM_ETA). */
static void mutate_coord(qc_moqpso *o, double *x, size_t d)
{
    x[d] = qc_mutation_poly(x[d], o->lo[d], o->hi[d], PM_ETA, qc_rng_uniform(&o->rng));
}

/* Polynomial mutation of x, each coordinate with probability 1/dim (a pick
 * draw per coordinate, followed at once by mutate_coord's draw when picked);
 * when none was picked, one uniformly drawn coordinate is (no evaluation is
 * spent on a copy of an archive member). */
static void poly_mutate(qc_moqpso *o, double *x)
{
    const size_t dim = (size_t)o->dim;
    const double pm = 1.0 / (double)dim;
    int any = 0;
    for (size_t d = 0; d < dim; d++)
        if (qc_rng_uniform(&o->rng) < pm) {
            mutate_coord(o, x, d);
            any = 1;
        }
    if (!any)
        mutate_coord(o, x, (size_t)qc_rng_below(&o->rng, dim));
}

/* x <- a polynomial mutation of a random front guide (one draw, then
 * poly_mutate's). */
static void mutate_front_guide(qc_moqpso *o, double *x)
{
    const size_t dim = (size_t)o->dim;
    size_t slot = o->gmap[o->front[qc_rng_below(&o->rng, o->nfront)]];
    memcpy(x, o->ax + slot * dim, dim * sizeof *x);
    poly_mutate(o, x);
}

/* nb[0..c) <- the (up to) DE_K archive slots other than e nearest to it in
 * objectives normalised by the archive's range (ties: the earlier slot);
 * returns c. */
static size_t neighbours(const qc_moqpso *o, size_t e, size_t nb[DE_K])
{
    double scale[2], dist[DE_K];
    size_t c = 0;
    objective_scale(o->af, o->k, NULL, scale);
    for (size_t j = 0; j < o->k; j++) {
        if (j == e)
            continue;
        double d = scaled_dist(o->af + 2 * j, o->af + 2 * e, scale);
        if (c == DE_K && !(d < dist[DE_K - 1]))
            continue;
        size_t pos = c < DE_K ? c++ : DE_K - 1;
        for (; pos > 0 && dist[pos - 1] > d; pos--) {
            dist[pos] = dist[pos - 1];
            nb[pos] = nb[pos - 1];
        }
        dist[pos] = d;
        nb[pos] = j;
    }
    return c;
}

/* Boundary scout: x <- e + F (a - b), e the archive's low-f1 extreme, a one
 * of its c neighbours nb (one draw), b another of them or e itself (one
 * draw among the c others), F ~ U(-1, 1) (one draw), clipped into the
 * bounds; a polynomial mutation of e when it has no neighbour. */
static void boundary_scout(qc_moqpso *o, double *x, const size_t *nb, size_t c)
{
    const size_t dim = (size_t)o->dim;
    const double *xe = o->ax + o->aext[0] * dim;
    memcpy(x, xe, dim * sizeof *x);
    if (c == 0) {
        poly_mutate(o, x);
        return;
    }
    size_t a = (size_t)qc_rng_below(&o->rng, c), b = (size_t)qc_rng_below(&o->rng, c);
    const double *xa = o->ax + nb[a] * dim, *xb = b == a ? xe : o->ax + nb[b] * dim;
    const double F = 2.0 * qc_rng_uniform(&o->rng) - 1.0;
    for (size_t d = 0; d < dim; d++) {
        double z = xe[d] + F * (xa[d] - xb[d]);
        x[d] = z < o->lo[d] ? o->lo[d] : z > o->hi[d] ? o->hi[d] : z;
    }
}

static void move_swarm_improved(qc_moqpso *o)
{
    const size_t n = (size_t)o->n, nq = (size_t)o->nq, dim = (size_t)o->dim;
    choose_guides(o);
    set_mbest(o, nq);
    const double beta = beta_at(o, o->iter + 1);
    const double pmut =
        o->spec.mutation * pow(1.0 - (double)o->iter / (double)o->max_iter, MUTATION_FADE);
    for (size_t i = 0; i < nq; i++) {
        double *x = o->x + i * dim;
        qpso_move(o, i, beta, !ABLATED(ABL_ATTR));
        if (ABLATED(ABL_FADE) && qc_rng_uniform(&o->rng) < pmut) {
            size_t d = (size_t)qc_rng_below(&o->rng, dim);
            x[d] = o->lo[d] + qc_rng_uniform(&o->rng) * (o->hi[d] - o->lo[d]);
        }
    }
    size_t nb[DE_K], nnb = 0;
    const int de = o->constrained && !ABLATED(ABL_DE);
    if (de)
        nnb = neighbours(o, o->aext[0], nb);
    for (size_t i = nq; i < n; i++) {
        double *x = o->x + i * dim;
        if (!ABLATED(ABL_SCEXT) && i - nq < SCOUT_EXT) {
            memcpy(x, o->ax + o->aext[(i - nq) % 2] * dim, dim * sizeof *x);
            poly_mutate(o, x);
        } else if (de && i - nq < SCOUT_EXT + DE_SCOUTS) {
            boundary_scout(o, x, nb, nnb);
        } else {
            mutate_front_guide(o, x);
        }
    }
}

/* --- ask / tell ------------------------------------------------------------ */

const double *qc_moqpso_ask(const qc_moqpso *o, size_t *n)
{
    if (o->done) {
        *n = 0;
        return NULL;
    }
    *n = (size_t)o->n;
    return o->x;
}

int qc_moqpso_tell(qc_moqpso *o, const double *f, const double *viol, const double *aux,
                   qc_error *err)
{
    const size_t n = (size_t)o->n, dim = (size_t)o->dim;
    if (o->done)
        return qc_fail(err, QC_EINVAL, NULL, "the optimizer has finished; nothing was asked");
    if (!f || !viol || (o->naux && !aux))
        return qc_fail(err, QC_EINVAL, NULL, "objectives, violations or aux values missing");
    /* Check everything first so that a refused tell leaves the state as it was. */
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(f[2 * i]) || !isfinite(f[2 * i + 1]) || !isfinite(viol[i]))
            return qc_fail(err, QC_ENUMERIC, NULL,
                           "evaluation %zu is not finite (f %g %g, viol %g)", i, f[2 * i],
                           f[2 * i + 1], viol[i]);
        if (viol[i] < 0)
            return qc_fail(err, QC_EINVAL, NULL, "evaluation %zu has a negative violation %g", i,
                           viol[i]);
    }

    /* Scouts (variant 2, slots nq..n-1) have no personal best. */
    for (size_t i = 0; i < (size_t)o->nq; i++) {
        const double *fi = f + 2 * i;
        int take;
        if (o->iter == 0 || qc_pareto_dominates(fi, viol[i], o->pf + 2 * i, o->pv[i]))
            take = 1;
        else if (qc_pareto_dominates(o->pf + 2 * i, o->pv[i], fi, viol[i]))
            take = 0;
        else
            take = qc_rng_uniform(&o->rng) < 0.5;
        if (take) {
            memcpy(o->px + i * dim, o->x + i * dim, dim * sizeof *o->px);
            o->pf[2 * i] = fi[0];
            o->pf[2 * i + 1] = fi[1];
            o->pv[i] = viol[i];
        }
    }
    for (size_t i = 0; i < n; i++)
        if (viol[i] > 0)
            o->constrained = 1;
    archive_update(o, f, viol, aux);
    o->iter++;
    o->sims += o->cost * o->n;
    if (o->iter >= o->max_iter) {
        o->done = 1;
        return QC_OK;
    }
    if (o->variant == QC_MOQPSO_IMPROVED)
        move_swarm_improved(o);
    else
        move_swarm(o);
    return QC_CONTINUE;
}

/* --- queries --------------------------------------------------------------- */

long qc_moqpso_iteration(const qc_moqpso *o)
{
    return o->iter;
}

long qc_moqpso_simulations(const qc_moqpso *o)
{
    return o->sims;
}

long qc_moqpso_budget_used_max(const qc_moqpso *o)
{
    return o->max_iter * o->n * o->cost;
}

size_t qc_moqpso_archive_size(const qc_moqpso *o)
{
    return o->k;
}

const double *qc_moqpso_archive_x(const qc_moqpso *o)
{
    return o->ax;
}

const double *qc_moqpso_archive_f(const qc_moqpso *o)
{
    return o->af;
}

const double *qc_moqpso_archive_viol(const qc_moqpso *o)
{
    return o->av;
}

const double *qc_moqpso_archive_aux(const qc_moqpso *o)
{
    return o->aaux;
}

/* --- checkpoints ----------------------------------------------------------- */

/* The parameters as bytes: saved first and compared byte for byte on load, so
 * a checkpoint only resumes the run it came from. */
static void put_params(qc_buf *b, const qc_moqpso_params *p)
{
    const qc_moqpso_spec *s = &p->spec;
    qc_buf_put_i64(b, p->dim);
    qc_buf_put_f64s(b, p->lo, (size_t)p->dim);
    qc_buf_put_f64s(b, p->hi, (size_t)p->dim);
    qc_buf_put_i64(b, p->cost);
    qc_buf_put_i64(b, p->naux);
    qc_buf_put_i64(b, p->variant);
    qc_buf_put_i64(b, s->particles);
    qc_buf_put_i64(b, s->budget);
    qc_buf_put_f64(b, s->beta_min);
    qc_buf_put_f64(b, s->beta_max);
    qc_buf_put_f64(b, s->guide_perc);
    qc_buf_put_f64(b, s->guide_prox);
    qc_buf_put_f64(b, s->extreme_guide);
    qc_buf_put_f64(b, s->mutation);
    qc_buf_put_f64(b, s->cluster_tol);
    qc_buf_put_i64(b, s->archive);
}

int qc_moqpso_save(const qc_moqpso *o, qc_buf *b)
{
    const size_t n = (size_t)o->n, dim = (size_t)o->dim, k = o->k;
    qc_moqpso_params p = {.dim = o->dim,
                          .lo = o->lo,
                          .hi = o->hi,
                          .spec = o->spec,
                          .cost = o->cost,
                          .naux = o->naux,
                          .variant = o->variant};
    qc_buf_put(b, moqpso_magic, sizeof moqpso_magic);
    put_params(b, &p);
    qc_buf_put_i64(b, o->iter);
    qc_buf_put_i64(b, o->sims);
    qc_buf_put_i64(b, o->done);
    qc_buf_put_i64(b, o->constrained);
    for (int j = 0; j < 4; j++)
        qc_buf_put_u64(b, o->rng.s[j]);
    qc_buf_put_f64s(b, o->x, n * dim);
    qc_buf_put_f64s(b, o->px, n * dim);
    qc_buf_put_f64s(b, o->pf, 2 * n);
    qc_buf_put_f64s(b, o->pv, n);
    qc_buf_put_u64(b, k);
    qc_buf_put_f64s(b, o->ax, k * dim);
    qc_buf_put_f64s(b, o->af, 2 * k);
    qc_buf_put_f64s(b, o->av, k);
    if (o->naux)
        qc_buf_put_f64s(b, o->aaux, k * (size_t)o->naux);
    return b->failed ? QC_ENOMEM : QC_OK;
}

static int check_params(const qc_moqpso_params *p, qc_reader *r, qc_error *err)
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
                       "the MOQPSO checkpoint was made with other parameters (or is truncated)");
    return QC_OK;
}

static int all_finite(const double *v, size_t n)
{
    for (size_t j = 0; j < n; j++)
        if (!isfinite(v[j]))
            return 0;
    return 1;
}

int qc_moqpso_load(const qc_moqpso_params *p, qc_reader *r, qc_moqpso **out, qc_error *err)
{
    char magic[sizeof moqpso_magic];
    int rc = validate(p, err);
    *out = NULL;
    if (rc != QC_OK)
        return rc;
    qc_reader_get(r, magic, sizeof magic);
    if (r->failed || memcmp(magic, moqpso_magic, sizeof magic) != 0)
        return qc_fail(err, QC_EFORMAT, NULL, "not a MOQPSO checkpoint of this version");
    rc = check_params(p, r, err);
    if (rc != QC_OK)
        return rc;
    qc_moqpso *o = alloc_state(p);
    if (!o)
        return qc_fail(err, QC_ENOMEM, NULL, "out of memory loading a MOQPSO checkpoint");
    const size_t n = (size_t)o->n, dim = (size_t)o->dim, na = (size_t)o->naux;
    int64_t iter = qc_reader_i64(r), sims = qc_reader_i64(r), done = qc_reader_i64(r);
    int64_t constrained = qc_reader_i64(r);
    for (int j = 0; j < 4; j++)
        o->rng.s[j] = qc_reader_u64(r);
    qc_reader_f64s(r, o->x, n * dim);
    qc_reader_f64s(r, o->px, n * dim);
    qc_reader_f64s(r, o->pf, 2 * n);
    qc_reader_f64s(r, o->pv, n);
    uint64_t k = qc_reader_u64(r);
    int ok = !r->failed && k <= o->cap;
    if (ok) {
        qc_reader_f64s(r, o->ax, (size_t)k * dim);
        qc_reader_f64s(r, o->af, 2 * (size_t)k);
        qc_reader_f64s(r, o->av, (size_t)k);
        if (na)
            qc_reader_f64s(r, o->aaux, (size_t)k * na);
    }
    if (r->failed) {
        qc_moqpso_free(o);
        return qc_fail(err, QC_EFORMAT, NULL, "the MOQPSO checkpoint is truncated");
    }
    ok = ok && iter >= 0 && iter <= o->max_iter && sims == iter * o->n * o->cost &&
         done == (iter == o->max_iter) && (k == 0) == (iter == 0) &&
         (constrained == 0 || constrained == 1) &&
         (o->rng.s[0] | o->rng.s[1] | o->rng.s[2] | o->rng.s[3]) && all_finite(o->x, n * dim) &&
         all_finite(o->px, n * dim) && all_finite(o->pf, 2 * n) && all_finite(o->pv, n) &&
         all_finite(o->ax, (size_t)k * dim) && all_finite(o->af, 2 * (size_t)k) &&
         all_finite(o->av, (size_t)k);
    if (!ok) {
        qc_moqpso_free(o);
        return qc_fail(err, QC_EFORMAT, NULL, "the MOQPSO checkpoint is inconsistent");
    }
    o->iter = (long)iter;
    o->sims = (long)sims;
    o->done = (int)done;
    o->constrained = (int)constrained;
    o->k = (size_t)k;
    *out = o;
    return QC_OK;
}
