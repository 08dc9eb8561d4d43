-- When a batch of the job was last claimed (the claimer's clock, Unix seconds): claims go to the
-- claimable job claimed longest ago, so that the running jobs share the workers in turn.
ALTER TABLE jobs ADD COLUMN last_claim_s REAL;
