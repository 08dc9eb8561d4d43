//! `/api/measurement-sets`: the engineer's measured parts per design, with versions, and each
//! version's capability report.

use axum::Json;
use axum::extract::rejection::QueryRejection;
use axum::extract::{FromRequest, Query, Request, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};

use super::ApiResult;
use crate::error::ValidationError;
use crate::planning::measurements::MeasurementInput;
use crate::planning::records::MeasurementSetRecord;
use crate::service::AppState;
use crate::service::api::requests::{MeasurementCsvQuery, MeasurementSetBody, MeasurementSetUpdate, VersionQuery};
use crate::service::api::views::{MeasurementSetSummaryView, MeasurementSetVersionsView, MeasurementSetView, Page};
use crate::service::error::ApiError;
use crate::service::json::ApiJson;

/// A version's entity tag: `"v3"` for version 3 (strong: a version's data never change).
fn etag(r: &MeasurementSetRecord) -> (header::HeaderName, String) {
    (header::ETAG, format!("\"v{}\"", r.version))
}

fn query<T>(q: Result<Query<T>, QueryRejection>) -> Result<T, ApiError> {
    q.map(|Query(q)| q).map_err(|e| ApiError::BadRequest { field: None, message: format!("query: {}", e.body_text()) })
}

/// A new set from JSON (`{"name", "rocket_id", "measurements"}`) or CSV (`text/csv`, with
/// `?name=…&rocket_id=…`). Refused whole, with the row and column of the first bad value, before
/// anything is stored.
pub async fn create_measurement_set(
    State(s): State<AppState>,
    q: Result<Query<MeasurementCsvQuery>, QueryRejection>,
    req: Request,
) -> ApiResult<Response> {
    let q = query(q)?;
    let (name, rocket_id, input) = if super::is_csv(&req) {
        let name = q.name.ok_or_else(|| ValidationError::new("name", "give the set's name in the query (?name=...) with a CSV body"))?;
        let rocket_id = q
            .rocket_id
            .ok_or_else(|| ValidationError::new("rocket_id", "give the design's id in the query (&rocket_id=...) with a CSV body"))?;
        (name, rocket_id, MeasurementInput::Csv(super::csv_text(req).await?))
    } else {
        let ApiJson(body) = ApiJson::<MeasurementSetBody>::from_request(req, &()).await?;
        (body.name, body.rocket_id, MeasurementInput::Json(body.measurements))
    };
    let r = s.planner.create_measurement_set(&name, rocket_id, input).await?;
    let tag = etag(&r);
    let mut response =
        super::created(StatusCode::CREATED, format!("/api/measurement-sets/{}", r.id), MeasurementSetView::from(r)).into_response();
    response.headers_mut().insert(tag.0, tag.1.parse().map_err(|_| ApiError::Internal("an ETag".into()))?);
    Ok(response)
}

/// A new version (JSON `{"measurements"}` or CSV), checked against the set's design; `If-Match`
/// guards against a lost update as for cost tables.
pub async fn update_measurement_set(State(s): State<AppState>, super::Id(id): super::Id, req: Request) -> ApiResult<Response> {
    let if_match = super::if_match(req.headers())?;
    let input = if super::is_csv(&req) {
        MeasurementInput::Csv(super::csv_text(req).await?)
    } else {
        MeasurementInput::Json(ApiJson::<MeasurementSetUpdate>::from_request(req, &()).await?.0.measurements)
    };
    let r = s.planner.update_measurement_set(id, input, if_match.as_deref()).await?;
    Ok(([etag(&r)], Json(MeasurementSetView::from(r))).into_response())
}

/// The latest version (or `?version=N`) with its capability report, as JSON, or the data as the
/// long CSV layout for `Accept: text/csv`.
pub async fn get_measurement_set(
    State(s): State<AppState>,
    super::Id(id): super::Id,
    q: Result<Query<VersionQuery>, QueryRejection>,
    headers: HeaderMap,
) -> ApiResult<Response> {
    let r = s.planner.measurement_set(id, query(q)?.version).await?;
    if super::accepts_csv(&headers) {
        let disposition = format!("attachment; filename=\"measurement-set-{}-v{}.csv\"", r.id, r.version);
        return Ok((
            [(header::CONTENT_TYPE, "text/csv; charset=utf-8".to_string()), (header::CONTENT_DISPOSITION, disposition)],
            crate::capability::data::to_csv(&r.set, &r.characteristics),
        )
            .into_response());
    }
    Ok(([etag(&r)], Json(MeasurementSetView::from(r))).into_response())
}

pub async fn list_measurement_sets(State(s): State<AppState>, q: super::ListQuery) -> ApiResult<Json<Page<MeasurementSetSummaryView>>> {
    super::list(&s, q, crate::planning::listing::Listing::MeasurementSets, "measurement_sets", |p, r| async move {
        Ok(p.list_measurement_sets(r.after, r.limit).await?.map(MeasurementSetSummaryView::from))
    })
    .await
}

pub async fn measurement_set_versions(State(s): State<AppState>, super::Id(id): super::Id) -> ApiResult<Json<MeasurementSetVersionsView>> {
    let versions = s.planner.measurement_set_versions(id).await?.into_iter().map(MeasurementSetSummaryView::from).collect();
    Ok(Json(MeasurementSetVersionsView { versions }))
}
