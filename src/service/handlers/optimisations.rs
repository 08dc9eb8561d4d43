//! `/api/optimisations`: goals (a cost table, a target area, the rocket and scenario of the
//! surface) and the versions of their solutions, each with where its confirming run stands.

use axum::Json;
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};

use super::ApiResult;
use crate::planning::goals::{IDEMPOTENCY_KEY, MAX_IDEMPOTENCY_KEY_LEN};
use crate::service::AppState;
use crate::service::api::requests::GoalBody;
use crate::service::api::views::{GoalSummaryView, GoalView, HistoryView, Page, SolutionView};
use crate::service::error::ApiError;
use crate::service::json::ApiJson;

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
    let (g, replayed) = s.planner.create_goal(&body.try_into()?, key.as_deref()).await?;
    let status = if g.latest.is_some() { StatusCode::CREATED } else { StatusCode::ACCEPTED };
    let location = format!("/api/optimisations/{}", g.goal.id);
    let mut response = super::created(status, location, GoalView::from(g)).into_response();
    if replayed {
        response.headers_mut().insert("idempotent-replayed", axum::http::HeaderValue::from_static("true"));
    }
    Ok(response)
}

pub async fn get_goal(State(s): State<AppState>, super::Id(id): super::Id) -> ApiResult<Json<GoalView>> {
    Ok(Json(s.planner.goal(id).await?.into()))
}

pub async fn list_goals(State(s): State<AppState>, q: super::ListQuery) -> ApiResult<Json<Page<GoalSummaryView>>> {
    super::list(&s, q, crate::planning::listing::Listing::Goals { cost_table_id: None }, "optimisations", |p, r| async move {
        Ok(p.list_goals(r.cost_table_id(), r.after, r.limit).await?.map(|(g, latest)| GoalSummaryView::new(g, latest.as_ref())))
    })
    .await
}

pub async fn goal_history(State(s): State<AppState>, super::Id(id): super::Id) -> ApiResult<Json<HistoryView>> {
    let versions = s.planner.history(id).await?.into_iter().map(SolutionView::from).collect();
    Ok(Json(HistoryView { id, versions }))
}
