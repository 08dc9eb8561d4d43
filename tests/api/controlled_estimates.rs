//! Issue 29, item 1, through the service: an evaluation's result carries the control-variate
//! estimates beside the plain ones, from the same rockets, and the CLI's `evaluate --json` gives
//! the same numbers for the same request.

use std::time::Duration;

use reqwest::StatusCode;
use serde_json::{Value, json};

use crate::common::{self, TestApp};

#[tokio::test]
async fn an_evaluation_states_its_controlled_estimates_beside_the_plain_ones() {
    let app = TestApp::start(common::config("controlled", "evaluation", None)).await;
    let body = json!({"mix": {"warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ", "nozzle": "LQ"}, "samples": 200, "seed": 5});
    let r = app.client.post(format!("{}/api/evaluations", app.base)).json(&body).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::ACCEPTED);
    let id = r.json::<Value>().await.unwrap()["evaluation_id"].as_i64().unwrap();
    let mut v = Value::Null;
    for _ in 0..2400 {
        v = app.get(&format!("/api/evaluations/{id}")).await;
        if v["state"] == "done" {
            break;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert_eq!(v["state"], "done", "{v}");
    let (plain, c) = (&v["result"]["dispersion"], &v["result"]["controlled"]);
    assert_eq!(c["n"], 200);
    assert_eq!(c["control_used"], true, "{c}");
    for k in 0..2 {
        assert!(c["rho"][k].as_f64().unwrap() > 0.99, "{c}");
    }
    let width = |a: &Value| a[1].as_f64().unwrap() / a[0].as_f64().unwrap();
    // At ρ > 0.99 the interval's log-width shrinks at least tenfold (1 − ρ² < 0.02).
    assert!(width(&c["area_ci95_m2"]).ln() < 0.1 * width(&plain["area_ci95_m2"]).ln(), "{c} vs {plain}");
    // The same rockets: the two areas agree within the plain interval.
    let area = c["area_m2"].as_f64().unwrap();
    assert!(plain["area_ci95_m2"][0].as_f64().unwrap() < area && area < plain["area_ci95_m2"][1].as_f64().unwrap());

    // The CLI flies the same rockets and states the same controlled numbers.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_tolplan"))
        .args(["evaluate", "--mix", "warhead=SQ,warhead_chamber=SQ,propellant=SQ,nozzle=LQ", "--samples", "200", "--seed", "5", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let cli: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(&cli["controlled"], c, "the CLI and the service differ");
}
