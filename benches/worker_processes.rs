//! Rockets per second with one and with two `tolplan worker` processes of one thread each, sharing
//! jobs through one PostgreSQL database behind a `tolplan serve --workers 0`.
//!
//! `TOLPLAN_BENCH_POSTGRES_URL=postgres://… cargo bench --bench worker_processes` (`.ci/postgres`
//! starts a throw-away server and prints such a URL); without it the benchmark says so and stops.
//!
//! Each trial is a fresh database and a fresh 12 000-rocket evaluation; its rate is the samples over
//! the job's time from its first claim to its result, as the job row records them, so process start
//! and the HTTP round trips are left out. The trials alternate one and two workers, so that a change
//! of load on the machine falls on both; the medians and their ratio are printed. Then the store's
//! own cost of a batch (claim and commit, no flights) at 50, 500 and 5000 samples, by one and by
//! four committers at once, the four on one job (whose row each commit locks) and on a job each.
//! During each trial the connections of each process are counted in `pg_stat_activity` (by the
//! `application_name` each process gives its sessions), the most seen at once. (Not criterion:
//! one trial is tens of seconds and several processes; criterion's sampling is for short calls.)

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const SAMPLES: u64 = 12_000;
const TRIALS: usize = 3;

fn spawn(args: &[&str]) -> (Child, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_tolplan"))
        .args(args)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("the tolplan binary starts");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    (child, line.trim().to_string())
}

/// The connections to `db` of each process, by its sessions' `application_name` without the pid
/// ("tolplan serve", "tolplan worker"): the most any one process of that kind holds.
async fn connections(admin: &sqlx::AnyPool, db: &str) -> std::collections::BTreeMap<String, i64> {
    let rows: Vec<(String, i64)> = sqlx::query_as(
        "SELECT application_name, COUNT(*)::BIGINT FROM pg_stat_activity WHERE datname = $1 AND application_name LIKE 'tolplan %' GROUP BY 1",
    )
    .bind(db)
    .fetch_all(admin)
    .await
    .unwrap_or_default();
    let mut most = std::collections::BTreeMap::new();
    for (name, n) in rows {
        let kind = name.rsplit_once(' ').map_or(name.clone(), |(k, _)| k.to_string());
        let m = most.entry(kind).or_insert(0);
        *m = n.max(*m);
    }
    most
}

