//! The handlers of `/api`.

use axum::Json;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::AppState;
use super::error::ApiError;
use super::evaluation_request::{EvaluationBody, StoredRequest, sha256_hex};
use super::json::ApiJson;
use crate::cost::CostTable;
use crate::rocket::{Rocket, RocketDesign, reference_design};
use crate::store::jobs::JobRow;

type ApiResult<T> = Result<T, ApiError>;

pub async fn health(State(s): State<AppState>) -> ApiResult<Json<Value>> {
    let database = s.store.ping().await;
    let queue_depth = if database { s.store.queue_depth().await.ok() } else { None };
    Ok(Json(json!({ "status": if database { "ok" } else { "degraded" }, "database": database, "queue_depth": queue_depth })))
}

fn mass_summary(rocket: &Rocket) -> Value {
    let m = rocket.ideal_at_ignition();
    json!({
        "mass_kg": m.mass_kg,
        "cg_from_nose_m": -m.cg_m.x,
        "ix_kg_m2": m.inertia_kg_m2[(0, 0)],
        "iy_kg_m2": m.inertia_kg_m2[(1, 1)],
        "iz_kg_m2": m.inertia_kg_m2[(2, 2)],
    })
}

pub async fn reference_rocket() -> Json<Value> {
    let d = reference_design();
    let summary = Rocket::new(d.clone()).map(|r| mass_summary(&r)).unwrap_or(Value::Null);
    Json(json!({ "id": null, "name": d.name, "design": d, "mass_properties": summary }))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RocketBody {
    design: RocketDesign,
}

fn rocket_json(id: i64, created_at: &str, design: &RocketDesign) -> ApiResult<Value> {
    let rocket = Rocket::new(design.clone())?;
    Ok(json!({ "id": id, "name": design.name, "created_at": created_at, "design": design, "mass_properties": mass_summary(&rocket) }))
}

pub async fn create_rocket(State(s): State<AppState>, ApiJson(body): ApiJson<RocketBody>) -> ApiResult<(StatusCode, Json<Value>)> {
    let rocket = Rocket::new(body.design.clone()).map_err(|e| crate::error::ValidationError::new(format!("design.{}", e.field), e.rule))?;
    let text = serde_json::to_string(&rocket.design).map_err(|e| ApiError::Internal(e.to_string()))?;
    let id = s.store.insert_rocket(&rocket.design.name, &text, &sha256_hex(&text)).await?;
    let row = s.store.rocket(id).await?.ok_or_else(|| ApiError::Internal("stored rocket not found".into()))?;
    Ok((StatusCode::CREATED, Json(rocket_json(id, &row.created_at, &rocket.design)?)))
}

pub fn parse_design(json: &str) -> ApiResult<RocketDesign> {
    serde_json::from_str(json).map_err(|e| ApiError::Internal(format!("stored design: {e}")))
}

pub async fn get_rocket(State(s): State<AppState>, Path(id): Path<i64>) -> ApiResult<Json<Value>> {
    let row = s.store.rocket(id).await?.ok_or_else(|| ApiError::NotFound(format!("no rocket {id}")))?;
    Ok(Json(rocket_json(row.id, &row.created_at, &parse_design(&row.design_json)?)?))
}

pub async fn list_rockets(State(s): State<AppState>) -> ApiResult<Json<Value>> {
    let rows = s.store.rockets().await?;
    let items: Vec<Value> = rows.iter().map(|r| json!({ "id": r.id, "name": r.name, "created_at": r.created_at })).collect();
    Ok(Json(json!({ "rockets": items })))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostTableBody {
    name: String,
    table: CostTable,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostTableUpdate {
    table: CostTable,
}

fn cost_table_json(row: &crate::store::cost_tables::CostTableRow) -> ApiResult<Value> {
    let table: Value = serde_json::from_str(&row.table_json).map_err(|e| ApiError::Internal(e.to_string()))?;
    Ok(json!({ "id": row.id, "name": row.name, "version": row.version, "created_at": row.created_at, "table": table }))
}

fn check_table(t: &CostTable) -> ApiResult<String> {
    t.validate().map_err(|e| crate::error::ValidationError::new(format!("table.{}", e.field), e.rule))?;
    serde_json::to_string(t).map_err(|e| ApiError::Internal(e.to_string()))
}

pub async fn create_cost_table(State(s): State<AppState>, ApiJson(body): ApiJson<CostTableBody>) -> ApiResult<(StatusCode, Json<Value>)> {
    if body.name.trim().is_empty() {
        return Err(crate::error::ValidationError::new("name", "must not be empty").into());
    }
    let text = check_table(&body.table)?;
    let row = s.store.create_cost_table(body.name.trim(), &text).await?;
    Ok((StatusCode::CREATED, Json(cost_table_json(&row)?)))
}

pub async fn update_cost_table(
    State(s): State<AppState>,
    Path(id): Path<i64>,
    ApiJson(body): ApiJson<CostTableUpdate>,
) -> ApiResult<Json<Value>> {
    let text = check_table(&body.table)?;
    let row = s.store.add_cost_table_version(id, &text).await?.ok_or_else(|| ApiError::NotFound(format!("no cost table {id}")))?;
    // Every goal on the table is solved again with the new version.
    let resolved = super::optimisations::resolve_goals_of_table(&s, id).await?;
    let mut v = cost_table_json(&row)?;
    v["resolved_goals"] = serde_json::to_value(resolved).map_err(|e| ApiError::Internal(e.to_string()))?;
    Ok(Json(v))
}

pub async fn get_cost_table(State(s): State<AppState>, Path(id): Path<i64>) -> ApiResult<Json<Value>> {
    let row = s.store.cost_table(id).await?.ok_or_else(|| ApiError::NotFound(format!("no cost table {id}")))?;
    Ok(Json(cost_table_json(&row)?))
}

pub async fn list_cost_tables(State(s): State<AppState>) -> ApiResult<Json<Value>> {
    let rows = s.store.cost_tables().await?;
    Ok(Json(json!({ "cost_tables": rows.iter().map(cost_table_json).collect::<ApiResult<Vec<_>>>()? })))
}

pub async fn cost_table_versions(State(s): State<AppState>, Path(id): Path<i64>) -> ApiResult<Json<Value>> {
    let rows = s.store.cost_table_versions(id).await?;
    if rows.is_empty() {
        return Err(ApiError::NotFound(format!("no cost table {id}")));
    }
    Ok(Json(json!({ "versions": rows.iter().map(cost_table_json).collect::<ApiResult<Vec<_>>>()? })))
}

/// A job as the API shows it, with an estimate of the time left.
#[derive(Serialize)]
pub struct JobView {
    #[serde(flatten)]
    job: JobRow,
    progress: f64,
    seconds_left: Option<f64>,
}

pub fn job_view(job: JobRow) -> JobView {
    let progress = if job.samples_total > 0 { job.samples_done as f64 / job.samples_total as f64 } else { 0.0 };
    // The rate so far since the job started; none until a batch has committed.
    let seconds_left = match (job.started_at_s, job.state.as_str()) {
        (Some(start), "running") if job.samples_done > 0 => {
            Some((crate::store::now_s() - start).max(0.0) / job.samples_done as f64 * (job.samples_total - job.samples_done) as f64)
        }
        (_, "done") => Some(0.0),
        _ => None,
    };
    JobView { job, progress, seconds_left }
}

/// The design of a stored rocket, or the reference design when `rocket_id` is absent.
pub async fn design_of(s: &AppState, rocket_id: Option<i64>) -> ApiResult<RocketDesign> {
    match rocket_id {
        None => Ok(reference_design()),
        Some(id) => {
            let row =
                s.store.rocket(id).await?.ok_or_else(|| crate::error::ValidationError::new("rocket_id", format!("no rocket {id}")))?;
            parse_design(&row.design_json)
        }
    }
}

/// Where a submitted evaluation stands.
pub enum Submitted {
    /// Computed before: its id.
    Done(i64),
    /// Queued or running as this job.
    Pending { evaluation_id: i64, job: JobRow },
}

/// Submits an evaluation: finds it stored (by the key of its canonical inputs), requeues it when its
/// last job failed or was cancelled, or stores it with a new job.
pub async fn submit(s: &AppState, body: &EvaluationBody) -> ApiResult<Submitted> {
    let request = StoredRequest::new(body, design_of(s, body.rocket_id).await?)?;
    let key = request.key();
    if let Some(existing) = s.store.evaluation_by_key(&key).await? {
        if existing.result_json.is_some() {
            return Ok(Submitted::Done(existing.id));
        }
        let job = match s.store.job_of_evaluation(existing.id).await?.filter(|j| j.state == "queued" || j.state == "running") {
            Some(j) => j,
            None => {
                let job_id = s.store.requeue_evaluation(existing.id, existing.samples).await?;
                s.wake.notify_waiters();
                s.store.job(job_id).await?.ok_or_else(|| ApiError::Internal("job vanished".into()))?
            }
        };
        return Ok(Submitted::Pending { evaluation_id: existing.id, job });
    }
    if s.store.queue_depth().await? >= s.max_queue as i64 {
        return Err(ApiError::QueueFull { retry_after_s: 5 });
    }
    let text = serde_json::to_string(&request).map_err(|e| ApiError::Internal(e.to_string()))?;
    let (evaluation_id, job_id) = s.store.create_evaluation(&key, &text, request.samples as i64).await?;
    s.wake.notify_waiters();
    let job = s.store.job(job_id).await?.ok_or_else(|| ApiError::Internal("job vanished".into()))?;
    Ok(Submitted::Pending { evaluation_id, job })
}

pub async fn create_evaluation(State(s): State<AppState>, ApiJson(body): ApiJson<EvaluationBody>) -> ApiResult<Response> {
    Ok(match submit(&s, &body).await? {
        Submitted::Done(id) => (StatusCode::OK, Json(evaluation_json(&s, id).await?)).into_response(),
        Submitted::Pending { evaluation_id, job } => {
            (StatusCode::ACCEPTED, Json(json!({ "evaluation_id": evaluation_id, "job": job_view(job) }))).into_response()
        }
    })
}

async fn evaluation_json(s: &AppState, id: i64) -> ApiResult<Value> {
    let e = s.store.evaluation(id).await?.ok_or_else(|| ApiError::NotFound(format!("no evaluation {id}")))?;
    let job = s.store.job_of_evaluation(id).await?;
    let request: Value = serde_json::from_str(&e.request_json).map_err(|e| ApiError::Internal(e.to_string()))?;
    let result: Option<Value> =
        e.result_json.as_deref().map(serde_json::from_str).transpose().map_err(|e| ApiError::Internal(e.to_string()))?;
    let impacts = if result.is_some() { Some(s.store.impacts(id).await?) } else { None };
    let state = job.as_ref().map_or("unknown", |j| j.state.as_str()).to_string();
    Ok(json!({
        "id": e.id,
        "state": if result.is_some() { "done".to_string() } else { state },
        "created_at": e.created_at,
        "request": { "mix": request["mix"], "scenario": request["scenario"], "samples": request["samples"], "seed": request["seed"], "rocket_id": request["rocket_id"], "model_version": request["model_version"] },
        "job": job.map(job_view),
        "result": result,
        "impacts": impacts,
    }))
}

pub async fn get_evaluation(State(s): State<AppState>, Path(id): Path<i64>, headers: HeaderMap) -> ApiResult<Response> {
    let wants_csv = headers.get(header::ACCEPT).and_then(|v| v.to_str().ok()).is_some_and(|a| a.contains("text/csv"));
    if wants_csv {
        s.store.evaluation(id).await?.ok_or_else(|| ApiError::NotFound(format!("no evaluation {id}")))?;
        let mut csv = String::from("sample,range_m,drift_m,time_s\n");
        for i in s.store.impacts(id).await? {
            csv.push_str(&format!("{},{},{},{}\n", i.sample, i.range_m, i.drift_m, i.time_s));
        }
        return Ok(([(header::CONTENT_TYPE, "text/csv; charset=utf-8")], csv).into_response());
    }
    if let Some(body) = s.done_evaluations.get(id) {
        return Ok(([(header::CONTENT_TYPE, "application/json")], body).into_response());
    }
    let v = evaluation_json(&s, id).await?;
    let body = axum::body::Bytes::from(serde_json::to_vec(&v).map_err(|e| ApiError::Internal(e.to_string()))?);
    // A finished evaluation never changes again: keep its answer.
    if v["state"] == "done" {
        s.done_evaluations.put(id, body.clone());
    }
    Ok(([(header::CONTENT_TYPE, "application/json")], body).into_response())
}

pub async fn list_jobs(State(s): State<AppState>) -> ApiResult<Json<Value>> {
    let jobs: Vec<JobView> = s.store.jobs(100).await?.into_iter().map(job_view).collect();
    Ok(Json(json!({ "jobs": jobs })))
}

pub async fn get_job(State(s): State<AppState>, Path(id): Path<i64>) -> ApiResult<Json<JobView>> {
    Ok(Json(job_view(s.store.job(id).await?.ok_or_else(|| ApiError::NotFound(format!("no job {id}")))?)))
}

pub async fn cancel_job(State(s): State<AppState>, Path(id): Path<i64>) -> ApiResult<Json<JobView>> {
    let before = s.store.job(id).await?.ok_or_else(|| ApiError::NotFound(format!("no job {id}")))?;
    if !matches!(before.state.as_str(), "queued" | "running") {
        return Err(ApiError::Conflict(format!("job {id} is {} and cannot be cancelled", before.state)));
    }
    let after = s.store.cancel_job(id).await?.ok_or_else(|| ApiError::NotFound(format!("no job {id}")))?;
    Ok(Json(job_view(after)))
}

/// What a progress stream has sent so far.
struct Watch {
    store: crate::store::Store,
    id: i64,
    last: Option<(String, i64)>,
    finished: bool,
}

/// Live progress of a job as server-sent events: a `progress` event (the job as JSON) whenever its
/// state or samples done change, checked every 250 ms, ending after the event of a finished, failed
/// or cancelled job.
pub async fn job_events(
    State(s): State<AppState>,
    Path(id): Path<i64>,
) -> ApiResult<Sse<impl futures_util::Stream<Item = Result<Event, std::convert::Infallible>>>> {
    s.store.job(id).await?.ok_or_else(|| ApiError::NotFound(format!("no job {id}")))?;
    let watch = Watch { store: s.store.clone(), id, last: None, finished: false };
    let stream = futures_util::stream::unfold(watch, |mut w| async move {
        if w.finished {
            return None;
        }
        loop {
            let job = w.store.job(w.id).await.ok().flatten()?;
            let key = (job.state.clone(), job.samples_done);
            if w.last.as_ref() != Some(&key) {
                w.finished = !matches!(job.state.as_str(), "queued" | "running");
                w.last = Some(key);
                let event = Event::default().event("progress").json_data(job_view(job)).unwrap_or_default();
                return Some((Ok(event), w));
            }
            tokio::time::sleep(std::time::Duration::from_millis(250)).await;
        }
    });
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()))
}

pub async fn not_found() -> ApiError {
    ApiError::NotFound("no such route".into())
}
