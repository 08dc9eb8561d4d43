-- tolplan's store: rocket designs, cost tables with their versions, evaluations with their impacts,
-- and the durable job queue. Times are ISO-8601 UTC text; leases are Unix seconds.

CREATE TABLE rockets (
    id          INTEGER PRIMARY KEY,
    name        TEXT NOT NULL,
    design_json TEXT NOT NULL,
    design_hash TEXT NOT NULL UNIQUE,
    created_at  TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

CREATE TABLE cost_tables (
    id         INTEGER PRIMARY KEY,
    name       TEXT NOT NULL,
    created_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

CREATE TABLE cost_table_versions (
    cost_table_id INTEGER NOT NULL REFERENCES cost_tables (id),
    version       INTEGER NOT NULL,
    table_json    TEXT NOT NULL,
    created_at    TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    PRIMARY KEY (cost_table_id, version)
);

CREATE TABLE evaluations (
    id           INTEGER PRIMARY KEY,
    request_key  TEXT NOT NULL UNIQUE,
    request_json TEXT NOT NULL,
    samples      INTEGER NOT NULL,
    result_json  TEXT,
    created_at   TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

CREATE TABLE impacts (
    evaluation_id INTEGER NOT NULL REFERENCES evaluations (id),
    sample        INTEGER NOT NULL,
    range_m       REAL NOT NULL,
    drift_m       REAL NOT NULL,
    time_s        REAL NOT NULL,
    PRIMARY KEY (evaluation_id, sample)
);

CREATE TABLE jobs (
    id               INTEGER PRIMARY KEY,
    evaluation_id    INTEGER NOT NULL REFERENCES evaluations (id),
    state            TEXT NOT NULL CHECK (state IN ('queued', 'running', 'done', 'failed', 'cancelled')),
    samples_total    INTEGER NOT NULL,
    samples_done     INTEGER NOT NULL DEFAULT 0,
    attempts         INTEGER NOT NULL DEFAULT 0,
    lease_owner      TEXT,
    lease_expires_at REAL,
    error            TEXT,
    created_at       TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    started_at       TEXT,
    started_at_s     REAL,
    finished_at      TEXT
);

CREATE INDEX jobs_by_state ON jobs (state, id);
