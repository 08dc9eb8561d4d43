//! Strict input at the API, as an outside tester sends it: bodies that are almost right, media types
//! in odd spellings, the token in odd spellings, numbers the flight cannot use, and degenerate but
//! valid requests. Each case was measured against an earlier build (noted with it).

use std::time::Duration;

use reqwest::{Client, StatusCode};
use serde_json::{Value, json};

use crate::common;

const MIX: &str = r#"{"warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4, "nozzle": "LQ"}"#;

async fn post_raw(c: &Client, url: &str, content_type: &str, body: String) -> (StatusCode, Value) {
    let res = c.post(url).header("content-type", content_type).body(body).send().await.unwrap();
    let status = res.status();
    (status, res.json().await.unwrap_or(Value::Null))
}

async fn queue_depth(c: &Client, base: &str) -> i64 {
    let h: Value = c.get(format!("{base}/api/health")).send().await.unwrap().json().await.unwrap();
    h["queue_depth"].as_i64().unwrap()
}

/// Measured before: `{…valid…} trailing` got 202 and `{table}{"evil":1}` got 201; the Content-Type
/// check was a case-sensitive prefix, so `application/jsonx` was accepted and `APPLICATION/JSON`
/// refused.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_body_is_one_json_value_of_a_json_media_type() {
    let base = common::start(common::config("strict", "json", None)).await;
    let c = Client::new();
    let evaluations = format!("{base}/api/evaluations");
    let valid = format!(r#"{{"mix": {MIX}, "samples": 8, "seed": 3}}"#);
    for trailing in [" trailing", "{}", r#"{"evil":1}"#, "]", "\u{0}"] {
        let (status, v) = post_raw(&c, &evaluations, "application/json", format!("{valid}{trailing}")).await;
        assert_eq!(status, StatusCode::BAD_REQUEST, "{trailing:?}: {v}");
        assert_eq!(v["code"], "bad_request");
    }
    let table = json!({"currency": "EUR", "steps": [
        {"step": "warhead", "levels": [{"level": "LQ", "cp": 0.8335, "cost": 10.0}]},
        {"step": "warhead_chamber", "levels": [{"level": "SQ", "cp": 1.165, "cost": 5.0}]},
        {"step": "propellant", "levels": [{"level": "SQ", "cp": 1.165, "cost": 5.0}]},
        {"step": "nozzle", "levels": [{"level": "LQ", "cp": 0.8335, "cost": 40.0}]}
    ]});
    let body = json!({"name": "t", "table": table}).to_string();
    let (status, _) = post_raw(&c, &format!("{base}/api/cost-tables"), "application/json", format!(r#"{body}{{"evil":1}}"#)).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    // Trailing white space is still one value.
    let (status, _) = post_raw(&c, &format!("{base}/api/cost-tables"), "application/json", format!("{body} \n\t")).await;
    assert_eq!(status, StatusCode::CREATED);
    let (status, _) = post_raw(&c, &evaluations, "application/jsonx", valid.clone()).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "application/jsonx is not JSON");
    let (status, _) = post_raw(&c, &evaluations, "text/plain", valid.clone()).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert_eq!(queue_depth(&c, &base).await, 0, "nothing was queued by the refused bodies");
    for ct in ["APPLICATION/JSON", "application/json; charset=UTF-8", "Application/Json"] {
        let (status, v) = post_raw(&c, &evaluations, ct, valid.clone()).await;
        assert!(status == StatusCode::ACCEPTED || status == StatusCode::OK, "{ct}: {status} {v}");
    }
}

/// Measured before: a lowercase `bearer` was refused, and a 401 had no `WWW-Authenticate`.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_bearer_scheme_is_case_insensitive_and_a_401_says_which_scheme() {
    let base = common::start(common::config("strict", "bearer", Some("s3cret"))).await;
    let c = Client::new();
    for (auth, expected) in [
        ("bearer s3cret", StatusCode::OK),
        ("BEARER s3cret", StatusCode::OK),
        ("Bearer s3cret", StatusCode::OK),
        ("bearer S3CRET", StatusCode::UNAUTHORIZED),
        ("Basic s3cret", StatusCode::UNAUTHORIZED),
    ] {
        let res = c.get(format!("{base}/api/rockets")).header("authorization", auth).send().await.unwrap();
        assert_eq!(res.status(), expected, "{auth}");
        if expected == StatusCode::UNAUTHORIZED {
            let challenge = res.headers().get("www-authenticate").map(|v| v.to_str().unwrap().to_string());
            assert!(challenge.as_deref().is_some_and(|c| c.starts_with("Bearer")), "{challenge:?}");
        }
    }
    let res = c.get(format!("{base}/api/rockets")).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::UNAUTHORIZED);
    assert!(res.headers().contains_key("www-authenticate"));
}

