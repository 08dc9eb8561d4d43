//! Waking idle workers when there is work, across processes: on PostgreSQL a process's workers
//! share one connection that `LISTEN`s on the channel the store notifies when batches become
//! claimable (`store::notify`: a job queued, a batch given back). A notification wakes every idle
//! worker of the process at once, where before a worker of another process found the work at its
//! next poll (up to [`IDLE_POLL`] later), and 200 idle workers polled 400 times a second.
//!
//! While the listener is connected an idle worker polls only every [`LISTENING_POLL`], for the
//! work no one is told of: a batch whose holder died becomes claimable when its lease runs out. On
//! SQLite, before the listener first connects, and from the moment its connection drops until it
//! is back, a worker polls every [`IDLE_POLL`] as before; when it is back, the workers look once,
//! for what was notified meanwhile. The workers of one process are also woken by the planner's
//! own signal (`Planner::jobs_queued`), which this adds to.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, Weak};
use std::time::Duration;

use tokio::sync::Notify;
use tokio_util::sync::CancellationToken;

use crate::store::Store;

/// How often an idle worker looks for work when nothing tells it: on SQLite, and on PostgreSQL
/// while its process's listener is not connected.
pub const IDLE_POLL: Duration = Duration::from_millis(500);
/// How often an idle worker looks for work while its process listens: for batches whose lease
/// ran out (their holder died), which nothing notifies; a lease is 30 s by default, so this adds a
/// sixth to the wait for them at most.
pub const LISTENING_POLL: Duration = Duration::from_secs(5);

/// The first wait before connecting the listener again, and the longest.
const RECONNECT_FIRST: Duration = Duration::from_millis(100);
const RECONNECT_MAX: Duration = Duration::from_secs(5);

/// The listener of the workers that wait on one planner's signal: whether it is connected now.
/// Its listening task ends when the last worker holding it drops it.
#[derive(Debug)]
pub struct Wake {
    listening: Arc<AtomicBool>,
    stop: CancellationToken,
}

impl Drop for Wake {
    fn drop(&mut self) {
        self.stop.cancel();
    }
}

impl Wake {
    /// Whether notifications reach the workers now.
    pub fn listening(&self) -> bool {
        self.listening.load(Ordering::Relaxed)
    }

    /// How long an idle worker waits for a wake before it looks for work itself.
    pub fn poll(&self) -> Duration {
        if self.listening() { LISTENING_POLL } else { IDLE_POLL }
    }
}

/// The listeners running, by the signal they wake (each a planner's, shared by its workers).
type Registry = Vec<(Weak<Notify>, Weak<Wake>)>;
static LISTENERS: Mutex<Registry> = Mutex::new(Vec::new());

/// The wake of the workers waiting on `queued` (a planner's signal): the one listener of those
/// workers, started by the first of them to ask (on PostgreSQL; on SQLite a wake that never
/// listens), so that a process of many workers holds one listening connection, not one each.
pub fn shared(store: &Store, queued: &Arc<Notify>) -> Arc<Wake> {
    let mut listeners = LISTENERS.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    listeners.retain(|(signal, wake)| signal.strong_count() > 0 && wake.strong_count() > 0);
    let running = listeners.iter().find(|(signal, _)| std::ptr::eq(signal.as_ptr(), Arc::as_ptr(queued))).and_then(|(_, w)| w.upgrade());
    if let Some(wake) = running {
        return wake;
    }
    let wake = Arc::new(Wake { listening: Arc::new(AtomicBool::new(false)), stop: CancellationToken::new() });
    if store.backend == crate::store::Backend::Postgres {
        tokio::spawn(listen(store.clone(), Arc::downgrade(queued), wake.listening.clone(), wake.stop.clone()));
    }
    listeners.push((Arc::downgrade(queued), Arc::downgrade(&wake)));
    wake
}

/// Wakes every idle worker waiting on `queued`; `false` when no one holds the signal any more.
fn wake_all(queued: &Weak<Notify>) -> bool {
    match queued.upgrade() {
        Some(signal) => {
            signal.notify_waiters();
            true
        }
        None => false,
    }
}

