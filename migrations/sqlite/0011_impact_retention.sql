-- Issue 25: a retention policy for impacts (store/retention.rs). An evaluation's impacts may be
-- dropped with its result, the statistics, kept: `impacts_pruned_at` says when, and stays set until
-- a resubmission has flown them all again. `used_at` is its last submission or finish, from which
-- the days to keep are counted (a GET does not count: reads never write); until now, its jobs'
-- last finish, or its creation.
ALTER TABLE evaluations ADD COLUMN impacts_pruned_at TEXT;
ALTER TABLE evaluations ADD COLUMN used_at TEXT;
UPDATE evaluations SET used_at = COALESCE((SELECT MAX(j.finished_at) FROM jobs j WHERE j.evaluation_id = evaluations.id), created_at);
-- The retention pass looks for evaluations unused since a day.
CREATE INDEX evaluations_by_use ON evaluations (used_at);
