//! Job workers: claim a batch of any job (`store::batches`), fly it on rayon (never on the async
//! runtime's threads) while renewing its lease, and commit it; the commit of a job's last batch
//! stores the result. Workers in one process or many share every job this way, and a killed worker
//! loses only the batch it held. The result equals an uninterrupted single run because each sample
//! depends only on (seed, sample index).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use tokio_util::sync::CancellationToken;

use crate::dispersion::Prepared;
use crate::flight::FlightOptions;
use crate::planning::Planner;
use crate::planning::records::{EvaluationRecord, encode};
use crate::rocket::Rocket;
use crate::store::batches::{BatchRow, Committed};
use crate::store::evaluations::ImpactRow;
use crate::store::now_s;

/// How long a claim lasts without renewal, s, by default. A worker renews the lease of the batch
/// it flies every third of this (and at most every [`MAX_RENEW`]); a killed one loses the batch to
/// the next worker this long after its last renewal.
pub const DEFAULT_LEASE_S: f64 = 30.0;
/// How often an idle worker looks for work it was not told about (another process's submission).
pub const IDLE_POLL: Duration = Duration::from_millis(500);
/// The longest time between two renewals of a batch in flight, which is also how soon a worker
/// flying a batch of a cancelled job stops.
const MAX_RENEW: Duration = Duration::from_secs(2);

/// The name worker `k` of this process holds its leases under: the process id first (so that an
/// operator, or a test, can tell which process holds a batch), then the start time.
pub fn worker_name(k: usize) -> String {
    format!("{}-{}-{k}", std::process::id(), now_s())
}

/// The flight set-up of the evaluation a worker flew last: consecutive batches are mostly of one
/// job, and its set-up (the rocket, the aim) is worth keeping.
type Cached = Option<(i64, Arc<Prepared>)>;

/// Runs one worker until `shutdown`; woken by the planner when jobs are queued.
pub async fn worker(planner: Planner, name: String, lease_s: f64, shutdown: CancellationToken) {
    let store = planner.store().clone();
    let queued = planner.jobs_queued();
    let mut cached: Cached = None;
    loop {
        if shutdown.is_cancelled() {
            return;
        }
        match store.claim_batch(&name, now_s(), now_s() + lease_s).await {
            Ok(Some(batch)) => {
                if let Err(e) = process(&planner, &name, lease_s, &batch, &mut cached, &shutdown).await {
                    tracing::warn!(job = batch.job_id, error = %e, "job failed");
                    let _ = store.fail_job(batch.job_id, &e).await;
                }
            }
            Ok(None) => {
                tokio::select! {
                    _ = queued.notified() => {}
                    _ = tokio::time::sleep(IDLE_POLL) => {}
                    _ = shutdown.cancelled() => return,
                }
            }
            Err(e) => {
                tracing::error!(error = %e, "cannot claim a batch");
                tokio::time::sleep(Duration::from_secs(1)).await;
            }
        }
    }
}

/// The flight set-up of `evaluation`, from the cache or built.
async fn prepared(planner: &Planner, evaluation: i64, cached: &mut Cached) -> Result<Arc<Prepared>, String> {
    if let Some((id, p)) = cached.as_ref()
        && *id == evaluation
    {
        return Ok(p.clone());
    }
    let EvaluationRecord { request, .. } = planner.evaluation(evaluation).await.map_err(|e| e.to_string())?;
    let rocket = Arc::new(Rocket::new(request.design.clone()).map_err(|e| e.to_string())?);
    let engine = request.engine_request();
    let p = Arc::new(
        tokio::task::spawn_blocking(move || Prepared::new(rocket, engine, FlightOptions::default()))
            .await
            .map_err(|e| e.to_string())?
            .map_err(|e| e.to_string())?,
    );
    *cached = Some((evaluation, p.clone()));
    Ok(p)
}

/// Flies one batch and commits it; `Err` is a failure to record in the job.
async fn process(
    planner: &Planner,
    owner: &str,
    lease_s: f64,
    batch: &BatchRow,
    cached: &mut Cached,
    shutdown: &CancellationToken,
) -> Result<(), String> {
    let store = planner.store();
    let prepared = prepared(planner, batch.evaluation_id, cached).await?;
    let stop = Arc::new(AtomicBool::new(false));
    let flight = {
        let (p, stop) = (prepared.clone(), stop.clone());
        let samples = batch.first_sample as u64..batch.end_sample as u64;
        tokio::task::spawn_blocking(move || p.run(samples, &|_| {}, &stop))
    };
    tokio::pin!(flight);
    let renew_every = Duration::from_secs_f64(lease_s / 3.0).min(MAX_RENEW);
    let mut renew = tokio::time::interval_at(tokio::time::Instant::now() + renew_every, renew_every);
    let flown = loop {
        tokio::select! {
            flown = &mut flight => break flown.map_err(|e| e.to_string())?,
            _ = renew.tick() => {
                // Lost (another worker took it after the lease ran out) or the job was cancelled or
                // failed elsewhere: stop flying; the commit below would be refused anyway.
                if !store.renew_batch(batch.id, owner, now_s() + lease_s).await.unwrap_or(true) {
                    stop.store(true, Ordering::Relaxed);
                }
            }
            _ = shutdown.cancelled(), if !stop.load(Ordering::Relaxed) => {
                stop.store(true, Ordering::Relaxed);
                store.release_batch(batch, owner).await.map_err(|e| e.to_string())?;
            }
        }
    };
    if stop.load(Ordering::Relaxed) {
        return Ok(()); // given back, lost or cancelled: nothing to commit
    }
    let rows: Vec<ImpactRow> = flown
        .map_err(|e| e.to_string())?
        .iter()
        .map(|s| ImpactRow { sample: s.sample as i64, range_m: s.range_m, drift_m: s.drift_m, time_s: s.time_s })
        .collect();
    let finish = move |all: Vec<ImpactRow>| {
        let range: Vec<f64> = all.iter().map(|i| i.range_m).collect();
        let drift: Vec<f64> = all.iter().map(|i| i.drift_m).collect();
        encode(&prepared.result(&range, &drift).map_err(|e| e.to_string())?).map_err(|e| e.to_string())
    };
    match store.commit_batch(batch, owner, &rows, finish).await.map_err(|e| e.to_string())? {
        // Goals whose surface this finished may be solvable now.
        Committed::Finished => planner.duties_added().notify_one(),
        Committed::Failed(e) => tracing::warn!(job = batch.job_id, error = %e, "job failed"),
        Committed::Stored | Committed::Refused => {}
    }
    Ok(())
}
