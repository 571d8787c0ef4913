/*
 * test_store_pg.c - the PostgreSQL store (store_pg.c behind store.h) on a real
 * server: migrations (twice, and from several connections at once), the
 * queue protocol with fencing, leases on the database clock (the caller's
 * `now` is ignored), the reaper, bytes stored verbatim, keyset pagination,
 * the queue cap, concurrent claims from several connections (no job claimed
 * twice) and reconnection after the server dropped the connection.
 *
 * QCAR_TEST_PG_URL names an empty database (tests/pg/run.sh creates one);
 * without it the test is skipped (exit 77).
 */
#define _DEFAULT_SOURCE
#include "qctest.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <libpq-fe.h>

#include "qcd_util.h"
#include "store.h"

static const char *url;

static qcd_store *open_db(int migrate)
{
    char err[512] = "";
    qcd_store *s = qcd_store_open(url, migrate, 5000, err, sizeof err);
    if (!s)
        printf("open: %s\n", err);
    return s;
}

static void sql(const char *q)
{
    PGconn *c = PQconnectdb(url);
    PGresult *r = PQexec(c, q);
    if (PQresultStatus(r) != PGRES_COMMAND_OK && PQresultStatus(r) != PGRES_TUPLES_OK)
        printf("sql %s: %s\n", q, PQerrorMessage(c));
    PQclear(r);
    PQfinish(c);
}

