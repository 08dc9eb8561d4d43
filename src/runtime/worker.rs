//! Job workers: claim a batch of any job (`store::batches`), fly it on rayon (never on the async
//! runtime's threads) while renewing its lease, and commit it; the commit of a job's last batch
//! stores the result. Workers in one process or many share every job this way, and a killed worker
//! loses only the batch it held. The result equals an uninterrupted single run because each sample
//! depends only on (seed, sample index).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use tokio_util::sync::CancellationToken;

use crate::dispersion::linear::LinearPredictor;
use crate::dispersion::sequential::Rule;
use crate::dispersion::stats::impact::ImpactStatistic;
use crate::dispersion::{EvaluationError, Prepared, sequential};
use crate::flight::FlightOptions;
use crate::planning::records::{EvaluationRecord, encode};
use crate::planning::{Planner, PlanningError};
use crate::rocket::Rocket;
use crate::store::batches::{BatchRow, Committed};
use crate::store::evaluations::ImpactRow;
use crate::store::now_s;

/// How long a claim lasts without renewal, s, by default. A worker renews the lease of the batch
/// it flies every third of this (and at most every [`MAX_RENEW`]); a killed one loses the batch to
/// the next worker this long after its last renewal.
pub const DEFAULT_LEASE_S: f64 = 30.0;
/// How often an idle worker looks for work it was not told about, when nothing tells it (SQLite;
/// see [`super::wake`] for PostgreSQL, where it is told, and polls every
/// [`super::wake::LISTENING_POLL`]).
pub use super::wake::IDLE_POLL;
/// The longest time between two renewals of a batch in flight, which is also how soon a worker
/// flying a batch of a cancelled job stops.
const MAX_RENEW: Duration = Duration::from_secs(2);

/// The name worker `k` of this process holds its leases under: the process id first (so that an
/// operator, or a test, can tell which process holds a batch), then the start time.
pub fn worker_name(k: usize) -> String {
    format!("{}-{}-{k}", std::process::id(), now_s())
}

/// The flight set-up of the evaluation a worker flew last: consecutive batches are mostly of one
/// job, and its set-up (the rocket, the aim, and the control of its estimates) is worth keeping.
type Cached = Option<Setup>;

/// An evaluation's flight set-up.
#[derive(Clone)]
struct Setup {
    evaluation: i64,
    prepared: Arc<Prepared>,
    /// The control of its estimates: each rocket's linear prediction, none where it cannot be flown.
    control: Option<Arc<LinearPredictor>>,
    /// The precision it stops at, if it may stop early ([`sequential`]).
    precision: Option<f64>,
    /// The impact statistics its result estimates with the control (a sheet's confirming run),
    /// and the predictions of draws no rocket flew that they take (empty without statistics or a
    /// control).
    statistics: Arc<[ImpactStatistic]>,
    unflown: Arc<[[f64; 2]]>,
    /// It stops once its statistics are as precise as all its samples would make them.
    stop_when_as_precise: bool,
}

impl Setup {
    /// Its stopping rule, if it may stop early: an area goal's precision, or a sheet's
    /// statistics as precise as all its samples (which needs the control).
    fn rule(&self) -> Option<Rule<'_>> {
        match self.precision {
            Some(p) => Some(Rule::Area(p)),
            None if self.stop_when_as_precise && self.control.is_some() => {
                Some(Rule::AsPreciseAsAll { statistics: &self.statistics, unflown: &self.unflown })
            }
            None => None,
        }
    }

    /// What the commit that ends the run computes: the stopping rule's answer on the unbroken
    /// impacts from sample 0 (all of them when every batch is in), of which the checks up to
    /// `before` were made; a run without a rule answers at its end only. The answer carries the
    /// controlled statistics the run was asked for.
    fn finish(&self) -> impl FnOnce(Vec<ImpactRow>, i64) -> Result<Option<(i64, String)>, String> + Send + 'static {
        let this = self.clone();
        move |impacts: Vec<ImpactRow>, before: i64| {
            let range: Vec<f64> = impacts.iter().map(|i| i.range_m).collect();
            let drift: Vec<f64> = impacts.iter().map(|i| i.drift_m).collect();
            let (p, c) = (&this.prepared, this.control.as_deref());
            let stopped = match this.rule() {
                Some(rule) => sequential::stop(p, c, rule, &range, &drift, before as u64),
                None if range.len() as u64 == p.request().samples => {
                    sequential::result_of(p, c, &range, &drift).map(|r| Some((r.samples, r)))
                }
                None => Ok(None),
            };
            match stopped.map_err(|e| e.to_string())? {
                Some((n, mut result)) => {
                    if let Some(c) = c
                        && result.controlled_statistics.is_empty()
                    {
                        let k = n as usize;
                        result = c.control_statistics(p, result, &range[..k], &drift[..k], &this.statistics, &this.unflown);
                    }
                    Ok(Some((n as i64, encode(&result).map_err(|e| e.to_string())?)))
                }
                None => Ok(None),
            }
        }
    }

    /// The checks its commits make ([`sequential::check_points`]); none for a run without a rule.
    fn checks(&self) -> Vec<i64> {
        match self.rule() {
            Some(_) => sequential::check_points(self.prepared.request().samples).into_iter().map(|c| c as i64).collect(),
            None => Vec::new(),
        }
    }
}

