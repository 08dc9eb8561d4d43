//! Goals: a cost table, a target area and the rocket and scenario of a surface. Solved once the
//! surface is fitted, and again whenever their inputs change, each change giving exactly one
//! solution version (the store's `commit_solution` holds that under races); each solve submits a
//! confirming Monte Carlo run of the chosen mix, an ordinary evaluation.
//!
//! The duty to solve a goal is a row written with the change that makes it stale, so no change is
//! lost to a crash: [`Planner::resolve`] discharges it, and [`Planner::discharge_duties`] (run at
//! start and whenever duties are added) carries out whatever is left. Reading a goal never solves it.

use serde::Serialize;

use super::Planner;
use super::commands::{Evaluate, SetGoal};
use super::error::{PlanningError, PlanningResult};
use super::records::{Changes, CostTableRecord, GoalDoc, GoalRecord, SolutionRecord, StoredRequest, SurfaceState, encode, sha256_hex};
use super::sheets::{GoalAnswer, SheetVerdict};
use crate::allocation::goal::{AreaKind, Correction, MAX_ROUNDS, NamedMix, Verdict, check_coverage, solve_goal, tradeoff};
use crate::dispersion::stats::impact::ImpactStatistic;
use crate::dispersion::surface::Surface;
use crate::error::ValidationError;
use crate::store::goals::{Committed, GoalCreated, NewSolution, Reason};
use crate::store::jobs::JobRow;

/// What solving a goal (again) came to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Its latest version is solved on its current inputs (by this call or another).
    Solved,
    /// Its surface is still being computed: it is solved when the surface's last run finishes.
    WaitingForSurface,
    /// Its cost table kept changing while it was solved: the duty pass solves it on the last version.
    Pending,
}

/// A goal's outcome and its latest version.
#[derive(Debug, Clone, Serialize)]
pub struct Resolved {
    pub goal_id: i64,
    pub version: Option<i64>,
    pub outcome: Outcome,
}

/// Where a solution's confirming Monte Carlo run stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ConfirmationState {
    /// The queue was full when it was solved: the duty pass submits it once there is room.
    NotSubmitted,
    Queued,
    Running,
    Done,
    Failed,
    Cancelled,
}

#[derive(Debug, Clone)]
pub struct Confirmation {
    pub state: ConfirmationState,
    pub evaluation_id: Option<i64>,
    /// The run's area of the goal's kind, once done.
    pub area_m2: Option<f64>,
    /// Whether that area meets the target.
    pub confirmed: Option<bool>,
    /// The run's verdict with its interval, once done (an area goal's).
    pub verdict: Option<Verdict>,
    /// A sheet goal's: its binding condition's requirements read off the flown rockets.
    pub sheet_verdict: Option<SheetVerdict>,
    pub job: Option<JobRow>,
}

/// One version of a solution with its confirmation.
#[derive(Debug, Clone)]
pub struct SolutionStatus {
    pub record: SolutionRecord,
    pub confirmation: Confirmation,
}

/// A goal, where its surface stands, and its latest solution.
#[derive(Debug, Clone)]
pub struct GoalStatus {
    pub goal: GoalRecord,
    pub surface_done: bool,
    pub surface_runs_done: usize,
    pub surface_runs_total: usize,
    pub latest: Option<SolutionStatus>,
}

/// The trade-off curve of a cost table on a surface.
#[derive(Debug, Clone)]
pub struct Tradeoff {
    pub cost_table: CostTableRecord,
    pub surface_id: i64,
    pub area_kind: AreaKind,
    /// Every non-dominated mix by increasing cost; `None` past the enumeration limit.
    pub points: Option<Vec<NamedMix>>,
}

/// Attempts to solve a goal while its cost table keeps changing, before leaving it to the duty pass.
const RESOLVE_ATTEMPTS: usize = 8;

/// The header that makes a goal's POST safe to retry (the field its errors name).
pub const IDEMPOTENCY_KEY: &str = "Idempotency-Key";
/// Longest idempotency key, characters (a UUID is 36).
pub const MAX_IDEMPOTENCY_KEY_LEN: usize = 255;

