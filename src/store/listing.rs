//! Pages of a resource's ids, by keyset: the ids after (or before) the last one a client saw, so a
//! page never skips or repeats a row when rows are added between pages (an offset would).

use sqlx::Row;

use super::Store;
use super::jobs::JobState;

/// What to list, with its filter.
#[derive(Debug, Clone, Copy)]
pub enum Listing {
    Rockets,
    CostTables,
    Evaluations,
    Surfaces,
    Goals {
        cost_table_id: Option<i64>,
    },
    /// Newest first (the others oldest first, as their lists always were).
    Jobs {
        state: Option<JobState>,
    },
}

impl Listing {
    /// The table listed (also what a page cursor names, see `service::pages`).
    pub fn table(self) -> &'static str {
        match self {
            Listing::Rockets => "rockets",
            Listing::CostTables => "cost_tables",
            Listing::Evaluations => "evaluations",
            Listing::Surfaces => "surfaces",
            Listing::Goals { .. } => "goals",
            Listing::Jobs { .. } => "jobs",
        }
    }

    pub fn newest_first(self) -> bool {
        matches!(self, Listing::Jobs { .. })
    }
}

impl Store {
    /// Up to `limit` ids of `listing` after `after` in its order (from the start without one).
    pub async fn list_ids(&self, listing: Listing, after: Option<i64>, limit: i64) -> Result<Vec<i64>, sqlx::Error> {
        let (op, order) = if listing.newest_first() { ("<", "DESC") } else { (">", "ASC") };
        let filter = match listing {
            Listing::Goals { .. } => "AND ($3 IS NULL OR cost_table_id = $3)",
            Listing::Jobs { .. } => "AND ($3 IS NULL OR state = $3)",
            _ => "AND $3 IS NULL",
        };
        // Every piece of the text is one of the constants above; the values are bound.
        let sql = sqlx::AssertSqlSafe(format!(
            "SELECT id FROM {} WHERE ($1 IS NULL OR id {op} $1) {filter} ORDER BY id {order} LIMIT $2",
            listing.table()
        ));
        let q = sqlx::query(sql).bind(after).bind(limit);
        let q = match listing {
            Listing::Goals { cost_table_id } => q.bind(cost_table_id),
            Listing::Jobs { state } => q.bind(state.map(JobState::as_str)),
            _ => q.bind(None::<i64>),
        };
        q.fetch_all(&self.pool).await?.iter().map(|r| r.try_get("id")).collect()
    }
}
