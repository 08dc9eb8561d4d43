//! Exactly once under races, as an outside tester drives it: identical submissions at once,
//! bursts of cost-table updates, a queue at its limit, readers racing a surface's last run.
//! Each test reproduces a fault measured against an earlier build (noted with it).

use std::time::Duration;

use futures_util::future::join_all;
use reqwest::{Client, StatusCode};
use serde_json::{Value, json};

use crate::common;

const MIX: &str = r#"{"warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4, "nozzle": "LQ"}"#;

async fn json_of(res: reqwest::Response) -> (StatusCode, Value) {
    let status = res.status();
    (status, res.json().await.unwrap_or(Value::Null))
}

async fn get(c: &Client, url: String) -> Value {
    c.get(url).send().await.unwrap().json().await.unwrap()
}

/// Measured before: 24 of 100 identical concurrent POSTs answered 500 (UNIQUE constraint failed:
/// evaluations.request_key), because the handler looked for the evaluation and then inserted it.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn identical_concurrent_submissions_get_one_evaluation_and_no_5xx() {
    let app = common::TestApp::start(common::config("races", "identical", None)).await;
    let (c, base) = (app.client.clone(), app.base.clone());
    let body: Value = serde_json::from_str(&format!(r#"{{"mix": {MIX}, "samples": 400, "seed": 31}}"#)).unwrap();
    let answers = join_all((0..100).map(|_| {
        let (c, url, body) = (c.clone(), format!("{base}/api/evaluations"), body.clone());
        async move { json_of(c.post(url).json(&body).send().await.unwrap()).await }
    }))
    .await;
    let mut ids = std::collections::BTreeSet::new();
    for (status, v) in &answers {
        assert!(status == &StatusCode::ACCEPTED || status == &StatusCode::OK, "{status}: {v}");
        ids.insert(v["evaluation_id"].as_i64().or(v["id"].as_i64()).unwrap());
    }
    assert_eq!(ids.len(), 1, "one evaluation: {ids:?}");
    let jobs = get(&c, format!("{base}/api/jobs")).await;
    assert_eq!(jobs["jobs"].as_array().unwrap().len(), 1, "one job: {jobs}");
}

/// Measured before: 7 of 8 concurrent goal POSTs on a new surface answered 500 (the surface was
/// looked for, then inserted).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn concurrent_goals_on_a_new_surface_share_one_surface() {
    let app = common::TestApp::start(common::config("races", "goals", None)).await;
    let (c, base) = (app.client.clone(), app.base.clone());
    let tid = app.create_table().await;
    let goal = json!({"cost_table_id": tid, "target_area_m2": 60000.0, "samples": 12, "seed": 7, "method": "monte_carlo"});
    let answers = join_all((0..8).map(|_| {
        let (c, url, goal) = (c.clone(), format!("{base}/api/optimisations"), goal.clone());
        async move { json_of(c.post(url).json(&goal).send().await.unwrap()).await }
    }))
    .await;
    let mut surfaces = std::collections::BTreeSet::new();
    for (status, v) in &answers {
        assert!(status == &StatusCode::ACCEPTED || status == &StatusCode::CREATED, "{status}: {v}");
        surfaces.insert(v["surface"]["id"].as_i64().unwrap());
    }
    assert_eq!(surfaces.len(), 1, "{surfaces:?}");
    // Fourteen runs, one job each.
    assert_eq!(get(&c, format!("{base}/api/jobs")).await["jobs"].as_array().unwrap().len(), 14);
    // Every goal is solved once, on version 1 of its table.
    for (_, v) in &answers {
        let id = v["id"].as_i64().unwrap();
        app.solved(id).await;
        let h = app.history(id).await;
        assert_eq!(h.len(), 1, "goal {id}: {h:?}");
        assert_eq!(h[0]["reason"], "created");
    }
}