/// One trial: rockets per second with `workers` worker processes, and the most connections a
/// process of each kind held during it.
async fn trial(base: &str, workers: usize, seed: usize) -> (f64, std::collections::BTreeMap<String, i64>) {
    let db = tolplan::store::fresh_database_url(base, &format!("bench_workers_{workers}_{seed}"));
    let (server, line) = spawn(&["serve", "--bind", "127.0.0.1:0", "--db", &db, "--workers", "0"]);
    let url = line.strip_prefix("listening on ").expect("the server's first line").to_string();
    let mut children: Vec<Child> = (0..workers).map(|_| spawn(&["worker", "--db", &db, "--threads", "1"]).0).collect();
    children.push(server);
    let client = reqwest::Client::new();
    let body = serde_json::json!({"mix": {"warhead": "LQ", "warhead_chamber": "LQ", "propellant": "LQ", "nozzle": "LQ"}, "samples": SAMPLES, "seed": seed});
    let posted: serde_json::Value = client.post(format!("{url}/api/evaluations")).json(&body).send().await.unwrap().json().await.unwrap();
    let job = posted["job"]["id"].as_i64().unwrap();
    let deadline = Instant::now() + Duration::from_secs(600);
    sqlx::any::install_default_drivers();
    let admin = sqlx::any::AnyPoolOptions::new().max_connections(1).connect(base).await.unwrap();
    let name = url::Url::parse(&db).unwrap().path().trim_start_matches('/').to_string();
    let mut held = std::collections::BTreeMap::new();
    while client.get(format!("{url}/api/jobs/{job}")).send().await.unwrap().json::<serde_json::Value>().await.unwrap()["state"] != "done" {
        assert!(Instant::now() < deadline, "the job never finished");
        for (kind, n) in connections(&admin, &name).await {
            let m = held.entry(kind).or_insert(0);
            *m = n.max(*m);
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    admin.close().await;
    let store = tolplan::store::Store::open(std::path::Path::new(&db)).await.unwrap();
    let row = store.job(job).await.unwrap().unwrap();
    let finished = humantime::parse_rfc3339(row.finished_at.as_deref().unwrap()).unwrap();
    let finished_s = finished.duration_since(std::time::UNIX_EPOCH).unwrap().as_secs_f64();
    let seconds = finished_s - row.started_at_s.unwrap();
    for mut c in children {
        let _ = c.kill();
        let _ = c.wait();
    }
    (SAMPLES as f64 / seconds, held)
}

/// The store's side of a batch, without flights: claims and commits per second by `committers`
/// tasks at once on one store, for batches of `batch` synthetic impacts (400 batches in all, of one
/// job or of `jobs` jobs, each job's last commit computing a stand-in result from its impacts). One
/// committer gives the time a commit takes; several show how far commits overlap (they lock rows,
/// not the store), and a job each how much the one job's row costs them.
async fn batch_rate(base: &str, batch: u64, committers: usize, jobs: usize) -> f64 {
    use tolplan::store::evaluations::{ImpactRow, NewEvaluation};
    let db = tolplan::store::fresh_database_url(base, &format!("bench_commits_{batch}_{committers}_{jobs}"));
    let store = tolplan::store::Store::open(std::path::Path::new(&db)).await.unwrap().with_batch_samples(batch);
    let samples = (batch * 400 / jobs as u64) as i64;
    for k in 0..jobs {
        let key = format!("bench-{k}");
        store.submit_evaluation(NewEvaluation { key: &key, request_json: "{}", samples, batch_samples: None }, 10).await.unwrap().unwrap();
    }
    let impacts: std::sync::Arc<Vec<ImpactRow>> = std::sync::Arc::new(
        (0..samples).map(|i| ImpactRow { sample: i, range_m: 13_700.0 + i as f64 * 1e-3, drift_m: 15.0, time_s: 48.0 }).collect(),
    );
    let start = Instant::now();
    let tasks: Vec<_> = (0..committers)
        .map(|k| {
            let (store, impacts) = (store.clone(), impacts.clone());
            tokio::spawn(async move {
                let owner = format!("bench-{k}");
                let mut n = 0;
                while let Some(b) = store.claim_batch(&owner, 0.0, f64::MAX).await.unwrap() {
                    let rows = &impacts[b.first_sample as usize..b.end_sample as usize];
                    store.commit_batch(&b, &owner, rows, |_| Ok("{}".into())).await.unwrap();
                    n += 1;
                }
                n
            })
        })
        .collect();
    let mut n = 0;
    for t in tasks {
        n += t.await.unwrap();
    }
    n as f64 / start.elapsed().as_secs_f64()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` would pass nothing: run only for the former.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    let Ok(base) = std::env::var("TOLPLAN_BENCH_POSTGRES_URL") else {
        eprintln!(
            "worker_processes: TOLPLAN_BENCH_POSTGRES_URL is not set (.ci/postgres starts a server and prints one); nothing measured"
        );
        return;
    };
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let (mut one, mut two) = (Vec::new(), Vec::new());
    for t in 0..TRIALS {
        for workers in [1, 2] {
            let (rate, held) = runtime.block_on(trial(&base, workers, 1000 * t + workers));
            println!("trial {t}: {workers} worker process(es), 1 thread each: {rate:.0} rockets/s; most connections per process {held:?}");
            if workers == 1 { one.push(rate) } else { two.push(rate) }
        }
    }
    let (m1, m2) = (median(one), median(two));
    println!("{SAMPLES} rockets, median of {TRIALS}: 1 worker {m1:.0} rockets/s, 2 workers {m2:.0} rockets/s, ratio {:.2}", m2 / m1);
    for batch in [50, 500, 5000] {
        for (committers, jobs) in [(1, 1), (4, 1), (4, 4)] {
            let rate = runtime.block_on(batch_rate(&base, batch, committers, jobs));
            println!(
                "store: batches of {batch}, {committers} committer(s) on {jobs} job(s): {rate:.0} claim+commit pairs/s ({:.0} impacts/s)",
                rate * batch as f64
            );
        }
    }
}
