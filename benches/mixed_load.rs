//! The service under a mixed load of 180 connections for 60 s, measured from outside: reads of a
//! finished evaluation, pages of `GET /api/jobs`, evaluation POSTs and cost-table PUTs at once, each
//! kind's latency percentiles and counts printed.
//!
//! `cargo bench --bench mixed_load` (`-- --seconds N` for a shorter run). It starts the built
//! `tolplan serve` (SQLite in a temporary directory, one worker thread) and drives it from this
//! process. The load is open: each connection sends on a fixed schedule, and a latency is counted
//! from the moment its request was due, not from when it was sent, so a slow answer delays the
//! requests behind it on its connection and those delays count (no coordinated omission).
//!
//! | kind | connections | each sends every | requests/s |
//! |---|---|---|---|
//! | `GET /api/evaluations/{id}` (a finished 200-rocket evaluation) | 120 | 50 ms | 2 400 |
//! | `GET /api/jobs` (the first page, 50 jobs) | 30 | 100 ms | 300 |
//! | `POST /api/evaluations` (a new 4-rocket evaluation: the ideal flight, a write, a job) | 20 | 500 ms | 40 |
//! | `PUT /api/cost-tables/{id}` (a new version, and its goal re-solved by the duty pass) | 10 | 1 s | 10 |
//!
//! The client and the server share the machine's cores. (Not criterion: one run is a minute of a
//! separate process under load; criterion's sampling is for short calls.)

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde_json::{Value, json};
use tokio::sync::Mutex;

const MIX: &str = r#"{"warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ", "nozzle": "LQ"}"#;

/// One kind of request of the load.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    ReadEvaluation,
    ListJobs,
    PostEvaluation,
    PutCostTable,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::ReadEvaluation => "GET /api/evaluations/{id}",
            Kind::ListJobs => "GET /api/jobs",
            Kind::PostEvaluation => "POST /api/evaluations",
            Kind::PutCostTable => "PUT /api/cost-tables/{id}",
        }
    }
}

/// The connections of each kind and their interval.
const LOAD: [(Kind, usize, Duration); 4] = [
    (Kind::ReadEvaluation, 120, Duration::from_millis(50)),
    (Kind::ListJobs, 30, Duration::from_millis(100)),
    (Kind::PostEvaluation, 20, Duration::from_millis(500)),
    (Kind::PutCostTable, 10, Duration::from_secs(1)),
];

/// Latencies (s) and failures of one kind.
#[derive(Default)]
struct Tally {
    latencies_s: Vec<f64>,
    statuses: std::collections::BTreeMap<u16, usize>,
    errors: usize,
}

fn table(nozzle_sq_cost: f64) -> Value {
    let levels = |lq: f64, sq: f64, hq: f64| json!([{"level": "LQ", "cp": 0.8335, "cost": lq}, {"level": "SQ", "cp": 1.165, "cost": sq}, {"level": "HQ", "cp": 1.835, "cost": hq}]);
    json!({"currency": "EUR", "steps": [
        {"step": "warhead", "levels": levels(12.0, 18.0, 30.0)},
        {"step": "warhead_chamber", "levels": levels(8.0, 14.0, 26.0)},
        {"step": "propellant", "levels": levels(20.0, 32.0, 55.0)},
        {"step": "nozzle", "levels": levels(40.0, nozzle_sq_cost, 260.0)},
    ]})
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() as f64 * p).ceil() as usize).clamp(1, sorted.len()) - 1]
}

async fn ok_json(res: reqwest::Response) -> Value {
    let status = res.status();
    let v: Value = res.json().await.unwrap();
    assert!(status.is_success(), "{status}: {v}");
    v
}

