//! `openapi.yaml` against the server: it parses as OpenAPI 3.x, its paths and methods are exactly
//! the router's, and the responses a real server gives validate against its schemas.

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::time::Duration;

use reqwest::{Client, Method, StatusCode};
use serde_json::{Value, json};

use crate::common;

fn spec() -> Value {
    let text = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("openapi.yaml")).unwrap();
    yaml_serde::from_str(&text).unwrap()
}

/// (method, path) of every `.route(...)` in the router's source, under /api.
fn router_routes() -> BTreeSet<(String, String)> {
    let src = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src/service/mod.rs")).unwrap();
    let mut routes = BTreeSet::new();
    for chunk in src.split(".route(\"").skip(1) {
        let (path, rest) = chunk.split_once('"').unwrap();
        let call = rest.split(")\n").next().unwrap();
        for method in ["get", "post", "put", "delete", "patch"] {
            if [
                "health",
                "rockets",
                "calibrations",
                "cost_tables",
                "measurement_sets",
                "evaluations",
                "surfaces",
                "optimisations",
                "jobs",
                "imports",
            ]
            .iter()
            .any(|m| call.contains(&format!("{method}({m}::")))
            {
                routes.insert((method.to_string(), format!("/api{path}")));
            }
        }
    }
    routes
}

fn spec_routes(spec: &Value) -> BTreeSet<(String, String)> {
    let mut routes = BTreeSet::new();
    for (path, item) in spec["paths"].as_object().unwrap() {
        for method in ["get", "post", "put", "delete", "patch"] {
            if item.get(method).is_some() {
                routes.insert((method.to_string(), path.clone()));
            }
        }
    }
    routes
}

#[test]
fn the_document_is_openapi_3_and_matches_the_router() {
    let spec = spec();
    assert!(spec["openapi"].as_str().unwrap().starts_with("3."), "openapi {}", spec["openapi"]);
    assert!(spec["info"]["title"].is_string() && spec["info"]["version"].is_string());
    let (router, documented) = (router_routes(), spec_routes(&spec));
    assert!(router.len() >= 13, "{router:?}");
    assert_eq!(router, documented, "router routes vs documented paths");
    // Every operation has a unique operationId and declared tags.
    let declared: BTreeSet<String> = spec["tags"].as_array().unwrap().iter().map(|t| t["name"].as_str().unwrap().to_string()).collect();
    let mut ids = BTreeSet::new();
    for (path, item) in spec["paths"].as_object().unwrap() {
        for (method, op) in item.as_object().unwrap().iter().filter(|(m, _)| ["get", "post", "put"].contains(&m.as_str())) {
            let id = op["operationId"].as_str().unwrap_or_else(|| panic!("{method} {path} has no operationId"));
            assert!(ids.insert(id.to_string()), "operationId {id} twice");
            let tags = op["tags"].as_array().unwrap_or_else(|| panic!("{method} {path} has no tags"));
            assert!(!tags.is_empty() && tags.iter().all(|t| declared.contains(t.as_str().unwrap())), "{method} {path}: {tags:?}");
        }
    }
    // Every response has a description (strict parsers require it).
    for (path, item) in spec["paths"].as_object().unwrap() {
        for (method, op) in item.as_object().unwrap().iter().filter(|(k, _)| *k != "parameters") {
            for (status, response) in op["responses"].as_object().unwrap() {
                let described = response.get("description").is_some() || response.get("$ref").is_some();
                assert!(described, "{method} {path} {status} has no description");
            }
        }
    }
}

/// The template of `path` among the documented ones (`{id}` matches a number).
fn template<'a>(spec: &'a Value, path: &str) -> &'a str {
    let path = path.split('?').next().unwrap_or(path);
    spec["paths"]
        .as_object()
        .unwrap()
        .keys()
        .find(|t| {
            let (a, b): (Vec<&str>, Vec<&str>) = (t.split('/').collect(), path.split('/').collect());
            a.len() == b.len() && a.iter().zip(&b).all(|(x, y)| x == y || (*x == "{id}" && y.parse::<i64>().is_ok()))
        })
        .unwrap_or_else(|| panic!("{path} is not documented"))
}