/// Why a batch was not committed.
#[derive(Debug)]
enum BatchError {
    /// The computation: the rocket cannot be set up or flown, or the result cannot be formed. The
    /// job fails with it.
    Job(String),
    /// The database's: out of reach ([`crate::store::is_unavailable`]; this worker's commit retries
    /// first), or refusing a statement. The batch is left to its lease, and the job goes on when
    /// the database is back.
    Database(String),
}

impl BatchError {
    /// A planner's error while setting a batch up: the database's for now, or the job's.
    fn of(e: PlanningError) -> Self {
        match e {
            PlanningError::Unavailable(why) => BatchError::Database(why),
            other => BatchError::Job(other.to_string()),
        }
    }
}

/// The first wait after a database error, and the longest.
const BACKOFF_FIRST: Duration = Duration::from_millis(100);
const BACKOFF_MAX: Duration = Duration::from_secs(5);

/// A worker's view of a database outage: logged once when it starts and once when it ends, with
/// a wait that doubles from [`BACKOFF_FIRST`] to [`BACKOFF_MAX`] between tries.
#[derive(Debug)]
struct Outage {
    since: Option<std::time::Instant>,
    wait: Duration,
}

impl Outage {
    fn new() -> Self {
        Self { since: None, wait: BACKOFF_FIRST }
    }

    /// An error: logged if it starts an outage; the time to wait before the next try.
    fn seen(&mut self, name: &str, error: &str) -> Duration {
        if self.since.is_none() {
            tracing::warn!(worker = name, %error, "the database is unavailable; retrying until it is back");
            self.since = Some(std::time::Instant::now());
            self.wait = BACKOFF_FIRST;
        }
        let wait = self.wait;
        self.wait = (self.wait * 2).min(BACKOFF_MAX);
        wait
    }

    /// A success: ends the outage, if there was one.
    fn over(&mut self, name: &str) {
        if let Some(since) = self.since.take() {
            tracing::info!(worker = name, after_s = since.elapsed().as_secs_f64(), "the database is back");
        }
        self.wait = BACKOFF_FIRST;
    }
}

/// Waits `wait`, or until `shutdown`; whether to go on.
async fn pause(wait: Duration, shutdown: &CancellationToken) -> bool {
    tokio::select! {
        _ = tokio::time::sleep(wait) => true,
        _ = shutdown.cancelled() => false,
    }
}

/// Runs one worker until `shutdown`; woken by the planner when jobs are queued, and on PostgreSQL
/// by any process's submission (`super::wake`: one listening connection for the workers of a
/// planner). A job fails only for its own reasons (its computation); a database error in a claim,
/// a renewal or a commit is waited out, and the batch it was about is left to its lease.
pub async fn worker(planner: Planner, name: String, lease_s: f64, shutdown: CancellationToken) {
    let store = planner.store().clone();
    let queued = planner.jobs_queued();
    let wake = super::wake::shared(&store, &queued);
    let mut cached: Cached = None;
    let mut outage = Outage::new();
    loop {
        if shutdown.is_cancelled() {
            return;
        }
        // Waiting from before the claim: a wake that comes while the claim finds nothing is kept,
        // not lost until the next poll.
        let woken = queued.notified();
        tokio::pin!(woken);
        woken.as_mut().enable();
        match store.claim_batch(&name, now_s(), now_s() + lease_s).await {
            Ok(Some(batch)) => {
                outage.over(&name);
                match process(&planner, &name, lease_s, &batch, &mut cached, &mut outage, &shutdown).await {
                    Ok(()) => {}
                    Err(BatchError::Job(e)) => {
                        tracing::warn!(job = batch.job_id, error = %e, "job failed");
                        // Unrecorded (the database went away meanwhile), the batch's lease runs out
                        // and the next claim of it fails the job again.
                        let _ = store.fail_job(batch.job_id, &e).await;
                    }
                    Err(BatchError::Database(e)) => {
                        if !pause(outage.seen(&name, &e), &shutdown).await {
                            return;
                        }
                    }
                }
            }
            Ok(None) => {
                outage.over(&name);
                tokio::select! {
                    _ = woken => {}
                    _ = tokio::time::sleep(wake.poll()) => {}
                    _ = shutdown.cancelled() => return,
                }
            }
            Err(e) => {
                let e = e.to_string();
                if !pause(outage.seen(&name, &e), &shutdown).await {
                    return;
                }
            }
        }
    }
}

