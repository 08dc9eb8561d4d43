//! `POST /api/rockets/preview` and designs from geometry over HTTP: the editor's side view reads
//! the built rocket's centres of gravity and pressure without storing anything, and a design from
//! geometry is stored and read back like any other.

use reqwest::{Client, StatusCode};
use serde_json::{Value, json};

use crate::common;

fn three_fin() -> Value {
    let path = format!("{}/static/examples/three-fin-from-geometry.json", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The preview stores nothing, agrees with the stored rocket's mass properties, puts the centre
/// of pressure aft of both centres of gravity, and moves it aft (and the margin up) when the fins
/// grow; a design that cannot be built is the 422 its POST would be, naming the field.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_preview_builds_a_design_from_geometry_without_storing_it() {
    let base = common::start(common::config("preview", "geometry", None)).await;
    let c = Client::new();
    let design = three_fin();
    let res = c.post(format!("{base}/api/rockets/preview")).json(&json!({ "design": design })).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::OK);
    let p: Value = res.json().await.unwrap();
    let list: Value = c.get(format!("{base}/api/rockets")).send().await.unwrap().json().await.unwrap();
    assert_eq!(list["rockets"].as_array().unwrap().len(), 0, "a preview stores nothing");
    let cp0 = p["centre_of_pressure"][0]["cp_from_nose_m"].as_f64().unwrap();
    let (cg_launch, cg_burnout) = (p["launch"]["cg_from_nose_m"].as_f64().unwrap(), p["burnout"]["cg_from_nose_m"].as_f64().unwrap());
    assert!(cg_burnout < cg_launch && cg_launch < cp0, "cg {cg_launch} / {cg_burnout}, cp {cp0}");
    assert!((p["launch"]["mass_kg"].as_f64().unwrap() - 26.6).abs() < 1e-9);

    let mut bigger = design.clone();
    bigger["aerodynamics"]["from_geometry"]["fins"][0]["span_m"] = json!(0.16);
    let q: Value =
        c.post(format!("{base}/api/rockets/preview")).json(&json!({ "design": bigger })).send().await.unwrap().json().await.unwrap();
    let cp1 = q["centre_of_pressure"][0]["cp_from_nose_m"].as_f64().unwrap();
    assert!(cp1 > cp0, "longer fins move the centre of pressure aft: {cp0} -> {cp1}");
    assert!(q["centre_of_pressure"][0]["cn_alpha_per_rad"].as_f64() > p["centre_of_pressure"][0]["cn_alpha_per_rad"].as_f64());

    let mut bad = design.clone();
    bad["aerodynamics"]["from_geometry"]["fins"][0]["count"] = json!(2);
    let res = c.post(format!("{base}/api/rockets/preview")).json(&json!({ "design": bad })).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::UNPROCESSABLE_ENTITY);
    let e: Value = res.json().await.unwrap();
    assert_eq!(e["field"], "design.aerodynamics.from_geometry.fins[0].count");

    // Stored, the design from geometry reads back as posted (defaults written out), and the
    // preview's mass properties are the stored rocket's.
    let res = c.post(format!("{base}/api/rockets")).json(&json!({ "design": design })).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::CREATED);
    let stored: Value = res.json().await.unwrap();
    let read = |v: &Value| serde_json::from_value::<tolplan::rocket::RocketDesign>(v.clone()).unwrap();
    assert_eq!(read(&stored["design"]), read(&design));
    assert!(stored["design"]["aerodynamics"]["from_geometry"].is_object(), "stored as geometry, not as the tables it gives");
    assert_eq!(stored["mass_properties"], p["mass_properties"]);
}

/// `POST /api/imports/rocketpy`: a RocketPy-style description answers a design that the store
/// then takes as it is; a parachute is refused by name and nothing is stored.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_rocketpy_description_imports_into_a_design_the_store_takes() {
    let base = common::start(common::config("preview", "rocketpy", None)).await;
    let c = Client::new();
    let calisto: Value = serde_json::from_str(include_str!("../data/rocketpy-calisto.json")).unwrap();
    let res = c.post(format!("{base}/api/imports/rocketpy")).json(&calisto).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::OK);
    let imported: Value = res.json().await.unwrap();
    assert_eq!(imported["design"]["aerodynamics"]["from_geometry"]["fins"][0]["count"], 4);
    let res = c.post(format!("{base}/api/rockets")).json(&json!({ "design": imported["design"] })).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::CREATED);

    let mut with_chute = calisto.clone();
    with_chute["parachutes"] = json!([{"name": "Main"}]);
    let res = c.post(format!("{base}/api/imports/rocketpy")).json(&with_chute).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::UNPROCESSABLE_ENTITY);
    let e: Value = res.json().await.unwrap();
    assert_eq!(e["field"], "parachutes[0]");
    assert!(e["detail"].as_str().unwrap().contains("\"Main\""), "{e}");
    let list: Value = c.get(format!("{base}/api/rockets")).send().await.unwrap().json().await.unwrap();
    assert_eq!(list["rockets"].as_array().unwrap().len(), 1, "only the posted design is stored");
}
