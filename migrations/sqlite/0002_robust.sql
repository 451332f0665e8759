-- Robust (two-objective) jobs: each generation's archive front and its
-- hypervolume, and every schedule of a finished job's final front.
-- The new columns are NULL for makespan-only jobs.

ALTER TABLE generations ADD COLUMN front_size INTEGER;  -- points in the archive's front
ALTER TABLE generations ADD COLUMN hypervolume REAL;    -- its hypervolume against the fixed reference point
ALTER TABLE generations ADD COLUMN front BLOB;          -- little-endian f64 (J, robustness) pairs by J, or NULL when thinned out

CREATE TABLE schedules (
    job_id TEXT    NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    n      INTEGER NOT NULL,  -- position in the final front, sorted by makespan, from 0
    point  TEXT    NOT NULL,  -- the front point JSON, its plan included
    PRIMARY KEY (job_id, n)
) WITHOUT ROWID;
