/*
 * test_store.c - the SQLite store on a real database file in a temp folder:
 * migrations, submit/get/list with keyset pagination, the queue protocol
 * (claim, heartbeat, checkpoint, finish, fail, cancel, release), fencing by
 * lease token, the reaper, orphan requeue at start, delete, and concurrent
 * claims from several connections (no job claimed twice).
 */
#define _DEFAULT_SOURCE /* mkdtemp */
#include "qctest.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <sqlite3.h>

#include "qcd_util.h"
#include "store.h"

static char dir[256];
static char dbpath[320];

static qcd_store *open_db(void)
{
    char err[256] = "";
    qcd_store *s = qcd_store_open(dbpath, 1, 5000, err, sizeof err);
    if (!s)
        printf("open: %s\n", err);
    return s;
}

static void submit_n(qcd_store *s, int n, int64_t t0, char ids[][33])
{
    for (int i = 0; i < n; i++) {
        qcd_new_id(ids[i]);
        char name[32];
        snprintf(name, sizeof name, "job %d", i);
        int rc = qcd_store_submit(s, ids[i], name, "{}", "{\"x\":1}", t0 + i, 0);
        check(rc == QCD_OK, "submit %d: %s", i, qcd_store_strerror(rc));
    }
}

static void test_migrations(void)
{
    qcd_store *s = open_db();
    check(s != NULL, "open creates and migrates");
    int v = -1;
    check(qcd_store_ping(s, &v) == QCD_OK, "ping");
    check(v == qcd_migrations[qcd_nmigrations - 1].version, "user_version %d after migrate", v);
    qcd_store_close(s);
    s = open_db();
    check(s != NULL, "reopen of a migrated database");
    qcd_store_close(s);

    /* A database from a newer qcard is refused. */
    char newer[400];
    snprintf(newer, sizeof newer, "%s/newer.db", dir);
    sqlite3 *db;
    sqlite3_open(newer, &db);
    sqlite3_exec(db, "PRAGMA user_version = 999", NULL, NULL, NULL);
    sqlite3_close(db);
    char err[256] = "";
    s = qcd_store_open(newer, 1, 1000, err, sizeof err);
    check(s == NULL && strstr(err, "newer") != NULL, "newer schema refused (%s)", err);
    qcd_store_close(s);
}

static void test_submit_list(void)
{
    qcd_store *s = open_db();
    char ids[5][33];
    submit_n(s, 5, 1000000, ids);

    qcd_job_row r;
    check(qcd_store_get(s, ids[2], 1, &r) == QCD_OK, "get");
    check(r.status == QCD_QUEUED && strcmp(r.name, "job 2") == 0, "get: queued, name");
    check(r.request && strcmp(r.request, "{}") == 0 && strcmp(r.spec, "{\"x\":1}") == 0,
          "get: request and spec text");
    check(r.created_at == 1000002 && r.started_at == 0 && r.progress.budget == -1,
          "get: timestamps and progress");
    qcd_job_row_clear(&r);
    check(qcd_store_get(s, "00000000000000000000000000000000", 0, &r) == QCD_NOTFOUND,
          "get unknown -> NOTFOUND");

    /* Pages of 2, newest first. */
    qcd_job_row rows[2];
    int n, more, seen = 0;
    int64_t ac = 0;
    char aid[33] = "";
    int ok_order = 1;
    for (int page = 0; page < 4; page++) {
        int rc = qcd_store_list(s, -1, ac, page ? aid : NULL, 2, rows, &n, &more);
        check(rc == QCD_OK, "list page %d", page);
        for (int i = 0; i < n; i++) {
            if (strcmp(rows[i].id, ids[4 - seen]) != 0)
                ok_order = 0;
            seen++;
        }
        if (n > 0) {
            ac = rows[n - 1].created_at;
            snprintf(aid, sizeof aid, "%s", rows[n - 1].id);
        }
        for (int i = 0; i < n; i++)
            qcd_job_row_clear(&rows[i]);
        if (!more)
            break;
    }
    check(seen == 5 && ok_order, "list: 5 jobs over 3 pages, newest first (%d)", seen);

    check(qcd_store_list(s, QCD_RUNNING, 0, NULL, 2, rows, &n, &more) == QCD_OK && n == 0,
          "list ?status=running is empty");

    /* --max-queue */
    char id[33];
    qcd_new_id(id);
    check(qcd_store_submit(s, id, "", "{}", "{}", 2000000, 5) == QCD_FULL, "max_queue 5 -> FULL");
    check(qcd_store_submit(s, id, "", "{}", "{}", 2000000, 6) == QCD_OK, "max_queue 6 -> OK");

    long counts[QCD_NSTATUS];
    check(qcd_store_counts(s, counts) == QCD_OK && counts[QCD_QUEUED] == 6, "counts: 6 queued");
    qcd_store_close(s);
}

