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
//! Locks on PostgreSQL. Claims, commits and releases lock rows, not the store (`Store::begin_rows`),
//! so that workers committing batches — the bulk of the writes — do not queue behind one lock: two
//! commits of one job meet only at the job's row, which each updates last before counting the
//! job's open batches, so exactly one of them sees none left. Only that last commit takes the
//! store's write lock (`Store::take_write_lock`), for the result and the goals' duties, which other
//! write transactions read. Deadlocks are ruled out by order: a batch's row before its job's row,
//! the job's row before the write lock; and no transaction that holds the write lock from its start
//! (`Store::begin_write`) waits on a job or batch row (none updates one).

use serde::Serialize;
use sqlx::{AnyConnection, Row};

use super::impacts::ImpactRow;
use super::{Backend, Store};

/// Samples per batch unless the store was told otherwise ([`Store::with_batch_samples`]): 50 rockets
/// are some 90 ms of one core's time here (540 rockets/s), so progress moves several times a second
/// and a lost batch costs little; see the README's sizing for when to raise it.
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

/// Writes the batches of a new job on `conn`: the samples of [0, samples) whose impacts are not
/// stored yet (all of them for a new evaluation; the rest of one whose last job failed or was
/// cancelled), each gap cut into `batch`-sample slices from its own start, so that what is missing
/// is covered exactly whatever the batch size was when the stored impacts were flown; the one empty
/// batch when every impact is stored. The idle workers are told at commit (`store::notify`).
pub(crate) async fn insert_batches(
    conn: &mut AnyConnection,
    job: i64,
    evaluation: i64,
    samples: i64,
    batch: i64,
) -> Result<(), sqlx::Error> {
    // The stored impacts' rows, each [first, end): disjoint, in sample order.
    let stored = super::impacts::stored_ranges_on(conn, evaluation).await?;
    let gaps = missing(samples, &stored);
    if gaps.is_empty() {
        sqlx::query("INSERT INTO job_batches (job_id, first_sample, end_sample) VALUES ($1, $2, $2)")
            .bind(job)
            .bind(samples)
            .execute(&mut *conn)
            .await?;
    }
    for (start, end) in gaps {
        sqlx::query(
            "WITH RECURSIVE grid (first_sample) AS (
                 SELECT CAST($2 AS BIGINT) UNION ALL SELECT first_sample + $4 FROM grid WHERE first_sample + $4 < $3
             )
             INSERT INTO job_batches (job_id, first_sample, end_sample)
             SELECT $1, first_sample, CASE WHEN first_sample + $4 < $3 THEN first_sample + $4 ELSE $3 END FROM grid",
        )
        .bind(job)
        .bind(start)
        .bind(end)
        .bind(batch)
        .execute(&mut *conn)
        .await?;
    }
    super::notify::claimable(conn).await
}

/// The ranges [start, end) of [0, samples) that `stored` (sorted, disjoint [start, end) ranges)
/// leaves uncovered.
fn missing(samples: i64, stored: &[(i64, i64)]) -> Vec<(i64, i64)> {
    let mut gaps = Vec::new();
    let mut next = 0;
    for &(start, end) in stored {
        if start > next {
            gaps.push((next, start.min(samples)));
        }
        next = next.max(end);
    }
    if next < samples {
        gaps.push((next, samples));
    }
    gaps.retain(|(a, b)| a < b);
    gaps
}

/// The statements a claim tries, in order, on `backend` (the first that takes a batch wins), with
/// `$1` the owner, `$2` the lease's end and `$3` now: each updates the lease of the batch its select
/// chooses and returns it. First the fair choice: the job whose last claim is oldest, then its first
/// claimable batch. On PostgreSQL, second, any claimable batch, for when a concurrent claim holds
/// the fair job's last one (see [`Store::claim_batch`]).
fn claim_statements(backend: Backend) -> Vec<String> {
    let lock = match backend {
        // One writer at a time: the claim's select and update cannot interleave with another's.
        Backend::Sqlite => "",
        Backend::Postgres => "FOR UPDATE OF b SKIP LOCKED",
    };
    let fair = format!(
        "SELECT b.id FROM job_batches b
         WHERE b.job_id = (
             SELECT j.id FROM jobs j
             WHERE j.state IN ('queued', 'running') AND EXISTS (
                 SELECT 1 FROM job_batches c
                 WHERE c.job_id = j.id AND c.committed_at IS NULL AND (c.lease_owner IS NULL OR c.lease_expires_at < $3)
             )
             ORDER BY COALESCE(j.last_claim_s, -1), j.id LIMIT 1
         )
           AND b.committed_at IS NULL AND (b.lease_owner IS NULL OR b.lease_expires_at < $3)
         ORDER BY b.first_sample LIMIT 1 {lock}"
    );
    // It reads, and sorts, every claimable batch of the queued and running jobs (1001 rows in
    // `a_claim_searches_one_jobs_open_batches_whatever_the_history`): the cost of a race, not of
    // every claim.
    let any = format!(
        "SELECT b.id FROM job_batches b JOIN jobs j ON j.id = b.job_id
         WHERE b.committed_at IS NULL AND j.state IN ('queued', 'running')
           AND (b.lease_owner IS NULL OR b.lease_expires_at < $3)
         ORDER BY b.job_id, b.first_sample LIMIT 1 {lock}"
    );
    let choices = match backend {
        Backend::Sqlite => vec![fair],
        Backend::Postgres => vec![fair, any],
    };
    choices
        .into_iter()
        .map(|choice| {
            format!(
                "UPDATE job_batches SET lease_owner = $1, lease_expires_at = $2, attempts = attempts + 1
                 WHERE id = ({choice})
                 RETURNING id, job_id, first_sample, end_sample, attempts"
            )
        })
        .collect()
}

