/*
 * mo.c - one interface over the robust-phase optimizers (mo.h).
 *
 * Each algorithm is a const table of functions over its own object (void *
 * here); the wrappers below adapt qc_moqpso and qc_nsga2 to it. "moqpso"
 * and "moqpso2" share qc_moqpso and differ only in params.variant
 * (QC_MOQPSO_PAPER, QC_MOQPSO_IMPROVED); NSGA-II runs with Deb's operator
 * settings (SBX eta 20, p 0.9; polynomial mutation eta 20, p 1/dim) and
 * population robust.particles.
 *
 * Checkpoint: the algorithm's number (u64), then the algorithm's own bytes,
 * so a checkpoint never resumes under another algorithm.
 */
#include "mo.h"

#include <stdlib.h>

#include "moqpso.h"
#include "nsga2.h"

typedef struct qc_mo_type {
    const char *name;
    int (*create)(const qc_mo_params *p, unsigned long long seed, void **st, qc_error *err);
    int (*load)(const qc_mo_params *p, qc_reader *r, void **st, qc_error *err);
    void (*free)(void *st);
    const double *(*ask)(const void *st, size_t *n);
    int (*tell)(void *st, const double *f, const double *viol, const double *aux, qc_error *err);
    long (*iteration)(const void *st);
    long (*simulations)(const void *st);
    long (*budget_used_max)(const void *st);
    size_t (*archive_size)(const void *st);
    const double *(*archive_x)(const void *st);
    const double *(*archive_f)(const void *st);
    const double *(*archive_viol)(const void *st);
    const double *(*archive_aux)(const void *st);
    int (*save)(const void *st, qc_buf *b);
} qc_mo_type;

struct qc_mo {
    const qc_mo_type *type;
    qc_algorithm alg;
    void *st;
};

/* --- MOQPSO (both variants) ------------------------------------------------ */

static qc_moqpso_params moqpso_params(const qc_mo_params *p)
{
    qc_moqpso_params mp = {.dim = p->dim,
                           .lo = p->lo,
                           .hi = p->hi,
                           .spec = p->spec,
                           .cost = p->cost,
                           .naux = p->naux,
                           .variant = p->spec.algorithm == QC_ALG_MOQPSO2 ? QC_MOQPSO_IMPROVED
                                                                          : QC_MOQPSO_PAPER};
    return mp;
}

static int mq_create(const qc_mo_params *p, unsigned long long seed, void **st, qc_error *err)
{
    qc_moqpso_params mp = moqpso_params(p);
    qc_moqpso *o;
    int rc = qc_moqpso_create(&mp, seed, &o, err);
    *st = o;
    return rc;
}
static int mq_load(const qc_mo_params *p, qc_reader *r, void **st, qc_error *err)
{
    qc_moqpso_params mp = moqpso_params(p);
    qc_moqpso *o;
    int rc = qc_moqpso_load(&mp, r, &o, err);
    *st = o;
    return rc;
}
static void mq_free(void *st)
{
    qc_moqpso_free(st);
}
static const double *mq_ask(const void *st, size_t *n)
{
    return qc_moqpso_ask(st, n);
}
static int mq_tell(void *st, const double *f, const double *v, const double *a, qc_error *err)
{
    return qc_moqpso_tell(st, f, v, a, err);
}
static long mq_iteration(const void *st)
{
    return qc_moqpso_iteration(st);
}
static long mq_simulations(const void *st)
{
    return qc_moqpso_simulations(st);
}
static long mq_budget(const void *st)
{
    return qc_moqpso_budget_used_max(st);
}
static size_t mq_size(const void *st)
{
    return qc_moqpso_archive_size(st);
}
static const double *mq_x(const void *st)
{
    return qc_moqpso_archive_x(st);
}
static const double *mq_f(const void *st)
{
    return qc_moqpso_archive_f(st);
}
static const double *mq_viol(const void *st)
{
    return qc_moqpso_archive_viol(st);
}
static const double *mq_aux(const void *st)
{
    return qc_moqpso_archive_aux(st);
}
static int mq_save(const void *st, qc_buf *b)
{
    return qc_moqpso_save(st, b);
}

/* --- NSGA-II ---------------------------------------------------------------- */

static qc_nsga2_params nsga2_params(const qc_mo_params *p)
{
    qc_nsga2_params np = qc_nsga2_deb(p->dim, p->lo, p->hi);
    np.population = p->spec.particles;
    np.budget = p->spec.budget;
    np.cost = p->cost;
    np.naux = p->naux;
    return np;
}

static int ng_create(const qc_mo_params *p, unsigned long long seed, void **st, qc_error *err)
{
    qc_nsga2_params np = nsga2_params(p);
    qc_nsga2 *o;
    int rc = qc_nsga2_create(&np, seed, &o, err);
    *st = o;
    return rc;
}
static int ng_load(const qc_mo_params *p, qc_reader *r, void **st, qc_error *err)
{
    qc_nsga2_params np = nsga2_params(p);
    qc_nsga2 *o;
    int rc = qc_nsga2_load(&np, r, &o, err);
    *st = o;
    return rc;
}
static void ng_free(void *st)
{
    qc_nsga2_free(st);
}
static const double *ng_ask(const void *st, size_t *n)
{
    return qc_nsga2_ask(st, n);
}
static int ng_tell(void *st, const double *f, const double *v, const double *a, qc_error *err)
{
    return qc_nsga2_tell(st, f, v, a, err);
}
static long ng_iteration(const void *st)
{
    return qc_nsga2_iteration(st);
}
static long ng_simulations(const void *st)
{
    return qc_nsga2_simulations(st);
}
static long ng_budget(const void *st)
{
    return qc_nsga2_budget_used_max(st);
}
static size_t ng_size(const void *st)
{
    return qc_nsga2_archive_size(st);
}
static const double *ng_x(const void *st)
{
    return qc_nsga2_archive_x(st);
}
static const double *ng_f(const void *st)
{
    return qc_nsga2_archive_f(st);
}
static const double *ng_viol(const void *st)
{
    return qc_nsga2_archive_viol(st);
}
static const double *ng_aux(const void *st)
{
    return qc_nsga2_archive_aux(st);
}
static int ng_save(const void *st, qc_buf *b)
{
    return qc_nsga2_save(st, b);
}

