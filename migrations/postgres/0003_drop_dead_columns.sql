-- Columns that nothing reads: the job-level lease, unused since the batches took the leases
-- (0002 emptied it), and the time a goal's duty was requested, written and never read (a duty
-- newer than the one being done is told by its seq). Dropping them touches no stored JSON.
ALTER TABLE jobs DROP COLUMN lease_owner;
ALTER TABLE jobs DROP COLUMN lease_expires_at;
ALTER TABLE goal_duties DROP COLUMN requested_at;