impl Planner {
    /// Stores a goal (with its surface, submitted if new) and solves it at once when its surface is
    /// fitted. With an `idempotency_key`, a second call with the key and the same body answers the
    /// goal the first made (`replayed`), solved as the first is, and one with another body is
    /// refused.
    pub async fn create_goal(&self, body: &SetGoal, idempotency_key: Option<&str>) -> PlanningResult<(GoalStatus, bool)> {
        body.validate()?;
        let mut body = body.clone();
        let table = match self.store.cost_table(body.cost_table_id).await? {
            Some(row) => CostTableRecord::decode(row)?,
            None => return Err(ValidationError::new("cost_table_id", format!("no cost table {}", body.cost_table_id)).into()),
        };
        // Before any flight: the table and the held qualities must cover the design, and each
        // measured process must be read and priced.
        let design = self.design_of(body.surface.rocket_id).await?;
        self.read_measured(&mut body, &design.characteristics()).await?;
        check_coverage(&design.characteristics(), &body.table_with_measured(&table.table)?, &body.spec)?;
        // A condition at another propellant temperature flies the design's motor at it: a rocket
        // of its own (stored once: rockets are keyed by their design).
        if let Some(sheet) = body.sheet.as_mut() {
            for (i, c) in sheet.conditions.iter_mut().enumerate() {
                if let Some(t) = c.propellant_temp_c {
                    let derived = design.at_propellant_temp(t, &format!("conditions[{i}].propellant_temp_c"))?;
                    c.rocket_id = Some(self.create_rocket(derived).await?.id);
                }
            }
        }
        let body = &body;
        // Every condition's surface (one for an area goal), the first the goal's own.
        let mut surface_ids = Vec::new();
        for (i, fit) in body.surfaces().iter().enumerate() {
            let id = self.ensure_surface(fit).await.map_err(|e| match (e, &body.sheet) {
                (PlanningError::Invalid(v), Some(_)) => {
                    // The condition's range is its scenario's aim.
                    let field = v.field.trim_start_matches("scenario.").replace("aim.range_m", "range_m");
                    PlanningError::Invalid(ValidationError::new(format!("conditions[{i}].{field}"), v.rule))
                }
                (e, _) => e,
            })?;
            surface_ids.push(id);
        }
        let request = encode(&GoalDoc::from(body))?;
        let hash = sha256_hex(&request);
        let idempotency = idempotency_key.map(|k| (k, hash.as_str()));
        let goal = match self.store.create_goal(&body.name, body.cost_table_id, &surface_ids, &request, idempotency).await? {
            GoalCreated::New(goal) => goal,
            // A replay answers the goal as it is now, and never less than the first request did:
            // sent while the first is still solving (the goal stored, its first version not yet),
            // it solves too, and the store keeps one version of the two (`Committed::Unchanged`).
            // Before, 6 of 80 such replays answered 202 with no solution for a goal the first
            // request answered 201 solved.
            GoalCreated::Replayed(goal) => {
                let status = self.goal(goal.id).await?;
                if status.latest.is_some() {
                    return Ok((status, true));
                }
                self.resolve(goal.id).await?;
                return Ok((self.goal(goal.id).await?, true));
            }
            GoalCreated::KeyReused => {
                return Err(
                    ValidationError::new(IDEMPOTENCY_KEY, "was sent before with another request; use a new key for a new goal").into()
                );
            }
        };
        self.resolve(goal.id).await?;
        Ok((self.goal(goal.id).await?, false))
    }

    async fn goal_record(&self, id: i64) -> PlanningResult<GoalRecord> {
        let row = self.store.goal(id).await?.ok_or_else(|| PlanningError::NotFound(format!("no optimisation {id}")))?;
        GoalRecord::decode(row)
    }