/* --- the tables ------------------------------------------------------------- */

#define MOQPSO_TABLE(name_)                                                                        \
    {                                                                                              \
        name_, mq_create, mq_load, mq_free, mq_ask, mq_tell, mq_iteration, mq_simulations,         \
            mq_budget, mq_size, mq_x, mq_f, mq_viol, mq_aux, mq_save                               \
    }

static const qc_mo_type moqpso_type = MOQPSO_TABLE("moqpso");
static const qc_mo_type moqpso2_type = MOQPSO_TABLE("moqpso2");
static const qc_mo_type nsga2_type = {"nsga2", ng_create,    ng_load,        ng_free,   ng_ask,
                                      ng_tell, ng_iteration, ng_simulations, ng_budget, ng_size,
                                      ng_x,    ng_f,         ng_viol,        ng_aux,    ng_save};

static const qc_mo_type *type_of(qc_algorithm alg)
{
    switch (alg) {
    case QC_ALG_MOQPSO:
        return &moqpso_type;
    case QC_ALG_MOQPSO2:
        return &moqpso2_type;
    case QC_ALG_NSGA2:
        return &nsga2_type;
    }
    return NULL;
}

const char *qc_mo_name(qc_algorithm alg)
{
    const qc_mo_type *t = type_of(alg);
    return t ? t->name : NULL;
}

/* --- the interface ---------------------------------------------------------- */

static int start(const qc_mo_params *p, qc_mo **out, const qc_mo_type **t, qc_error *err)
{
    *out = NULL;
    if (!p)
        return qc_fail(err, QC_EINVAL, NULL, "no parameters");
    *t = type_of(p->spec.algorithm);
    if (!*t)
        return qc_fail(err, QC_EINVAL, "/robust/algorithm", "unknown algorithm %d",
                       (int)p->spec.algorithm);
    return QC_OK;
}

static int finish(int rc, void *st, const qc_mo_type *t, qc_algorithm alg, qc_mo **out,
                  qc_error *err)
{
    if (rc != QC_OK)
        return rc;
    qc_mo *o = malloc(sizeof *o);
    if (!o) {
        t->free(st);
        return qc_fail(err, QC_ENOMEM, NULL, "out of memory for the optimizer");
    }
    o->type = t;
    o->alg = alg;
    o->st = st;
    *out = o;
    return QC_OK;
}

int qc_mo_create(const qc_mo_params *p, unsigned long long seed, qc_mo **out, qc_error *err)
{
    const qc_mo_type *t;
    int rc = start(p, out, &t, err);
    if (rc != QC_OK)
        return rc;
    void *st = NULL;
    rc = t->create(p, seed, &st, err);
    return finish(rc, st, t, p->spec.algorithm, out, err);
}

int qc_mo_load(const qc_mo_params *p, qc_reader *r, qc_mo **out, qc_error *err)
{
    const qc_mo_type *t;
    int rc = start(p, out, &t, err);
    if (rc != QC_OK)
        return rc;
    uint64_t alg = qc_reader_u64(r);
    if (r->failed || alg != (uint64_t)p->spec.algorithm)
        return qc_fail(err, QC_EFORMAT, NULL,
                       "the optimizer checkpoint is of another algorithm (or truncated)");
    void *st = NULL;
    rc = t->load(p, r, &st, err);
    return finish(rc, st, t, p->spec.algorithm, out, err);
}

int qc_mo_save(const qc_mo *o, qc_buf *b)
{
    qc_buf_put_u64(b, (uint64_t)o->alg);
    int rc = o->type->save(o->st, b);
    return rc != QC_OK ? rc : (b->failed ? QC_ENOMEM : QC_OK);
}

void qc_mo_free(qc_mo *o)
{
    if (!o)
        return;
    o->type->free(o->st);
    free(o);
}

qc_algorithm qc_mo_algorithm(const qc_mo *o)
{
    return o->alg;
}

const double *qc_mo_ask(const qc_mo *o, size_t *n)
{
    return o->type->ask(o->st, n);
}

int qc_mo_tell(qc_mo *o, const double *f, const double *viol, const double *aux, qc_error *err)
{
    return o->type->tell(o->st, f, viol, aux, err);
}

long qc_mo_iteration(const qc_mo *o)
{
    return o->type->iteration(o->st);
}

long qc_mo_simulations(const qc_mo *o)
{
    return o->type->simulations(o->st);
}

long qc_mo_budget_used_max(const qc_mo *o)
{
    return o->type->budget_used_max(o->st);
}

size_t qc_mo_archive_size(const qc_mo *o)
{
    return o->type->archive_size(o->st);
}

const double *qc_mo_archive_x(const qc_mo *o)
{
    return o->type->archive_x(o->st);
}

const double *qc_mo_archive_f(const qc_mo *o)
{
    return o->type->archive_f(o->st);
}

const double *qc_mo_archive_viol(const qc_mo *o)
{
    return o->type->archive_viol(o->st);
}

const double *qc_mo_archive_aux(const qc_mo *o)
{
    return o->type->archive_aux(o->st);
}
