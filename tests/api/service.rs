//! The service over HTTP: a real server bound to port 0 on a fresh SQLite file, driven with reqwest.

use std::time::Duration;

use reqwest::{Client, StatusCode};
use serde_json::{Value, json};
use tolplan::service::{ServeConfig, ServeError, serve};

use crate::common;

fn config(name: &str, token: Option<&str>) -> ServeConfig {
    common::config("service", name, token)
}

use common::start;

const MIX: &str = r#"{"warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4, "nozzle": "LQ"}"#;

fn error_field(v: &Value) -> Option<&str> {
    v["field"].as_str()
}

async fn wait_done(c: &Client, base: &str, job: i64) -> Value {
    for _ in 0..600 {
        let j: Value = c.get(format!("{base}/api/jobs/{job}")).send().await.unwrap().json().await.unwrap();
        if j["state"] != "queued" && j["state"] != "running" {
            return j;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    panic!("job {job} did not finish");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_rockets_and_cost_tables() {
    let base = start(config("crud", None)).await;
    let c = Client::new();
    let h: Value = c.get(format!("{base}/api/health")).send().await.unwrap().json().await.unwrap();
    assert_eq!(h["database"], true);
    assert_eq!(h["queue_depth"], 0);

    let r: Value = c.get(format!("{base}/api/rockets/reference")).send().await.unwrap().json().await.unwrap();
    assert!((r["mass_properties"]["mass_kg"].as_f64().unwrap() - 66.6).abs() < 1e-9);
    let design = r["design"].clone();
    let res = c.post(format!("{base}/api/rockets")).json(&json!({ "design": design })).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::CREATED);
    let created: Value = res.json().await.unwrap();
    let id = created["id"].as_i64().unwrap();
    let again: Value = c.get(format!("{base}/api/rockets/{id}")).send().await.unwrap().json().await.unwrap();
    assert_eq!(again["design"], design);
    let list: Value = c.get(format!("{base}/api/rockets")).send().await.unwrap().json().await.unwrap();
    assert_eq!(list["rockets"].as_array().unwrap().len(), 1);

    // A design with impossible dimensions or unsorted tables is refused with the reason.
    let mut bad = design.clone();
    bad["parts"][1]["solid"]["length_m"] = json!(-0.45);
    let res = c.post(format!("{base}/api/rockets")).json(&json!({ "design": bad })).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(error_field(&res.json().await.unwrap()), Some("design.parts[1].solid"));
    let mut unsorted = design.clone();
    unsorted["aerodynamics"]["mach"][2] = json!(0.5);
    let res = c.post(format!("{base}/api/rockets")).json(&json!({ "design": unsorted })).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(error_field(&res.json().await.unwrap()), Some("design.aerodynamics.mach[2]"));
    let res = c.get(format!("{base}/api/rockets/999")).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::NOT_FOUND);

    let table = json!({ "currency": "EUR", "steps": [
        { "step": "warhead", "levels": [{ "level": "LQ", "cp": 0.8335, "cost": 10.0 }, { "level": "HQ", "cp": 1.835, "cost": 30.0 }] },
        { "step": "warhead_chamber", "levels": [{ "level": "SQ", "cp": 1.165, "cost": 5.0 }] },
        { "step": "propellant", "levels": [{ "level": "SQ", "cp": 1.165, "cost": 5.0 }] },
        { "step": "nozzle", "levels": [{ "level": "LQ", "cp": 0.8335, "cost": 40.0 }, { "level": "SQ", "cp": 1.165, "cost": 95.0 }] }
    ]});
    let res = c.post(format!("{base}/api/cost-tables")).json(&json!({ "name": "plant A", "table": table })).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::CREATED);
    let t: Value = res.json().await.unwrap();
    let tid = t["id"].as_i64().unwrap();
    assert_eq!(t["version"], 1);
    let mut dearer = table.clone();
    dearer["steps"][3]["levels"][1]["cost"] = json!(120.0);
    let u: Value =
        c.put(format!("{base}/api/cost-tables/{tid}")).json(&json!({ "table": dearer })).send().await.unwrap().json().await.unwrap();
    assert_eq!(u["version"], 2);
    let latest: Value = c.get(format!("{base}/api/cost-tables/{tid}")).send().await.unwrap().json().await.unwrap();
    assert_eq!(latest["table"]["steps"][3]["levels"][1]["cost"], 120.0);
    let versions: Value = c.get(format!("{base}/api/cost-tables/{tid}/versions")).send().await.unwrap().json().await.unwrap();
    let versions = versions["versions"].as_array().unwrap();
    assert_eq!(versions.len(), 2);
    assert_eq!(versions[0]["table"]["steps"][3]["levels"][1]["cost"], 95.0, "the old version is kept");
    let all: Value = c.get(format!("{base}/api/cost-tables")).send().await.unwrap().json().await.unwrap();
    assert_eq!(all["cost_tables"][0]["version"], 2);

    let mut negative = table.clone();
    negative["steps"][0]["levels"][0]["cost"] = json!(-1.0);
    let res = c.post(format!("{base}/api/cost-tables")).json(&json!({ "name": "x", "table": negative })).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(error_field(&res.json().await.unwrap()), Some("table.steps[0].levels[0].cost"));
    let res = c.put(format!("{base}/api/cost-tables/77")).json(&json!({ "table": table })).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::NOT_FOUND);
    let res = c.get(format!("{base}/api/cost-tables/77/versions")).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::NOT_FOUND);

    // The page is served at /, unknown API routes answer the JSON error shape.
    let page = c.get(format!("{base}/")).send().await.unwrap().text().await.unwrap();
    assert!(page.contains("tolplan"));
    let res = c.get(format!("{base}/api/nowhere")).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::NOT_FOUND);
    assert_eq!(res.json::<Value>().await.unwrap()["code"], "not_found");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_evaluation_runs_as_a_job_and_a_repeat_is_served_from_the_store() {
    let base = start(config("eval", None)).await;
    let c = Client::new();
    let body: Value = serde_json::from_str(&format!(r#"{{"mix": {MIX}, "samples": 60, "seed": 9}}"#)).unwrap();
    let res = c.post(format!("{base}/api/evaluations")).json(&body).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::ACCEPTED);
    let posted: Value = res.json().await.unwrap();
    let (eval, job) = (posted["evaluation_id"].as_i64().unwrap(), posted["job"]["id"].as_i64().unwrap());
    let j = wait_done(&c, &base, job).await;
    assert_eq!(j["state"], "done");
    assert_eq!(j["samples_done"], 60);
    let e: Value = c.get(format!("{base}/api/evaluations/{eval}")).send().await.unwrap().json().await.unwrap();
    assert_eq!(e["state"], "done");
    assert_eq!(e["impacts"].as_array().unwrap().len(), 60);
    let area = e["result"]["dispersion"]["area_m2"].as_f64().unwrap();

    // The same numbers as the library's evaluate with the same inputs.
    let rocket = tolplan::rocket::Rocket::reference();
    let req = tolplan::dispersion::EvaluationRequest {
        scenario: Default::default(),
        mix: serde_json::from_str(MIX).unwrap(),
        samples: 60,
        seed: 9,
    };
    let direct = tokio::task::spawn_blocking(move || {
        tolplan::dispersion::evaluate(&rocket, &req, &Default::default(), &|_| {}, &std::sync::atomic::AtomicBool::new(false)).unwrap()
    })
    .await
    .unwrap();
    assert_eq!(area, direct.dispersion.area_m2);

    // A repeat is answered at once, from the store.
    let res = c.post(format!("{base}/api/evaluations")).json(&body).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::OK);
    let cached: Value = res.json().await.unwrap();
    assert_eq!(cached["id"], eval);
    assert_eq!(cached["result"]["dispersion"]["area_m2"].as_f64().unwrap(), area);

    // Impacts as CSV.
    let csv = c.get(format!("{base}/api/evaluations/{eval}")).header("accept", "text/csv").send().await.unwrap();
    assert!(csv.headers()["content-type"].to_str().unwrap().starts_with("text/csv"));
    let text = csv.text().await.unwrap();
    assert_eq!(text.lines().count(), 61);
    assert!(text.starts_with("sample,range_m,drift_m,time_s"));

    let listed: Value = c.get(format!("{base}/api/jobs")).send().await.unwrap().json().await.unwrap();
    assert_eq!(listed["jobs"].as_array().unwrap().len(), 1);
    let res = c.post(format!("{base}/api/jobs/{job}/cancel")).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::CONFLICT, "a finished job cannot be cancelled");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_running_job_can_be_cancelled() {
    let base = start(config("cancel", None)).await;
    let c = Client::new();
    let body: Value = serde_json::from_str(&format!(r#"{{"mix": {MIX}, "samples": 20000, "seed": 3}}"#)).unwrap();
    let posted: Value = c.post(format!("{base}/api/evaluations")).json(&body).send().await.unwrap().json().await.unwrap();
    let job = posted["job"]["id"].as_i64().unwrap();
    let res = c.post(format!("{base}/api/jobs/{job}/cancel")).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::OK);
    let j: Value = res.json().await.unwrap();
    assert_eq!(j["state"], "cancelled");
    tokio::time::sleep(Duration::from_millis(500)).await;
    let later: Value = c.get(format!("{base}/api/jobs/{job}")).send().await.unwrap().json().await.unwrap();
    assert_eq!(later["state"], "cancelled", "the worker does not resurrect it");
    assert!(later["samples_done"].as_i64().unwrap() < 20000);
    let res = c.get(format!("{base}/api/jobs/4242")).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::NOT_FOUND);
    let res = c.post(format!("{base}/api/jobs/4242/cancel")).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::NOT_FOUND);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_input_gets_a_4xx_with_the_field_and_the_rule() {
    let base = start(config("bad", None)).await;
    let c = Client::new();
    let post = |body: String| {
        let c = c.clone();
        let url = format!("{base}/api/evaluations");
        async move {
            let res = c.post(url).header("content-type", "application/json").body(body).send().await.unwrap();
            let status = res.status();
            (status, res.json::<Value>().await.unwrap())
        }
    };
    let cases = [
        ("{not json", StatusCode::BAD_REQUEST, None),
        (r#"{"mix": 3}"#, StatusCode::BAD_REQUEST, Some("mix")),
        (
            r#"{"mix": {"warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4, "nozzle": "LQ"}, "colour": 1}"#,
            StatusCode::BAD_REQUEST,
            None,
        ),
        (
            r#"{"mix": {"warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4, "fins": "LQ"}}"#,
            StatusCode::UNPROCESSABLE_ENTITY,
            Some("mix.fins"),
        ),
        (
            r#"{"mix": {"warhead": "SQ", "warhead_chamber": "HQ", "propellant": 0, "nozzle": "LQ"}}"#,
            StatusCode::BAD_REQUEST,
            Some("mix.propellant"),
        ),
        (
            r#"{"mix": {"warhead": "SQ", "warhead_chamber": "HQ", "propellant": -1.5, "nozzle": "LQ"}}"#,
            StatusCode::BAD_REQUEST,
            Some("mix.propellant"),
        ),
        (
            r#"{"mix": {"warhead": "SQ", "warhead_chamber": "HQ", "propellant": "NaN", "nozzle": "LQ"}}"#,
            StatusCode::BAD_REQUEST,
            Some("mix.propellant"),
        ),
        (
            r#"{"mix": {"warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4, "nozzle": "LQ"}, "samples": 0}"#,
            StatusCode::UNPROCESSABLE_ENTITY,
            Some("samples"),
        ),
        (
            r#"{"mix": {"warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4, "nozzle": "LQ"}, "samples": 100001}"#,
            StatusCode::UNPROCESSABLE_ENTITY,
            Some("samples"),
        ),
        (
            r#"{"mix": {"warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4, "nozzle": "LQ"}, "samples": "many"}"#,
            StatusCode::BAD_REQUEST,
            Some("samples"),
        ),
        (
            r#"{"mix": {"warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4, "nozzle": "LQ"}, "rocket_id": 12}"#,
            StatusCode::UNPROCESSABLE_ENTITY,
            Some("rocket_id"),
        ),
        (
            r#"{"mix": {"warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4, "nozzle": "LQ"}, "scenario": {"aim": {"range_m": -5}}}"#,
            StatusCode::UNPROCESSABLE_ENTITY,
            Some("scenario.aim.range_m"),
        ),
    ];
    for (body, status, field) in cases {
        let (got, v) = post(body.to_string()).await;
        assert_eq!(got, status, "{body}: {v}");
        assert_eq!(v["status"], status.as_u16(), "{body}");
        assert!(!v["detail"].as_str().unwrap().is_empty());
        if let Some(f) = field {
            assert_eq!(error_field(&v), Some(f), "{body}: {v}");
        }
    }
    // Not JSON at all, and a body over the limit.
    let res = c.post(format!("{base}/api/evaluations")).body("mix=LQ").send().await.unwrap();
    assert_eq!(res.status(), StatusCode::BAD_REQUEST);
    // A body over the limit is refused from its Content-Length, before it is read: send only the
    // headers and read the answer (a real oversized upload races the server's early answer).
    {
        use tokio::io::{AsyncReadExt, AsyncWriteExt};
        let mut sock = tokio::net::TcpStream::connect(base.trim_start_matches("http://")).await.unwrap();
        let head =
            format!("POST /api/evaluations HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\ncontent-length: {}\r\n\r\n{{", 2 << 20);
        sock.write_all(head.as_bytes()).await.unwrap();
        let mut answer = vec![0u8; 2048];
        let n = sock.read(&mut answer).await.unwrap();
        let text = String::from_utf8_lossy(&answer[..n]);
        assert!(text.starts_with("HTTP/1.1 413"), "{text}");
        assert!(text.contains(r#""code":"payload_too_large""#), "{text}");
    }
    // Nothing was queued by any of it.
    let h: Value = c.get(format!("{base}/api/health")).send().await.unwrap().json().await.unwrap();
    assert_eq!(h["queue_depth"], 0);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_token_guards_every_route_but_health() {
    let base = start(config("token", Some("s3cret-token"))).await;
    let c = Client::new();
    assert_eq!(c.get(format!("{base}/api/health")).send().await.unwrap().status(), StatusCode::OK);
    for (auth, expected) in [
        (None, StatusCode::UNAUTHORIZED),
        (Some("Bearer wrong"), StatusCode::UNAUTHORIZED),
        (Some("s3cret-token"), StatusCode::UNAUTHORIZED),
        (Some("Bearer s3cret-token"), StatusCode::OK),
    ] {
        let mut req = c.get(format!("{base}/api/rockets/reference"));
        if let Some(a) = auth {
            req = req.header("authorization", a);
        }
        let res = req.send().await.unwrap();
        assert_eq!(res.status(), expected, "{auth:?}");
        if expected == StatusCode::UNAUTHORIZED {
            assert_eq!(res.json::<Value>().await.unwrap()["code"], "unauthorized");
        }
    }
    let res = c.post(format!("{base}/api/evaluations")).json(&json!({})).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::UNAUTHORIZED, "the token is checked before the body");
}

#[tokio::test]
async fn an_open_address_without_a_token_is_refused() {
    let mut c = config("open", None);
    c.bind = "0.0.0.0:0".parse().unwrap();
    let err = serve(c, |_| {}).await.unwrap_err();
    assert!(matches!(err, ServeError::OpenBind(_)));
    assert!(err.to_string().contains("--api-token"), "{err}");
    // A token a guess finds is no better: under 16 characters, refused beyond loopback.
    let mut c = config("open-short", Some("x"));
    c.bind = "0.0.0.0:0".parse().unwrap();
    let err = serve(c, |_| {}).await.unwrap_err();
    assert!(err.to_string().contains("--api-token: must be at least 16 characters"), "{err}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn progress_streams_as_server_sent_events_until_the_job_ends() {
    let base = start(config("sse", None)).await;
    let c = Client::new();
    let body: Value = serde_json::from_str(&format!(r#"{{"mix": {MIX}, "samples": 200, "seed": 21}}"#)).unwrap();
    let posted: Value = c.post(format!("{base}/api/evaluations")).json(&body).send().await.unwrap().json().await.unwrap();
    let job = posted["job"]["id"].as_i64().unwrap();
    let res = c.get(format!("{base}/api/jobs/{job}/events")).send().await.unwrap();
    assert!(res.headers()["content-type"].to_str().unwrap().starts_with("text/event-stream"));
    // The stream ends after the finished job's event.
    let text = tokio::time::timeout(Duration::from_secs(60), res.text()).await.unwrap().unwrap();
    let events: Vec<Value> = text.lines().filter_map(|l| l.strip_prefix("data: ")).map(|d| serde_json::from_str(d).unwrap()).collect();
    assert!(!events.is_empty(), "{text}");
    assert_eq!(events.last().unwrap()["state"], "done");
    let done: Vec<i64> = events.iter().map(|e| e["samples_done"].as_i64().unwrap()).collect();
    assert!(done.windows(2).all(|w| w[0] <= w[1]), "progress never goes back: {done:?}");
    let res = c.get(format!("{base}/api/jobs/999/events")).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::NOT_FOUND);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_queue_answers_429_with_retry_after() {
    let mut cfg = config("full", None);
    cfg.max_queue = 1;
    let base = start(cfg).await;
    let c = Client::new();
    let body = |seed: u64| serde_json::from_str::<Value>(&format!(r#"{{"mix": {MIX}, "samples": 20000, "seed": {seed}}}"#)).unwrap();
    let first = c.post(format!("{base}/api/evaluations")).json(&body(1)).send().await.unwrap();
    assert_eq!(first.status(), StatusCode::ACCEPTED);
    let second = c.post(format!("{base}/api/evaluations")).json(&body(2)).send().await.unwrap();
    assert_eq!(second.status(), StatusCode::TOO_MANY_REQUESTS);
    assert_eq!(second.headers()["retry-after"], "5");
    assert_eq!(second.json::<Value>().await.unwrap()["code"], "queue_full");
    let job = first.json::<Value>().await.unwrap()["job"]["id"].as_i64().unwrap();
    c.post(format!("{base}/api/jobs/{job}/cancel")).send().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_dispersion_surface_is_fitted_from_its_jobs_and_checked() {
    let base = start(config("surface", None)).await;
    let c = Client::new();
    let res =
        c.post(format!("{base}/api/surfaces")).json(&json!({ "method": "monte_carlo", "samples": 100, "seed": 2 })).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::ACCEPTED);
    let id = res.json::<Value>().await.unwrap()["id"].as_i64().unwrap();
    let mut v = Value::Null;
    for _ in 0..2400 {
        v = c.get(format!("{base}/api/surfaces/{id}")).send().await.unwrap().json().await.unwrap();
        if v["state"] == "done" {
            break;
        }
        tokio::time::sleep(Duration::from_millis(25)).await;
    }
    assert_eq!(v["state"], "done", "{v}");
    let result = &v["result"];
    let range: Vec<f64> = result["surface"]["range_m2_per_unit2"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    // Per squared degree of σ the nozzle is by far the most sensitive step.
    assert!(range.iter().all(|a| *a > 0.0) && range[3] > 10.0 * range[0].max(range[1]).max(range[2]), "{range:?}");
    let checks = result["checks"].as_array().unwrap();
    assert_eq!(checks.len(), 10);
    // With common random numbers the additive model predicts the mixed plans' areas closely even at
    // 100 rockets a run; 25 % is a loose bound for that sample size.
    for ch in checks {
        assert!(ch["residual"].as_f64().unwrap().abs() < 0.25, "{ch}");
    }
    // Asked again, it is answered from the store; its evaluations were ordinary, cached ones.
    let again =
        c.post(format!("{base}/api/surfaces")).json(&json!({ "method": "monte_carlo", "samples": 100, "seed": 2 })).send().await.unwrap();
    assert_eq!(again.status(), StatusCode::OK);
    let nozzle_run =
        result["evaluations"].as_array().unwrap().iter().find(|e| e["role"] == "single:nozzle").unwrap()["evaluation_id"].clone();
    let e: Value = c.get(format!("{base}/api/evaluations/{nozzle_run}")).send().await.unwrap().json().await.unwrap();
    assert_eq!(e["state"], "done");
    let res = c.get(format!("{base}/api/surfaces/999")).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::NOT_FOUND);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cors_is_off_unless_origins_are_configured() {
    let c = Client::new();
    let preflight = |base: String| {
        let c = c.clone();
        async move {
            c.request(reqwest::Method::OPTIONS, format!("{base}/api/rockets/reference"))
                .header("origin", "http://planner.example")
                .header("access-control-request-method", "GET")
                .send()
                .await
                .unwrap()
        }
    };
    let closed = start(config("cors-off", None)).await;
    let res = preflight(closed.clone()).await;
    assert!(res.headers().get("access-control-allow-origin").is_none());
    let res = c.get(format!("{closed}/api/health")).header("origin", "http://planner.example").send().await.unwrap();
    assert!(res.headers().get("access-control-allow-origin").is_none());

    let mut cfg = config("cors-on", None);
    cfg.cors_origins = vec!["http://planner.example".into()];
    let open = start(cfg).await;
    let res = preflight(open.clone()).await;
    assert_eq!(res.headers()["access-control-allow-origin"], "http://planner.example");
    let res = c.get(format!("{open}/api/health")).header("origin", "http://elsewhere.example").send().await.unwrap();
    assert!(res.headers().get("access-control-allow-origin").is_none(), "only the configured origin");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn concurrent_writes_wait_for_each_other_instead_of_failing() {
    // Cost-table updates (a read, then a write, in one transaction) racing each other and a running
    // job's progress commits. With deferred transactions SQLite refused some at once with "database
    // is locked" (a 500); every one must now succeed.
    let base = start(config("concurrent", None)).await;
    let c = Client::new();
    let table = json!({ "currency": "EUR", "steps": [
        { "step": "warhead", "levels": [{ "level": "LQ", "cp": 0.8335, "cost": 10.0 }] },
        { "step": "warhead_chamber", "levels": [{ "level": "SQ", "cp": 1.165, "cost": 5.0 }] },
        { "step": "propellant", "levels": [{ "level": "SQ", "cp": 1.165, "cost": 5.0 }] },
        { "step": "nozzle", "levels": [{ "level": "LQ", "cp": 0.8335, "cost": 40.0 }] }
    ]});
    let created: Value = c
        .post(format!("{base}/api/cost-tables"))
        .json(&json!({ "name": "plant", "table": table }))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let id = created["id"].as_i64().unwrap();
    let body: Value = serde_json::from_str(&format!(r#"{{"mix": {MIX}, "samples": 2000, "seed": 9}}"#)).unwrap();
    let res = c.post(format!("{base}/api/evaluations")).json(&body).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::ACCEPTED);
    // Forty different tables (an identical one would write no version).
    let puts = (0..40).map(|k| {
        let (c, url, mut table) = (c.clone(), format!("{base}/api/cost-tables/{id}"), table.clone());
        table["steps"][0]["levels"][0]["cost"] = json!(100.0 + k as f64);
        tokio::spawn(async move { c.put(url).json(&json!({ "table": table })).send().await.unwrap().status() })
    });
    for put in puts.collect::<Vec<_>>() {
        assert_eq!(put.await.unwrap(), StatusCode::OK);
    }
    let versions: Value = c.get(format!("{base}/api/cost-tables/{id}/versions")).send().await.unwrap().json().await.unwrap();
    assert_eq!(versions["versions"].as_array().unwrap().len(), 41, "each update is one version, none lost");
}