    /// The goal with its latest solution (read only: see the module doc).
    pub async fn goal(&self, id: i64) -> PlanningResult<GoalStatus> {
        let goal = self.goal_record(id).await?;
        let (surface_done, surface_runs_done, surface_runs_total) = match self.surface(goal.surface_id).await?.state {
            SurfaceState::Done(r) => (true, r.evaluations.len(), r.evaluations.len()),
            SurfaceState::Computing { runs_done, runs_total } => (false, runs_done, runs_total),
        };
        let latest = match self.store.latest_solution(id).await? {
            Some(row) => Some(self.solution_status(&goal, SolutionRecord::decode(row)?).await?),
            None => None,
        };
        Ok(GoalStatus { goal, surface_done, surface_runs_done, surface_runs_total, latest })
    }

    /// A goal with its latest solution, as stored (for lists: no surface is read).
    pub async fn goal_summary(&self, id: i64) -> PlanningResult<(GoalRecord, Option<SolutionRecord>)> {
        let goal = self.goal_record(id).await?;
        let latest = self.store.latest_solution(goal.id).await?.map(SolutionRecord::decode).transpose()?;
        Ok((goal, latest))
    }

    /// Every version of a goal's solution, oldest first.
    pub async fn history(&self, id: i64) -> PlanningResult<Vec<SolutionStatus>> {
        let goal = self.goal_record(id).await?;
        let mut out = Vec::new();
        for row in self.store.solutions(id).await? {
            out.push(self.solution_status(&goal, SolutionRecord::decode(row)?).await?);
        }
        Ok(out)
    }

    /// The trade-off curve of a cost table (its latest version) on a fitted surface.
    pub async fn tradeoff(&self, cost_table_id: i64, surface_id: i64, area_kind: AreaKind) -> PlanningResult<Tradeoff> {
        let cost_table = self.cost_table(cost_table_id).await?;
        if self.store.surface(surface_id).await?.is_none() {
            return Err(ValidationError::new("surface_id", format!("no surface {surface_id}")).into());
        }
        let surface = self
            .fitted(surface_id)
            .await?
            .ok_or_else(|| PlanningError::Conflict(format!("surface {surface_id} is still being computed")))?;
        let table = cost_table.table.clone();
        let points =
            tokio::task::spawn_blocking(move || tradeoff(&surface, &table, area_kind, &crate::quality::QualityMix::new())).await??;
        Ok(Tradeoff { cost_table, surface_id, area_kind, points })
    }

    /// The canonical confirming evaluation of an answer's mix for a goal: on the goal's surface, or
    /// a sheet's binding condition's.
    async fn confirmation_request(&self, goal: &SetGoal, answer: &GoalAnswer) -> PlanningResult<StoredRequest> {
        let evaluate = match (answer, &goal.sheet) {
            (GoalAnswer::Sheet(s), Some(sheet)) => {
                let at = sheet.conditions.iter().position(|c| c.name == s.confirm_condition).unwrap_or(0);
                let statistics = super::sheets::impact_statistics(sheet, &s.confirm_condition);
                let stop_when_as_precise =
                    goal.confirm_precision.is_some() && super::sheets::all_impact_statistics(sheet, &s.confirm_condition);
                Evaluate { statistics, stop_when_as_precise, ..goal.confirmation_on(&goal.surfaces()[at], answer.quality_mix()) }
            }
            // Judged on the run's controlled 95 % ellipse, which stops the run once it is as
            // precise as all its samples would make it (the area precision reads the paper's area).
            _ if goal.spec.area_kind == AreaKind::Ellipse95 => Evaluate {
                precision: None,
                statistics: vec![ImpactStatistic::Ellipse95Area],
                stop_when_as_precise: goal.confirm_precision.is_some(),
                ..goal.confirmation(answer.quality_mix())
            },
            _ => goal.confirmation(answer.quality_mix()),
        };
        Ok(StoredRequest::new(&evaluate, self.design_of(evaluate.rocket_id).await?)?)
    }

