//! The handlers of `/api`, one module per resource. A handler parses the request, calls the
//! planner, and renders its typed answer; it neither reads the store nor branches on its own JSON.

pub mod cost_tables;
pub mod evaluations;
pub mod health;
pub mod jobs;
pub mod optimisations;
pub mod rockets;
pub mod surfaces;

use super::error::ApiError;

pub(crate) type ApiResult<T> = Result<T, ApiError>;

/// The API's answer to a route it does not have.
pub async fn not_found() -> ApiError {
    ApiError::NotFound("no such route".into())
}

/// Whether the client asks for CSV (`Accept: text/csv`) rather than JSON, the default.
fn accepts_csv(headers: &axum::http::HeaderMap) -> bool {
    headers.get(axum::http::header::ACCEPT).and_then(|v| v.to_str().ok()).is_some_and(|a| a.contains("text/csv"))
}
