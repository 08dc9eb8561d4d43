//! Sheet goals over HTTP (issue 26): a requirement sheet across conditions and the best precision
//! for a budget, posted as goals; solved on one surface per condition, confirmed on the binding
//! condition with the requirements read off the flown rockets, and solved again exactly once when
//! their cost table changes.

use std::time::Duration;

use reqwest::StatusCode;
use serde_json::{Value, json};

use crate::common;

fn two_ranges(table: i64) -> Value {
    let mut body: Value = serde_json::from_str(include_str!("../../static/examples/two-ranges-sheet.json")).unwrap();
    body["cost_table_id"] = json!(table);
    body["name"] = json!("two ranges");
    body
}

fn confirmed(g: &Value) -> bool {
    g["solution"]["confirmation"]["state"] == "done"
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_requirement_sheet_is_solved_across_its_conditions_and_confirmed_where_it_binds() {
    let app = common::TestApp::start(common::config("sheets", "sheet", None)).await;
    let tid = app.create_table().await;
    let r = app.client.post(format!("{}/api/optimisations", app.base)).json(&two_ranges(tid)).send().await.unwrap();
    // Linear surfaces of the reference rocket: fitted at once, so the goal is answered solved.
    assert_eq!(r.status(), StatusCode::CREATED);
    let g: Value = r.json().await.unwrap();
    let result = &g["solution"]["result"];
    assert_eq!(
        (result["plan"].as_str(), result["feasible"].as_bool(), result["proved_optimal"].as_bool()),
        (Some("requirements"), Some(true), Some(true)),
        "{result}"
    );
    let cells = result["sheet"]["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 4, "two requirements in two conditions");
    let binding: Vec<&Value> = cells.iter().filter(|c| c["binds"] == true).collect();
    assert_eq!(binding.len(), 1);
    assert_eq!(result["confirm_condition"], binding[0]["condition"]);
    for c in cells {
        // Each limit is the fraction of its condition's range; every cell met.
        assert!(c["margin"].as_f64().unwrap() >= 0.0 || c["binds"] == false, "{c}");
        assert!(c["ratio"].as_f64().unwrap() <= 1.0 + 1e-9, "{c}");
    }
    // The request reads back with its conditions and requirements as posted.
    assert_eq!(g["request"]["conditions"].as_array().unwrap().len(), 2);
    assert_eq!(g["request"]["requirements"], two_ranges(tid)["requirements"]);
    assert!(g["request"].get("target_area_m2").is_none(), "{}", g["request"]);

    // The confirming run flies the binding condition and reads its requirements off the rockets.
    let id = g["id"].as_i64().unwrap();
    let g = app.goal_when(id, "confirmed", confirmed).await;
    let v = &g["solution"]["confirmation"]["sheet_verdict"];
    assert_eq!(v["condition"], binding[0]["condition"]);
    let flown = v["cells"].as_array().unwrap();
    assert_eq!(flown.len(), 2, "both requirements in the binding condition: {v}");
    let interval = |e: &Value| [e[0].as_f64().unwrap(), e[1].as_f64().unwrap()];
    for f in flown {
        let [lo, hi] = interval(&f["flown_ci95"]);
        assert!(lo <= f["flown"].as_f64().unwrap() && f["flown"].as_f64().unwrap() <= hi, "{f}");
        // Both PEs have a controlled estimate, narrower than the plain one, and are judged on it.
        let c = &f["controlled"];
        let (value, [clo, chi]) = (c["value"].as_f64().unwrap(), interval(&c["ci95"]));
        assert!(clo <= value && value <= chi && chi - clo < 0.8 * (hi - lo), "{f}");
        let model = f["model"].as_f64().unwrap();
        assert_eq!(f["model_differs"], !(clo <= model && model <= chi), "{f}");
        assert_eq!(f["meets"], json!(value <= f["limit"].as_f64().unwrap()), "{f}");
    }
    assert_eq!(g["solution"]["confirmation"]["confirmed"], v["meets"]);
    let run = app.get(&format!("/api/evaluations/{}", g["solution"]["confirmation"]["evaluation_id"])).await;
    let stated: Vec<&Value> = run["result"]["controlled_statistics"].as_array().unwrap().iter().map(|c| &c["statistic"]).collect();
    assert_eq!(stated, [&json!("pe_range"), &json!("pe_deflection")], "{}", run["result"]);
    // Every requirement there is a PE: the run stopped at its first check at which each
    // controlled interval was as narrow as its 1000 plain rockets' would be (the plain interval of
    // the rockets flown, times the root of the share flown), and the verdict says how many it took.
    let flew = run["result"]["samples"].as_u64().unwrap();
    assert_eq!(v["samples"], json!(flew));
    assert!(flew < 1000, "the run flew all {flew}");
    let shrink = (flew as f64 / 1000.0).sqrt();
    for c in run["result"]["controlled_statistics"].as_array().unwrap() {
        let ([lo, hi], [plo, phi]) = (interval(&c["ci95"]), interval(&c["plain"]["ci95"]));
        assert!(c["control_used"] == true && hi - lo <= (phi - plo) * shrink, "{c}");
    }
    let range = run["request"]["scenario"]["aim"]["range_m"].as_f64().unwrap();
    let wanted = g["request"]["conditions"].as_array().unwrap().iter().find(|c| c["name"] == v["condition"]).unwrap()["range_m"].as_f64();
    assert_eq!(Some(range), wanted, "the run flew the binding condition's range");
    // The list of goals shows it without an area.
    let list = app.get("/api/optimisations").await;
    let item = list["optimisations"].as_array().unwrap().iter().find(|i| i["id"] == id).unwrap().clone();
    assert_eq!(item["latest"]["area_m2"], Value::Null);
}

/// The dual goal's re-solve after a cost-table PUT happens exactly once, as an area goal's does.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_budget_goal_is_solved_again_exactly_once_when_its_cost_table_changes() {
    let app = common::TestApp::start(common::config("sheets", "budget", None)).await;
    let tid = app.create_table().await;
    let body = json!({"cost_table_id": tid, "name": "best CEP for 150",
        "conditions": [{"range_m": 13700}, {"range_m": 20000}],
        "budget": {"per_rocket": 150.0, "minimize": {"kind": "cep"}}, "samples": 200});
    let g: Value = app.client.post(format!("{}/api/optimisations", app.base)).json(&body).send().await.unwrap().json().await.unwrap();
    let id = g["id"].as_i64().unwrap();
    let b = &g["solution"]["result"]["budget"];
    assert_eq!(g["solution"]["result"]["plan"], "budget", "{g}");
    assert!(b["best"]["cost"].as_f64().unwrap() <= 150.0);
    assert_eq!(b["more_budget"].as_array().unwrap().len(), 2);
    assert_eq!(g["request"]["conditions"][0]["name"], "13.7 km", "a condition is named by its range by default");
    let before = b["best"]["worst_ratio"].as_f64().unwrap();
    app.goal_when(id, "confirmed", confirmed).await;

    // A cheaper nozzle SQ: one new version, on version 2 of the table.
    let put =
        app.client.put(format!("{}/api/cost-tables/{tid}", app.base)).json(&json!({"table": common::table(45.0)})).send().await.unwrap();
    assert_eq!(put.status(), StatusCode::OK);
    assert_eq!(put.json::<Value>().await.unwrap()["goals_to_solve"], json!([id]));
    app.goal_when(id, "solved on version 2", |g| g["solution"]["cost_table_version"] == 2 && confirmed(g)).await;
    // Past the duty pass's poll (2 s) and the duties of the finished run: still two.
    tokio::time::sleep(Duration::from_millis(2500)).await;
    let h = app.history(id).await;
    assert_eq!(h.len(), 2, "{h:?}");
    assert_eq!((h[1]["reason"].as_str(), h[1]["round"].as_i64()), (Some("cost_table_changed"), Some(0)));
    let after = h[1]["result"]["budget"]["best"]["worst_ratio"].as_f64().unwrap();
    assert!(after <= before + 1e-9, "a cheaper level cannot make the best within the budget worse ({before} → {after})");
    assert_eq!(h[1]["changes"]["previous_version"], 1);
}

/// A sheet on Monte Carlo surfaces waits for every condition's surface: the last run of any of
/// them gives the goal its duty, so it is solved once both are fitted.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_sheet_waits_for_every_conditions_surface() {
    let app = common::TestApp::start(common::config("sheets", "monte-carlo", None)).await;
    let tid = app.create_table().await;
    let body = json!({"cost_table_id": tid, "method": "monte_carlo", "samples": 12,
        "conditions": [{"name": "near", "range_m": 9000}, {"name": "far", "range_m": 18000}],
        "requirements": [{"kind": "cep", "max": 400.0}, {"kind": "sd_range", "max": 300.0, "conditions": ["far"]}]});
    let r = app.client.post(format!("{}/api/optimisations", app.base)).json(&body).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::ACCEPTED);
    let id = r.json::<Value>().await.unwrap()["id"].as_i64().unwrap();
    let g = app.solved(id).await;
    let cells = g["solution"]["result"]["sheet"]["cells"].as_array().unwrap().clone();
    assert_eq!(cells.len(), 3, "CEP in both, σ in range at far only");
    assert_eq!(cells.iter().filter(|c| c["condition"] == "far").count(), 2);
    assert_eq!(app.history(id).await.len(), 1);
}

