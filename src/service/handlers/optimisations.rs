//! `/api/optimisations`: goals (a cost table, a target area, the rocket and scenario of the
//! surface) and the versions of their solutions, each with where its confirming run stands.

use axum::Json;
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use serde_json::{Value, json};

use super::ApiResult;
use super::jobs::job_view;
use crate::planning::goals::{IDEMPOTENCY_KEY, MAX_IDEMPOTENCY_KEY_LEN};
use crate::planning::records::SolutionRecord;
use crate::planning::requests::GoalBody;
use crate::planning::{GoalStatus, SolutionStatus};
use crate::service::AppState;
use crate::service::error::ApiError;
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

/// The `Idempotency-Key` of a request, checked: 1 to 255 visible ASCII characters.
fn idempotency_key(headers: &HeaderMap) -> ApiResult<Option<String>> {
    let Some(v) = headers.get(IDEMPOTENCY_KEY) else { return Ok(None) };
    let key = v.to_str().ok().filter(|k| (1..=MAX_IDEMPOTENCY_KEY_LEN).contains(&k.len()) && k.bytes().all(|b| b.is_ascii_graphic()));
    key.map(|k| Some(k.to_string())).ok_or_else(|| ApiError::BadRequest {
        field: Some(IDEMPOTENCY_KEY.into()),
        message: format!("{IDEMPOTENCY_KEY}: must be 1 to {MAX_IDEMPOTENCY_KEY_LEN} visible ASCII characters (a UUID will do)"),
    })
}

/// 201 when solved at once (its surface was cached), 202 while its surface is computed. With an
/// `Idempotency-Key` seen before with the same body: the goal that request made, marked
/// `Idempotent-Replayed: true`; with another body: 422.
pub async fn create_goal(State(s): State<AppState>, headers: HeaderMap, ApiJson(body): ApiJson<GoalBody>) -> ApiResult<Response> {
    let key = idempotency_key(&headers)?;
    let (g, replayed) = s.planner.create_goal(&body, key.as_deref()).await?;
    let status = if g.latest.is_some() { StatusCode::CREATED } else { StatusCode::ACCEPTED };
    let location = format!("/api/optimisations/{}", g.goal.id);
    let mut response = super::created(status, location, render_goal(g)).into_response();
    if replayed {
        response.headers_mut().insert("idempotent-replayed", axum::http::HeaderValue::from_static("true"));
    }
    Ok(response)
}

pub async fn get_goal(State(s): State<AppState>, super::Id(id): super::Id) -> ApiResult<Json<Value>> {
    Ok(Json(render_goal(s.planner.goal(id).await?)))
}

fn summary(l: &SolutionRecord) -> Value {
    json!({ "version": l.version, "reason": l.reason, "created_at": l.created_at, "cost": l.result.cost, "mix": l.result.mix, "feasible": l.result.feasible, "area_m2": l.result.area_m2 })
}

pub async fn list_goals(State(s): State<AppState>, q: super::ListQuery) -> ApiResult<Json<Value>> {
    super::list(&s, q, crate::planning::listing::Listing::Goals { cost_table_id: None }, "optimisations", |p, id| async move {
        let (g, latest) = p.goal_summary(id).await?;
        Ok(json!({ "id": g.id, "name": g.name, "cost_table_id": g.cost_table_id, "surface_id": g.surface_id, "created_at": g.created_at, "latest": latest.as_ref().map(summary) }))
    })
    .await
}

pub async fn goal_history(State(s): State<AppState>, super::Id(id): super::Id) -> ApiResult<Json<Value>> {
    let versions: Vec<Value> = s.planner.history(id).await?.into_iter().map(render_solution).collect();
    Ok(Json(json!({ "id": id, "versions": versions })))
}
