//! The store on PostgreSQL: what only a second process or a second backend can show.
//!
//! Runs when `TOLPLAN_TEST_POSTGRES_URL` names a server (`.ci/run` starts one and sets it); then a
//! server that cannot be reached fails these tests. Without it they say so and pass: a plain
//! `cargo test` needs no PostgreSQL. (`.ci/run` also runs the store's and the service's own tests
//! on PostgreSQL, with `TOLPLAN_TEST_BACKEND=postgres`.)

mod common;

use std::path::PathBuf;

use serde_json::{Value, json};
use tolplan::store::Store;
use tolplan::store::evaluations::NewEvaluation;

fn server() -> Option<String> {
    match std::env::var("TOLPLAN_TEST_POSTGRES_URL") {
        Ok(url) => Some(url),
        Err(_) => {
            eprintln!("SKIPPED: TOLPLAN_TEST_POSTGRES_URL is not set; .ci/run starts a PostgreSQL server and sets it");
            None
        }
    }
}

/// A fresh database on the test server, as `--db` takes it.
fn fresh(base: &str, name: &str) -> PathBuf {
    PathBuf::from(tolplan::store::fresh_database_url(base, &format!("pg_{name}")))
}

/// Without the claim's row lock (`FOR UPDATE SKIP LOCKED`, `store::jobs::claim_job`) this failed 3
/// runs in 3 ("a job was claimed twice").
#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn two_stores_on_one_database_never_claim_the_same_job() {
    let Some(base) = server() else { return };
    let db = fresh(&base, "claims");
    let a = Store::open(&db).await.expect("the test server answers");
    let b = Store::open(&db).await.unwrap();
    let jobs = 40;
    for k in 0..jobs {
        let key = format!("k{k}");
        let new = NewEvaluation { key: &key, request_json: "{}", samples: 10 };
        a.submit_evaluation(new, 1000).await.unwrap().expect("room in the queue");
    }
    // Eight claimers, four on each store (each its own pool of connections), all at once.
    let claimers: Vec<_> = (0..8)
        .map(|k| {
            let store = if k % 2 == 0 { a.clone() } else { b.clone() };
            tokio::spawn(async move {
                let mut got = Vec::new();
                while let Some(job) = store.claim_job(&format!("w{k}"), 0.0, 1e12).await.unwrap() {
                    got.push(job.id);
                }
                got
            })
        })
        .collect();
    let mut claimed = Vec::new();
    for c in claimers {
        claimed.extend(c.await.unwrap());
    }
    claimed.sort_unstable();
    let n = claimed.len();
    claimed.dedup();
    assert_eq!(claimed.len(), n, "a job was claimed twice");
    assert_eq!(n, jobs, "every job was claimed once");
}

/// The same request answered on SQLite and on PostgreSQL: the same impacts, byte for byte (the CSV),
/// and the same cost-table versioning, 412 and all.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_service_answers_the_same_on_both_backends() {
    let Some(base) = server() else { return };
    let http = reqwest::Client::new();
    let mut answers = Vec::new();
    for db in [common::temp_db("postgres-same", "sqlite"), fresh(&base, "same")] {
        let mut config = common::config("postgres-same", "unused", None);
        config.db = db;
        let url = common::start(config).await;
        let body = json!({"mix": {"warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ", "nozzle": "LQ"}, "samples": 64, "seed": 7});
        let posted: Value = http.post(format!("{url}/api/evaluations")).json(&body).send().await.unwrap().json().await.unwrap();
        let id = posted["evaluation_id"].as_i64().or(posted["id"].as_i64()).unwrap();
        // (A running evaluation answers 200 too, with the impacts so far: wait for its state.)
        while common::get_json(&http, &format!("{url}/api/evaluations/{id}")).await["state"] != "done" {
            tokio::time::sleep(std::time::Duration::from_millis(100)).await;
        }
        let csv = http.get(format!("{url}/api/evaluations/{id}")).header("accept", "text/csv").send().await.unwrap().bytes().await.unwrap();
        assert_eq!(String::from_utf8_lossy(&csv).lines().count(), 65, "a header and 64 rockets");
        let table = common::post_table(&http, &url, "plant A").await;
        let tid = table["id"].as_i64().unwrap();
        let put = |nozzle: f64, if_match: &str| {
            http.put(format!("{url}/api/cost-tables/{tid}"))
                .header("if-match", if_match)
                .json(&json!({"table": common::table(nozzle)}))
                .send()
        };
        assert_eq!(put(99.0, "\"v1\"").await.unwrap().status(), 200);
        assert_eq!(put(98.0, "\"v1\"").await.unwrap().status(), 412, "a stale If-Match");
        let versions = common::get_json(&http, &format!("{url}/api/cost-tables/{tid}/versions")).await;
        answers.push((csv, versions["versions"].as_array().unwrap().len()));
    }
    assert_eq!(answers[0].0, answers[1].0, "the impacts differ between SQLite and PostgreSQL");
    assert_eq!(answers[0].1, 2);
    assert_eq!(answers[1].1, 2);
}

