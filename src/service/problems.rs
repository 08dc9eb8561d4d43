//! Every error the API sends is a problem document ([`super::error::Problem`]), including the
//! answers that axum and tower-http produce on their own: a method the route does not take (405,
//! empty body), a body over tower-http's limit (413, `text/plain`), a request past the timeout
//! (408, empty), a static file that does not exist (404, empty). This layer rewrites any error
//! response that is not yet a problem into one, keeping its status and headers, and using a
//! plain-text body, when there is one, as the detail.

use axum::body::Body;
use axum::extract::Request;
use axum::http::{HeaderValue, Method, StatusCode, header};
use axum::middleware::Next;
use axum::response::Response;

use super::error::{PROBLEM_JSON, Problem, code_of};

/// Longest plain-text error body kept as the detail, bytes (axum's own are under 200).
const MAX_DETAIL_BYTES: usize = 4096;

pub async fn as_problem(req: Request, next: Next) -> Response {
    let method = req.method().clone();
    let response = next.run(req).await;
    let status = response.status();
    if !(status.is_client_error() || status.is_server_error()) || is_problem(&response) {
        return response;
    }
    let (mut parts, body) = response.into_parts();
    let text = match axum::body::to_bytes(body, MAX_DETAIL_BYTES).await {
        Ok(bytes) if is_plain_text(&parts.headers) => String::from_utf8_lossy(&bytes).trim().to_string(),
        _ => String::new(),
    };
    // Ours where we know better than the layer's words (tower-http's 413 says "length limit
    // exceeded"); axum's own text otherwise (its path and query rejections say what failed).
    let detail = match default_detail(status, &method) {
        Some(ours) => ours,
        None if !text.is_empty() => text,
        None => status.canonical_reason().unwrap_or("the request failed").to_lowercase(),
    };
    let field = (status == StatusCode::METHOD_NOT_ALLOWED).then(|| "method".to_string());
    let problem = Problem::new(status, code_of(status), detail, field).into_response();
    parts.headers.remove(header::CONTENT_LENGTH);
    parts.headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
    let (_, body) = problem.into_parts();
    Response::from_parts(parts, Body::new(body))
}

fn is_problem(r: &Response) -> bool {
    r.headers().get(header::CONTENT_TYPE).is_some_and(|v| v.as_bytes().starts_with(PROBLEM_JSON.as_bytes()))
}

fn is_plain_text(h: &axum::http::HeaderMap) -> bool {
    h.get(header::CONTENT_TYPE).is_some_and(|v| v.as_bytes().starts_with(b"text/plain"))
}

fn default_detail(status: StatusCode, method: &Method) -> Option<String> {
    Some(match status {
        // axum adds `Allow` outside this layer (a router's layers wrap each method's handler).
        StatusCode::METHOD_NOT_ALLOWED => format!("this resource does not take {method}; the Allow header lists the methods it takes"),
        StatusCode::NOT_FOUND => "no such page, file or route".into(),
        StatusCode::REQUEST_TIMEOUT => format!("the request took longer than {} s", super::REQUEST_TIMEOUT_S),
        StatusCode::PAYLOAD_TOO_LARGE => format!("the request body is over the limit of {} bytes", 4 * super::BODY_LIMIT_BYTES),
        _ => return None,
    })
}
