-- weldpath's shared job store on PostgreSQL: the schema of the SQLite
-- migrations 0001-0004 in one step, plus leases and their history.
-- JSON is stored as `text`, never `jsonb`: `jsonb` reorders keys, and
-- idempotency hashes and plans must round-trip byte for byte.
-- Timestamps shown by the API are RFC 3339 text as on SQLite; lease times
-- are `timestamptz` on the database's clock (`now()`), never a node's.

CREATE TABLE layouts (
    seq        BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
    id         TEXT   NOT NULL UNIQUE,
    name       TEXT,
    document   TEXT   NOT NULL,  -- the validated layout JSON
    welds      BIGINT NOT NULL,
    robots     BIGINT NOT NULL,
    created_at TEXT   NOT NULL
);

CREATE TABLE jobs (
    seq               BIGINT  GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
    id                TEXT    NOT NULL UNIQUE,
    layout_id         TEXT,
    layout            TEXT    NOT NULL,
    parameters        TEXT    NOT NULL,
    warm_start_plan   TEXT,
    threads           BIGINT  NOT NULL CHECK (threads >= 1),
    status            TEXT    NOT NULL CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    error             TEXT,
    progress          TEXT,
    created_at        TEXT    NOT NULL,
    started_at        TEXT,
    finished_at       TEXT,
    stop_reason       TEXT,              -- why its run stopped (generations, time_limit, ...); null until it ends
    idempotency_key   TEXT    UNIQUE,
    body_hash         TEXT,
    body_hash_version BIGINT  NOT NULL DEFAULT 1,
    crashes           BIGINT  NOT NULL DEFAULT 0,
    checkpointed_since_claim BOOLEAN NOT NULL DEFAULT FALSE,
    node              TEXT,              -- the node that claimed it last
    lease_owner       TEXT,              -- the node holding its lease while it runs
    lease_epoch       BIGINT  NOT NULL DEFAULT 0,  -- +1 per claim; fences the writes of older claims
    lease_expires     TIMESTAMPTZ,
    cancel_requested  BOOLEAN NOT NULL DEFAULT FALSE
);

CREATE INDEX jobs_by_status ON jobs (status, seq);
CREATE INDEX jobs_by_lease ON jobs (lease_owner) WHERE status = 'running';

-- Every claim of a job and when it ended: the lease history.
CREATE TABLE claims (
    job_id     TEXT        NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    epoch      BIGINT      NOT NULL,
    node       TEXT        NOT NULL,
    claimed_at TIMESTAMPTZ NOT NULL,
    ended_at   TIMESTAMPTZ,            -- released, finished, or the expiry of a lease that was not renewed
    PRIMARY KEY (job_id, epoch)
);

CREATE TABLE generations (
    job_id          TEXT             NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    generation      BIGINT           NOT NULL,
    elapsed_s       DOUBLE PRECISION NOT NULL,
    evaluations     BIGINT           NOT NULL,
    best_objective  DOUBLE PRECISION NOT NULL,
    best_makespan   DOUBLE PRECISION NOT NULL,
    best_deadlocks  BIGINT           NOT NULL,
    mean_objective  DOUBLE PRECISION NOT NULL,
    worst_objective DOUBLE PRECISION NOT NULL,
    ranked          BYTEA,            -- little-endian f32 values in rank order
    front           BYTEA,            -- little-endian f64 (J, robustness) pairs by J
    front_size      BIGINT,
    hypervolume     DOUBLE PRECISION,
    PRIMARY KEY (job_id, generation)
);

CREATE TABLE results (
    job_id  TEXT PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    plan    TEXT NOT NULL,
    summary TEXT NOT NULL
);

CREATE TABLE schedules (
    job_id TEXT   NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    n      BIGINT NOT NULL,
    point  TEXT   NOT NULL,
    PRIMARY KEY (job_id, n)
);

CREATE TABLE checkpoints (
    job_id     TEXT   PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    generation BIGINT NOT NULL,
    state      TEXT   NOT NULL,
    created_at TEXT   NOT NULL
);

CREATE TABLE probe (
    id INTEGER PRIMARY KEY CHECK (id = 1),
    at TEXT NOT NULL
);