/// The JSON schema of a response, with the document's components beside it so `$ref`s resolve.
fn response_schema(spec: &Value, path: &str, method: &str, status: u16) -> Value {
    let op = &spec["paths"][template(spec, path)][method];
    let mut response = op["responses"][status.to_string()].clone();
    assert!(!response.is_null(), "{method} {path}: status {status} is not documented");
    if let Some(r) = response.get("$ref").and_then(Value::as_str) {
        let name = r.rsplit('/').next().unwrap();
        response = spec["components"]["responses"][name].clone();
    }
    let content = if status >= 400 { "application/problem+json" } else { "application/json" };
    let mut schema = response["content"][content]["schema"].clone();
    assert!(!schema.is_null(), "{method} {path} {status}: no {content} schema");
    schema.as_object_mut().unwrap().insert("components".into(), spec["components"].clone());
    schema
}

struct Checker {
    spec: Value,
    client: Client,
    base: String,
    checked: usize,
}

impl Checker {
    async fn call(&mut self, method: Method, path: &str, body: Option<Value>, expect: StatusCode) -> Value {
        let mut req = self.client.request(method.clone(), format!("{}{path}", self.base));
        if let Some(b) = body {
            req = req.json(&b);
        }
        self.check(req, method, path, expect).await
    }

    /// A call whose body is a file as text (`content_type` text/plain or text/csv).
    async fn call_text(&mut self, path: &str, content_type: &str, body: &str, expect: StatusCode) -> Value {
        let req = self.client.post(format!("{}{path}", self.base)).header("content-type", content_type).body(body.to_string());
        self.check(req, Method::POST, path, expect).await
    }

