//! Issue 29, item 2: a goal's confirming run stops at the precision it needs. At the default
//! precision the reference design's run stops at its first check, 100 rockets, with an interval
//! no wider than the plain one of today's 1000; where it stops depends on the request alone,
//! not on the number of workers or the size of the store's batches, for an area goal and for a
//! requirement sheet's (whose run stops once its controlled PEs are as precise as all its samples
//! would make them); and a precision that is no fraction is refused with its field.

use reqwest::StatusCode;
use serde_json::{Value, json};

use crate::common::{self, TestApp};

/// Posts a 60 000 m² goal with `extra` fields on a fresh table; the settled goal.
async fn goal(app: &TestApp, extra: Value) -> Value {
    let tid = app.create_table().await;
    let mut body = json!({"cost_table_id": tid, "target_area_m2": 60000.0});
    body.as_object_mut().unwrap().extend(extra.as_object().unwrap().clone());
    let r = app.client.post(format!("{}/api/optimisations", app.base)).json(&body).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::CREATED, "{}", r.text().await.unwrap());
    let id = r.json::<Value>().await.unwrap()["id"].as_i64().unwrap();
    app.goal_when(id, "confirmed", |g| g["solution"]["confirmation"]["state"] == "done" && g["solution"]["round"] == 0).await
}

/// The impacts of goal `g`'s confirming run as CSV.
async fn csv(app: &TestApp, g: &Value) -> String {
    let url = format!("{}/api/evaluations/{}", app.base, g["solution"]["confirmation"]["evaluation_id"]);
    let r = app.client.get(url).header("accept", "text/csv").send().await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    r.text().await.unwrap()
}

