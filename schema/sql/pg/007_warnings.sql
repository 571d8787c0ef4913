-- pg/007_warnings.sql: the warning count of a succeeded job's result (NULL
-- until it succeeds, and for results written before). Twin of
-- ../007_warnings.sql.
ALTER TABLE jobs ADD COLUMN warnings integer;
