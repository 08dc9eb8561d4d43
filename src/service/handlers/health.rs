//! `GET /api/health`: whether the database answers, and the queue depth; `GET /api/openapi.yaml`: the spec.

use axum::Json;
use axum::extract::State;
use serde_json::{Value, json};

use crate::service::AppState;

pub async fn health(State(s): State<AppState>) -> Json<Value> {
    let (database, queue_depth) = s.planner.health().await;
    Json(json!({ "status": if database { "ok" } else { "degraded" }, "database": database, "queue_depth": queue_depth }))
}

/// The API's contract as built into this binary, so a client can fetch the spec of the server it
/// talks to (no token needed: it holds no data).
pub const OPENAPI_YAML: &str = include_str!("../../../openapi.yaml");

pub async fn openapi() -> impl axum::response::IntoResponse {
    ([(axum::http::header::CONTENT_TYPE, "application/yaml; charset=utf-8")], OPENAPI_YAML)
}
