-- Dispersion surfaces: a request, the evaluations it is fitted from and checked against, and the fit.

CREATE TABLE surfaces (
    id           INTEGER PRIMARY KEY,
    request_key  TEXT NOT NULL UNIQUE,
    request_json TEXT NOT NULL,
    result_json  TEXT,
    created_at   TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

CREATE TABLE surface_runs (
    surface_id    INTEGER NOT NULL REFERENCES surfaces (id),
    role          TEXT NOT NULL,
    evaluation_id INTEGER NOT NULL REFERENCES evaluations (id),
    PRIMARY KEY (surface_id, role)
);
