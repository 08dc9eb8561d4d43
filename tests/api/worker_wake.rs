//! Idle workers woken by PostgreSQL's `LISTEN/NOTIFY` (issue 29, item 5; `runtime::wake`): a
//! `tolplan worker` process waiting for work joins a job another process queued within 50 ms of
//! its batches being written, where it found them at its next poll before (every 0.5 s: three
//! joins in a row under 50 ms had a chance of 1 in 1000), and again once its listening connection
//! was cut and came back.
//!
//! `#[ignore]`d, as it needs PostgreSQL: `.ci/run` runs it with `-- --ignored`.

use std::time::{Duration, Instant};

use reqwest::StatusCode;
use serde_json::{Value, json};
use tolplan::store::Store;

use crate::common::{self, TestApp};

/// The sessions on the test's database that listen (their last statement is `LISTEN …`).
async fn listening(store: &Store) -> Vec<i32> {
    sqlx::query_scalar("SELECT pid FROM pg_stat_activity WHERE datname = current_database() AND query LIKE 'LISTEN %' ORDER BY pid")
        .fetch_all(&store.pool)
        .await
        .unwrap()
}

/// Waits until `cond` holds, at most `within`.
async fn until(within: Duration, what: &str, mut cond: impl AsyncFnMut() -> bool) {
    let end = Instant::now() + within;
    while !cond().await {
        assert!(Instant::now() < end, "{what}: not within {within:?}");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

/// Posts an evaluation of `samples` rockets; the time its 202 arrived (its job and batches are
/// committed by then) and its job.
async fn submit(app: &TestApp, samples: u64, seed: u64) -> (Instant, i64) {
    let body =
        json!({"mix": {"warhead": "LQ", "warhead_chamber": "LQ", "propellant": "LQ", "nozzle": "LQ"}, "samples": samples, "seed": seed});
    let r = app.client.post(format!("{}/api/evaluations", app.base)).json(&body).send().await.unwrap();
    let at = Instant::now();
    assert_eq!(r.status(), StatusCode::ACCEPTED);
    let v: Value = r.json().await.unwrap();
    (at, v["job"]["id"].as_i64().unwrap())
}

/// How long after `since` worker process `pid` held or committed a batch of `job` (polled every
/// millisecond, at most 5 s).
async fn joined(store: &Store, job: i64, pid: u32, since: Instant) -> Duration {
    let owner = format!("{pid}-%");
    loop {
        let n: i64 =
            sqlx::query_scalar("SELECT COUNT(*) FROM job_batches WHERE job_id = $1 AND (lease_owner LIKE $2 OR committed_by LIKE $2)")
                .bind(job)
                .bind(&owner)
                .fetch_one(&store.pool)
                .await
                .unwrap();
        if n > 0 {
            return since.elapsed();
        }
        assert!(since.elapsed() < Duration::from_secs(5), "worker {pid} never joined job {job}");
        tokio::time::sleep(Duration::from_millis(1)).await;
    }
}

/// A server with one worker of its own and an idle `tolplan worker` process on one PostgreSQL
/// database: each of three 1000-rocket jobs posted to the server is joined by the idle process
/// within 50 ms of the 202 (the job running on the server's worker meanwhile), and the jobs
/// finish; with both listening sessions cut (`pg_terminate_backend`), both listen again on new
/// sessions and the next job is joined within 50 ms too.
#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
#[ignore = "needs PostgreSQL: TOLPLAN_TEST_POSTGRES_URL (.ci/run starts one and runs these with --ignored)"]
async fn an_idle_worker_process_joins_a_queued_job_within_50_ms() {
    let base = std::env::var("TOLPLAN_TEST_POSTGRES_URL").expect("TOLPLAN_TEST_POSTGRES_URL names the PostgreSQL server");
    let db = std::path::PathBuf::from(tolplan::store::fresh_database_url(&base, "pg_worker_wake"));
    let mut config = common::config("worker_wake", "join", None);
    config.db = db.clone();
    let app = TestApp::start(config).await;
    let (mut idle, _) = common::spawn_tolplan(None, &["worker", "--db", db.to_str().unwrap(), "--threads", "1"], &[]);
    let store = Store::open(&db).await.unwrap();
    until(Duration::from_secs(20), "the server and the worker listen", async || listening(&store).await.len() == 2).await;
    // The worker's first claims found nothing: it waits.
    tokio::time::sleep(Duration::from_millis(700)).await;

    let mut lags = Vec::new();
    for trial in 0..4u64 {
        if trial == 3 {
            let cut = listening(&store).await;
            for pid in &cut {
                sqlx::query("SELECT pg_terminate_backend($1)").bind(pid).execute(&store.pool).await.unwrap();
            }
            let again = async || {
                let now = listening(&store).await;
                now.len() == 2 && now.iter().all(|p| !cut.contains(p))
            };
            until(Duration::from_secs(20), "both listen again on new sessions", again).await;
            tokio::time::sleep(Duration::from_millis(700)).await;
        }
        let (posted, job) = submit(&app, 1000, 100 + trial).await;
        let lag = joined(&store, job, idle.id(), posted).await;
        lags.push(lag);
        until(Duration::from_secs(120), "the job finishes", async || {
            store.job(job).await.unwrap().is_some_and(|j| j.state.as_str() == "done")
        })
        .await;
        // Both flew it: the server's worker too.
        let by: Vec<Option<String>> = sqlx::query_scalar("SELECT DISTINCT committed_by FROM job_batches WHERE job_id = $1")
            .bind(job)
            .fetch_all(&store.pool)
            .await
            .unwrap();
        assert!(by.len() >= 2, "job {job} committed by {by:?}");
    }
    let _ = idle.kill();
    let _ = idle.wait();
    // A woken process waits its turn for the CPU: the load says how long that turn was.
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    eprintln!("the idle worker joined after {lags:?} (load average {})", load.trim());
    for (k, lag) in lags.iter().enumerate() {
        assert!(*lag < Duration::from_millis(50), "job {k}: joined {lag:?} after the 202 ({lags:?}; load average {})", load.trim());
    }
}
