//! The retention pass inside `serve` (`--keep-days`): at start and then every [`RETENTION_EVERY`],
//! it drops the impacts of the evaluations no goal refers to and unused for that many days
//! ([`crate::store::retention`]), in bounded transactions; `tolplan prune` does the same once.

use std::time::Duration;

use tokio_util::sync::CancellationToken;

use crate::planning::Planner;

/// How often the pass runs: the days to keep are counted in days, and an hour late is nothing.
pub const RETENTION_EVERY: Duration = Duration::from_secs(3600);

/// Runs the pass every `every` until `shutdown`; `forget` is told each evaluation whose impacts it
/// dropped (the server's cache of finished answers forgets them).
pub async fn run_every(planner: Planner, keep_days: u32, every: Duration, forget: impl Fn(i64) + Send, shutdown: CancellationToken) {
    loop {
        match planner.prune_impacts(keep_days, false).await {
            Ok(r) if !r.evaluations.is_empty() => {
                r.evaluations.iter().for_each(|&id| forget(id));
                tracing::info!(
                    evaluations = r.evaluations.len(),
                    impacts = r.impacts,
                    keep_days,
                    "dropped the impacts of unused evaluations"
                );
            }
            Ok(_) => {}
            Err(e) => tracing::warn!(error = %e, "the retention pass failed; the next one tries again"),
        }
        tokio::select! {
            _ = shutdown.cancelled() => return,
            _ = tokio::time::sleep(every) => {}
        }
    }
}

/// [`run_every`] at [`RETENTION_EVERY`].
pub async fn run(planner: Planner, keep_days: u32, forget: impl Fn(i64) + Send, shutdown: CancellationToken) {
    run_every(planner, keep_days, RETENTION_EVERY, forget, shutdown).await;
}

#[cfg(test)]
mod tests {
    use std::sync::{Arc, Mutex};

    use super::*;
    use crate::store::evaluations::{ImpactRow, NewEvaluation};

    /// `serve`'s pass drops what `--keep-days 0` leaves no day for, each time it runs, and tells
    /// the answer cache which: an evaluation finished after the pass started is dropped by a
    /// later run of it.
    #[tokio::test]
    async fn the_pass_runs_again_and_names_what_it_dropped() {
        let store = crate::store::test_store("retention_pass", "again").await;
        let planner = Planner::new(store.clone(), 10);
        let forgotten = Arc::new(Mutex::new(Vec::new()));
        let shutdown = CancellationToken::new();
        let seen = forgotten.clone();
        let pass =
            tokio::spawn(run_every(planner, 0, Duration::from_millis(50), move |id| seen.lock().unwrap().push(id), shutdown.clone()));
        let id = store
            .submit_evaluation(NewEvaluation { key: "k", request_json: "{}", samples: 20, batch_samples: None }, 10)
            .await
            .unwrap()
            .unwrap()
            .evaluation_id();
        let b = store.claim_batch("w", 0.0, 1e12).await.unwrap().unwrap();
        let rows: Vec<ImpactRow> = (0..20).map(|i| ImpactRow { sample: i, range_m: 1.0, drift_m: 2.0, time_s: 3.0 }).collect();
        store.commit_batch(&b, "w", &rows, |_| Ok("{}".into())).await.unwrap();
        for _ in 0..200 {
            if !forgotten.lock().unwrap().is_empty() {
                break;
            }
            tokio::time::sleep(Duration::from_millis(25)).await;
        }
        shutdown.cancel();
        pass.await.unwrap();
        assert_eq!(*forgotten.lock().unwrap(), [id]);
        assert!(store.impacts(id).await.unwrap().is_empty());
    }
}