/* Delete every job so that each test starts from an empty queue. */
static void wipe(void)
{
    sqlite3 *db;
    sqlite3_open(dbpath, &db);
    sqlite3_exec(db, "PRAGMA foreign_keys=ON; DELETE FROM jobs", NULL, NULL, NULL);
    sqlite3_close(db);
}

static void test_queue_protocol(void)
{
    wipe();
    qcd_store *s = open_db();
    char ids[3][33];
    submit_n(s, 3, 5000000, ids);

    qcd_claim c;
    int rc = qcd_store_claim(s, "testhost:1/w0", 6000000, 30000, &c);
    check(rc == QCD_OK && strcmp(c.id, ids[0]) == 0, "claim takes the oldest");
    check(c.attempts == 1 && c.token > 0 && strcmp(c.request, "{}") == 0, "claim: attempt 1");

    qcd_progress p = {"robust", 0.25, 100, 400};
    int cancel = -1;
    rc = qcd_store_heartbeat(s, c.id, c.token, 6001000, 30000, &p, 1.5, "ckpt-1", 6, &cancel);
    check(rc == QCD_OK && cancel == 0, "heartbeat with the token");
    rc = qcd_store_heartbeat(s, c.id, c.token + 1, 6001000, 30000, &p, 1.5, NULL, 0, &cancel);
    check(rc == QCD_LOST, "heartbeat with a wrong token -> LOST");

    void *data;
    size_t len;
    rc = qcd_store_checkpoint(s, c.id, &data, &len);
    check(rc == QCD_OK && len == 6 && memcmp(data, "ckpt-1", 6) == 0, "checkpoint read back");
    free(data);

    qcd_job_row r;
    qcd_store_get(s, c.id, 0, &r);
    check(r.status == QCD_RUNNING && strcmp(r.progress.phase, "robust") == 0 &&
              r.progress.simulations == 100 && r.progress.budget == 400 && r.started_at == 6000000,
          "running row carries progress");
    check_rel(r.progress.fraction, 0.25, 0.0, "progress fraction stored exactly");
    check_abs(r.run_seconds, 1.5, 0.0, "run_seconds stored exactly");
    qcd_job_row_clear(&r);

    check(qcd_store_delete(s, c.id) == QCD_CONFLICT, "delete running -> CONFLICT");

    /* Cancel while running: a flag the heartbeat returns. */
    int was = -1;
    check(qcd_store_cancel(s, c.id, 6002000, &was) == QCD_OK && was == QCD_RUNNING,
          "cancel running -> OK (requested)");
    qcd_store_heartbeat(s, c.id, c.token, 6002500, 30000, &p, 2.0, NULL, 0, &cancel);
    check(cancel == 1, "heartbeat reports cancel_requested");
    check(qcd_store_mark_cancelled(s, c.id, c.token, 6003000, 2.0) == QCD_OK, "mark cancelled");
    check(qcd_store_checkpoint(s, c.id, &data, &len) == QCD_NOTFOUND,
          "checkpoint dropped when cancelled");
    check(qcd_store_cancel(s, c.id, 6004000, &was) == QCD_CONFLICT && was == QCD_CANCELLED,
          "cancel a cancelled job -> CONFLICT");

    /* Cancel while queued: at once. */
    check(qcd_store_cancel(s, ids[2], 6004000, &was) == QCD_OK && was == QCD_QUEUED,
          "cancel queued -> OK");
    qcd_store_get(s, ids[2], 0, &r);
    check(r.status == QCD_CANCELLED && r.finished_at == 6004000, "queued job is cancelled");
    qcd_job_row_clear(&r);
    qcd_claim_clear(&c);

    /* Claim the second, release it (shutdown), claim again: new token. */
    rc = qcd_store_claim(s, "testhost:1/w0", 7000000, 30000, &c);
    check(rc == QCD_OK && strcmp(c.id, ids[1]) == 0, "claim the next");
    int64_t old = c.token;
    qcd_progress p2 = {"deterministic", 0.5, 200, 400};
    check(qcd_store_release(s, c.id, c.token, 7001000, &p2, 3.0, "ckpt-2", 6) == QCD_OK, "release");
    qcd_store_get(s, c.id, 0, &r);
    check(r.status == QCD_QUEUED && r.attempts == 0 && r.progress.simulations == 200 &&
              r.run_seconds == 3.0,
          "released job is queued, attempt not counted, progress kept");
    qcd_job_row_clear(&r);
    qcd_claim_clear(&c);
    rc = qcd_store_claim(s, "testhost:1/w0", 7002000, 30000, &c);
    check(rc == QCD_OK && strcmp(c.id, ids[1]) == 0 && c.token != old && c.run_seconds == 3.0,
          "reclaim: new token, run_seconds carried");
    rc = qcd_store_checkpoint(s, c.id, &data, &len);
    check(rc == QCD_OK && len == 6 && memcmp(data, "ckpt-2", 6) == 0,
          "checkpoint survives release");
    free(data);
    check(qcd_store_finish(s, c.id, old, 7003000, &p2, 4.0, "{}", 2, "\"e\"", 0) == QCD_LOST,
          "finish with the stale token -> LOST");
    char *body;
    char etag[64];
    check(qcd_store_result(s, c.id, &body, &len, etag) == QCD_NOTFOUND,
          "no result after a stale finish");
    qcd_progress pd = {"done", 1.0, 400, 400};
    check(qcd_store_finish(s, c.id, c.token, 7004000, &pd, 4.0, "{\"r\":1}", 7, "\"abc\"", 3) ==
              QCD_OK,
          "finish with the token");
    rc = qcd_store_result(s, c.id, &body, &len, etag);
    check(rc == QCD_OK && len == 7 && strcmp(body, "{\"r\":1}") == 0 &&
              strcmp(etag, "\"abc\"") == 0,
          "result stored once, with its ETag");
    free(body);
    check(qcd_store_get(s, c.id, 0, &r) == QCD_OK && r.warnings == 3,
          "the result's warning count is stored with it");
    qcd_job_row_clear(&r);
    check(qcd_store_get(s, ids[2], 0, &r) == QCD_OK && r.warnings == -1,
          "a job without a result has no warning count (-1)");
    qcd_job_row_clear(&r);
    check(qcd_store_finish(s, c.id, c.token, 7005000, &pd, 4.0, "{}", 2, "\"x\"", 0) == QCD_LOST,
          "second finish -> LOST");
    qcd_claim_clear(&c);
    check(qcd_store_claim(s, "testhost:1/w0", 7006000, 30000, &c) == QCD_EMPTY,
          "nothing left to claim");

    /* Delete a finished job: row, result and events go. */
    check(qcd_store_delete(s, ids[1]) == QCD_OK, "delete finished");
    check(qcd_store_get(s, ids[1], 0, &r) == QCD_NOTFOUND, "deleted job is gone");
    check(qcd_store_result(s, ids[1], &body, &len, etag) == QCD_NOTFOUND, "its result is gone");
    check(qcd_store_delete(s, ids[1]) == QCD_NOTFOUND, "delete again -> NOTFOUND");
    qcd_claim_clear(&c);
    qcd_store_close(s);
}

