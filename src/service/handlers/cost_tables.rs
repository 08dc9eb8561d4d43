//! `/api/cost-tables`: cost tables with their versions, and the trade-off curve of one on a surface.

use axum::Json;
use axum::extract::rejection::QueryRejection;
use axum::extract::{FromRequest, Query, Request, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};

use super::ApiResult;
use crate::cost::CostTable;
use crate::planning::records::CostTableRecord;
use crate::service::AppState;
use crate::service::api::requests::{CostTableBody, CostTableUpdate, CsvQuery, TradeoffQuery};
use crate::service::api::views::{CostTableVersionsView, CostTableView, Page, TradeoffView};
use crate::service::error::ApiError;
use crate::service::json::ApiJson;

/// A version's entity tag: `"v3"` for version 3 (strong: a version's table never changes).
fn etag(t: &CostTableRecord) -> (header::HeaderName, String) {
    (header::ETAG, format!("\"v{}\"", t.version))
}

fn query(q: Result<Query<CsvQuery>, QueryRejection>) -> Result<CsvQuery, ApiError> {
    q.map(|Query(q)| q).map_err(|e| ApiError::BadRequest { field: None, message: format!("query: {}", e.body_text()) })
}

/// A CSV body (`text/csv`, see [`crate::cost::from_csv`]) as a table.
async fn csv_table(req: Request, currency: Option<&str>) -> Result<CostTable, ApiError> {
    let text = super::csv_text(req).await?;
    Ok(crate::cost::from_csv(&text, currency)?)
}

/// A new table from JSON (`{"name", "table"}`) or CSV (`text/csv`, with `?name=…` and, unless the
/// file has a currency column, `&currency=…`).
pub async fn create_cost_table(State(s): State<AppState>, q: Result<Query<CsvQuery>, QueryRejection>, req: Request) -> ApiResult<Response> {
    let q = query(q)?;
    let (name, table) = if super::is_csv(&req) {
        let name = q.name.clone().ok_or_else(|| {
            ApiError::Invalid(crate::error::ValidationError::new("name", "give the table's name in the query (?name=...) with a CSV body"))
        })?;
        (name, csv_table(req, q.currency.as_deref()).await?)
    } else {
        let ApiJson(body) = ApiJson::<CostTableBody>::from_request(req, &()).await?;
        (body.name, body.table)
    };
    let t = s.planner.create_cost_table(&name, &table).await?;
    let mut response =
        super::created(StatusCode::CREATED, format!("/api/cost-tables/{}", t.id), CostTableView::from(t.clone())).into_response();
    let (name, value) = etag(&t);
    response.headers_mut().insert(name, value.parse().map_err(|_| ApiError::Internal("an ETag".into()))?);
    Ok(response)
}

/// A new version (JSON `{"table"}` or CSV), committed with every goal on the table given the duty
/// to be solved again; the answer is the version this request wrote and those goals, which the duty
/// pass re-solves (a client waits for a goal's solution to carry the version).
pub async fn update_cost_table(
    State(s): State<AppState>,
    super::Id(id): super::Id,
    q: Result<Query<CsvQuery>, QueryRejection>,
    req: Request,
) -> ApiResult<Response> {
    let q = query(q)?;
    let if_match = super::if_match(req.headers())?;
    let table = if super::is_csv(&req) {
        csv_table(req, q.currency.as_deref()).await?
    } else {
        ApiJson::<CostTableUpdate>::from_request(req, &()).await?.0.table
    };
    let (written, goals) = s.planner.update_cost_table(id, &table, if_match.as_deref()).await?;
    let tag = etag(&written);
    Ok(([tag], Json(CostTableView { goals_to_solve: Some(goals), ..written.into() })).into_response())
}

/// The latest version, as JSON, or as CSV for `Accept: text/csv`.
pub async fn get_cost_table(State(s): State<AppState>, super::Id(id): super::Id, headers: HeaderMap) -> ApiResult<Response> {
    let t = s.planner.cost_table(id).await?;
    if super::accepts_csv(&headers) {
        let disposition = format!("attachment; filename=\"cost-table-{}-v{}.csv\"", t.id, t.version);
        return Ok((
            [(header::CONTENT_TYPE, "text/csv; charset=utf-8".to_string()), (header::CONTENT_DISPOSITION, disposition)],
            crate::cost::to_csv(&t.table),
        )
            .into_response());
    }
    Ok(([etag(&t)], Json(CostTableView::from(t))).into_response())
}

pub async fn list_cost_tables(State(s): State<AppState>, q: super::ListQuery) -> ApiResult<Json<Page<CostTableView>>> {
    super::list(&s, q, crate::planning::listing::Listing::CostTables, "cost_tables", |p, r| async move {
        Ok(p.list_cost_tables(r.after, r.limit).await?.map(CostTableView::from))
    })
    .await
}

pub async fn cost_table_versions(State(s): State<AppState>, super::Id(id): super::Id) -> ApiResult<Json<CostTableVersionsView>> {
    Ok(Json(CostTableVersionsView { versions: s.planner.cost_table_versions(id).await?.into_iter().map(CostTableView::from).collect() }))
}

pub async fn cost_table_tradeoff(
    State(s): State<AppState>,
    super::Id(id): super::Id,
    query: Result<Query<TradeoffQuery>, QueryRejection>,
) -> ApiResult<Json<TradeoffView>> {
    let Query(q) = query.map_err(|e| ApiError::BadRequest { field: None, message: format!("query: {}", e.body_text()) })?;
    Ok(Json(s.planner.tradeoff(id, q.surface_id, q.area_kind).await?.into()))
}
