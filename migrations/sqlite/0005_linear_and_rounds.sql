-- Issue 13: linear dispersion surfaces and confirmation rounds.
--
-- A linear surface keeps what it was built from (the impact derivatives and the linearity check)
-- beside its request until its fallback Monte Carlo runs (if any) are done and it is fitted.
ALTER TABLE surfaces ADD COLUMN linear_json TEXT;

-- A goal whose confirming run shows the target missed is solved again on its surface corrected by
-- that run: a new version with the same cost-table version and the next round (0 for a solve on
-- new inputs). Two new reasons: 'confirmation_missed' (a version) and 'confirmation' (a duty,
-- written when a confirming run finishes, so that a crash cannot lose the round). SQLite cannot
-- change a CHECK constraint in place, so both tables are rebuilt with their rows.
CREATE TABLE solutions_new (
    goal_id               INTEGER NOT NULL REFERENCES goals (id),
    version               INTEGER NOT NULL,
    reason                TEXT NOT NULL CHECK (reason IN ('created', 'cost_table_changed', 'nightly', 'reoptimize', 'confirmation_missed')),
    cost_table_version    INTEGER NOT NULL,
    solution_json         TEXT NOT NULL,
    changes_json          TEXT NOT NULL,
    confirm_evaluation_id INTEGER REFERENCES evaluations (id),
    created_at            TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    round                 INTEGER NOT NULL DEFAULT 0,
    PRIMARY KEY (goal_id, version)
);
INSERT INTO solutions_new (goal_id, version, reason, cost_table_version, solution_json, changes_json, confirm_evaluation_id, created_at)
    SELECT goal_id, version, reason, cost_table_version, solution_json, changes_json, confirm_evaluation_id, created_at FROM solutions;
DROP TABLE solutions;
ALTER TABLE solutions_new RENAME TO solutions;
CREATE INDEX solutions_by_table_version ON solutions (goal_id, cost_table_version);
CREATE INDEX solutions_by_confirmation ON solutions (confirm_evaluation_id);

CREATE TABLE goal_duties_new (
    goal_id      INTEGER PRIMARY KEY REFERENCES goals (id),
    reason       TEXT NOT NULL CHECK (reason IN ('created', 'cost_table_changed', 'nightly', 'reoptimize', 'confirmation')),
    seq          INTEGER NOT NULL DEFAULT 1,
    requested_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);
INSERT INTO goal_duties_new (goal_id, reason, seq, requested_at) SELECT goal_id, reason, seq, requested_at FROM goal_duties;
DROP TABLE goal_duties;
ALTER TABLE goal_duties_new RENAME TO goal_duties;

-- Every surface stored so far is a Monte Carlo one; a request without a method now means linear.
UPDATE surfaces SET request_json = json_set(request_json, '$.method', 'monte_carlo');
