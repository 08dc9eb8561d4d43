//! `/api/evaluations`: submit a mix (a job, or the stored answer) and read the answer as JSON or
//! CSV.
//!
//! The impacts of a large result are streamed: the store is read [`IMPACTS_PAGE`] rows at a time
//! (a keyset scan, each page its own short query, so a slow reader holds no connection), and each
//! page is written out before the next is read. Many readers of one 100 000-rocket result then hold
//! a page each, not a copy of it. Small finished answers are kept whole in the answer cache.
//!
//! A finished evaluation never changes, so its answers carry a strong `ETag` and
//! `Cache-Control: immutable`, and `If-None-Match` with that tag answers 304 without a body. The
//! tag is a hash of the answer's head (id, time, request, result statistics), which fixes the
//! impacts too: they are the seeded run of that request. JSON and CSV have their own tags.

use axum::Json;
use axum::body::{Body, Bytes};
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};
use futures_util::StreamExt;

use super::ApiResult;
use crate::planning::Planner;
use crate::planning::{ImpactRow, Submitted};
use crate::service::AppState;
use crate::service::answer_cache::MAX_ENTRY_BYTES;
use crate::service::api::requests::EvaluationBody;
use crate::service::api::views::{EvaluationSubmittedView, EvaluationView, Impacts, Page};
use crate::service::conditional::none_match_hits;
use crate::service::error::ApiError;
use crate::service::json::ApiJson;

/// Impacts read from the store and written out at a time.
pub const IMPACTS_PAGE: i64 = 2000;

pub async fn create_evaluation(State(s): State<AppState>, ApiJson(body): ApiJson<EvaluationBody>) -> ApiResult<Response> {
    Ok(match s.planner.submit_evaluation(&body.try_into()?).await? {
        Submitted::Done { evaluation_id } => json_answer(&s, evaluation_id, &HeaderMap::new()).await?,
        Submitted::Pending { evaluation_id, job } => (
            StatusCode::ACCEPTED,
            [(header::LOCATION, format!("/api/evaluations/{evaluation_id}"))],
            Json(EvaluationSubmittedView { evaluation_id, job: job.into() }),
        )
            .into_response(),
    })
}

/// A finished answer may be kept a year (the practical "forever" of RFC 9111) and never revalidated.
const IMMUTABLE_CACHE_CONTROL: &str = "public, max-age=31536000, immutable";

/// The strong entity tag of a finished answer in `format` (`json` or `csv`), from its head.
fn etag_of(head: &[u8], format: &str) -> String {
    use sha2::Digest;
    let digest = sha2::Sha256::digest(head);
    let hex: String = digest[..12].iter().map(|b| format!("{b:02x}")).collect();
    format!("\"{format}-{hex}\"")
}

/// The headers of a finished answer, on its 200 and on a 304.
fn immutable_headers(response: &mut Response, etag: &str) {
    let h = response.headers_mut();
    if let Ok(v) = header::HeaderValue::from_str(etag) {
        h.insert(header::ETAG, v);
    }
    h.insert(header::CACHE_CONTROL, header::HeaderValue::from_static(IMMUTABLE_CACHE_CONTROL));
    h.insert(header::VARY, header::HeaderValue::from_static("accept"));
}

/// A finished answer, or 304 when the client holds it already.
fn finished(headers: &HeaderMap, etag: &str, body: impl FnOnce() -> Response) -> Response {
    if none_match_hits(headers, etag) {
        return unchanged(etag);
    }
    let mut response = body();
    immutable_headers(&mut response, etag);
    response
}

/// 304 Not Modified for a finished answer (RFC 9110 §15.4.5: with its ETag and caching headers).
fn unchanged(etag: &str) -> Response {
    let mut response = StatusCode::NOT_MODIFIED.into_response();
    immutable_headers(&mut response, etag);
    response
}

/// The evaluations, oldest first, a page at a time, each without its impacts.
pub async fn list_evaluations(State(s): State<AppState>, q: super::ListQuery) -> ApiResult<Json<Page<EvaluationView>>> {
    super::list(&s, q, crate::planning::listing::Listing::Evaluations, "evaluations", |p, r| async move {
        Ok(p.list_evaluations(r.after, r.limit).await?.map(|e| EvaluationView::new(e, Impacts::Null)))
    })
    .await
}

fn encode(v: &impl serde::Serialize) -> ApiResult<Vec<u8>> {
    serde_json::to_vec(v).map_err(|e| ApiError::Internal(e.to_string()))
}

fn json_impact(out: &mut Vec<u8>, i: &ImpactRow, first: bool) {
    if !first {
        out.push(b',');
    }
    // An ImpactRow of numbers always serialises.
    let _ = serde_json::to_writer(&mut *out, i);
}

fn csv_impact(out: &mut Vec<u8>, i: &ImpactRow, _first: bool) {
    use std::io::Write;
    let _ = writeln!(out, "{},{},{},{}", i.sample, i.range_m, i.drift_m, i.time_s);
}

