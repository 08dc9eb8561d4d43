//! The handlers of `/api`, one module per resource. A handler parses the request, calls the
//! planner, and renders its typed answer; it neither reads the store nor branches on its own JSON.

pub mod cost_tables;
pub mod evaluations;
pub mod health;
pub mod jobs;
pub mod optimisations;
pub mod rockets;
pub mod surfaces;

use super::api::views::Page;
use super::error::ApiError;

pub(crate) type ApiResult<T> = Result<T, ApiError>;

/// A created (201) or accepted (202) resource: its status, its `Location` and its body.
pub(crate) type Created<T> = (axum::http::StatusCode, [(axum::http::HeaderName, String); 1], axum::Json<T>);

pub(crate) fn created<T>(status: axum::http::StatusCode, location: String, body: T) -> Created<T> {
    (status, [(axum::http::header::LOCATION, location)], axum::Json(body))
}

/// The API's answer to a route it does not have.
pub async fn not_found() -> ApiError {
    ApiError::NotFound("no such route".into())
}

/// Whether the client asks for CSV (`Accept: text/csv`) rather than JSON, the default.
fn accepts_csv(headers: &axum::http::HeaderMap) -> bool {
    headers.get(axum::http::header::ACCEPT).and_then(|v| v.to_str().ok()).is_some_and(|a| a.contains("text/csv"))
}

/// The id in a resource's path (`/api/jobs/{id}`), refused with a problem naming `id` when it is
/// not a whole number (axum's own rejection is plain text and names no field).
pub struct Id(pub i64);

impl<S: Send + Sync> axum::extract::FromRequestParts<S> for Id {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut axum::http::request::Parts, state: &S) -> Result<Self, ApiError> {
        let axum::extract::Path(raw) = axum::extract::Path::<String>::from_request_parts(parts, state)
            .await
            .map_err(|e| ApiError::BadRequest { field: Some("id".into()), message: format!("id: {}", e.body_text()) })?;
        raw.parse::<i64>().map(Id).map_err(|_| ApiError::BadRequest {
            field: Some("id".into()),
            message: format!("id: a resource id is a whole number, not `{}`", raw.chars().take(40).collect::<String>()),
        })
    }
}

/// A list route's answer: `{"<key>": [the page's items], "next": cursor or null}`, the page read in
/// one query by `fetch`.
async fn list<T, F, Fut>(
    s: &super::AppState,
    query: ListQuery,
    listing: crate::planning::listing::Listing,
    key: &'static str,
    fetch: F,
) -> ApiResult<axum::Json<Page<T>>>
where
    F: FnOnce(crate::planning::Planner, super::pages::PageRequest) -> Fut,
    Fut: std::future::Future<Output = ApiResult<crate::planning::listing::ItemPage<T>>>,
{
    let request = super::pages::page_request(query, listing)?;
    let page = fetch(s.planner.clone(), request).await?;
    Ok(axum::Json(Page { key, items: page.items, next: super::pages::next(request.listing, page.next_after) }))
}

/// A list route's query, or why it could not be read (refused by [`super::pages::page_request`]).
type ListQuery = Result<axum::extract::Query<super::pages::ListQuery>, axum::extract::rejection::QueryRejection>;
