/*
 * test_mo.c - the optimizer interface (core/mo.h) and robust.algorithm in the
 * pipeline: every algorithm (moqpso, moqpso2, nsga2) on a small ZDT1 job is
 * deterministic, resumes from a checkpoint taken after any step with the
 * identical result, and a cancelled step changes nothing; a checkpoint never
 * resumes under another algorithm; qc_mo's "moqpso" is qc_moqpso itself; an
 * unknown algorithm is refused.
 */
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "job.h"
#include "mo.h"
#include "moqpso.h"
#include "pipeline.h"
#include "qctest.h"
#include "zdt.h"

static const qc_algorithm ALGS[] = {QC_ALG_MOQPSO, QC_ALG_MOQPSO2, QC_ALG_NSGA2};
#define NALGS (sizeof ALGS / sizeof ALGS[0])

static void small_zdt1(qc_job *job, qc_algorithm alg)
{
    qc_job_defaults(job);
    job->problem = QC_PROBLEM_ZDT1;
    job->dimensions = 10;
    job->seed = 42;
    job->robust.algorithm = alg;
    job->robust.particles = 20;
    job->robust.archive = 30;
    job->robust.budget = 20 * 25 + 11; /* 25 evaluations, 11 simulations left over */
}

/* The result's numbers as one byte string (caller frees): front, indicators,
 * history, simulations. */
static unsigned char *result_bytes(const qc_pipeline *p, size_t *len)
{
    const qc_result *r = qc_pipeline_result(p);
    if (!r)
        return NULL;
    qc_buf b;
    qc_buf_init(&b);
    qc_buf_put_u64(&b, r->npareto);
    qc_buf_put_f64s(&b, r->pareto_x, r->npareto * (size_t)r->dim);
    qc_buf_put_f64s(&b, r->pareto_f, r->npareto * 2);
    qc_buf_put_f64s(&b, r->pareto_viol, r->npareto);
    qc_buf_put_f64(&b, r->hypervolume);
    qc_buf_put_f64(&b, r->igd);
    qc_buf_put_i64(&b, r->simulations);
    qc_buf_put(&b, r->history, r->nhistory * sizeof *r->history);
    return qc_buf_take(&b, len);
}

static unsigned char *finish(qc_pipeline *p, size_t *len, long *steps)
{
    qc_error err;
    int rc;
    long n = 1;
    while ((rc = qc_pipeline_step(p, &err)) == QC_CONTINUE)
        n++;
    if (steps)
        *steps = n;
    if (rc != QC_OK) {
        printf("pipeline: %s\n", err.message);
        return NULL;
    }
    return result_bytes(p, len);
}

static int same(const unsigned char *a, size_t na, const unsigned char *b, size_t nb)
{
    return a && b && na == nb && memcmp(a, b, na) == 0;
}

typedef struct cancel_ctx {
    atomic_int fire;
} cancel_ctx;

static int cancel_cb(void *vp)
{
    return atomic_load(&((cancel_ctx *)vp)->fire);
}

static void test_pipeline(qc_algorithm alg)
{
    const char *name = qc_mo_name(alg);
    qc_job job;
    small_zdt1(&job, alg);
    qc_error err;
    qc_pipeline *p;

    /* Determinism. */
    size_t la = 0, lb = 0;
    long steps = 0;
    check(qc_pipeline_create(&job, NULL, &p, &err) == QC_OK, "%s: create", name);
    unsigned char *want = finish(p, &la, &steps);
    const qc_result *r = qc_pipeline_result(p);
    check(want && r->npareto > 3 && r->simulations == 20 * 25 && r->hypervolume > 0,
          "%s: a ZDT1 front of %zu points, HV %.3f, %ld simulations", name, r ? r->npareto : 0,
          r ? r->hypervolume : 0, r ? r->simulations : 0);
    qc_pipeline_free(p);
    qc_pipeline_create(&job, NULL, &p, &err);
    unsigned char *again = finish(p, &lb, NULL);
    qc_pipeline_free(p);
    check(same(want, la, again, lb), "%s: the same job twice gives identical results", name);
    free(again);

    /* A checkpoint after every step resumes to the identical result. */
    int all = 1;
    for (long k = 0; k < steps; k++) {
        qc_pipeline_create(&job, NULL, &p, &err);
        for (long s = 0; s < k; s++)
            qc_pipeline_step(p, &err);
        qc_buf b;
        qc_buf_init(&b);
        all &= qc_pipeline_save(p, &b) == QC_OK;
        qc_pipeline_free(p);
        qc_pipeline *q;
        if (qc_pipeline_load(&job, NULL, b.data, b.len, &q, &err) == QC_OK) {
            unsigned char *got = finish(q, &lb, NULL);
            all &= same(want, la, got, lb);
            free(got);
            qc_pipeline_free(q);
        } else {
            printf("%s: step %ld: %s\n", name, k, err.message);
            all = 0;
        }
        /* The same checkpoint under each other algorithm is refused. */
        if (k == steps / 2)
            for (size_t o = 0; o < NALGS; o++) {
                if (ALGS[o] == alg)
                    continue;
                qc_job other;
                small_zdt1(&other, ALGS[o]);
                q = NULL;
                check(qc_pipeline_load(&other, NULL, b.data, b.len, &q, &err) == QC_EFORMAT &&
                          q == NULL,
                      "%s: its checkpoint is refused by a %s job", name, qc_mo_name(ALGS[o]));
            }
        qc_buf_free(&b);
    }
    check(all, "%s: resumed after each of %ld steps, the identical result", name, steps);

    /* A cancelled step returns QC_ECANCELLED and changes nothing: carry on,
     * or checkpoint and resume, and the result is the same. */
    cancel_ctx cc;
    atomic_init(&cc.fire, 0);
    qc_exec ex = {.cancelled = cancel_cb, .cancel_ctx = &cc};
    int ok = 1;
    for (long at = 0; at < steps; at += 7) {
        qc_pipeline_create(&job, &ex, &p, &err);
        for (long s = 0; s < at; s++)
            qc_pipeline_step(p, &err);
        atomic_store(&cc.fire, 1);
        ok &= qc_pipeline_step(p, &err) == QC_ECANCELLED;
        atomic_store(&cc.fire, 0);
        qc_buf b;
        qc_buf_init(&b);
        qc_pipeline_save(p, &b);
        unsigned char *got = finish(p, &lb, NULL);
        ok &= same(want, la, got, lb);
        free(got);
        qc_pipeline_free(p);
        qc_pipeline *q;
        if (qc_pipeline_load(&job, NULL, b.data, b.len, &q, &err) == QC_OK) {
            got = finish(q, &lb, NULL);
            ok &= same(want, la, got, lb);
            free(got);
            qc_pipeline_free(q);
        } else {
            ok = 0;
        }
        qc_buf_free(&b);
    }
    check(ok, "%s: a cancelled step changes nothing (continued or resumed)", name);
    free(want);
    qc_job_clear(&job);
}

