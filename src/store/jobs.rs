//! The durable job queue: a job is a row (queued → running → done / failed / cancelled) with its
//! progress, attempts and a lease. Workers claim atomically; a lease that expires (a killed process)
//! makes the job claimable again, and it resumes from the batches already committed.

use serde::Serialize;
use sqlx::Row;

use super::Store;

#[derive(Debug, Clone, Serialize)]
pub struct JobRow {
    pub id: i64,
    pub evaluation_id: i64,
    pub state: String,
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

fn row(r: sqlx::sqlite::SqliteRow) -> JobRow {
    JobRow {
        id: r.get("id"),
        evaluation_id: r.get("evaluation_id"),
        state: r.get("state"),
        samples_total: r.get("samples_total"),
        samples_done: r.get("samples_done"),
        attempts: r.get("attempts"),
        error: r.get("error"),
        created_at: r.get("created_at"),
        started_at: r.get("started_at"),
        finished_at: r.get("finished_at"),
        started_at_s: r.get("started_at_s"),
    }
}

impl Store {
    /// Claims the oldest claimable job for `owner` until `lease_until_s`: a queued one, or a running
    /// one whose lease expired before `now_s`. One statement, so two workers never claim the same job.
    pub async fn claim_job(&self, owner: &str, now_s: f64, lease_until_s: f64) -> Result<Option<JobRow>, sqlx::Error> {
        Ok(sqlx::query(
            "UPDATE jobs SET state = 'running', attempts = attempts + 1, lease_owner = $1, lease_expires_at = $2,
             started_at = COALESCE(started_at, strftime('%Y-%m-%dT%H:%M:%fZ', 'now')), started_at_s = COALESCE(started_at_s, $3)
             WHERE id = (SELECT id FROM jobs WHERE state = 'queued' OR (state = 'running' AND lease_expires_at < $3) ORDER BY id LIMIT 1)
             RETURNING id, evaluation_id, state, samples_total, samples_done, attempts, error, created_at, started_at, finished_at, started_at_s",
        )
        .bind(owner)
        .bind(lease_until_s)
        .bind(now_s)
        .fetch_optional(&self.pool)
        .await?
        .map(row))
    }

    /// Gives a job back to the queue (a worker shutting down), keeping its committed batches.
    pub async fn release_job(&self, id: i64, owner: &str) -> Result<(), sqlx::Error> {
        sqlx::query("UPDATE jobs SET state = 'queued', lease_owner = NULL, lease_expires_at = NULL WHERE id = $1 AND lease_owner = $2 AND state = 'running'")
            .bind(id)
            .bind(owner)
            .execute(&self.pool)
            .await?;
        Ok(())
    }

    pub async fn fail_job(&self, id: i64, error: &str) -> Result<(), sqlx::Error> {
        sqlx::query(
            "UPDATE jobs SET state = 'failed', error = $1, lease_owner = NULL, lease_expires_at = NULL,
             finished_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = $2 AND state IN ('queued', 'running')",
        )
        .bind(error)
        .bind(id)
        .execute(&self.pool)
        .await?;
        Ok(())
    }

    /// Cancels a queued or running job; returns the job as it is afterwards, `None` if unknown.
    pub async fn cancel_job(&self, id: i64) -> Result<Option<JobRow>, sqlx::Error> {
        sqlx::query(
            "UPDATE jobs SET state = 'cancelled', lease_owner = NULL, lease_expires_at = NULL,
             finished_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = $1 AND state IN ('queued', 'running')",
        )
        .bind(id)
        .execute(&self.pool)
        .await?;
        self.job(id).await
    }

    pub async fn job(&self, id: i64) -> Result<Option<JobRow>, sqlx::Error> {
        Ok(sqlx::query(
            "SELECT id, evaluation_id, state, samples_total, samples_done, attempts, error, created_at, started_at, finished_at, started_at_s FROM jobs WHERE id = $1",
        )
        .bind(id)
        .fetch_optional(&self.pool)
        .await?
        .map(row))
    }

    /// The newest job of an evaluation.
    pub async fn job_of_evaluation(&self, evaluation: i64) -> Result<Option<JobRow>, sqlx::Error> {
        Ok(sqlx::query(
            "SELECT id, evaluation_id, state, samples_total, samples_done, attempts, error, created_at, started_at, finished_at, started_at_s
             FROM jobs WHERE evaluation_id = $1 ORDER BY id DESC LIMIT 1",
        )
        .bind(evaluation)
        .fetch_optional(&self.pool)
        .await?
        .map(row))
    }

    pub async fn jobs(&self, limit: i64) -> Result<Vec<JobRow>, sqlx::Error> {
        Ok(sqlx::query(
            "SELECT id, evaluation_id, state, samples_total, samples_done, attempts, error, created_at, started_at, finished_at, started_at_s
             FROM jobs ORDER BY id DESC LIMIT $1",
        )
        .bind(limit)
        .fetch_all(&self.pool)
        .await?
        .into_iter()
        .map(row)
        .collect())
    }

    /// Jobs waiting or running.
    pub async fn queue_depth(&self) -> Result<i64, sqlx::Error> {
        Ok(sqlx::query("SELECT COUNT(*) AS n FROM jobs WHERE state IN ('queued', 'running')").fetch_one(&self.pool).await?.get("n"))
    }

    /// A new job for an evaluation whose last job failed or was cancelled.
    pub async fn requeue_evaluation(&self, evaluation: i64, samples: i64) -> Result<i64, sqlx::Error> {
        Ok(sqlx::query("INSERT INTO jobs (evaluation_id, state, samples_total, samples_done) VALUES ($1, 'queued', $2, (SELECT COUNT(*) FROM impacts WHERE evaluation_id = $1)) RETURNING id")
            .bind(evaluation)
            .bind(samples)
            .fetch_one(&self.pool)
            .await?
            .get("id"))
    }
}
