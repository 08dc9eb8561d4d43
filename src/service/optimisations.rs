//! `/api/optimisations`: goals (a cost table, a target area, the rocket and scenario of the
//! surface) and the versions of their solutions; the trade-off curve of a cost table; and the
//! re-solving of goals when their inputs change (a new cost table version, the nightly run,
//! `tolplan reoptimize`).
//!
//! A goal is answered at once when its surface is fitted; otherwise the surface's runs are jobs and
//! the goal is solved on the first read after they finish. Every solve submits a confirming Monte
//! Carlo run of the chosen mix, an ordinary evaluation (shared with the cache).

use std::collections::BTreeMap;

use axum::Json;
use axum::extract::{Path, Query, State};
use axum::http::StatusCode;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::AppState;
use super::error::ApiError;
use super::evaluation_request::{EvaluationBody, default_samples, default_seed};
use super::json::ApiJson;
use super::routes::{Submitted, job_view, submit};
use super::surfaces::{SurfaceBody, ensure_surface, fitted, surface_json};
use crate::allocation::goal::{AreaKind, GoalSpec, Solution, mix_of_cps, solve_goal, tradeoff};
use crate::cost::CostTable;
use crate::dispersion::EvaluationRequest;
use crate::error::ValidationError;
use crate::flight::Scenario;
use crate::quality::{MeanShifts, Quality, QualityMix};
use crate::store::goals::{GoalRow, NewSolution, SolutionRow};

/// A goal as posted.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalBody {
    #[serde(default)]
    pub name: Option<String>,
    pub cost_table_id: i64,
    pub target_area_m2: f64,
    #[serde(default)]
    pub area_kind: AreaKind,
    #[serde(default)]
    pub confidence: Option<f64>,
    #[serde(default)]
    pub rocket_id: Option<i64>,
    #[serde(default)]
    pub scenario: Scenario,
    /// Rockets per Monte Carlo run of the surface and of the confirmation.
    #[serde(default = "default_samples")]
    pub samples: u64,
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Seed of the confirming run; by default the surface's (the same dice, which checks the
    /// surface's model). Another seed is an independent run, which checks the sampling error too.
    #[serde(default)]
    pub confirm_seed: Option<u64>,
}

impl GoalBody {
    fn spec(&self) -> GoalSpec {
        GoalSpec { target_area_m2: self.target_area_m2, area_kind: self.area_kind, confidence: self.confidence }
    }

    fn surface(&self) -> SurfaceBody {
        SurfaceBody { rocket_id: self.rocket_id, scenario: self.scenario.clone(), samples: self.samples, seed: self.seed }
    }

    fn validate(&self) -> Result<(), ValidationError> {
        self.spec().validate()?;
        // The scenario and sample count as an evaluation checks them.
        EvaluationRequest {
            scenario: self.scenario.clone(),
            mix: QualityMix::uniform(Quality::Low),
            mean_shifts: MeanShifts::default(),
            samples: self.samples,
            seed: self.seed,
        }
        .validate()
    }
}

fn internal(e: impl std::fmt::Display) -> ApiError {
    ApiError::Internal(e.to_string())
}

fn parse<T: serde::de::DeserializeOwned>(text: &str, what: &str) -> Result<T, ApiError> {
    serde_json::from_str(text).map_err(|e| ApiError::Internal(format!("stored {what}: {e}")))
}

/// Why a goal is solved again.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reason {
    Created,
    CostTableChanged,
    Nightly,
    Reoptimize,
}

impl Reason {
    fn as_str(self) -> &'static str {
        match self {
            Reason::Created => "created",
            Reason::CostTableChanged => "cost_table_changed",
            Reason::Nightly => "nightly",
            Reason::Reoptimize => "reoptimize",
        }
    }
}

