//! The one error type of the API and its JSON body, `{"error": {"status", "code", "message", "field"}}`.
//! Internal details are logged, never sent.

use axum::Json;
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
    /// 413: the body is over the size limit.
    PayloadTooLarge,
    /// 429: the job queue is full; retry after this many seconds.
    QueueFull { retry_after_s: u64 },
    /// 500: something on our side; the message is logged only.
    Internal(String),
}

#[derive(Serialize)]
struct Body<'a> {
    error: Detail<'a>,
}

#[derive(Serialize)]
struct Detail<'a> {
    status: u16,
    code: &'a str,
    message: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    field: Option<String>,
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
            PlanningError::QueueFull => ApiError::QueueFull { retry_after_s: QUEUE_RETRY_AFTER_S },
            PlanningError::Internal(detail) => ApiError::Internal(detail),
        }
    }
}

/// Seconds a client is told to wait before retrying a refused submission (a batch of 50 rockets
/// takes well under a second, so a slot is likely free by then).
pub const QUEUE_RETRY_AFTER_S: u64 = 5;

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let retry_after = match &self {
            ApiError::QueueFull { retry_after_s } => Some(HeaderValue::from(*retry_after_s)),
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
            ApiError::PayloadTooLarge => {
                (StatusCode::PAYLOAD_TOO_LARGE, "payload_too_large", "the request body is over the limit".into(), None)
            }
            ApiError::QueueFull { .. } => (StatusCode::TOO_MANY_REQUESTS, "queue_full", "the job queue is full; retry later".into(), None),
            ApiError::Internal(detail) => {
                tracing::error!(%detail, "internal error");
                (StatusCode::INTERNAL_SERVER_ERROR, "internal", "internal error".into(), None)
            }
        };
        let mut response = (status, Json(Body { error: Detail { status: status.as_u16(), code, message, field } })).into_response();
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