/// Almost right: each refused with the field and the rule, and nothing stored.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sheet_bodies_that_are_almost_right_are_refused_with_their_field() {
    let app = common::TestApp::start(common::config("sheets", "refusals", None)).await;
    let tid = app.create_table().await;
    let cep = json!({"kind": "cep", "max": 100.0});
    let cases = [
        (json!({"requirements": [cep], "target_area_m2": 6e4}), "requirements"),
        (json!({}), "target_area_m2"),
        (json!({"requirements": [{"kind": "cep"}]}), "requirements[0].max"),
        (json!({"requirements": [{"kind": "cep", "max": 100.0, "conditions": ["x"]}]}), "requirements[0].conditions[0]"),
        (json!({"requirements": [{"kind": "cep", "maximum": 100.0}]}), "requirements[0]"),
        (json!({"requirements": [cep], "conditions": [{"range_m": 99000}]}), "conditions[0].range_m"),
        // The reference design gives no temperature coefficients.
        (json!({"requirements": [cep], "conditions": [{"range_m": 9000, "propellant_temp_c": -30}]}), "conditions[0].propellant_temp_c"),
        (json!({"requirements": [cep], "conditions": [{"range_m": 9000}, {"range_m": 9000}]}), "conditions[1].name"),
        (json!({"requirements": [cep], "confidence": 0.9}), "confidence"),
        (json!({"budget": {"per_rocket": -1, "minimize": {"kind": "cep"}}}), "budget.per_rocket"),
        (json!({"budget": {"per_rocket": 100, "minimize": {"kind": "box"}}}), "budget.minimize.length_m"),
        (json!({"budget": {"per_rocket": 100, "minimize": {"kind": "cep"}}, "requirements": [cep]}), "budget"),
        (json!({"target_area_m2": 6e4, "conditions": [{"range_m": 9000}]}), "conditions"),
        (json!({"requirements": [cep], "scenario": {"aim": {"qe_deg": 40}}}), "conditions"),
    ];
    for (extra, field) in cases {
        let mut body = json!({"cost_table_id": tid});
        body.as_object_mut().unwrap().extend(extra.as_object().unwrap().clone());
        let r = app.client.post(format!("{}/api/optimisations", app.base)).json(&body).send().await.unwrap();
        let status = r.status();
        let v: Value = r.json().await.unwrap();
        assert!(status == StatusCode::UNPROCESSABLE_ENTITY || status == StatusCode::BAD_REQUEST, "{body}: {status} {v}");
        assert!(v["field"].as_str().unwrap_or_default().starts_with(field), "{body}: wanted {field}, got {v}");
    }
    assert_eq!(app.get("/api/optimisations").await["optimisations"], json!([]));
}