pub async fn create_goal(State(s): State<AppState>, ApiJson(body): ApiJson<GoalBody>) -> Result<(StatusCode, Json<Value>), ApiError> {
    body.validate()?;
    let name = body.name.as_deref().map(str::trim).unwrap_or("goal");
    if name.is_empty() || name.len() > 200 {
        return Err(ValidationError::new("name", "must be 1 to 200 characters").into());
    }
    if s.store.cost_table(body.cost_table_id).await?.is_none() {
        return Err(ValidationError::new("cost_table_id", format!("no cost table {}", body.cost_table_id)).into());
    }
    let surface_id = ensure_surface(&s, &body.surface()).await?;
    let request = serde_json::to_string(&body).map_err(internal)?;
    let goal = s.store.create_goal(name, body.cost_table_id, surface_id, &request).await?;
    let v = goal_json(&s, goal.id).await?;
    let status = if v["state"] == "solved" { StatusCode::CREATED } else { StatusCode::ACCEPTED };
    Ok((status, Json(v)))
}

pub async fn get_goal(State(s): State<AppState>, Path(id): Path<i64>) -> Result<Json<Value>, ApiError> {
    Ok(Json(goal_json(&s, id).await?))
}

pub async fn list_goals(State(s): State<AppState>) -> Result<Json<Value>, ApiError> {
    let mut out = Vec::new();
    for g in s.store.goals().await? {
        let latest = s.store.latest_solution(g.id).await?;
        let summary = match &latest {
            Some(l) => {
                let sol: Value = parse(&l.solution_json, "solution")?;
                json!({ "version": l.version, "reason": l.reason, "created_at": l.created_at, "cost": sol["cost"], "mix": sol["mix"], "feasible": sol["feasible"], "area_m2": sol["area_m2"] })
            }
            None => Value::Null,
        };
        out.push(json!({ "id": g.id, "name": g.name, "cost_table_id": g.cost_table_id, "surface_id": g.surface_id, "created_at": g.created_at, "latest": summary }));
    }
    Ok(Json(json!({ "optimisations": out })))
}

