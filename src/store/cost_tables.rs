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

pub(super) fn row(r: sqlx::any::AnyRow) -> CostTableRow {
    CostTableRow {
        id: r.get("id"),
        name: r.get("name"),
        version: r.get("version"),
        table_json: r.get("table_json"),
        created_at: r.get("created_at"),
    }
}

/// What [`Store::add_cost_table_version`] did.
#[derive(Debug)]
pub enum VersionWrite {
    /// There is no such table.
    NoTable,
    /// `If-Match` named other versions than the latest, which is this.
    Stale(CostTableRow),
    /// The table is the latest version's already: nothing was written.
    Unchanged(CostTableRow),
    /// The new version, with the duties to solve the table's goals again.
    Written(CostTableRow),
}

impl Store {
    /// A new table with its first version.
    pub async fn create_cost_table(&self, name: &str, table_json: &str) -> Result<CostTableRow, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let id: i64 =
            sqlx::query("INSERT INTO cost_tables (name) VALUES ($1) RETURNING id").bind(name).fetch_one(&mut *tx).await?.try_get("id")?;
        let created_at: String =
            sqlx::query("INSERT INTO cost_table_versions (cost_table_id, version, table_json) VALUES ($1, 1, $2) RETURNING created_at")
                .bind(id)
                .bind(table_json)
                .fetch_one(&mut *tx)
                .await?
                .try_get("created_at")?;
        tx.commit().await?;
        Ok(CostTableRow { id, name: name.to_string(), version: 1, table_json: table_json.to_string(), created_at })
    }

    /// A new version of table `id`, as it was written (not "the latest", which a concurrent update
    /// may already have passed), or `None` when there is no such table. In the same transaction every
    /// goal on the table gets the duty to be solved again (see `goal_duties`): the version and the
    /// duty commit together, so a crash after the commit is repaired by the next start.
    pub async fn add_cost_table_version(&self, id: i64, table_json: &str, if_match: Option<&[i64]>) -> Result<VersionWrite, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        // The check and the write are one write transaction: two editors holding the same version
        // cannot both pass it.
        let latest = sqlx::query(
            "SELECT t.id, t.name, v.version, v.table_json, v.created_at FROM cost_tables t
             JOIN cost_table_versions v ON v.cost_table_id = t.id
             WHERE t.id = $1 ORDER BY v.version DESC LIMIT 1",
        )
        .bind(id)
        .fetch_optional(&mut *tx)
        .await?
        .map(row);
        let Some(latest) = latest else { return Ok(VersionWrite::NoTable) };
        if if_match.is_some_and(|versions| !versions.contains(&latest.version)) {
            return Ok(VersionWrite::Stale(latest));
        }
        if latest.table_json == table_json {
            return Ok(VersionWrite::Unchanged(latest));
        }
        let name = latest.name;
        let written = sqlx::query(
            "INSERT INTO cost_table_versions (cost_table_id, version, table_json)
             SELECT $1, COALESCE(MAX(version), 0) + 1, $2 FROM cost_table_versions WHERE cost_table_id = $1
             RETURNING version, table_json, created_at",
        )
        .bind(id)
        .bind(table_json)
        .fetch_one(&mut *tx)
        .await?;
        sqlx::query(
            "INSERT INTO goal_duties (goal_id, reason) SELECT id, 'cost_table_changed' FROM goals WHERE cost_table_id = $1
             ON CONFLICT (goal_id) DO UPDATE SET seq = goal_duties.seq + 1",
        )
        .bind(id)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(VersionWrite::Written(CostTableRow {
            id,
            name,
            version: written.try_get("version")?,
            table_json: written.try_get("table_json")?,
            created_at: written.try_get("created_at")?,
        }))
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
