/*
 * worker.h - the threads that run jobs: --workers N job runners sharing one
 * compute pool, plus one lease keeper.
 *
 * A runner claims the oldest queued job (store.h), builds its pipeline (from
 * the stored checkpoint when there is one), and steps it. Between steps it
 * stores progress (at most every second) and a checkpoint (at most every
 * QCD_CHECKPOINT_S seconds, spaced further by its size: QCD_CHECKPOINT_RATE,
 * and at every phase change). The lease keeper
 * renews the leases of every job this process runs every lease/3 (at most
 * every second), reads their cancel flags from the database (a cancel from
 * another process) and reaps expired leases every few seconds, never one
 * that this process holds: a lock that kept a renewal from landing in time
 * (a backup, an external BEGIN IMMEDIATE) must not make qcard take back its
 * own live job.
 *
 * Cancel reaches a running step through the exec cancel callback, which reads
 * an in-memory flag set by qcd_workers_cancel (the API's cancel handler), by
 * the lease keeper, or by shutdown: core/ then returns QC_ECANCELLED with the
 * state as before the step, so a checkpoint taken afterwards is still valid.
 * On shutdown each runner saves that checkpoint and releases its job to the
 * queue; the next start resumes it.
 */
#ifndef QCD_WORKER_H
#define QCD_WORKER_H

#include "pool.h"

#define QCD_LEASE_MS 30000 /* a lease lasts this long without renewal */
/* The shortest lease (--lease-seconds): three renewals fit in it, each
 * allowed to wait a second for a lock, so one slow commit of another
 * process (a checkpoint's fsync) never costs a healthy job its lease. */
#define QCD_LEASE_MIN_MS 3000
#define QCD_KEEPER_MS    1000 /* longest lease renewal / DB cancel poll period */
#define QCD_REAP_MS      5000 /* reaper period */
#define QCD_PROGRESS_S   1.0  /* progress stored at most this often */
#define QCD_CHECKPOINT_S 2.0  /* checkpoint at most this often (and at phase changes) */
/* ... and at most this many checkpoint bytes per second of computing: after
 * a checkpoint of n bytes the next waits n / QCD_CHECKPOINT_RATE s (phase
 * changes aside). The Monte Carlo phase's checkpoint grows with the samples
 * done (16 bytes a sample per design: 41 MB into a 10^6-sample job), and one
 * every 2 s wrote 20 MB/s and held the write lock for each. */
#define QCD_CHECKPOINT_RATE (2.0 * 1024 * 1024)
#define QCD_PRUNE_BATCH                                                                            \
    500                    /* finished jobs deleted per reaper tick at most (--retain-finished)    \
                            */
#define QCD_MAX_ATTEMPTS 5 /* claims in a row without progress before the reaper fails a job */

typedef struct qcd_workers qcd_workers;

typedef struct qcd_workers_config {
    const char *db_path;
    const char *host;     /* this host's name (orphans of dead processes here are requeued) */
    const char *instance; /* lease owners are "INSTANCE/wN"; NULL = "host:pid" */
    long lease_ms;        /* lease length; 0 = QCD_LEASE_MS; at least QCD_LEASE_MIN_MS */
    int workers;
    long retain_finished; /* > 0: the reaper deletes finished jobs past this many (newest kept) */
    qc_pool *pool;        /* borrowed; outlives the workers */
} qcd_workers_config;

/* Requeue this host's orphans, then start the threads. NULL + err on failure. */
qcd_workers *qcd_workers_start(const qcd_workers_config *cfg, char *err, size_t errlen);

/* A job was submitted: wake an idle runner now instead of at its next poll. */
void qcd_workers_wake(qcd_workers *w);

/* Ask the runner of job id (if it runs in this process) to stop it now. */
void qcd_workers_cancel(qcd_workers *w, const char *id);

/* Stop: interrupt running steps, checkpoint and release running jobs, join
 * every thread and free. NULL is fine. */
void qcd_workers_stop(qcd_workers *w);

#endif