static void test_fail_and_reap(void)
{
    wipe();
    qcd_store *s = open_db();
    char ids[2][33];
    submit_n(s, 2, 8000000, ids);
    qcd_claim c;
    qcd_store_claim(s, "testhost:1/w0", 8100000, 30000, &c);
    check(qcd_store_fail(s, c.id, c.token, 8100500, -5, "NaN in the model", 0.5) == QCD_OK, "fail");
    qcd_job_row r;
    qcd_store_get(s, c.id, 0, &r);
    check(r.status == QCD_FAILED && r.has_error && r.error_code == -5 &&
              strcmp(r.error_message, "NaN in the model") == 0,
          "failed row carries its error");
    qcd_job_row_clear(&r);
    qcd_claim_clear(&c);

    /* The reaper: an expired lease goes back to the queue, twice, then fails. */
    int rq, fl;
    for (int attempt = 1; attempt <= 3; attempt++) {
        int64_t t = 8200000 + attempt * 100000;
        qcd_store_claim(s, "otherhost:42/w0", t, 30000, &c);
        check(c.attempts == attempt, "reap loop: attempt %d", c.attempts);
        qcd_store_reap(s, t + 29999, 3, &rq, &fl);
        check(rq == 0 && fl == 0, "lease not yet expired: nothing reaped");
        qcd_store_reap(s, t + 30001, 3, &rq, &fl);
        if (attempt < 3)
            check(rq == 1 && fl == 0, "expired lease requeued (attempt %d)", attempt);
        else
            check(rq == 0 && fl == 1, "expired lease after 3 attempts -> failed");
        int cancel;
        check(qcd_store_heartbeat(s, c.id, c.token, t + 30002, 30000, NULL, 0, NULL, 0, &cancel) ==
                  QCD_LOST,
              "the old holder's heartbeat is fenced off");
        qcd_claim_clear(&c);
    }
    qcd_store_get(s, ids[1], 0, &r);
    check(r.status == QCD_FAILED && r.error_code == -1000, "reaped job failed with a lease error");
    qcd_job_row_clear(&r);
    qcd_store_close(s);
}

