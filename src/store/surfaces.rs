//! Dispersion surfaces and the evaluations behind them.

use sqlx::Row;

use crate::dispersion::surface::RunRole;
use crate::error::ValidationError;

use super::Store;
use super::evaluations::{NewEvaluation, QueueBudget, Submitted, submit_on};

#[derive(Debug, Clone)]
pub struct SurfaceRow {
    pub id: i64,
    pub request_json: String,
    pub result_json: Option<String>,
    /// A linear surface's derivatives and check, until it is fitted.
    pub linear_json: Option<String>,
    pub created_at: String,
}

/// One run of a surface with its evaluation's result, when there is one.
#[derive(Debug, Clone)]
pub struct SurfaceRunRow {
    pub role: RunRole,
    pub evaluation_id: i64,
    pub result_json: Option<String>,
}

pub(super) fn row(r: sqlx::any::AnyRow) -> Result<SurfaceRow, sqlx::Error> {
    Ok(SurfaceRow {
        id: r.try_get("id")?,
        request_json: r.try_get("request_json")?,
        result_json: r.try_get("result_json")?,
        linear_json: r.try_get("linear_json")?,
        created_at: r.try_get("created_at")?,
    })
}

impl Store {
    pub async fn surface_by_key(&self, key: &str) -> Result<Option<SurfaceRow>, sqlx::Error> {
        sqlx::query("SELECT id, request_json, result_json, linear_json, created_at FROM surfaces WHERE request_key = $1")
            .bind(key)
            .fetch_optional(&self.pool)
            .await?
            .map(row)
            .transpose()
    }

    pub async fn surface(&self, id: i64) -> Result<Option<SurfaceRow>, sqlx::Error> {
        sqlx::query("SELECT id, request_json, result_json, linear_json, created_at FROM surfaces WHERE id = $1")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?
            .map(row)
            .transpose()
    }

    /// The surfaces that have no fit stored yet, oldest first.
    pub async fn unfitted_surfaces(&self) -> Result<Vec<i64>, sqlx::Error> {
        sqlx::query("SELECT id FROM surfaces WHERE result_json IS NULL ORDER BY id")
            .fetch_all(&self.pool)
            .await?
            .into_iter()
            .map(|r| r.try_get("id"))
            .collect()
    }

    /// Insert-or-get of a surface with its runs `(role, evaluation)`, in one transaction: the surface
    /// row is inserted with `ON CONFLICT DO NOTHING` (an existing one is returned as it is), each
    /// run's evaluation is submitted (insert-or-get), and the queue limit is checked for all the jobs
    /// this needs together. `None` when they do not fit in the queue (nothing is written then).
    pub async fn ensure_surface(
        &self,
        key: &str,
        request_json: &str,
        linear_json: Option<&str>,
        runs: &[(RunRole, NewEvaluation<'_>)],
        max_queue: i64,
    ) -> Result<Option<i64>, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let inserted: Option<i64> = sqlx::query(
            "INSERT INTO surfaces (request_key, request_json, linear_json) VALUES ($1, $2, $3) ON CONFLICT (request_key) DO NOTHING RETURNING id",
        )
        .bind(key)
        .bind(request_json)
        .bind(linear_json)
        .fetch_optional(&mut *tx)
        .await?
        .map(|r| r.try_get("id"))
        .transpose()?;
        let Some(id) = inserted else {
            let id: i64 =
                sqlx::query("SELECT id FROM surfaces WHERE request_key = $1").bind(key).fetch_one(&mut *tx).await?.try_get("id")?;
            tx.commit().await?;
            return Ok(Some(id));
        };
        let mut budget = QueueBudget::load(self, &mut tx, max_queue).await?;
        for (role, new) in runs {
            let Some(submitted) = submit_on(&mut tx, *new, &mut budget).await? else {
                return Ok(None); // dropped: rolled back
            };
            sqlx::query("INSERT INTO surface_runs (surface_id, role, evaluation_id) VALUES ($1, $2, $3)")
                .bind(id)
                .bind(role.to_string())
                .bind(Submitted::evaluation_id(&submitted))
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await?;
        Ok(Some(id))
    }

    /// The runs of a surface with their results, by role, in one query.
    pub async fn surface_runs(&self, id: i64) -> Result<Vec<SurfaceRunRow>, sqlx::Error> {
        sqlx::query(
            "SELECT r.role, r.evaluation_id, e.result_json FROM surface_runs r JOIN evaluations e ON e.id = r.evaluation_id
             WHERE r.surface_id = $1 ORDER BY r.role",
        )
        .bind(id)
        .fetch_all(&self.pool)
        .await?
        .into_iter()
        .map(|r| {
            Ok(SurfaceRunRow {
                role: r.try_get::<String, _>("role")?.parse().map_err(|e: ValidationError| sqlx::Error::Decode(e.to_string().into()))?,
                evaluation_id: r.try_get("evaluation_id")?,
                result_json: r.try_get("result_json")?,
            })
        })
        .collect()
    }

    /// Extends a surface's run: submits `new` (insert-or-get, a run of the same request with more
    /// rockets) and puts it in the place of evaluation `old` under `role`, in one transaction. The
    /// swap is conditional on `old` still being the role's run, so a second reader doing the same
    /// changes nothing. The queue limit does not apply: the surface was admitted with its runs,
    /// and this is one of them continued (refusing it would leave the surface unfinishable).
    /// Whether the new run still has to be flown (false when it is done already, a cached run).
    pub async fn extend_surface_run(&self, id: i64, role: &RunRole, old: i64, new: NewEvaluation<'_>) -> Result<bool, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let mut budget = QueueBudget::load(self, &mut tx, i64::MAX).await?;
        let submitted = submit_on(&mut tx, new, &mut budget).await?.expect("an unlimited budget admits every job");
        let pending = !matches!(submitted, Submitted::Done { .. });
        sqlx::query("UPDATE surface_runs SET evaluation_id = $1 WHERE surface_id = $2 AND role = $3 AND evaluation_id = $4")
            .bind(Submitted::evaluation_id(&submitted))
            .bind(id)
            .bind(role.to_string())
            .bind(old)
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(pending)
    }

    /// Stores a surface's fit, once: a fit is a pure function of the runs, so when two readers fit
    /// the same surface at once the first write stands and the second changes nothing.
    pub async fn set_surface_result(&self, id: i64, result_json: &str) -> Result<(), sqlx::Error> {
        sqlx::query("UPDATE surfaces SET result_json = $1 WHERE id = $2 AND result_json IS NULL")
            .bind(result_json)
            .bind(id)
            .execute(&self.pool)
            .await?;
        Ok(())
    }
}
