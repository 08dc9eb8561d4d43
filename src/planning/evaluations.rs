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
use crate::store::evaluations::{ImpactRow, Submitted};
use crate::store::retention::PruneReport;

impl Planner {
    /// Validates a design and stores it (or finds the same one stored before).
    pub async fn create_rocket(&self, design: RocketDesign) -> PlanningResult<RocketRecord> {
        let rocket = Rocket::new(design).map_err(in_design)?;
        let text = encode(&rocket.design)?;
        let id = self.store.insert_rocket(&rocket.design.name, &text, &sha256_hex(&text)).await?;
        self.rocket(id).await
    }

    /// The rocket a design would make if stored, every check made as [`Self::create_rocket`]
    /// makes them; nothing is stored. Built in a blocking task: an estimate from geometry and the
    /// flyability checks are CPU work.
    pub async fn preview_rocket(&self, design: RocketDesign) -> PlanningResult<Rocket> {
        let built = tokio::task::spawn_blocking(move || Rocket::new(design)).await.map_err(|e| PlanningError::Internal(e.to_string()))?;
        built.map_err(|e| PlanningError::Invalid(in_design(e)))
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
        let new = request.submission(&key, &text);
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
    /// for a limit the rocket cannot fly at). The flights depend on the design and the scenario
    /// alone, so a pair that passed once is not flown again ([`FlightChecks`]): only the mix is
    /// checked against the design, without a flight.
    pub(crate) async fn check_flies(&self, request: &StoredRequest) -> PlanningResult<()> {
        let rocket = Arc::new(Rocket::new(request.design.clone()).map_err(in_design)?);
        let engine = request.engine_request();
        let key = FlightChecks::key(request)?;
        let checked = if self.flight_checks.passed(&key) {
            Prepared::check_mix(&rocket, &engine)
        } else {
            let flown = tokio::task::spawn_blocking(move || Prepared::new(rocket, engine, FlightOptions::default())?.fly_limits()).await?;
            flown.map(|_| self.flight_checks.pass(key))
        };
        checked.map_err(|e| match e.as_validation() {
            Some(v) => PlanningError::Invalid(in_request(v)),
            None => ValidationError::new("scenario", format!("the ideal rocket cannot fly this scenario: {e}")).into(),
        })
    }

    pub async fn evaluation(&self, id: i64) -> PlanningResult<EvaluationRecord> {
        let row = self.store.evaluation(id).await?.ok_or_else(|| PlanningError::NotFound(format!("no evaluation {id}")))?;
        let job = self.store.job_of_evaluation(id).await?;
        EvaluationRecord::decode(row, job)
    }

    /// Drops the impacts of the evaluations no goal refers to and unused for `keep_days` (see
    /// [`crate::store::retention`]), or only counts them (`dry_run`).
    pub async fn prune_impacts(&self, keep_days: u32, dry_run: bool) -> PlanningResult<PruneReport> {
        use std::time::{Duration, SystemTime, UNIX_EPOCH};
        // (Not before 1970: nothing was stored then, and the format has no earlier times.)
        let since = SystemTime::now().checked_sub(Duration::from_secs(u64::from(keep_days) * 86_400)).filter(|t| *t >= UNIX_EPOCH);
        let since = humantime::format_rfc3339_millis(since.unwrap_or(UNIX_EPOCH)).to_string();
        Ok(self.store.prune_impacts(&since, dry_run).await?)
    }

    /// A page of an evaluation's impacts: at most `limit` after sample `after`, in sample order.
    pub async fn impacts_after(&self, id: i64, after: i64, limit: i64) -> PlanningResult<Vec<ImpactRow>> {
        Ok(self.store.impacts_after(id, after, limit).await?)
    }
}

/// Most design-and-scenario pairs [`FlightChecks`] remembers (a key is 64 bytes).
const FLIGHT_CHECKS_KEPT: usize = 4096;

/// The designs and scenarios whose flights at submission (the launcher laid, the ideal rocket and
/// the rocket at each characteristic's limit flown) passed, by the SHA-256 of their canonical JSON
/// and the model version, least recently used out past [`FLIGHT_CHECKS_KEPT`]. Those flights are
/// some 16 for the reference rocket, tens of milliseconds of CPU: the whole cost of an evaluation's
/// POST, which a planner repeats for every mix and seed on one rocket and scenario. Only passes
/// are kept: a refusal is flown again, and says why again.
#[derive(Debug)]
pub(crate) struct FlightChecks(std::sync::Mutex<lru::LruCache<String, ()>>);

impl Default for FlightChecks {
    fn default() -> Self {
        Self(std::sync::Mutex::new(lru::LruCache::new(std::num::NonZeroUsize::new(FLIGHT_CHECKS_KEPT).expect("a positive bound"))))
    }
}

impl FlightChecks {
    fn key(request: &StoredRequest) -> PlanningResult<String> {
        let canonical = serde_json::json!({"model_version": request.model_version, "design": request.design, "scenario": request.scenario});
        Ok(sha256_hex(&encode(&canonical)?))
    }

