//! Job workers: claim a job, fly it in batches on rayon (never on the async runtime's threads),
//! commit each batch with its progress, and store the statistics at the end. A job resumes from its
//! committed batches after a crash; the final result is the same as an uninterrupted run because
//! each sample depends only on (seed, sample index).

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use tokio_util::sync::CancellationToken;

use super::Planner;
use super::records::{EvaluationRecord, encode};
use crate::dispersion::Prepared;
use crate::flight::FlightOptions;
use crate::rocket::Rocket;
use crate::store::evaluations::ImpactRow;
use crate::store::jobs::JobRow;
use crate::store::now_s;

/// Samples committed together.
pub const BATCH_SAMPLES: u64 = 50;
/// How long a claim lasts without a committed batch, s, by default. A batch takes well under a
/// second, so a live worker renews its lease long before it runs out; a killed one loses the job
/// to the next worker this long after its last commit.
pub const DEFAULT_LEASE_S: f64 = 30.0;
/// How often an idle worker looks for jobs it was not told about.
const IDLE_POLL: Duration = Duration::from_millis(500);

/// The name worker `k` of this process holds its leases under: the process id first (so that an
/// operator, or a test, can tell which process holds a job), then the start time.
pub fn worker_name(k: usize) -> String {
    format!("{}-{}-{k}", std::process::id(), now_s())
}

/// Runs one worker until `shutdown`; woken by the planner when jobs are queued.
pub async fn worker(planner: Planner, name: String, lease_s: f64, shutdown: CancellationToken) {
    let store = planner.store().clone();
    let queued = planner.jobs_queued();
    loop {
        if shutdown.is_cancelled() {
            return;
        }
        match store.claim_job(&name, now_s(), now_s() + lease_s).await {
            Ok(Some(job)) => {
                if let Err(e) = process(&planner, &name, lease_s, &job, &shutdown).await {
                    tracing::warn!(job = job.id, error = %e, "job failed");
                    let _ = store.fail_job(job.id, &e).await;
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
                tracing::error!(error = %e, "cannot claim a job");
                tokio::time::sleep(Duration::from_secs(1)).await;
            }
        }
    }
}

/// Flies the job's remaining batches; `Err` is a failure to record in the job.
async fn process(planner: &Planner, owner: &str, lease_s: f64, job: &JobRow, shutdown: &CancellationToken) -> Result<(), String> {
    let store = planner.store();
    let evaluation = planner.evaluation(job.evaluation_id).await.map_err(|e| e.to_string())?;
    let EvaluationRecord { id: evaluation_id, request, .. } = evaluation;
    let rocket = Arc::new(Rocket::new(request.design.clone()).map_err(|e| e.to_string())?);
    let engine = request.engine_request();
    let prepared = Arc::new(
        tokio::task::spawn_blocking(move || Prepared::new(rocket, engine, FlightOptions::default()))
            .await
            .map_err(|e| e.to_string())?
            .map_err(|e| e.to_string())?,
    );
    let total = request.samples;
    let mut done = job.samples_done as u64;
    while done < total {
        if shutdown.is_cancelled() {
            store.release_job(job.id, owner).await.map_err(|e| e.to_string())?;
            return Ok(());
        }
        let end = (done + BATCH_SAMPLES).min(total);
        let p = prepared.clone();
        let batch = tokio::task::spawn_blocking(move || p.run(done..end, &|_| {}, &AtomicBool::new(false)))
            .await
            .map_err(|e| e.to_string())?
            .map_err(|e| e.to_string())?;
        let rows: Vec<ImpactRow> =
            batch.iter().map(|s| ImpactRow { sample: s.sample as i64, range_m: s.range_m, drift_m: s.drift_m, time_s: s.time_s }).collect();
        if !store.commit_batch(job.id, owner, evaluation_id, &rows, now_s() + lease_s).await.map_err(|e| e.to_string())? {
            // Cancelled, or the lease was lost to another worker: stop without touching the job.
            return Ok(());
        }
        done = end;
    }
    let impacts = store.impacts(evaluation_id).await.map_err(|e| e.to_string())?;
    let range: Vec<f64> = impacts.iter().map(|i| i.range_m).collect();
    let drift: Vec<f64> = impacts.iter().map(|i| i.drift_m).collect();
    let result = prepared.result(&range, &drift).map_err(|e| e.to_string())?;
    if store
        .finish_evaluation(job.id, owner, evaluation_id, &encode(&result).map_err(|e| e.to_string())?)
        .await
        .map_err(|e| e.to_string())?
    {
        // Goals whose surface this finished may be solvable now.
        planner.duties_added().notify_one();
    }
    Ok(())
}