    async fn check(&mut self, req: reqwest::RequestBuilder, method: Method, path: &str, expect: StatusCode) -> Value {
        let res = req.send().await.unwrap();
        assert_eq!(res.status(), expect, "{method} {path}");
        let media = res.headers()[reqwest::header::CONTENT_TYPE].to_str().unwrap().to_string();
        let documented = if expect.as_u16() >= 400 { "application/problem+json" } else { "application/json" };
        assert!(media.starts_with(documented), "{method} {path} {expect}: Content-Type {media}, documented {documented}");
        let v: Value = res.json().await.unwrap();
        let schema = response_schema(&self.spec, path, &method.as_str().to_lowercase(), expect.as_u16());
        let validator = jsonschema::options().with_draft(jsonschema::Draft::Draft202012).build(&schema).unwrap();
        if let Err(e) = validator.validate(&v) {
            panic!("{method} {path} {expect}: {e}\n{v}");
        }
        self.checked += 1;
        v
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn responses_validate_against_the_schemas() {
    let base = common::start(common::config("openapi", "schemas", None)).await;
    let mut c = Checker { spec: spec(), client: Client::new(), base, checked: 0 };
    use Method as M;
    use StatusCode as S;

    c.call(M::GET, "/api/health", None, S::OK).await;
    let reference = c.call(M::GET, "/api/rockets/reference", None, S::OK).await;
    c.call(M::POST, "/api/rockets/preview", Some(json!({ "design": reference["design"] })), S::OK).await;
    let calisto: Value = serde_json::from_str(include_str!("../data/rocketpy-calisto.json")).unwrap();
    c.call(M::POST, "/api/imports/rocketpy", Some(calisto), S::OK).await;
    let rocket = c.call(M::POST, "/api/rockets", Some(json!({ "design": reference["design"] })), S::CREATED).await;
    c.call(M::GET, &format!("/api/rockets/{}", rocket["id"]), None, S::OK).await;
    c.call(M::GET, "/api/rockets", None, S::OK).await;
    c.call(M::GET, "/api/rockets/404", None, S::NOT_FOUND).await;
    c.call(M::POST, "/api/rockets", Some(json!({ "design": { "name": 3 } })), S::BAD_REQUEST).await;

    let table = json!({ "currency": "EUR", "steps": [
        { "step": "warhead", "levels": [{ "level": "LQ", "cp": 0.8335, "cost": 10.0 }] },
        { "step": "warhead_chamber", "levels": [{ "level": "SQ", "cp": 1.165, "cost": 5.0 }] },
        { "step": "propellant", "levels": [{ "level": "SQ", "cp": 1.165, "cost": 5.0 }] },
        { "step": "nozzle", "levels": [{ "level": "LQ", "cp": 0.8335, "cost": 40.0 }, { "level": "OFF", "cp": 1.2, "cpk": 0.9, "cost": 45.0 }] }
    ]});
    let t = c.call(M::POST, "/api/cost-tables", Some(json!({ "name": "plant", "table": table })), S::CREATED).await;
    let id = t["id"].as_i64().unwrap();
    c.call(M::PUT, &format!("/api/cost-tables/{id}"), Some(json!({ "table": table })), S::OK).await;
    c.call(M::GET, &format!("/api/cost-tables/{id}"), None, S::OK).await;
    c.call(M::GET, &format!("/api/cost-tables/{id}/versions"), None, S::OK).await;
    c.call(M::GET, "/api/cost-tables", None, S::OK).await;
    c.call(M::PUT, "/api/cost-tables/999", Some(json!({ "table": table })), S::NOT_FOUND).await;
    let mut bad = table.clone();
    bad["steps"][0]["levels"][0]["cp"] = json!(-1.0);
    c.call(M::POST, "/api/cost-tables", Some(json!({ "name": "x", "table": bad })), S::UNPROCESSABLE_ENTITY).await;

    let body = json!({ "mix": { "warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4, "nozzle": "LQ" }, "samples": 40, "seed": 5 });
    let accepted = c.call(M::POST, "/api/evaluations", Some(body.clone()), S::ACCEPTED).await;
    let (eval, job) = (accepted["evaluation_id"].as_i64().unwrap(), accepted["job"]["id"].as_i64().unwrap());
    c.call(M::GET, &format!("/api/evaluations/{eval}"), None, S::OK).await;
    for _ in 0..400 {
        let j = c.call(M::GET, &format!("/api/jobs/{job}"), None, S::OK).await;
        if j["state"] == "done" {
            break;
        }
        tokio::time::sleep(Duration::from_millis(25)).await;
    }
    c.call(M::GET, &format!("/api/evaluations/{eval}"), None, S::OK).await;
    c.call(M::POST, "/api/evaluations", Some(body), S::OK).await;
    // The shapes issue 12 added: a centred quality (Cp and Cpk), a mean, other dispersions.
    let centred = json!({
        "mix": { "warhead": { "level": "SQ", "mean": 0.02 }, "warhead_chamber": "HQ", "propellant": 1.4, "nozzle": { "cp": 1.2, "cpk": 1.0 } },
        "scenario": { "dispersions": { "aim_elevation_sd_mrad": 0.5, "wind_speed_sd_m_s": 1.0 } },
        "samples": 8, "seed": 5 });
    let accepted = c.call(M::POST, "/api/evaluations", Some(centred), S::ACCEPTED).await;
    let centred_job = accepted["job"]["id"].as_i64().unwrap();
    for _ in 0..400 {
        let j = c.call(M::GET, &format!("/api/jobs/{centred_job}"), None, S::OK).await;
        if j["state"] == "done" {
            break;
        }
        tokio::time::sleep(Duration::from_millis(25)).await;
    }
    let done = c.call(M::GET, &format!("/api/evaluations/{}", accepted["evaluation_id"]), None, S::OK).await;
    assert_eq!(done["result"]["characteristics"].as_array().map(Vec::len), Some(4), "{done}");
    c.call(M::GET, "/api/jobs", None, S::OK).await;
    c.call(M::POST, &format!("/api/jobs/{job}/cancel"), None, S::CONFLICT).await;
    c.call(M::POST, "/api/jobs/77/cancel", None, S::NOT_FOUND).await;
    c.call(M::GET, "/api/jobs/77", None, S::NOT_FOUND).await;
    c.call(M::GET, "/api/evaluations/77", None, S::NOT_FOUND).await;
    c.call(
        M::POST,
        "/api/evaluations",
        Some(json!({ "mix": { "warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4, "nozzle": "LQ" }, "samples": 0 })),
        S::UNPROCESSABLE_ENTITY,
    )
    .await;
    let big =
        json!({ "mix": { "warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4, "nozzle": "LQ" }, "samples": 50000, "seed": 8 });
    let running = c.call(M::POST, "/api/evaluations", Some(big), S::ACCEPTED).await;
    c.call(M::POST, &format!("/api/jobs/{}/cancel", running["job"]["id"]), None, S::OK).await;
    let mc = json!({ "method": "monte_carlo", "samples": 12, "seed": 4 });
    let surface = c.call(M::POST, "/api/surfaces", Some(mc.clone()), S::ACCEPTED).await;
    let sid = surface["id"].as_i64().unwrap();
    for _ in 0..1200 {
        let v = c.call(M::GET, &format!("/api/surfaces/{sid}"), None, S::OK).await;
        if v["state"] == "done" {
            break;
        }
        tokio::time::sleep(Duration::from_millis(25)).await;
    }
    c.call(M::POST, "/api/surfaces", Some(mc), S::OK).await;
    // A linear surface (the default) is built in the request; its derivatives and check with it.
    let linear = c.call(M::POST, "/api/surfaces", Some(json!({ "samples": 12, "seed": 4 })), S::OK).await;
    assert_eq!(linear["result"]["surface"]["method"], "linear");
    let lid = linear["id"].as_i64().unwrap();
    c.call(M::GET, &format!("/api/surfaces/{lid}"), None, S::OK).await;
    let case4 = json!({ "mix": { "warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ", "nozzle": "LQ" } });
    c.call(M::POST, &format!("/api/surfaces/{lid}/contributions"), Some(case4.clone()), S::OK).await;
    c.call(M::POST, &format!("/api/surfaces/{sid}/contributions"), Some(case4), S::OK).await;
    c.call(M::POST, &format!("/api/surfaces/{lid}/contributions"), Some(json!({ "mix": { "fins": "LQ" } })), S::UNPROCESSABLE_ENTITY).await;
    c.call(M::GET, "/api/surfaces/99", None, S::NOT_FOUND).await;

    // Measurement sets of a stored rocket, in each form; a mix that takes its qualities from one,
    // with a target, on a linear surface of that rocket (the answer's `uncertainty`). Renamed: a
    // surface is found by its design, and the reference's own has no rocket_id to measure.
    let mut design = reference["design"].clone();
    design["name"] = json!("measured 122 mm rocket");
    let rid = c.call(M::POST, "/api/rockets", Some(json!({ "design": design })), S::CREATED).await["id"].as_i64().unwrap();
    let measurements = json!({
        "nozzle": [0.012, -0.031, 0.004, 0.027, -0.018, 0.009, -0.022, 0.015, 0.001, -0.007],
        "warhead": { "magnitudes": [0.05, 0.12, 0.08, 0.02, 0.04, 0.11], "times": ["08:00", "08:10", "08:20", "08:30", "08:40", "08:50"] },
        "propellant": { "components": [[0.05, -0.03], [0.02, 0.04], [-0.06, 0.01], [0.03, 0.02], [-0.01, -0.05], [0.04, 0.03]], "subgroups": [1, 1, 1, 2, 2, 2] } });
    let set = c
        .call(M::POST, "/api/measurement-sets", Some(json!({ "name": "lot", "rocket_id": rid, "measurements": measurements })), S::CREATED)
        .await;
    let set_id = set["id"].as_i64().unwrap();
    c.call(M::PUT, &format!("/api/measurement-sets/{set_id}"), Some(json!({ "measurements": { "nozzle": [0.01, -0.02, 0.005] } })), S::OK)
        .await;
    c.call(M::GET, &format!("/api/measurement-sets/{set_id}?version=1"), None, S::OK).await;
    c.call(M::GET, &format!("/api/measurement-sets/{set_id}/versions"), None, S::OK).await;
    c.call(M::GET, "/api/measurement-sets", None, S::OK).await;
    c.call(M::GET, "/api/measurement-sets/99", None, S::NOT_FOUND).await;
    let bad = json!({ "name": "bad", "rocket_id": rid, "measurements": { "nozzle": { "magnitudes": [0.01, -0.02] } } });
    let refused = c.call(M::POST, "/api/measurement-sets", Some(bad), S::UNPROCESSABLE_ENTITY).await;
    assert_eq!(refused["field"], "measurements.nozzle[1]", "{refused}");
    let on_rocket = c.call(M::POST, "/api/surfaces", Some(json!({ "rocket_id": rid, "samples": 12, "seed": 4 })), S::OK).await;
    let mix = json!({ "warhead": { "measured": set_id, "version": 1 }, "warhead_chamber": "SQ", "propellant": { "measured": set_id, "version": 1 }, "nozzle": { "measured": set_id } });
    let measured = json!({ "mix": mix, "target_area_m2": 1.2e5 });
    let answer = c.call(M::POST, &format!("/api/surfaces/{}/contributions", on_rocket["id"]), Some(measured), S::OK).await;
    assert!(answer["uncertainty"]["target"]["probability_meets"].is_number() && answer["measured"]["nozzle"]["version"] == 2, "{answer}");
    c.call(M::POST, "/api/surfaces", Some(json!({ "samples": 0 })), S::UNPROCESSABLE_ENTITY).await;

    // The stored rocket calibrated to a firing table (ranges, and times where measured): the fit
    // and the calibrated rocket it stored; a table with one elevation, a rocket that is not there,
    // a body of the wrong shape.
    let firing_table = json!({ "points": [
        { "elevation_deg": 10, "range_m": 8314, "time_of_flight_s": 18.1 }, { "elevation_deg": 20, "range_m": 13210, "time_of_flight_s": 34.8 },
        { "elevation_deg": 30, "range_m": 16363, "time_of_flight_s": 49.3 }, { "elevation_deg": 40, "range_m": 18318, "time_of_flight_s": null },
        { "elevation_deg": 50, "range_m": 18722, "time_of_flight_s": 74.6 } ] });
    let calibration = c.call(M::POST, &format!("/api/rockets/{rid}/calibrations"), Some(firing_table.clone()), S::CREATED).await;
    assert_eq!(calibration["fit"]["degrees_of_freedom"], 7, "{calibration}");
    c.call(M::GET, &format!("/api/rockets/{}", calibration["rocket_id"]), None, S::OK).await;
    let one = json!({ "points": [{ "elevation_deg": 30, "range_m": 16360 }, { "elevation_deg": 30, "range_m": 16420 }] });
    let refused = c.call(M::POST, &format!("/api/rockets/{rid}/calibrations"), Some(one), S::UNPROCESSABLE_ENTITY).await;
    assert_eq!(refused["field"], "points", "{refused}");
    c.call(M::POST, "/api/rockets/999/calibrations", Some(firing_table), S::NOT_FOUND).await;
    c.call(M::POST, &format!("/api/rockets/{rid}/calibrations"), Some(json!({ "points": 3 })), S::BAD_REQUEST).await;

    // A thrust curve, alone and applied to the stored rocket above; refused with its line.
    let eng = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/tp122.eng")).unwrap();
    let alone = c.call_text("/api/imports/thrust-curve?format=eng", "text/plain", &eng, S::OK).await;
    assert!(alone["rocket"].is_null(), "{alone}");
    let applied = c.call_text(&format!("/api/imports/thrust-curve?format=eng&rocket_id={rid}"), "text/plain", &eng, S::OK).await;
    assert_eq!(applied["rocket"]["motor"]["thrust_profile"], alone["profile"], "{applied}");
    c.call_text("/api/imports/thrust-curve?format=csv&name=tp", "text/csv", "time_s,thrust_n\n0.1,100\n1,0\n", S::OK).await;
    let refused = c.call_text("/api/imports/thrust-curve?format=csv", "text/csv", "0.1,100\n0.05,80\n", S::UNPROCESSABLE_ENTITY).await;
    assert_eq!(refused["field"], "line 2, time_s", "{refused}");
    c.call_text("/api/imports/thrust-curve?format=eng", "application/json", "{}", S::BAD_REQUEST).await;

    // Goals: one on the surface above (answered at once), then its history and the trade-off. The
    // table's cheapest mix predicts 193 954 m² on this 12-rocket surface (model 3), so a target of
    // 2.5e5 m² keeps the goal feasible.
    let goal = json!({ "cost_table_id": id, "target_area_m2": 2.5e5, "samples": 12, "seed": 4, "method": "monte_carlo" });
    let g = c.call(M::POST, "/api/optimisations", Some(goal), S::CREATED).await;
    assert!(g["solution"]["result"]["sampling"].is_object(), "a Monte Carlo surface's answer says what its sampling error could do");
    let on_linear = json!({ "cost_table_id": id, "target_area_m2": 2.5e5, "samples": 12, "seed": 4 });
    c.call(M::POST, "/api/optimisations", Some(on_linear), S::CREATED).await;
    let gid = g["id"].as_i64().unwrap();
    c.call(M::GET, &format!("/api/optimisations/{gid}"), None, S::OK).await;
    let mut dearer = table.clone();
    dearer["steps"][0]["levels"][0]["cost"] = json!(11.0);
    let put = c.call(M::PUT, &format!("/api/cost-tables/{id}"), Some(json!({ "table": dearer })), S::OK).await;
    assert!(put["goals_to_solve"].as_array().unwrap().contains(&json!(gid)), "{put}");
    // The duty pass solves the goal again on the new version.
    for _ in 0..2400 {
        let g = c.call(M::GET, &format!("/api/optimisations/{gid}"), None, S::OK).await;
        if g["solution"]["cost_table_version"] == put["version"] {
            break;
        }
        tokio::time::sleep(std::time::Duration::from_millis(25)).await;
    }
    let h = c.call(M::GET, &format!("/api/optimisations/{gid}/history"), None, S::OK).await;
    assert_eq!(h["versions"].as_array().unwrap().len(), 2);
    c.call(M::GET, "/api/optimisations", None, S::OK).await;
    // A table that leaves a characteristic out, and a goal that holds it.
    let mut partial = table.clone();
    partial["steps"].as_array_mut().unwrap().remove(0);
    let p = c.call(M::POST, "/api/cost-tables", Some(json!({ "name": "partial", "table": partial })), S::CREATED).await;
    let held = json!({ "cost_table_id": p["id"], "target_area_m2": 2.5e5, "samples": 12, "seed": 4, "held": { "warhead": "SQ" } });
    let g = c.call(M::POST, "/api/optimisations", Some(held), S::CREATED).await;
    assert_eq!(g["solution"]["result"]["held"]["warhead"], "SQ", "{g}");
    let unheld = json!({ "cost_table_id": p["id"], "target_area_m2": 2.5e5, "samples": 12, "seed": 4 });
    c.call(M::POST, "/api/optimisations", Some(unheld), S::UNPROCESSABLE_ENTITY).await;
    c.call(M::GET, "/api/optimisations/99", None, S::NOT_FOUND).await;
    c.call(M::POST, "/api/optimisations", Some(json!({ "cost_table_id": id, "target_area_m2": 0 })), S::UNPROCESSABLE_ENTITY).await;
    c.call(M::POST, "/api/optimisations", Some(json!({ "cost_table_id": id })), S::UNPROCESSABLE_ENTITY).await;
    c.call(M::POST, "/api/optimisations", Some(json!({ "target_area_m2": 6e4 })), S::BAD_REQUEST).await;
    // Sheet goals: requirements across two ranges, and a budget; the sheet's confirmation once done,
    // with its controlled CEP and box (60 rockets: a controlled statistic needs 50), and its run.
    let sheet = json!({ "cost_table_id": id, "samples": 60, "conditions": [{ "name": "near", "range_m": 13700 }, { "range_m": 18000 }],
        "requirements": [{ "kind": "cep", "max": 400 }, { "kind": "box", "length_m": 800, "width_m": 400, "min_probability": 0.6, "conditions": ["near"] }] });
    let sg = c.call(M::POST, "/api/optimisations", Some(sheet), S::CREATED).await;
    assert_eq!(sg["solution"]["result"]["sheet"]["cells"].as_array().map(Vec::len), Some(3), "{sg}");
    let budget = json!({ "cost_table_id": id, "samples": 40, "conditions": [{ "range_m": 13700 }],
        "budget": { "per_rocket": 100, "minimize": { "kind": "pe_range", "max_fraction_of_range": 1 } } });
    c.call(M::POST, "/api/optimisations", Some(budget), S::CREATED).await;
    for _ in 0..2400 {
        let g = c.call(M::GET, &format!("/api/optimisations/{}", sg["id"]), None, S::OK).await;
        if g["solution"]["confirmation"]["state"] == "done" {
            let cells = g["solution"]["confirmation"]["sheet_verdict"]["cells"].as_array().unwrap();
            assert!(cells.iter().all(|c| c["controlled"].is_object()), "{g}");
            let run = c.call(M::GET, &format!("/api/evaluations/{}", g["solution"]["confirmation"]["evaluation_id"]), None, S::OK).await;
            assert!(run["result"]["controlled_statistics"].is_array(), "{run}");
            break;
        }
        tokio::time::sleep(std::time::Duration::from_millis(25)).await;
    }
    c.call(M::GET, &format!("/api/optimisations/{}/history", sg["id"]), None, S::OK).await;
    c.call(M::GET, "/api/optimisations", None, S::OK).await;
    c.call(M::GET, &format!("/api/cost-tables/{id}/tradeoff?surface_id={sid}"), None, S::OK).await;
    c.call(M::GET, &format!("/api/cost-tables/{id}/tradeoff?surface_id=99"), None, S::UNPROCESSABLE_ENTITY).await;
    c.call(M::GET, &format!("/api/cost-tables/{id}/tradeoff?surface=1"), None, S::BAD_REQUEST).await;
    assert!(c.checked >= 42, "{} responses checked", c.checked);

    // The schemas do bite: a job with a wrong type and an error without its code are refused.
    let job_schema = response_schema(&c.spec, "/api/jobs/1", "get", 200);
    let v = jsonschema::options().with_draft(jsonschema::Draft::Draft202012).build(&job_schema).unwrap();
    assert!(!v.is_valid(&json!({ "id": "one" })));
    let err_schema = response_schema(&c.spec, "/api/jobs/1", "get", 404);
    let v = jsonschema::options().with_draft(jsonschema::Draft::Draft202012).build(&err_schema).unwrap();
    assert!(!v.is_valid(&json!({ "error": { "status": 404, "message": "x" } })));
    assert!(!v.is_valid(&json!({ "type": "about:blank", "title": "Not Found", "status": 404, "detail": "x" })));
    assert!(v.is_valid(&json!({ "type": "about:blank", "title": "Not Found", "status": 404, "detail": "x", "code": "not_found" })));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_server_serves_this_document_without_a_token() {
    let base = common::start(common::config("openapi", "served", Some("secret"))).await;
    let res = Client::new().get(format!("{base}/api/openapi.yaml")).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::OK);
    assert!(res.headers()[reqwest::header::CONTENT_TYPE].to_str().unwrap().starts_with("application/yaml"));
    let served: Value = yaml_serde::from_str(&res.text().await.unwrap()).unwrap();
    assert_eq!(served, spec(), "the served document is the repository's");
}

/// Every operation has an example (of its request body, or else of its answer), and each example
/// validates against the schema beside it: the examples were captured from a real server and
/// cannot drift from the schemas unnoticed.
#[test]
fn every_operation_has_an_example_that_fits_its_schema() {
    let spec = spec();
    let with_components = |schema: &Value| {
        let mut s = schema.clone();
        s.as_object_mut().unwrap().insert("components".into(), spec["components"].clone());
        jsonschema::options().with_draft(jsonschema::Draft::Draft202012).build(&s).unwrap()
    };
    let mut checked = 0;
    for (path, item) in spec["paths"].as_object().unwrap() {
        for (method, op) in item.as_object().unwrap().iter().filter(|(m, _)| ["get", "post", "put"].contains(&m.as_str())) {
            let mut examples = Vec::new();
            if let Some(media) = op["requestBody"]["content"]["application/json"].as_object() {
                examples.extend(media.get("example").map(|e| (e.clone(), media["schema"].clone())));
                for named in media.get("examples").and_then(Value::as_object).into_iter().flat_map(|m| m.values()) {
                    examples.push((named["value"].clone(), media["schema"].clone()));
                }
            }
            for response in op["responses"].as_object().unwrap().values() {
                if let Some(media) = response["content"]["application/json"].as_object() {
                    examples.extend(media.get("example").map(|e| (e.clone(), media["schema"].clone())));
                }
                for other in ["text/event-stream", "application/yaml", "text/html", "application/schema+json"] {
                    if response["content"][other]["example"].is_string() || response["content"][other]["example"].is_object() {
                        examples.push((Value::Null, Value::Null));
                    }
                }
            }
            assert!(!examples.is_empty(), "{method} {path} has no example");
            for (example, schema) in examples.iter().filter(|(e, _)| !e.is_null()) {
                if let Err(e) = with_components(schema).validate(example) {
                    panic!("{method} {path}: its example does not fit its schema: {e}");
                }
                checked += 1;
            }
        }
    }
    assert!(checked >= 25, "{checked} examples checked");
}
