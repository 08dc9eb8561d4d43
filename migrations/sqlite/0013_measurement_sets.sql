-- Issue 27: the engineer's measured parts, per design, versioned like cost tables (a new version
-- adds a row; nothing is overwritten). `data_json` is the checked set (capability::data).
CREATE TABLE measurement_sets (
    id         INTEGER PRIMARY KEY,
    name       TEXT NOT NULL,
    rocket_id  INTEGER NOT NULL REFERENCES rockets (id),
    created_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

CREATE TABLE measurement_set_versions (
    measurement_set_id INTEGER NOT NULL REFERENCES measurement_sets (id),
    version            INTEGER NOT NULL,
    data_json          TEXT NOT NULL,
    created_at         TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    PRIMARY KEY (measurement_set_id, version)
);
