//! Jobs as the planner shows them: read, list, cancel.

use super::Planner;
use super::error::{PlanningError, PlanningResult};
use crate::store::jobs::JobRow;

impl Planner {
    pub async fn job(&self, id: i64) -> PlanningResult<JobRow> {
        self.store.job(id).await?.ok_or_else(|| PlanningError::NotFound(format!("no job {id}")))
    }

    /// Cancels a queued or running job (checked and done in one statement); a finished one is a
    /// conflict.
    pub async fn cancel_job(&self, id: i64) -> PlanningResult<JobRow> {
        match self.store.cancel_job(id).await? {
            None => Err(PlanningError::NotFound(format!("no job {id}"))),
            Some((job, true)) => Ok(job),
            Some((job, false)) => Err(PlanningError::Conflict(format!("job {id} is {} and cannot be cancelled", job.state))),
        }
    }

    /// Whether the database answers, and the queue depth when it does.
    pub async fn health(&self) -> (bool, Option<i64>) {
        if !self.store.ping().await {
            return (false, None);
        }
        (true, self.store.queue_depth().await.ok())
    }
}
