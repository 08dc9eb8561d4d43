//! `/api/cost-tables`: cost tables with their versions, and the trade-off curve of one on a surface.

use axum::Json;
use axum::extract::{Path, Query, State};
use axum::http::StatusCode;
use serde::Deserialize;
use serde_json::{Value, json};

use super::ApiResult;
use crate::allocation::goal::AreaKind;
use crate::cost::CostTable;
use crate::planning::records::CostTableRecord;
use crate::service::AppState;
use crate::service::error::ApiError;
use crate::service::json::ApiJson;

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

fn render(t: &CostTableRecord) -> Value {
    json!({ "id": t.id, "name": t.name, "version": t.version, "created_at": t.created_at, "table": t.table })
}

pub async fn create_cost_table(State(s): State<AppState>, ApiJson(body): ApiJson<CostTableBody>) -> ApiResult<(StatusCode, Json<Value>)> {
    Ok((StatusCode::CREATED, Json(render(&s.planner.create_cost_table(&body.name, &body.table).await?))))
}

/// A new version; every goal on the table is solved again, and the answer is the version this
/// request wrote, with what that did to each goal.
pub async fn update_cost_table(
    State(s): State<AppState>,
    Path(id): Path<i64>,
    ApiJson(body): ApiJson<CostTableUpdate>,
) -> ApiResult<Json<Value>> {
    let (written, resolved) = s.planner.update_cost_table(id, &body.table).await?;
    let mut v = render(&written);
    v["resolved_goals"] = json!(resolved);
    Ok(Json(v))
}

pub async fn get_cost_table(State(s): State<AppState>, Path(id): Path<i64>) -> ApiResult<Json<Value>> {
    Ok(Json(render(&s.planner.cost_table(id).await?)))
}

pub async fn list_cost_tables(State(s): State<AppState>) -> ApiResult<Json<Value>> {
    Ok(Json(json!({ "cost_tables": s.planner.cost_tables().await?.iter().map(render).collect::<Vec<_>>() })))
}

pub async fn cost_table_versions(State(s): State<AppState>, Path(id): Path<i64>) -> ApiResult<Json<Value>> {
    Ok(Json(json!({ "versions": s.planner.cost_table_versions(id).await?.iter().map(render).collect::<Vec<_>>() })))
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
) -> ApiResult<Json<Value>> {
    let Query(q) = query.map_err(|e| ApiError::BadRequest { field: None, message: format!("query: {}", e.body_text()) })?;
    let t = s.planner.tradeoff(id, q.surface_id, q.area_kind).await?;
    Ok(Json(json!({
        "cost_table_id": t.cost_table.id, "cost_table_version": t.cost_table.version, "surface_id": t.surface_id,
        "area_kind": t.area_kind, "currency": t.cost_table.table.currency, "points": t.points,
    })))
}
