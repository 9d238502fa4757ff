-- A running job's lease (the twin of ../0005_job_leases.sql).
ALTER TABLE jobs ADD COLUMN lease_owner text;
ALTER TABLE jobs ADD COLUMN lease_expires_at bigint;  -- Unix time, seconds
CREATE INDEX jobs_running_lease ON jobs(status, lease_expires_at);
