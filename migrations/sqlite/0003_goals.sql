-- Optimisation goals and their solutions. A goal is stored once; every solve adds a version of its
-- solution (with what changed against the version before), so the history is never overwritten.

CREATE TABLE goals (
    id            INTEGER PRIMARY KEY,
    name          TEXT NOT NULL,
    cost_table_id INTEGER NOT NULL REFERENCES cost_tables (id),
    surface_id    INTEGER NOT NULL REFERENCES surfaces (id),
    request_json  TEXT NOT NULL,
    created_at    TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

CREATE INDEX goals_by_cost_table ON goals (cost_table_id);

CREATE TABLE solutions (
    goal_id               INTEGER NOT NULL REFERENCES goals (id),
    version               INTEGER NOT NULL,
    reason                TEXT NOT NULL CHECK (reason IN ('created', 'cost_table_changed', 'nightly', 'reoptimize')),
    cost_table_version    INTEGER NOT NULL,
    solution_json         TEXT NOT NULL,
    changes_json          TEXT NOT NULL,
    confirm_evaluation_id INTEGER REFERENCES evaluations (id),
    created_at            TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    PRIMARY KEY (goal_id, version)
);
