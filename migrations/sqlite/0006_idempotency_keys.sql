-- An Idempotency-Key sent with the POST that creates a goal: the key, a hash of the request it came
-- with, and the goal that request created. Written in the goal's own transaction, so a retried POST
-- (the answer lost on the way, a client that cannot tell) finds the goal instead of making a second.
CREATE TABLE idempotency_keys (
    key          TEXT PRIMARY KEY,
    request_hash TEXT NOT NULL,
    goal_id      INTEGER NOT NULL REFERENCES goals (id),
    created_at   TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);
