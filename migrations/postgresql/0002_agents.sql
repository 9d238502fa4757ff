-- Bench agents (the twin of ../0002_agents.sql): the last agent message each bench's session
-- applied, experiments commanded on benches, faults, and deployments with their history.

ALTER TABLE benches ADD COLUMN last_seq bigint NOT NULL DEFAULT 0;

-- The experiments' checks widen (SQLite rebuilds the table; here they are replaced).
ALTER TABLE experiments DROP CONSTRAINT experiments_kind_check,
  ADD CONSTRAINT experiments_kind_check CHECK (kind IN ('import', 'prbs', 'step', 'open_loop'));
ALTER TABLE experiments DROP CONSTRAINT experiments_status_check,
  ADD CONSTRAINT experiments_status_check
    CHECK (status IN ('pending', 'running', 'complete', 'failed', 'stopped'));
ALTER TABLE experiments ADD COLUMN error text;
ALTER TABLE experiments ADD COLUMN agent_checksum text;
CREATE INDEX experiments_bench ON experiments(bench_id, status);

CREATE TABLE faults (
  id            bigint  GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  bench_id      bigint  NOT NULL REFERENCES benches(id) ON DELETE CASCADE,
  experiment_id bigint  REFERENCES experiments(id) ON DELETE SET NULL,
  reason        text    NOT NULL,
  tick          bigint  NOT NULL,
  controller_version bigint NOT NULL,
  created_at    text    NOT NULL
);
CREATE INDEX faults_bench ON faults(bench_id);

ALTER TABLE deployments ADD COLUMN validation text NOT NULL DEFAULT '{}';
ALTER TABLE deployments ADD COLUMN updated_at text;
CREATE TABLE deployment_events (
  id            bigint  GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  deployment_id bigint  NOT NULL REFERENCES deployments(id) ON DELETE CASCADE,
  status        text    NOT NULL,
  detail        text    NOT NULL DEFAULT '',
  created_at    text    NOT NULL
);
CREATE INDEX deployment_events_deployment ON deployment_events(deployment_id);
