-- 002_instance.sql: the instance (qcard --instance, default "host:pid") of
-- the latest claim of each job, kept after the job ends (lease_owner is
-- cleared then); shown as "instance" in the job resource.
ALTER TABLE jobs ADD COLUMN instance TEXT;