static void test_orphans(void)
{
    wipe();
    qcd_store *s = open_db();
    char ids[3][33];
    submit_n(s, 3, 9000000, ids);

    pid_t child = fork();
    if (child == 0)
        _exit(0);
    waitpid(child, NULL, 0); /* a pid that is surely dead now */

    char dead[64], mine[64], alive[64];
    snprintf(dead, sizeof dead, "testhost:%ld/w0", (long)child);
    snprintf(mine, sizeof mine, "testhost:%ld/w1", (long)getpid());
    snprintf(alive, sizeof alive, "testhost:%ld/w0", (long)getppid());
    qcd_claim c[3];
    qcd_store_claim(s, dead, 9100000, 600000, &c[0]);
    qcd_store_claim(s, mine, 9100000, 600000, &c[1]);
    qcd_store_claim(s, alive, 9100000, 600000, &c[2]);
    int rq = -1;
    check(qcd_store_requeue_orphans(s, "otherhost", 9100001, 5, &rq) == QCD_OK && rq == 0,
          "orphans of another host are left alone");
    check(qcd_store_requeue_orphans(s, "testhost", 9100001, 5, &rq) == QCD_OK && rq == 2,
          "a dead pid's and this pid's jobs are requeued (%d)", rq);
    qcd_job_row r;
    qcd_store_get(s, c[2].id, 0, &r);
    check(r.status == QCD_RUNNING, "a live process keeps its job");
    qcd_job_row_clear(&r);
    qcd_store_get(s, c[0].id, 0, &r);
    check(r.status == QCD_QUEUED && r.attempts == 1, "orphan queued with its attempt counted");
    qcd_job_row_clear(&r);
    for (int i = 0; i < 3; i++)
        qcd_claim_clear(&c[i]);
    qcd_store_close(s);
}

