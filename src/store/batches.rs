//! A job's batches: the unit of work any worker, in any process, may claim. A job's samples are cut
//! into batches [first, end) when the job is written (only those whose impacts are not stored yet);
//! a worker claims one batch under a lease, flies it, and commits its impacts with the job's
//! progress in one transaction that checks the lease is still its own. The transaction that commits
//! a job's last open batch also computes the result from all the impacts, in sample order, and
//! marks the job done — so a result is written exactly once, whichever worker finishes, and each
//! sample depends only on (seed, sample index), so any split gives the bytes a single run gives.
//!
//! A worker that dies loses only the batch it held: the batch stays open, and once its lease runs out
//! the next claim takes it (its `attempts` counts the claims). A cancelled or failed job's open
//! batches are no longer claimable, and a commit into one is refused.
//!
//! Lock order on PostgreSQL, to rule out deadlocks: every transaction here that touches both takes the
//! batch row before the job row (a claim locks its batch, then updates the job; a commit updates its
//! batch, then the job). Commits also hold the store's write lock (see `Store::begin_write`), claims
//! do not, so that idle workers polling for work never wait on it.

use serde::Serialize;
use sqlx::{AnyConnection, Row};

use super::evaluations::ImpactRow;
use super::{Backend, Store};

/// Samples per batch unless the store was told otherwise ([`Store::with_batch_samples`]): 50 rockets
/// are some 70 ms of one core's time here, so progress moves several times a second and a lost
/// batch costs little; see the README's sizing for when to raise it.
pub const DEFAULT_BATCH_SAMPLES: i64 = 50;

/// A claimed batch: samples [first_sample, end_sample) of a job's evaluation.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct BatchRow {
    pub id: i64,
    pub job_id: i64,
    pub evaluation_id: i64,
    pub first_sample: i64,
    pub end_sample: i64,
    /// How many times the batch was claimed, this claim included.
    pub attempts: i64,
}

/// What a batch commit did.
#[derive(Debug, Clone, PartialEq)]
pub enum Committed {
    /// Stored; other batches of the job are still open.
    Stored,
    /// Stored, and it was the job's last: the result is stored and the job is done.
    Finished,
    /// Stored, it was the last, and computing the result failed: the job failed with this message.
    Failed(String),
    /// Not stored: the lease was lost (to another worker, after it ran out) or the job was cancelled
    /// or failed meanwhile.
    Refused,
}

/// Writes the batches of a new job on `conn`: `batch`-sample slices of [0, samples) on a fixed grid,
/// except those whose impacts are stored already (a job that resumes an evaluation whose last job
/// failed or was cancelled); the one empty batch when every impact is stored.
pub(crate) async fn insert_batches(
    conn: &mut AnyConnection,
    job: i64,
    evaluation: i64,
    samples: i64,
    batch: i64,
) -> Result<(), sqlx::Error> {
    let inserted = sqlx::query(
        "WITH RECURSIVE grid (first_sample) AS (
             SELECT CAST(0 AS BIGINT) UNION ALL SELECT first_sample + $3 FROM grid WHERE first_sample + $3 < $2
         )
         INSERT INTO job_batches (job_id, first_sample, end_sample)
         SELECT $1, first_sample, CASE WHEN first_sample + $3 < $2 THEN first_sample + $3 ELSE $2 END FROM grid g
         WHERE NOT EXISTS (
             SELECT 1 FROM impacts i WHERE i.evaluation_id = $4 AND i.sample >= g.first_sample AND i.sample < g.first_sample + $3
         )",
    )
    .bind(job)
    .bind(samples)
    .bind(batch)
    .bind(evaluation)
    .execute(&mut *conn)
    .await?
    .rows_affected();
    if inserted == 0 {
        sqlx::query("INSERT INTO job_batches (job_id, first_sample, end_sample) VALUES ($1, $2, $2)")
            .bind(job)
            .bind(samples)
            .execute(&mut *conn)
            .await?;
    }
    Ok(())
}

/// Impacts of an evaluation, in sample order, read on `conn`.
async fn impacts_on(conn: &mut AnyConnection, evaluation: i64) -> Result<Vec<ImpactRow>, sqlx::Error> {
    sqlx::query("SELECT sample, range_m, drift_m, time_s FROM impacts WHERE evaluation_id = $1 ORDER BY sample")
        .bind(evaluation)
        .fetch_all(conn)
        .await?
        .into_iter()
        .map(super::evaluations::impact_row)
        .collect()
}

