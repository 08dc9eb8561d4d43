-- A job's samples in batches that any worker may claim, so one job runs on many workers at once.
-- A batch is open until committed; an open batch is claimable when it has no lease or its lease ran
-- out (a worker that died). Its commit (the impacts, `committed_at`, the job's progress) is one
-- transaction guarded by the lease, so no batch is committed twice. A job whose samples are all
-- stored has one empty batch [samples_total, samples_total): its commit computes the result.
CREATE TABLE job_batches (
    id               INTEGER PRIMARY KEY,
    job_id           INTEGER NOT NULL REFERENCES jobs (id),
    first_sample     INTEGER NOT NULL,
    end_sample       INTEGER NOT NULL,
    attempts         INTEGER NOT NULL DEFAULT 0,
    lease_owner      TEXT,
    lease_expires_at REAL,
    committed_at     TEXT,
    committed_by     TEXT,
    UNIQUE (job_id, first_sample)
);

-- The claim reads only open batches, oldest job first.
CREATE INDEX job_batches_open ON job_batches (job_id, first_sample) WHERE committed_at IS NULL;

-- Jobs queued or running before this migration get the batches they still need (50 samples each,
-- the size they were committed in), or the empty one when all their samples are stored.
WITH RECURSIVE grid (job_id, evaluation_id, first_sample, total) AS (
    SELECT id, evaluation_id, 0, samples_total FROM jobs WHERE state IN ('queued', 'running')
    UNION ALL
    SELECT job_id, evaluation_id, first_sample + 50, total FROM grid WHERE first_sample + 50 < total
)
INSERT INTO job_batches (job_id, first_sample, end_sample)
SELECT job_id, first_sample, MIN(first_sample + 50, total) FROM grid g
WHERE NOT EXISTS (
    SELECT 1 FROM impacts i WHERE i.evaluation_id = g.evaluation_id AND i.sample >= g.first_sample AND i.sample < g.first_sample + 50
);

INSERT INTO job_batches (job_id, first_sample, end_sample)
SELECT id, samples_total, samples_total FROM jobs j
WHERE state IN ('queued', 'running') AND NOT EXISTS (SELECT 1 FROM job_batches b WHERE b.job_id = j.id);

-- The job-level lease is no longer used: the batches hold the leases.
UPDATE jobs SET lease_owner = NULL, lease_expires_at = NULL;
