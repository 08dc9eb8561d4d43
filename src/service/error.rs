//! The one error type of the API and its body, an RFC 9457 problem (`application/problem+json`):
//! `{"type": "about:blank", "title", "status", "detail", "code", "field"}`, where `title` is the
//! status's reason phrase (RFC 9457 §4.2.1 for `about:blank`), `detail` says what was wrong in the
//! user's words, and `code` (a stable machine name) and `field` (the JSON path or parameter at
//! fault) are our extension members. Internal details are logged, never sent.

use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;

use crate::error::ValidationError;
use crate::planning::PlanningError;

#[derive(Debug)]
pub enum ApiError {
    /// 400: the body is not JSON of the right shape (the field is the JSON path).
    BadRequest { field: Option<String>, message: String },
    /// 422: the input is well-formed but breaks a rule.
    Invalid(ValidationError),
    /// 401: a token is required and was missing or wrong.
    Unauthorized,
    /// 404: no such resource.
    NotFound(String),
    /// 409: the resource is not in a state that allows it.
    Conflict(String),
    /// 410: the resource was there and is gone for good in this form (an evaluation's dropped
    /// impacts; the detail says how to have them again).
    Gone(String),
    /// 412: an `If-Match` names a version that is no longer the current one.
    PreconditionFailed(String),
    /// 413: the body is over the size limit.
    PayloadTooLarge,
    /// 429: the job queue is full; retry after this many seconds.
    QueueFull { retry_after_s: u64 },
    /// 503: the database is out of reach for now; retry after [`UNAVAILABLE_RETRY_AFTER_S`]. The
    /// detail is logged only.
    Unavailable(String),
    /// 500: something on our side; the message is logged only.
    Internal(String),
}

/// The media type of every error body.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// An RFC 9457 problem document.
#[derive(Serialize)]
pub struct Problem<'a> {
    #[serde(rename = "type")]
    kind: &'static str,
    title: &'static str,
    status: u16,
    detail: String,
    code: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    field: Option<String>,
}

impl<'a> Problem<'a> {
    pub fn new(status: StatusCode, code: &'a str, detail: String, field: Option<String>) -> Self {
        Problem { kind: "about:blank", title: status.canonical_reason().unwrap_or("Error"), status: status.as_u16(), detail, code, field }
    }

    /// The problem as a response with its status and media type.
    pub fn into_response(self) -> Response {
        let status = StatusCode::from_u16(self.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
        let body = serde_json::to_vec(&self).unwrap_or_default();
        (status, [(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON))], body).into_response()
    }
}

/// Our `code` for a status that reaches the client without an [`ApiError`] (axum's and
/// tower-http's own answers, see [`super::problems`]; hyper's, see `super::socket`).
pub fn code_of(status: StatusCode) -> &'static str {
    match status {
        StatusCode::BAD_REQUEST => "bad_request",
        StatusCode::UNAUTHORIZED => "unauthorized",
        StatusCode::NOT_FOUND => "not_found",
        StatusCode::METHOD_NOT_ALLOWED => "method_not_allowed",
        StatusCode::NOT_ACCEPTABLE => "not_acceptable",
        StatusCode::REQUEST_TIMEOUT => "request_timeout",
        StatusCode::CONFLICT => "conflict",
        StatusCode::GONE => "gone",
        StatusCode::PRECONDITION_FAILED => "precondition_failed",
        StatusCode::PAYLOAD_TOO_LARGE => "payload_too_large",
        StatusCode::URI_TOO_LONG => "uri_too_long",
        StatusCode::UNSUPPORTED_MEDIA_TYPE => "unsupported_media_type",
        StatusCode::UNPROCESSABLE_ENTITY => "invalid",
        StatusCode::TOO_MANY_REQUESTS => "queue_full",
        StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE => "header_too_large",
        StatusCode::SERVICE_UNAVAILABLE => "unavailable",
        s if s.is_server_error() => "internal",
        _ => "error",
    }
}

impl From<ValidationError> for ApiError {
    fn from(e: ValidationError) -> Self {
        ApiError::Invalid(e)
    }
}

impl From<PlanningError> for ApiError {
    fn from(e: PlanningError) -> Self {
        match e {
            PlanningError::Invalid(v) => ApiError::Invalid(v),
            PlanningError::NotFound(what) => ApiError::NotFound(what),
            PlanningError::Conflict(why) => ApiError::Conflict(why),
            e @ PlanningError::Stale { .. } => ApiError::PreconditionFailed(e.to_string()),
            PlanningError::QueueFull => ApiError::QueueFull { retry_after_s: QUEUE_RETRY_AFTER_S },
            PlanningError::Unavailable(detail) => ApiError::Unavailable(detail),
            PlanningError::Internal(detail) => ApiError::Internal(detail),
        }
    }
}

/// Seconds a client is told to wait before retrying a refused submission (a batch of 50 rockets
/// takes well under a second, so a slot is likely free by then).
pub const QUEUE_RETRY_AFTER_S: u64 = 5;
/// `Retry-After` of a 503 while the database is out of reach, s.
pub const UNAVAILABLE_RETRY_AFTER_S: u64 = 2;

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let retry_after = match &self {
            ApiError::QueueFull { retry_after_s } => Some(HeaderValue::from(*retry_after_s)),
            ApiError::Unavailable(_) => Some(HeaderValue::from(UNAVAILABLE_RETRY_AFTER_S)),
            _ => None,
        };
        let (status, code, message, field) = match self {
            ApiError::BadRequest { field, message } => (StatusCode::BAD_REQUEST, "bad_request", message, field),
            ApiError::Invalid(e) => (StatusCode::UNPROCESSABLE_ENTITY, "invalid", format!("{}: {}", e.field, e.rule), Some(e.field)),
            ApiError::Unauthorized => {
                (StatusCode::UNAUTHORIZED, "unauthorized", "this route needs the header Authorization: Bearer <token>".into(), None)
            }
            ApiError::NotFound(what) => (StatusCode::NOT_FOUND, "not_found", what, None),
            ApiError::Conflict(why) => (StatusCode::CONFLICT, "conflict", why, None),
            ApiError::Gone(why) => (StatusCode::GONE, "gone", why, None),
            ApiError::PreconditionFailed(why) => (StatusCode::PRECONDITION_FAILED, "precondition_failed", why, Some("If-Match".into())),
            ApiError::PayloadTooLarge => {
                (StatusCode::PAYLOAD_TOO_LARGE, "payload_too_large", "the request body is over the limit".into(), None)
            }
            ApiError::QueueFull { .. } => (StatusCode::TOO_MANY_REQUESTS, "queue_full", "the job queue is full; retry later".into(), None),
            ApiError::Unavailable(detail) => {
                tracing::warn!(%detail, "the database is unavailable");
                (StatusCode::SERVICE_UNAVAILABLE, "unavailable", "the database is unavailable; retry later".into(), None)
            }
            ApiError::Internal(detail) => {
                tracing::error!(%detail, "internal error");
                (StatusCode::INTERNAL_SERVER_ERROR, "internal", "internal error".into(), None)
            }
        };
        let mut response = Problem::new(status, code, message, field).into_response();
        if let Some(v) = retry_after {
            response.headers_mut().insert(header::RETRY_AFTER, v);
        }
        if status == StatusCode::UNAUTHORIZED {
            // RFC 6750 §3: a 401 names the scheme the client must use.
            response.headers_mut().insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer realm=\"tolplan\""));
        }
        response
    }
}