/// The answer's bytes as a stream: `prefix`, every impact written by `row`, then `suffix`, read
/// from the store page by page. Fused: the gzip encoder of the compression layer polls a body once
/// more after its end, and an unfused `unfold` panics there (a streamed answer read with
/// `Accept-Encoding: gzip` was cut off at its end; found by schemathesis).
fn impacts_body(
    planner: Planner,
    id: i64,
    prefix: Vec<u8>,
    suffix: &'static [u8],
    row: fn(&mut Vec<u8>, &ImpactRow, bool),
) -> impl futures_util::Stream<Item = Result<Bytes, std::io::Error>> {
    struct Page {
        planner: Planner,
        after: Option<i64>,
        prefix: Option<Vec<u8>>,
        ended: bool,
    }
    let start = Page { planner, after: None, prefix: Some(prefix), ended: false };
    futures_util::stream::unfold(start, move |mut p| async move {
        if p.ended {
            return None;
        }
        let mut out = p.prefix.take().unwrap_or_default();
        let first = p.after.is_none();
        let rows = match p.planner.impacts_after(id, p.after.unwrap_or(-1), IMPACTS_PAGE).await {
            Ok(rows) => rows,
            Err(e) => {
                // The status line is sent already: all that is left is to break the body off.
                tracing::error!(evaluation = id, error = %e, "cannot read impacts");
                return Some((Err(std::io::Error::other(e.to_string())), Page { ended: true, ..p }));
            }
        };
        for (k, i) in rows.iter().enumerate() {
            row(&mut out, i, first && k == 0);
        }
        p.after = Some(rows.last().map_or(i64::MAX, |i| i.sample));
        if (rows.len() as i64) < IMPACTS_PAGE {
            out.extend_from_slice(suffix);
            p.ended = true;
        }
        Some((Ok(Bytes::from(out)), p))
    })
    .fuse()
}

/// Collects a body stream (for a small answer).
async fn collect(stream: impl futures_util::Stream<Item = Result<Bytes, std::io::Error>>) -> ApiResult<Bytes> {
    let mut out = Vec::new();
    let mut stream = std::pin::pin!(stream);
    while let Some(chunk) = stream.next().await {
        out.extend_from_slice(&chunk.map_err(|e| ApiError::Internal(e.to_string()))?);
    }
    Ok(Bytes::from(out))
}

fn json_response(body: Body) -> Response {
    ([(header::CONTENT_TYPE, "application/json")], body).into_response()
}

/// The JSON answer: whole (and cached) when finished and small, streamed when large.
async fn json_answer(s: &AppState, id: i64, headers: &HeaderMap) -> ApiResult<Response> {
    if let Some(cached) = s.answers.get(id) {
        return Ok(finished(headers, &cached.etag, || json_response(Body::from(cached.body))));
    }
    let e = s.planner.evaluation(id).await?;
    let samples = e.request.samples;
    if e.result.is_none() {
        let mut response = json_response(Body::from(encode(&EvaluationView::new(e, Impacts::Null))?));
        response.headers_mut().insert(header::CACHE_CONTROL, header::HeaderValue::from_static("no-cache"));
        return Ok(response);
    }
    let mut prefix = encode(&EvaluationView::new(e, Impacts::Streamed))?;
    let etag = etag_of(&prefix, "json");
    if none_match_hits(headers, &etag) {
        return Ok(unchanged(&etag));
    }
    // `{..."result":{...}}` → `{..."result":{...},"impacts":[`
    prefix.pop();
    prefix.extend_from_slice(br#","impacts":["#);
    let body = impacts_body(s.planner.clone(), id, prefix, b"]}", json_impact);
    // About 90 bytes an impact: answers that fit the cache are built whole and kept.
    if samples.saturating_mul(100) <= MAX_ENTRY_BYTES as u64 {
        let bytes = collect(body).await?;
        s.answers.put(id, bytes.clone(), etag.clone());
        return Ok(finished(headers, &etag, || json_response(Body::from(bytes))));
    }
    Ok(finished(headers, &etag, || json_response(Body::from_stream(body))))
}

pub async fn get_evaluation(State(s): State<AppState>, super::Id(id): super::Id, headers: HeaderMap) -> ApiResult<Response> {
    if !super::accepts_csv(&headers) {
        return json_answer(&s, id, &headers).await;
    }
    let head = EvaluationView::new(s.planner.evaluation(id).await?, Impacts::Streamed);
    let done = head.done();
    let body = impacts_body(s.planner.clone(), id, b"sample,range_m,drift_m,time_s\n".to_vec(), b"", csv_impact);
    let csv = || ([(header::CONTENT_TYPE, "text/csv; charset=utf-8")], Body::from_stream(body)).into_response();
    if !done {
        return Ok(csv());
    }
    Ok(finished(&headers, &etag_of(&encode(&head)?, "csv"), csv))
}
