//! Cost tables and their versions: an update adds a version; nothing is overwritten.

use serde::Serialize;
use sqlx::Row;

use super::Store;

#[derive(Debug, Clone, Serialize)]
pub struct CostTableRow {
    pub id: i64,
    pub name: String,
    pub version: i64,
    pub table_json: String,
    pub created_at: String,
}

fn row(r: sqlx::sqlite::SqliteRow) -> CostTableRow {
    CostTableRow {
        id: r.get("id"),
        name: r.get("name"),
        version: r.get("version"),
        table_json: r.get("table_json"),
        created_at: r.get("created_at"),
    }
}

impl Store {
    /// A new table with its first version.
    pub async fn create_cost_table(&self, name: &str, table_json: &str) -> Result<CostTableRow, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let id: i64 =
            sqlx::query("INSERT INTO cost_tables (name) VALUES ($1) RETURNING id").bind(name).fetch_one(&mut *tx).await?.get("id");
        sqlx::query("INSERT INTO cost_table_versions (cost_table_id, version, table_json) VALUES ($1, 1, $2)")
            .bind(id)
            .bind(table_json)
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        self.cost_table(id).await?.ok_or(sqlx::Error::RowNotFound)
    }

    /// A new version of table `id`, or `None` when there is no such table.
    pub async fn add_cost_table_version(&self, id: i64, table_json: &str) -> Result<Option<CostTableRow>, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        if sqlx::query("SELECT 1 FROM cost_tables WHERE id = $1").bind(id).fetch_optional(&mut *tx).await?.is_none() {
            return Ok(None);
        }
        sqlx::query(
            "INSERT INTO cost_table_versions (cost_table_id, version, table_json)
             SELECT $1, COALESCE(MAX(version), 0) + 1, $2 FROM cost_table_versions WHERE cost_table_id = $1",
        )
        .bind(id)
        .bind(table_json)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        self.cost_table(id).await
    }

    /// The latest version of table `id`.
    pub async fn cost_table(&self, id: i64) -> Result<Option<CostTableRow>, sqlx::Error> {
        Ok(sqlx::query(
            "SELECT t.id, t.name, v.version, v.table_json, v.created_at FROM cost_tables t
             JOIN cost_table_versions v ON v.cost_table_id = t.id
             WHERE t.id = $1 ORDER BY v.version DESC LIMIT 1",
        )
        .bind(id)
        .fetch_optional(&self.pool)
        .await?
        .map(row))
    }

    /// Every table at its latest version.
    pub async fn cost_tables(&self) -> Result<Vec<CostTableRow>, sqlx::Error> {
        Ok(sqlx::query(
            "SELECT t.id, t.name, v.version, v.table_json, v.created_at FROM cost_tables t
             JOIN cost_table_versions v ON v.cost_table_id = t.id
             WHERE v.version = (SELECT MAX(version) FROM cost_table_versions WHERE cost_table_id = t.id) ORDER BY t.id",
        )
        .fetch_all(&self.pool)
        .await?
        .into_iter()
        .map(row)
        .collect())
    }

    /// Every version of table `id`, oldest first (empty when there is no such table).
    pub async fn cost_table_versions(&self, id: i64) -> Result<Vec<CostTableRow>, sqlx::Error> {
        Ok(sqlx::query(
            "SELECT t.id, t.name, v.version, v.table_json, v.created_at FROM cost_tables t
             JOIN cost_table_versions v ON v.cost_table_id = t.id WHERE t.id = $1 ORDER BY v.version",
        )
        .bind(id)
        .fetch_all(&self.pool)
        .await?
        .into_iter()
        .map(row)
        .collect())
    }
}
