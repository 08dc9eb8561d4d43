//! Pages of any resource list (see [`crate::store::listing`]).

use super::Planner;
use super::error::PlanningResult;
pub use crate::store::listing::Listing;

/// Most items a page may hold, and the number a page holds unless asked.
pub const MAX_PAGE: usize = 100;
pub const DEFAULT_PAGE: usize = 50;

/// One page of ids, and the id to continue after when there are more.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IdPage {
    pub ids: Vec<i64>,
    pub next_after: Option<i64>,
}

impl Planner {
    /// Up to `limit` (1 to [`MAX_PAGE`]) ids of `listing` after `after`.
    pub async fn list(&self, listing: Listing, after: Option<i64>, limit: usize) -> PlanningResult<IdPage> {
        let limit = limit.clamp(1, MAX_PAGE);
        // One more than asked says whether there is a next page without a count.
        let mut ids = self.store.list_ids(listing, after, limit as i64 + 1).await?;
        let next_after = (ids.len() > limit).then(|| ids[limit - 1]);
        ids.truncate(limit);
        Ok(IdPage { ids, next_after })
    }
}
