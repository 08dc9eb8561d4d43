//! The planning workflow, between the HTTP API (and the CLI) and the store: submit evaluations,
//! ensure and fit dispersion surfaces, solve goals and store each change's solution exactly once,
//! and solve them again when their inputs change (durably, through the goal duties of the store).
//! Request in, answer out: the loops that run beside the requests (the job workers, the duty pass,
//! the nightly pass, with their leases and clocks) are [`crate::runtime`]'s.
//!
//! It knows nothing of HTTP: it takes plain commands ([`commands`]) and returns typed records
//! ([`records`]) or a [`PlanningError`]. The numerical core knows nothing of it.

pub mod calibrations;
pub mod commands;
mod cost_tables;
mod error;
mod evaluations;
pub mod goals;
mod jobs;
pub mod listing;
pub mod measurements;
pub mod records;
pub mod sheets;
pub mod surfaces;

use std::sync::Arc;

use tokio::sync::Notify;

use crate::store::Store;

pub use error::{PlanningError, PlanningResult};
pub use records::MODEL_VERSION;
// The store's row types the planner hands out as they are (a job, an impact, a submission).
pub use crate::store::evaluations::{ImpactRow, Submitted};
pub use crate::store::goals::Reason;
pub use crate::store::jobs::{JobRow, JobState};
pub use crate::store::now_s;
// How a process connects, and the limits of its flags (the service reaches the store through here).
pub use crate::store::connect::MAX_DB_POOL;
pub use crate::store::retention::{DEFAULT_KEEP_DAYS, MAX_KEEP_DAYS, PruneReport};
pub use crate::store::{DbOptions, Password};
pub use goals::{Confirmation, ConfirmationState, GoalStatus, Outcome, Resolved, SolutionStatus, Tradeoff};
pub use surfaces::check_plans;

/// The planner: the store and the signals it sends to the workers and the duty pass. Cheap to clone.
#[derive(Debug, Clone)]
pub struct Planner {
    store: Store,
    /// Notified when jobs were queued.
    jobs_queued: Arc<Notify>,
    /// Notified when goals got a duty to be solved (a surface's last run finished, say).
    duties_added: Arc<Notify>,
    /// Most jobs waiting or running before new work is refused.
    max_queue: usize,
    /// A test hook: every fitted surface's variances are multiplied by it (1 in service).
    surface_scale: f64,
    /// The designs and scenarios whose submission flights passed (see
    /// [`evaluations::FlightChecks`]).
    flight_checks: Arc<evaluations::FlightChecks>,
}

impl Planner {
    pub fn new(store: Store, max_queue: usize) -> Self {
        Self {
            store,
            jobs_queued: Arc::default(),
            duties_added: Arc::default(),
            max_queue,
            surface_scale: 1.0,
            flight_checks: Arc::default(),
        }
    }

    /// A test hook: a planner whose surfaces are all wrong by `factor` in both variances (say 0.9,
    /// a surface 10 % optimistic), to show that confirming runs correct them.
    pub fn with_surface_scale(mut self, factor: f64) -> Self {
        self.surface_scale = factor;
        self
    }

    /// The same planner, cutting the jobs it submits from now on into batches of `samples`.
    pub fn with_batch_samples(mut self, samples: u64) -> Self {
        self.store = self.store.with_batch_samples(samples);
        self
    }

    /// A planner on the database `db` names: a SQLite file (created, with its directory, when
    /// missing) or a `postgres://` URL; migrated if needed.
    pub async fn open(db: &std::path::Path, max_queue: usize) -> Result<Self, sqlx::Error> {
        Ok(Self::new(Store::open(db).await?, max_queue))
    }

    /// As [`Planner::open`], connecting as `options` says (pool, timeout, password).
    pub async fn open_with(db: &std::path::Path, max_queue: usize, options: &crate::store::DbOptions) -> Result<Self, sqlx::Error> {
        Ok(Self::new(Store::open_with(db, options).await?, max_queue))
    }

    /// A planner on a database `serve` or `tolplan migrate` made: nothing is created or migrated
    /// (see [`Store::open_existing`]).
    pub async fn open_existing(
        db: &std::path::Path,
        max_queue: usize,
        options: &crate::store::DbOptions,
    ) -> Result<Self, crate::store::OpenError> {
        Ok(Self::new(Store::open_existing(db, options).await?, max_queue))
    }

    /// `db` as a log or an error may show it: a PostgreSQL URL without its password.
    pub fn describe_db(db: &std::path::Path) -> String {
        crate::store::describe(db)
    }

    pub fn store(&self) -> &Store {
        &self.store
    }

    fn max_queue(&self) -> i64 {
        i64::try_from(self.max_queue).unwrap_or(i64::MAX)
    }

    /// The signal the workers wait on.
    pub fn jobs_queued(&self) -> Arc<Notify> {
        self.jobs_queued.clone()
    }

    /// The signal the duty pass waits on.
    pub fn duties_added(&self) -> Arc<Notify> {
        self.duties_added.clone()
    }
}
