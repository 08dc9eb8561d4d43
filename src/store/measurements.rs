//! Measurement sets and their versions: an update adds a version; nothing is overwritten.

use sqlx::Row;

use super::Store;

#[derive(Debug, Clone)]
pub struct MeasurementSetRow {
    pub id: i64,
    pub name: String,
    pub rocket_id: i64,
    pub version: i64,
    pub data_json: String,
    pub created_at: String,
}

pub(super) fn row(r: sqlx::any::AnyRow) -> MeasurementSetRow {
    MeasurementSetRow {
        id: r.get("id"),
        name: r.get("name"),
        rocket_id: r.get("rocket_id"),
        version: r.get("version"),
        data_json: r.get("data_json"),
        created_at: r.get("created_at"),
    }
}

pub(super) const SELECT: &str = "SELECT m.id, m.name, m.rocket_id, v.version, v.data_json, v.created_at FROM measurement_sets m
     JOIN measurement_set_versions v ON v.measurement_set_id = m.id";

/// What [`Store::add_measurement_set_version`] did.
#[derive(Debug)]
pub enum SetVersionWrite {
    NoSet,
    /// `If-Match` named other versions than the latest, which is this.
    Stale(MeasurementSetRow),
    /// The data are the latest version's already: nothing was written.
    Unchanged(MeasurementSetRow),
    Written(MeasurementSetRow),
}

impl Store {
    /// A new set with its first version, in one transaction.
    pub async fn create_measurement_set(&self, name: &str, rocket_id: i64, data_json: &str) -> Result<MeasurementSetRow, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let id: i64 = sqlx::query("INSERT INTO measurement_sets (name, rocket_id) VALUES ($1, $2) RETURNING id")
            .bind(name)
            .bind(rocket_id)
            .fetch_one(&mut *tx)
            .await?
            .try_get("id")?;
        let created_at: String = sqlx::query(
            "INSERT INTO measurement_set_versions (measurement_set_id, version, data_json) VALUES ($1, 1, $2) RETURNING created_at",
        )
        .bind(id)
        .bind(data_json)
        .fetch_one(&mut *tx)
        .await?
        .try_get("created_at")?;
        tx.commit().await?;
        Ok(MeasurementSetRow { id, name: name.to_string(), rocket_id, version: 1, data_json: data_json.to_string(), created_at })
    }

    /// A new version of set `id`: the check against `If-Match` and the write are one transaction.
    pub async fn add_measurement_set_version(
        &self,
        id: i64,
        data_json: &str,
        if_match: Option<&[i64]>,
    ) -> Result<SetVersionWrite, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let latest = sqlx::query(sqlx::AssertSqlSafe(format!("{SELECT} WHERE m.id = $1 ORDER BY v.version DESC LIMIT 1")))
            .bind(id)
            .fetch_optional(&mut *tx)
            .await?
            .map(row);
        let Some(latest) = latest else { return Ok(SetVersionWrite::NoSet) };
        if if_match.is_some_and(|versions| !versions.contains(&latest.version)) {
            return Ok(SetVersionWrite::Stale(latest));
        }
        if latest.data_json == data_json {
            return Ok(SetVersionWrite::Unchanged(latest));
        }
        let written = sqlx::query(
            "INSERT INTO measurement_set_versions (measurement_set_id, version, data_json)
             SELECT $1, COALESCE(MAX(version), 0) + 1, $2 FROM measurement_set_versions WHERE measurement_set_id = $1
             RETURNING version, created_at",
        )
        .bind(id)
        .bind(data_json)
        .fetch_one(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(SetVersionWrite::Written(MeasurementSetRow {
            version: written.try_get("version")?,
            created_at: written.try_get("created_at")?,
            data_json: data_json.to_string(),
            ..latest
        }))
    }

    /// Version `version` of set `id`, or its latest.
    pub async fn measurement_set(&self, id: i64, version: Option<i64>) -> Result<Option<MeasurementSetRow>, sqlx::Error> {
        let q = match version {
            Some(v) => sqlx::query(sqlx::AssertSqlSafe(format!("{SELECT} WHERE m.id = $1 AND v.version = $2"))).bind(id).bind(v),
            None => sqlx::query(sqlx::AssertSqlSafe(format!("{SELECT} WHERE m.id = $1 ORDER BY v.version DESC LIMIT 1"))).bind(id),
        };
        Ok(q.fetch_optional(&self.pool).await?.map(row))
    }

    /// Every version of set `id`, oldest first (empty when there is no such set).
    pub async fn measurement_set_versions(&self, id: i64) -> Result<Vec<MeasurementSetRow>, sqlx::Error> {
        Ok(sqlx::query(sqlx::AssertSqlSafe(format!("{SELECT} WHERE m.id = $1 ORDER BY v.version")))
            .bind(id)
            .fetch_all(&self.pool)
            .await?
            .into_iter()
            .map(row)
            .collect())
    }
}
