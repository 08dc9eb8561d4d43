//! Goals on the linear surface (the default): solved at once, the same plan whatever the size of
//! the confirming run, and a surface deliberately wrong by 10 % corrected by its confirming runs.

use std::time::Duration;

use reqwest::StatusCode;
use serde_json::{Value, json};

use crate::common;

/// The goal once its latest version's confirming run is done and calls for no further round (the
/// target is not shown missed, or three rounds are spent).
async fn settled(app: &common::TestApp, id: i64) -> Value {
    app.goal_when(id, "settled", |g| {
        let s = &g["solution"];
        s["confirmation"]["state"] == "done" && (s["confirmation"]["verdict"]["missed_at_95"] == false || s["round"] == 3)
    })
    .await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_linear_goal_is_solved_at_once_and_its_plan_does_not_move_with_the_confirming_run() {
    let app = common::TestApp::start(common::config("linear", "sizes", None)).await;
    let (c, base) = (app.client.clone(), app.base.clone());
    let tid = app.create_table().await;
    let mut mixes = Vec::new();
    for samples in [200, 1000, 5000] {
        let r = c
            .post(format!("{base}/api/optimisations"))
            .json(&json!({"cost_table_id": tid, "target_area_m2": 60000.0, "samples": samples, "confirm_precision": null}))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), StatusCode::CREATED, "a linear surface is built in the request: solved at once");
        let g: Value = r.json().await.unwrap();
        assert_eq!(g["solution"]["result"]["surface_method"], "linear");
        let id = g["id"].as_i64().unwrap();
        let g = settled(&app, id).await;
        let s = &g["solution"];
        let v = &s["confirmation"]["verdict"];
        assert_eq!(v["samples"], samples);
        assert_eq!(v["missed_at_95"], false, "{samples} rockets: {v}");
        let (lo, hi, area) = (v["lower95_m2"].as_f64().unwrap(), v["upper95_m2"].as_f64().unwrap(), v["area_m2"].as_f64().unwrap());
        assert!(lo < area && area < hi);
        assert_eq!(app.history(id).await.len(), 1, "{samples} rockets: no correction round");
        mixes.push(s["result"]["mix"].clone());
        // The contributions of the chosen mix add to 1 in each share.
        let shares = s["result"]["contributions"].as_array().unwrap();
        for key in ["range_share", "drift_share", "area_share"] {
            let sum: f64 = shares.iter().map(|x| x[key].as_f64().unwrap()).sum();
            assert!((sum - 1.0).abs() < 1e-12, "{key}: {sum}");
        }
    }
    assert_eq!(mixes[0], mixes[1]);
    assert_eq!(mixes[1], mixes[2]);

    // The surface shows what it was built from: the derivatives and the check.
    let g: Value = c.get(format!("{base}/api/optimisations/1")).send().await.unwrap().json().await.unwrap();
    let sid = g["surface"]["id"].as_i64().unwrap();
    let s: Value = c.get(format!("{base}/api/surfaces/{sid}")).send().await.unwrap().json().await.unwrap();
    let lin = &s["result"]["linear"];
    assert_eq!(lin["sensitivities"].as_array().unwrap().len(), 4);
    assert!(lin["flights_sensitivities"].as_u64().unwrap() <= 4 * 4 + 1);
    assert_eq!(lin["checks"].as_array().unwrap().len(), 4);
    assert_eq!(lin["fallback"], json!([]));
    assert_eq!(s["result"]["surface"]["method"], "linear");

    // Any mix's contributions, on that surface; the nozzle drives the paper's Case 4.
    let r = c
        .post(format!("{base}/api/surfaces/{sid}/contributions"))
        .json(&json!({"mix": {"warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ", "nozzle": "LQ"}}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    let t: Value = r.json().await.unwrap();
    assert_eq!(t["contributions"][0]["name"], "nozzle");
    assert!(t["contributions"][0]["area_share"].as_f64().unwrap() > 0.9, "{t}");
    let sum: f64 = t["contributions"].as_array().unwrap().iter().map(|x| x["area_share"].as_f64().unwrap()).sum();
    assert!((sum - 1.0).abs() < 1e-12, "Case 4's shares add to {sum}");
    let bad = c.post(format!("{base}/api/surfaces/{sid}/contributions")).json(&json!({"mix": {"fins": "SQ"}})).send().await.unwrap();
    assert_eq!(bad.status(), StatusCode::UNPROCESSABLE_ENTITY);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_surface_wrong_by_ten_percent_is_corrected_by_its_confirming_runs() {
    let mut config = common::config("linear", "wrong", None);
    // The test hook: every surface 10 % optimistic in both variances.
    config.surface_scale = 0.9;
    let app = common::TestApp::start(config).await;
    let (c, base) = (app.client.clone(), app.base.clone());
    let tid = app.create_table().await;
    // 4000 confirming rockets: the area's one-sided 95 % bounds are about ±3.6 % there (from the
    // impacts' own kurtosis), so a miss of some 11 % is shown beyond the run's sampling error; at
    // 1000 rockets (±7 %) it may not be, and then rightly nothing is corrected.
    let post = |target: f64| {
        c.post(format!("{base}/api/optimisations")).json(&json!({"cost_table_id": tid, "target_area_m2": target, "samples": 4000})).send()
    };
    // A target just above a mix on the trade-off curve, so that the optimistic surface chooses a mix
    // whose true area is about 11 % over the target (a target far from any mix would hide the error).
    let probe: Value = post(60000.0).await.unwrap().json().await.unwrap();
    let curve = probe["solution"]["result"]["tradeoff"].as_array().unwrap().clone();
    let point = &curve[curve.len() / 2];
    let target = point["area_m2"].as_f64().unwrap() * 1.0001;
    let g: Value = post(target).await.unwrap().json().await.unwrap();
    assert_eq!(g["solution"]["result"]["mix"], point["mix"]);
    let id = g["id"].as_i64().unwrap();
    let g = settled(&app, id).await;
    let h = app.history(id).await;
    assert!(h.len() >= 2 && h.len() <= 4, "one to three rounds: {}", h.len());
    let first = &h[0];
    assert_eq!((first["round"].as_i64(), first["reason"].as_str()), (Some(0), Some("created")));
    assert_eq!(first["confirmation"]["verdict"]["missed_at_95"], true, "the 10 % optimistic surface misses: {}", first["confirmation"]);
    for (k, v) in h.iter().enumerate().skip(1) {
        assert_eq!(v["round"].as_i64(), Some(k as i64));
        assert_eq!(v["reason"], "confirmation_missed");
        let corr = &v["result"]["correction"];
        assert_eq!(corr["round"].as_i64(), Some(k as i64));
        // The run's variances over the 10 % optimistic prediction: about 1/0.9 each.
        for key in ["range_variance_scale", "drift_variance_scale"] {
            let f = corr[key].as_f64().unwrap();
            assert!((1.0..1.25).contains(&f), "{key} {f}");
        }
    }
    let last = &g["solution"];
    assert_eq!(last["confirmation"]["verdict"]["missed_at_95"], false, "{}", last["confirmation"]);
    assert_eq!(last["confirmation"]["confirmed"], true, "{}", last["confirmation"]);
    assert!(
        last["result"]["cost"].as_f64().unwrap() >= first["result"]["cost"].as_f64().unwrap(),
        "a corrected (less optimistic) surface cannot make the plan cheaper"
    );
}

/// Issue 23, item 3, the service's path: a linear surface whose check refuses the nozzle's terms
/// (its limits 30 times the reference's) sizes the nozzle's single-error run to the stated
/// precision up front (more than the request's 200 rockets), is not finished before that run is
/// done and has met it, and states the precision it was held to and reached. A goal on it says
/// which terms came from Monte Carlo runs.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_fallback_term_is_run_to_its_stated_precision() {
    let app = common::TestApp::start(common::config("linear", "fallback", None)).await;
    let (c, base) = (app.client.clone(), app.base.clone());
    let mut design = serde_json::to_value(tolplan::rocket::reference_design()).unwrap();
    for c in design["characteristics"].as_array_mut().unwrap() {
        if c["name"] == "nozzle" {
            for key in ["lsl", "usl"] {
                c[key] = json!(c[key].as_f64().unwrap() * 30.0);
            }
        }
    }
    let r: Value = c.post(format!("{base}/api/rockets")).json(&json!({ "design": design })).send().await.unwrap().json().await.unwrap();
    let rocket_id = r["id"].as_i64().unwrap();
    let body = json!({ "rocket_id": rocket_id, "samples": 200 });
    let s: Value = c.post(format!("{base}/api/surfaces")).json(&body).send().await.unwrap().json().await.unwrap();
    let sid = s["id"].as_i64().unwrap();
    assert_eq!(s["runs_total"], 1, "one fallback run, the nozzle's: {s}");
    let s = loop {
        let s = common::get_json(&c, &format!("{base}/api/surfaces/{sid}")).await;
        if s["state"] == "done" {
            break s;
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    };
    let lin = &s["result"]["linear"];
    assert_eq!(lin["fallback"], json!(["nozzle"]), "{lin}");
    let term = &lin["fallback_terms"][0];
    assert_eq!(term["role"], "single:nozzle", "{term}");
    assert_eq!(term["stated_precision"], 0.05);
    let (planned, samples) = (term["planned_samples"].as_u64().unwrap(), term["samples"].as_u64().unwrap());
    assert!(planned > 1000 && samples >= planned, "sized from the check's kurtosis: {term}");
    assert_eq!(term["precision_met"], true, "{term}");
    for w in term["achieved_precision"].as_array().unwrap() {
        assert!(w.as_f64().unwrap() <= 0.05, "{term}");
    }
    // The term is that run's: its evaluation has the rockets the term states.
    let runs = s["result"]["evaluations"].as_array().unwrap();
    assert_eq!(runs.len(), 1);
    let e = common::get_json(&c, &format!("{base}/api/evaluations/{}", runs[0]["evaluation_id"])).await;
    assert_eq!(e["result"]["samples"].as_u64(), Some(samples), "{}", e["result"]["samples"]);
    assert_eq!(s["result"]["surface"]["monte_carlo_terms"], json!(["nozzle"]));
    eprintln!("the nozzle at ×30 through the service: {term}");
    // Asked again, the same surface: nothing more is queued.
    let again: Value = c.post(format!("{base}/api/surfaces")).json(&body).send().await.unwrap().json().await.unwrap();
    assert_eq!(again["id"], sid);
    // A goal on it names the terms its prediction took from Monte Carlo runs.
    let tid = app.create_table().await;
    let goal = json!({ "rocket_id": rocket_id, "samples": 200, "cost_table_id": tid, "target_area_m2": 1e12 });
    let r = c.post(format!("{base}/api/optimisations")).json(&goal).send().await.unwrap();
    let g: Value = r.json().await.unwrap();
    let id = g["id"].as_i64().unwrap();
    let g = loop {
        let g = common::get_json(&c, &format!("{base}/api/optimisations/{id}")).await;
        if !g["solution"]["result"].is_null() {
            break g;
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    };
    assert_eq!(g["solution"]["result"]["monte_carlo_terms"], json!(["nozzle"]), "{}", g["solution"]["result"]);
}
