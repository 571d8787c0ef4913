-- 001_init.sql: the job queue, results, checkpoints and an event log.
--
-- The jobs table IS the queue. A worker claims a queued row inside
-- BEGIN IMMEDIATE by setting status='running' and a fresh random
-- lease_token; every later write of that worker is fenced with
-- "WHERE id = ? AND lease_token = ?" (0 rows changed = lease lost, stop).
-- Times are integer milliseconds since the Unix epoch (UTC).
-- Applied by qcard at start (PRAGMA user_version = 1 afterwards).

CREATE TABLE jobs (
    id               TEXT PRIMARY KEY,          -- 32 hex digits, time-ordered
    name             TEXT NOT NULL DEFAULT '',
    status           TEXT NOT NULL
                     CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    request          TEXT NOT NULL,             -- the job document as submitted (compact JSON)
    spec             TEXT NOT NULL,             -- normalised spec, defaults filled in
    created_at       INTEGER NOT NULL,
    started_at       INTEGER,                   -- first claim
    finished_at      INTEGER,
    updated_at       INTEGER NOT NULL,
    attempts         INTEGER NOT NULL DEFAULT 0, -- claims that did not end in a clean release
    lease_owner      TEXT,                      -- "host:pid/worker" of the holder
    lease_token      INTEGER,                   -- fencing token of the current claim
    lease_until      INTEGER,                   -- renewed by each heartbeat
    heartbeat_at     INTEGER,
    cancel_requested INTEGER NOT NULL DEFAULT 0,
    phase            TEXT,                      -- progress, written with each heartbeat
    fraction         REAL NOT NULL DEFAULT 0,
    simulations      INTEGER NOT NULL DEFAULT 0,
    budget           INTEGER,
    run_seconds      REAL NOT NULL DEFAULT 0,   -- compute time over all attempts
    error_code       INTEGER,
    error_message    TEXT,
    row_version      INTEGER NOT NULL DEFAULT 0 -- bumped by every change (status ETag)
) STRICT;

-- Claim order: oldest queued first.
CREATE INDEX jobs_queue ON jobs (status, created_at, id);
-- Listing, newest first, with or without a status filter (keyset pagination).
CREATE INDEX jobs_list ON jobs (created_at DESC, id DESC);
CREATE INDEX jobs_status_list ON jobs (status, created_at DESC, id DESC);

-- The result document (qc_result_to_json + qc_json_dump bytes), written once
-- in the same transaction that marks the job succeeded.
CREATE TABLE results (
    job_id     TEXT PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    body       BLOB NOT NULL,
    etag       TEXT NOT NULL,
    created_at INTEGER NOT NULL
) STRICT;

-- The latest checkpoint (qc_pipeline_save bytes) of a job, replaced in place.
CREATE TABLE checkpoints (
    job_id      TEXT PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    data        BLOB NOT NULL,
    phase       TEXT,
    simulations INTEGER NOT NULL DEFAULT 0,
    saved_at    INTEGER NOT NULL
) STRICT;

-- What happened to a job, in order (submitted, claimed, released, requeued,
-- cancel_requested, cancelled, succeeded, failed). For operators; no API.
CREATE TABLE events (
    seq    INTEGER PRIMARY KEY,
    job_id TEXT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    at     INTEGER NOT NULL,
    kind   TEXT NOT NULL,
    detail TEXT
) STRICT;
CREATE INDEX events_job ON events (job_id, seq);