    /// The fitted surface of each of a goal's conditions, in order (fitting those whose runs are
    /// done); `None` while any is still being computed.
    async fn condition_surfaces(&self, goal: &GoalRecord) -> PlanningResult<Option<Vec<Surface>>> {
        let mut out = Vec::new();
        for fit in goal.request.surfaces() {
            let id = match &goal.request.sheet {
                None => goal.surface_id,
                Some(_) => {
                    let key = super::records::surface_key(&fit, &self.design_of(fit.rocket_id).await?);
                    self.store
                        .surface_by_key(&key)
                        .await?
                        .map(|row| row.id)
                        .ok_or_else(|| PlanningError::Internal(format!("goal {}: a condition's surface is not stored", goal.id)))?
                }
            };
            match self.fitted_now(id).await? {
                Some(surface) => out.push(surface),
                None => return Ok(None),
            }
        }
        Ok(Some(out))
    }

    /// Submits the confirming run of `record` if it has none yet (the queue was full when it was
    /// solved); the linked run's id, or `None` while the queue is still full. Not for reads: the
    /// duty pass and the solver call it.
    async fn submit_confirmation(&self, goal: &GoalRecord, record: &SolutionRecord) -> PlanningResult<Option<i64>> {
        if record.confirm_evaluation_id.is_some() {
            return Ok(record.confirm_evaluation_id);
        }
        let request = self.confirmation_request(&goal.request, &record.result).await?;
        let (key, text) = (request.key(), encode(&request)?);
        let new = request.submission(&key, &text);
        let evaluation_id = self.store.confirm_solution(goal.id, record.version, new, self.max_queue()).await?;
        if evaluation_id.is_some() {
            self.jobs_queued.notify_waiters();
        }
        Ok(evaluation_id)
    }

    /// Submits the confirming run of every latest solution that has none (the duty pass): those the
    /// full queue refused when they were solved; how many it submitted.
    pub async fn submit_missing_confirmations(&self) -> PlanningResult<usize> {
        let mut submitted = 0;
        for goal_id in self.store.goals_awaiting_confirmation().await? {
            let goal = self.goal_record(goal_id).await?;
            let Some(latest) = self.store.latest_solution(goal_id).await?.map(SolutionRecord::decode).transpose()? else { continue };
            if self.submit_confirmation(&goal, &latest).await?.is_some() {
                submitted += 1;
            }
        }
        Ok(submitted)
    }

    /// Where a solution's confirming run stands, as stored. A read: a run the full queue refused
    /// shows as not submitted until the duty pass submits it.
    async fn solution_status(&self, goal: &GoalRecord, record: SolutionRecord) -> PlanningResult<SolutionStatus> {
        let confirmation = match record.confirm_evaluation_id {
            None => Confirmation {
                state: ConfirmationState::NotSubmitted,
                evaluation_id: None,
                area_m2: None,
                confirmed: None,
                verdict: None,
                sheet_verdict: None,
                job: None,
            },
            Some(e) => {
                let eval = self.evaluation(e).await?;
                match (&eval.result, &record.result, &goal.request.sheet) {
                    (Some(result), GoalAnswer::Sheet(answer), Some(sheet)) => {
                        let impacts: Vec<[f64; 2]> = if eval.impacts_pruned_at.is_some() {
                            Vec::new()
                        } else {
                            self.store.impacts(e).await?.iter().map(|i| [i.range_m, i.drift_m]).collect()
                        };
                        let v = super::sheets::verdict(sheet, answer, result, &impacts);
                        Confirmation {
                            state: ConfirmationState::Done,
                            evaluation_id: Some(e),
                            area_m2: None,
                            confirmed: Some(v.meets),
                            verdict: None,
                            sheet_verdict: Some(v),
                            job: None,
                        }
                    }
                    (Some(result), ..) => {
                        // The controlled area at the factor the goal's surface predicts with: a Monte Carlo
                        // surface's is its runs' size, which is the most the confirming run flies (it
                        // may stop before).
                        let area_samples = match record.result.as_area().map(|a| a.surface_method) {
                            Some(crate::dispersion::surface::Method::Linear) => crate::dispersion::linear::AREA_SAMPLES,
                            _ => goal.request.surface.samples as usize,
                        };
                        let v = Verdict::of_run(result, goal.request.spec.area_kind, goal.request.spec.target_area_m2, area_samples);
                        Confirmation {
                            state: ConfirmationState::Done,
                            evaluation_id: Some(e),
                            area_m2: Some(v.area_m2),
                            confirmed: Some(v.meets_target),
                            verdict: Some(v),
                            sheet_verdict: None,
                            job: None,
                        }
                    }
                    (None, ..) => {
                        use crate::store::jobs::JobState;
                        let state = match eval.job.as_ref().map(|j| j.state) {
                            Some(JobState::Running) => ConfirmationState::Running,
                            Some(JobState::Failed) => ConfirmationState::Failed,
                            Some(JobState::Cancelled) => ConfirmationState::Cancelled,
                            // A job marked done always has its result stored with it.
                            Some(JobState::Queued | JobState::Done) | None => ConfirmationState::Queued,
                        };
                        Confirmation {
                            state,
                            evaluation_id: Some(e),
                            area_m2: None,
                            confirmed: None,
                            verdict: None,
                            sheet_verdict: None,
                            job: eval.job,
                        }
                    }
                }
            }
        };
        Ok(SolutionStatus { record, confirmation })
    }

