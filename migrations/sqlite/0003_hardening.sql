-- Hardening: crash-loop accounting, the idempotency hash's version, and the
-- readiness probe's one-row table.

-- Counted crashes: a job found `running` at start-up whose claim saw no
-- checkpoint. Three of them fail the job.
ALTER TABLE jobs ADD COLUMN crashes INTEGER NOT NULL DEFAULT 0;
-- 1 once a checkpoint was written since the job's latest claim.
ALTER TABLE jobs ADD COLUMN checkpointed_since_claim INTEGER NOT NULL DEFAULT 0;
-- How `body_hash` was computed: 1 = SHA-256 of the request as serialised,
-- 2 = SHA-256 of its canonical JSON (sorted keys, normalised numbers).
ALTER TABLE jobs ADD COLUMN body_hash_version INTEGER NOT NULL DEFAULT 1;

CREATE TABLE probe (
    id INTEGER PRIMARY KEY CHECK (id = 1),
    at TEXT NOT NULL  -- RFC 3339: the latest successful probe write
);