/// The flight set-up of `evaluation`, from the cache or built.
async fn prepared(planner: &Planner, evaluation: i64, cached: &mut Cached) -> Result<Setup, BatchError> {
    if let Some(setup) = cached.as_ref().filter(|s| s.evaluation == evaluation) {
        return Ok(setup.clone());
    }
    let EvaluationRecord { request, .. } = planner.evaluation(evaluation).await.map_err(BatchError::of)?;
    let job = |e: String| BatchError::Job(e);
    let rocket = Arc::new(Rocket::new(request.design.clone()).map_err(|e| job(e.to_string()))?);
    let (engine, precision, stop_when_as_precise) = (request.engine_request(), request.precision, request.stop_when_as_precise);
    let statistics: Arc<[ImpactStatistic]> = request.statistics.clone().into();
    let wanted = !statistics.is_empty();
    let (p, c, unflown) = tokio::task::spawn_blocking(move || {
        let p = Prepared::new(rocket, engine, FlightOptions::default())?;
        // The control's 4N + 1 flights, once per worker and evaluation, outside the last commit's
        // lock; a run whose control cannot be flown keeps its plain estimates. Its predictions of
        // the draws no rocket flies likewise, for a run that states controlled statistics.
        let c = LinearPredictor::for_run(&p).ok().map(Arc::new);
        let unflown: Arc<[[f64; 2]]> = match &c {
            Some(c) if wanted => c.unflown(&p).into(),
            _ => Arc::new([]),
        };
        Ok::<_, EvaluationError>((Arc::new(p), c, unflown))
    })
    .await
    .map_err(|e| job(e.to_string()))?
    .map_err(|e| job(e.to_string()))?;
    let setup = Setup { evaluation, prepared: p, control: c, precision, statistics, unflown, stop_when_as_precise };
    *cached = Some(setup.clone());
    Ok(setup)
}

/// Flies one batch and commits it. A commit the database refuses for now is tried again, with the
/// outage's backoff, until it goes through or `shutdown`: the commit checks that this worker still
/// holds the batch (another may have taken it once the lease ran out), so a retry is never doubled.
async fn process(
    planner: &Planner,
    owner: &str,
    lease_s: f64,
    batch: &BatchRow,
    cached: &mut Cached,
    outage: &mut Outage,
    shutdown: &CancellationToken,
) -> Result<(), BatchError> {
    let store = planner.store();
    let setup = prepared(planner, batch.evaluation_id, cached).await?;
    let stop = Arc::new(AtomicBool::new(false));
    let flight = {
        let (p, stop) = (setup.prepared.clone(), stop.clone());
        let samples = batch.first_sample as u64..batch.end_sample as u64;
        tokio::task::spawn_blocking(move || p.run(samples, &|_| {}, &stop))
    };
    tokio::pin!(flight);
    let renew_every = Duration::from_secs_f64(lease_s / 3.0).min(MAX_RENEW);
    let mut renew = tokio::time::interval_at(tokio::time::Instant::now() + renew_every, renew_every);
    let flown = loop {
        tokio::select! {
            flown = &mut flight => break flown.map_err(|e| BatchError::Job(e.to_string()))?,
            _ = renew.tick() => {
                // Lost (another worker took it after the lease ran out) or the job was cancelled or
                // failed elsewhere: stop flying; the commit below would be refused anyway. A renewal
                // the database cannot take keeps flying: the commit decides.
                if !store.renew_batch(batch.id, owner, now_s() + lease_s).await.unwrap_or(true) {
                    stop.store(true, Ordering::Relaxed);
                }
            }
            _ = shutdown.cancelled(), if !stop.load(Ordering::Relaxed) => {
                stop.store(true, Ordering::Relaxed);
                // Not given back (the database is away): the lease runs out instead.
                let _ = store.release_batch(batch, owner).await;
            }
        }
    };
    if stop.load(Ordering::Relaxed) {
        return Ok(()); // given back, lost or cancelled: nothing to commit
    }
    let rows: Vec<ImpactRow> = flown
        .map_err(|e| BatchError::Job(e.to_string()))?
        .iter()
        .map(|s| ImpactRow { sample: s.sample as i64, range_m: s.range_m, drift_m: s.drift_m, time_s: s.time_s })
        .collect();
    let checks = setup.checks();
    let committed = loop {
        match store.commit_batch_checked(batch, owner, &rows, &checks, setup.finish()).await {
            Ok(c) => break c,
            Err(e) if crate::store::is_unavailable(&e) => {
                if !pause(outage.seen(owner, &e.to_string()), shutdown).await {
                    return Ok(()); // shutting down: the lease runs out
                }
            }
            Err(e) => {
                // Not a passing outage, yet not the job's fault: logged as ours, and the batch is
                // left to its lease.
                tracing::error!(job = batch.job_id, error = %e, "cannot commit the batch");
                return Err(BatchError::Database(e.to_string()));
            }
        }
    };
    outage.over(owner);
    match committed {
        // Goals whose surface this finished may be solvable now.
        Committed::Finished => planner.duties_added().notify_one(),
        Committed::Failed(e) => tracing::warn!(job = batch.job_id, error = %e, "job failed"),
        Committed::Stored | Committed::Refused => {}
    }
    Ok(())
}
