//! The time of one batch claim, on a store holding one running job, and on one that has also seen
//! 20 cancelled jobs (issue 25: after 20 cancelled 100 000-rocket jobs a claim took 10–20 ms
//! instead of 0.1 ms, the cancelled jobs' open batch rows being left behind; now the cancel
//! deletes them). On SQLite and, with a server, PostgreSQL.
//!
//! `cargo bench --bench claims` measures SQLite; `TOLPLAN_BENCH_POSTGRES_URL=$(.ci/postgres) cargo
//! bench --bench claims` both (`TOLPLAN_TEST_POSTGRES_URL` is taken too).
//!
//! Three stores, each with one running 100 000-sample job at the default batch size (2000
//! batches; 10 committed, one held by another worker):
//! - **before**: nothing else;
//! - **after**: 20 cancelled 100 000-sample jobs before it (each submitted, two batches claimed,
//!   one committed, then cancelled), as issue 25 measured;
//! - **dead rows**: the same, with the cancelled jobs' open batch rows put back as the code before
//!   the fix left them (unleased): what a claim would read if the cancel stopped deleting them.
//!
//! Each claim is followed by the release of its batch (a worker's shutdown), so that every claim
//! takes the same first batch of the same job; only the claim is timed, and the claim and release
//! pair is printed too. PostgreSQL's tables are analysed first (as its autovacuum would soon do);
//! SQLite's are not (nothing runs `ANALYZE` on them in service). The stores take turns, 10 claims
//! at a time, 2000 claims each, so that a change of the machine's load falls on all three; the
//! medians, the p99s and the ratios to "before" are printed, with the load average before and
//! after. (Not criterion: three stores measured in turns, and a p99.)

use std::path::Path;
use std::time::{Duration, Instant};

use tolplan::store::Store;
use tolplan::store::evaluations::{ImpactRow, NewEvaluation, Submitted};

const SAMPLES: i64 = 100_000;
const CANCELLED: usize = 20;
const ROUNDS: usize = 200;
const PER_ROUND: usize = 10;
const WARM_UP: usize = 50;

/// A pending job for a new evaluation of `samples` under `key`.
async fn submit(store: &Store, key: &str, samples: i64) -> i64 {
    match store.submit_evaluation(NewEvaluation { key, request_json: "{}", samples, batch_samples: None }, 100).await.unwrap() {
        Some(Submitted::Pending { job, .. }) => job.id,
        other => panic!("a new job, not {other:?}"),
    }
}

fn impacts(first: i64, end: i64) -> Vec<ImpactRow> {
    (first..end).map(|i| ImpactRow { sample: i, range_m: 13_700.0 + i as f64 * 1e-3, drift_m: 15.0, time_s: 48.0 }).collect()
}

/// Claims a batch as `owner` at the clock `now_s` (for the whole run) and commits it.
async fn claim_and_commit(store: &Store, owner: &str, now_s: f64) -> i64 {
    let b = store.claim_batch(owner, now_s, f64::MAX).await.unwrap().expect("a claimable batch");
    store.commit_batch(&b, owner, &impacts(b.first_sample, b.end_sample), |_| Ok("{}".into())).await.unwrap();
    b.job_id
}

/// The kinds of store measured.
#[derive(Clone, Copy, PartialEq)]
enum History {
    Before,
    After,
    DeadRows,
}

impl History {
    fn name(self) -> &'static str {
        match self {
            History::Before => "before (one running job)",
            History::After => "after 20 cancelled jobs",
            History::DeadRows => "after 20 cancelled jobs, their open rows put back",
        }
    }
}

/// A store at `db` with the running job, and `history` before it.
async fn prepare(db: &Path, history: History) -> Store {
    let store = Store::open(db).await.unwrap();
    let running = submit(&store, "running", SAMPLES).await;
    for _ in 0..10 {
        assert_eq!(claim_and_commit(&store, "other", tolplan::store::now_s()).await, running);
    }
    // Another worker holds one of its batches for the whole run.
    store.claim_batch("other", tolplan::store::now_s(), f64::MAX).await.unwrap().unwrap();
    if history == History::Before {
        return store;
    }
    let mut cancelled = Vec::new();
    for k in 0..CANCELLED {
        let job = submit(&store, &format!("cancelled-{k}"), SAMPLES).await;
        // A job never claimed goes first, and then the one claimed longest ago: at the clock 0 the
        // new job stays that, and both claims are its own (the running job is left as it is).
        assert_eq!(claim_and_commit(&store, "other", 0.0).await, job);
        let held = store.claim_batch("other", 0.0, f64::MAX).await.unwrap().unwrap();
        assert_eq!(held.job_id, job);
        store.cancel_job(job).await.unwrap();
        cancelled.push(job);
    }
    let open: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM job_batches WHERE committed_at IS NULL").fetch_one(&store.pool).await.unwrap();
    assert_eq!(open, 2000 - 10, "the running job's open batches alone");
    if history == History::DeadRows {
        for job in cancelled {
            sqlx::query(
                "WITH RECURSIVE grid (first_sample) AS (SELECT CAST(0 AS BIGINT) UNION ALL SELECT first_sample + 50 FROM grid WHERE first_sample + 50 < $2)
                 INSERT INTO job_batches (job_id, first_sample, end_sample)
                 SELECT $1, first_sample, first_sample + 50 FROM grid
                 WHERE NOT EXISTS (SELECT 1 FROM job_batches b WHERE b.job_id = $1 AND b.first_sample = grid.first_sample)",
            )
            .bind(job)
            .bind(SAMPLES)
            .execute(&store.pool)
            .await
            .unwrap();
        }
        let open: i64 =
            sqlx::query_scalar("SELECT COUNT(*) FROM job_batches WHERE committed_at IS NULL").fetch_one(&store.pool).await.unwrap();
        assert_eq!(open, 21 * 2000 - 10 - 20, "the dead rows are back");
    }
    store
}