/// Listens until `stop`: connects, wakes the workers at each notification, and when the
/// connection fails or drops, says so (`listening` false: the workers poll as on SQLite) and
/// connects again with a wait that doubles from [`RECONNECT_FIRST`] to [`RECONNECT_MAX`].
async fn listen(store: Store, queued: Weak<Notify>, listening: Arc<AtomicBool>, stop: CancellationToken) {
    let mut wait = RECONNECT_FIRST;
    let mut down_since: Option<std::time::Instant> = None;
    loop {
        let connected = tokio::select! {
            c = store.listen_claimable() => c,
            _ = stop.cancelled() => return,
        };
        match connected {
            Ok(Some(mut listener)) => {
                listening.store(true, Ordering::Relaxed);
                wait = RECONNECT_FIRST;
                if let Some(since) = down_since.take() {
                    tracing::info!(after_s = since.elapsed().as_secs_f64(), "listening for claimable batches again");
                }
                // What was notified before (or while it was not listening) is not known: look once.
                if !wake_all(&queued) {
                    return;
                }
                loop {
                    let got = tokio::select! {
                        got = listener.try_recv() => got,
                        _ = stop.cancelled() => return,
                    };
                    match got {
                        Ok(Some(_)) => {
                            if !wake_all(&queued) {
                                return;
                            }
                        }
                        Ok(None) => {
                            tracing::warn!("the connection listening for claimable batches dropped; idle workers poll until it is back");
                            break;
                        }
                        Err(e) => {
                            tracing::warn!(error = %e, "listening for claimable batches failed; idle workers poll until it is back");
                            break;
                        }
                    }
                }
                down_since = Some(std::time::Instant::now());
            }
            Ok(None) => return, // SQLite: nothing to listen to
            Err(e) => {
                if down_since.is_none() {
                    tracing::warn!(error = %e, "cannot listen for claimable batches; idle workers poll until it can");
                    down_since = Some(std::time::Instant::now());
                }
            }
        }
        listening.store(false, Ordering::Relaxed);
        tokio::select! {
            _ = tokio::time::sleep(wait) => {}
            _ = stop.cancelled() => return,
        }
        wait = (wait * 2).min(RECONNECT_MAX);
    }
}

#[cfg(test)]
mod tests {
    use std::time::Instant;

    use super::*;
    use crate::store::evaluations::NewEvaluation;

    /// Waits until `cond` holds, at most `within`; whether it did.
    async fn until(within: Duration, mut cond: impl AsyncFnMut() -> bool) -> bool {
        let end = Instant::now() + within;
        while Instant::now() < end {
            if cond().await {
                return true;
            }
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
        cond().await
    }

    /// The workers of one signal share one wake, another signal gets its own, and a wake no worker
    /// holds is gone. On SQLite it never listens (the workers poll every 0.5 s); on PostgreSQL it
    /// listens, a submission through another store (another process's) wakes a waiter within
    /// 50 ms, and when the listening connection is cut (`pg_terminate_backend`) the wake says so or
    /// connects again at once, and wakes again after.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_submission_wakes_the_waiting_workers_of_every_process() {
        let store = crate::store::test_store("wake", "notify").await;
        let (queued, other) = (Arc::new(Notify::new()), Arc::new(Notify::new()));
        let wake = shared(&store, &queued);
        assert!(Arc::ptr_eq(&wake, &shared(&store, &queued)), "one listener per signal");
        let second = shared(&store, &other);
        assert!(!Arc::ptr_eq(&wake, &second));
        drop(second);
        if store.backend == crate::store::Backend::Sqlite {
            assert!(!wake.listening());
            assert_eq!(wake.poll(), IDLE_POLL);
            return;
        }
        assert!(until(Duration::from_secs(10), async || wake.listening()).await, "the listener connects");
        assert_eq!(wake.poll(), LISTENING_POLL);
        let submitter = crate::store::Store::open(std::path::Path::new(&store_url(&store).await)).await.unwrap();
        for k in 0..3 {
            let woken = queued.notified();
            tokio::pin!(woken);
            woken.as_mut().enable();
            let key = format!("k{k}");
            let started = Instant::now();
            submitter
                .submit_evaluation(NewEvaluation { key: &key, request_json: "{}", samples: 10, batch_samples: None }, 100)
                .await
                .unwrap()
                .unwrap();
            let committed = started.elapsed();
            tokio::time::timeout(Duration::from_secs(2), woken).await.expect("a submission wakes the waiting workers");
            let after = started.elapsed() - committed;
            assert!(after < Duration::from_millis(50), "submission {k}: woken {after:?} after its commit");
            if k == 1 {
                // Cut the listening session: another comes, and wakes again.
                let listening_pid = async || {
                    sqlx::query_scalar::<_, i32>(
                        "SELECT pid FROM pg_stat_activity WHERE datname = current_database() AND query LIKE 'LISTEN %'",
                    )
                    .fetch_all(&submitter.pool)
                    .await
                    .unwrap()
                };
                let cut = listening_pid().await;
                assert_eq!(cut.len(), 1, "one listening session");
                sqlx::query("SELECT pg_terminate_backend($1)").bind(cut[0]).execute(&submitter.pool).await.unwrap();
                let again = async || {
                    let now = listening_pid().await;
                    wake.listening() && now.len() == 1 && now[0] != cut[0]
                };
                assert!(until(Duration::from_secs(10), again).await, "listening again on a new session");
            }
        }
    }

    /// The URL of the test store's database (its connect options are not kept in the store).
    async fn store_url(store: &Store) -> String {
        let name: String = sqlx::query_scalar("SELECT CAST(current_database() AS TEXT)").fetch_one(&store.pool).await.unwrap();
        let base = crate::store::test_postgres_base().expect("a PostgreSQL test store");
        let mut url = url::Url::parse(&base).unwrap();
        url.set_path(&format!("/{name}"));
        url.to_string()
    }
}