/// Measured before: 12 concurrent reads of a goal whose surface had just finished made 6 "created"
/// versions instead of 1, and 4 of 1 280 goal reads answered 500.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn readers_racing_a_surfaces_last_run_never_make_versions() {
    let app = common::TestApp::start(common::config("races", "readers", None)).await;
    let (c, base) = (app.client.clone(), app.base.clone());
    let tid = app.create_table().await;
    let (status, g) = json_of(
        c.post(format!("{base}/api/optimisations"))
            .json(&json!({"cost_table_id": tid, "target_area_m2": 60000.0, "samples": 40, "seed": 8, "method": "monte_carlo"}))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, StatusCode::ACCEPTED);
    let id = g["id"].as_i64().unwrap();
    // Twelve readers read the goal over and over until it is solved (the surface finishing under them).
    let readers = join_all((0..12).map(|_| {
        let (c, base) = (c.clone(), base.clone());
        async move {
            let mut reads = 0;
            loop {
                let res = c.get(format!("{base}/api/optimisations/{id}")).send().await.unwrap();
                assert_eq!(res.status(), StatusCode::OK);
                reads += 1;
                if res.json::<Value>().await.unwrap()["state"] == "solved" {
                    return reads;
                }
                tokio::time::sleep(Duration::from_millis(5)).await;
            }
        }
    }))
    .await;
    assert!(readers.iter().sum::<usize>() >= 12);
    let h = app.history(id).await;
    assert_eq!(h.len(), 1, "one created version: {h:?}");
    // More reads of the solved goal change nothing.
    join_all((0..50).map(|_| c.get(format!("{base}/api/optimisations/{id}")).send())).await;
    assert_eq!(app.history(id).await.len(), 1);
}

/// Measured before: in a 30-way burst of PUTs, 22 of 30 answers carried another request's table
/// (the handler re-read "the latest" after committing).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_put_answers_with_the_version_it_wrote() {
    let app = common::TestApp::start(common::config("races", "puts", None)).await;
    let (c, base) = (app.client.clone(), app.base.clone());
    let tid = app.create_table().await;
    let answers = join_all((0..30).map(|k| {
        let (c, url) = (c.clone(), format!("{base}/api/cost-tables/{tid}"));
        async move { (k, json_of(c.put(url).json(&json!({"table": common::table(100.0 + k as f64)})).send().await.unwrap()).await) }
    }))
    .await;
    let mut versions = std::collections::BTreeSet::new();
    for (k, (status, v)) in &answers {
        assert_eq!(*status, StatusCode::OK, "{v}");
        assert_eq!(v["table"]["steps"][3]["levels"][1]["cost"], 100.0 + *k as f64, "answer {k} carries its own table: {v}");
        versions.insert(v["version"].as_i64().unwrap());
    }
    assert_eq!(versions, (2..=31).collect(), "thirty distinct versions");
    // And each stored version is the body of the request that got it.
    let stored = get(&c, format!("{base}/api/cost-tables/{tid}/versions")).await;
    for (_, (_, v)) in &answers {
        let n = v["version"].as_i64().unwrap() as usize;
        assert_eq!(stored["versions"][n - 1]["table"], v["table"]);
    }
}

