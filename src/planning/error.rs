//! The planner's one error type: what the caller did wrong (a field and its rule, a missing
//! resource, a state that forbids it, a full queue) or what went wrong on our side.

use crate::error::ValidationError;

#[derive(Debug, thiserror::Error)]
pub enum PlanningError {
    /// The input is well-formed but breaks a rule.
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    /// No such resource (its description).
    #[error("{0}")]
    NotFound(String),
    /// The resource is not in a state that allows it.
    #[error("{0}")]
    Conflict(String),
    /// The caller's copy is out of date: the resource is at this version now.
    #[error("it is at version {current_version} now; read it and apply your change to that version")]
    Stale { current_version: i64 },
    /// The job queue has no room for the jobs this needs.
    #[error("the job queue is full; retry later")]
    QueueFull,
    /// The database is out of reach for now (its connection broke, it is restarting, it has no
    /// connection to spare): the same call may succeed later ([`crate::store::is_unavailable`]).
    #[error("the database is unavailable: {0}")]
    Unavailable(String),
    /// Something on our side (a database error that will not pass, a stored document that does not
    /// decode).
    #[error("{0}")]
    Internal(String),
}

impl From<sqlx::Error> for PlanningError {
    fn from(e: sqlx::Error) -> Self {
        if crate::store::is_unavailable(&e) {
            PlanningError::Unavailable(e.to_string())
        } else {
            PlanningError::Internal(format!("database: {e}"))
        }
    }
}

impl From<tokio::task::JoinError> for PlanningError {
    fn from(e: tokio::task::JoinError) -> Self {
        PlanningError::Internal(format!("a computation failed: {e}"))
    }
}

pub type PlanningResult<T> = Result<T, PlanningError>;
