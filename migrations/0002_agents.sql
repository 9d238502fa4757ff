-- Bench agents: the last agent message each bench's session applied (sequence numbers make the
-- agent's resending idempotent), experiments commanded on benches (open-loop plans, stopped runs,
-- the agent's sample checksum), faults the agents reported, and deployments with their history.

ALTER TABLE benches ADD COLUMN last_seq INTEGER NOT NULL DEFAULT 0;

-- The CHECK constraints of experiments change: rebuild the table (foreign keys are off while
-- migrations run, so the tables that reference it keep their rows).
CREATE TABLE experiments_v2 (
  id            INTEGER PRIMARY KEY,
  bench_id      INTEGER REFERENCES benches(id) ON DELETE RESTRICT,
  kind          TEXT    NOT NULL CHECK (kind IN ('import', 'prbs', 'step', 'open_loop')),
  name          TEXT    NOT NULL DEFAULT '',
  status        TEXT    NOT NULL CHECK (status IN ('pending', 'running', 'complete', 'failed', 'stopped')),
  input_period_s REAL   NOT NULL CHECK (input_period_s > 0),
  kp            REAL,
  rpm           REAL,
  oil_psi       REAL,
  oil_temp_c    REAL,
  metadata      TEXT    NOT NULL DEFAULT '{}',
  config        TEXT    NOT NULL DEFAULT '{}',  -- JSON: the commanded plan and seed
  tick_count    INTEGER NOT NULL DEFAULT 0,
  measurement_count INTEGER NOT NULL DEFAULT 0,
  created_at    TEXT    NOT NULL,
  started_at    TEXT,
  finished_at   TEXT,
  error         TEXT,                           -- why a commanded experiment failed or stopped
  agent_checksum TEXT                           -- the agent's checksum of what it recorded
);
INSERT INTO experiments_v2 (id, bench_id, kind, name, status, input_period_s, kp, rpm, oil_psi,
                            oil_temp_c, metadata, config, tick_count, measurement_count,
                            created_at, started_at, finished_at)
  SELECT id, bench_id, kind, name, status, input_period_s, kp, rpm, oil_psi, oil_temp_c, metadata,
         config, tick_count, measurement_count, created_at, started_at, finished_at
  FROM experiments;
DROP TABLE experiments;
ALTER TABLE experiments_v2 RENAME TO experiments;
CREATE INDEX experiments_bench ON experiments(bench_id, status);

CREATE TABLE faults (
  id            INTEGER PRIMARY KEY,
  bench_id      INTEGER NOT NULL REFERENCES benches(id) ON DELETE CASCADE,
  experiment_id INTEGER REFERENCES experiments(id) ON DELETE SET NULL,
  reason        TEXT    NOT NULL,
  tick          INTEGER NOT NULL,
  controller_version INTEGER NOT NULL,
  created_at    TEXT    NOT NULL
);
CREATE INDEX faults_bench ON faults(bench_id);

ALTER TABLE deployments ADD COLUMN validation TEXT NOT NULL DEFAULT '{}';  -- the pre-deploy checks
ALTER TABLE deployments ADD COLUMN updated_at TEXT;
CREATE TABLE deployment_events (
  id            INTEGER PRIMARY KEY,
  deployment_id INTEGER NOT NULL REFERENCES deployments(id) ON DELETE CASCADE,
  status        TEXT    NOT NULL,
  detail        TEXT    NOT NULL DEFAULT '',
  created_at    TEXT    NOT NULL
);
CREATE INDEX deployment_events_deployment ON deployment_events(deployment_id);
