//! The durable job queue: a job is a row (queued → running → done / failed / cancelled) with its
//! progress and attempts, and its work is a set of batches (`batches`) that workers claim, each under
//! its own lease; a lease that expires (a killed process) makes that batch claimable again.
//!
//! Jobs are created only inside a submission's transaction ([`insert_job`]), after the queue limit
//! was checked in that same transaction ([`queue_depth`]), so the limit holds under any number of
//! concurrent submissions.

use std::fmt;
use std::str::FromStr;

use serde::Serialize;
use sqlx::{AnyConnection, Row};

use super::Store;

/// Where a job stands. The strings are the `jobs.state` column's (and the API's).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JobState {
    Queued,
    Running,
    Done,
    Failed,
    Cancelled,
}

impl JobState {
    pub fn as_str(self) -> &'static str {
        match self {
            JobState::Queued => "queued",
            JobState::Running => "running",
            JobState::Done => "done",
            JobState::Failed => "failed",
            JobState::Cancelled => "cancelled",
        }
    }

    /// Queued or running: the job still counts against the queue limit.
    pub fn is_active(self) -> bool {
        matches!(self, JobState::Queued | JobState::Running)
    }
}

impl fmt::Display for JobState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for JobState {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        [JobState::Queued, JobState::Running, JobState::Done, JobState::Failed, JobState::Cancelled]
            .into_iter()
            .find(|j| j.as_str() == s)
            .ok_or_else(|| format!("unknown job state {s:?}"))
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct JobRow {
    pub id: i64,
    pub evaluation_id: i64,
    pub state: JobState,
    pub samples_total: i64,
    pub samples_done: i64,
    pub attempts: i64,
    pub error: Option<String>,
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
    /// When the job first started, Unix seconds (for the estimate of the time left).
    #[serde(skip)]
    pub started_at_s: Option<f64>,
}

pub(super) const COLUMNS: &str =
    "id, evaluation_id, state, samples_total, samples_done, attempts, error, created_at, started_at, finished_at, started_at_s";

pub(super) fn row(r: sqlx::any::AnyRow) -> Result<JobRow, sqlx::Error> {
    row_prefixed(&r, "")
}

/// A job from columns named `prefix` + its column names.
pub(super) fn row_prefixed(r: &sqlx::any::AnyRow, prefix: &str) -> Result<JobRow, sqlx::Error> {
    let c = |name: &str| format!("{prefix}{name}");
    let state: String = r.try_get(c("state").as_str())?;
    Ok(JobRow {
        id: r.try_get(c("id").as_str())?,
        evaluation_id: r.try_get(c("evaluation_id").as_str())?,
        state: state.parse().map_err(|e: String| sqlx::Error::Decode(e.into()))?,
        samples_total: r.try_get(c("samples_total").as_str())?,
        samples_done: r.try_get(c("samples_done").as_str())?,
        attempts: r.try_get(c("attempts").as_str())?,
        error: r.try_get(c("error").as_str())?,
        created_at: r.try_get(c("created_at").as_str())?,
        started_at: r.try_get(c("started_at").as_str())?,
        finished_at: r.try_get(c("finished_at").as_str())?,
        started_at_s: r.try_get(c("started_at_s").as_str())?,
    })
}

/// Jobs waiting or running, read on `conn` (inside a submission's transaction).
pub(crate) async fn queue_depth(conn: &mut AnyConnection) -> Result<i64, sqlx::Error> {
    sqlx::query("SELECT COUNT(*) AS n FROM jobs WHERE state IN ('queued', 'running')").fetch_one(conn).await?.try_get("n")
}

/// A queued job for `evaluation` that starts from the impacts already stored (none for a new one);
/// its batches are the caller's to write (`batches::insert_batches`), in the same transaction.
pub(crate) async fn insert_job(conn: &mut AnyConnection, evaluation: i64, samples: i64) -> Result<JobRow, sqlx::Error> {
    let sql = sqlx::AssertSqlSafe(format!(
        "INSERT INTO jobs (evaluation_id, state, samples_total, samples_done)
         VALUES ($1, 'queued', $2, {}) RETURNING {COLUMNS}",
        super::impacts::STORED_COUNT_OF_1
    ));
    row(sqlx::query(sql).bind(evaluation).bind(samples).fetch_one(conn).await?)
}

/// [`Store::fail_job`] on `conn`.
pub(crate) async fn fail_on(conn: &mut AnyConnection, id: i64, error: &str) -> Result<(), sqlx::Error> {
    drop_open_batches(conn, id).await?;
    sqlx::query("UPDATE jobs SET state = 'failed', error = $1, finished_at = $3 WHERE id = $2 AND state IN ('queued', 'running')")
        .bind(error)
        .bind(id)
        .bind(super::now_iso())
        .execute(&mut *conn)
        .await?;
    Ok(())
}

/// Deletes the open batches of a job that is ending without them (failed, cancelled: the caller
/// ends it next, in the same transaction): nobody will fly them, and every claim would scan them. A
/// resubmission lays new ones over what is missing. Run before the job's row is updated, so that
/// it locks the batch rows before the job's, in the order a batch's commit does: the other order
/// deadlocked against a commit on PostgreSQL (40P01, seen in `tests/api/openapi.rs`'s cancel).
async fn drop_open_batches(conn: &mut AnyConnection, job: i64) -> Result<(), sqlx::Error> {
    sqlx::query(
        "DELETE FROM job_batches WHERE job_id = $1 AND committed_at IS NULL
           AND EXISTS (SELECT 1 FROM jobs WHERE id = $1 AND state IN ('queued', 'running'))",
    )
    .bind(job)
    .execute(conn)
    .await?;
    Ok(())
}

/// The newest job of an evaluation, read on `conn`.
pub(crate) async fn job_of_evaluation_on(conn: &mut AnyConnection, evaluation: i64) -> Result<Option<JobRow>, sqlx::Error> {
    let sql = sqlx::AssertSqlSafe(format!("SELECT {COLUMNS} FROM jobs WHERE evaluation_id = $1 ORDER BY id DESC LIMIT 1"));
    sqlx::query(sql).bind(evaluation).fetch_optional(conn).await?.map(row).transpose()
}

impl Store {
    /// Marks a queued or running job failed with `error`, its open batches deleted with it.
    pub async fn fail_job(&self, id: i64, error: &str) -> Result<(), sqlx::Error> {
        let mut tx = self.begin_rows().await?;
        fail_on(&mut tx, id, error).await?;
        tx.commit().await
    }