/// `n` claims, each followed by the release of its batch: the claims' times, and the pairs'.
async fn claims(store: &Store, n: usize) -> (Vec<Duration>, Vec<Duration>) {
    let (mut claim, mut pair) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        let now = tolplan::store::now_s();
        let started = Instant::now();
        let b = store.claim_batch("bench", now, now + 30.0).await.unwrap().expect("a claimable batch");
        claim.push(started.elapsed());
        store.release_batch(&b, "bench").await.unwrap();
        pair.push(started.elapsed());
        assert_eq!(b.first_sample, 550, "the same batch each time: the first after the 10 committed and the one held");
    }
    (claim, pair)
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// The median and the p99 of `v`, ms.
fn quantiles(mut v: Vec<Duration>) -> (f64, f64) {
    v.sort();
    (ms(v[v.len() / 2]), ms(v[v.len() * 99 / 100]))
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map_or_else(|_| "unknown".into(), |l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
}

/// Measures the three stores at `dbs`, in turns, and prints what it found under `backend`.
async fn measure(backend: &str, dbs: [std::path::PathBuf; 3]) {
    let histories = [History::Before, History::After, History::DeadRows];
    let mut stores = Vec::new();
    for (db, history) in dbs.iter().zip(histories) {
        stores.push(prepare(db, history).await);
    }
    // PostgreSQL's autovacuum analyses a table some time after this many rows changed; done here,
    // so that the planner sees the rows it would in service, and not partway through the run.
    for store in stores.iter().filter(|s| s.backend == tolplan::store::Backend::Postgres) {
        sqlx::query("ANALYZE").execute(&store.pool).await.unwrap();
    }
    let load_before = load();
    let mut times: Vec<(Vec<Duration>, Vec<Duration>)> = vec![Default::default(); 3];
    for store in &stores {
        claims(store, WARM_UP).await;
    }
    for _ in 0..ROUNDS {
        for (store, t) in stores.iter().zip(times.iter_mut()) {
            let (c, p) = claims(store, PER_ROUND).await;
            t.0.extend(c);
            t.1.extend(p);
        }
    }
    let load_after = load();
    let mut base = None;
    for (history, (claim, pair)) in histories.iter().zip(times) {
        let n = claim.len();
        let ((median, p99), (pair_median, _)) = (quantiles(claim), quantiles(pair));
        let (b_median, b_p99) = *base.get_or_insert((median, p99));
        println!(
            "{backend}: {:<50} claim median {median:.3} ms, p99 {p99:.3} ms ({n} claims; with the release, median {pair_median:.3} ms); \
             ratio to before: median {:.2}, p99 {:.2}",
            history.name(),
            median / b_median,
            p99 / b_p99
        );
    }
    println!("{backend}: load average (1, 5, 15 min) {load_before} before the timed claims, {load_after} after");
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` would pass nothing: run only for the former.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let dir = std::env::temp_dir().join(format!("tolplan-bench-claims-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    runtime.block_on(measure("sqlite", ["before", "after", "dead"].map(|n| dir.join(n).join("t.db"))));
    std::fs::remove_dir_all(&dir).ok();
    match std::env::var("TOLPLAN_BENCH_POSTGRES_URL").or_else(|_| std::env::var("TOLPLAN_TEST_POSTGRES_URL")) {
        Ok(base) => runtime.block_on(measure(
            "postgres",
            ["before", "after", "dead"].map(|n| tolplan::store::fresh_database_url(&base, &format!("bench_claims_{n}")).into()),
        )),
        Err(_) => eprintln!(
            "claims: TOLPLAN_BENCH_POSTGRES_URL is not set (.ci/postgres starts a server and prints one); PostgreSQL not measured"
        ),
    }
}