    fn passed(&self, key: &str) -> bool {
        self.0.lock().is_ok_and(|mut c| c.get(key).is_some())
    }

    fn pass(&self, key: String) {
        if let Ok(mut c) = self.0.lock() {
            c.put(key, ());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flight::{Aim, Scenario};
    use crate::quality::QualityMix;

    fn evaluate(mix: &str, seed: u64, range_m: f64) -> Evaluate {
        let scenario = Scenario { aim: Aim::RangeM(range_m), ..Scenario::default() };
        Evaluate::plain(None, scenario, serde_json::from_str::<QualityMix>(mix).unwrap(), 4, seed)
    }

    fn checks(p: &Planner) -> usize {
        p.flight_checks.0.lock().unwrap().len()
    }

    #[tokio::test]
    async fn a_design_and_scenario_are_flown_once_at_submission_and_every_mix_is_still_checked() {
        let planner = Planner::new(crate::store::test_store("planning", "flight-checks").await, 100);
        let sq = r#"{"warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ", "nozzle": "LQ"}"#;
        planner.submit_evaluation(&evaluate(sq, 1, 13_700.0)).await.unwrap();
        assert_eq!(checks(&planner), 1);
        // Another seed and mix on the pair: accepted without a new entry.
        let hq = r#"{"warhead": "HQ", "warhead_chamber": "LQ", "propellant": {"cp": 1.2, "cpk": 1.0}, "nozzle": "HQ"}"#;
        planner.submit_evaluation(&evaluate(hq, 2, 13_700.0)).await.unwrap();
        assert_eq!(checks(&planner), 1);
        // A mix the design refuses is refused on a checked pair as on a new one, naming the field.
        let missing = r#"{"warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ"}"#;
        let over = r#"{"warhead": "SQ", "warhead_chamber": "SQ", "propellant": {"cp": 1.0, "cpk": 1.5}, "nozzle": "LQ"}"#;
        for (mix, field) in [(missing, "mix.nozzle"), (over, "mix.propellant")] {
            for range_m in [13_700.0, 12_000.0] {
                match planner.submit_evaluation(&evaluate(mix, 3, range_m)).await {
                    Err(PlanningError::Invalid(v)) => assert!(v.field.starts_with(field), "{v}"),
                    other => panic!("{mix} at {range_m} m: refused, not {other:?}"),
                }
            }
        }
        // A range out of reach is flown, refused, and not kept; another scenario is a new entry.
        assert!(matches!(planner.submit_evaluation(&evaluate(sq, 1, 90_000.0)).await, Err(PlanningError::Invalid(_))));
        assert_eq!(checks(&planner), 1);
        planner.submit_evaluation(&evaluate(sq, 1, 12_000.0)).await.unwrap();
        assert_eq!(checks(&planner), 2);
    }
}
