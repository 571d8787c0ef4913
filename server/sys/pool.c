/*
 * pool.c - the shared compute pool (see pool.h).
 *
 * DESIGN. A parallel_for call becomes a `batch` on a ring of pending batches,
 * guarded by one mutex. Each batch hands out chunks [next, next + grain) until
 * exhausted; a worker takes one chunk from the batch at the head and then
 * rotates the ring, so concurrent jobs alternate chunk by chunk (fair
 * sharing). The caller sleeps on its batch's condition variable until every
 * chunk has finished (`done == n`). Work functions run unlocked. Chunks write
 * disjoint outputs, so the order in which they run cannot change results.
 */
#include "pool.h"

#include <errno.h>
#include <pthread.h>
#include <stdlib.h>
#include <unistd.h>

typedef struct batch {
    qc_task_fn fn;
    void *arg;
    size_t n, grain, next, done;
    pthread_cond_t finished;
    struct batch *prev, *nextb; /* ring of batches with chunks left to hand out */
} batch;

struct qc_pool {
    pthread_mutex_t lock;
    pthread_cond_t work;
    batch *head; /* NULL when nothing is pending */
    int stopping;
    int nthreads;
    pthread_t *threads;
};

static void ring_remove(qc_pool *p, batch *b)
{
    if (b->nextb == b) {
        p->head = NULL;
    } else {
        b->prev->nextb = b->nextb;
        b->nextb->prev = b->prev;
        if (p->head == b)
            p->head = b->nextb;
    }
    b->prev = b->nextb = NULL;
}

static void ring_append(qc_pool *p, batch *b)
{
    if (!p->head) {
        b->prev = b->nextb = b;
        p->head = b;
    } else {
        batch *tail = p->head->prev;
        b->prev = tail;
        b->nextb = p->head;
        tail->nextb = b;
        p->head->prev = b;
    }
}

static void *worker_main(void *vp)
{
    qc_pool *p = vp;
    pthread_mutex_lock(&p->lock);
    for (;;) {
        while (!p->head && !p->stopping)
            pthread_cond_wait(&p->work, &p->lock);
        if (!p->head && p->stopping)
            break;
        batch *b = p->head;
        size_t begin = b->next;
        size_t end = begin + b->grain < b->n ? begin + b->grain : b->n;
        b->next = end;
        if (b->next >= b->n)
            ring_remove(p, b);
        else
            p->head = b->nextb; /* rotate: the next chunk goes to another job */
        pthread_mutex_unlock(&p->lock);

        b->fn(b->arg, begin, end);

        pthread_mutex_lock(&p->lock);
        b->done += end - begin;
        if (b->done == b->n)
            pthread_cond_signal(&b->finished);
    }
    pthread_mutex_unlock(&p->lock);
    return NULL;
}

static void pool_parallel_for(void *ctx, size_t n, size_t grain, qc_task_fn fn, void *arg)
{
    qc_pool *p = ctx;
    if (n == 0)
        return;
    batch b = {.fn = fn, .arg = arg, .n = n, .grain = grain ? grain : 1};
    pthread_cond_init(&b.finished, NULL);
    pthread_mutex_lock(&p->lock);
    ring_append(p, &b);
    pthread_cond_broadcast(&p->work);
    while (b.done < b.n)
        pthread_cond_wait(&b.finished, &p->lock);
    pthread_mutex_unlock(&p->lock);
    pthread_cond_destroy(&b.finished);
}

qc_pool *qc_pool_create(int threads)
{
    if (threads < 1 || threads > 256) {
        errno = EINVAL;
        return NULL;
    }
    qc_pool *p = calloc(1, sizeof *p);
    if (!p)
        return NULL;
    p->threads = calloc((size_t)threads, sizeof *p->threads);
    if (!p->threads) {
        free(p);
        return NULL;
    }
    pthread_mutex_init(&p->lock, NULL);
    pthread_cond_init(&p->work, NULL);
    for (int i = 0; i < threads; i++) {
        int rc = pthread_create(&p->threads[i], NULL, worker_main, p);
        if (rc != 0) {
            p->nthreads = i;
            qc_pool_free(p);
            errno = rc;
            return NULL;
        }
    }
    p->nthreads = threads;
    return p;
}

void qc_pool_free(qc_pool *p)
{
    if (!p)
        return;
    pthread_mutex_lock(&p->lock);
    p->stopping = 1;
    pthread_cond_broadcast(&p->work);
    pthread_mutex_unlock(&p->lock);
    for (int i = 0; i < p->nthreads; i++)
        pthread_join(p->threads[i], NULL);
    pthread_cond_destroy(&p->work);
    pthread_mutex_destroy(&p->lock);
    free(p->threads);
    free(p);
}

int qc_pool_threads(const qc_pool *p)
{
    return p ? p->nthreads : 1;
}

qc_exec qc_pool_exec(qc_pool *p, int (*cancelled)(void *), void *cancel_ctx)
{
    qc_exec e = {.parallel_for = p ? pool_parallel_for : NULL,
                 .ctx = p,
                 .cancelled = cancelled,
                 .cancel_ctx = cancel_ctx,
                 .threads = qc_pool_threads(p)};
    return e;
}

int qc_pool_default_threads(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : (n > 256 ? 256 : (int)n);
}
