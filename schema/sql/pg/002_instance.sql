-- pg/002_instance.sql: the instance (--instance) of the latest claim of each
-- job, kept after the job ends (lease_owner is cleared then). Twin of
-- ../002_instance.sql.
ALTER TABLE jobs ADD COLUMN instance text;
