-- pg/003_progress.sql: twin of ../003_progress.sql (count only the attempts
-- that made no progress: progressed, stalls).
ALTER TABLE jobs ADD COLUMN progressed integer NOT NULL DEFAULT 0;
ALTER TABLE jobs ADD COLUMN stalls integer NOT NULL DEFAULT 0;
