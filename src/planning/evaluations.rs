//! Rocket designs and evaluations: store, find, submit.
//!
//! An evaluation is checked in full at submission, flight included: a request whose ideal rocket
//! cannot be laid or flown (a range beyond the design's reach, an elevation it cannot fly at) is
//! refused with its field, never queued to fail inside a job.

use std::sync::Arc;

use super::Planner;
use super::commands::{Evaluate, in_design, in_request};
use super::error::{PlanningError, PlanningResult};
use super::records::{EvaluationRecord, RocketRecord, StoredRequest, encode, sha256_hex};
use crate::dispersion::Prepared;
use crate::error::ValidationError;
use crate::flight::FlightOptions;
use crate::rocket::{Rocket, RocketDesign, reference_design};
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

    /// Submits an evaluation: the stored one with the same canonical inputs, requeued when its last
    /// job failed or was cancelled, or a new one with its job.
    pub async fn submit_evaluation(&self, body: &Evaluate) -> PlanningResult<Submitted> {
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
