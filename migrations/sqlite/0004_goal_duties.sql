-- The durable duty to solve a goal again (an outbox). A row is written in the same transaction as
-- whatever makes the goal's solution stale (a new cost-table version, a new goal, the last run of its
-- surface), and deleted in the same transaction as the solution version that discharges it. A crash
-- between the two leaves the row, and the next start (or any later pass) solves the goal.
--
-- One row per goal: a second change before the first is discharged only bumps `seq`, so a solver
-- that read the duty before the change cannot delete it (it deletes only the `seq` it read).

CREATE TABLE goal_duties (
    goal_id      INTEGER PRIMARY KEY REFERENCES goals (id),
    reason       TEXT NOT NULL CHECK (reason IN ('created', 'cost_table_changed', 'nightly', 'reoptimize')),
    seq          INTEGER NOT NULL DEFAULT 1,
    requested_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

-- A goal's versions are read newest first; its solutions by the table version they were solved on.
CREATE INDEX solutions_by_table_version ON solutions (goal_id, cost_table_version);

-- A finished evaluation finds the goals whose surface it belongs to.
CREATE INDEX surface_runs_by_evaluation ON surface_runs (evaluation_id);
CREATE INDEX goals_by_surface ON goals (surface_id);