impl Store {
    /// Claims a claimable batch for `owner` until `lease_until_s`: an open batch of a queued or
    /// running job, unleased or with a lease that ran out before `now_s`, the first one of the job
    /// whose last claim is oldest (a job never claimed first, then the oldest job), so that the
    /// running jobs take the workers in turn and a short job is not stuck behind a long one. The job
    /// becomes running, its last claim is `now_s`, and its `attempts` is the most claims of any of its
    /// batches.
    ///
    /// The job is chosen first, among the few queued or running ones, and then its first claimable
    /// batch through the index of open batches (`job_batches_open`): no claim sorts every open batch.
    ///
    /// On PostgreSQL the select takes the batch row's lock and skips rows other claims hold
    /// (`FOR UPDATE … SKIP LOCKED`): under READ COMMITTED two concurrent claims could otherwise pick
    /// the same batch, and the second update, re-checking only the id, would take it from the first.
    /// Two claims at once choose the same job and get two of its batches; when the other holds its
    /// last claimable one, the claim takes any other claimable batch instead (oldest job first), so
    /// that no claim comes back empty while a batch is left.
    pub async fn claim_batch(&self, owner: &str, now_s: f64, lease_until_s: f64) -> Result<Option<BatchRow>, sqlx::Error> {
        let mut tx = self.begin_rows().await?;
        let mut claimed = None;
        for sql in claim_statements(self.backend) {
            claimed = sqlx::query(sqlx::AssertSqlSafe(sql)).bind(owner).bind(lease_until_s).bind(now_s).fetch_optional(&mut *tx).await?;
            if claimed.is_some() {
                break;
            }
        }
        let Some(claimed) = claimed else {
            return Ok(None);
        };
        let attempts: i64 = claimed.try_get("attempts")?;
        let job: i64 = claimed.try_get("job_id")?;
        // (A cancel that committed since the select leaves no job row to update: no claim.)
        let Some(evaluation) = sqlx::query(
            "UPDATE jobs SET state = 'running', attempts = CASE WHEN attempts < $2 THEN $2 ELSE attempts END,
             started_at = COALESCE(started_at, $3), started_at_s = COALESCE(started_at_s, $4), last_claim_s = $4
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
        let mut tx = self.begin_rows().await?;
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
        super::notify::claimable(&mut tx).await?;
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
        self.commit_batch_checked(batch, owner, impacts, &[], move |all, _| {
            let n = all.len() as i64;
            finish(all).map(|json| Some((n, json)))
        })
        .await
    }

    /// [`Self::commit_batch`] for a run that may stop early, at one of the sample counts `checks`
    /// (increasing; its batches are cut at them, see `NewEvaluation::batch_samples`).
    ///
    /// A commit after which the impacts stored from sample 0 on, with none missing, reach a check
    /// they did not reach before (`before` of them were there) calls `finish` with those impacts
    /// and `before`, even with batches open. `finish` answers the samples the run stops at and the
    /// result of those, or `None` to go on (it must answer when every batch is in). A run that
    /// stops at n before its end is finished in that transaction as a last batch finishes one,
    /// with the impacts from sample n on deleted and `samples_done` set to n; the batches still
    /// open are deleted after the commit, in a statement of their own (see [`drop_ended_batches`]),
    /// and a commit into one of them meanwhile is refused, its job being done.
    ///
    /// Where it stops depends only on the impacts, which depend only on (seed, sample), and on
    /// `finish`, not on the order the batches come in: each check is reached by exactly one
    /// commit (the commits of a job are serialised at its row), which sees every impact below it.
    pub async fn commit_batch_checked<F>(
        &self,
        batch: &BatchRow,
        owner: &str,
        impacts: &[ImpactRow],
        checks: &[i64],
        finish: F,
    ) -> Result<Committed, sqlx::Error>
    where
        F: FnOnce(Vec<ImpactRow>, i64) -> Result<Option<(i64, String)>, String> + Send + 'static,
    {
        let mut tx = self.begin_rows().await?;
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
        super::impacts::insert_impacts(&mut tx, batch.evaluation_id, (batch.first_sample, batch.end_sample), impacts).await?;
        // The job's row, checked again now that it is locked: a cancel that committed since the
        // first statement is seen here, and one that comes later waits for this transaction.
        let running = sqlx::query("UPDATE jobs SET samples_done = samples_done + $1 WHERE id = $2 AND state = 'running'")
            .bind(impacts.len() as i64)
            .bind(batch.job_id)
            .execute(&mut *tx)
            .await?
            .rows_affected()
            == 1;
        if !running {
            return Ok(Committed::Refused); // dropped: rolled back
        }
        let open: i64 = sqlx::query("SELECT COUNT(*) AS n FROM job_batches WHERE job_id = $1 AND committed_at IS NULL")
            .bind(batch.job_id)
            .fetch_one(&mut *tx)
            .await?
            .try_get("n")?;
        // The unbroken run of stored impacts from sample 0, without and with this batch's (read
        // after the job's row: every earlier commit of the job is in).
        let (mut before, mut after) = (0, 0);
        if !checks.is_empty() {
            let stored = super::impacts::stored_ranges_on(&mut tx, batch.evaluation_id).await?;
            let without: Vec<(i64, i64)> = stored.iter().copied().filter(|r| r.0 != batch.first_sample).collect();
            (before, after) = (unbroken(&without), unbroken(&stored));
        }
        if open > 0 && !checks.iter().any(|&c| before < c && c <= after) {
            tx.commit().await?;
            return Ok(Committed::Stored);
        }
        // The last, or a check reached: every other batch's commit is in (each waited for the
        // job's row, above, and this count ran after; READ COMMITTED reads what committed before
        // each statement).
        let mut all = super::impacts::impacts_on(&mut tx, batch.evaluation_id).await?;
        let unbroken_len = all.iter().enumerate().take_while(|(k, i)| i.sample == *k as i64).count();
        all.truncate(unbroken_len);
        let computed = tokio::task::spawn_blocking(move || finish(all, before))
            .await
            .unwrap_or_else(|e| Err(format!("the result's computation panicked: {e}")));
        let outcome = match computed {
            Ok(None) if open > 0 => {
                tx.commit().await?;
                return Ok(Committed::Stored);
            }
            Ok(None) => {
                self.take_write_lock(&mut tx).await?;
                let e = "the run's result was not formed with every batch in".to_string();
                super::jobs::fail_on(&mut tx, batch.job_id, &e).await?;
                Committed::Failed(e)
            }
            Ok(Some((n, result_json))) => {
                self.take_write_lock(&mut tx).await?;
                // Where it stopped, even at its last batch (a check below the end may be reached
                // only then): a no-op at the end.
                if !checks.is_empty() {
                    stop_at(&mut tx, batch.job_id, batch.evaluation_id, n).await?;
                }
                finish_on(&mut tx, batch.job_id, batch.evaluation_id, &result_json).await?;
                Committed::Finished
            }
            Err(e) => {
                self.take_write_lock(&mut tx).await?;
                super::jobs::fail_on(&mut tx, batch.job_id, &e).await?;
                Committed::Failed(e)
            }
        };
        tx.commit().await?;
        if open > 0 && outcome == Committed::Finished {
            drop_ended_batches(&self.pool, batch.job_id).await?;
        }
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

/// Stores the result and marks the job done, on `conn` (inside the commit of the job's last batch);
/// in the same transaction, every goal whose surface this evaluation is a run of, and that has no
/// solution yet, gets the duty to be solved (see `goal_duties`), so that the last run of a surface
/// is followed by its goals' first solutions even across a crash; and every goal whose latest
/// version this evaluation confirms gets the duty to read its verdict (a correction round).
async fn finish_on(conn: &mut AnyConnection, job: i64, evaluation: i64, result_json: &str) -> Result<(), sqlx::Error> {
    sqlx::query("UPDATE jobs SET state = 'done', finished_at = $2 WHERE id = $1 AND state = 'running'")
        .bind(job)
        .bind(super::now_iso())
        .execute(&mut *conn)
        .await?;
    // Its impacts are all there again, if they had been dropped (`store::retention`); and a finish
    // is a use, from which the days to keep them are counted.
    sqlx::query("UPDATE evaluations SET result_json = $1, impacts_pruned_at = NULL, used_at = $3 WHERE id = $2")
        .bind(result_json)
        .bind(evaluation)
        .bind(super::now_iso())
        .execute(&mut *conn)
        .await?;
    sqlx::query(
        "INSERT INTO goal_duties (goal_id, reason)
             SELECT DISTINCT gs.goal_id, 'created' FROM goal_surfaces gs JOIN surface_runs r ON r.surface_id = gs.surface_id
             WHERE r.evaluation_id = $1 AND NOT EXISTS (SELECT 1 FROM solutions s WHERE s.goal_id = gs.goal_id)
             ON CONFLICT (goal_id) DO UPDATE SET seq = goal_duties.seq + 1",
    )
    .bind(evaluation)
    .execute(&mut *conn)
    .await?;
    // A goal whose latest version this run confirms gets the duty to look at its verdict.
    sqlx::query(
        "INSERT INTO goal_duties (goal_id, reason)
             SELECT s.goal_id, 'confirmation' FROM solutions s
             WHERE s.confirm_evaluation_id = $1 AND s.version = (SELECT MAX(version) FROM solutions WHERE goal_id = s.goal_id)
             ON CONFLICT (goal_id) DO UPDATE SET seq = goal_duties.seq + 1",
    )
    .bind(evaluation)
    .execute(&mut *conn)
    .await?;
    Ok(())
}

/// The samples [0, n) that `stored` (sorted, disjoint [start, end) ranges) covers without a gap.
fn unbroken(stored: &[(i64, i64)]) -> i64 {
    let mut next = 0;
    for &(start, end) in stored {
        if start > next {
            break;
        }
        next = next.max(end);
    }
    next
}

/// Ends a run at sample `n` before its last batch, on `conn` (inside the commit that reached the
/// check): the impacts from sample n on are deleted (batches are cut at the checks, so no stored
/// row straddles n, which is checked) and the job has done n samples.
async fn stop_at(conn: &mut AnyConnection, job: i64, evaluation: i64, n: i64) -> Result<(), sqlx::Error> {
    let straddling: i64 =
        sqlx::query("SELECT COUNT(*) AS n FROM impact_batches WHERE evaluation_id = $1 AND first_sample < $2 AND end_sample > $2")
            .bind(evaluation)
            .bind(n)
            .fetch_one(&mut *conn)
            .await?
            .try_get("n")?;
    if straddling > 0 {
        return Err(sqlx::Error::InvalidArgument(format!("a run may stop only where its batches end; sample {n} is inside one")));
    }
    sqlx::query("DELETE FROM impact_batches WHERE evaluation_id = $1 AND first_sample >= $2")
        .bind(evaluation)
        .bind(n)
        .execute(&mut *conn)
        .await?;
    sqlx::query("UPDATE jobs SET samples_done = $2 WHERE id = $1").bind(job).bind(n).execute(&mut *conn).await?;
    Ok(())
}

/// Deletes the open batches of a job that stopped early, after its commit and on its own: nobody
/// will fly them. Not inside the commit, which holds the job's row: a concurrent commit of one of
/// them holds that batch's row and waits for the job's (see the module doc's order), and deleting
/// it there would wait on that commit in turn. Here it waits for that commit to be refused. A crash
/// before it leaves them in place, unclaimable (their job is done) and unread by any claim, which
/// chooses among the queued and running jobs.
async fn drop_ended_batches(pool: &sqlx::AnyPool, job: i64) -> Result<(), sqlx::Error> {
    sqlx::query(
        "DELETE FROM job_batches WHERE job_id = $1 AND committed_at IS NULL
           AND EXISTS (SELECT 1 FROM jobs WHERE id = $1 AND state = 'done')",
    )
    .bind(job)
    .execute(pool)
    .await?;
    Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::evaluations::{NewEvaluation, Submitted};

    fn impacts(b: &BatchRow) -> Vec<ImpactRow> {
        (b.first_sample..b.end_sample).map(|i| ImpactRow { sample: i, range_m: i as f64, drift_m: -(i as f64), time_s: 1.0 }).collect()
    }

    async fn submit(store: &Store, samples: i64) -> (i64, i64) {
        match store
            .submit_evaluation(NewEvaluation { key: "k", request_json: "{}", samples, batch_samples: None }, 10)
            .await
            .unwrap()
            .unwrap()
        {
            Submitted::Pending { evaluation_id, job } => (evaluation_id, job.id),
            other => panic!("{other:?}"),
        }
    }

    fn count(all: Vec<ImpactRow>) -> Result<String, String> {
        Ok(format!("{{\"n\": {}}}", all.len()))
    }

    /// A job cut into batches of 4 (the last one short), committed out of order: the result is
    /// computed once, from every impact, by the last commit.
    #[tokio::test]
    async fn the_last_commit_in_any_order_finishes_the_job() {
        let store = crate::store::test_store("batches", "order").await.with_batch_samples(4);
        let (evaluation, job) = submit(&store, 10).await;
        let mut claimed = Vec::new();
        while let Some(b) = store.claim_batch("w", 0.0, 1e12).await.unwrap() {
            claimed.push(b);
        }
        let spans: Vec<(i64, i64)> = claimed.iter().map(|b| (b.first_sample, b.end_sample)).collect();
        assert_eq!(spans, [(0, 4), (4, 8), (8, 10)]);
        assert_eq!(store.job(job).await.unwrap().unwrap().state.as_str(), "running");
        let outcomes = [
            store.commit_batch(&claimed[2], "w", &impacts(&claimed[2]), count).await.unwrap(),
            store.commit_batch(&claimed[0], "w", &impacts(&claimed[0]), count).await.unwrap(),
            store.commit_batch(&claimed[1], "w", &impacts(&claimed[1]), count).await.unwrap(),
        ];
        assert_eq!(outcomes, [Committed::Stored, Committed::Stored, Committed::Finished]);
        let row = store.evaluation(evaluation).await.unwrap().unwrap();
        assert_eq!(row.result_json.as_deref(), Some("{\"n\": 10}"));
        assert_eq!(store.impacts(evaluation).await.unwrap().len(), 10);
        // A second commit of a batch is refused: it is no longer open under that lease.
        assert_eq!(store.commit_batch(&claimed[1], "w", &impacts(&claimed[1]), count).await.unwrap(), Committed::Refused);
    }

    /// A run that may stop early, cut at its own batch size (5, not the store's 4), committed in
    /// several orders: it stops at the same check in each (here the first check of at least 15
    /// rockets, as a precision met there would), keeps exactly the impacts below it, ends with no
    /// batch open, and refuses the commits that come after. Each check is examined by one commit.
    #[tokio::test]
    async fn a_run_that_may_stop_early_stops_at_the_same_check_in_any_commit_order() {
        use std::sync::{Arc, Mutex};
        let checks = [10, 15, 25];
        let orders: [&[usize]; 4] =
            [&[0, 1, 2, 3, 4, 5, 6, 7], &[7, 6, 5, 4, 3, 2, 1, 0], &[1, 3, 0, 2, 5, 4, 7, 6], &[2, 1, 6, 0, 7, 3, 5, 4]];
        for (k, order) in orders.iter().enumerate() {
            let store = crate::store::test_store("batches", &format!("early-{k}")).await.with_batch_samples(4);
            let new = NewEvaluation { key: "k", request_json: "{}", samples: 40, batch_samples: Some(5) };
            let Submitted::Pending { evaluation_id, job } = store.submit_evaluation(new, 10).await.unwrap().unwrap() else { panic!() };
            let mut claimed = Vec::new();
            while let Some(b) = store.claim_batch("w", 0.0, 1e12).await.unwrap() {
                claimed.push(b);
            }
            assert_eq!(claimed.len(), 8, "cut at 5");
            let examined = Arc::new(Mutex::new(Vec::new()));
            let mut outcomes = Vec::new();
            for &i in order.iter() {
                let seen = examined.clone();
                let finish = move |prefix: Vec<ImpactRow>, before: i64| {
                    let have = prefix.len() as i64;
                    assert!(prefix.iter().enumerate().all(|(k, r)| r.sample == k as i64), "unbroken from 0");
                    for c in checks.iter().copied().filter(|&c| before < c && c <= have) {
                        seen.lock().unwrap().push(c);
                        if c >= 15 {
                            return Ok(Some((c, format!("{{\"n\": {c}}}"))));
                        }
                    }
                    Ok((have == 40).then(|| (40, "{\"n\": 40}".to_string())))
                };
                outcomes.push(store.commit_batch_checked(&claimed[i], "w", &impacts(&claimed[i]), &checks, finish).await.unwrap());
            }
            let finished = outcomes.iter().position(|o| *o == Committed::Finished).expect("finished");
            assert!(outcomes[..finished].iter().all(|o| *o == Committed::Stored), "order {order:?}: {outcomes:?}");
            assert!(outcomes[finished + 1..].iter().all(|o| *o == Committed::Refused), "order {order:?}: {outcomes:?}");
            let row = store.evaluation(evaluation_id).await.unwrap().unwrap();
            assert_eq!(row.result_json.as_deref(), Some("{\"n\": 15}"), "order {order:?}");
            let kept: Vec<i64> = store.impacts(evaluation_id).await.unwrap().iter().map(|i| i.sample).collect();
            assert_eq!(kept, (0..15).collect::<Vec<_>>(), "order {order:?}");
            let j = store.job(job.id).await.unwrap().unwrap();
            assert_eq!((j.state.as_str(), j.samples_done), ("done", 15));
            assert!(store.batches_of_job(job.id).await.unwrap().iter().all(|b| b.committed_by.is_some()), "no batch left open");
            let mut examined = examined.lock().unwrap().clone();
            examined.sort();
            assert_eq!(examined, [10, 15], "order {order:?}: each check once, none after the stop");
        }
    }

    /// A lease that ran out moves the batch to the next claimer, and the first holder's commit is
    /// refused; a renewal by the loser fails too.
    #[tokio::test]
    async fn an_expired_lease_moves_the_batch_and_refuses_the_old_holder() {
        let store = crate::store::test_store("batches", "lease").await.with_batch_samples(5);
        let (_, job) = submit(&store, 5).await;
        let first = store.claim_batch("a", 100.0, 110.0).await.unwrap().unwrap();
        assert!(store.claim_batch("b", 105.0, 115.0).await.unwrap().is_none(), "held until 110");
        let second = store.claim_batch("b", 111.0, 121.0).await.unwrap().unwrap();
        assert_eq!((second.id, second.attempts), (first.id, 2));
        assert_eq!(store.job(job).await.unwrap().unwrap().attempts, 2);
        assert!(!store.renew_batch(first.id, "a", 130.0).await.unwrap());
        assert_eq!(store.commit_batch(&first, "a", &impacts(&first), count).await.unwrap(), Committed::Refused);
        assert_eq!(store.commit_batch(&second, "b", &impacts(&second), count).await.unwrap(), Committed::Finished);
    }

    /// A cancelled job's batches are claimable no more, and a commit into one is refused; submitted
    /// again, the evaluation gets a job with only the batches whose impacts are missing, and one
    /// whose impacts are all stored gets the one empty batch that computes the result.
    #[tokio::test]
    async fn a_resubmitted_evaluation_flies_only_what_is_missing() {
        let store = crate::store::test_store("batches", "resubmit").await.with_batch_samples(3);
        let (evaluation, job) = submit(&store, 6).await;
        let a = store.claim_batch("w", 0.0, 1e12).await.unwrap().unwrap();
        let b = store.claim_batch("w", 0.0, 1e12).await.unwrap().unwrap();
        assert_eq!(store.commit_batch(&a, "w", &impacts(&a), count).await.unwrap(), Committed::Stored);
        store.cancel_job(job).await.unwrap();
        assert_eq!(store.commit_batch(&b, "w", &impacts(&b), count).await.unwrap(), Committed::Refused);
        assert!(store.claim_batch("w", 0.0, 1e12).await.unwrap().is_none());
        // Again: only [3, 6) is left to fly.
        let (_, again) = submit(&store, 6).await;
        assert_ne!(again, job);
        let left = store.claim_batch("w", 0.0, 1e12).await.unwrap().unwrap();
        assert_eq!((left.job_id, left.first_sample, left.end_sample), (again, 3, 6));
        assert!(store.claim_batch("w", 0.0, 1e12).await.unwrap().is_none());
        // Its result fails to compute: the job fails, and a third submission has nothing to fly
        // but the empty batch, whose commit computes the result.
        let failing = |_: Vec<ImpactRow>| Err("no result".to_string());
        assert_eq!(store.commit_batch(&left, "w", &impacts(&left), failing).await.unwrap(), Committed::Failed("no result".into()));
        assert_eq!(store.job(again).await.unwrap().unwrap().error.as_deref(), Some("no result"));
        let (_, third) = submit(&store, 6).await;
        let empty = store.claim_batch("w", 0.0, 1e12).await.unwrap().unwrap();
        assert_eq!((empty.job_id, empty.first_sample, empty.end_sample), (third, 6, 6));
        assert_eq!(store.commit_batch(&empty, "w", &[], count).await.unwrap(), Committed::Finished);
        assert_eq!(store.evaluation(evaluation).await.unwrap().unwrap().result_json.as_deref(), Some("{\"n\": 6}"));
    }

    #[test]
    fn the_gaps_are_what_the_stored_ranges_leave() {
        assert_eq!(missing(10, &[]), [(0, 10)]);
        assert_eq!(missing(10, &[(0, 10)]), []);
        assert_eq!(missing(10, &[(0, 3), (5, 7)]), [(3, 5), (7, 10)]);
        assert_eq!(missing(10, &[(2, 4), (9, 10)]), [(0, 2), (4, 9)]);
    }

    /// Resubmission covers exactly what is missing whatever the batch sizes: an evaluation of 1000
    /// samples flown in part at one batch size, cancelled, and resubmitted at another, over and
    /// over (sizes that do not divide each other, so that the old cells overlap the new grid's),
    /// ends with every sample stored once and the result computed from all 1000.
    #[tokio::test]
    async fn a_resubmission_at_any_batch_size_flies_exactly_the_gaps() {
        let store = crate::store::test_store("batches", "regrid").await;
        let samples = 1000;
        let mut evaluation = None;
        // (batch size, batches committed before the cancel); the last round finishes.
        let rounds = [(50, 7), (64, 3), (7, 11), (333, 1), (1000, usize::MAX)];
        for (k, &(size, commits)) in rounds.iter().enumerate() {
            let store = store.clone().with_batch_samples(size);
            let (e, job) = submit(&store, samples).await;
            assert_eq!(*evaluation.get_or_insert(e), e, "the one evaluation");
            let stored: std::collections::BTreeSet<i64> = store.impacts(e).await.unwrap().iter().map(|i| i.sample).collect();
            let mut claimed = Vec::new();
            while let Some(b) = store.claim_batch("w", 0.0, 1e12).await.unwrap() {
                claimed.push(b);
            }
            // The new batches are exactly the missing samples, none twice, none stored.
            let mut covered: Vec<i64> = claimed.iter().flat_map(|b| b.first_sample..b.end_sample).collect();
            covered.sort_unstable();
            let missing: Vec<i64> = (0..samples).filter(|i| !stored.contains(i)).collect();
            assert_eq!(covered, missing, "round {k}, batches of {size}");
            assert!(claimed.iter().all(|b| b.end_sample - b.first_sample <= size as i64));
            // Commit some, out of order, then cancel (or, the last round, all of them).
            claimed.reverse();
            for b in claimed.iter().take(commits) {
                let outcome = store.commit_batch(b, "w", &impacts(b), count).await.unwrap();
                assert_ne!(outcome, Committed::Refused);
            }
            if commits < claimed.len() {
                store.cancel_job(job).await.unwrap();
            } else {
                assert_eq!(store.job(job).await.unwrap().unwrap().state.as_str(), "done", "round {k}");
            }
        }
        let e = evaluation.unwrap();
        assert_eq!(store.evaluation(e).await.unwrap().unwrap().result_json.as_deref(), Some("{\"n\": 1000}"));
        let all: Vec<i64> = store.impacts(e).await.unwrap().iter().map(|i| i.sample).collect();
        assert_eq!(all, (0..samples).collect::<Vec<_>>());
    }

    /// A cancelled or failed job takes its open batches with it: after 20 cancelled jobs of 10 000
    /// samples (200 batches each, some claimed, one committed) and a failed one, no open batch row
    /// is left for a claim to scan, and the next job's first batch is the next claim. (Before, the
    /// 4000 dead rows stayed; issue 25 measured a claim going from 0.1 ms to 10–20 ms after 20 such
    /// jobs.)
    #[tokio::test]
    async fn an_ended_job_leaves_no_open_batches() {
        let store = crate::store::test_store("batches", "ended").await;
        let open = || async {
            sqlx::query_scalar::<_, i64>("SELECT COUNT(*) FROM job_batches WHERE committed_at IS NULL")
                .fetch_one(&store.pool)
                .await
                .unwrap()
        };
        for k in 0..21 {
            let key = format!("k{k}");
            let job = match store
                .submit_evaluation(NewEvaluation { key: &key, request_json: "{}", samples: 10_000, batch_samples: None }, 100)
                .await
                .unwrap()
            {
                Some(Submitted::Pending { job, .. }) => job.id,
                other => panic!("{other:?}"),
            };
            let a = store.claim_batch("w", 0.0, 1e12).await.unwrap().unwrap();
            let _b = store.claim_batch("w", 0.0, 1e12).await.unwrap().unwrap();
            assert_eq!(store.commit_batch(&a, "w", &impacts(&a), count).await.unwrap(), Committed::Stored);
            assert_eq!(open().await, 199, "job {k}: its own open batches, and none of the ended ones'");
            if k < 20 {
                store.cancel_job(job).await.unwrap();
            } else {
                store.fail_job(job, "a rocket that cannot fly").await.unwrap();
            }
            assert_eq!(open().await, 0, "job {k}");
        }
        let (_, next) = submit(&store, 100).await;
        let claimed = store.claim_batch("w", 0.0, 1e12).await.unwrap().unwrap();
        assert_eq!((claimed.job_id, claimed.first_sample), (next, 0));
    }

    /// The plan of `sql` (a claim statement, bound as a claim binds it): SQLite's `EXPLAIN QUERY
    /// PLAN` rows as (parent, detail), or PostgreSQL's `EXPLAIN ANALYZE` lines as (0, line), run in
    /// a transaction that is rolled back.
    async fn plan(store: &Store, sql: &str) -> Vec<(i64, String)> {
        let mut tx = store.pool.begin().await.unwrap();
        let explain = match store.backend {
            Backend::Sqlite => format!("EXPLAIN QUERY PLAN {sql}"),
            Backend::Postgres => format!("EXPLAIN (ANALYZE) {sql}"),
        };
        let rows = sqlx::query(sqlx::AssertSqlSafe(explain)).bind("plan").bind(1e12).bind(5.0).fetch_all(&mut *tx).await.unwrap();
        tx.rollback().await.unwrap();
        rows.iter()
            .map(|r| match store.backend {
                Backend::Sqlite => (r.try_get("parent").unwrap(), r.try_get("detail").unwrap()),
                Backend::Postgres => (0, r.try_get("QUERY PLAN").unwrap()),
            })
            .collect()
    }

    /// The `job_batches` rows a PostgreSQL `EXPLAIN ANALYZE` says its scans read: each scan node's
    /// rows and the rows its filters removed, times its loops (the text gives both per loop).
    fn batch_rows_read(plan: &[(i64, String)]) -> f64 {
        let mut read = 0.0;
        let mut loops = 0.0;
        let number = |line: &str, key: &str| -> Option<f64> {
            let rest = &line[line.find(key)? + key.len()..];
            rest.split(|c: char| !(c.is_ascii_digit() || c == '.')).next()?.parse().ok()
        };
        for (_, line) in plan {
            let on_batches = line.split(" on job_batches").skip(1).any(|after| after.starts_with(' '));
            if line.contains("->") || line.trim_start().starts_with("Update") {
                // A new node: count it if it scans job_batches (its rows are those past its filters).
                loops = 0.0;
                if on_batches && line.contains("Scan") {
                    let actual = &line[line.find("(actual").expect("EXPLAIN ANALYZE")..];
                    loops = number(actual, "loops=").unwrap();
                    read += number(actual, "rows=").unwrap() * loops;
                }
            } else if line.contains("Rows Removed by") {
                read += number(line, ": ").unwrap() * loops;
            }
        }
        read
    }

    /// A claim's cost does not grow with the store's history (issue 25: a claim went from 0.1 ms to
    /// 10–20 ms after 20 cancelled 100 000-rocket jobs; `benches/claims.rs` times it). On a store
    /// holding a done job, 20 cancelled 100 000-sample jobs (2000 batches each, one held when
    /// cancelled) and a running 100 000-sample job with half its 2000 batches committed and three
    /// held, each claim statement reaches `job_batches` only by searching one job's open batches
    /// through `job_batches_open` (and the update's row by its key): SQLite's plan has no SCAN and
    /// no sort of the batches read, PostgreSQL's no Seq Scan of `job_batches`, and its fair
    /// statement (the one a claim runs, bar a race) reads at most 12 batch rows (9: the three held
    /// and the one claimed, in the EXISTS and again in the choice, and the updated row); so before
    /// and after `ANALYZE`. Not timed, so it holds under any load. With the claim of before issue
    /// 25's fair claims (any claimable batch, oldest job first, which is still PostgreSQL's
    /// fallback for a race) as the fair statement, it fails on both: SQLite sorts every claimable
    /// batch in a temporary B-tree, and PostgreSQL reads 1001 batch rows.
    #[tokio::test]
    async fn a_claim_searches_one_jobs_open_batches_whatever_the_history() {
        let store = crate::store::test_store("batches", "plan").await;
        let pending = |key: &'static str, samples: i64| {
            let store = store.clone();
            async move {
                match store.submit_evaluation(NewEvaluation { key, request_json: "{}", samples, batch_samples: None }, 100).await.unwrap() {
                    Some(Submitted::Pending { job, .. }) => job.id,
                    other => panic!("{other:?}"),
                }
            }
        };
        let done = pending("done", 200).await;
        while let Some(b) = store.claim_batch("w", 0.0, 1e12).await.unwrap() {
            store.commit_batch(&b, "w", &impacts(&b), count).await.unwrap();
        }
        assert_eq!(store.job(done).await.unwrap().unwrap().state.as_str(), "done");
        const CANCELLED: [&str; 20] = [
            "c0", "c1", "c2", "c3", "c4", "c5", "c6", "c7", "c8", "c9", "c10", "c11", "c12", "c13", "c14", "c15", "c16", "c17", "c18",
            "c19",
        ];
        for key in CANCELLED {
            let job = pending(key, 100_000).await;
            store.claim_batch("w", 0.0, 1e12).await.unwrap().unwrap();
            store.cancel_job(job).await.unwrap();
        }
        let running = pending("running", 100_000).await;
        sqlx::query("UPDATE job_batches SET committed_at = 'then', committed_by = 'w' WHERE job_id = $1 AND first_sample < 50000")
            .bind(running)
            .execute(&store.pool)
            .await
            .unwrap();
        for _ in 0..3 {
            assert_eq!(store.claim_batch("w", 0.0, 1e12).await.unwrap().unwrap().job_id, running);
        }
        // As the store is, and again with the planner's statistics (PostgreSQL's autovacuum gathers
        // them some time after this many rows changed; nothing runs SQLite's `ANALYZE` in service,
        // but a plan that held only without it would be one change of the planner from scanning).
        assert_claims_search_open_batches(&store, "as written").await;
        sqlx::query("ANALYZE").execute(&store.pool).await.unwrap();
        assert_claims_search_open_batches(&store, "analysed").await;
    }

    /// Asserts what [`a_claim_searches_one_jobs_open_batches_whatever_the_history`] says of the
    /// plan of each claim statement on `store` (`when` names the store's state in a failure).
    async fn assert_claims_search_open_batches(store: &Store, when: &str) {
        for (k, sql) in claim_statements(store.backend).iter().enumerate() {
            let plan = plan(store, sql).await;
            let shown = plan.iter().map(|(_, d)| d.as_str()).collect::<Vec<_>>().join("\n");
            let what = format!("{when}, statement {k}");
            match store.backend {
                Backend::Sqlite => {
                    assert!(plan.iter().all(|(_, d)| !d.starts_with("SCAN")), "{what} scans:\n{shown}");
                    // The batch chosen is read in the index's order, and the first claimable one
                    // ends the search: no sort of the batches it passed (a temporary B-tree beside
                    // it); the EXISTS of a job's claimable batch stops at the first too.
                    let chosen = plan.iter().filter(|(_, d)| d.starts_with("SEARCH b ")).collect::<Vec<_>>();
                    assert!(chosen.len() == 1 && chosen[0].1 == "SEARCH b USING INDEX job_batches_open (job_id=?)", "{what}:\n{shown}");
                    let sorted = |parent: i64| plan.iter().any(|(p, d)| *p == parent && d.starts_with("USE TEMP B-TREE"));
                    assert!(!sorted(chosen[0].0), "{what} sorts the batches it reads:\n{shown}");
                    let allowed = [
                        "SEARCH c EXISTS USING INDEX job_batches_open (job_id=?)",
                        "SEARCH job_batches USING INTEGER PRIMARY KEY (rowid=?)",
                    ];
                    for (_, d) in plan.iter().filter(|(_, d)| d.contains(" c ") || d.contains("job_batches ")) {
                        assert!(allowed.contains(&d.as_str()), "{what}: {d}\n{shown}");
                    }
                }
                Backend::Postgres => {
                    assert!(!shown.contains("Seq Scan on job_batches "), "{what} scans job_batches:\n{shown}");
                    if k == 0 {
                        let read = batch_rows_read(&plan);
                        assert!(read <= 12.0, "{what}: the fair claim read {read} batch rows:\n{shown}");
                    }
                }
            }
        }
    }

    /// Claims share the workers out across the running jobs: a 1000-sample job (20 batches) posted
    /// behind a 100 000-sample one (2000 batches) is done after 39 claims, in turns with the long
    /// one, where oldest-job-first gave it none until the long job's 2000 were all taken (issue 25
    /// measured a wait of 340 s). One claimer, each claim at a later clock.
    #[tokio::test]
    async fn a_short_job_behind_a_long_one_takes_turns_with_it() {
        let store = crate::store::test_store("batches", "fair").await;
        let long = match store
            .submit_evaluation(NewEvaluation { key: "long", request_json: "{}", samples: 100_000, batch_samples: None }, 10)
            .await
            .unwrap()
        {
            Some(Submitted::Pending { job, .. }) => job.id,
            other => panic!("{other:?}"),
        };
        // The long job is under way when the short one arrives.
        let first = store.claim_batch("w", 1.0, 1e12).await.unwrap().unwrap();
        assert_eq!(first.job_id, long);
        store.commit_batch(&first, "w", &impacts(&first), count).await.unwrap();
        let (_, short) = submit(&store, 1000).await;
        let mut claims = 0;
        let mut clock = 2.0;
        while store.job(short).await.unwrap().unwrap().state.as_str() != "done" {
            let b = store.claim_batch("w", clock, 1e12).await.unwrap().unwrap();
            store.commit_batch(&b, "w", &impacts(&b), count).await.unwrap();
            claims += 1;
            clock += 1.0;
            assert!(claims <= 60, "the short job waits behind the long one: {claims} claims and not done");
        }
        // A job never claimed goes first, then the two alternate: short, long, short, …, short.
        assert_eq!(claims, 39, "its 20 batches, in turns with 19 of the long job's");
    }

    /// A worker that gives its batch back at shutdown leaves it claimable at once, and the job
    /// queued again when nobody else holds one of its batches.
    #[tokio::test]
    async fn a_released_batch_is_claimable_at_once_and_the_job_queued() {
        let store = crate::store::test_store("batches", "release").await.with_batch_samples(2);
        let (_, job) = submit(&store, 4).await;
        let a = store.claim_batch("w", crate::store::now_s(), crate::store::now_s() + 60.0).await.unwrap().unwrap();
        store.release_batch(&a, "w").await.unwrap();
        assert_eq!(store.job(job).await.unwrap().unwrap().state.as_str(), "queued");
        let again = store.claim_batch("v", crate::store::now_s(), crate::store::now_s() + 60.0).await.unwrap().unwrap();
        assert_eq!((again.id, again.attempts), (a.id, 2));
    }
}