/// Measured before: `qe_deg` 5e-324, `range_m` 1e308 and a Cp of 5e-324 were queued (202), then
/// failed inside the worker.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn numbers_the_flight_cannot_use_are_refused_at_submission() {
    let base = common::start(common::config("strict", "numbers", None)).await;
    let c = Client::new();
    let url = format!("{base}/api/evaluations");
    let cases = [
        (json!({"mix": serde_json::from_str::<Value>(MIX).unwrap(), "scenario": {"aim": {"qe_deg": 5e-324}}}), "scenario.aim.qe_deg"),
        (json!({"mix": serde_json::from_str::<Value>(MIX).unwrap(), "scenario": {"aim": {"range_m": 1e308}}}), "scenario.aim.range_m"),
        (json!({"mix": serde_json::from_str::<Value>(MIX).unwrap(), "scenario": {"aim": {"range_m": 30000.0}}}), "scenario.aim.range_m"),
        (json!({"mix": {"warhead": "SQ", "warhead_chamber": "HQ", "propellant": 5e-324, "nozzle": "LQ"}}), "mix.propellant"),
        (json!({"mix": {"warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1e300, "nozzle": "LQ"}}), "mix.propellant"),
        (json!({"mix": serde_json::from_str::<Value>(MIX).unwrap(), "scenario": {"site_altitude_m": 1e9}}), "scenario.site_altitude_m"),
        (
            json!({"mix": serde_json::from_str::<Value>(MIX).unwrap(), "scenario": {"wind": {"speed_m_s": 1e9, "from_deg": 0}}}),
            "scenario.wind.speed_m_s",
        ),
    ];
    for (body, field) in cases {
        let res = c.post(&url).json(&body).send().await.unwrap();
        let status = res.status();
        let v: Value = res.json().await.unwrap();
        assert!(status == StatusCode::UNPROCESSABLE_ENTITY || status == StatusCode::BAD_REQUEST, "{body}: {status} {v}");
        assert_eq!(v["field"], field, "{body}: {v}");
        let message = v["detail"].as_str().unwrap();
        assert!(!message.is_empty());
    }
    assert_eq!(queue_depth(&c, &base).await, 0, "none of it was queued");
    // The same numbers in a goal's scenario are refused too, before any surface is queued.
    let table = json!({"currency": "EUR", "steps": [
        {"step": "warhead", "levels": [{"level": "LQ", "cp": 0.8335, "cost": 10.0}]},
        {"step": "warhead_chamber", "levels": [{"level": "SQ", "cp": 1.165, "cost": 5.0}]},
        {"step": "propellant", "levels": [{"level": "SQ", "cp": 1.165, "cost": 5.0}]},
        {"step": "nozzle", "levels": [{"level": "LQ", "cp": 0.8335, "cost": 40.0}]}
    ]});
    let t: Value =
        c.post(format!("{base}/api/cost-tables")).json(&json!({"name": "t", "table": table})).send().await.unwrap().json().await.unwrap();
    let goal = json!({"cost_table_id": t["id"], "target_area_m2": 6e4, "scenario": {"aim": {"range_m": 1e308}}});
    let res = c.post(format!("{base}/api/optimisations")).json(&goal).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(res.json::<Value>().await.unwrap()["field"], "scenario.aim.range_m");
    assert_eq!(queue_depth(&c, &base).await, 0);
    // A whole number written with a fraction of zero is the spec's integer (JSON Schema's): the
    // same evaluation as without it. One with a fraction is refused, naming the field.
    let mix = serde_json::from_str::<Value>(MIX).unwrap();
    let plain: Value = c.post(&url).json(&json!({"mix": mix, "samples": 8, "seed": 7})).send().await.unwrap().json().await.unwrap();
    let res = c.post(&url).json(&json!({"mix": mix, "samples": 8.0, "seed": 7.0})).send().await.unwrap();
    assert!(res.status().is_success(), "{}", res.status());
    let floats: Value = res.json().await.unwrap();
    assert_eq!(floats["evaluation_id"], plain["evaluation_id"], "the same request: {floats} {plain}");
    for (body, field) in [
        (json!({"mix": mix, "seed": 7.5}), "seed"),
        (json!({"mix": mix, "samples": 8.25}), "samples"),
        (json!({"mix": mix, "seed": -1}), "seed"),
    ] {
        let res = c.post(&url).json(&body).send().await.unwrap();
        assert_eq!(res.status(), StatusCode::BAD_REQUEST, "{body}");
        let v: Value = res.json().await.unwrap();
        assert_eq!(v["field"], field, "{body}: {v}");
    }
}

/// Degenerate but valid input gets an answer: a mix with no error at all (zero variance) on four
/// rockets, and a goal whose table offers one level per step. Measured before: the same mix made
/// `tolplan evaluate` panic in the statistics.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn degenerate_but_valid_requests_are_answered() {
    let base = common::start(common::config("strict", "degenerate", None)).await;
    let c = Client::new();
    let body =
        json!({"mix": {"warhead": "none", "warhead_chamber": "none", "propellant": "none", "nozzle": "none"}, "samples": 4, "seed": 1});
    let posted: Value = c.post(format!("{base}/api/evaluations")).json(&body).send().await.unwrap().json().await.unwrap();
    let (eval, job) = (posted["evaluation_id"].as_i64().unwrap(), posted["job"]["id"].as_i64().unwrap());
    let mut j = Value::Null;
    for _ in 0..400 {
        j = c.get(format!("{base}/api/jobs/{job}")).send().await.unwrap().json().await.unwrap();
        if j["state"] != "queued" && j["state"] != "running" {
            break;
        }
        tokio::time::sleep(Duration::from_millis(25)).await;
    }
    assert_eq!(j["state"], "done", "{j}");
    let e: Value = c.get(format!("{base}/api/evaluations/{eval}")).send().await.unwrap().json().await.unwrap();
    let d = &e["result"]["dispersion"];
    assert_eq!(d["range"]["sd_m"], 0.0, "four perfect rockets land on one point: {d}");
    assert_eq!(d["area_m2"], 0.0);
    assert!(d["correlation"].is_number() && d["correlation_p"].is_number(), "defined even with zero variance: {d}");

    // One level per step: the only mix is the answer.
    let one = |cp: f64, cost: f64| json!([{"level": "only", "cp": cp, "cost": cost}]);
    let table = json!({"currency": "EUR", "steps": [
        {"step": "warhead", "levels": one(1.0, 10.0)}, {"step": "warhead_chamber", "levels": one(1.2, 5.0)},
        {"step": "propellant", "levels": one(1.1, 5.0)}, {"step": "nozzle", "levels": one(1.4, 40.0)}
    ]});
    let t: Value =
        c.post(format!("{base}/api/cost-tables")).json(&json!({"name": "t", "table": table})).send().await.unwrap().json().await.unwrap();
    let res = c
        .post(format!("{base}/api/optimisations"))
        .json(&json!({"cost_table_id": t["id"], "target_area_m2": 1e6, "samples": 8, "seed": 2}))
        .send()
        .await
        .unwrap();
    assert!(res.status().is_success(), "{}", res.status());
    let id = res.json::<Value>().await.unwrap()["id"].as_i64().unwrap();
    let mut g = Value::Null;
    for _ in 0..1200 {
        g = c.get(format!("{base}/api/optimisations/{id}")).send().await.unwrap().json().await.unwrap();
        if g["state"] == "solved" {
            break;
        }
        tokio::time::sleep(Duration::from_millis(25)).await;
    }
    assert_eq!(g["state"], "solved", "{g}");
    let r = &g["solution"]["result"];
    assert_eq!(r["cost"], 60.0, "{r}");
    assert_eq!(r["proved_optimal"], true, "{r}");
}