impl Store {
    /// Claims the first claimable batch for `owner` until `lease_until_s`: an open batch of a queued or
    /// running job, unleased or with a lease that ran out before `now_s`, oldest job first (so that
    /// every worker joins the oldest job). The job becomes running; its `attempts` is the most claims
    /// of any of its batches.
    ///
    /// On PostgreSQL the select takes the batch row's lock and skips rows other claims hold
    /// (`FOR UPDATE … SKIP LOCKED`): under READ COMMITTED two concurrent claims could otherwise pick
    /// the same batch, and the second update, re-checking only the id, would take it from the first.
    pub async fn claim_batch(&self, owner: &str, now_s: f64, lease_until_s: f64) -> Result<Option<BatchRow>, sqlx::Error> {
        let (begin, lock) = match self.backend {
            // One writer at a time: the claim's select and update cannot interleave with another's.
            Backend::Sqlite => ("BEGIN IMMEDIATE", ""),
            Backend::Postgres => ("BEGIN", "FOR UPDATE OF b SKIP LOCKED"),
        };
        let mut tx = self.pool.begin_with(begin).await?;
        let sql = sqlx::AssertSqlSafe(format!(
            "UPDATE job_batches SET lease_owner = $1, lease_expires_at = $2, attempts = attempts + 1
             WHERE id = (
                 SELECT b.id FROM job_batches b JOIN jobs j ON j.id = b.job_id
                 WHERE b.committed_at IS NULL AND j.state IN ('queued', 'running')
                   AND (b.lease_owner IS NULL OR b.lease_expires_at < $3)
                 ORDER BY b.job_id, b.first_sample LIMIT 1 {lock}
             )
             RETURNING id, job_id, first_sample, end_sample, attempts"
        ));
        let Some(claimed) = sqlx::query(sql).bind(owner).bind(lease_until_s).bind(now_s).fetch_optional(&mut *tx).await? else {
            return Ok(None);
        };
        let attempts: i64 = claimed.try_get("attempts")?;
        let job: i64 = claimed.try_get("job_id")?;
        // (A cancel that committed since the select leaves no job row to update: no claim.)
        let Some(evaluation) = sqlx::query(
            "UPDATE jobs SET state = 'running', attempts = CASE WHEN attempts < $2 THEN $2 ELSE attempts END,
             started_at = COALESCE(started_at, $3), started_at_s = COALESCE(started_at_s, $4)
             WHERE id = $1 AND state IN ('queued', 'running') RETURNING evaluation_id",
        )
        .bind(job)
        .bind(attempts)
        .bind(super::now_iso())
        .bind(now_s)
        .fetch_optional(&mut *tx)
        .await?
        else {
            return Ok(None);
        };
        let batch = BatchRow {
            id: claimed.try_get("id")?,
            job_id: job,
            evaluation_id: evaluation.try_get("evaluation_id")?,
            first_sample: claimed.try_get("first_sample")?,
            end_sample: claimed.try_get("end_sample")?,
            attempts,
        };
        tx.commit().await?;
        Ok(Some(batch))
    }

    /// Extends `owner`'s lease on a batch it is still flying; `false` when the lease was lost or the
    /// job is no longer running (cancelled, failed), and the flight may stop.
    pub async fn renew_batch(&self, batch: i64, owner: &str, lease_until_s: f64) -> Result<bool, sqlx::Error> {
        Ok(sqlx::query(
            "UPDATE job_batches SET lease_expires_at = $1
             WHERE id = $2 AND lease_owner = $3 AND committed_at IS NULL
               AND (SELECT state FROM jobs WHERE id = job_batches.job_id) = 'running'",
        )
        .bind(lease_until_s)
        .bind(batch)
        .bind(owner)
        .execute(&self.pool)
        .await?
        .rows_affected()
            == 1)
    }

