//! An evaluation whose impacts the retention policy dropped (issue 25, item 4), through the API:
//! its JSON still answers the statistics, with `impacts` null and the time they were dropped; its
//! CSV is 410 Gone with a problem naming why and what to do; and posting the same request again
//! flies them again, with a CSV byte-identical to the first.

use reqwest::StatusCode;
use serde_json::{Value, json};
use tolplan::store::Store;

use crate::common::{self, TestApp};

/// POSTs the evaluation; its id and job (which must be new: flown, not answered from the store).
async fn submit(app: &TestApp, body: &Value) -> (i64, i64) {
    let r = app.client.post(format!("{}/api/evaluations", app.base)).json(body).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::ACCEPTED, "a job is queued");
    let v: Value = r.json().await.unwrap();
    (v["evaluation_id"].as_i64().unwrap(), v["job"]["id"].as_i64().unwrap())
}

/// The CSV answer: its status, ETag, content type and body.
async fn csv(app: &TestApp, id: i64) -> (StatusCode, Option<String>, String, Vec<u8>) {
    let r = app.client.get(format!("{}/api/evaluations/{id}", app.base)).header("accept", "text/csv").send().await.unwrap();
    let header = |name: &str| r.headers().get(name).and_then(|v| v.to_str().ok()).map(str::to_string);
    let (status, etag, kind) = (r.status(), header("etag"), header("content-type").unwrap_or_default());
    (status, etag, kind, r.bytes().await.unwrap().to_vec())
}

#[tokio::test]
async fn a_pruned_evaluation_keeps_its_statistics_and_a_resubmission_flies_it_again() {
    let config = common::config("retention", "refly", None);
    let db = config.db.clone();
    let app = TestApp::start(config).await;
    let body = json!({"mix": {"warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ", "nozzle": "LQ"}, "samples": 300, "seed": 11});
    let (id, job) = submit(&app, &body).await;
    app.job_done(job).await;
    let (status, first_tag, _, first) = csv(&app, id).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(String::from_utf8_lossy(&first).lines().count(), 301);

    // Dropped as `tolplan prune --keep-days 0` would (used before now, no goal on it).
    let store = Store::open(&db).await.unwrap();
    let report = store.prune_impacts(&tolplan::store::now_iso(), false).await.unwrap();
    assert_eq!((report.evaluations.as_slice(), report.impacts), (&[id][..], 300));

    let r = app.client.get(format!("{}/api/evaluations/{id}", app.base)).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    assert_eq!(r.headers()["cache-control"], "no-cache", "not final: a resubmission changes it");
    assert!(r.headers().get("etag").is_none());
    let v: Value = r.json().await.unwrap();
    assert_eq!((v["state"].as_str(), v["impacts"].is_null()), (Some("done"), true), "{v}");
    assert_eq!(v["result"]["dispersion"]["n"], 300, "the statistics stay");
    let statistics = v["result"].clone();
    assert!(v["impacts_pruned_at"].is_string(), "{v}");

    let (status, _, kind, gone) = csv(&app, id).await;
    assert_eq!((status, kind.as_str()), (StatusCode::GONE, "application/problem+json"));
    let problem: Value = serde_json::from_slice(&gone).unwrap();
    assert_eq!(problem["code"], "gone");
    let detail = problem["detail"].as_str().unwrap();
    assert!(detail.contains("retention policy") && detail.contains("POST its request"), "{detail}");

    // Posted again: a job flies all 300 again, and the answers are what they were.
    let (again, job) = submit(&app, &body).await;
    assert_eq!(again, id);
    app.job_done(job).await;
    let (status, tag, _, refly) = csv(&app, id).await;
    assert_eq!(status, StatusCode::OK);
    assert!(refly == first, "the re-flown CSV differs from the first");
    // Final again, with a tag of its own: the tag hashes the head, which names the new job.
    assert!(tag.is_some() && tag != first_tag, "{tag:?}");
    let v = app.get(&format!("/api/evaluations/{id}")).await;
    assert_eq!(v["impacts"].as_array().map(Vec::len), Some(300));
    assert!(v.get("impacts_pruned_at").is_none(), "{v}");
    assert_eq!(v["result"], statistics, "the same statistics");
}
