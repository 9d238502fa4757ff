-- Why a failed job failed, as a code (the twin of ../0006_job_error_code.sql).
ALTER TABLE jobs ADD COLUMN error_code text;
