-- pg/005_retention.sql: twin of ../005_retention.sql (finished jobs newest
-- first, for --retain-finished).
CREATE INDEX jobs_finished ON jobs (finished_at DESC, id DESC)
    WHERE status IN ('succeeded', 'failed', 'cancelled');