/* qc_mo's "moqpso" is qc_moqpso with the paper's variant, draw for draw; a
 * qc_mo checkpoint names its algorithm. */
static void test_interface(void)
{
    enum { DIM = 6 };
    double lo[DIM], hi[DIM];
    qc_zdt_bounds(QC_PROBLEM_ZDT2, DIM, lo, hi);
    qc_job job;
    qc_job_defaults(&job);
    qc_mo_params mp = {.dim = DIM, .lo = lo, .hi = hi, .spec = job.robust, .cost = 1, .naux = 0};
    mp.spec.particles = 12;
    mp.spec.budget = 12 * 15;
    qc_moqpso_params qp = {.dim = DIM,
                           .lo = lo,
                           .hi = hi,
                           .spec = mp.spec,
                           .cost = 1,
                           .naux = 0,
                           .variant = QC_MOQPSO_PAPER};
    qc_mo *m;
    qc_moqpso *q;
    qc_error err;
    check(qc_mo_create(&mp, 5, &m, &err) == QC_OK && qc_moqpso_create(&qp, 5, &q, &err) == QC_OK,
          "create through qc_mo and directly");
    check(qc_mo_algorithm(m) == QC_ALG_MOQPSO && qc_mo_budget_used_max(m) == 180,
          "algorithm and planned budget");
    int rc1 = QC_CONTINUE, rc2 = QC_CONTINUE, same_x = 1;
    double f[2 * 12], v[12] = {0};
    while (rc1 == QC_CONTINUE && rc2 == QC_CONTINUE) {
        size_t n1, n2;
        const double *x1 = qc_mo_ask(m, &n1), *x2 = qc_moqpso_ask(q, &n2);
        same_x &= n1 == n2 && memcmp(x1, x2, n1 * DIM * sizeof *x1) == 0;
        for (size_t i = 0; i < n1; i++)
            qc_zdt_eval(QC_PROBLEM_ZDT2, DIM, x1 + i * DIM, f + 2 * i);
        rc1 = qc_mo_tell(m, f, v, NULL, &err);
        rc2 = qc_moqpso_tell(q, f, v, NULL, &err);
    }
    size_t k = qc_mo_archive_size(m);
    check(rc1 == QC_OK && rc2 == QC_OK && same_x && k == qc_moqpso_archive_size(q) &&
              memcmp(qc_mo_archive_f(m), qc_moqpso_archive_f(q), 2 * k * sizeof(double)) == 0 &&
              qc_mo_iteration(m) == 15 && qc_mo_simulations(m) == 180,
          "qc_mo moqpso = qc_moqpso (variant 0), every ask and the archive");

    qc_buf b;
    qc_buf_init(&b);
    check(qc_mo_save(m, &b) == QC_OK, "save");
    qc_reader r;
    qc_mo *back;
    qc_reader_init(&r, b.data, b.len);
    check(qc_mo_load(&mp, &r, &back, &err) == QC_OK && qc_mo_archive_size(back) == k,
          "load under the same algorithm");
    qc_mo_free(back);
    qc_mo_params other = mp;
    other.spec.algorithm = QC_ALG_NSGA2;
    qc_reader_init(&r, b.data, b.len);
    back = NULL;
    check(qc_mo_load(&other, &r, &back, &err) == QC_EFORMAT && back == NULL,
          "a moqpso checkpoint is refused for nsga2");
    qc_buf_free(&b);

    other.spec.algorithm = (qc_algorithm)7;
    check(qc_mo_create(&other, 1, &back, &err) == QC_EINVAL && back == NULL &&
              strcmp(err.path, "/robust/algorithm") == 0,
          "an unknown algorithm is refused at /robust/algorithm");
    check(strcmp(qc_mo_name(QC_ALG_MOQPSO), "moqpso") == 0 &&
              strcmp(qc_mo_name(QC_ALG_MOQPSO2), "moqpso2") == 0 &&
              strcmp(qc_mo_name(QC_ALG_NSGA2), "nsga2") == 0 && qc_mo_name((qc_algorithm)7) == NULL,
          "names");
    qc_mo_free(m);
    qc_mo_free(NULL);
    qc_moqpso_free(q);
    qc_job_clear(&job);
}

int main(void)
{
    for (size_t a = 0; a < NALGS; a++)
        test_pipeline(ALGS[a]);
    test_interface();
    return check_summary("mo");
}
