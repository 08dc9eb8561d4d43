//! Dispersion surfaces and the evaluations behind them.

use sqlx::Row;

use super::Store;

#[derive(Debug, Clone)]
pub struct SurfaceRow {
    pub id: i64,
    pub request_json: String,
    pub result_json: Option<String>,
    pub created_at: String,
}

fn row(r: sqlx::sqlite::SqliteRow) -> SurfaceRow {
    SurfaceRow { id: r.get("id"), request_json: r.get("request_json"), result_json: r.get("result_json"), created_at: r.get("created_at") }
}

impl Store {
    pub async fn surface_by_key(&self, key: &str) -> Result<Option<SurfaceRow>, sqlx::Error> {
        Ok(sqlx::query("SELECT id, request_json, result_json, created_at FROM surfaces WHERE request_key = $1")
            .bind(key)
            .fetch_optional(&self.pool)
            .await?
            .map(row))
    }

    pub async fn surface(&self, id: i64) -> Result<Option<SurfaceRow>, sqlx::Error> {
        Ok(sqlx::query("SELECT id, request_json, result_json, created_at FROM surfaces WHERE id = $1")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?
            .map(row))
    }

    /// A new surface with its runs `(role, evaluation id)`, in one transaction.
    pub async fn create_surface(&self, key: &str, request_json: &str, runs: &[(String, i64)]) -> Result<i64, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let id: i64 = sqlx::query("INSERT INTO surfaces (request_key, request_json) VALUES ($1, $2) RETURNING id")
            .bind(key)
            .bind(request_json)
            .fetch_one(&mut *tx)
            .await?
            .get("id");
        for (role, evaluation) in runs {
            sqlx::query("INSERT INTO surface_runs (surface_id, role, evaluation_id) VALUES ($1, $2, $3)")
                .bind(id)
                .bind(role)
                .bind(evaluation)
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await?;
        Ok(id)
    }

    /// The runs of a surface, `(role, evaluation id)`, by role.
    pub async fn surface_runs(&self, id: i64) -> Result<Vec<(String, i64)>, sqlx::Error> {
        Ok(sqlx::query("SELECT role, evaluation_id FROM surface_runs WHERE surface_id = $1 ORDER BY role")
            .bind(id)
            .fetch_all(&self.pool)
            .await?
            .into_iter()
            .map(|r| (r.get("role"), r.get("evaluation_id")))
            .collect())
    }

    pub async fn set_surface_result(&self, id: i64, result_json: &str) -> Result<(), sqlx::Error> {
        sqlx::query("UPDATE surfaces SET result_json = $1 WHERE id = $2").bind(result_json).bind(id).execute(&self.pool).await?;
        Ok(())
    }
}
