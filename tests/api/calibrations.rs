//! `POST /api/rockets/{id}/calibrations`: a stored design fitted to a firing table (CSV or JSON),
//! stored as a new rocket with the fitted values; bad tables refused with their field, and nothing
//! stored then.

use reqwest::StatusCode;
use reqwest::header::{CONTENT_TYPE, LOCATION};
use serde_json::{Value, json};
use tolplan::paper::firing_table::{FiringPoint, predict_table, to_csv};
use tolplan::rocket::reference_design;

use crate::common::{self, TestApp};

/// A table flown by the reference with its form factor × 1.07 and its specific impulse × 0.96, at
/// 10–50°, with ranges and times of flight; and the two values.
fn known_table() -> (Vec<FiringPoint>, [f64; 2]) {
    let mut d = reference_design();
    let truth = [d.aerodynamics.drag_form_factor() * 1.07, d.motor.specific_impulse_m_s * 0.96];
    *d.aerodynamics.drag_form_factor_mut() = truth[0];
    d.motor.specific_impulse_m_s = truth[1];
    let points = predict_table(&d, &[10.0, 20.0, 30.0, 40.0, 50.0]).unwrap();
    (points.into_iter().map(|p| FiringPoint { burnout_speed_m_s: None, ..p }).collect(), truth)
}

async fn stored_design(app: &TestApp) -> i64 {
    let mut design = serde_json::to_value(reference_design()).unwrap();
    design["name"] = json!("plant rocket");
    let r: Value =
        app.client.post(format!("{}/api/rockets", app.base)).json(&json!({ "design": design })).send().await.unwrap().json().await.unwrap();
    r["id"].as_i64().unwrap_or_else(|| panic!("a stored rocket: {r}"))
}

async fn rocket_count(app: &TestApp) -> usize {
    app.get("/api/rockets?limit=100").await["rockets"].as_array().unwrap().len()
}

