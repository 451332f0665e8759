-- A re-planning job's start state (the document of `POST /v1/states`); null for a plan from scratch.
ALTER TABLE jobs ADD COLUMN start_state TEXT;
