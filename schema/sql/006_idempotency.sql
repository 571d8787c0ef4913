-- 006_idempotency.sql: Idempotency-Key on POST /api/v1/jobs. A key names the
-- job its first submission created; the same key with the same job document
-- (compared by normalised spec) within QCD_IDEMPOTENCY_TTL_MS (24 h) answers
-- that job again instead of creating a second one; with another document it
-- is refused. Deleting the job frees its key (ON DELETE CASCADE); a key past
-- its 24 h is taken over by its next use.
CREATE TABLE idempotency (
    key        TEXT PRIMARY KEY,
    job_id     TEXT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    created_at INTEGER NOT NULL
) STRICT;
CREATE INDEX idempotency_job ON idempotency (job_id);
