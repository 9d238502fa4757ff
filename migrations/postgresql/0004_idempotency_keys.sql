-- Idempotency-Key (the twin of ../0004_idempotency_keys.sql). A NULL status is a request still
-- running; rows expire after 24 h.
CREATE TABLE idempotency_keys (
  scope       text    NOT NULL,
  key         text    NOT NULL,
  fingerprint text    NOT NULL,
  status      integer,
  response    text,
  created_at  bigint  NOT NULL,  -- Unix seconds
  PRIMARY KEY (scope, key)
);
CREATE INDEX idempotency_keys_created ON idempotency_keys(created_at);