/// The relative half-width of an interval [lo, hi] about `area`.
fn half_width(ci: &Value, area: &Value) -> f64 {
    (ci[1].as_f64().unwrap() - ci[0].as_f64().unwrap()) / (2.0 * area.as_f64().unwrap())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_confirming_run_stops_at_its_first_check_with_an_interval_no_wider_than_1000_plain_rockets() {
    let app = TestApp::start(common::config("sized", "default", None)).await;
    let g = goal(&app, json!({})).await;
    assert_eq!(g["request"]["confirm_precision"], 0.062, "the default is stated");
    let c = &g["solution"]["confirmation"];
    let v = &c["verdict"];
    assert_eq!(v["samples"], 100, "the first check: {v}");
    assert_eq!(v["controlled"], true, "{v}");
    let sized = half_width(&v["area_ci95_m2"], &v["area_m2"]);
    assert!(sized <= 0.062, "{sized}");
    // What is stored is those 100 rockets: the result, the job's count and the impacts.
    let e = app.get(&format!("/api/evaluations/{}", c["evaluation_id"])).await;
    assert_eq!(e["result"]["samples"], 100);
    assert_eq!(e["job"]["samples_done"], 100, "{}", e["job"]);
    assert_eq!(csv(&app, &g).await.lines().count(), 1 + 100, "a header and 100 rockets");

    // Today's run: the same goal flying all 1000, whose plain interval the sized one must not exceed.
    let all = goal(&app, json!({"confirm_precision": null})).await;
    assert_eq!(all["request"]["confirm_precision"], Value::Null);
    let (v1000, id1000) = (&all["solution"]["confirmation"]["verdict"], &all["solution"]["confirmation"]["evaluation_id"]);
    assert_eq!(v1000["samples"], 1000);
    let plain = &app.get(&format!("/api/evaluations/{id1000}")).await["result"]["dispersion"];
    let today = half_width(&plain["area_ci95_m2"], &plain["area_m2"]);
    eprintln!("the confirming run: 100 controlled rockets ±{sized:.4}; 1000 plain ±{today:.4}");
    assert!(sized <= today, "100 controlled rockets ±{sized:.4} against 1000 plain ±{today:.4}");
    // The two runs judge the same plan alike: within the sized run's interval of each other.
    let (a, b) = (v["area_m2"].as_f64().unwrap(), v1000["area_m2"].as_f64().unwrap());
    assert!((a / b - 1.0).abs() < sized, "{a} against {b}");
    assert_eq!(g["solution"]["result"]["mix"], all["solution"]["result"]["mix"]);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn where_a_run_stops_depends_on_its_request_alone() {
    // A precision the first check does not reach, so that the run goes on through several.
    let extra = json!({"confirm_precision": 0.0025});
    let one = TestApp::start(common::config("sized", "one_worker", None)).await;
    let three =
        TestApp::start(tolplan::service::ServeConfig { workers: 3, batch_samples: 7, ..common::config("sized", "three_workers", None) })
            .await;
    let (a, b) = tokio::join!(goal(&one, extra.clone()), goal(&three, extra));
    let (va, vb) = (&a["solution"]["confirmation"]["verdict"], &b["solution"]["confirmation"]["verdict"]);
    let n = va["samples"].as_u64().unwrap();
    eprintln!("at ±0.25 % the run stops at {n} rockets");
    assert!(n > 100 && n < 1000, "a later check: {va}");
    assert_eq!(va, vb, "the same stopping point and the same numbers");
    assert!(half_width(&va["area_ci95_m2"], &va["area_m2"]) <= 0.0025, "{va}");
    let (ca, cb) = tokio::join!(csv(&one, &a), csv(&three, &b));
    assert_eq!(ca.lines().count() as u64, 1 + n);
    assert_eq!(ca, cb, "the same rockets, byte for byte");
}

/// A requirement sheet's confirming run stops at the same check on 1 worker with batches of 50 and
/// on 3 with batches of 7: at most 5000 rockets, so that the PEs' controlled intervals need more
/// than the first check to be as narrow as 5000 plain rockets' would be.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn where_a_sheets_run_stops_depends_on_its_request_alone() {
    let one = TestApp::start(common::config("sized", "sheet_one_worker", None)).await;
    let three = TestApp::start(tolplan::service::ServeConfig {
        workers: 3,
        batch_samples: 7,
        ..common::config("sized", "sheet_three_workers", None)
    })
    .await;
    let sheet = async |app: &TestApp| {
        let mut body: Value = serde_json::from_str(include_str!("../../static/examples/two-ranges-sheet.json")).unwrap();
        body["cost_table_id"] = json!(app.create_table().await);
        body["samples"] = json!(5000);
        let r = app.client.post(format!("{}/api/optimisations", app.base)).json(&body).send().await.unwrap();
        assert_eq!(r.status(), StatusCode::CREATED, "{}", r.text().await.unwrap());
        let id = r.json::<Value>().await.unwrap()["id"].as_i64().unwrap();
        app.goal_when(id, "confirmed", |g| g["solution"]["confirmation"]["state"] == "done").await
    };
    let (a, b) = tokio::join!(sheet(&one), sheet(&three));
    let (va, vb) = (&a["solution"]["confirmation"]["sheet_verdict"], &b["solution"]["confirmation"]["sheet_verdict"]);
    let n = va["samples"].as_u64().unwrap();
    eprintln!("the sheet's run stops at {n} of 5000 rockets");
    assert!(n > 100 && n < 5000, "a later check: {va}");
    assert_eq!(va, vb, "the same stopping point and the same numbers");
    let (ca, cb) = tokio::join!(csv(&one, &a), csv(&three, &b));
    assert_eq!(ca.lines().count() as u64, 1 + n);
    assert_eq!(ca, cb, "the same rockets, byte for byte");
}

/// A 95 % ellipse goal's run is judged on its controlled 95 % ellipse, and stops at the first
/// check at which that interval is as narrow as all its 1000 plain rockets' would be.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_ellipse_goals_run_is_judged_on_its_controlled_ellipse() {
    let app = TestApp::start(common::config("sized", "ellipse", None)).await;
    let g = goal(&app, json!({"area_kind": "ellipse95", "target_area_m2": 200000.0})).await;
    let v = &g["solution"]["confirmation"]["verdict"];
    assert_eq!(v["controlled"], true, "{v}");
    let run = app.get(&format!("/api/evaluations/{}", g["solution"]["confirmation"]["evaluation_id"])).await;
    let c = &run["result"]["controlled_statistics"][0];
    assert_eq!(c["statistic"], "ellipse95_area", "{}", run["result"]);
    assert_eq!(v["area_m2"], c["value"]);
    let n = v["samples"].as_u64().unwrap();
    eprintln!("the ellipse goal's run stops at {n} rockets: {c}");
    assert!(n < 1000, "it flew all 1000");
    let width = |e: &Value| e[1].as_f64().unwrap() - e[0].as_f64().unwrap();
    assert!(width(&c["ci95"]) <= width(&c["plain"]["ci95"]) * (n as f64 / 1000.0).sqrt(), "{c}");
}

#[tokio::test]
async fn a_precision_that_is_no_fraction_is_refused_with_its_field() {
    let app = TestApp::start(common::config("sized", "refused", None)).await;
    let tid = app.create_table().await;
    for bad in [json!(0.0), json!(1.0), json!(-0.1), json!(2), json!("0.05")] {
        let body = json!({"cost_table_id": tid, "target_area_m2": 60000.0, "confirm_precision": bad});
        let r = app.client.post(format!("{}/api/optimisations", app.base)).json(&body).send().await.unwrap();
        let status = r.status();
        let v: Value = r.json().await.unwrap();
        assert!(status == StatusCode::UNPROCESSABLE_ENTITY || status == StatusCode::BAD_REQUEST, "{bad}: {status} {v}");
        assert_eq!(v["field"], "confirm_precision", "{bad}: {v}");
    }
    assert_eq!(app.get("/api/jobs").await["jobs"], json!([]), "nothing queued");
}
