-- Why a job's run stopped (generations, time_limit, stagnation, target or
-- cancelled), so the job list can say it; null until the run ends, and for
-- failed jobs and jobs cancelled before they started.
ALTER TABLE jobs ADD COLUMN stop_reason TEXT;
-- Jobs that finished before this column: their result summary says it.
UPDATE jobs SET stop_reason = (SELECT json_extract(summary, '$.stop_reason') FROM results WHERE results.job_id = jobs.id);
