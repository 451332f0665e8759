-- The node that claimed each job last, shown on the job as `node`.
ALTER TABLE jobs ADD COLUMN node TEXT;
