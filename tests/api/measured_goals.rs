//! Goals from the measured process (issue 27): "which characteristics must improve, and to which
//! level, for the target to hold with 95 % confidence given what was measured?" Solved, proved
//! optimal and confirmed through the API, and the same answer from the command line.

use reqwest::StatusCode;
use serde_json::{Value, json};

use crate::common;

/// The current processes, each priced as the level the plant buys it at now. At 90 000 m² the
/// plan keeps two of them as measured and improves the nozzle and the impulse.
const MEASURED: &str = "nozzle=LQ,impulse=any_lot,warhead=LQ,propellant=LQ";
const TARGET: &str = "90000";

fn example(name: &str) -> String {
    format!("{}/static/examples/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn measured(set: i64) -> Value {
    let mut m = serde_json::Map::new();
    for part in MEASURED.split(',') {
        let (name, level) = part.split_once('=').unwrap();
        m.insert(name.into(), json!({ "measured": set, "level": level }));
    }
    Value::Object(m)
}

/// The design, its cost table and the example measurements stored: (rocket, table, set).
async fn stored(app: &common::TestApp) -> (i64, i64, i64) {
    let design: Value = serde_json::from_str(&std::fs::read_to_string(example("eight-characteristics.json")).unwrap()).unwrap();
    let post = |path: &str, body: Value| {
        let (c, url) = (app.client.clone(), format!("{}{path}", app.base));
        async move { c.post(url).json(&body).send().await.unwrap().json::<Value>().await.unwrap() }
    };
    let rocket = post("/api/rockets", json!({ "design": design })).await["id"].as_i64().unwrap();
    let table: Value = serde_json::from_str(&std::fs::read_to_string(example("eight-characteristics-costs.json")).unwrap()).unwrap();
    let table = post("/api/cost-tables", json!({ "name": "eight", "table": table })).await["id"].as_i64().unwrap();
    let csv = std::fs::read_to_string(example("eight-characteristics-measurements.csv")).unwrap();
    let r = app
        .client
        .post(format!("{}/api/measurement-sets?name=line&rocket_id={rocket}", app.base))
        .header("content-type", "text/csv")
        .body(csv)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let set = r.json::<Value>().await.unwrap()["id"].as_i64().unwrap();
    (rocket, table, set)
}

fn goal(rocket: i64, table: i64, set: i64, confidence: Option<f64>) -> Value {
    let mut g =
        json!({ "name": "measured", "cost_table_id": table, "rocket_id": rocket, "target_area_m2": 90000.0, "measured": measured(set) });
    if let Some(c) = confidence {
        g["confidence"] = json!(c);
    }
    g
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_goal_from_the_measured_process_is_solved_proved_and_confirmed() {
    let app = common::TestApp::start(common::config("measured_goals", "solve", None)).await;
    let (rocket, table, set) = stored(&app).await;
    let r = app.client.post(format!("{}/api/optimisations", app.base)).json(&goal(rocket, table, set, None)).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let g: Value = r.json().await.unwrap();
    let id = g["id"].as_i64().unwrap();
    let g = app.goal_when(id, "confirmed", |g| g["solution"]["confirmation"]["state"] == "done").await;
    let result = &g["solution"]["result"];
    assert_eq!((result["feasible"].as_bool(), result["proved_optimal"].as_bool()), (Some(true), Some(true)), "{result}");
    assert!(result["gap"].as_f64().unwrap() <= 1e-6, "{result}");
    assert!(result["area_m2"].as_f64().unwrap() <= 90000.0);
    assert_eq!(g["solution"]["confirmation"]["confirmed"], true, "{}", g["solution"]["confirmation"]);
    // The request reads back with the version of the set it read, which the goal keeps.
    for part in MEASURED.split(',') {
        let name = part.split_once('=').unwrap().0;
        assert_eq!(g["request"]["measured"][name]["version"], 1, "{}", g["request"]);
    }
    // Each measured characteristic either stays as measured, at the Cp its data give at the
    // bound (below the data's own Cp: the plan counts on the worse end), or takes another level.
    let sets = app.get(&format!("/api/measurement-sets/{set}")).await;
    let run = app.get(&format!("/api/evaluations/{}", g["solution"]["confirmation"]["evaluation_id"])).await;
    let mut kept = 0;
    for part in MEASURED.split(',') {
        let (name, level) = part.split_once('=').unwrap();
        let chosen = result["mix"][name].as_str().unwrap();
        if chosen == format!("{level} (measured)") {
            kept += 1;
            let cp = result["mix_cp"][name].as_f64().unwrap();
            let data_cp = sets["capability"]["characteristics"].as_array().unwrap().iter().find(|c| c["characteristic"] == name).unwrap()["model"]["cp"]
                .as_f64()
                .unwrap();
            assert!(cp < data_cp, "{name}: the bound {cp} is below the data's {data_cp}");
            // The confirming run flies the process at that bound.
            assert_eq!(
                run["request"]["mix"][name]["cp"].as_f64().or(run["request"]["mix"][name].as_f64()),
                Some(cp),
                "{}",
                run["request"]["mix"]
            );
        } else {
            assert_ne!(chosen, level, "{name}: the plain level is replaced by the measured process");
        }
    }
    eprintln!("measured goal: {} at {} EUR, {kept} kept as measured", result["mix"], result["cost"]);
    assert!((1..4).contains(&kept), "some kept, some improved: {}", result["mix"]);

    // Asking for more confidence cannot make the plan cheaper.
    let r = app.client.post(format!("{}/api/optimisations", app.base)).json(&goal(rocket, table, set, Some(0.99))).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let g99 = app.solved(r.json::<Value>().await.unwrap()["id"].as_i64().unwrap()).await;
    assert!(g99["solution"]["result"]["cost"].as_f64().unwrap() >= result["cost"].as_f64().unwrap() - 1e-9);

    // The command line, on the same design, table and data, gives the same mix and cost.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_tolplan"))
        .args(["optimize", "--json", "--design", &example("eight-characteristics.json"), "--cost-table"])
        .arg(example("eight-characteristics-costs.json"))
        .args(["--target-area-m2", TARGET, "--measurements", &example("eight-characteristics-measurements.csv"), "--measured", MEASURED])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let cli: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(cli["mix"], result["mix"]);
    assert!((cli["cost"].as_f64().unwrap() - result["cost"].as_f64().unwrap()).abs() < 1e-9);
    assert_eq!(cli["proved_optimal"], true);
    // And confirms it with its own Monte Carlo run.
    assert_eq!(
        (cli["confirmation"]["state"].as_str(), cli["confirmation"]["confirmed"].as_bool()),
        (Some("done"), Some(true)),
        "{}",
        cli["confirmation"]
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_measured_process_that_cannot_be_used_is_refused_with_its_field_and_nothing_stored() {
    let app = common::TestApp::start(common::config("measured_goals", "refused", None)).await;
    let (rocket, table, set) = stored(&app).await;
    // Another design (the same rocket under another name): the set is not its.
    let mut design: Value = serde_json::from_str(&std::fs::read_to_string(example("eight-characteristics.json")).unwrap()).unwrap();
    design["name"] = json!("another rocket");
    let other = app
        .client
        .post(format!("{}/api/rockets", app.base))
        .json(&json!({ "design": design }))
        .send()
        .await
        .unwrap()
        .json::<Value>()
        .await
        .unwrap()["id"]
        .as_i64()
        .unwrap();
    let with = |f: &dyn Fn(&mut Value)| {
        let mut g = goal(rocket, table, set, None);
        f(&mut g);
        g
    };
    let cases: Vec<(Value, &str, &str)> = vec![
        (with(&|g| g["measured"]["impulse"]["level"] = json!("SQ")), "measured.impulse.level", "is not a level of impulse"),
        (with(&|g| g["measured"]["nozzle"] = json!({ "measured": set })), "measured.nozzle.level", "name the cost table's level"),
        (with(&|g| g["measured"]["nozzle"]["measured"] = json!(999)), "measured.nozzle", "no measurement set 999"),
        (with(&|g| g["measured"]["nozzle"]["version"] = json!(7)), "measured.nozzle", "has no version 7"),
        (with(&|g| g["rocket_id"] = json!(other)), "measured.", "measures rocket"),
        (with(&|g| g["measured"]["fins"] = json!({ "measured": set, "level": "SQ" })), "measured.fins", "not a characteristic"),
        (with(&|g| g["measured"]["nozzle"]["levle"] = json!("SQ")), "measured.nozzle", "levle"),
    ];
    for (body, field, rule) in cases {
        let r = app.client.post(format!("{}/api/optimisations", app.base)).json(&body).send().await.unwrap();
        let status = r.status();
        let p: Value = r.json().await.unwrap();
        assert!(status == StatusCode::UNPROCESSABLE_ENTITY || status == StatusCode::BAD_REQUEST, "{body}: {status} {p}");
        let named = format!("{} {}", p["field"].as_str().unwrap_or_default(), p["detail"].as_str().unwrap_or_default());
        assert!(named.contains(field) && named.contains(rule), "{body}: {p}");
    }
    let list = app.get("/api/optimisations").await;
    assert_eq!(list["optimisations"].as_array().unwrap().len(), 0, "nothing stored: {list}");
}
