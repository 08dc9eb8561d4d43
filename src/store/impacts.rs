//! Impacts: one row per sample of an evaluation, written by the batches' commits and read in sample
//! order (whole, or a page at a time for a large result).

use serde::Serialize;
use sqlx::{AnyConnection, Row};

use super::Store;

/// One stored impact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ImpactRow {
    pub sample: i64,
    pub range_m: f64,
    pub drift_m: f64,
    pub time_s: f64,
}

impl Store {
    /// Every stored impact of an evaluation, in sample order.
    pub async fn impacts(&self, evaluation: i64) -> Result<Vec<ImpactRow>, sqlx::Error> {
        self.impacts_after(evaluation, -1, i64::MAX).await
    }

    /// At most `limit` impacts of an evaluation with a sample index above `after`, in sample order:
    /// a page of a keyset scan, so that a large result can be streamed without holding a
    /// connection (or the whole result) for the length of the response.
    pub async fn impacts_after(&self, evaluation: i64, after: i64, limit: i64) -> Result<Vec<ImpactRow>, sqlx::Error> {
        sqlx::query(
            "SELECT sample, range_m, drift_m, time_s FROM impacts WHERE evaluation_id = $1 AND sample > $2 ORDER BY sample LIMIT $3",
        )
        .bind(evaluation)
        .bind(after)
        .bind(limit)
        .fetch_all(&self.pool)
        .await?
        .into_iter()
        .map(impact_row)
        .collect()
    }
}

fn impact_row(r: sqlx::any::AnyRow) -> Result<ImpactRow, sqlx::Error> {
    Ok(ImpactRow {
        sample: r.try_get("sample")?,
        range_m: r.try_get("range_m")?,
        drift_m: r.try_get("drift_m")?,
        time_s: r.try_get("time_s")?,
    })
}

/// Rows per INSERT statement of [`insert_impacts`]: 5 parameters each, well under the parameter
/// limits of SQLite (32 766) and PostgreSQL (65 535).
const IMPACT_ROWS_PER_STATEMENT: usize = 1000;

/// Stores a batch's impacts on `conn` (inside its commit), many rows per statement: one statement
/// per row was a round trip per impact, 72 µs each on PostgreSQL here (a 5000-sample batch took
/// 360 ms to commit), which would have made the database the limit long before the workers
/// (`benches/worker_processes.rs`).
pub(crate) async fn insert_impacts(conn: &mut AnyConnection, evaluation: i64, impacts: &[ImpactRow]) -> Result<(), sqlx::Error> {
    for chunk in impacts.chunks(IMPACT_ROWS_PER_STATEMENT) {
        let rows: Vec<String> = (0..chunk.len())
            .map(|k| {
                let p = 5 * k;
                format!("(${}, ${}, ${}, ${}, ${})", p + 1, p + 2, p + 3, p + 4, p + 5)
            })
            .collect();
        let sql = sqlx::AssertSqlSafe(format!(
            "INSERT INTO impacts (evaluation_id, sample, range_m, drift_m, time_s) VALUES {}",
            rows.join(", ")
        ));
        let mut query = sqlx::query(sql);
        for i in chunk {
            query = query.bind(evaluation).bind(i.sample).bind(i.range_m).bind(i.drift_m).bind(i.time_s);
        }
        query.execute(&mut *conn).await?;
    }
    Ok(())
}

/// Every impact of an evaluation, in sample order, read on `conn`.
pub(crate) async fn impacts_on(conn: &mut AnyConnection, evaluation: i64) -> Result<Vec<ImpactRow>, sqlx::Error> {
    sqlx::query("SELECT sample, range_m, drift_m, time_s FROM impacts WHERE evaluation_id = $1 ORDER BY sample")
        .bind(evaluation)
        .fetch_all(conn)
        .await?
        .into_iter()
        .map(impact_row)
        .collect()
}