pub async fn goal_history(State(s): State<AppState>, Path(id): Path<i64>) -> Result<Json<Value>, ApiError> {
    let goal = s.store.goal(id).await?.ok_or_else(|| ApiError::NotFound(format!("no optimisation {id}")))?;
    let body: GoalBody = parse(&goal.request_json, "goal")?;
    let mut versions = Vec::new();
    for row in s.store.solutions(id).await? {
        versions.push(solution_json(&s, &body, &row).await?);
    }
    Ok(Json(json!({ "id": id, "versions": versions })))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TradeoffQuery {
    surface_id: i64,
    #[serde(default)]
    area_kind: AreaKind,
}

pub async fn cost_table_tradeoff(
    State(s): State<AppState>,
    Path(id): Path<i64>,
    query: Result<Query<TradeoffQuery>, axum::extract::rejection::QueryRejection>,
) -> Result<Json<Value>, ApiError> {
    let Query(q) = query.map_err(|e| ApiError::BadRequest { field: None, message: format!("query: {}", e.body_text()) })?;
    let row = s.store.cost_table(id).await?.ok_or_else(|| ApiError::NotFound(format!("no cost table {id}")))?;
    let table: CostTable = parse(&row.table_json, "cost table")?;
    let surface = match s.store.surface(q.surface_id).await? {
        None => return Err(ValidationError::new("surface_id", format!("no surface {}", q.surface_id)).into()),
        Some(_) => fitted(&s, q.surface_id)
            .await?
            .ok_or_else(|| ApiError::Conflict(format!("surface {} is still being computed", q.surface_id)))?,
    };
    let points = tradeoff(&surface, &table, q.area_kind)?;
    Ok(Json(json!({
        "cost_table_id": id, "cost_table_version": row.version, "surface_id": q.surface_id, "area_kind": q.area_kind,
        "currency": table.currency, "points": points,
    })))
}

/// The goal with its latest solution; solves it first when its surface has just been fitted.
async fn goal_json(s: &AppState, id: i64) -> Result<Value, ApiError> {
    let goal = s.store.goal(id).await?.ok_or_else(|| ApiError::NotFound(format!("no optimisation {id}")))?;
    let body: GoalBody = parse(&goal.request_json, "goal")?;
    let mut latest = s.store.latest_solution(id).await?;
    if latest.is_none() {
        latest = solve_and_store(s, &goal, Reason::Created).await?;
    }
    let surface = surface_json(s, goal.surface_id).await?;
    let solution = match &latest {
        Some(row) => solution_json(s, &body, row).await?,
        None => Value::Null,
    };
    let versions = latest.as_ref().map_or(0, |row| row.version);
    Ok(json!({
        "id": goal.id,
        "name": goal.name,
        "created_at": goal.created_at,
        "state": if latest.is_some() { "solved" } else { "waiting_for_surface" },
        "request": serde_json::to_value(&body).map_err(internal)?,
        "cost_table_id": goal.cost_table_id,
        "surface": { "id": goal.surface_id, "state": surface["state"], "runs_done": surface["runs_done"], "runs_total": surface["runs_total"] },
        "versions": versions,
        "solution": solution,
    }))
}

/// One version of a solution, with where its confirming run stands.
async fn solution_json(s: &AppState, body: &GoalBody, row: &SolutionRow) -> Result<Value, ApiError> {
    let solution_value: Value = parse(&row.solution_json, "solution")?;
    let mut evaluation_id = row.confirm_evaluation_id;
    if evaluation_id.is_none() {
        // The first submission was refused (queue full): try again.
        evaluation_id = confirm(s, body, stored_mix(&solution_value)?).await?;
        if let Some(e) = evaluation_id {
            s.store.set_confirmation(row.goal_id, row.version, e).await?;
        }
    }
    let confirmation = match evaluation_id {
        None => json!({ "state": "not_submitted", "evaluation_id": null, "area_m2": null, "confirmed": null }),
        Some(e) => {
            let eval = s.store.evaluation(e).await?.ok_or_else(|| internal(format!("confirming evaluation {e} lost")))?;
            match eval.result_json {
                Some(text) => {
                    let r: Value = parse(&text, "evaluation")?;
                    let key = match body.area_kind {
                        AreaKind::Paper => "area_m2",
                        AreaKind::Ellipse95 => "ellipse95_area_m2",
                    };
                    let area = r["dispersion"][key].as_f64();
                    json!({ "state": "done", "evaluation_id": e, "area_m2": area, "confirmed": area.map(|a| a <= body.target_area_m2) })
                }
                None => {
                    let job = s.store.job_of_evaluation(e).await?;
                    json!({ "state": job.as_ref().map_or("unknown", |j| j.state.as_str()), "evaluation_id": e, "area_m2": null, "confirmed": null, "job": job.map(job_view) })
                }
            }
        }
    };
    let changes: Value = parse(&row.changes_json, "changes")?;
    Ok(json!({
        "version": row.version,
        "reason": row.reason,
        "created_at": row.created_at,
        "cost_table_version": row.cost_table_version,
        "changes": changes,
        "result": solution_value,
        "confirmation": confirmation,
    }))
}

/// The chosen mix of a stored solution, as the Monte Carlo takes it.
fn stored_mix(solution: &Value) -> Result<QualityMix, ApiError> {
    let cps: BTreeMap<String, f64> =
        serde_json::from_value(solution["mix_cp"].clone()).map_err(|e| internal(format!("stored solution: {e}")))?;
    Ok(mix_of_cps(&cps))
}

/// Submits the confirming run of a mix; `None` when the queue is full (tried again on read).
async fn confirm(s: &AppState, body: &GoalBody, mix: QualityMix) -> Result<Option<i64>, ApiError> {
    let eval = EvaluationBody {
        rocket_id: body.rocket_id,
        scenario: body.scenario.clone(),
        mix,
        mean_shifts: MeanShifts::default(),
        samples: body.samples,
        seed: body.seed,
    };
    match submit(s, &eval).await {
        Ok(Submitted::Done(id)) => Ok(Some(id)),
        Ok(Submitted::Pending { evaluation_id, .. }) => Ok(Some(evaluation_id)),
        Err(ApiError::QueueFull { .. }) => Ok(None),
        Err(e) => Err(e),
    }
}

/// What changed against the version before.
fn changes(previous: Option<(&SolutionRow, Value)>, now: &Solution, table_version: i64) -> Value {
    let Some((row, before)) = previous else {
        return json!({ "previous_version": null });
    };
    let mix_changes: Vec<Value> = now
        .mix
        .iter()
        .filter_map(|(step, level)| {
            let old = before["mix"][step].as_str().unwrap_or_default();
            (old != level).then(|| json!({ "step": step, "from": old, "to": level }))
        })
        .collect();
    let cost_before = before["cost"].as_f64();
    json!({
        "previous_version": row.version,
        "cost_table_version_before": row.cost_table_version,
        "cost_table_version_after": table_version,
        "cost_before": cost_before,
        "cost_after": now.cost,
        "cost_change": cost_before.map(|c| now.cost - c),
        "feasible_before": before["feasible"],
        "feasible_after": now.feasible,
        "mix_changes": mix_changes,
    })
}

/// Solves a goal on its surface with the latest version of its cost table and stores the next
/// version; `None` while the surface is still being computed.
pub async fn solve_and_store(s: &AppState, goal: &GoalRow, reason: Reason) -> Result<Option<SolutionRow>, ApiError> {
    let Some(surface) = fitted(s, goal.surface_id).await? else {
        return Ok(None);
    };
    let body: GoalBody = parse(&goal.request_json, "goal")?;
    let row = s.store.cost_table(goal.cost_table_id).await?.ok_or_else(|| internal(format!("cost table {} lost", goal.cost_table_id)))?;
    let table: CostTable = parse(&row.table_json, "cost table")?;
    let spec = body.spec();
    // Milliseconds for the tables of a rocket, but it is CPU work: off the async threads.
    let solution = tokio::task::spawn_blocking(move || solve_goal(&surface, &table, &spec)).await.map_err(internal)??;
    let previous = s.store.latest_solution(goal.id).await?;
    let before = previous.as_ref().map(|p| parse::<Value>(&p.solution_json, "solution")).transpose()?;
    let changes = changes(previous.as_ref().zip(before), &solution, row.version);
    let confirm_id = confirm(s, &body, solution.quality_mix()).await?;
    let text = serde_json::to_string(&solution).map_err(internal)?;
    let new = NewSolution {
        reason: reason.as_str(),
        cost_table_version: row.version,
        solution_json: &text,
        changes_json: &changes.to_string(),
        confirm_evaluation_id: confirm_id,
    };
    Ok(Some(s.store.add_solution(goal.id, &new).await?))
}

/// A goal's inputs changed since its last solution: it has none, or its cost table has a newer
/// version (a fitted surface never changes).
async fn stale(s: &AppState, goal: &GoalRow) -> Result<bool, ApiError> {
    let Some(latest) = s.store.latest_solution(goal.id).await? else {
        return Ok(true);
    };
    let table = s.store.cost_table(goal.cost_table_id).await?;
    Ok(table.is_some_and(|t| t.version != latest.cost_table_version))
}

/// What a re-solve did, per goal.
#[derive(Debug, Clone, Serialize)]
pub struct Resolved {
    pub goal_id: i64,
    pub version: Option<i64>,
    /// `solved`, or `waiting_for_surface`.
    pub outcome: &'static str,
}

async fn resolve(s: &AppState, goals: Vec<GoalRow>, reason: Reason) -> Result<Vec<Resolved>, ApiError> {
    let mut out = Vec::new();
    for g in goals {
        if !stale(s, &g).await? {
            continue;
        }
        let row = solve_and_store(s, &g, reason).await?;
        out.push(Resolved {
            goal_id: g.id,
            version: row.as_ref().map(|r| r.version),
            outcome: if row.is_some() { "solved" } else { "waiting_for_surface" },
        });
    }
    Ok(out)
}

/// Re-solves every goal on a cost table whose inputs changed (after a new version of it).
pub async fn resolve_goals_of_table(s: &AppState, cost_table_id: i64) -> Result<Vec<Resolved>, ApiError> {
    let goals = s.store.goals_of_cost_table(cost_table_id).await?;
    resolve(s, goals, Reason::CostTableChanged).await
}

/// Re-solves every goal whose inputs changed since its last solution (the nightly run and
/// `tolplan reoptimize`).
pub async fn reoptimize_changed(s: &AppState, reason: Reason) -> Result<Vec<Resolved>, ApiError> {
    let goals = s.store.goals().await?;
    resolve(s, goals, reason).await
}