async fn post_csv(app: &TestApp, id: i64, text: &str) -> (StatusCode, Option<String>, Value) {
    let res = app
        .client
        .post(format!("{}/api/rockets/{id}/calibrations", app.base))
        .header(CONTENT_TYPE, "text/csv")
        .body(text.to_string())
        .send()
        .await
        .unwrap();
    let location = res.headers().get(LOCATION).map(|v| v.to_str().unwrap().to_string());
    (res.status(), location, res.json().await.unwrap())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_csv_table_calibrates_a_stored_design_into_a_new_rocket() {
    let app = TestApp::start(common::config("calibrations", "csv", None)).await;
    let id = stored_design(&app).await;
    let (points, truth) = known_table();
    let (status, location, answer) = post_csv(&app, id, &to_csv(&points)).await;
    assert_eq!(status, StatusCode::CREATED, "{answer}");
    let new_id = answer["rocket_id"].as_i64().unwrap();
    assert_ne!(new_id, id);
    assert_eq!(location.as_deref(), Some(format!("/api/rockets/{new_id}").as_str()));
    assert_eq!((answer["from_rocket_id"].as_i64(), answer["name"].as_str()), (Some(id), Some("plant rocket (calibrated)")));
    let fit = &answer["fit"];
    assert_eq!((fit["observations"].as_u64(), fit["degrees_of_freedom"].as_u64()), (Some(10), Some(8)), "{fit}");
    assert_eq!(fit["points"][2]["row"], "row 4");
    let fitted: Vec<f64> = fit["parameters"].as_array().unwrap().iter().map(|p| p["value"].as_f64().unwrap()).collect();
    for (f, t) in fitted.iter().zip(truth) {
        assert!((f / t - 1.0).abs() < 0.005, "{fitted:?} against {truth:?}");
    }
    // The new rocket is stored with the fitted values; the old one is as it was.
    let rocket = app.get(&location.unwrap()).await;
    assert_eq!(rocket["name"], "plant rocket (calibrated)");
    assert_eq!(rocket["design"]["aerodynamics"]["drag_form_factor"].as_f64(), Some(fitted[0]), "{}", rocket["design"]["aerodynamics"]);
    assert_eq!(rocket["design"]["motor"]["specific_impulse_m_s"].as_f64(), Some(fitted[1]));
    let old = app.get(&format!("/api/rockets/{id}")).await;
    assert_eq!(old["design"]["motor"]["specific_impulse_m_s"].as_f64(), Some(reference_design().motor.specific_impulse_m_s));

    // The same table as JSON gives the same values, so the same stored rocket.
    let body = json!({ "points": points });
    let res = app.client.post(format!("{}/api/rockets/{id}/calibrations", app.base)).json(&body).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::CREATED);
    let again: Value = res.json().await.unwrap();
    assert_eq!(again["rocket_id"].as_i64(), Some(new_id), "{again}");
    assert_eq!(again["fit"]["points"][2]["row"], "points[2]");
    assert_eq!(rocket_count(&app).await, 2);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_tables_are_refused_naming_the_field_and_store_nothing() {
    let app = TestApp::start(common::config("calibrations", "bad", None)).await;
    let id = stored_design(&app).await;
    for (text, field, words) in [
        ("elevation_deg,range_m\n10,9000\n20,ten\n", "row 3, range_m", "must be a number"),
        ("elevation_deg,range_m\n30,17600\n30,17700\n", "firing_table", "one elevation cannot separate the drag from the impulse"),
        ("elevation_deg,range_m\n10,9000\n20,14300\n30,14000\n", "row 4, range_m", "row 3 (20°)"),
        ("elevation_deg,range_m\n10,9000\n95,14300\n", "row 3, elevation_deg", "(0, 90)"),
        ("elevation_deg,range_m,spin_rev_s\n10,9000,3\n", "row 1, column 3", "not a column of a firing table"),
        ("elevation_deg,range_m\n10,9000\n20,-1\n", "row 3, range_m", "> 0"),
        ("elevation_deg,range_m\n10,9.07\n30,17.69\n50,20.37\n", "row 2, range_m", "other units"),
    ] {
        let (status, _, problem) = post_csv(&app, id, text).await;
        assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{text}: {problem}");
        assert_eq!(problem["field"], field, "{text}: {problem}");
        assert!(problem["detail"].as_str().unwrap().contains(words), "{text}: {problem}");
    }
    // JSON: a misspelt column is the body's shape (400), a broken rule 422, both with the path.
    let post = |body: Value| {
        let app = app.clone();
        async move {
            let res = app.client.post(format!("{}/api/rockets/{id}/calibrations", app.base)).json(&body).send().await.unwrap();
            (res.status(), res.json::<Value>().await.unwrap())
        }
    };
    let (status, problem) = post(json!({ "points": [{ "elevation_deg": 10, "range": 9000 }] })).await;
    assert_eq!((status, problem["field"].as_str()), (StatusCode::BAD_REQUEST, Some("points[0].range")), "{problem}");
    let (status, problem) =
        post(json!({ "points": [{ "elevation_deg": 10, "range_m": 9000 }, { "elevation_deg": 20, "range_m": 0 }] })).await;
    assert_eq!((status, problem["field"].as_str()), (StatusCode::UNPROCESSABLE_ENTITY, Some("points[1].range_m")), "{problem}");
    // A table no sane values fit: the fit is refused, not stored.
    let mut strong = reference_design();
    strong.motor.specific_impulse_m_s *= 1.7;
    let (status, _, problem) = post_csv(&app, id, &to_csv(&predict_table(&strong, &[15.0, 30.0, 45.0]).unwrap())).await;
    assert_eq!((status, problem["field"].as_str()), (StatusCode::UNPROCESSABLE_ENTITY, Some("motor.specific_impulse_m_s")), "{problem}");
    // No such rocket.
    let (status, _, problem) = post_csv(&app, 99, "elevation_deg,range_m\n10,9000\n20,14300\n").await;
    assert_eq!(status, StatusCode::NOT_FOUND, "{problem}");
    assert_eq!(rocket_count(&app).await, 1, "a refused calibration stores nothing");
}
