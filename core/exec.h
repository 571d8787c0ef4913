/*
 * exec.h - how core/ runs independent work in parallel without owning threads.
 *
 * core/ has no threads of its own. A caller that wants parallelism passes a
 * qc_exec whose parallel_for splits [0, n) into chunks and calls fn on each
 * chunk, from any thread, then returns when every chunk is done. Tasks write
 * only to their own output slots, so results never depend on how the range is
 * split or on the number of threads. A NULL exec (or NULL parallel_for) runs
 * everything on the calling thread.
 *
 * cancelled, when set, is polled by core/ between chunks of long work; a
 * non-zero answer makes the current step return QC_ECANCELLED with the
 * object's state as it was before the step. It is called from the compute
 * threads, several at once: it must be thread-safe (read an atomic flag).
 */
#ifndef QC_EXEC_H
#define QC_EXEC_H

#include <stddef.h>

typedef void (*qc_task_fn)(void *arg, size_t begin, size_t end);

typedef struct qc_exec {
    /* Run fn(arg, b, e) over a partition of [0, n) into ranges of about
     * `grain` items; returns after all ranges ran. */
    void (*parallel_for)(void *ctx, size_t n, size_t grain, qc_task_fn fn, void *arg);
    void *ctx;
    int (*cancelled)(void *cancel_ctx); /* may be NULL */
    void *cancel_ctx;
    int threads; /* informational: how many threads parallel_for uses */
} qc_exec;

/* Run fn over [0, n) through exec (serially when exec or its parallel_for is
 * NULL). */
void qc_exec_run(const qc_exec *exec, size_t n, size_t grain, qc_task_fn fn, void *arg);

/* Non-zero when the caller asked to stop. */
int qc_exec_cancelled(const qc_exec *exec);

#endif
