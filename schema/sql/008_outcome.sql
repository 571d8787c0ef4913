-- 008_outcome.sql: what the job list shows of a succeeded suspension job's
-- result without reading it: the Monte Carlo failure probability of the
-- robust design A and the mean weighted RMS seat acceleration of A and B
-- (designs.robust.monte_carlo.p_fail, .aw_mean; designs.deterministic...),
-- taken by the worker from the document it writes, in the same transaction.
-- NULL for other jobs and for results written before this migration.
ALTER TABLE jobs ADD COLUMN outcome_p_fail_a REAL;
ALTER TABLE jobs ADD COLUMN outcome_aw_mean_a REAL;
ALTER TABLE jobs ADD COLUMN outcome_aw_mean_b REAL;
