//! One goal workflow (issue 24, item 6): `tolplan optimize` and the service answer the same goal
//! with the same mix, cost and areas, the same confirming run and the same correction rounds, on
//! the reference rocket and the eight-characteristic example, for both ways of finding the surface.
//! Before, the command line fitted a Monte Carlo surface from its own 4 runs with no check plans
//! (the service's has 14) and wrote the correction rule a second time.
//!
//! The comparison is exact: both run the planner's procedure on seeded Monte Carlo runs whose
//! results do not depend on the thread count, so any difference is a difference of procedure.

use serde_json::{Value, json};

use crate::common;

fn example(file: &str) -> String {
    format!("{}/static/examples/{file}", env!("CARGO_MANIFEST_DIR"))
}

fn read(file: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(example(file)).unwrap()).unwrap()
}

/// Rockets per run: enough for the correction rule to have something to judge, few enough to be quick.
const SAMPLES: u64 = 200;

struct Case {
    name: &'static str,
    design: Option<&'static str>,
    table: &'static str,
    target_area_m2: f64,
    method: &'static str,
}

const CASES: [Case; 4] = [
    Case { name: "reference, linear", design: None, table: "cost-table.json", target_area_m2: 60000.0, method: "linear" },
    Case { name: "reference, Monte Carlo", design: None, table: "cost-table.json", target_area_m2: 60000.0, method: "monte_carlo" },
    Case {
        name: "eight characteristics, linear",
        design: Some("eight-characteristics.json"),
        table: "eight-characteristics-costs.json",
        target_area_m2: 90000.0,
        method: "linear",
    },
    Case {
        name: "eight characteristics, Monte Carlo",
        design: Some("eight-characteristics.json"),
        table: "eight-characteristics-costs.json",
        target_area_m2: 90000.0,
        method: "monte_carlo",
    },
];

/// `tolplan optimize --json` of the case.
fn cli(case: &Case) -> Value {
    let mut args = vec![
        "optimize".to_string(),
        "--cost-table".into(),
        example(case.table),
        "--target-area-m2".into(),
        case.target_area_m2.to_string(),
        "--samples".into(),
        SAMPLES.to_string(),
        "--method".into(),
        case.method.replace('_', "-"),
        "--json".into(),
    ];
    if let Some(d) = case.design {
        args.extend(["--design".into(), example(d)]);
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_tolplan")).args(&args).output().unwrap();
    assert!(out.status.success(), "{}: {}", case.name, String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_cli_and_the_service_give_the_same_answer() {
    let app = common::TestApp::start(common::config("workflow", "same", None)).await;
    let post = |path: &str, body: Value| {
        let (c, url) = (app.client.clone(), format!("{}{path}", app.base));
        async move {
            let r = c.post(url).json(&body).send().await.unwrap();
            let status = r.status();
            let v: Value = r.json().await.unwrap();
            assert!(status.is_success(), "{status}: {v}");
            v
        }
    };
    for case in &CASES {
        let from_cli = tokio::task::spawn_blocking(move || cli(case)).await.unwrap();
        let table = post("/api/cost-tables", json!({ "name": case.name, "table": read(case.table) })).await;
        let mut goal = json!({
            "cost_table_id": table["id"], "target_area_m2": case.target_area_m2, "samples": SAMPLES, "method": case.method,
        });
        if let Some(d) = case.design {
            goal["rocket_id"] = post("/api/rockets", json!({ "design": read(d) })).await["id"].clone();
        }
        let id = post("/api/optimisations", goal).await["id"].as_i64().unwrap();
        // The CLI's answer is its last version; the service has as many once its rounds are done.
        let versions = from_cli["rounds"].as_array().unwrap().len() + 1;
        app.goal_when(id, "its rounds are done", |g| {
            g["versions"].as_u64() >= Some(versions as u64) && g["solution"]["confirmation"]["state"] == "done"
        })
        .await;
        let history = app.history(id).await;
        assert_eq!(history.len(), versions, "{}: the correction rounds", case.name);
        let last = history.last().unwrap();
        let (s, c) = (&last["result"], &last["confirmation"]);
        for key in ["feasible", "mix", "cost", "area_m2", "area_ci95_m2", "lower_bound", "proved_optimal"] {
            assert_eq!(s[key], from_cli[key], "{}: {key}", case.name);
        }
        assert_eq!(c["area_m2"], from_cli["confirmation"]["area_m2"], "{}: the confirming run", case.name);
        assert_eq!(c["verdict"], from_cli["confirmation"]["verdict"], "{}: its verdict", case.name);
        for (k, round) in from_cli["rounds"].as_array().unwrap().iter().enumerate() {
            assert_eq!(history[k]["result"]["mix"], round["mix"], "{}: round {k}", case.name);
            assert_eq!(history[k]["confirmation"]["verdict"], round["verdict"], "{}: round {k}", case.name);
        }
    }
}
