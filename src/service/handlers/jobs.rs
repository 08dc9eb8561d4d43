//! `/api/jobs`: the Monte Carlo jobs, their progress (also as server-sent events) and cancelling.

use std::time::Duration;

use axum::Json;
use axum::extract::State;
use axum::response::sse::{Event, KeepAlive, Sse};
use futures_util::StreamExt;

use super::ApiResult;
use crate::planning::listing::Listing;
use crate::planning::{JobState, Planner};
use crate::service::AppState;
use crate::service::api::views::{JobView, Page};

/// How often a progress stream looks at its job.
const EVENTS_POLL: Duration = Duration::from_millis(250);

/// The jobs, newest first, a page at a time, optionally of one state.
pub async fn list_jobs(State(s): State<AppState>, q: super::ListQuery) -> ApiResult<Json<Page<JobView>>> {
    super::list(&s, q, Listing::Jobs { state: None }, "jobs", |p, r| async move {
        Ok(p.list_jobs(r.state(), r.after, r.limit).await?.map(JobView::from))
    })
    .await
}

pub async fn get_job(State(s): State<AppState>, super::Id(id): super::Id) -> ApiResult<Json<JobView>> {
    Ok(Json(s.planner.job(id).await?.into()))
}

pub async fn cancel_job(State(s): State<AppState>, super::Id(id): super::Id) -> ApiResult<Json<JobView>> {
    Ok(Json(s.planner.cancel_job(id).await?.into()))
}

/// What a progress stream has sent so far.
struct Watch {
    planner: Planner,
    id: i64,
    last: Option<(JobState, i64)>,
    finished: bool,
}

/// Live progress of a job as server-sent events: a `progress` event (the job as JSON) whenever its
/// state or samples done change, checked every [`EVENTS_POLL`], ending after the event of a
/// finished, failed or cancelled job.
pub async fn job_events(
    State(s): State<AppState>,
    super::Id(id): super::Id,
) -> ApiResult<Sse<impl futures_util::Stream<Item = Result<Event, std::convert::Infallible>>>> {
    s.planner.job(id).await?;
    let watch = Watch { planner: s.planner.clone(), id, last: None, finished: false };
    let stream = futures_util::stream::unfold(watch, |mut w| async move {
        if w.finished {
            return None;
        }
        loop {
            let job = w.planner.job(w.id).await.ok()?;
            let key = (job.state, job.samples_done);
            if w.last != Some(key) {
                w.finished = !job.state.is_active();
                w.last = Some(key);
                let event = Event::default().event("progress").json_data(JobView::from(job)).unwrap_or_default();
                return Some((Ok(event), w));
            }
            tokio::time::sleep(EVENTS_POLL).await;
        }
    })
    // Ended for good after its last event, however often a layer polls it (see impacts_body).
    .fuse();
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()))
}
