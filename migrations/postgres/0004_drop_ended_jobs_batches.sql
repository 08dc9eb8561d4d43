-- The open batches of jobs that ended without them (failed, cancelled): nobody flies them, and every
-- claim scanned them. From now on they are deleted with the job's end (store/jobs.rs).
DELETE FROM job_batches WHERE committed_at IS NULL AND job_id IN (SELECT id FROM jobs WHERE state IN ('failed', 'cancelled'));
