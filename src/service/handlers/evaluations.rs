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
//!
//! To a request that takes gzip, a finished answer (JSON or CSV, of any size) is sent gzipped from
//! the answer cache, with `Content-Encoding: gzip`, so that the compression layer leaves it alone:
//! the gzip is made once, by the first reader, while the others wait for it, where the layer
//! compressed every read again (and made different bytes each time under one strong tag). Its tag
//! is the plain one with the coding added on the way out (`service::conditional`). An answer still
//! being computed is compressed by the layer as before.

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
use crate::service::answer_cache::{Cached, Form, MAX_ENTRY_BYTES};
use crate::service::api::requests::EvaluationBody;
use crate::service::api::views::{EvaluationSubmittedView, EvaluationView, Impacts, Page};
use crate::service::coding::{gzip, takes_gzip};
use crate::service::conditional::none_match_hits;
use crate::service::error::ApiError;
use crate::service::json::ApiJson;

/// Impacts read from the store and written out at a time.
pub const IMPACTS_PAGE: i64 = 2000;

pub async fn create_evaluation(State(s): State<AppState>, ApiJson(body): ApiJson<EvaluationBody>) -> ApiResult<Response> {
    let mix = s.planner.plain_mix(&body.mix, body.rocket_id).await?;
    Ok(match s.planner.submit_evaluation(&body.command(mix)?).await? {
        Submitted::Done { evaluation_id } => answer(&s, evaluation_id, Format::Json, &HeaderMap::new()).await?,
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

/// The headers of a finished answer, on its 200 and on a 304. It varies with `Accept` (JSON or
/// CSV) and `Accept-Encoding` (gzip or not), whoever codes it.
fn immutable_headers(response: &mut Response, etag: &str) {
    let h = response.headers_mut();
    if let Ok(v) = header::HeaderValue::from_str(etag) {
        h.insert(header::ETAG, v);
    }
    h.insert(header::CACHE_CONTROL, header::HeaderValue::from_static(IMMUTABLE_CACHE_CONTROL));
    h.insert(header::VARY, header::HeaderValue::from_static("accept, accept-encoding"));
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

/// Why the CSV of evaluation `id`, whose impacts were dropped at `when`, is gone, and how to have
/// it again.
fn pruned(id: i64, when: &str, job: Option<&crate::service::api::views::JobView>) -> String {
    let flying = match job.filter(|j| j.state.is_active()) {
        Some(j) => format!("; job {} is flying them now", j.id),
        None => String::new(),
    };
    format!(
        "the impacts of evaluation {id} were dropped at {when} by the retention policy (serve --keep-days, tolplan prune); \
         its statistics are kept (the JSON answer); POST its request to /api/evaluations again to fly them: the same impacts, \
         byte for byte{flying}"
    )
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

/// The two media types of an answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Json,
    Csv,
}

impl Format {
    fn name(self) -> &'static str {
        match self {
            Format::Json => "json",
            Format::Csv => "csv",
        }
    }

    fn gzip_form(self) -> Form {
        match self {
            Format::Json => Form::JsonGzip,
            Format::Csv => Form::CsvGzip,
        }
    }

    /// An answer's response in this format, `Content-Encoding: gzip` when `gzipped`.
    fn response(self, body: Body, gzipped: bool) -> Response {
        let media = match self {
            Format::Json => "application/json",
            Format::Csv => "text/csv; charset=utf-8",
        };
        let mut response = ([(header::CONTENT_TYPE, media)], body).into_response();
        if gzipped {
            response.headers_mut().insert(header::CONTENT_ENCODING, header::HeaderValue::from_static("gzip"));
        }
        response
    }

    /// The whole answer of evaluation `id`, read from the store page by page; `head` is the JSON
    /// view without its impacts (the CSV has a fixed head of its own).
    fn body(
        self,
        planner: &Planner,
        id: i64,
        mut head: Vec<u8>,
    ) -> impl futures_util::Stream<Item = Result<Bytes, std::io::Error>> + use<> {
        match self {
            Format::Json => {
                // `{..."result":{...}}` → `{..."result":{...},"impacts":[`
                head.pop();
                head.extend_from_slice(br#","impacts":["#);
                impacts_body(planner.clone(), id, head, b"]}", json_impact)
            }
            Format::Csv => impacts_body(planner.clone(), id, b"sample,range_m,drift_m,time_s\n".to_vec(), b"", csv_impact),
        }
    }
}

/// The answer of evaluation `id` in `format`. A finished one: gzipped from the cache when the
/// request takes gzip; else, as JSON, whole (and cached) when small and streamed when large, and as
/// CSV streamed. One not finished: its JSON without impacts, or the CSV of the impacts so far. One
/// whose impacts the retention policy dropped: its JSON without them, and its CSV 410.
async fn answer(s: &AppState, id: i64, format: Format, headers: &HeaderMap) -> ApiResult<Response> {
    let gzipped = takes_gzip(headers);
    let form = if gzipped { Some(format.gzip_form()) } else { (format == Format::Json).then_some(Form::Json) };
    if let Some(kept) = form.and_then(|f| s.answers.get(id, f)) {
        return Ok(finished(headers, &kept.etag, || format.response(Body::from(kept.body), gzipped)));
    }
    let e = s.planner.evaluation(id).await?;
    let samples = e.request.samples;
    let mut view = EvaluationView::new(e, Impacts::Streamed);
    if let (Format::Csv, Some(when)) = (format, &view.impacts_pruned_at) {
        return Err(ApiError::Gone(pruned(id, when, view.job.as_ref())));
    }
    if !view.done() {
        // Running, or (as JSON) its impacts dropped, to be flown again by a resubmission: no
        // impacts yet, and an answer that may change.
        return Ok(match format {
            Format::Json => {
                view.impacts = Impacts::Null;
                let mut response = format.response(Body::from(encode(&view)?), false);
                response.headers_mut().insert(header::CACHE_CONTROL, header::HeaderValue::from_static("no-cache"));
                response
            }
            Format::Csv => format.response(Body::from_stream(format.body(&s.planner, id, Vec::new())), false),
        });
    }
    let head = encode(&view)?;
    let etag = etag_of(&head, format.name());
    if none_match_hits(headers, &etag) {
        return Ok(unchanged(&etag));
    }
    let body = format.body(&s.planner, id, head);
    if gzipped {
        let make =
            async { gzip(body).await.map(|body| Cached { body, etag: etag.clone() }).map_err(|e| ApiError::Internal(e.to_string())) };
        let kept = s.answers.get_or_make(id, format.gzip_form(), make).await?;
        return Ok(finished(headers, &etag, || format.response(Body::from(kept.body), true)));
    }
    // About 90 bytes an impact: JSON answers that fit the cache are built whole and kept.
    if format == Format::Json && samples.saturating_mul(100) <= MAX_ENTRY_BYTES as u64 {
        let bytes = collect(body).await?;
        s.answers.put(id, Form::Json, bytes.clone(), etag.clone());
        return Ok(finished(headers, &etag, || format.response(Body::from(bytes), false)));
    }
    Ok(finished(headers, &etag, || format.response(Body::from_stream(body), false)))
}

pub async fn get_evaluation(State(s): State<AppState>, super::Id(id): super::Id, headers: HeaderMap) -> ApiResult<Response> {
    let format = if super::accepts_csv(&headers) { Format::Csv } else { Format::Json };
    answer(&s, id, format, &headers).await
}