/// Measured before: 1 of 3 bursts of 120 PUTs ended with the goal on v380 while its table was at
/// v381, and repeated re-solves made 1 202 duplicate solution versions, some on older versions.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_burst_of_updates_ends_with_the_goal_on_the_last_version_and_no_duplicates() {
    let cfg = common::config("races", "burst", None);
    let db = cfg.db.clone();
    let app = common::TestApp::start(cfg).await;
    let (c, base) = (app.client.clone(), app.base.clone());
    let tid = app.create_table().await;
    let (_, g) = json_of(
        c.post(format!("{base}/api/optimisations"))
            .json(&json!({"cost_table_id": tid, "target_area_m2": 60000.0, "samples": 12, "seed": 9}))
            .send()
            .await
            .unwrap(),
    )
    .await;
    let id = g["id"].as_i64().unwrap();
    app.solved(id).await;
    let statuses = join_all((0..120).map(|k| {
        let (c, url) = (c.clone(), format!("{base}/api/cost-tables/{tid}"));
        async move { c.put(url).json(&json!({"table": common::table(60.0 + k as f64)})).send().await.unwrap().status() }
    }))
    .await;
    assert!(statuses.iter().all(|s| *s == StatusCode::OK), "{statuses:?}");
    // The duty pass finishes whatever the burst left: the goal ends on the last version.
    let mut h = Vec::new();
    for _ in 0..400 {
        h = app.history(id).await;
        if h.last().unwrap()["cost_table_version"] == 121 {
            break;
        }
        tokio::time::sleep(Duration::from_millis(25)).await;
    }
    assert_eq!(h.last().unwrap()["cost_table_version"], 121, "on the table's last version");
    let on: Vec<i64> = h.iter().map(|v| v["cost_table_version"].as_i64().unwrap()).collect();
    assert!(on.windows(2).all(|w| w[0] < w[1]), "one version per table version, never an older one after a newer: {on:?}");
    let numbers: Vec<i64> = h.iter().map(|v| v["version"].as_i64().unwrap()).collect();
    assert_eq!(numbers, (1..=h.len() as i64).collect::<Vec<_>>());
    // Re-solving the unchanged goal (`tolplan reoptimize` on the same database) adds nothing.
    let out =
        std::process::Command::new(env!("CARGO_BIN_EXE_tolplan")).args(["reoptimize", "--db", db.to_str().unwrap()]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "no goal has changed inputs");
    assert_eq!(app.history(id).await.len(), h.len());
}

/// Measured before: 60 concurrent POSTs with 10 free slots were all accepted (depth 114), and
/// re-posting a cancelled request skipped the check.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_queue_holds_at_its_limit_under_concurrent_submissions() {
    let mut cfg = common::config("races", "queue", None);
    cfg.max_queue = 10;
    let app = common::TestApp::start(cfg).await;
    let (c, base) = (app.client.clone(), app.base.clone());
    let body = |seed: u64| serde_json::from_str::<Value>(&format!(r#"{{"mix": {MIX}, "samples": 50000, "seed": {seed}}}"#)).unwrap();
    let answers = join_all((0..60).map(|k| {
        let (c, url, body) = (c.clone(), format!("{base}/api/evaluations"), body(100 + k));
        async move { (100 + k, json_of(c.post(url).json(&body).send().await.unwrap()).await) }
    }))
    .await;
    let accepted: Vec<(u64, &Value)> = answers.iter().filter(|(_, (s, _))| *s == StatusCode::ACCEPTED).map(|(k, (_, v))| (*k, v)).collect();
    let refused = answers.iter().filter(|(_, (s, _))| *s == StatusCode::TOO_MANY_REQUESTS).count();
    assert_eq!(accepted.len(), 10, "exactly the free slots");
    assert_eq!(refused, 50);
    assert_eq!(get(&c, format!("{base}/api/health")).await["queue_depth"], 10);
    // Cancelling one frees its slot, which a new request takes.
    let (cancelled_seed, cancelled) = accepted[0];
    let res = c.post(format!("{base}/api/jobs/{}/cancel", cancelled["job"]["id"])).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::OK);
    let (status, _) = json_of(c.post(format!("{base}/api/evaluations")).json(&body(999)).send().await.unwrap()).await;
    assert_eq!(status, StatusCode::ACCEPTED);
    // The cancelled request posted again needs a new job, hence a slot like any other: 429.
    let (status, v) = json_of(c.post(format!("{base}/api/evaluations")).json(&body(cancelled_seed)).send().await.unwrap()).await;
    assert_eq!(status, StatusCode::TOO_MANY_REQUESTS, "{v}");
    assert_eq!(get(&c, format!("{base}/api/health")).await["queue_depth"], 10);
    for job in get(&c, format!("{base}/api/jobs")).await["jobs"].as_array().unwrap() {
        c.post(format!("{base}/api/jobs/{}/cancel", job["id"])).send().await.unwrap();
    }
}
