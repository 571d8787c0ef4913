-- 004_probe.sql: one row that the health check writes (at most once a
-- second per process), so that /api/v1/health notices a database that can
-- be read but no longer written (a truncated WAL, a full disk, a read-only
-- remount), not only one that does not answer.
CREATE TABLE qcar_probe (
    id INTEGER PRIMARY KEY CHECK (id = 1),
    at INTEGER NOT NULL
) STRICT;
