-- Campaigns (api/campaign.md): the paper's study run through the benches. A campaign records
-- which of its steps are done (so an interrupted run resumes) and the report its compare job
-- built. Jobs gain the kind 'compare'.

-- The CHECK constraint of jobs.kind changes: rebuild the table (foreign keys are off while
-- migrations run).
CREATE TABLE jobs_v2 (
  id            INTEGER PRIMARY KEY,
  kind          TEXT    NOT NULL CHECK (kind IN ('identify', 'design', 'analyze', 'compare')),
  status        TEXT    NOT NULL CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  progress      REAL    NOT NULL DEFAULT 0 CHECK (progress >= 0 AND progress <= 1),
  request       TEXT    NOT NULL,
  result        TEXT,
  error         TEXT,
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  rerun_of      INTEGER REFERENCES jobs(id) ON DELETE SET NULL,
  created_at    TEXT    NOT NULL,
  started_at    TEXT,
  finished_at   TEXT
);
INSERT INTO jobs_v2 SELECT id, kind, status, progress, request, result, error, cancel_requested,
                           rerun_of, created_at, started_at, finished_at FROM jobs;
DROP TABLE jobs;
ALTER TABLE jobs_v2 RENAME TO jobs;
CREATE INDEX jobs_status ON jobs(status);

CREATE TABLE campaigns (
  id            INTEGER PRIMARY KEY,
  name          TEXT    NOT NULL,
  config        TEXT    NOT NULL DEFAULT '{}',  -- JSON: the options the campaign was started with
  steps         TEXT    NOT NULL DEFAULT '{}',  -- JSON: key -> {"status", "result", "updated_at"}
  report        TEXT,                           -- JSON: the last report a compare job built
  report_job_id INTEGER REFERENCES jobs(id) ON DELETE SET NULL,
  created_at    TEXT    NOT NULL,
  updated_at    TEXT    NOT NULL
);
