-- A running job's lease: the server replica that runs it renews it while the job runs. At start a
-- replica fails the running jobs it owned itself (it was interrupted) and, then and periodically,
-- those of any replica whose lease has run out; a job of another live replica is left alone.
ALTER TABLE jobs ADD COLUMN lease_owner TEXT;
ALTER TABLE jobs ADD COLUMN lease_expires_at INTEGER;  -- Unix time, seconds
CREATE INDEX jobs_running_lease ON jobs(status, lease_expires_at);
