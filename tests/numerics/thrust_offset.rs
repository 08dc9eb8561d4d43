//! A design with a `thrust_offset` characteristic (the reference rocket's four plus the thrust line
//! off the axis, ±1 mm) solved end to end: its sensitivities are those of a thrust tilt of e/l, its
//! cost table prices it, and the cheapest mix is proved optimal from the CLI and through the API.

use std::time::Duration;

use reqwest::Client;
use serde_json::{Value, json};
use tolplan::rocket::reference_design;

use crate::common;

/// The reference design with the thrust line's offset as a fifth characteristic.
fn design() -> Value {
    let mut d = serde_json::to_value(reference_design()).unwrap();
    d["name"] = json!("122 mm rocket with a thrust-line offset");
    d["characteristics"].as_array_mut().unwrap().push(json!({
        "name": "thrust_line", "label": "Thrust line off the axis (nozzle seat)", "kind": "thrust_offset",
        "unit": "mm", "lsl": -1.0, "usl": 1.0
    }));
    d
}

/// The four steps of the shared table, and the thrust line's seat at three levels.
fn table() -> Value {
    let mut t = common::table(95.0);
    t["steps"].as_array_mut().unwrap().push(json!({"step": "thrust_line", "levels": [
        {"level": "LQ", "cp": 0.8335, "cost": 15.0}, {"level": "SQ", "cp": 1.165, "cost": 35.0}, {"level": "HQ", "cp": 1.835, "cost": 90.0}
    ]}));
    t
}

fn tolplan(args: &[&str]) -> Value {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_tolplan")).args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The design and the table as files in a directory of this test's own.
fn files(name: &str) -> (String, String) {
    let dir = std::env::temp_dir().join(format!("tolplan-thrust-offset-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (d, t) = (dir.join("design.json"), dir.join("table.json"));
    std::fs::write(&d, design().to_string()).unwrap();
    std::fs::write(&t, table().to_string()).unwrap();
    (d.to_str().unwrap().to_string(), t.to_str().unwrap().to_string())
}

#[test]
fn its_sensitivity_is_a_thrust_tilts_of_e_over_l_per_mm() {
    // The linear surface takes the new kind as a vector one (c and s, at φ = 0° and 90°). Its
    // derivative per mm is the nozzle tilt's per radian times 1e-3/l, l the arm at the tube exit
    // (tests/numerics/characteristic_physics.rs: the two errors' impacts agree to within 5 % at the same roll
    // angle, measured 1.7 %); per degree of tilt that is 1e-3/l·180/π. Asserted within 5 % too: the
    // derivatives are secants over ±σ of LQ, over different spans for the two, but both are linear
    // there to 1 % (the surface's own linearity check).
    let (d, _) = files("sensitivities");
    let v = tolplan(&["sensitivities", "--design", &d, "--json"]);
    let of =
        |name: &str| v["sensitivities"].as_array().unwrap().iter().find(|s| s["name"] == name).unwrap_or_else(|| panic!("{v}")).clone();
    let (line, nozzle) = (of("thrust_line"), of("nozzle"));
    assert_eq!(line["vector"], true);
    assert_eq!(line["unit"], "mm");
    let size = |s: &Value| {
        let c = s["c_m_per_unit"].as_array().unwrap().iter().chain(s["s_m_per_unit"].as_array().unwrap()).map(|x| x.as_f64().unwrap());
        c.map(|x| x * x).sum::<f64>().sqrt()
    };
    let rocket = tolplan::rocket::Rocket::new(serde_json::from_value(design()).unwrap()).unwrap();
    let body = rocket.assemble(&tolplan::rocket::Imperfections::none());
    // The arm at the tube exit, 0.16 s after ignition.
    let l = rocket.design.motor.nozzle_station_m + body.mass_state(0.16).cg_m.x;
    let expected = size(&nozzle) * 1e-3 / l * 180.0 / std::f64::consts::PI;
    let per_mm = size(&line);
    assert!((per_mm - expected).abs() < 0.05 * expected, "{per_mm} m per mm vs {expected} from the nozzle's per degree, l = {l} m");
    // Of the order of a hundred metres per millimetre: far more than the mass offset's metre.
    assert!(per_mm > 30.0, "{per_mm}");
}

#[test]
fn the_cli_proves_the_cheapest_mix_with_the_thrust_line_priced() {
    let (d, t) = files("cli");
    let v = tolplan(&["optimize", "--design", &d, "--cost-table", &t, "--target-area-m2", "60000", "--samples", "200", "--json"]);
    assert_eq!(v["proved_optimal"], true, "{v}");
    assert_eq!(v["feasible"], true, "{v}");
    let mix = v["mix"].as_object().unwrap();
    assert_eq!(mix.len(), 5, "{mix:?}");
    assert!(mix.contains_key("thrust_line"), "{mix:?}");
    assert!(v["area_m2"].as_f64().unwrap() <= 60000.0, "{v}");
    // The surface prices the thrust line: it has a term of its own, and it is not negligible.
    // (Of about 100 m per mm at two roll angles, (c² + s²)/2 per mm² of rms error: thousands.)
    let surface = &v["surface"];
    let k = surface["characteristics"].as_array().unwrap().iter().position(|c| c["name"] == "thrust_line").unwrap();
    let per_mm2 = surface["range_m2_per_unit2"][k].as_f64().unwrap() + surface["drift_m2_per_unit2"][k].as_f64().unwrap();
    assert!(per_mm2 > 1000.0, "{per_mm2} m² per mm²: {surface}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_api_proves_the_cheapest_mix_with_the_thrust_line_priced() {
    let base = common::start(common::config("thrust_offset", "api", None)).await;
    let c = Client::new();
    let post = |path: &str, body: Value| {
        let (c, url) = (c.clone(), format!("{base}{path}"));
        async move { c.post(url).json(&body).send().await.unwrap().json::<Value>().await.unwrap() }
    };
    let rocket = post("/api/rockets", json!({ "design": design() })).await;
    assert!(rocket["id"].is_i64(), "{rocket}");
    let t = post("/api/cost-tables", json!({ "name": "with the thrust line", "table": table() })).await;
    let g = post(
        "/api/optimisations",
        json!({ "cost_table_id": t["id"], "rocket_id": rocket["id"], "target_area_m2": 60000.0, "samples": 200 }),
    )
    .await;
    let gid = g["id"].as_i64().unwrap_or_else(|| panic!("{g}"));
    let mut goal = Value::Null;
    for _ in 0..2400 {
        goal = common::get_json(&c, &format!("{base}/api/optimisations/{gid}")).await;
        if goal["state"] == "solved" {
            break;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let r = &goal["solution"]["result"];
    assert_eq!(r["proved_optimal"], true, "{goal}");
    assert_eq!(r["feasible"], true, "{goal}");
    assert!(r["mix"].as_object().unwrap().contains_key("thrust_line"), "{goal}");
    assert!(r["area_m2"].as_f64().unwrap() <= 60000.0, "{goal}");
}