    /// Solves a goal on its surface with the latest version of its cost table, if its latest
    /// solution is older, and stores the next version; discharges its duty either way.
    pub async fn resolve(&self, goal_id: i64) -> PlanningResult<Resolved> {
        for _ in 0..RESOLVE_ATTEMPTS {
            let duty = self.store.duty(goal_id).await?;
            let goal = self.goal_record(goal_id).await?;
            let Some(mut surfaces) = self.condition_surfaces(&goal).await? else {
                // Its surface's last run records the duty again when it finishes.
                if let Some(d) = duty {
                    self.store.discharge_duty(d).await?;
                }
                return Ok(Resolved { goal_id, version: None, outcome: Outcome::WaitingForSurface });
            };
            let table = self.cost_table(goal.cost_table_id).await?;
            let latest = self.store.latest_solution(goal_id).await?.map(SolutionRecord::decode).transpose()?;
            // Solved on the current inputs: a correction round is due only when its confirming run
            // shows the target missed (and rounds are left).
            let mut correction = None;
            if let Some(l) = latest.as_ref().filter(|l| l.cost_table_version >= table.version) {
                correction = self.correction_due(&goal, l).await?;
                if correction.is_none() {
                    if let Some(d) = duty {
                        self.store.discharge_duty(d).await?;
                    }
                    return Ok(Resolved { goal_id, version: Some(l.version), outcome: Outcome::Solved });
                }
            }
            let reason = match (&latest, duty, correction) {
                (_, _, Some(_)) => Reason::ConfirmationMissed,
                (None, _, None) => Reason::Created,
                (Some(_), Some(d), None) if d.reason != Reason::Confirmation => d.reason,
                (Some(_), _, None) => Reason::CostTableChanged,
            };
            let cost_table = goal.request.table_with_measured(&table.table)?;
            let (spec, sheet) = (goal.request.spec.clone(), goal.request.sheet.clone());
            // Milliseconds for a rocket's tables, but CPU work: off the async threads.
            let solution = tokio::task::spawn_blocking(move || -> Result<GoalAnswer, ValidationError> {
                Ok(match sheet {
                    Some(sheet) => GoalAnswer::Sheet(Box::new(super::sheets::solve(&sheet, &surfaces, &cost_table, &spec.held)?)),
                    None => {
                        let surface = surfaces.swap_remove(0);
                        let surface = match correction {
                            Some(c) => surface.scaled(c.range_variance_scale, c.drift_variance_scale),
                            None => surface,
                        };
                        let mut solution = solve_goal(&surface, &cost_table, &spec)?;
                        solution.correction = correction;
                        GoalAnswer::Area(Box::new(solution))
                    }
                })
            })
            .await??;
            let changes = Changes::between(latest.as_ref(), &solution, table.version);
            let confirm = self.confirmation_request(&goal.request, &solution).await?;
            let (confirm_key, confirm_text) = (confirm.key(), encode(&confirm)?);
            let (solution_json, changes_json) = (encode(&solution)?, encode(&changes)?);
            let new = NewSolution {
                reason,
                cost_table_version: table.version,
                solution_json: &solution_json,
                changes_json: &changes_json,
                round: correction.map_or(0, |c| c.round),
            };
            let confirm = confirm.submission(&confirm_key, &confirm_text);
            match self.store.commit_solution(goal_id, &new, confirm, duty, self.max_queue()).await? {
                // Decided on what was read: done. A confirming run that was done already (an
                // identical one was cached) left a duty with the version, for the next round.
                Committed::Added(added) => {
                    self.jobs_queued.notify_waiters();
                    self.duties_added.notify_one();
                    return Ok(Resolved { goal_id, version: Some(added.version), outcome: Outcome::Solved });
                }
                // Solved on these inputs by another solver, or the table changed since: read again.
                Committed::Unchanged | Committed::Stale => continue,
            }
        }
        Ok(Resolved { goal_id, version: None, outcome: Outcome::Pending })
    }