    /// Gives a batch back (a worker shutting down), claimable at once; the job is queued again when
    /// no other worker holds one of its batches.
    pub async fn release_batch(&self, batch: &BatchRow, owner: &str) -> Result<(), sqlx::Error> {
        let mut tx = self.begin_write().await?;
        sqlx::query("UPDATE job_batches SET lease_owner = NULL, lease_expires_at = NULL WHERE id = $1 AND lease_owner = $2 AND committed_at IS NULL")
            .bind(batch.id)
            .bind(owner)
            .execute(&mut *tx)
            .await?;
        sqlx::query(
            "UPDATE jobs SET state = 'queued' WHERE id = $1 AND state = 'running'
             AND NOT EXISTS (SELECT 1 FROM job_batches WHERE job_id = $1 AND committed_at IS NULL AND lease_owner IS NOT NULL AND lease_expires_at >= $2)",
        )
        .bind(batch.job_id)
        .bind(super::now_s())
        .execute(&mut *tx)
        .await?;
        tx.commit().await
    }

    /// Commits a flown batch, if `owner` still holds it and its job is running: its impacts, the
    /// job's progress and the batch's `committed_at` together. When it was the job's last open batch,
    /// the same transaction reads all the impacts in sample order, computes the result with
    /// `finish` (off the async runtime), and stores it and marks the job done, with the goals' duties
    /// (see `finish_on`); or marks the job failed with `finish`'s error.
    pub async fn commit_batch<F>(&self, batch: &BatchRow, owner: &str, impacts: &[ImpactRow], finish: F) -> Result<Committed, sqlx::Error>
    where
        F: FnOnce(Vec<ImpactRow>) -> Result<String, String> + Send + 'static,
    {
        let mut tx = self.begin_write().await?;
        let held = sqlx::query(
            "UPDATE job_batches SET committed_at = $1, committed_by = $2, lease_owner = NULL, lease_expires_at = NULL
             WHERE id = $3 AND lease_owner = $2 AND committed_at IS NULL
               AND (SELECT state FROM jobs WHERE id = job_batches.job_id) = 'running'",
        )
        .bind(super::now_iso())
        .bind(owner)
        .bind(batch.id)
        .execute(&mut *tx)
        .await?
        .rows_affected()
            == 1;
        if !held {
            return Ok(Committed::Refused);
        }
        super::evaluations::insert_impacts(&mut tx, batch.evaluation_id, impacts).await?;
        sqlx::query("UPDATE jobs SET samples_done = samples_done + $1 WHERE id = $2")
            .bind(impacts.len() as i64)
            .bind(batch.job_id)
            .execute(&mut *tx)
            .await?;
        let open: i64 = sqlx::query("SELECT COUNT(*) AS n FROM job_batches WHERE job_id = $1 AND committed_at IS NULL")
            .bind(batch.job_id)
            .fetch_one(&mut *tx)
            .await?
            .try_get("n")?;
        if open > 0 {
            tx.commit().await?;
            return Ok(Committed::Stored);
        }
        let all = impacts_on(&mut tx, batch.evaluation_id).await?;
        let computed = tokio::task::spawn_blocking(move || finish(all))
            .await
            .unwrap_or_else(|e| Err(format!("the result's computation panicked: {e}")));
        let outcome = match computed {
            Ok(result_json) => {
                super::evaluations::finish_on(&mut tx, batch.job_id, batch.evaluation_id, &result_json).await?;
                Committed::Finished
            }
            Err(e) => {
                super::jobs::fail_on(&mut tx, batch.job_id, &e).await?;
                Committed::Failed(e)
            }
        };
        tx.commit().await?;
        Ok(outcome)
    }

    /// A job's batches in sample order, committed or not (for tests and operators: who committed
    /// what, and how often each was claimed).
    pub async fn batches_of_job(&self, job: i64) -> Result<Vec<BatchState>, sqlx::Error> {
        sqlx::query(
            "SELECT first_sample, end_sample, attempts, lease_owner, committed_by FROM job_batches WHERE job_id = $1 ORDER BY first_sample",
        )
        .bind(job)
        .fetch_all(&self.pool)
        .await?
        .into_iter()
        .map(|r| {
            Ok(BatchState {
                first_sample: r.try_get("first_sample")?,
                end_sample: r.try_get("end_sample")?,
                attempts: r.try_get("attempts")?,
                lease_owner: r.try_get("lease_owner")?,
                committed_by: r.try_get("committed_by")?,
            })
        })
        .collect()
    }
}

/// A batch as [`Store::batches_of_job`] reads it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct BatchState {
    pub first_sample: i64,
    pub end_sample: i64,
    pub attempts: i64,
    pub lease_owner: Option<String>,
    /// The worker whose commit stored it; `None` while open.
    pub committed_by: Option<String>,
}
