//! Rocket designs, cost tables and evaluations: store, find, submit.
//!
//! An evaluation is checked in full at submission, flight included: a request whose ideal rocket
//! cannot be laid or flown (a range beyond the design's reach, an elevation it cannot fly at) is
//! refused with its field, never queued to fail inside a job.

use std::sync::Arc;

use super::error::{PlanningError, PlanningResult};
use super::records::{CostTableRecord, EvaluationRecord, RocketRecord, encode};
use super::requests::{EvaluationBody, StoredRequest, in_design, in_request, sha256_hex};
use super::{Planner, goals::Resolved};
use crate::cost::CostTable;
use crate::dispersion::Prepared;
use crate::error::ValidationError;
use crate::flight::FlightOptions;
use crate::rocket::{Rocket, RocketDesign, reference_design};
use crate::store::cost_tables::VersionWrite;
use crate::store::evaluations::{ImpactRow, NewEvaluation, Submitted};

impl Planner {
    /// Validates a design and stores it (or finds the same one stored before).
    pub async fn create_rocket(&self, design: RocketDesign) -> PlanningResult<RocketRecord> {
        let rocket = Rocket::new(design).map_err(in_design)?;
        let text = encode(&rocket.design)?;
        let id = self.store.insert_rocket(&rocket.design.name, &text, &sha256_hex(&text)).await?;
        self.rocket(id).await
    }

    pub async fn rocket(&self, id: i64) -> PlanningResult<RocketRecord> {
        let row = self.store.rocket(id).await?.ok_or_else(|| PlanningError::NotFound(format!("no rocket {id}")))?;
        RocketRecord::decode(row)
    }

    /// The design of a stored rocket, or the reference design when `rocket_id` is absent.
    pub async fn design_of(&self, rocket_id: Option<i64>) -> PlanningResult<RocketDesign> {
        match rocket_id {
            None => Ok(reference_design()),
            Some(id) => match self.store.rocket(id).await? {
                Some(row) => Ok(RocketRecord::decode(row)?.design),
                None => Err(ValidationError::new("rocket_id", format!("no rocket {id}")).into()),
            },
        }
    }

    pub async fn create_cost_table(&self, name: &str, table: &CostTable) -> PlanningResult<CostTableRecord> {
        let name = name.trim();
        if name.is_empty() {
            return Err(ValidationError::new("name", "must not be empty").into());
        }
        let text = check_table(table)?;
        CostTableRecord::decode(self.store.create_cost_table(name, &text).await?)
    }

    /// A new version of a cost table, and every goal on it solved again (see [`Planner::resolve`]):
    /// the version this call wrote, with what the re-solve did.
    pub async fn update_cost_table(
        &self,
        id: i64,
        table: &CostTable,
        if_match: Option<&[i64]>,
    ) -> PlanningResult<(CostTableRecord, Vec<Resolved>)> {
        let text = check_table(table)?;
        let row = match self.store.add_cost_table_version(id, &text, if_match).await? {
            VersionWrite::NoTable => return Err(PlanningError::NotFound(format!("no cost table {id}"))),
            VersionWrite::Stale(latest) => return Err(PlanningError::Stale { current_version: latest.version }),
            // The same table again: no version, no re-solve (a retried PUT is harmless).
            VersionWrite::Unchanged(latest) => return Ok((CostTableRecord::decode(latest)?, Vec::new())),
            VersionWrite::Written(row) => row,
        };
        // Tests stop the process here (kill -9) to show that the duty committed with the version is
        // carried out after a restart.
        fail::fail_point!("after-cost-table-version");
        let written = CostTableRecord::decode(row)?;
        let mut resolved = Vec::new();
        for goal in self.store.goals_of_cost_table(id).await? {
            resolved.push(self.resolve(goal.id).await?);
        }
        Ok((written, resolved))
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

    /// Submits an evaluation: the stored one with the same canonical inputs, requeued when its last
    /// job failed or was cancelled, or a new one with its job.
    pub async fn submit_evaluation(&self, body: &EvaluationBody) -> PlanningResult<Submitted> {
        let request = StoredRequest::new(body, self.design_of(body.rocket_id).await?)?;
        self.submit_request(&request, true).await
    }

    /// Submits a canonical request; `check_flight` flies the ideal rocket first when the request is
    /// new (callers that checked its design and scenario already skip it).
    pub(crate) async fn submit_request(&self, request: &StoredRequest, check_flight: bool) -> PlanningResult<Submitted> {
        let key = request.key();
        if check_flight && self.store.evaluation_by_key(&key).await?.is_none() {
            self.check_flies(request).await?;
        }
        let text = encode(request)?;
        let new = NewEvaluation { key: &key, request_json: &text, samples: request.samples as i64 };
        let submitted = self.store.submit_evaluation(new, self.max_queue()).await?.ok_or(PlanningError::QueueFull)?;
        if matches!(submitted, Submitted::Pending { .. }) {
            self.jobs_queued.notify_waiters();
        }
        Ok(submitted)
    }

    /// Lays the launcher, flies the ideal rocket of `request` and the rocket at each of its
    /// characteristics' limits (off the async threads; the limits' flights, some 16 for the
    /// reference rocket, cost tens of milliseconds, [`crate::dispersion::limits`]): what would
    /// otherwise fail inside the job is refused here, with the field (`design.characteristics[i].usl`
    /// for a limit the rocket cannot fly at).
    pub(crate) async fn check_flies(&self, request: &StoredRequest) -> PlanningResult<()> {
        let rocket = Arc::new(Rocket::new(request.design.clone()).map_err(in_design)?);
        let engine = request.engine_request();
        let checked = tokio::task::spawn_blocking(move || Prepared::new(rocket, engine, FlightOptions::default())?.fly_limits()).await?;
        checked.map(|_| ()).map_err(|e| match e.as_validation() {
            Some(v) => PlanningError::Invalid(in_request(v)),
            None => ValidationError::new("scenario", format!("the ideal rocket cannot fly this scenario: {e}")).into(),
        })
    }

    pub async fn evaluation(&self, id: i64) -> PlanningResult<EvaluationRecord> {
        let row = self.store.evaluation(id).await?.ok_or_else(|| PlanningError::NotFound(format!("no evaluation {id}")))?;
        let job = self.store.job_of_evaluation(id).await?;
        EvaluationRecord::decode(row, job)
    }

    /// A page of an evaluation's impacts: at most `limit` after sample `after`, in sample order.
    pub async fn impacts_after(&self, id: i64, after: i64, limit: i64) -> PlanningResult<Vec<ImpactRow>> {
        Ok(self.store.impacts_after(id, after, limit).await?)
    }
}

/// A valid table as the store keeps it; its fields named as in a request body (`table.…`).
fn check_table(t: &CostTable) -> PlanningResult<String> {
    t.validate().map_err(|e| ValidationError::new(format!("table.{}", e.field), e.rule))?;
    encode(t)
}
