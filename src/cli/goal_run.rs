//! The goal workflow of the command line: the planner's own (surface, solve, confirm, correct),
//! on a temporary store with one job worker, driven until the goal is settled. `optimize`'s target
//! goals and its requirement sheets both run it, so the command line and the service answer a
//! goal alike.

use std::collections::BTreeMap;
use std::time::Duration;

use tokio_util::sync::CancellationToken;
use tolplan::capability::mix::MeasuredRef;
use tolplan::cost::CostTable;
use tolplan::dispersion::surface::Surface;
use tolplan::planning::commands::{MeasuredPlan, SetGoal};
use tolplan::planning::measurements::MeasurementInput;
use tolplan::planning::{ConfirmationState, GoalStatus, Planner, PlanningError, SolutionStatus};
use tolplan::rocket::RocketDesign;

use super::CliError;

/// Rockets per batch of the temporary store's jobs.
const CLI_BATCH_SAMPLES: u64 = 500;

/// How long the driver waits for the worker between two looks at the goal.
const POLL: Duration = Duration::from_millis(20);

/// What the planner answered: the fitted surface and every version of the goal's solution,
/// oldest first (each a correction round's but the last).
pub struct Answer {
    pub surface: Surface,
    pub versions: Vec<SolutionStatus>,
}

/// Refuses to wait on a surface one of whose runs failed (a rocket that cannot fly, say): its goal
/// is never solved.
async fn failed_run(planner: &Planner, surface_id: i64) -> Result<(), PlanningError> {
    for run in planner.store().surface_runs(surface_id).await?.iter().filter(|r| r.result_json.is_none()) {
        if let Some(job) = planner.evaluation(run.evaluation_id).await?.job.filter(|j| j.state == tolplan::planning::JobState::Failed) {
            return Err(PlanningError::Internal(format!("a run of the surface failed: {}", job.error.unwrap_or_default())));
        }
    }
    Ok(())
}

/// Stores the design and the table in a temporary store, sets the goal, and runs one job worker
/// beside the duty pass until the goal is settled: solved, and (unless `--no-confirm`) its latest
/// version's confirming run done with no correction round due.
pub async fn solve(goal: SetGoal, design: Option<RocketDesign>, table: CostTable, how: How<'_>) -> Result<Answer, CliError> {
    solve_measured(goal, design, table, None, how).await
}

/// [`solve`], with measured processes: the measurements stored as a set of the design (the
/// reference rocket's when none is given), and each `characteristic → level` of `measured` a
/// measured process of the goal priced as that level.
pub async fn solve_measured(
    mut goal: SetGoal,
    design: Option<RocketDesign>,
    table: CostTable,
    measured: Option<(MeasurementInput, BTreeMap<String, String>)>,
    how: How<'_>,
) -> Result<Answer, CliError> {
    let scratch = Scratch::open().await?;
    let planner = &scratch.planner;
    let design = match (design, &measured) {
        (None, Some(_)) => Some(tolplan::rocket::reference_design()),
        (d, _) => d,
    };
    if let Some(d) = design {
        goal.surface.rocket_id = Some(planner.create_rocket(d).await.map_err(how.fail)?.id);
    }
    if let (Some((input, levels)), Some(rocket_id)) = (measured, goal.surface.rocket_id) {
        let set = planner.create_measurement_set("optimize", rocket_id, input).await.map_err(how.fail)?;
        goal.measured = levels
            .into_iter()
            .map(|(name, level)| {
                let source = MeasuredRef { measured: set.id, version: None, level: Some(level) };
                (name, MeasuredPlan { source, resolved: None })
            })
            .collect();
    }
    goal.cost_table_id = planner.create_cost_table("optimize", &table).await.map_err(how.fail)?.id;
    let settled = settle(planner, goal, how).await;
    scratch.close().await;
    settled
}

/// How the driver reports: quietly (`--json`), waiting for the confirming run or not
/// (`--no-confirm`), and the command line's names for the planner's errors.
#[derive(Clone, Copy)]
pub struct How<'a> {
    pub quiet: bool,
    pub no_confirm: bool,
    pub fail: &'a dyn Fn(PlanningError) -> CliError,
}

