//! Goals over HTTP: solved once their surface is fitted, solved again when their cost table gets a
//! new version (both versions in the history), and by the nightly run under a controlled clock.

use std::sync::Arc;
use std::time::Duration;

use reqwest::StatusCode;
use serde_json::{Value, json};
use tokio_util::sync::CancellationToken;
use tolplan::planning::Planner;
use tolplan::runtime::nightly::{DayTime, ManualClock, run as nightly};
use tolplan::store::Store;

use crate::common;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn goals_are_solved_again_when_their_cost_table_changes_and_nightly() {
    let config = common::config("reopt", "flow", None);
    let db = config.db.clone();
    let app = common::TestApp::start(config).await;
    let (c, base) = (app.client.clone(), app.base.clone());
    let post = |url: String, body: Value| c.post(url).json(&body).send();
    let t: Value = post(format!("{base}/api/cost-tables"), json!({"name": "plant A", "table": common::table(95.0)}))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let other: Value = post(format!("{base}/api/cost-tables"), json!({"name": "plant B", "table": common::table(95.0)}))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let (tid, oid) = (t["id"].as_i64().unwrap(), other["id"].as_i64().unwrap());

    // Bad goals are refused with the field.
    let bad = post(format!("{base}/api/optimisations"), json!({"cost_table_id": tid, "target_area_m2": -1.0})).await.unwrap();
    assert_eq!(bad.status(), StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(bad.json::<Value>().await.unwrap()["field"], "target_area_m2");
    let bad = post(format!("{base}/api/optimisations"), json!({"cost_table_id": 999, "target_area_m2": 6e4})).await.unwrap();
    assert_eq!(bad.json::<Value>().await.unwrap()["field"], "cost_table_id");

    let goal = json!({"cost_table_id": tid, "target_area_m2": 60000.0, "samples": 12, "name": "A at 60k", "method": "monte_carlo"});
    let r = post(format!("{base}/api/optimisations"), goal).await.unwrap();
    assert_eq!(r.status(), StatusCode::ACCEPTED, "the surface is not fitted yet");
    let id = r.json::<Value>().await.unwrap()["id"].as_i64().unwrap();
    let g = app.solved(id).await;
    let v1 = &g["solution"];
    assert_eq!(v1["version"], 1);
    assert_eq!(v1["reason"], "created");
    assert_eq!(v1["result"]["proved_optimal"], true);
    assert!(v1["confirmation"]["evaluation_id"].is_i64());
    // A goal on the same surface is answered at once.
    let r = post(
        format!("{base}/api/optimisations"),
        json!({"cost_table_id": oid, "target_area_m2": 60000.0, "samples": 12, "method": "monte_carlo"}),
    )
    .await
    .unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let other_goal = r.json::<Value>().await.unwrap()["id"].as_i64().unwrap();

    // A new version of the table: its goal is solved again, the other table's goal is not.
    let r = c.put(format!("{base}/api/cost-tables/{tid}")).json(&json!({"table": common::table(45.0)})).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    let put: Value = r.json().await.unwrap();
    assert_eq!(put["version"], 2);
    // The PUT answers with the goal to solve again; the duty pass solves it.
    assert_eq!(put["goals_to_solve"], json!([id]));
    app.goal_when(id, "solved on version 2", |g| g["solution"]["cost_table_version"] == 2).await;
    let h = app.history(id).await;
    assert_eq!(h.len(), 2);
    assert_eq!((h[0]["cost_table_version"].as_i64(), h[1]["cost_table_version"].as_i64()), (Some(1), Some(2)));
    assert_eq!(h[1]["reason"], "cost_table_changed");
    let ch = &h[1]["changes"];
    assert_eq!(ch["previous_version"], 1);
    let (before, after) = (h[0]["result"]["cost"].as_f64().unwrap(), h[1]["result"]["cost"].as_f64().unwrap());
    assert!((ch["cost_change"].as_f64().unwrap() - (after - before)).abs() < 1e-9);
    assert!(after <= before, "a cheaper nozzle level cannot make the optimum dearer");
    assert_eq!(app.history(other_goal).await.len(), 1);

    // The nightly run, on a second connection to the same database with a clock set by hand.
    let store = Store::open(&db).await.unwrap();
    // Once the goal is at rest: version 2's confirming run done and the duty it leaves (to read
    // its verdict) discharged. A duty still pending would re-solve on the version written below,
    // correctly, but before the nightly run (seen on PostgreSQL under load).
    for _ in 0..4800 {
        let g = app.get(&format!("/api/optimisations/{id}")).await;
        if g["solution"]["confirmation"]["state"] == "done" && store.duty(id).await.unwrap().is_none() {
            break;
        }
        tokio::time::sleep(Duration::from_millis(25)).await;
    }
    assert!(store.duty(id).await.unwrap().is_none(), "goal {id} did not come to rest");
    let planner = Planner::new(store.clone(), 100);
    let day = 20_800 * 86_400; // a midnight, UTC
    let clock = Arc::new(ManualClock::new(day + 3600 + 59 * 60)); // 01:59
    let stop = CancellationToken::new();
    let task = tokio::spawn(nightly(planner, DayTime { hour: 2, minute: 0 }, clock.clone(), stop.clone()));
    // The table changes behind the service's back: a version written straight into the database,
    // without the duty to re-solve that the store writes with it (as a database from before the
    // duties were kept would hold). Only the nightly pass can find it.
    sqlx::query("INSERT INTO cost_table_versions (cost_table_id, version, table_json) VALUES ($1, 3, $2)")
        .bind(tid)
        .bind(common::table(50.0).to_string())
        .execute(&store.pool)
        .await
        .unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert_eq!(app.history(id).await.len(), 2, "nothing runs before 02:00");
    clock.set(day + 2 * 3600);
    let mut h = Vec::new();
    for _ in 0..200 {
        h = app.history(id).await;
        if h.len() == 3 {
            break;
        }
        tokio::time::sleep(Duration::from_millis(25)).await;
    }
    assert_eq!(h.len(), 3, "the nightly run re-solved the changed goal");
    assert_eq!(h[2]["reason"], "nightly");
    assert_eq!(h[2]["cost_table_version"], 3);
    // The goal whose inputs did not change is left alone.
    assert_eq!(app.history(other_goal).await.len(), 1);
    stop.cancel();
    task.await.unwrap();

    // The trade-off curve of the table on the goal's surface.
    let sid = g["surface"]["id"].as_i64().unwrap();
    let tr: Value = c.get(format!("{base}/api/cost-tables/{tid}/tradeoff?surface_id={sid}")).send().await.unwrap().json().await.unwrap();
    let pts = tr["points"].as_array().unwrap();
    assert!(pts.len() >= 2);
    assert!(pts.windows(2).all(|w| w[0]["cost"].as_f64() <= w[1]["cost"].as_f64() && w[0]["area_m2"].as_f64() > w[1]["area_m2"].as_f64()));
}

/// A goal's `confirm_seed` gives its confirming run its own dice. Measured before: the field was
/// accepted and stored, but the confirming run used the surface's seed all the same.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_confirming_run_uses_the_goals_confirm_seed() {
    let app = common::TestApp::start(common::config("reopt", "confirm-seed", None)).await;
    let (c, base) = (app.client.clone(), app.base.clone());
    let tid = app.create_table().await;
    let mut seeds = Vec::new();
    for confirm_seed in [None, Some(77)] {
        let mut goal = json!({"cost_table_id": tid, "target_area_m2": 60000.0, "samples": 12, "seed": 5});
        if let Some(s) = confirm_seed {
            goal["confirm_seed"] = json!(s);
        }
        let id = c.post(format!("{base}/api/optimisations")).json(&goal).send().await.unwrap().json::<Value>().await.unwrap()["id"]
            .as_i64()
            .unwrap();
        let g = app.solved(id).await;
        let e = g["solution"]["confirmation"]["evaluation_id"].as_i64().unwrap();
        let eval: Value = c.get(format!("{base}/api/evaluations/{e}")).send().await.unwrap().json().await.unwrap();
        seeds.push(eval["request"]["seed"].as_u64().unwrap());
    }
    assert_eq!(seeds, vec![5, 77], "the surface's seed by default, the goal's confirm_seed when given");
}

