-- 007_warnings.sql: how many warnings a succeeded job's result carries (the
-- length of its "warnings" list: feasible = false and why), counted by the
-- worker when it writes the result, in the same transaction, so that the job
-- resource can show it without reading the result document. NULL for jobs
-- that have not succeeded, and for results written before this migration.
ALTER TABLE jobs ADD COLUMN warnings INTEGER;
