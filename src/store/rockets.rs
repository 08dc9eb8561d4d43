//! Rocket designs, stored once per distinct document (keyed by its hash).

use serde::Serialize;
use sqlx::Row;

use super::Store;

#[derive(Debug, Clone, Serialize)]
pub struct RocketRow {
    pub id: i64,
    pub name: String,
    pub design_json: String,
    pub created_at: String,
}

pub(super) fn row(r: sqlx::any::AnyRow) -> RocketRow {
    RocketRow { id: r.get("id"), name: r.get("name"), design_json: r.get("design_json"), created_at: r.get("created_at") }
}

impl Store {
    /// Stores a design (or finds the same one stored before) and returns its id.
    pub async fn insert_rocket(&self, name: &str, design_json: &str, design_hash: &str) -> Result<i64, sqlx::Error> {
        let r = sqlx::query(
            "INSERT INTO rockets (name, design_json, design_hash) VALUES ($1, $2, $3)
             ON CONFLICT (design_hash) DO UPDATE SET design_hash = excluded.design_hash RETURNING id",
        )
        .bind(name)
        .bind(design_json)
        .bind(design_hash)
        .fetch_one(&self.pool)
        .await?;
        Ok(r.get("id"))
    }

    pub async fn rocket(&self, id: i64) -> Result<Option<RocketRow>, sqlx::Error> {
        Ok(sqlx::query("SELECT id, name, design_json, created_at FROM rockets WHERE id = $1")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?
            .map(row))
    }
}