#[tokio::test]
async fn a_password_in_the_url_is_not_shown() {
    let shown = tolplan::store::describe(std::path::Path::new("postgres://planner:s3cret@db.example:5432/tolplan"));
    assert_eq!(shown, "postgres://planner:***@db.example:5432/tolplan");
    assert_eq!(tolplan::store::describe(std::path::Path::new("./data/tolplan.db")), "./data/tolplan.db");
}

/// `tolplan worker` processes on the database run the jobs a `serve --workers 0` takes: one killed
/// with SIGKILL in the middle of a job loses it to the other after the lease, and the impacts are
/// byte for byte those of a single-process SQLite run of the same request.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn worker_processes_run_the_jobs_of_an_http_only_server_and_survive_a_kill() {
    use std::io::{BufRead, BufReader};
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let Some(base) = server() else { return };
    let db = fresh(&base, "workers");
    let (http, url) = common::spawn_server(&db, &["--workers", "0", "--lease-s", "2"], &[]);
    let spawn_worker = || {
        let mut child = Command::new(env!("CARGO_BIN_EXE_tolplan"))
            .args(["worker", "--db", db.to_str().unwrap(), "--lease-s", "2", "--threads", "1"])
            .env("RUST_LOG", "warn")
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
        assert!(line.starts_with("working on postgres://"), "{line}");
        child
    };
    let mut workers = vec![spawn_worker(), spawn_worker()];
    let client = reqwest::Client::new();
    let body = json!({"mix": {"warhead": "LQ", "warhead_chamber": "SQ", "propellant": "HQ", "nozzle": "LQ"}, "samples": 3000, "seed": 11});
    let posted: Value = client.post(format!("{url}/api/evaluations")).json(&body).send().await.unwrap().json().await.unwrap();
    let (eval, job) = (posted["evaluation_id"].as_i64().unwrap(), posted["job"]["id"].as_i64().unwrap());
    // Once some batches are in, kill the process that holds the job (its pid leads its lease name).
    let store = Store::open(&db).await.unwrap();
    let deadline = Instant::now() + Duration::from_secs(120);
    let owner_pid: u32 = loop {
        assert!(Instant::now() < deadline, "no worker took the job");
        let row = sqlx::query("SELECT lease_owner, samples_done FROM jobs WHERE id = $1").bind(job).fetch_one(&store.pool).await.unwrap();
        use sqlx::Row;
        let (owner, done): (Option<String>, i64) = (row.try_get("lease_owner").unwrap(), row.try_get("samples_done").unwrap());
        if let Some(owner) = owner.filter(|_| done > 0) {
            break owner.split('-').next().unwrap().parse().unwrap();
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    let killed = workers.iter().position(|w| w.id() == owner_pid).expect("the owner is one of the workers");
    workers[killed].kill().unwrap(); // SIGKILL
    workers[killed].wait().unwrap();
    let csv = |url: String, eval: i64| {
        let client = client.clone();
        async move {
            let deadline = Instant::now() + Duration::from_secs(300);
            // (A running evaluation answers 200 too, with the impacts so far: wait for its state.)
            while common::get_json(&client, &format!("{url}/api/evaluations/{eval}")).await["state"] != "done" {
                assert!(Instant::now() < deadline, "evaluation {eval} never finished");
                tokio::time::sleep(Duration::from_millis(100)).await;
            }
            client.get(format!("{url}/api/evaluations/{eval}")).header("accept", "text/csv").send().await.unwrap().bytes().await.unwrap()
        }
    };
    let shared = csv(url.clone(), eval).await;
    let after = common::get_json(&client, &format!("{url}/api/jobs/{job}")).await;
    assert_eq!(after["state"], "done");
    assert!(after["attempts"].as_i64().unwrap() >= 2, "the job was not taken over: {after}");
    assert_eq!(after["samples_done"], 3000);
    // The same request on SQLite, in one process.
    let (single, single_url) = common::spawn_server(&common::temp_db("postgres-workers", "single"), &[], &[]);
    let posted: Value = client.post(format!("{single_url}/api/evaluations")).json(&body).send().await.unwrap().json().await.unwrap();
    let alone = csv(single_url, posted["evaluation_id"].as_i64().unwrap()).await;
    assert_eq!(shared, alone, "the impacts differ from a single-process run");
    assert_eq!(String::from_utf8_lossy(&shared).lines().count(), 3001);
    for mut p in workers.into_iter().chain([http, single]) {
        let _ = p.kill();
        let _ = p.wait();
    }
}
