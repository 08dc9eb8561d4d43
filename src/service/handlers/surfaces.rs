//! `/api/surfaces`: a dispersion surface is fitted from its single-error runs and checked against
//! mixed plans; the runs are ordinary evaluation jobs (and share their cache).

use axum::Json;
use axum::extract::State;
use axum::http::StatusCode;

use super::ApiResult;
use crate::planning::records::SurfaceState;
use crate::service::AppState;
use crate::service::api::requests::{ContributionsBody, SurfaceBody};
use crate::service::api::views::{ContributionsView, Page, SurfaceView};
use crate::service::json::ApiJson;

pub async fn create_surface(State(s): State<AppState>, ApiJson(body): ApiJson<SurfaceBody>) -> ApiResult<super::Created<SurfaceView>> {
    let id = s.planner.ensure_surface(&body.try_into()?).await?;
    // A POST may write: a surface whose runs were all cached is fitted here and answered done.
    let surface = s.planner.fit_surface(id).await?;
    let status = if matches!(surface.state, SurfaceState::Done(_)) { StatusCode::OK } else { StatusCode::ACCEPTED };
    Ok(super::created(status, format!("/api/surfaces/{}", surface.id), surface.into()))
}

/// The surfaces, oldest first, a page at a time.
pub async fn list_surfaces(State(s): State<AppState>, q: super::ListQuery) -> ApiResult<Json<Page<SurfaceView>>> {
    super::list(&s, q, crate::planning::listing::Listing::Surfaces, "surfaces", |p, r| async move {
        Ok(p.list_surfaces(r.after, r.limit).await?.map(SurfaceView::from))
    })
    .await
}

pub async fn get_surface(State(s): State<AppState>, super::Id(id): super::Id) -> ApiResult<Json<SurfaceView>> {
    Ok(Json(s.planner.surface(id).await?.into()))
}

/// `POST /api/surfaces/{id}/contributions`: what drives the dispersion of any mix on a fitted
/// surface, each term's share of the range and drift variances and of the area, largest first.
pub async fn contributions(
    State(s): State<AppState>,
    super::Id(id): super::Id,
    ApiJson(body): ApiJson<ContributionsBody>,
) -> ApiResult<Json<ContributionsView>> {
    Ok(Json(ContributionsView::new(id, s.planner.predict(id, &body.mix, body.target_area_m2).await?)))
}
