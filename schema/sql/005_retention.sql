-- 005_retention.sql: finished jobs newest first, for --retain-finished (the
-- reaper deletes the oldest finished jobs past that many, with their results,
-- checkpoints and events through ON DELETE CASCADE).
CREATE INDEX jobs_finished ON jobs (finished_at DESC, id DESC)
    WHERE status IN ('succeeded', 'failed', 'cancelled');