    /// The correction the latest version `l` calls for ([`Verdict::correction_due`]): its confirming
    /// run is done and shows a feasible target missed, with rounds left on these inputs.
    async fn correction_due(&self, goal: &GoalRecord, l: &SolutionRecord) -> PlanningResult<Option<Correction>> {
        // No round can be due (the verdict checks the same): nothing to read or submit.
        // A sheet's answer is judged by its run, not corrected (docs/requirements.md).
        let Some(area) = l.result.as_area().filter(|a| l.round < MAX_ROUNDS && a.feasible) else {
            return Ok(None);
        };
        let l = SolutionRecord { confirm_evaluation_id: self.submit_confirmation(goal, l).await?, ..l.clone() };
        let status = self.solution_status(goal, l.clone()).await?;
        Ok(status.confirmation.verdict.and_then(|v| v.correction_due(area)))
    }

    /// Carries out every pending duty (at start, and whenever duties were added): a goal that fails
    /// is logged and left for the next pass, the others go on.
    pub async fn discharge_duties(&self) -> PlanningResult<Vec<Resolved>> {
        // The work a read leaves to this pass: surfaces whose runs are done are fitted (a goal's
        // duty solves on the fit; a surface without goals is fitted here too), and confirming runs
        // the full queue refused are submitted again.
        self.fit_finished_surfaces().await?;
        self.submit_missing_confirmations().await?;
        let mut out = Vec::new();
        for d in self.store.duties().await? {
            // Tests stop the process here (kill -9) to show that a duty committed with its cause
            // (a cost table's version, say) is carried out after a restart.
            fail::fail_point!("before-duty");
            match self.resolve(d.goal_id).await {
                Ok(r) => out.push(r),
                Err(e) => tracing::warn!(goal = d.goal_id, error = %e, "cannot solve the goal; left for the next pass"),
            }
        }
        Ok(out)
    }

    /// Solves again every goal whose inputs changed since its last solution (the nightly pass and
    /// `tolplan reoptimize`): a duty with `reason` is recorded for each first, so that a crash half
    /// way leaves the rest to the next pass.
    pub async fn reoptimize_changed(&self, reason: Reason) -> PlanningResult<Vec<Resolved>> {
        let mut out = Vec::new();
        for row in self.store.goals().await? {
            let (goal, latest) = self.goal_summary(row.id).await?;
            let table = self.cost_table(goal.cost_table_id).await?;
            if latest.is_some_and(|l| l.cost_table_version >= table.version) {
                continue;
            }
            self.store.add_duty(goal.id, reason).await?;
            out.push(self.resolve(goal.id).await?);
        }
        Ok(out)
    }
}
