//! `/api/optimisations`: goals (a cost table, a target area, the rocket and scenario of the
//! surface) and the versions of their solutions, each with where its confirming run stands.

use axum::Json;
use axum::extract::{Path, State};
use axum::http::StatusCode;
use serde_json::{Value, json};

use super::ApiResult;
use super::jobs::job_view;
use crate::planning::records::SolutionRecord;
use crate::planning::requests::GoalBody;
use crate::planning::{GoalStatus, SolutionStatus};
use crate::service::AppState;
use crate::service::json::ApiJson;

fn render_solution(s: SolutionStatus) -> Value {
    let r = s.record;
    let c = s.confirmation;
    let mut confirmation =
        json!({ "state": c.state, "evaluation_id": c.evaluation_id, "area_m2": c.area_m2, "confirmed": c.confirmed, "verdict": c.verdict });
    if let Some(job) = c.job {
        confirmation["job"] = json!(job_view(job));
    }
    json!({
        "version": r.version,
        "reason": r.reason,
        "created_at": r.created_at,
        "cost_table_version": r.cost_table_version,
        "round": r.round,
        "changes": r.changes,
        "result": r.result,
        "confirmation": confirmation,
    })
}

/// `solved`, `solving` (the surface is done and the first solution is being written) or
/// `waiting_for_surface`.
fn render_goal(g: GoalStatus) -> Value {
    let state = match (&g.latest, g.surface_done) {
        (Some(_), _) => "solved",
        (None, true) => "solving",
        (None, false) => "waiting_for_surface",
    };
    let versions = g.latest.as_ref().map_or(0, |l| l.record.version);
    json!({
        "id": g.goal.id,
        "name": g.goal.name,
        "created_at": g.goal.created_at,
        "state": state,
        "request": g.goal.request,
        "cost_table_id": g.goal.cost_table_id,
        "surface": { "id": g.goal.surface_id, "state": if g.surface_done { "done" } else { "computing" }, "runs_done": g.surface_runs_done, "runs_total": g.surface_runs_total },
        "versions": versions,
        "solution": g.latest.map(render_solution),
    })
}

/// 201 when solved at once (its surface was cached), 202 while its surface is computed.
pub async fn create_goal(State(s): State<AppState>, ApiJson(body): ApiJson<GoalBody>) -> ApiResult<(StatusCode, Json<Value>)> {
    let g = s.planner.create_goal(&body).await?;
    let status = if g.latest.is_some() { StatusCode::CREATED } else { StatusCode::ACCEPTED };
    Ok((status, Json(render_goal(g))))
}

pub async fn get_goal(State(s): State<AppState>, Path(id): Path<i64>) -> ApiResult<Json<Value>> {
    Ok(Json(render_goal(s.planner.goal(id).await?)))
}

fn summary(l: &SolutionRecord) -> Value {
    json!({ "version": l.version, "reason": l.reason, "created_at": l.created_at, "cost": l.result.cost, "mix": l.result.mix, "feasible": l.result.feasible, "area_m2": l.result.area_m2 })
}

pub async fn list_goals(State(s): State<AppState>) -> ApiResult<Json<Value>> {
    let items: Vec<Value> = s
        .planner
        .goals()
        .await?
        .iter()
        .map(|(g, latest)| {
            json!({ "id": g.id, "name": g.name, "cost_table_id": g.cost_table_id, "surface_id": g.surface_id, "created_at": g.created_at, "latest": latest.as_ref().map(summary) })
        })
        .collect();
    Ok(Json(json!({ "optimisations": items })))
}

pub async fn goal_history(State(s): State<AppState>, Path(id): Path<i64>) -> ApiResult<Json<Value>> {
    let versions: Vec<Value> = s.planner.history(id).await?.into_iter().map(render_solution).collect();
    Ok(Json(json!({ "id": id, "versions": versions })))
}
