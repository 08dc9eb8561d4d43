//! `GET /api/health`: whether the database answers, and the queue depth.

use axum::Json;
use axum::extract::State;
use serde_json::{Value, json};

use crate::service::AppState;

pub async fn health(State(s): State<AppState>) -> Json<Value> {
    let (database, queue_depth) = s.planner.health().await;
    Json(json!({ "status": if database { "ok" } else { "degraded" }, "database": database, "queue_depth": queue_depth }))
}
