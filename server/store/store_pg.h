/*
 * store_pg.h - the PostgreSQL backend behind the qcd_store interface
 * (store.h). Internal to the store: store.c opens a qcd_pg when --db is a
 * postgresql:// (or postgres://) URI and forwards every qcd_store_* call to
 * the matching qcd_pg_* function here, with the same arguments and the same
 * return codes.
 *
 * Differences from SQLite, by design (SERVICE-NOTES §2.5):
 * - Lease times come from the database clock: lease_until, heartbeat_at and
 *   every timestamp are computed with qcd_now_ms() in SQL (now() of the
 *   transaction), never from the caller's `now`, so instances with skewed
 *   clocks agree on who holds what. The `now` arguments are ignored.
 * - Claims use FOR UPDATE SKIP LOCKED at READ COMMITTED.
 * - Migrations (schema/sql/pg/NNN_*.sql, embedded as qcd_pg_migrations) run
 *   in one transaction under pg_advisory_xact_lock, so several instances may
 *   start at once; no session advisory lock is ever taken.
 * - One connection per qcd_pg (so per thread, as with SQLite). When the
 *   server goes away a call reconnects with backoff for up to busy_ms (the
 *   SQLite busy timeout's role) and then answers QCD_BUSY: the API answers
 *   503 with Retry-After, the workers retry. A statement is re-sent after a
 *   reconnect only when nothing of it can have run (a read, or the BEGIN of
 *   a write transaction); a COMMIT lost with the connection answers
 *   QCD_BUSY (it may have happened: fenced writes then answer QCD_LOST).
 */
#ifndef QCD_STORE_PG_H
#define QCD_STORE_PG_H

#include "store.h"

typedef struct qcd_pg qcd_pg;

extern const qcd_migration qcd_pg_migrations[];
extern const int qcd_pg_nmigrations;

/* 1 when path is a postgresql:// or postgres:// URI. */
int qcd_pg_is_uri(const char *path);

/* NULL + err when the server cannot be reached (or, with migrate, when the
 * migrations fail) or when qcard was built without PostgreSQL support. */
qcd_pg *qcd_pg_open(const char *uri, int migrate, int busy_ms, char *err, size_t errlen);
void qcd_pg_close(qcd_pg *p);
const char *qcd_pg_errmsg(const qcd_pg *p);
int qcd_pg_ping(qcd_pg *p, int *version);
int qcd_pg_submit(qcd_pg *p, const char *id, const char *name, const char *request,
                  const char *spec, long max_queue);
int qcd_pg_get(qcd_pg *p, const char *id, int with_text, qcd_job_row *out);
int qcd_pg_list(qcd_pg *p, int status, int64_t after_created, const char *after_id, int limit,
                qcd_job_row *rows, int *n, int *more);
int qcd_pg_cancel(qcd_pg *p, const char *id, int *was);
int qcd_pg_delete(qcd_pg *p, const char *id);
int qcd_pg_claim(qcd_pg *p, const char *owner, const char *instance, int64_t lease_ms,
                 qcd_claim *out);
int qcd_pg_checkpoint(qcd_pg *p, const char *id, void **data, size_t *len);
int qcd_pg_heartbeat(qcd_pg *p, const char *id, int64_t token, int64_t lease_ms,
                     const qcd_progress *pr, double run_seconds, const void *ckpt, size_t ckpt_len,
                     int *cancel);
int qcd_pg_renew(qcd_pg *p, const char *id, int64_t token, int64_t lease_ms, int *cancel);
int qcd_pg_finish(qcd_pg *p, const char *id, int64_t token, const qcd_progress *pr,
                  double run_seconds, const void *body, size_t len, const char *etag,
                  int warnings);
int qcd_pg_fail(qcd_pg *p, const char *id, int64_t token, int code, const char *message,
                double run_seconds);
int qcd_pg_mark_cancelled(qcd_pg *p, const char *id, int64_t token, double run_seconds);
int qcd_pg_release(qcd_pg *p, const char *id, int64_t token, const qcd_progress *pr,
                   double run_seconds, const void *ckpt, size_t ckpt_len);
int qcd_pg_reap(qcd_pg *p, int max_attempts, int *requeued, int *failed);
int qcd_pg_requeue_orphans(qcd_pg *p, const char *host, int max_attempts, int *requeued);
int qcd_pg_result(qcd_pg *p, const char *id, char **body, size_t *len, char etag[64]);
int qcd_pg_counts(qcd_pg *p, long counts[QCD_NSTATUS]);

#endif