static void nap(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static void submit_n(qcd_store *s, int n, char ids[][33])
{
    for (int i = 0; i < n; i++) {
        qcd_new_id(ids[i]);
        char name[32];
        snprintf(name, sizeof name, "job %d", i);
        int rc = qcd_store_submit(s, ids[i], name, "{}", "{\"x\":1}", 0, 0);
        check(rc == QCD_OK, "submit %d: %s (%s)", i, qcd_store_strerror(rc), qcd_store_errmsg(s));
        nap(2); /* distinct created_at (database clock, ms) */
    }
}

static void *migrator(void *arg)
{
    qcd_store *s = open_db(1);
    *(int *)arg = s != NULL;
    qcd_store_close(s);
    return NULL;
}

static void test_migrations(void)
{
    pthread_t th[4];
    int ok[4] = {0};
    for (int i = 0; i < 4; i++)
        pthread_create(&th[i], NULL, migrator, &ok[i]);
    for (int i = 0; i < 4; i++)
        pthread_join(th[i], NULL);
    check(ok[0] && ok[1] && ok[2] && ok[3], "4 connections migrate an empty database at once");
    qcd_store *s = open_db(1);
    int v = -1;
    check(s && qcd_store_ping(s, &v) == QCD_OK && v == 3, "schema version 3 (%d)", v);
    check(qcd_store_quick_check(s, (char[64]){0}, 64) == QCD_OK, "quick_check is a no-op");
    qcd_store_close(s);
    sql("INSERT INTO qcar_schema (version, name) VALUES (999, 'future')");
    char err[512] = "";
    s = qcd_store_open(url, 1, 5000, err, sizeof err);
    check(!s && strstr(err, "newer") != NULL, "a newer schema is refused: %s", err);
    qcd_store_close(s);
    sql("DELETE FROM qcar_schema WHERE version = 999");
    s = qcd_store_open("postgresql:///nosuchdb_qcar?host=/nonexistent", 0, 100, err, sizeof err);
    check(!s && strstr(err, "PostgreSQL") != NULL, "unreachable server: %s", err);
}

static void wipe(void)
{
    sql("DELETE FROM jobs");
}

static void test_queue_protocol(void)
{
    wipe();
    qcd_store *s = open_db(0);
    char ids[3][33];
    submit_n(s, 3, ids);

    qcd_job_row r;
    check(qcd_store_get(s, ids[0], 1, &r) == QCD_OK && r.status == QCD_QUEUED &&
              r.instance == NULL && strcmp(r.spec, "{\"x\":1}") == 0 &&
              strcmp(r.name, "job 0") == 0 && r.created_at > 1700000000000,
          "queued row, no instance yet, database time");
    qcd_job_row_clear(&r);

    qcd_claim c;
    int rc = qcd_store_claim(s, "inst-a/w0", 1, 30000, &c); /* `now` ignored */
    check(rc == QCD_OK && strcmp(c.id, ids[0]) == 0, "claim takes the oldest");
    check(c.attempts == 1 && c.token > 0 && strcmp(c.request, "{}") == 0, "claim: attempt 1");

    qcd_progress p = {"robust", 0.1 + 0.2, 100, 400};
    int cancel = -1;
    const char ck[] = {'c', 0, 'k', (char)0xff, (char)0x80, 0};
    rc = qcd_store_heartbeat(s, c.id, c.token, 0, 30000, &p, 1.0 / 3.0, ck, sizeof ck, &cancel);
    check(rc == QCD_OK && cancel == 0, "heartbeat with the token");
    rc = qcd_store_heartbeat(s, c.id, c.token + 1, 0, 30000, &p, 1.5, NULL, 0, &cancel);
    check(rc == QCD_LOST, "heartbeat with a wrong token -> LOST");
    check(qcd_store_renew(s, c.id, c.token, 0, 30000, &cancel) == QCD_OK, "renew");
    check(qcd_store_renew(s, c.id, c.token + 1, 0, 30000, &cancel) == QCD_LOST,
          "renew with a wrong token -> LOST");

    void *data;
    size_t len;
    rc = qcd_store_checkpoint(s, c.id, &data, &len);
    check(rc == QCD_OK && len == sizeof ck && memcmp(data, ck, len) == 0,
          "checkpoint bytes read back verbatim (NUL, 0xff)");
    free(data);

    qcd_store_get(s, c.id, 0, &r);
    check(r.status == QCD_RUNNING && strcmp(r.progress.phase, "robust") == 0 &&
              r.progress.simulations == 100 && r.progress.budget == 400 && r.started_at > 0 &&
              r.instance && strcmp(r.instance, "inst-a") == 0,
          "running row carries progress and the instance");
    check(r.progress.fraction == 0.1 + 0.2, "fraction stored exactly");
    check(r.run_seconds == 1.0 / 3.0, "run_seconds stored exactly");
    qcd_job_row_clear(&r);

    check(qcd_store_delete(s, c.id) == QCD_CONFLICT, "delete running -> CONFLICT");
    int was = -1;
    check(qcd_store_cancel(s, c.id, 0, &was) == QCD_OK && was == QCD_RUNNING,
          "cancel running -> OK (requested)");
    qcd_store_heartbeat(s, c.id, c.token, 0, 30000, &p, 2.0, NULL, 0, &cancel);
    check(cancel == 1, "heartbeat reports cancel_requested");
    check(qcd_store_mark_cancelled(s, c.id, c.token, 0, 2.0) == QCD_OK, "mark cancelled");
    check(qcd_store_checkpoint(s, c.id, &data, &len) == QCD_NOTFOUND,
          "checkpoint dropped when cancelled");
    check(qcd_store_cancel(s, c.id, 0, &was) == QCD_CONFLICT && was == QCD_CANCELLED,
          "cancel a cancelled job -> CONFLICT");
    check(qcd_store_cancel(s, "00000000000000000000000000000000", 0, &was) == QCD_NOTFOUND,
          "cancel an unknown job -> NOTFOUND");
    check(qcd_store_cancel(s, ids[2], 0, &was) == QCD_OK && was == QCD_QUEUED,
          "cancel queued -> OK");
    qcd_store_get(s, ids[2], 0, &r);
    check(r.status == QCD_CANCELLED && r.finished_at > 0, "queued job is cancelled");
    qcd_job_row_clear(&r);
    qcd_claim_clear(&c);

    rc = qcd_store_claim(s, "inst-b/w1", 0, 30000, &c);
    check(rc == QCD_OK && strcmp(c.id, ids[1]) == 0, "claim the next");
    int64_t old = c.token;
    qcd_progress p2 = {"deterministic", 0.5, 200, -1};
    check(qcd_store_release(s, c.id, c.token, 0, &p2, 3.0, "ckpt-2", 6) == QCD_OK, "release");
    qcd_store_get(s, c.id, 0, &r);
    check(r.status == QCD_QUEUED && r.attempts == 0 && r.progress.simulations == 200 &&
              r.progress.budget == -1 && r.run_seconds == 3.0,
          "released job is queued, attempt not counted, progress kept");
    qcd_job_row_clear(&r);
    qcd_claim_clear(&c);
    rc = qcd_store_claim(s, "inst-c/w0", 0, 30000, &c);
    check(rc == QCD_OK && strcmp(c.id, ids[1]) == 0 && c.token != old && c.run_seconds == 3.0,
          "reclaim: new token, run_seconds carried");
    check(qcd_store_finish(s, c.id, old, 0, &p2, 4.0, "{}", 2, "\"e\"", 0) == QCD_LOST,
          "finish with the stale token -> LOST");
    char *body;
    char etag[64];
    check(qcd_store_result(s, c.id, &body, &len, etag) == QCD_NOTFOUND,
          "no result after a stale finish");
    qcd_progress pd = {"done", 1.0, 400, 400};
    const char doc[] = "{\"r\":1.0000000000000002,\"s\":\"\xc3\xa9\"}";
    check(qcd_store_finish(s, c.id, c.token, 0, &pd, 4.0, doc, strlen(doc), "\"abc\"", 3) == QCD_OK,
          "finish with the token");
    rc = qcd_store_result(s, c.id, &body, &len, etag);
    check(rc == QCD_OK && len == strlen(doc) && strcmp(body, doc) == 0 &&
              strcmp(etag, "\"abc\"") == 0,
          "result bytes stored verbatim, with the ETag");
    free(body);
    qcd_store_get(s, c.id, 0, &r);
    check(r.status == QCD_SUCCEEDED && r.instance && strcmp(r.instance, "inst-c") == 0,
          "the instance of the last claim stays after the end");
    check(r.warnings == 3, "the result's warning count is stored with it");
    qcd_job_row_clear(&r);
    check(qcd_store_finish(s, c.id, c.token, 0, &pd, 4.0, "{}", 2, "\"x\"", 0) == QCD_LOST,
          "second finish -> LOST");
    qcd_claim_clear(&c);
    check(qcd_store_claim(s, "inst-a/w0", 0, 30000, &c) == QCD_EMPTY, "nothing left to claim");

    long counts[QCD_NSTATUS];
    check(qcd_store_counts(s, counts) == QCD_OK && counts[QCD_SUCCEEDED] == 1 &&
              counts[QCD_CANCELLED] == 2 && counts[QCD_QUEUED] == 0,
          "counts per status");
    check(qcd_store_delete(s, ids[1]) == QCD_OK, "delete finished");
    check(qcd_store_get(s, ids[1], 0, &r) == QCD_NOTFOUND, "deleted job is gone");
    check(qcd_store_result(s, ids[1], &body, &len, etag) == QCD_NOTFOUND, "its result is gone");
    check(qcd_store_delete(s, ids[1]) == QCD_NOTFOUND, "delete again -> NOTFOUND");
    qcd_store_close(s);
}

static void test_list_and_cap(void)
{
    wipe();
    qcd_store *s = open_db(0);
    char ids[7][33];
    submit_n(s, 7, ids);
    qcd_job_row rows[3];
    int n, more, seen = 0;
    int64_t ac = 0;
    char aid[33] = "";
    int ok = 1;
    for (int page = 0; page < 5; page++) {
        int rc = qcd_store_list(s, -1, ac, seen ? aid : NULL, 3, rows, &n, &more);
        if (rc != QCD_OK)
            ok = 0;
        for (int i = 0; i < n; i++) {
            if (strcmp(rows[i].id, ids[6 - seen]) != 0)
                ok = 0;
            seen++;
        }
        if (n) {
            ac = rows[n - 1].created_at;
            snprintf(aid, sizeof aid, "%s", rows[n - 1].id);
        }
        for (int i = 0; i < n; i++)
            qcd_job_row_clear(&rows[i]);
        if (!more)
            break;
    }
    check(ok && seen == 7, "pages of 3 walk all 7 jobs once, newest first (%d)", seen);
    check(qcd_store_list(s, QCD_RUNNING, 0, NULL, 3, rows, &n, &more) == QCD_OK && n == 0,
          "status filter");
    char id[33];
    qcd_new_id(id);
    check(qcd_store_submit(s, id, "", "{}", "{}", 0, 7) == QCD_FULL, "queue cap -> FULL");
    check(qcd_store_submit(s, id, "", "{}", "{}", 0, 8) == QCD_OK, "under the cap -> OK");
    check(qcd_store_submit(s, id, "", "{}", "{}", 0, 0) == QCD_EDB, "duplicate id -> EDB");
    qcd_store_close(s);
}

static void test_reap_db_clock(void)
{
    wipe();
    qcd_store *s = open_db(0);
    char ids[1][33];
    submit_n(s, 1, ids);
    int rq, fl;
    for (int attempt = 1; attempt <= 3; attempt++) {
        qcd_claim c;
        /* A `now` far in the future changes nothing: leases are on the
         * database clock. */
        qcd_store_claim(s, "inst-x/w0", INT64_MAX / 4, 300, &c);
        check(c.attempts == attempt, "reap loop: attempt %d", c.attempts);
        qcd_store_reap(s, INT64_MAX / 2, 3, &rq, &fl);
        check(rq == 0 && fl == 0, "lease not yet expired on the database clock: nothing reaped");
        nap(450);
        qcd_store_reap(s, 0, 3, &rq, &fl);
        if (attempt < 3)
            check(rq == 1 && fl == 0, "expired lease requeued (attempt %d)", attempt);
        else
            check(rq == 0 && fl == 1, "expired lease after 3 attempts -> failed");
        int cancel;
        check(qcd_store_heartbeat(s, c.id, c.token, 0, 30000, NULL, 0, NULL, 0, &cancel) ==
                  QCD_LOST,
              "the old holder's heartbeat is fenced off");
        qcd_claim_clear(&c);
    }
    qcd_job_row r;
    qcd_store_get(s, ids[0], 0, &r);
    check(r.status == QCD_FAILED && r.error_code == -1000 && r.error_message &&
              strstr(r.error_message, "3 times"),
          "reaped job failed with a lease error");
    qcd_job_row_clear(&r);
    qcd_store_close(s);
}

#define NCLAIM   60
#define NTHREADS 4
static int claimed_by[NCLAIM];
static char claim_ids[NCLAIM][33];

static void *claimer(void *arg)
{
    int me = (int)(long)arg;
    qcd_store *s = open_db(0);
    if (!s)
        return NULL;
    char owner[64];
    snprintf(owner, sizeof owner, "race-%d/w0", me);
    for (;;) {
        qcd_claim c;
        int rc = qcd_store_claim(s, owner, 0, 60000, &c);
        if (rc == QCD_EMPTY)
            break;
        if (rc != QCD_OK)
            continue;
        for (int i = 0; i < NCLAIM; i++)
            if (strcmp(claim_ids[i], c.id) == 0)
                __atomic_add_fetch(&claimed_by[i], 1, __ATOMIC_SEQ_CST);
        qcd_store_finish(s, c.id, c.token, 0, NULL, 0, "{}", 2, "\"x\"", 0);
        qcd_claim_clear(&c);
    }
    qcd_store_close(s);
    return NULL;
}

static void test_concurrent_claims(void)
{
    wipe();
    qcd_store *s = open_db(0);
    for (int i = 0; i < NCLAIM; i++) {
        qcd_new_id(claim_ids[i]);
        qcd_store_submit(s, claim_ids[i], "", "{}", "{}", 0, 0);
    }
    qcd_store_close(s);
    pthread_t th[NTHREADS];
    for (long i = 0; i < NTHREADS; i++)
        pthread_create(&th[i], NULL, claimer, (void *)i);
    for (int i = 0; i < NTHREADS; i++)
        pthread_join(th[i], NULL);
    int once = 0;
    for (int i = 0; i < NCLAIM; i++)
        once += claimed_by[i] == 1;
    check(once == NCLAIM, "%d connections: each of %d jobs claimed exactly once (%d)", NTHREADS,
          NCLAIM, once);
    s = open_db(0);
    long counts[QCD_NSTATUS];
    qcd_store_counts(s, counts);
    check(counts[QCD_SUCCEEDED] == NCLAIM, "all %d succeeded", NCLAIM);
    qcd_store_close(s);
}

static void test_reconnect(void)
{
    wipe();
    qcd_store *s = open_db(0);
    char ids[1][33];
    submit_n(s, 1, ids);
    /* The server drops every qcard connection (as in a restart). */
    sql("SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE application_name = 'qcard'");
    qcd_job_row r;
    check(qcd_store_get(s, ids[0], 0, &r) == QCD_OK, "a read after the drop reconnects");
    qcd_job_row_clear(&r);
    sql("SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE application_name = 'qcard'");
    qcd_claim c;
    check(qcd_store_claim(s, "inst-r/w0", 0, 30000, &c) == QCD_OK,
          "a write transaction after the drop reconnects (its BEGIN is re-sent)");
    qcd_claim_clear(&c);
    qcd_store_close(s);
}

int main(void)
{
    url = getenv("QCAR_TEST_PG_URL");
    if (!url || !*url) {
        printf("SKIP: QCAR_TEST_PG_URL is not set (tests/pg/run.sh sets it)\n");
        return 77;
    }
    test_migrations();
    test_queue_protocol();
    test_list_and_cap();
    test_reap_db_clock();
    test_concurrent_claims();
    test_reconnect();
    return check_summary("store_pg");
}
