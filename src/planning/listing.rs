//! Pages of every resource list, each read in one query (see [`crate::store::listing`]).

use super::Planner;
use super::error::PlanningResult;
use super::records::{CostTableRecord, EvaluationRecord, GoalRecord, RocketRecord, SolutionRecord, SurfaceRecord};
use crate::store::jobs::{JobRow, JobState};
pub use crate::store::listing::Listing;
use crate::store::listing::PageAt;

/// Most items a page may hold, and the number a page holds unless asked.
pub const MAX_PAGE: usize = 100;
pub const DEFAULT_PAGE: usize = 50;

/// One page of a list, and the id to continue after when there are more.
#[derive(Debug, Clone, PartialEq)]
pub struct ItemPage<T> {
    pub items: Vec<T>,
    pub next_after: Option<i64>,
}

impl<T> ItemPage<T> {
    /// The page of `rows`, read with one more than `limit` (which says whether there is a next
    /// page without a count).
    pub(super) fn of(mut rows: Vec<T>, limit: usize, id: impl Fn(&T) -> i64) -> Self {
        let next_after = (rows.len() > limit).then(|| id(&rows[limit - 1]));
        rows.truncate(limit);
        ItemPage { items: rows, next_after }
    }

    pub fn map<U>(self, f: impl FnMut(T) -> U) -> ItemPage<U> {
        ItemPage { items: self.items.into_iter().map(f).collect(), next_after: self.next_after }
    }
}

/// Where a page of at most `limit` (1 to [`MAX_PAGE`]) items starts: one row more is read.
pub(super) fn at(after: Option<i64>, limit: usize) -> (PageAt, usize) {
    let limit = limit.clamp(1, MAX_PAGE);
    (PageAt { after, limit: limit as i64 + 1 }, limit)
}

impl Planner {
    pub async fn list_rockets(&self, after: Option<i64>, limit: usize) -> PlanningResult<ItemPage<RocketRecord>> {
        let (page, limit) = at(after, limit);
        let rows = self.store.list_rockets(page).await?;
        ItemPage::of(rows, limit, |r| r.id).map(RocketRecord::decode).transpose()
    }

    pub async fn list_cost_tables(&self, after: Option<i64>, limit: usize) -> PlanningResult<ItemPage<CostTableRecord>> {
        let (page, limit) = at(after, limit);
        let rows = self.store.list_cost_tables(page).await?;
        ItemPage::of(rows, limit, |r| r.id).map(CostTableRecord::decode).transpose()
    }

    pub async fn list_evaluations(&self, after: Option<i64>, limit: usize) -> PlanningResult<ItemPage<EvaluationRecord>> {
        let (page, limit) = at(after, limit);
        let rows = self.store.list_evaluations(page).await?;
        ItemPage::of(rows, limit, |(r, _)| r.id).map(|(row, job)| EvaluationRecord::decode(row, job)).transpose()
    }

    pub async fn list_surfaces(&self, after: Option<i64>, limit: usize) -> PlanningResult<ItemPage<SurfaceRecord>> {
        let (page, limit) = at(after, limit);
        let rows = self.store.list_surfaces(page).await?;
        ItemPage::of(rows, limit, |(r, _)| r.id).map(|(row, runs)| SurfaceRecord::decode(&row, runs)).transpose()
    }

    /// The goals (of one cost table, when given), each with its latest solution.
    pub async fn list_goals(
        &self,
        cost_table_id: Option<i64>,
        after: Option<i64>,
        limit: usize,
    ) -> PlanningResult<ItemPage<(GoalRecord, Option<SolutionRecord>)>> {
        let (page, limit) = at(after, limit);
        let rows = self.store.list_goals(cost_table_id, page).await?;
        ItemPage::of(rows, limit, |(g, _)| g.id)
            .map(|(goal, latest)| Ok((GoalRecord::decode(goal)?, latest.map(SolutionRecord::decode).transpose()?)))
            .transpose()
    }

    /// The jobs (of one state, when given), newest first.
    pub async fn list_jobs(&self, state: Option<JobState>, after: Option<i64>, limit: usize) -> PlanningResult<ItemPage<JobRow>> {
        let (page, limit) = at(after, limit);
        Ok(ItemPage::of(self.store.list_jobs(state, page).await?, limit, |j| j.id))
    }
}

impl<T, E> ItemPage<Result<T, E>> {
    /// The page of items, or the first item's error.
    fn transpose(self) -> Result<ItemPage<T>, E> {
        Ok(ItemPage { items: self.items.into_iter().collect::<Result<_, _>>()?, next_after: self.next_after })
    }
}
