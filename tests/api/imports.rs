//! `POST /api/imports/thrust-curve`: a RASP `.eng` file and a CSV of the same points read through
//! the API, alone and applied to a stored design, whose motor block the client then stores; every
//! bad request refused with its field; nothing stored by any of it.

use reqwest::{Client, StatusCode};
use serde_json::{Value, json};

use crate::common;

fn eng() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/tp122.eng")).unwrap()
}

/// The `.eng` file's points as a CSV with a header row.
fn csv_of(eng: &str) -> String {
    let rows = eng.lines().filter(|l| !l.starts_with(';')).skip(1).map(|l| l.split_whitespace().collect::<Vec<_>>().join(","));
    std::iter::once("time_s,thrust_n".to_string()).chain(rows).map(|r| r + "\n").collect()
}

async fn post(c: &Client, base: &str, query: &str, content_type: &str, body: &str) -> (StatusCode, Value) {
    let res = c
        .post(format!("{base}/api/imports/thrust-curve{query}"))
        .header("content-type", content_type)
        .body(body.to_string())
        .send()
        .await
        .unwrap();
    let status = res.status();
    (status, res.json().await.unwrap())
}

async fn stored_rockets(c: &Client, base: &str) -> usize {
    common::get_json(c, &format!("{base}/api/rockets")).await["rockets"].as_array().unwrap().len()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_curve_is_read_applied_and_its_motor_stored_by_the_client() {
    let base = common::start(common::config("imports", "applied", None)).await;
    let c = Client::new();
    let reference: Value = common::get_json(&c, &format!("{base}/api/rockets/reference")).await;
    let stored = c.post(format!("{base}/api/rockets")).json(&json!({ "design": reference["design"] })).send().await.unwrap();
    assert_eq!(stored.status(), StatusCode::CREATED);
    let rid = stored.json::<Value>().await.unwrap()["id"].as_i64().unwrap();

    // The answer is the library's import, to the last bit.
    let text = eng();
    let expected = serde_json::to_value(tolplan::rocket::import::eng::parse(&text).unwrap()).unwrap();
    let (status, alone) = post(&c, &base, "?format=eng", "text/plain", &text).await;
    assert_eq!(status, StatusCode::OK, "{alone}");
    for key in ["name", "burn_time_s", "total_impulse_n_s", "propellant_mass_kg", "average_thrust_n", "max_thrust_n", "profile", "points"] {
        assert_eq!(alone[key], expected[key], "{key}");
    }
    assert_eq!(
        (alone["name"].as_str(), alone["burn_time_s"].as_f64(), alone["leading_zero_added"].as_bool()),
        (Some("TP122"), Some(1.9), Some(true))
    );
    assert!(alone["rocket"].is_null());

    // A CSV of the same points (text/csv; charset) gives the same curve, named by the query.
    let (status, from_csv) = post(&c, &base, "?format=csv&name=TP122", "text/csv; charset=utf-8", &csv_of(&text)).await;
    assert_eq!(status, StatusCode::OK, "{from_csv}");
    for key in ["name", "burn_time_s", "total_impulse_n_s", "max_thrust_n", "profile", "points"] {
        assert_eq!(from_csv[key], alone[key], "{key}");
    }
    assert!(from_csv["propellant_mass_kg"].is_null());

    // Applied to the stored design: its motor with the curve, I_sp the impulse over its 20.5 kg.
    let (status, applied) = post(&c, &base, &format!("?format=eng&rocket_id={rid}"), "text/plain", &text).await;
    assert_eq!(status, StatusCode::OK, "{applied}");
    let r = &applied["rocket"];
    assert_eq!(
        (r["rocket_id"].as_i64(), r["propellant"]["file_kg"].as_f64(), r["propellant"]["design_kg"].as_f64()),
        (Some(rid), Some(20.5), Some(20.5))
    );
    let isp = r["motor"]["specific_impulse_m_s"].as_f64().unwrap();
    let impulse = alone["total_impulse_n_s"].as_f64().unwrap();
    assert!((isp * 20.5 / impulse - 1.0).abs() < 1e-12, "{isp} m/s");
    assert_eq!(r["motor"]["nozzle_station_m"], reference["design"]["motor"]["nozzle_station_m"]);
    assert_eq!(stored_rockets(&c, &base).await, 1, "the import stores nothing");

    // The client pastes the block and stores the design: a new rocket with that motor.
    let mut design = reference["design"].clone();
    design["motor"] = r["motor"].clone();
    design["name"] = json!("122 mm rocket, TP122 motor");
    let res = c.post(format!("{base}/api/rockets")).json(&json!({ "design": design })).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::CREATED);
    let new: Value = res.json().await.unwrap();
    assert_eq!(new["design"]["motor"], r["motor"]);
    assert_eq!(stored_rockets(&c, &base).await, 2);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_bad_request_is_refused_with_its_field_and_nothing_is_stored() {
    let base = common::start(common::config("imports", "refused", None)).await;
    let c = Client::new();
    let reference: Value = common::get_json(&c, &format!("{base}/api/rockets/reference")).await;
    // A design whose grain weighs 18 kg: the file's 20.5 kg is 13.9 % off.
    let mut light = reference["design"].clone();
    light["name"] = json!("light grain");
    let grain = light["parts"].as_array_mut().unwrap().iter_mut().find(|p| p["role"] == "propellant").unwrap();
    grain["mass_kg"] = json!(18.0);
    let res = c.post(format!("{base}/api/rockets")).json(&json!({ "design": light })).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::CREATED);
    let light_id = res.json::<Value>().await.unwrap()["id"].as_i64().unwrap();
    let text = eng();
    let bad_line = text.replacen("0.300 23300", "0.300 -23300", 1);
    let bad_line_no = text.lines().position(|l| l == "0.300 23300").unwrap() + 1;
    let light_q = format!("?format=eng&rocket_id={light_id}");
    let bad_field = format!("line {bad_line_no}, thrust_n");
    let cases: Vec<(&str, &str, &str, StatusCode, &str)> = vec![
        ("", "text/plain", &text, StatusCode::UNPROCESSABLE_ENTITY, "format"),
        ("?format=xml", "text/plain", &text, StatusCode::UNPROCESSABLE_ENTITY, "format"),
        ("?format=eng&name=x", "text/plain", &text, StatusCode::UNPROCESSABLE_ENTITY, "name"),
        ("?format=csv&name=%20", "text/csv", "0,1\n1,0\n", StatusCode::UNPROCESSABLE_ENTITY, "name"),
        ("?format=eng", "application/json", &text, StatusCode::BAD_REQUEST, "Content-Type"),
        ("?format=eng", "text/plain", &bad_line, StatusCode::UNPROCESSABLE_ENTITY, &bad_field),
        ("?format=eng", "text/plain", "0.1 100\n1 0\n", StatusCode::UNPROCESSABLE_ENTITY, "line 1"),
        ("?format=csv", "text/csv", "time_s,thrust_n\n0.1,100\n", StatusCode::UNPROCESSABLE_ENTITY, "line 2"),
        ("?format=eng&rocket_id=999", "text/plain", &text, StatusCode::UNPROCESSABLE_ENTITY, "rocket_id"),
        (&light_q, "text/plain", &text, StatusCode::UNPROCESSABLE_ENTITY, "propellant_mass_kg"),
    ];
    for (query, content_type, body, status, field) in cases {
        let (got, problem) = post(&c, &base, query, content_type, body).await;
        assert_eq!(got, status, "{query} {content_type}: {problem}");
        assert_eq!(problem["field"], field, "{query}: {problem}");
        assert!(problem["detail"].as_str().unwrap().len() > field.len() + 10, "{problem}");
    }
    // The masses' refusal names both and the rule.
    let (_, problem) = post(&c, &base, &light_q, "text/plain", &text).await;
    let detail = problem["detail"].as_str().unwrap();
    assert!(detail.contains("20.5 kg") && detail.contains("18 kg") && detail.contains("2 %"), "{detail}");
    // An unknown query parameter and a body that is not UTF-8 are requests that cannot be read.
    let (got, _) = post(&c, &base, "?format=eng&rocket=1", "text/plain", &text).await;
    assert_eq!(got, StatusCode::BAD_REQUEST);
    let res = c
        .post(format!("{base}/api/imports/thrust-curve?format=csv"))
        .header("content-type", "text/csv")
        .body(vec![0xff, 0xfe, b'0'])
        .send()
        .await
        .unwrap();
    assert_eq!(res.status(), StatusCode::BAD_REQUEST);
    assert_eq!(stored_rockets(&c, &base).await, 1, "only the light design, stored by the test");
}
