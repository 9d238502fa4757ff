-- Campaigns (the twin of ../0003_campaigns.sql); jobs gain the kind 'compare'.
ALTER TABLE jobs DROP CONSTRAINT jobs_kind_check,
  ADD CONSTRAINT jobs_kind_check CHECK (kind IN ('identify', 'design', 'analyze', 'compare'));

CREATE TABLE campaigns (
  id            bigint  GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  name          text    NOT NULL,
  config        text    NOT NULL DEFAULT '{}',
  steps         text    NOT NULL DEFAULT '{}',
  report        text,
  report_job_id bigint  REFERENCES jobs(id) ON DELETE SET NULL,
  created_at    text    NOT NULL,
  updated_at    text    NOT NULL
);
