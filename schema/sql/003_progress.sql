-- 003_progress.sql: count only the attempts that made no progress.
--
-- A job whose lease expired (reap) or whose process died (orphan requeue)
-- used to fail after 5 claims, even when each claim had moved it forward
-- from a newer checkpoint. Now:
--   progressed  1 once the current claim stored a checkpoint (heartbeat with
--               a checkpoint); cleared by every claim, reap and release
--   stalls      consecutive claims that ended (reaped or orphaned) without
--               progress; 0 again after a claim that progressed
-- The reaper fails a job when stalls reaches the limit (5), not attempts.
ALTER TABLE jobs ADD COLUMN progressed INTEGER NOT NULL DEFAULT 0;
ALTER TABLE jobs ADD COLUMN stalls INTEGER NOT NULL DEFAULT 0;
