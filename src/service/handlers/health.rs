//! `GET /api/health`: whether the database answers, and the queue depth; `GET /api/openapi.yaml`: the spec;
//! `GET /api/docs`: the spec in a vendored viewer.

use axum::Json;
use axum::extract::State;

use crate::service::AppState;
use crate::service::api::views::{HealthStatus, HealthView};

pub async fn health(State(s): State<AppState>) -> Json<HealthView> {
    let (database, queue_depth) = s.planner.health().await;
    Json(HealthView { status: if database { HealthStatus::Ok } else { HealthStatus::Degraded }, database, queue_depth })
}

/// The API's contract as built into this binary, so a client can fetch the spec of the server it
/// talks to (no token needed: it holds no data).
pub const OPENAPI_YAML: &str = include_str!("../../../openapi.yaml");

pub async fn openapi() -> impl axum::response::IntoResponse {
    ([(axum::http::header::CONTENT_TYPE, "application/yaml; charset=utf-8")], OPENAPI_YAML)
}

/// The design format's JSON Schema ([`crate::rocket::schema`]), made once. No token needed: it
/// holds no data.
pub async fn design_schema() -> impl axum::response::IntoResponse {
    static SCHEMA: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    let body = SCHEMA.get_or_init(|| crate::rocket::schema::design_schema().to_string());
    ([(axum::http::header::CONTENT_TYPE, "application/schema+json")], body.as_str())
}

/// The spec in a browser: the page `docs.html` of the static files (Swagger UI, vendored under
/// `static/vendor/swagger-ui`, loading `/api/openapi.yaml`), with the static files' ETag and
/// `--static-dir` as for any page file. No token needed, like the spec itself.
pub async fn docs(
    axum::Extension(files): axum::Extension<crate::service::static_files::Files>,
    req: axum::extract::Request,
) -> axum::response::Response {
    let (mut parts, body) = req.into_parts();
    parts.uri = axum::http::Uri::from_static("/docs.html");
    crate::service::static_files::serve(files, axum::extract::Request::from_parts(parts, body)).await
}