/// A goal no mix meets gets one answer per change of its inputs: its confirming run shows the
/// target missed, as the surface said, and no correction round follows (before, a 1000 m² target
/// stored versions 2–4 as `confirmation_missed`, with the same mix, area and evaluation).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_infeasible_goal_stores_one_version_per_input_change() {
    let app = common::TestApp::start(common::config("reopt", "infeasible", None)).await;
    let tid = app.create_table().await;
    let body = json!({"cost_table_id": tid, "target_area_m2": 1000.0, "samples": 40});
    let g: Value = app.client.post(format!("{}/api/optimisations", app.base)).json(&body).send().await.unwrap().json().await.unwrap();
    let id = g["id"].as_i64().unwrap();
    assert_eq!(g["solution"]["result"]["feasible"], false, "{g}");
    let confirmed = |g: &Value| g["solution"]["confirmation"]["state"] == "done";
    let g = app.goal_when(id, "confirmed", confirmed).await;
    assert_eq!(g["solution"]["confirmation"]["verdict"]["missed_at_95"], true);
    // Past the duty pass's poll (2 s) and the duties of the finished run: still one version.
    tokio::time::sleep(Duration::from_millis(2500)).await;
    assert_eq!(app.history(id).await.len(), 1, "no correction round for a goal no mix meets");

    // A new version of its table: one more answer, and again no rounds.
    let put =
        app.client.put(format!("{}/api/cost-tables/{tid}", app.base)).json(&json!({"table": common::table(80.0)})).send().await.unwrap();
    assert_eq!(put.status(), StatusCode::OK);
    app.goal_when(id, "solved on version 2", |g| g["solution"]["cost_table_version"] == 2 && confirmed(g)).await;
    tokio::time::sleep(Duration::from_millis(2500)).await;
    let h = app.history(id).await;
    assert_eq!(h.len(), 2, "{h:?}");
    assert_eq!((h[0]["round"].as_i64(), h[1]["round"].as_i64(), h[1]["reason"].as_str()), (Some(0), Some(0), Some("cost_table_changed")));
}
