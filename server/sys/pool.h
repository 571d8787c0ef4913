/*
 * pool.h - a fixed set of compute threads shared by every job of a process.
 *
 * qc_pool_exec() gives a qc_exec whose parallel_for hands ranges of work to
 * the pool's threads and blocks the calling thread until they are all done.
 * Several threads may call parallel_for at once (one per running job): the
 * pool takes chunks from the pending calls in rotation, so jobs share the
 * compute threads fairly. The calling thread does not compute, so a process
 * uses exactly `threads` compute threads however many jobs run.
 * A pool of 1 thread still runs the work on that thread (same results: work
 * items write only their own outputs).
 */
#ifndef QC_POOL_H
#define QC_POOL_H

#include "exec.h"

typedef struct qc_pool qc_pool;

/* Start `threads` threads (1..256). Returns NULL on failure (errno set). */
qc_pool *qc_pool_create(int threads);

/* Wait for pending work, stop and join the threads, free. NULL is fine. */
void qc_pool_free(qc_pool *pool);

int qc_pool_threads(const qc_pool *pool);

/* An executor backed by the pool, with an optional cancel callback. */
qc_exec qc_pool_exec(qc_pool *pool, int (*cancelled)(void *), void *cancel_ctx);

/* Number of online processors (at least 1). */
int qc_pool_default_threads(void);

#endif