/// A temporary store with its planner and one job worker, removed when dropped.
struct Scratch {
    _dir: tempfile::TempDir,
    pub planner: Planner,
    shutdown: CancellationToken,
    worker: tokio::task::JoinHandle<()>,
}

impl Scratch {
    pub async fn open() -> Result<Scratch, CliError> {
        let dir = tempfile::Builder::new()
            .prefix("tolplan-optimize-")
            .tempdir()
            .map_err(|e| CliError::Failed(format!("cannot make a temporary store: {e}")))?;
        let planner = Planner::open(&dir.path().join("goal.db"), usize::MAX)
            .await
            .map_err(|e| CliError::Failed(format!("cannot open the temporary store: {e}")))?
            // One worker, nobody to share with: batches of 500 rockets (the service's 50 spread a
            // run over its workers) cost 20 fewer commits a run. The impacts do not depend on it.
            .with_batch_samples(CLI_BATCH_SAMPLES);
        let shutdown = CancellationToken::new();
        let worker = tokio::spawn(tolplan::runtime::worker::worker(
            planner.clone(),
            tolplan::runtime::worker::worker_name(0),
            tolplan::runtime::worker::DEFAULT_LEASE_S,
            shutdown.clone(),
        ));
        Ok(Scratch { _dir: dir, planner, shutdown, worker })
    }

    /// Stops the worker (the store goes with the value).
    pub async fn close(self) {
        self.shutdown.cancel();
        let _ = self.worker.await;
    }
}

/// Sets the goal and carries out its duties until it is settled (see [`solve`]); on stderr, the
/// surface's runs as they finish.
async fn settle(planner: &Planner, goal: SetGoal, how: How<'_>) -> Result<Answer, CliError> {
    let fail = how.fail;
    let (created, _) = planner.create_goal(&goal, None).await.map_err(fail)?;
    // Every condition's surface (the goal's one for a target), as the goal stored them: a failed
    // run of any of them leaves the goal unsolved.
    let mut surface_ids = Vec::new();
    for fit in created.goal.request.surfaces() {
        surface_ids.push(planner.ensure_surface(&fit).await.map_err(fail)?);
    }
    let id = created.goal.id;
    let duties = planner.duties_added();
    let mut runs_shown = 0;
    loop {
        planner.discharge_duties().await.map_err(fail)?;
        let GoalStatus { goal: record, surface_runs_done, surface_runs_total, latest, .. } = planner.goal(id).await.map_err(fail)?;
        if !how.quiet && surface_runs_done > runs_shown {
            runs_shown = surface_runs_done;
            eprintln!("surface: run {surface_runs_done} of {surface_runs_total} done");
        }
        if latest.is_none() {
            for &s in &surface_ids {
                failed_run(planner, s).await.map_err(fail)?;
            }
        }
        let settled = match latest.as_ref().map(|l| l.confirmation.state) {
            None | Some(ConfirmationState::NotSubmitted | ConfirmationState::Queued | ConfirmationState::Running) => {
                how.no_confirm && latest.is_some()
            }
            Some(ConfirmationState::Done) => {
                how.no_confirm || planner.store().duty(id).await.map_err(|e| CliError::Failed(e.to_string()))?.is_none()
            }
            Some(state @ (ConfirmationState::Failed | ConfirmationState::Cancelled)) => {
                let why = latest.and_then(|l| l.confirmation.job).and_then(|j| j.error).unwrap_or_default();
                return Err(CliError::Failed(format!("the confirming run {state:?}: {why}")));
            }
        };
        if settled {
            let surface = planner
                .fitted(record.surface_id)
                .await
                .map_err(fail)?
                .ok_or_else(|| CliError::Failed("the surface is not fitted".into()))?;
            return Ok(Answer { surface, versions: planner.history(id).await.map_err(fail)? });
        }
        tokio::select! {
            _ = duties.notified() => {}
            _ = tokio::time::sleep(POLL) => {}
        }
    }
}
