//! Cost tables and their versions: stored, read, and changed. A new version commits with its goals'
//! duty to be solved again; the duty pass solves them (planning/goals.rs), so nothing here calls the
//! solver.

use super::Planner;
use super::error::{PlanningError, PlanningResult};
use super::records::{CostTableRecord, encode};
use crate::cost::CostTable;
use crate::error::ValidationError;
use crate::store::cost_tables::VersionWrite;

impl Planner {
    pub async fn create_cost_table(&self, name: &str, table: &CostTable) -> PlanningResult<CostTableRecord> {
        let name = name.trim();
        if name.is_empty() {
            return Err(ValidationError::new("name", "must not be empty").into());
        }
        let text = check_table(table)?;
        CostTableRecord::decode(self.store.create_cost_table(name, &text).await?)
    }

    /// A new version of a cost table, committed with every goal on it given the duty to be solved
    /// again: the version this call wrote and those goals' ids. The duty pass re-solves them (it is
    /// woken here); a client that wants the answer waits for the goal's solution to carry the
    /// version. The same table again writes nothing and gives no goals.
    pub async fn update_cost_table(
        &self,
        id: i64,
        table: &CostTable,
        if_match: Option<&[i64]>,
    ) -> PlanningResult<(CostTableRecord, Vec<i64>)> {
        let text = check_table(table)?;
        let row = match self.store.add_cost_table_version(id, &text, if_match).await? {
            VersionWrite::NoTable => return Err(PlanningError::NotFound(format!("no cost table {id}"))),
            VersionWrite::Stale(latest) => return Err(PlanningError::Stale { current_version: latest.version }),
            // The same table again: no version, no re-solve (a retried PUT is harmless).
            VersionWrite::Unchanged(latest) => return Ok((CostTableRecord::decode(latest)?, Vec::new())),
            VersionWrite::Written(row) => row,
        };
        let written = CostTableRecord::decode(row)?;
        self.duties_added.notify_one();
        let goals = self.store.goals_of_cost_table(id).await?.into_iter().map(|g| g.id).collect();
        Ok((written, goals))
    }

    pub async fn cost_table(&self, id: i64) -> PlanningResult<CostTableRecord> {
        let row = self.store.cost_table(id).await?.ok_or_else(|| PlanningError::NotFound(format!("no cost table {id}")))?;
        CostTableRecord::decode(row)
    }

    /// Every version of a cost table, oldest first.
    pub async fn cost_table_versions(&self, id: i64) -> PlanningResult<Vec<CostTableRecord>> {
        let rows = self.store.cost_table_versions(id).await?;
        if rows.is_empty() {
            return Err(PlanningError::NotFound(format!("no cost table {id}")));
        }
        rows.into_iter().map(CostTableRecord::decode).collect()
    }
}

/// A valid table as the store keeps it; its fields named as in a request body (`table.…`).
fn check_table(t: &CostTable) -> PlanningResult<String> {
    t.validate().map_err(|e| ValidationError::new(format!("table.{}", e.field), e.rule))?;
    encode(t)
}
