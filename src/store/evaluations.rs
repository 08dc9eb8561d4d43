//! Evaluations: a request keyed by the hash of its canonical inputs, its impacts as batches commit,
//! and its result when done.
//!
//! A submission is insert-or-get: the evaluation row is inserted with `ON CONFLICT DO NOTHING` and
//! read back when it was there already, inside one write transaction that also checks the queue
//! limit and inserts the job. Whoever wins a race of identical submissions, every one of them gets
//! the same row, and none sees a unique-constraint error.

use serde::Serialize;
use sqlx::{AnyConnection, Row};

use super::Store;
pub use super::impacts::ImpactRow;
use super::jobs::{JobRow, insert_job, job_of_evaluation_on, queue_depth};

#[derive(Debug, Clone, Serialize)]
pub struct EvaluationRow {
    pub id: i64,
    pub request_key: String,
    pub request_json: String,
    pub samples: i64,
    pub result_json: Option<String>,
    pub created_at: String,
    /// When its impacts were dropped by the retention policy (`store::retention`), until a
    /// resubmission has flown them again; its result stays.
    pub impacts_pruned_at: Option<String>,
}

/// An evaluation to submit: its key, its canonical request and its size.
#[derive(Debug, Clone, Copy)]
pub struct NewEvaluation<'a> {
    pub key: &'a str,
    pub request_json: &'a str,
    pub samples: i64,
    /// The samples per batch its job is cut into whatever the store's size: a run that may stop
    /// early is cut at its check points, so that where it stops depends on nothing but its
    /// request (see [`super::batches::Store::commit_batch_checked`]). `None`: the store's.
    pub batch_samples: Option<i64>,
}

/// Where a submitted evaluation stands.
#[derive(Debug, Clone)]
pub enum Submitted {
    /// Computed before.
    Done { evaluation_id: i64 },
    /// Queued or running as this job (a new one when the evaluation was new, or its last job had
    /// failed or been cancelled).
    Pending { evaluation_id: i64, job: JobRow },
}

impl Submitted {
    pub fn evaluation_id(&self) -> i64 {
        match self {
            Submitted::Done { evaluation_id } | Submitted::Pending { evaluation_id, .. } => *evaluation_id,
        }
    }
}

/// The queue's free slots, read once per transaction and spent as jobs are inserted in it, and the
/// size of the batches those jobs are cut into.
pub(crate) struct QueueBudget {
    free: i64,
    batch_samples: i64,
}

impl QueueBudget {
    pub(crate) async fn load(store: &Store, conn: &mut AnyConnection, max_queue: i64) -> Result<Self, sqlx::Error> {
        Ok(Self { free: max_queue - queue_depth(conn).await?, batch_samples: store.batch_samples })
    }

    fn take(&mut self) -> bool {
        self.free -= 1;
        self.free >= 0
    }
}

pub(super) fn row(r: sqlx::any::AnyRow) -> Result<EvaluationRow, sqlx::Error> {
    Ok(EvaluationRow {
        id: r.try_get("id")?,
        request_key: r.try_get("request_key")?,
        request_json: r.try_get("request_json")?,
        samples: r.try_get("samples")?,
        result_json: r.try_get("result_json")?,
        created_at: r.try_get("created_at")?,
        impacts_pruned_at: r.try_get("impacts_pruned_at")?,
    })
}

/// The columns [`row`] reads, of the table as `alias` (each query and the list name them alike).
pub(super) fn columns(alias: &str) -> String {
    ["id", "request_key", "request_json", "samples", "result_json", "created_at", "impacts_pruned_at"]
        .map(|c| format!("{alias}.{c}"))
        .join(", ")
}

