-- The job that made a model (identify) or a controller (design); NULL for entered ones and for
-- rows made before this migration.
ALTER TABLE models ADD COLUMN job_id INTEGER REFERENCES jobs(id) ON DELETE SET NULL;
ALTER TABLE controllers ADD COLUMN job_id INTEGER REFERENCES jobs(id) ON DELETE SET NULL;
