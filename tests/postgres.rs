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
        let csv = loop {
            let r = http.get(format!("{url}/api/evaluations/{id}")).header("accept", "text/csv").send().await.unwrap();
            if r.status() == 200 {
                break r.bytes().await.unwrap();
            }
            tokio::time::sleep(std::time::Duration::from_millis(100)).await;
        };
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