/// A hot and a cold motor (the design's temperature coefficients, `static/examples/
/// reference-hot-and-cold.json`) at one range: each its own rocket and surface, so their cells
/// differ; a temperature outside the motor's qualified range is refused with the field.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn hot_and_cold_motors_are_conditions_of_their_own() {
    let app = common::TestApp::start(common::config("sheets", "temperature", None)).await;
    let tid = app.create_table().await;
    let design: Value = serde_json::from_str(include_str!("../../static/examples/reference-hot-and-cold.json")).unwrap();
    let rocket: Value =
        app.client.post(format!("{}/api/rockets", app.base)).json(&json!({"design": design})).send().await.unwrap().json().await.unwrap();
    let body = |cold: f64| {
        json!({"cost_table_id": tid, "rocket_id": rocket["id"],
            "conditions": [{"name": "cold", "range_m": 13700, "propellant_temp_c": cold}, {"name": "hot", "range_m": 13700, "propellant_temp_c": 50}],
            "requirements": [{"kind": "cep", "max": 60.0}, {"kind": "pe_range", "max_fraction_of_range": 0.004}]})
    };
    let r = app.client.post(format!("{}/api/optimisations", app.base)).json(&body(-60.0)).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::UNPROCESSABLE_ENTITY);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["field"], "conditions[0].propellant_temp_c", "{v}");
    assert!(v["detail"].as_str().unwrap().contains("-40 to 50"), "{v}");

    let r = app.client.post(format!("{}/api/optimisations", app.base)).json(&body(-40.0)).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let g: Value = r.json().await.unwrap();
    assert_eq!(g["request"]["conditions"][0]["propellant_temp_c"], -40.0);
    let conditions = g["solution"]["result"]["sheet"]["conditions"].as_array().unwrap();
    let sd = |i: usize| conditions[i]["range_sd_m"].as_f64().unwrap();
    // The same range, another motor (impulse and burn time): another spread.
    assert!((sd(0) / sd(1) - 1.0).abs() > 0.01, "cold {} m, hot {} m", sd(0), sd(1));
    // Each temperature's design is a rocket of its own, stored once.
    let rockets = app.get("/api/rockets").await;
    let names: Vec<String> = rockets["rockets"].as_array().unwrap().iter().map(|r| r["name"].as_str().unwrap().to_string()).collect();
    assert_eq!(names.iter().filter(|n| n.contains("propellant at")).count(), 2, "{names:?}");
    let again = app.client.post(format!("{}/api/optimisations", app.base)).json(&body(-40.0)).send().await.unwrap();
    assert_eq!(again.status(), StatusCode::CREATED);
    assert_eq!(app.get("/api/rockets").await["rockets"].as_array().unwrap().len(), names.len());
    // The confirming run flies the binding condition's motor.
    let id = g["id"].as_i64().unwrap();
    let g = app.goal_when(id, "confirmed", confirmed).await;
    let run = app.get(&format!("/api/evaluations/{}", g["solution"]["confirmation"]["evaluation_id"])).await;
    let binding = g["solution"]["result"]["confirm_condition"].as_str().unwrap().to_string();
    let temp = if binding == "hot" { "50" } else { "-40" };
    let flown = app.get(&format!("/api/rockets/{}", run["request"]["rocket_id"])).await;
    assert!(flown["name"].as_str().unwrap().contains(&format!("propellant at {temp} °C")), "{flown}");
}
