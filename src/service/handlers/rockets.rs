//! `/api/rockets`: stored designs, with the mass properties of the ideal rocket.

use axum::Json;
use axum::extract::State;
use axum::http::StatusCode;

use super::ApiResult;
use crate::rocket::reference_design;
use crate::service::AppState;
use crate::service::api::requests::RocketBody;
use crate::service::api::views::{DesignPreviewView, Page, RocketSummaryView, RocketView};
use crate::service::json::ApiJson;

pub async fn reference_rocket() -> Json<RocketView> {
    Json(RocketView::reference(reference_design()))
}

pub async fn create_rocket(State(s): State<AppState>, ApiJson(body): ApiJson<RocketBody>) -> ApiResult<super::Created<RocketView>> {
    let r = s.planner.create_rocket(body.design).await?;
    Ok(super::created(StatusCode::CREATED, format!("/api/rockets/{}", r.id), r.into()))
}

/// `POST /api/rockets/preview`: the design built as a POST would build it (every check), and its
/// mass points and centres of pressure, without storing it.
pub async fn preview_rocket(State(s): State<AppState>, ApiJson(body): ApiJson<RocketBody>) -> ApiResult<Json<DesignPreviewView>> {
    Ok(Json(DesignPreviewView::of(&s.planner.preview_rocket(body.design).await?)))
}

pub async fn get_rocket(State(s): State<AppState>, super::Id(id): super::Id) -> ApiResult<Json<RocketView>> {
    Ok(Json(s.planner.rocket(id).await?.into()))
}

pub async fn list_rockets(State(s): State<AppState>, q: super::ListQuery) -> ApiResult<Json<Page<RocketSummaryView>>> {
    super::list(&s, q, crate::planning::listing::Listing::Rockets, "rockets", |p, r| async move {
        Ok(p.list_rockets(r.after, r.limit).await?.map(RocketSummaryView::from))
    })
    .await
}
