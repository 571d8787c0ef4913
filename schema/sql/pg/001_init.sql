-- pg/001_init.sql: the PostgreSQL twin of ../001_init.sql (same tables, same
-- columns, same meaning). The jobs table IS the queue; a worker claims the
-- oldest queued row with FOR UPDATE SKIP LOCKED at READ COMMITTED, and every
-- later write of that worker is fenced with "WHERE id = $1 AND lease_token =
-- $2". Times are integer milliseconds since the Unix epoch (UTC), always from
-- the database clock (qcd_now_ms() below), never from an instance's clock.
-- Applied by qcard at start, in one transaction under
-- pg_advisory_xact_lock; qcar_schema records the applied versions.

CREATE FUNCTION qcd_now_ms() RETURNS bigint
    LANGUAGE sql STABLE
    AS $$ SELECT (extract(epoch FROM now()) * 1000)::bigint $$;

CREATE TABLE jobs (
    id               text COLLATE "C" PRIMARY KEY, -- 32 hex digits, time-ordered
    name             text NOT NULL DEFAULT '',
    status           text NOT NULL
                     CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    request          text NOT NULL,
    spec             text NOT NULL,
    created_at       bigint NOT NULL,
    started_at       bigint,
    finished_at      bigint,
    updated_at       bigint NOT NULL,
    attempts         integer NOT NULL DEFAULT 0,
    lease_owner      text,                      -- "instance/worker" of the holder
    lease_token      bigint,
    lease_until      bigint,                    -- database clock + lease length
    heartbeat_at     bigint,
    cancel_requested integer NOT NULL DEFAULT 0,
    phase            text,
    fraction         double precision NOT NULL DEFAULT 0,
    simulations      bigint NOT NULL DEFAULT 0,
    budget           bigint,
    run_seconds      double precision NOT NULL DEFAULT 0,
    error_code       integer,
    error_message    text,
    row_version      bigint NOT NULL DEFAULT 0
);

CREATE INDEX jobs_queue ON jobs (status, created_at, id);
CREATE INDEX jobs_list ON jobs (created_at DESC, id DESC);
CREATE INDEX jobs_status_list ON jobs (status, created_at DESC, id DESC);

-- The result document bytes, verbatim.
CREATE TABLE results (
    job_id     text COLLATE "C" PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    body       bytea NOT NULL,
    etag       text NOT NULL,
    created_at bigint NOT NULL
);

CREATE TABLE checkpoints (
    job_id      text COLLATE "C" PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    data        bytea NOT NULL,
    phase       text,
    simulations bigint NOT NULL DEFAULT 0,
    saved_at    bigint NOT NULL
);

CREATE TABLE events (
    seq    bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
    job_id text COLLATE "C" NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    at     bigint NOT NULL,
    kind   text NOT NULL,
    detail text
);
CREATE INDEX events_job ON events (job_id, seq);
