-- pg/004_probe.sql: twin of ../004_probe.sql (the row the health check
-- writes; a standby promoted read-only, a full disk show up there).
CREATE TABLE qcar_probe (
    id integer PRIMARY KEY CHECK (id = 1),
    at bigint NOT NULL
);
