-- The job that made a model or a controller (the twin of ../0007_job_lineage.sql).
ALTER TABLE models ADD COLUMN job_id bigint REFERENCES jobs(id) ON DELETE SET NULL;
ALTER TABLE controllers ADD COLUMN job_id bigint REFERENCES jobs(id) ON DELETE SET NULL;
