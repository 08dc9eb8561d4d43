//! Evaluations: a request keyed by the hash of its canonical inputs, its impacts as batches commit,
//! and its result when done.

use serde::Serialize;
use sqlx::Row;

use super::Store;

#[derive(Debug, Clone, Serialize)]
pub struct EvaluationRow {
    pub id: i64,
    pub request_key: String,
    pub request_json: String,
    pub samples: i64,
    pub result_json: Option<String>,
    pub created_at: String,
}

/// One stored impact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ImpactRow {
    pub sample: i64,
    pub range_m: f64,
    pub drift_m: f64,
    pub time_s: f64,
}

fn row(r: sqlx::sqlite::SqliteRow) -> EvaluationRow {
    EvaluationRow {
        id: r.get("id"),
        request_key: r.get("request_key"),
        request_json: r.get("request_json"),
        samples: r.get("samples"),
        result_json: r.get("result_json"),
        created_at: r.get("created_at"),
    }
}

impl Store {
    pub async fn evaluation(&self, id: i64) -> Result<Option<EvaluationRow>, sqlx::Error> {
        Ok(sqlx::query("SELECT id, request_key, request_json, samples, result_json, created_at FROM evaluations WHERE id = $1")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?
            .map(row))
    }

    pub async fn evaluation_by_key(&self, key: &str) -> Result<Option<EvaluationRow>, sqlx::Error> {
        Ok(sqlx::query("SELECT id, request_key, request_json, samples, result_json, created_at FROM evaluations WHERE request_key = $1")
            .bind(key)
            .fetch_optional(&self.pool)
            .await?
            .map(row))
    }

    /// A new evaluation and its queued job, in one transaction: `(evaluation id, job id)`.
    pub async fn create_evaluation(&self, key: &str, request_json: &str, samples: i64) -> Result<(i64, i64), sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let evaluation: i64 = sqlx::query("INSERT INTO evaluations (request_key, request_json, samples) VALUES ($1, $2, $3) RETURNING id")
            .bind(key)
            .bind(request_json)
            .bind(samples)
            .fetch_one(&mut *tx)
            .await?
            .get("id");
        let job: i64 = sqlx::query("INSERT INTO jobs (evaluation_id, state, samples_total) VALUES ($1, 'queued', $2) RETURNING id")
            .bind(evaluation)
            .bind(samples)
            .fetch_one(&mut *tx)
            .await?
            .get("id");
        tx.commit().await?;
        Ok((evaluation, job))
    }

    /// Commits a batch of impacts and the job's progress together, if the job still holds its lease
    /// under `owner` and is running; returns whether it did.
    pub async fn commit_batch(
        &self,
        job: i64,
        owner: &str,
        evaluation: i64,
        impacts: &[ImpactRow],
        lease_until_s: f64,
    ) -> Result<bool, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let held = sqlx::query(
            "UPDATE jobs SET samples_done = samples_done + $1, lease_expires_at = $2
             WHERE id = $3 AND state = 'running' AND lease_owner = $4",
        )
        .bind(impacts.len() as i64)
        .bind(lease_until_s)
        .bind(job)
        .bind(owner)
        .execute(&mut *tx)
        .await?
        .rows_affected()
            == 1;
        if !held {
            return Ok(false);
        }
        for i in impacts {
            sqlx::query("INSERT INTO impacts (evaluation_id, sample, range_m, drift_m, time_s) VALUES ($1, $2, $3, $4, $5)")
                .bind(evaluation)
                .bind(i.sample)
                .bind(i.range_m)
                .bind(i.drift_m)
                .bind(i.time_s)
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await?;
        Ok(true)
    }

    /// Every stored impact of an evaluation, in sample order.
    pub async fn impacts(&self, evaluation: i64) -> Result<Vec<ImpactRow>, sqlx::Error> {
        Ok(sqlx::query("SELECT sample, range_m, drift_m, time_s FROM impacts WHERE evaluation_id = $1 ORDER BY sample")
            .bind(evaluation)
            .fetch_all(&self.pool)
            .await?
            .into_iter()
            .map(|r| ImpactRow { sample: r.get("sample"), range_m: r.get("range_m"), drift_m: r.get("drift_m"), time_s: r.get("time_s") })
            .collect())
    }

    /// Stores the result and marks the job done, if it still holds its lease.
    pub async fn finish_evaluation(&self, job: i64, owner: &str, evaluation: i64, result_json: &str) -> Result<bool, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let held = sqlx::query(
            "UPDATE jobs SET state = 'done', lease_owner = NULL, lease_expires_at = NULL,
             finished_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = $1 AND state = 'running' AND lease_owner = $2",
        )
        .bind(job)
        .bind(owner)
        .execute(&mut *tx)
        .await?
        .rows_affected()
            == 1;
        if held {
            sqlx::query("UPDATE evaluations SET result_json = $1 WHERE id = $2")
                .bind(result_json)
                .bind(evaluation)
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await?;
        Ok(held)
    }
}
