-- weldpath service schema: layouts, jobs, per-generation records, results, checkpoints.
-- Ids are opaque text; `seq` gives submission order and newest-first pagination.

CREATE TABLE layouts (
    seq        INTEGER PRIMARY KEY AUTOINCREMENT,
    id         TEXT    NOT NULL UNIQUE,
    name       TEXT,
    document   TEXT    NOT NULL,  -- the validated layout JSON
    welds      INTEGER NOT NULL,
    robots     INTEGER NOT NULL,
    created_at TEXT    NOT NULL   -- RFC 3339
);

CREATE TABLE jobs (
    seq             INTEGER PRIMARY KEY AUTOINCREMENT,
    id              TEXT    NOT NULL UNIQUE,
    layout_id       TEXT,             -- informational: the layout may be deleted later
    layout          TEXT    NOT NULL, -- the job's own copy of the layout JSON
    parameters      TEXT    NOT NULL, -- effective parameters JSON, seed included
    warm_start_plan TEXT,             -- plan JSON or NULL
    threads         INTEGER NOT NULL CHECK (threads >= 1),
    status          TEXT    NOT NULL CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    error           TEXT,
    progress        TEXT,             -- latest progress JSON or NULL
    created_at      TEXT    NOT NULL,
    started_at      TEXT,
    finished_at     TEXT,
    idempotency_key TEXT UNIQUE,
    body_hash       TEXT
);

CREATE INDEX jobs_by_status ON jobs (status, seq);

CREATE TABLE generations (
    job_id         TEXT    NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    generation     INTEGER NOT NULL,
    elapsed_s      REAL    NOT NULL,
    evaluations    INTEGER NOT NULL,
    best_objective REAL    NOT NULL,
    best_makespan  REAL    NOT NULL,
    best_deadlocks INTEGER NOT NULL,
    mean_objective REAL    NOT NULL,
    worst_objective REAL   NOT NULL,
    ranked         BLOB,              -- little-endian f32 values in rank order, or NULL when thinned out
    PRIMARY KEY (job_id, generation)
) WITHOUT ROWID;

CREATE TABLE results (
    job_id  TEXT PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    plan    TEXT NOT NULL,  -- best plan JSON, with ids
    summary TEXT NOT NULL   -- the `weldpath solve` summary plus robots
);

CREATE TABLE checkpoints (
    job_id     TEXT PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    generation INTEGER NOT NULL,
    state      TEXT    NOT NULL,  -- the optimizer's serialised SolverState
    created_at TEXT    NOT NULL
);