#[tokio::main]
async fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seconds: u64 = args.iter().position(|a| a == "--seconds").and_then(|i| args.get(i + 1)).and_then(|s| s.parse().ok()).unwrap_or(60);
    let dir = std::env::temp_dir().join(format!("tolplan-bench-mixed-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let db = dir.join("bench.db");
    let mut server: Child = Command::new(env!("CARGO_BIN_EXE_tolplan"))
        .args(["serve", "--bind", "127.0.0.1:0", "--db", db.to_str().unwrap(), "--workers", "1", "--max-queue", "100000"])
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("the tolplan binary starts");
    let mut line = String::new();
    BufReader::new(server.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let base = line.trim().strip_prefix("listening on ").expect("the server's first line").to_string();
    let c = reqwest::Client::new();

    // What the load reads and changes: a finished evaluation, and one cost table with a goal per
    // PUT connection (so that each PUT leaves a re-solve to the duty pass).
    let posted = ok_json(
        c.post(format!("{base}/api/evaluations"))
            .json(&json!({"mix": serde_json::from_str::<Value>(MIX).unwrap(), "samples": 200}))
            .send()
            .await
            .unwrap(),
    )
    .await;
    let evaluation = posted["evaluation_id"].as_i64().unwrap();
    let eval_url = format!("{base}/api/evaluations/{evaluation}");
    while ok_json(c.get(&eval_url).send().await.unwrap()).await["state"] != "done" {
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let mut tables = Vec::new();
    for i in 0..LOAD[3].1 {
        let t = ok_json(
            c.post(format!("{base}/api/cost-tables"))
                .json(&json!({"name": format!("plant {i}"), "table": table(95.0)}))
                .send()
                .await
                .unwrap(),
        )
        .await;
        let id = t["id"].as_i64().unwrap();
        let goal = json!({"cost_table_id": id, "target_area_m2": 60000.0, "samples": 200});
        ok_json(c.post(format!("{base}/api/optimisations")).json(&goal).send().await.unwrap()).await;
        tables.push(id);
    }

    let tallies: Arc<Mutex<Vec<(Kind, Tally)>>> = Arc::new(Mutex::new(LOAD.iter().map(|&(k, _, _)| (k, Tally::default())).collect()));
    let start = Instant::now() + Duration::from_millis(500);
    let end = start + Duration::from_secs(seconds);
    let mut tasks = Vec::new();
    let mut n = 0usize;
    for &(kind, connections, interval) in &LOAD {
        for i in 0..connections {
            n += 1;
            // One client per connection: each task holds its own kept-alive connection.
            let client = reqwest::Client::builder().pool_max_idle_per_host(1).build().unwrap();
            let (base, eval_url, tallies) = (base.clone(), eval_url.clone(), tallies.clone());
            let table_id = tables[i % tables.len()];
            // Connections of one kind start spread over its interval.
            let offset = interval.mul_f64(i as f64 / connections as f64);
            let seed_base = 1_000_000 * n as u64;
            tasks.push(tokio::spawn(async move {
                let mut local = Tally::default();
                let mut due = start + offset;
                let mut k = 0u64;
                while due < end {
                    tokio::time::sleep_until(due.into()).await;
                    k += 1;
                    let request = match kind {
                        Kind::ReadEvaluation => client.get(&eval_url),
                        Kind::ListJobs => client.get(format!("{base}/api/jobs")),
                        Kind::PostEvaluation => client
                            .post(format!("{base}/api/evaluations"))
                            .json(&json!({"mix": serde_json::from_str::<Value>(MIX).unwrap(), "samples": 4, "seed": seed_base + k})),
                        Kind::PutCostTable => {
                            client.put(format!("{base}/api/cost-tables/{table_id}")).json(&json!({"table": table(90.0 + (k % 20) as f64)}))
                        }
                    };
                    match request.send().await {
                        Ok(res) => {
                            let status = res.status().as_u16();
                            let body_ok = res.bytes().await.is_ok();
                            *local.statuses.entry(status).or_default() += 1;
                            if !body_ok {
                                local.errors += 1;
                            }
                        }
                        Err(_) => local.errors += 1,
                    }
                    local.latencies_s.push(due.elapsed().as_secs_f64());
                    due += interval;
                }
                let mut all = tallies.lock().await;
                let t = &mut all.iter_mut().find(|(k, _)| *k == kind).unwrap().1;
                t.latencies_s.extend(local.latencies_s);
                t.errors += local.errors;
                for (s, count) in local.statuses {
                    *t.statuses.entry(s).or_default() += count;
                }
            }));
        }
    }
    for t in tasks {
        t.await.unwrap();
    }
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("mixed load: {n} connections for {seconds} s against {base} (load average after: {})", load.trim());
    println!("| kind | requests | requests/s | p50, ms | p99, ms | max, ms | statuses | errors |");
    println!("|---|---|---|---|---|---|---|---|");
    for (kind, t) in tallies.lock().await.iter_mut() {
        t.latencies_s.sort_by(f64::total_cmp);
        let ms = |p: f64| 1e3 * percentile(&t.latencies_s, p);
        let statuses: Vec<String> = t.statuses.iter().map(|(s, c)| format!("{s}: {c}")).collect();
        println!(
            "| `{}` | {} | {:.0} | {:.1} | {:.1} | {:.1} | {} | {} |",
            kind.name(),
            t.latencies_s.len(),
            t.latencies_s.len() as f64 / seconds as f64,
            ms(0.5),
            ms(0.99),
            ms(1.0),
            statuses.join(", "),
            t.errors
        );
    }
    let jobs = ok_json(c.get(format!("{base}/api/jobs?limit=1")).send().await.unwrap()).await;
    println!("newest job at the end: {}", jobs["jobs"][0]["id"]);
    let _ = server.kill();
    let _ = server.wait();
    let _ = std::fs::remove_dir_all(&dir);
}