/// Insert-or-get of one evaluation on `conn` (inside a write transaction); `None` when it needs a
/// job and the budget has no slot left (the caller rolls back).
pub(crate) async fn submit_on(
    conn: &mut AnyConnection,
    new: NewEvaluation<'_>,
    budget: &mut QueueBudget,
) -> Result<Option<Submitted>, sqlx::Error> {
    let now = super::now_iso();
    let inserted: Option<i64> = sqlx::query(
        "INSERT INTO evaluations (request_key, request_json, samples, used_at) VALUES ($1, $2, $3, $4)
         ON CONFLICT (request_key) DO NOTHING RETURNING id",
    )
    .bind(new.key)
    .bind(new.request_json)
    .bind(new.samples)
    .bind(&now)
    .fetch_optional(&mut *conn)
    .await?
    .map(|r| r.try_get("id"))
    .transpose()?;
    let evaluation_id = match inserted {
        Some(id) => id,
        None => {
            // A submission is a use: the retention policy counts its days from the last one. Done
            // means with its impacts: one whose impacts were dropped is flown again.
            let existing = sqlx::query(
                "UPDATE evaluations SET used_at = $2 WHERE request_key = $1
                 RETURNING id, CASE WHEN result_json IS NULL OR impacts_pruned_at IS NOT NULL THEN 0 ELSE 1 END AS done",
            )
            .bind(new.key)
            .bind(&now)
            .fetch_one(&mut *conn)
            .await?;
            let id: i64 = existing.try_get("id")?;
            if existing.try_get::<i64, _>("done")? == 1 {
                return Ok(Some(Submitted::Done { evaluation_id: id }));
            }
            if let Some(job) = job_of_evaluation_on(conn, id).await?.filter(|j| j.state.is_active()) {
                return Ok(Some(Submitted::Pending { evaluation_id: id, job }));
            }
            // Its last job failed or was cancelled, or its impacts were dropped: a new job, which
            // needs a slot like any other.
            id
        }
    };
    if !budget.take() {
        return Ok(None);
    }
    let job = insert_job(conn, evaluation_id, new.samples).await?;
    super::batches::insert_batches(conn, job.id, evaluation_id, new.samples, new.batch_samples.unwrap_or(budget.batch_samples)).await?;
    Ok(Some(Submitted::Pending { evaluation_id, job }))
}

/// [`submit_on`] inside a savepoint of the caller's transaction: the evaluation's id, or `None`,
/// with nothing of it written, when it needs a job the queue has no room for. For a submission
/// that may be refused without failing the rest of the transaction (a solution's confirmation).
pub(crate) async fn submit_if_room(
    conn: &mut AnyConnection,
    new: NewEvaluation<'_>,
    budget: &mut QueueBudget,
) -> Result<Option<i64>, sqlx::Error> {
    use sqlx::Acquire;
    let mut savepoint = conn.begin().await?;
    match submit_on(&mut savepoint, new, budget).await? {
        Some(s) => {
            savepoint.commit().await?;
            Ok(Some(s.evaluation_id()))
        }
        None => {
            savepoint.rollback().await?;
            Ok(None)
        }
    }
}

impl Store {
    pub async fn evaluation(&self, id: i64) -> Result<Option<EvaluationRow>, sqlx::Error> {
        sqlx::query(sqlx::AssertSqlSafe(format!("SELECT {} FROM evaluations e WHERE e.id = $1", columns("e"))))
            .bind(id)
            .fetch_optional(&self.pool)
            .await?
            .map(row)
            .transpose()
    }

    pub async fn evaluation_by_key(&self, key: &str) -> Result<Option<EvaluationRow>, sqlx::Error> {
        sqlx::query(sqlx::AssertSqlSafe(format!("SELECT {} FROM evaluations e WHERE e.request_key = $1", columns("e"))))
            .bind(key)
            .fetch_optional(&self.pool)
            .await?
            .map(row)
            .transpose()
    }

    /// Submits an evaluation (insert-or-get, see the module doc); `None` when it needs a job and
    /// the queue already holds `max_queue` (nothing is written then).
    pub async fn submit_evaluation(&self, new: NewEvaluation<'_>, max_queue: i64) -> Result<Option<Submitted>, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let mut budget = QueueBudget::load(self, &mut tx, max_queue).await?;
        let Some(submitted) = submit_on(&mut tx, new, &mut budget).await? else {
            return Ok(None); // dropped: rolled back
        };
        tx.commit().await?;
        Ok(Some(submitted))
    }
}
