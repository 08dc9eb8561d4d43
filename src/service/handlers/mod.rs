//! The handlers of `/api`, one module per resource. A handler parses the request, calls the
//! planner, and renders its typed answer; it neither reads the store nor branches on its own JSON.

pub mod calibrations;
pub mod cost_tables;
pub mod evaluations;
pub mod health;
pub mod imports;
pub mod jobs;
pub mod measurement_sets;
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

/// The versions an `If-Match` header accepts (`"v3"`, a list, or `*` for any), RFC 9110 §13.1.1.
/// None without the header; a tag that is not one of ours matches no version.
pub(crate) fn if_match(headers: &axum::http::HeaderMap) -> Result<Option<Vec<i64>>, ApiError> {
    let Some(v) = headers.get(axum::http::header::IF_MATCH) else { return Ok(None) };
    let v = v.to_str().map_err(|_| ApiError::BadRequest { field: Some("If-Match".into()), message: "If-Match must be ASCII".into() })?;
    if v.trim() == "*" {
        return Ok(None);
    }
    let versions = v
        .split(',')
        .map(str::trim)
        .map(|tag| tag.strip_prefix('"').and_then(|t| t.strip_suffix('"')).and_then(|t| t.strip_prefix('v')).and_then(|n| n.parse().ok()));
    // A weak tag (W/"v3") never matches under If-Match's strong comparison; nor does a foreign one.
    Ok(Some(versions.map(|n| n.unwrap_or(-1)).collect()))
}

pub(crate) fn is_csv(req: &axum::extract::Request) -> bool {
    req.headers()
        .get(axum::http::header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<mime::Mime>().ok())
        .is_some_and(|m| m.type_() == mime::TEXT && m.subtype() == mime::CSV)
}

/// A CSV body as text: UTF-8, within the body limit (413 beyond it).
pub(crate) async fn csv_text(req: axum::extract::Request) -> Result<String, ApiError> {
    body_text(req, "a CSV body must be UTF-8").await
}

/// A body as text, within the body limit (413 beyond it); `not_utf8` is the message when it is
/// not UTF-8.
pub(crate) async fn body_text(req: axum::extract::Request, not_utf8: &str) -> Result<String, ApiError> {
    use axum::extract::FromRequest;
    let bytes = axum::body::Bytes::from_request(req, &()).await.map_err(|e| {
        if e.status() == axum::http::StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::PayloadTooLarge
        } else {
            ApiError::BadRequest { field: None, message: format!("cannot read the body: {e}") }
        }
    })?;
    String::from_utf8(bytes.to_vec()).map_err(|_| ApiError::BadRequest { field: None, message: not_utf8.into() })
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
