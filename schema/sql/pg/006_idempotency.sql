-- pg/006_idempotency.sql: twin of ../006_idempotency.sql (Idempotency-Key
-- on POST /api/v1/jobs).
CREATE TABLE idempotency (
    key        text COLLATE "C" PRIMARY KEY,
    job_id     text COLLATE "C" NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    created_at bigint NOT NULL
);
CREATE INDEX idempotency_job ON idempotency (job_id);
