-- Idempotency-Key (POST jobs, experiment imports, bench experiments, campaigns): the first
-- request's response, replayed to a retry with the same key, so that a retried POST creates one
-- resource. A row with a NULL status is a request still running. Rows expire after 24 h.
CREATE TABLE idempotency_keys (
  scope       TEXT    NOT NULL,  -- who and where: "token:3 POST /api/v1/jobs" (route pattern)
  key         TEXT    NOT NULL,  -- the header's value
  fingerprint TEXT    NOT NULL,  -- SHA-256 of the query string, Content-Type and body
  status      INTEGER,           -- the response's status; NULL while the first request runs
  response    TEXT,              -- JSON {content_type, headers, body}
  created_at  INTEGER NOT NULL,  -- Unix seconds
  PRIMARY KEY (scope, key)
) WITHOUT ROWID;
CREATE INDEX idempotency_keys_created ON idempotency_keys(created_at);