    /// Cancels a queued or running job: the job as it is afterwards and whether this call cancelled
    /// it; `None` if unknown.
    pub async fn cancel_job(&self, id: i64) -> Result<Option<(JobRow, bool)>, sqlx::Error> {
        let sql = sqlx::AssertSqlSafe(format!(
            "UPDATE jobs SET state = 'cancelled', finished_at = $2 WHERE id = $1 AND state IN ('queued', 'running') RETURNING {COLUMNS}"
        ));
        let mut tx = self.begin_rows().await?;
        drop_open_batches(&mut tx, id).await?;
        let cancelled = sqlx::query(sql).bind(id).bind(super::now_iso()).fetch_optional(&mut *tx).await?.map(row).transpose()?;
        tx.commit().await?;
        match cancelled {
            Some(c) => Ok(Some((c, true))),
            None => Ok(self.job(id).await?.map(|j| (j, false))),
        }
    }

    pub async fn job(&self, id: i64) -> Result<Option<JobRow>, sqlx::Error> {
        let sql = sqlx::AssertSqlSafe(format!("SELECT {COLUMNS} FROM jobs WHERE id = $1"));
        sqlx::query(sql).bind(id).fetch_optional(&self.pool).await?.map(row).transpose()
    }

    /// The newest job of an evaluation.
    pub async fn job_of_evaluation(&self, evaluation: i64) -> Result<Option<JobRow>, sqlx::Error> {
        let mut conn = self.pool.acquire().await?;
        job_of_evaluation_on(&mut conn, evaluation).await
    }

    /// Jobs waiting or running.
    pub async fn queue_depth(&self) -> Result<i64, sqlx::Error> {
        let mut conn = self.pool.acquire().await?;
        queue_depth(&mut conn).await
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_round_trip_through_their_column_strings() {
        for s in [JobState::Queued, JobState::Running, JobState::Done, JobState::Failed, JobState::Cancelled] {
            assert_eq!(s.as_str().parse::<JobState>(), Ok(s));
            assert_eq!(serde_json::to_value(s).unwrap(), s.as_str());
        }
        assert!("paused".parse::<JobState>().is_err());
    }
}
