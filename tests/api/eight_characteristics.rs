//! The second example product (`static/examples/eight-characteristics.json`: the paper's four plus
//! fin cant, one fin's tilt, the warhead case's mass and the motor's impulse, with a cost table of
//! 3–5 levels each) is optimised to proven optimality from the CLI and through the API.

use std::time::Duration;

use reqwest::Client;
use serde_json::{Value, json};

use crate::common;

fn example(file: &str) -> String {
    format!("{}/static/examples/{file}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_cli_proves_the_cheapest_mix() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_tolplan"))
        .args([
            "optimize",
            "--design",
            &example("eight-characteristics.json"),
            "--cost-table",
            &example("eight-characteristics-costs.json"),
        ])
        .args(["--target-area-m2", "90000", "--samples", "100", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["proved_optimal"], true, "{v}");
    assert_eq!(v["feasible"], true);
    assert_eq!(v["mix"].as_object().unwrap().len(), 8, "{}", v["mix"]);
    assert_eq!(v["surface"]["characteristics"].as_array().unwrap().len(), 8);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_api_proves_the_cheapest_mix() {
    let base = common::start(common::config("eight", "api", None)).await;
    let c = Client::new();
    let design: Value = serde_json::from_str(&std::fs::read_to_string(example("eight-characteristics.json")).unwrap()).unwrap();
    let table: Value = serde_json::from_str(&std::fs::read_to_string(example("eight-characteristics-costs.json")).unwrap()).unwrap();
    let post = |path: &str, body: Value| {
        let (c, url) = (c.clone(), format!("{base}{path}"));
        async move { c.post(url).json(&body).send().await.unwrap().json::<Value>().await.unwrap() }
    };
    let rocket = post("/api/rockets", json!({ "design": design })).await;
    let t = post("/api/cost-tables", json!({ "name": "eight", "table": table })).await;
    let g = post(
        "/api/optimisations",
        json!({ "cost_table_id": t["id"], "rocket_id": rocket["id"], "target_area_m2": 90000.0, "samples": 100 }),
    )
    .await;
    let gid = g["id"].as_i64().unwrap_or_else(|| panic!("{g}"));
    let mut goal = Value::Null;
    for _ in 0..2400 {
        goal = c.get(format!("{base}/api/optimisations/{gid}")).send().await.unwrap().json().await.unwrap();
        if goal["state"] == "solved" {
            break;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let r = &goal["solution"]["result"];
    assert_eq!(r["proved_optimal"], true, "{goal}");
    assert_eq!(r["mix"].as_object().unwrap().len(), 8);
    assert!(r["area_m2"].as_f64().unwrap() <= 90000.0);
}
