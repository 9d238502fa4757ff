-- vvtlab schema, version 1, PostgreSQL dialect: the twin of ../0001_initial.sql (same tables,
-- columns, checks and indexes). Migrations only go forward; never edit a released migration.
-- Types: ids are identities, timestamps stay ISO 8601 text as written by the server (so that a
-- record reads the same from either backend), JSON stays text (kept byte for byte), REAL is
-- double precision, BLOB is bytea.

CREATE TABLE benches (
  id            bigint  GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  name          text    NOT NULL UNIQUE,
  description   text    NOT NULL DEFAULT '',
  driver        text    NOT NULL CHECK (driver IN ('sim', 'udp', 'replay', 'real')),
  agent_token_hash text UNIQUE,
  status        text    NOT NULL DEFAULT 'offline' CHECK (status IN ('offline', 'online', 'busy')),
  operating_point text  NOT NULL DEFAULT '{}',
  last_seen_at  text,
  created_at    text    NOT NULL
);

CREATE TABLE experiments (
  id            bigint  GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  bench_id      bigint  REFERENCES benches(id) ON DELETE RESTRICT,
  kind          text    NOT NULL,
  name          text    NOT NULL DEFAULT '',
  status        text    NOT NULL,
  input_period_s double precision NOT NULL CHECK (input_period_s > 0),
  kp            double precision,
  rpm           double precision,
  oil_psi       double precision,
  oil_temp_c    double precision,
  metadata      text    NOT NULL DEFAULT '{}',
  config        text    NOT NULL DEFAULT '{}',
  tick_count    bigint  NOT NULL DEFAULT 0,
  measurement_count bigint NOT NULL DEFAULT 0,
  created_at    text    NOT NULL,
  started_at    text,
  finished_at   text,
  -- Named, so that 0002 can replace them (SQLite rebuilds the table instead).
  CONSTRAINT experiments_kind_check CHECK (kind IN ('import', 'prbs', 'step')),
  CONSTRAINT experiments_status_check CHECK (status IN ('pending', 'running', 'complete', 'failed'))
);

CREATE TABLE sample_chunks (
  experiment_id bigint  NOT NULL REFERENCES experiments(id) ON DELETE CASCADE,
  stream        text    NOT NULL CHECK (stream IN ('ticks', 'measurements')),
  chunk_index   bigint  NOT NULL,
  first_sample  bigint  NOT NULL,
  sample_count  bigint  NOT NULL CHECK (sample_count > 0),
  data          bytea   NOT NULL,
  PRIMARY KEY (experiment_id, stream, chunk_index)
);

-- families and models refer to each other: the nominal model's key is added once models exists.
CREATE TABLE families (
  id            bigint  GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  name          text    NOT NULL UNIQUE,
  description   text    NOT NULL DEFAULT '',
  nominal_model_id bigint,
  created_at    text    NOT NULL
);

CREATE TABLE models (
  id            bigint  GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  name          text    NOT NULL DEFAULT '',
  kind          text    NOT NULL CHECK (kind IN ('open', 'closed')),
  source        text    NOT NULL CHECK (source IN ('identified', 'entered')),
  experiment_id bigint  REFERENCES experiments(id) ON DELETE RESTRICT,
  family_id     bigint  REFERENCES families(id) ON DELETE RESTRICT,
  rpm           double precision,
  oil_psi       double precision,
  oil_temp_c    double precision,
  body          text    NOT NULL,
  created_at    text    NOT NULL
);
CREATE INDEX models_family ON models(family_id);
ALTER TABLE families ADD FOREIGN KEY (nominal_model_id) REFERENCES models(id) ON DELETE RESTRICT;

CREATE TABLE controllers (
  id            bigint  GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  name          text    NOT NULL DEFAULT '',
  kind          text    NOT NULL,
  source        text    NOT NULL CHECK (source IN ('designed', 'entered')),
  model_id      bigint  REFERENCES models(id) ON DELETE RESTRICT,
  body          text    NOT NULL,
  created_at    text    NOT NULL
);

CREATE TABLE deployments (
  id            bigint  GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  controller_id bigint  NOT NULL REFERENCES controllers(id) ON DELETE RESTRICT,
  bench_id      bigint  NOT NULL REFERENCES benches(id) ON DELETE RESTRICT,
  status        text    NOT NULL CHECK (status IN ('pending', 'active', 'fallback', 'replaced', 'failed')),
  created_at    text    NOT NULL
);

CREATE TABLE jobs (
  id            bigint  GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  kind          text    NOT NULL,
  status        text    NOT NULL CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  progress      double precision NOT NULL DEFAULT 0 CHECK (progress >= 0 AND progress <= 1),
  request       text    NOT NULL,
  result        text,
  error         text,
  cancel_requested boolean NOT NULL DEFAULT false,
  rerun_of      bigint  REFERENCES jobs(id) ON DELETE SET NULL,
  created_at    text    NOT NULL,
  started_at    text,
  finished_at   text,
  CONSTRAINT jobs_kind_check CHECK (kind IN ('identify', 'design', 'analyze'))
);
CREATE INDEX jobs_status ON jobs(status);

CREATE TABLE tokens (
  id            bigint  GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  name          text    NOT NULL,
  role          text    NOT NULL CHECK (role IN ('viewer', 'operator', 'admin')),
  hash          text    NOT NULL UNIQUE,
  created_at    text    NOT NULL,
  revoked_at    text
);