/* Several connections claim concurrently: every job is claimed exactly once. */
#define NCLAIM   60
#define NTHREADS 4
static int claimed_by[NCLAIM];
static char claim_ids[NCLAIM][33];

static void *claimer(void *arg)
{
    int me = (int)(long)arg;
    qcd_store *s = open_db();
    if (!s)
        return NULL;
    char owner[64];
    snprintf(owner, sizeof owner, "racehost:1/w%d", me);
    for (;;) {
        qcd_claim c;
        int rc = qcd_store_claim(s, owner, qcd_now_ms(), 60000, &c);
        if (rc == QCD_EMPTY)
            break;
        if (rc != QCD_OK)
            continue; /* busy: try again */
        for (int i = 0; i < NCLAIM; i++)
            if (strcmp(claim_ids[i], c.id) == 0)
                __atomic_add_fetch(&claimed_by[i], 1, __ATOMIC_SEQ_CST);
        qcd_store_finish(s, c.id, c.token, qcd_now_ms(), NULL, 0, "{}", 2, "\"x\"", 0);
        qcd_claim_clear(&c);
    }
    qcd_store_close(s);
    return NULL;
}

static void test_concurrent_claims(void)
{
    wipe();
    qcd_store *s = open_db();
    submit_n(s, NCLAIM, 10000000, claim_ids);
    qcd_store_close(s);
    pthread_t th[NTHREADS];
    for (long i = 0; i < NTHREADS; i++)
        pthread_create(&th[i], NULL, claimer, (void *)i);
    for (int i = 0; i < NTHREADS; i++)
        pthread_join(th[i], NULL);
    int once = 0;
    for (int i = 0; i < NCLAIM; i++)
        once += claimed_by[i] == 1;
    check(once == NCLAIM, "%d threads: each of %d jobs claimed exactly once (%d)", NTHREADS, NCLAIM,
          once);
    s = open_db();
    long counts[QCD_NSTATUS];
    qcd_store_counts(s, counts);
    check(counts[QCD_SUCCEEDED] == NCLAIM, "all %d succeeded", NCLAIM);
    qcd_store_close(s);
}

static void test_util(void)
{
    char a[33], b[33];
    qcd_new_id(a);
    qcd_new_id(b);
    check(qcd_valid_id(a) && qcd_valid_id(b) && strcmp(a, b) != 0, "ids are valid and distinct");
    check(!qcd_valid_id("../etc") && !qcd_valid_id(""), "invalid ids refused");
    char enc[64], dec[64];
    const char *msg = "1700000000000:0123456789abcdef";
    qcd_b64url_encode(msg, strlen(msg), enc);
    long n = qcd_b64url_decode(enc, dec, sizeof dec);
    check(n == (long)strlen(msg) && memcmp(dec, msg, (size_t)n) == 0, "base64url round trip");
    check(qcd_b64url_decode("a", dec, sizeof dec) < 0 && qcd_b64url_decode("@@@@", dec, 64) < 0,
          "bad base64url refused");
    char ts[32];
    qcd_rfc3339(86400123, ts);
    check(strcmp(ts, "1970-01-02T00:00:00.123Z") == 0, "rfc3339 %s", ts);
    check(qcd_secure_equal("tok", "tok") && !qcd_secure_equal("tok", "tok2") &&
              !qcd_secure_equal("", "x"),
          "token comparison");
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/qcar-store-XXXXXX");
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    snprintf(dbpath, sizeof dbpath, "%s/test.db", dir);
    test_util();
    test_migrations();
    test_submit_list();
    test_queue_protocol();
    test_fail_and_reap();
    test_orphans();
    test_concurrent_claims();
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        printf("could not remove %s\n", dir);
    return check_summary("store");
}
