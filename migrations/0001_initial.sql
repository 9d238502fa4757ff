-- vvtlab schema, version 1. Migrations only go forward; never edit a released migration.

CREATE TABLE benches (
  id            INTEGER PRIMARY KEY,
  name          TEXT    NOT NULL UNIQUE,
  description   TEXT    NOT NULL DEFAULT '',
  driver        TEXT    NOT NULL CHECK (driver IN ('sim', 'udp', 'replay', 'real')),
  agent_token_hash TEXT UNIQUE,            -- per-bench agent credential (agent issue)
  status        TEXT    NOT NULL DEFAULT 'offline' CHECK (status IN ('offline', 'online', 'busy')),
  operating_point TEXT  NOT NULL DEFAULT '{}', -- JSON {rpm, oil_psi, oil_temp_c}
  last_seen_at  TEXT,
  created_at    TEXT    NOT NULL
);

CREATE TABLE experiments (
  id            INTEGER PRIMARY KEY,
  bench_id      INTEGER REFERENCES benches(id) ON DELETE RESTRICT,
  kind          TEXT    NOT NULL CHECK (kind IN ('import', 'prbs', 'step')),
  name          TEXT    NOT NULL DEFAULT '',
  status        TEXT    NOT NULL CHECK (status IN ('pending', 'running', 'complete', 'failed')),
  input_period_s REAL   NOT NULL CHECK (input_period_s > 0),
  kp            REAL,
  rpm           REAL,
  oil_psi       REAL,
  oil_temp_c    REAL,
  metadata      TEXT    NOT NULL DEFAULT '{}',  -- JSON: every "# key: value" line of the CSV
  config        TEXT    NOT NULL DEFAULT '{}',  -- JSON: the commanded experiment (agent issue)
  tick_count    INTEGER NOT NULL DEFAULT 0,
  measurement_count INTEGER NOT NULL DEFAULT 0,
  created_at    TEXT    NOT NULL,
  started_at    TEXT,
  finished_at   TEXT
);

-- Samples in binary chunks (little-endian float64): stream 'ticks' holds (r, u) per control tick,
-- stream 'measurements' holds (y_time, y) per cam measurement.
CREATE TABLE sample_chunks (
  experiment_id INTEGER NOT NULL REFERENCES experiments(id) ON DELETE CASCADE,
  stream        TEXT    NOT NULL CHECK (stream IN ('ticks', 'measurements')),
  chunk_index   INTEGER NOT NULL,
  first_sample  INTEGER NOT NULL,
  sample_count  INTEGER NOT NULL CHECK (sample_count > 0),
  data          BLOB    NOT NULL,
  PRIMARY KEY (experiment_id, stream, chunk_index)
) WITHOUT ROWID;

CREATE TABLE families (
  id            INTEGER PRIMARY KEY,
  name          TEXT    NOT NULL UNIQUE,
  description   TEXT    NOT NULL DEFAULT '',
  nominal_model_id INTEGER REFERENCES models(id) ON DELETE RESTRICT,
  created_at    TEXT    NOT NULL
);

CREATE TABLE models (
  id            INTEGER PRIMARY KEY,
  name          TEXT    NOT NULL DEFAULT '',
  kind          TEXT    NOT NULL CHECK (kind IN ('open', 'closed')),
  source        TEXT    NOT NULL CHECK (source IN ('identified', 'entered')),
  experiment_id INTEGER REFERENCES experiments(id) ON DELETE RESTRICT,
  family_id     INTEGER REFERENCES families(id) ON DELETE RESTRICT,
  rpm           REAL,
  oil_psi       REAL,
  oil_temp_c    REAL,
  body          TEXT    NOT NULL,  -- Model JSON (design.md section 3), with identification fields
  created_at    TEXT    NOT NULL
);
CREATE INDEX models_family ON models(family_id);

CREATE TABLE controllers (
  id            INTEGER PRIMARY KEY,
  name          TEXT    NOT NULL DEFAULT '',
  kind          TEXT    NOT NULL,
  source        TEXT    NOT NULL CHECK (source IN ('designed', 'entered')),
  model_id      INTEGER REFERENCES models(id) ON DELETE RESTRICT,
  body          TEXT    NOT NULL,  -- Controller JSON (design.md section 3)
  created_at    TEXT    NOT NULL
);

CREATE TABLE deployments (
  id            INTEGER PRIMARY KEY,
  controller_id INTEGER NOT NULL REFERENCES controllers(id) ON DELETE RESTRICT,
  bench_id      INTEGER NOT NULL REFERENCES benches(id) ON DELETE RESTRICT,
  status        TEXT    NOT NULL CHECK (status IN ('pending', 'active', 'fallback', 'replaced', 'failed')),
  created_at    TEXT    NOT NULL
);

CREATE TABLE jobs (
  id            INTEGER PRIMARY KEY,
  kind          TEXT    NOT NULL CHECK (kind IN ('identify', 'design', 'analyze')),
  status        TEXT    NOT NULL CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  progress      REAL    NOT NULL DEFAULT 0 CHECK (progress >= 0 AND progress <= 1),
  request       TEXT    NOT NULL,  -- the submitted job JSON
  result        TEXT,              -- JSON with links to what the job made
  error         TEXT,
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  rerun_of      INTEGER REFERENCES jobs(id) ON DELETE SET NULL,
  created_at    TEXT    NOT NULL,
  started_at    TEXT,
  finished_at   TEXT
);
CREATE INDEX jobs_status ON jobs(status);

CREATE TABLE tokens (
  id            INTEGER PRIMARY KEY,
  name          TEXT    NOT NULL,
  role          TEXT    NOT NULL CHECK (role IN ('viewer', 'operator', 'admin')),
  hash          TEXT    NOT NULL UNIQUE,  -- SHA-256 hex of the secret; the secret is never stored
  created_at    TEXT    NOT NULL,
  revoked_at    TEXT
);
