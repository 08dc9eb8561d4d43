//! Jobs survive their database's faults (issue 25, item 1). A running evaluation on PostgreSQL is
//! hit, mid-job, by each fault a real deployment meets: a fast restart of the server, its
//! connections terminated (`pg_terminate_backend`, again and again), a 15 s stop, and
//! `max_connections` reached while the service's connections are cut. Each job finishes, and its
//! CSV is byte-identical to the same evaluation's on SQLite with no fault.
//!
//! Measured when issue 25 was filed (the worker failed a job on any error of its batch): a restart
//! during a commit failed the job, a 15 s stop failed it with "pool timed out", and at
//! `max_connections` it failed after 10 s.
//!
//! The faults need a cluster of their own, which this test starts, stops and restarts with
//! `.ci/postgres` (port 54339, 30 connections): the other tests' cluster is never touched.

use std::process::Command;
use std::time::{Duration, Instant};

use serde_json::{Value, json};
use sqlx::Connection;

use crate::common;

const PORT: &str = "54339";
const MAX_CONNECTIONS: usize = 30;

/// `.ci/postgres ACTION` on the fault tests' cluster; its stdout.
fn cluster(action: &str) -> String {
    let out = Command::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.ci/postgres"))
        .arg(action)
        .env("TOLPLAN_PG_PORT", PORT)
        .env("TOLPLAN_PG_MAX_CONNECTIONS", MAX_CONNECTIONS.to_string())
        .output()
        .unwrap();
    assert!(out.status.success(), ".ci/postgres {action}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap().trim().to_string()
}

/// Cuts every connection to database `db` but the caller's.
async fn terminate(admin: &str, db: &str) {
    let mut c = sqlx::AnyConnection::connect(admin).await.unwrap();
    sqlx::query("SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE datname = $1 AND pid <> pg_backend_pid()")
        .bind(db)
        .execute(&mut c)
        .await
        .unwrap();
}

#[derive(Debug, Clone, Copy)]
enum Fault {
    Restart,
    Terminate,
    Stop15s,
    MaxConnections,
}

/// Does `fault` to the cluster while the service on database `db` works.
async fn strike(fault: Fault, admin: &str, db: &str) {
    match fault {
        Fault::Restart => {
            tokio::task::spawn_blocking(|| cluster("restart")).await.unwrap();
        }
        Fault::Terminate => {
            for _ in 0..5 {
                terminate(admin, db).await;
                tokio::time::sleep(Duration::from_millis(300)).await;
            }
        }
        Fault::Stop15s => {
            tokio::task::spawn_blocking(|| cluster("stop")).await.unwrap();
            tokio::time::sleep(Duration::from_secs(15)).await;
            tokio::task::spawn_blocking(|| cluster("start")).await.unwrap();
        }
        Fault::MaxConnections => {
            // Take every connection there is, then cut the service's: each reconnect is refused
            // (too many connections) until the hog lets go, 5 s later.
            let mut hog = Vec::new();
            while hog.len() < MAX_CONNECTIONS + 5 {
                match sqlx::AnyConnection::connect(admin).await {
                    Ok(c) => hog.push(c),
                    Err(_) => break,
                }
            }
            assert!(hog.len() < MAX_CONNECTIONS + 5, "the limit was never reached");
            let mut last = hog.pop().unwrap(); // one to cut the others with
            sqlx::query("SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE datname = $1")
                .bind(db)
                .execute(&mut last)
                .await
                .unwrap();
            tokio::time::sleep(Duration::from_secs(5)).await;
            drop(hog);
        }
    }
}

/// GET evaluation `id`'s state, `None` while the service cannot answer it.
async fn state(client: &reqwest::Client, url: &str, id: i64) -> Option<(String, i64)> {
    let r = client.get(format!("{url}/api/evaluations/{id}")).timeout(Duration::from_secs(5)).send().await.ok()?;
    if !r.status().is_success() {
        return None;
    }
    let v: Value = r.json().await.ok()?;
    Some((v["state"].as_str()?.to_string(), v["job"]["samples_done"].as_i64().unwrap_or(0)))
}

/// Posts the evaluation to the service at `url`; during it (once some batches are in), `fault`;
/// then its CSV once done.
async fn run(url: &str, fault: Option<(Fault, &str, &str)>) -> Vec<u8> {
    let client = reqwest::Client::new();
    let body = json!({"mix": {"warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ", "nozzle": "LQ"}, "samples": 2000, "seed": 3});
    let posted: Value = client.post(format!("{url}/api/evaluations")).json(&body).send().await.unwrap().json().await.unwrap();
    let id = posted["id"].as_i64().or(posted["evaluation_id"].as_i64()).unwrap_or_else(|| panic!("{posted}"));
    if let Some((fault, admin, db)) = fault {
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            let s = state(&client, url, id).await;
            assert!(Instant::now() < deadline, "{fault:?}: the job never got going: {s:?}");
            match s {
                Some((st, done)) if st == "running" && done >= 200 => break,
                Some((st, _)) if st == "done" => panic!("{fault:?}: the job finished before the fault"),
                _ => tokio::time::sleep(Duration::from_millis(20)).await,
            }
        }
        strike(fault, admin, db).await;
    }
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        match state(&client, url, id).await {
            Some((st, _)) if st == "done" => break,
            Some((st, _)) => assert!(st == "queued" || st == "running", "{fault:?}: the job ended {st}", fault = fault.map(|f| f.0)),
            None => {}
        }
        assert!(Instant::now() < deadline, "the job never finished after {:?}", fault.map(|f| f.0));
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    client.get(format!("{url}/api/evaluations/{id}")).header("accept", "text/csv").send().await.unwrap().bytes().await.unwrap().to_vec()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs PostgreSQL's server programs: .ci/postgres starts, stops and restarts a cluster of the test's own (.ci/run runs it with --ignored)"]
async fn a_job_survives_each_database_fault_with_the_same_impacts() {
    let mut config = common::config("faults", "sqlite", None);
    config.batch_samples = 50;
    let reference = run(&common::start(config).await, None).await;
    assert_eq!(String::from_utf8_lossy(&reference).lines().count(), 2001, "a header and 2000 rockets");

    let admin = tokio::task::spawn_blocking(|| cluster("start")).await.unwrap();
    sqlx::any::install_default_drivers();
    for fault in [Fault::Restart, Fault::Terminate, Fault::Stop15s, Fault::MaxConnections] {
        let db = tolplan::store::fresh_database_url(&admin, &format!("faults_{fault:?}"));
        let name = url::Url::parse(&db).unwrap().path().trim_start_matches('/').to_string();
        let mut config = common::config("faults", &format!("{fault:?}"), None);
        config.db = db.into();
        config.batch_samples = 50;
        let url = common::start(config).await;
        let csv = run(&url, Some((fault, &admin, &name))).await;
        assert!(csv == reference, "{fault:?}: the impacts differ from the run without a fault");
    }
    routes_answer_503_while_the_database_is_down(&admin).await;
}

/// With the database stopped, every route that needs it answers 503 problem+json with
/// `Retry-After` within 3 s (the pool's 2 s timeout; before, a 10 s hang and a 500), and health says
/// "degraded" as soon; started again, the same routes answer.
async fn routes_answer_503_while_the_database_is_down(admin: &str) {
    use reqwest::Method;
    let mut config = common::config("faults", "down", None);
    config.db = tolplan::store::fresh_database_url(admin, "faults_down").into();
    let url = common::start(config).await;
    let client = reqwest::Client::new();
    let tid = common::post_table(&client, &url, "plant").await["id"].as_i64().unwrap();
    tokio::task::spawn_blocking(|| cluster("stop")).await.unwrap();
    let mix = json!({"warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ", "nozzle": "LQ"});
    let routes: Vec<(Method, String, Option<Value>)> = vec![
        (Method::GET, "/api/evaluations/999".into(), None),
        (Method::GET, "/api/jobs".into(), None),
        (Method::GET, "/api/optimisations".into(), None),
        (Method::GET, "/api/cost-tables".into(), None),
        (Method::GET, format!("/api/cost-tables/{tid}"), None),
        (Method::GET, "/api/surfaces".into(), None),
        (Method::GET, "/api/rockets".into(), None),
        (Method::POST, "/api/evaluations".into(), Some(json!({"mix": mix, "samples": 100}))),
        (Method::POST, "/api/cost-tables".into(), Some(json!({"name": "other", "table": common::table(90.0)}))),
        (Method::PUT, format!("/api/cost-tables/{tid}"), Some(json!({"table": common::table(90.0)}))),
        (Method::POST, "/api/optimisations".into(), Some(json!({"cost_table_id": tid, "target_area_m2": 60000.0}))),
    ];
    for (method, path, body) in &routes {
        let started = Instant::now();
        let mut req = client.request(method.clone(), format!("{url}{path}")).timeout(Duration::from_secs(20));
        if let Some(b) = body {
            req = req.json(b);
        }
        let r = req.send().await.unwrap();
        let took = started.elapsed();
        assert_eq!(r.status(), 503, "{method} {path}");
        assert!(took < Duration::from_secs(3), "{method} {path}: answered after {took:?}");
        assert!(r.headers().contains_key("retry-after"), "{method} {path}: no Retry-After");
        assert_eq!(r.headers()["content-type"], "application/problem+json", "{method} {path}");
        let problem: Value = r.json().await.unwrap();
        assert_eq!(problem["code"], "unavailable", "{method} {path}: {problem}");
    }
    let started = Instant::now();
    let health = common::get_json(&client, &format!("{url}/api/health")).await;
    assert!(started.elapsed() < Duration::from_secs(3) && health["status"] == "degraded", "{health} after {:?}", started.elapsed());
    tokio::task::spawn_blocking(|| cluster("start")).await.unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        let r = client.get(format!("{url}/api/cost-tables/{tid}")).send().await.unwrap();
        if r.status() == 200 {
            break;
        }
        assert!(Instant::now() < deadline, "the service never came back: {}", r.status());
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}
