//! Measurement sets through the API: the eight-characteristic example's CSV stored, read back as
//! JSON and as CSV, versioned by PUT (a stale `If-Match` refused, the same data writing nothing);
//! JSON bodies in each form; and every bad input refused with the row and column (or the JSON
//! path) at fault, with nothing stored, as a POST and as a PUT.

use reqwest::StatusCode;
use reqwest::header::{ACCEPT, CONTENT_TYPE, ETAG, IF_MATCH, LOCATION};
use serde_json::{Value, json};

use crate::common::{self, TestApp};

fn example(file: &str) -> String {
    std::fs::read_to_string(format!("{}/static/examples/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// The eight characteristics of the example design, in its order.
const EIGHT: [&str; 8] = ["warhead", "warhead_chamber", "propellant", "nozzle", "fin_cant", "fin_alignment", "warhead_mass", "impulse"];

/// Stores the eight-characteristic design; its id.
async fn eight_rocket(app: &TestApp) -> i64 {
    let design: Value = serde_json::from_str(&example("eight-characteristics.json")).unwrap();
    let res = app.client.post(format!("{}/api/rockets", app.base)).json(&json!({ "design": design })).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::CREATED);
    let r: Value = res.json().await.unwrap();
    r["id"].as_i64().unwrap_or_else(|| panic!("a stored rocket: {r}"))
}

/// The example wide CSV's columns, by characteristic (the header's unit dropped).
fn example_columns() -> Vec<(String, Vec<f64>)> {
    let text = example("eight-characteristics-measurements.csv");
    let mut lines = text.lines();
    let header: Vec<String> =
        lines.next().unwrap().split(',').map(|h| h.split_once(" [").map_or(h, |(n, _)| n).trim().to_string()).collect();
    let mut columns: Vec<(String, Vec<f64>)> = header.iter().map(|h| (h.clone(), Vec::new())).collect();
    for line in lines.filter(|l| !l.trim().is_empty()) {
        for (i, cell) in line.split(',').enumerate() {
            columns[i].1.push(cell.trim().parse().unwrap());
        }
    }
    columns.retain(|(name, _)| name != "part");
    columns
}

async fn post_csv(app: &TestApp, query: &str, csv: impl Into<String>) -> reqwest::Response {
    let url = format!("{}/api/measurement-sets{query}", app.base);
    app.client.post(url).header(CONTENT_TYPE, "text/csv").body(csv.into()).send().await.unwrap()
}

async fn put_csv(app: &TestApp, id: i64, if_match: Option<&str>, csv: impl Into<String>) -> reqwest::Response {
    let mut req = app.client.put(format!("{}/api/measurement-sets/{id}", app.base)).header(CONTENT_TYPE, "text/csv").body(csv.into());
    if let Some(tag) = if_match {
        req = req.header(IF_MATCH, tag);
    }
    req.send().await.unwrap()
}

async fn json_of(res: reqwest::Response, expect: StatusCode) -> Value {
    let status = res.status();
    let v: Value = res.json().await.unwrap_or(Value::Null);
    assert_eq!(status, expect, "{v}");
    v
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_example_csv_round_trips_with_versions() {
    let app = TestApp::start(common::config("msets", "round_trip", None)).await;
    let rocket = eight_rocket(&app).await;
    let csv = example("eight-characteristics-measurements.csv");

    // Stored: 201, where it is, version 1.
    let res = post_csv(&app, &format!("?name=lot%2017&rocket_id={rocket}"), csv.clone()).await;
    assert_eq!(res.status(), StatusCode::CREATED);
    assert_eq!(res.headers()[ETAG], "\"v1\"");
    let location = res.headers()[LOCATION].to_str().unwrap().to_string();
    let created: Value = res.json().await.unwrap();
    let id = created["id"].as_i64().unwrap();
    assert_eq!(location, format!("/api/measurement-sets/{id}"));
    assert_eq!(
        (created["name"].as_str(), created["rocket_id"].as_i64(), created["version"].as_i64()),
        (Some("lot 17"), Some(rocket), Some(1))
    );

    // Read back: the file's numbers, and a report of the eight characteristics on 50 parts each.
    let res = app.client.get(format!("{}{location}", app.base)).send().await.unwrap();
    assert_eq!(res.headers()[ETAG], "\"v1\"");
    let got = json_of(res, StatusCode::OK).await;
    assert_eq!(got["measurements"], created["measurements"]);
    let columns = example_columns();
    assert_eq!(columns.len(), 8);
    for (name, values) in &columns {
        let s = &got["measurements"][name];
        assert_eq!(s["form"], "signed", "{name}: {s}");
        let stored: Vec<f64> = s["values"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert_eq!(&stored, values, "{name}");
    }
    let report = got["capability"]["characteristics"].as_array().unwrap();
    assert_eq!(report.len(), 8, "{}", got["capability"]);
    let mut names: Vec<&str> = report.iter().map(|c| c["characteristic"].as_str().unwrap()).collect();
    names.sort_unstable();
    let mut expected = EIGHT.to_vec();
    expected.sort_unstable();
    assert_eq!(names, expected);
    for c in report {
        assert_eq!(c["figures"]["n"], 50, "{}", c["characteristic"]);
        for figure in ["cp", "cpk", "pp", "ppk"] {
            assert!(c["figures"][figure]["value"].is_f64(), "{} {figure}: {}", c["characteristic"], c["figures"]);
        }
    }

    // Listed, with its part counts.
    let list = app.get("/api/measurement-sets").await;
    let listed = list["measurement_sets"].as_array().unwrap();
    assert_eq!(listed.len(), 1, "{list}");
    assert_eq!((listed[0]["id"].as_i64(), listed[0]["version"].as_i64()), (Some(id), Some(1)));
    for name in EIGHT {
        assert_eq!(listed[0]["parts"][name], 50, "{list}");
    }

    // As CSV: a file that, posted again, gives the same measurements.
    let res = app.client.get(format!("{}{location}", app.base)).header(ACCEPT, "text/csv").send().await.unwrap();
    assert_eq!(res.status(), StatusCode::OK);
    assert!(res.headers()[CONTENT_TYPE].to_str().unwrap().starts_with("text/csv"));
    let long = res.text().await.unwrap();
    assert!(long.starts_with("characteristic,value"), "{long}");
    assert_eq!(long.trim_end().lines().count(), 1 + 8 * 50);
    let again = json_of(post_csv(&app, &format!("?name=again&rocket_id={rocket}"), long).await, StatusCode::CREATED).await;
    assert_eq!(again["measurements"], created["measurements"]);
    assert_ne!(again["id"], created["id"]);

    // A PUT of changed data: version 2.
    let changed = csv.replacen("0.00688629", "0.00788629", 1);
    assert_ne!(changed, csv);
    let res = put_csv(&app, id, Some("\"v1\""), changed.clone()).await;
    assert_eq!(res.headers()[ETAG], "\"v2\"");
    let v2 = json_of(res, StatusCode::OK).await;
    assert_eq!(v2["version"], 2);
    assert_eq!(v2["measurements"]["warhead"]["values"][0], 0.00788629);
    let versions = app.get(&format!("/api/measurement-sets/{id}/versions")).await;
    assert_eq!(versions["versions"].as_array().unwrap().len(), 2, "{versions}");

    // The same data again: no new version (with or without a matching If-Match).
    for tag in [None, Some("\"v2\"")] {
        let same = json_of(put_csv(&app, id, tag, changed.clone()).await, StatusCode::OK).await;
        assert_eq!(same["version"], 2, "{tag:?}");
    }
    assert_eq!(app.get(&format!("/api/measurement-sets/{id}/versions")).await, versions);

    // A stale If-Match: 412, nothing written.
    let res = put_csv(&app, id, Some("\"v1\""), csv.replacen("0.00688629", "0.00888629", 1)).await;
    let v = json_of(res, StatusCode::PRECONDITION_FAILED).await;
    assert_eq!(v["code"], "precondition_failed", "{v}");
    assert_eq!(app.get(&format!("/api/measurement-sets/{id}/versions")).await, versions);
    assert_eq!(app.get(&format!("/api/measurement-sets/{id}")).await["version"], 2);

    // The first version is still there as it was.
    let res = app.client.get(format!("{}{location}?version=1", app.base)).send().await.unwrap();
    assert_eq!(res.headers()[ETAG], "\"v1\"");
    let first = json_of(res, StatusCode::OK).await;
    assert_eq!(first["version"], 1);
    assert_eq!(first["measurements"], created["measurements"]);
    let res = app.client.get(format!("{}{location}?version=3", app.base)).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::NOT_FOUND);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn json_bodies_give_signed_values_magnitudes_and_components() {
    let app = TestApp::start(common::config("msets", "json", None)).await;
    let rocket = eight_rocket(&app).await;
    let nozzle = [0.012, -0.031, 0.004, 0.027, -0.018, 0.009, -0.002, 0.021];
    let magnitudes = [0.05, 0.12, 0.08, 0.02, 0.15, 0.07, 0.11, 0.04];
    let components = [[0.03, 0.04], [-0.06, 0.08], [0.01, -0.02], [0.05, 0.0], [-0.02, -0.03], [0.04, 0.01]];
    let body = json!({"name": "bench", "rocket_id": rocket, "measurements": {
        "nozzle": nozzle,
        "warhead": {"magnitudes": magnitudes},
        "propellant": {"components": components, "subgroups": [1, 1, 2, 2, "c", "c"], "times": ["t1", "t2", "t3", "t4", "t5", "t6"]},
    }});
    let res = app.client.post(format!("{}/api/measurement-sets", app.base)).json(&body).send().await.unwrap();
    assert_eq!(res.headers()[ETAG], "\"v1\"");
    let created = json_of(res, StatusCode::CREATED).await;
    let id = created["id"].as_i64().unwrap();
    let got = app.get(&format!("/api/measurement-sets/{id}")).await;
    assert_eq!(got["measurements"], created["measurements"]);
    let m = &got["measurements"];
    assert_eq!(m.as_object().unwrap().len(), 3, "{m}");
    assert_eq!(m["nozzle"], json!({"form": "signed", "values": nozzle}));
    assert_eq!(m["warhead"], json!({"form": "magnitude", "values": magnitudes}));
    let xs: Vec<f64> = components.iter().map(|c| c[0]).collect();
    let ys: Vec<f64> = components.iter().map(|c| c[1]).collect();
    assert_eq!(m["propellant"]["form"], "components");
    assert_eq!(m["propellant"]["values"], json!(xs));
    assert_eq!(m["propellant"]["y"], json!(ys));
    assert_eq!(m["propellant"]["subgroups"], json!(["1", "1", "2", "2", "c", "c"]));
    assert_eq!(m["propellant"]["times"], json!(["t1", "t2", "t3", "t4", "t5", "t6"]));

    let report = got["capability"]["characteristics"].as_array().unwrap();
    let n = |name: &str| report.iter().find(|c| c["characteristic"] == name).map(|c| c["figures"]["n"].clone());
    assert_eq!((n("nozzle"), n("warhead"), n("propellant")), (Some(json!(8)), Some(json!(8)), Some(json!(6))), "{}", got["capability"]);
    let form = |name: &str| report.iter().find(|c| c["characteristic"] == name).map(|c| c["form"].clone());
    assert_eq!(form("propellant"), Some(json!("components")));

    // Read back as CSV and posted again: the same set (the y components and subgroups kept).
    let res = app.client.get(format!("{}/api/measurement-sets/{id}", app.base)).header(ACCEPT, "text/csv").send().await.unwrap();
    let long = res.text().await.unwrap();
    let again = json_of(post_csv(&app, &format!("?name=again&rocket_id={rocket}"), long.clone()).await, StatusCode::CREATED).await;
    assert_eq!(again["measurements"], created["measurements"], "{long}");

    // A PUT as JSON: version 2 with the new data only.
    let put = json!({"measurements": {"nozzle": {"values": [0.01, 0.02, 0.03, 0.04], "subgroups": ["a", "a", "b", "b"]}}});
    let res = app.client.put(format!("{}/api/measurement-sets/{id}", app.base)).json(&put).send().await.unwrap();
    let v2 = json_of(res, StatusCode::OK).await;
    assert_eq!(v2["version"], 2);
    assert_eq!(v2["measurements"].as_object().unwrap().len(), 1);
    assert_eq!(v2["capability"]["characteristics"][0]["figures"]["n"], 4);
}

/// Characteristics and the values read for them.
type Columns = &'static [(&'static str, &'static [f64])];

/// Accepted as written by spreadsheets: a byte-order mark, the European export (`;` and decimal
/// commas), Windows line ends, `%` for percent.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn spreadsheet_exports_are_read() {
    let app = TestApp::start(common::config("msets", "exports", None)).await;
    let rocket = eight_rocket(&app).await;
    let cases: [(&str, &str, Columns); 5] = [
        ("a BOM", "\u{feff}characteristic,value\nnozzle,0.01\nnozzle,-0.02\n", &[("nozzle", &[0.01, -0.02])]),
        (
            "a BOM, semicolons and decimal commas",
            "\u{feff}characteristic;value\nnozzle;0,01\nnozzle;-0,02\n",
            &[("nozzle", &[0.01, -0.02])],
        ),
        (
            "a wide semicolon file with units and decimal commas",
            "\u{feff}part;nozzle [deg];warhead_mass [kg]\n1;0,01;0,125\n2;-0,02;-0,5\n3;0,005;1\n",
            &[("nozzle", &[0.01, -0.02, 0.005]), ("warhead_mass", &[0.125, -0.5, 1.0])],
        ),
        ("Windows line ends", "characteristic,value,unit\r\nimpulse,0.5,%\r\nimpulse,-0.25,percent\r\n", &[("impulse", &[0.5, -0.25])]),
        ("a blank line at the end", "fin_cant\n0.01\n0.02\n\n\n", &[("fin_cant", &[0.01, 0.02])]),
    ];
    for (i, (what, csv, expected)) in cases.into_iter().enumerate() {
        let created = json_of(post_csv(&app, &format!("?name=export{i}&rocket_id={rocket}"), csv).await, StatusCode::CREATED).await;
        let m = &created["measurements"];
        assert_eq!(m.as_object().unwrap().len(), expected.len(), "{what}: {m}");
        for (name, values) in expected {
            assert_eq!(m[name]["values"], json!(values), "{what}: {m}");
        }
    }
}

/// A request of the table below.
enum Send {
    /// POST a CSV body with this query (`?name=…&rocket_id=…`).
    PostCsv { query: String, csv: String },
    /// POST this JSON body (as text: a name given twice cannot be a `Value`).
    PostJson(String),
    /// PUT a CSV body to the set.
    PutCsv(String),
    /// PUT this JSON body to the set.
    PutJson(String),
    /// Only the head of a request declaring a body of this many bytes (over the limit, answered
    /// before the body is read: a client still sending it would race the early answer).
    Head { method: &'static str, content_type: &'static str, length: usize },
}

/// What a refusal must say: the status, the problem's `field` (`None`: it has none), and a piece
/// of its `detail`.
struct Refusal {
    status: StatusCode,
    field: Option<String>,
    says: &'static str,
}

fn invalid(field: &str, says: &'static str) -> Refusal {
    Refusal { status: StatusCode::UNPROCESSABLE_ENTITY, field: Some(field.to_string()), says }
}

/// Sends `send` (for a PUT, to set `set`) and checks that it is refused as `expect` says, and
/// that nothing was stored: the list of sets and `set`'s versions are as before. What is wrong,
/// if anything (the caller reports every case's at once).
async fn refused(app: &TestApp, set: i64, what: &str, send: Send, expect: Refusal) -> Result<(), String> {
    let before = (app.get("/api/measurement-sets").await, app.get(&format!("/api/measurement-sets/{set}/versions")).await);
    let sets = format!("{}/api/measurement-sets", app.base);
    let one = format!("{sets}/{set}");
    let (status, v) = match send {
        Send::Head { method, content_type, length } => raw_head(app, method, &set, content_type, length).await,
        send => {
            let req = match send {
                Send::PostCsv { query, csv } => app.client.post(format!("{sets}{query}")).header(CONTENT_TYPE, "text/csv").body(csv),
                Send::PostJson(body) => app.client.post(&sets).header(CONTENT_TYPE, "application/json").body(body),
                Send::PutCsv(csv) => app.client.put(&one).header(CONTENT_TYPE, "text/csv").body(csv),
                Send::PutJson(body) => app.client.put(&one).header(CONTENT_TYPE, "application/json").body(body),
                Send::Head { .. } => unreachable!(),
            };
            let res = req.send().await.map_err(|e| format!("{what}: {e}"))?;
            let status = res.status();
            (status, res.json::<Value>().await.unwrap_or(Value::Null))
        }
    };
    let mut wrong = Vec::new();
    if status != expect.status || v["status"] != expect.status.as_u16() {
        wrong.push(format!("status {status}, not {}", expect.status));
    }
    if v["field"].as_str() != expect.field.as_deref() {
        wrong.push(format!("field {}, not {:?}", v["field"], expect.field));
    }
    let detail = v["detail"].as_str().unwrap_or_default();
    if !detail.contains(expect.says) {
        wrong.push(format!("{:?} not in the detail", expect.says));
    }
    if let Some(field) = expect.field.as_ref().filter(|_| expect.status == StatusCode::UNPROCESSABLE_ENTITY)
        && !detail.starts_with(&format!("{field}: "))
    {
        wrong.push("the detail does not start with the field".into());
    }
    let after = (app.get("/api/measurement-sets").await, app.get(&format!("/api/measurement-sets/{set}/versions")).await);
    if after != before {
        wrong.push("something was stored".into());
    }
    // The answer, cut short: a stored set's report runs to pages.
    let shown: String = v.to_string().chars().take(600).collect();
    if wrong.is_empty() { Ok(()) } else { Err(format!("{what}: {}: {shown}", wrong.join("; "))) }
}

/// The head alone of a `method` to the sets (a POST) or to set `set` (a PUT) declaring `length`
/// bytes; its status and body.
async fn raw_head(app: &TestApp, method: &str, set: &i64, content_type: &str, length: usize) -> (StatusCode, Value) {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let path = if method == "PUT" { format!("/api/measurement-sets/{set}") } else { "/api/measurement-sets?name=big&rocket_id=1".into() };
    let mut s = tokio::net::TcpStream::connect(app.base.trim_start_matches("http://")).await.unwrap();
    let head = format!(
        "{method} {path} HTTP/1.1\r\nhost: x\r\ncontent-type: {content_type}\r\ncontent-length: {length}\r\nconnection: close\r\n\r\n"
    );
    s.write_all(head.as_bytes()).await.unwrap();
    let mut out = String::new();
    let _ = s.read_to_string(&mut out).await;
    let status = out.split(' ').nth(1).and_then(|c| c.parse::<u16>().ok()).unwrap_or_else(|| panic!("an answer: {out:?}"));
    let body = out.split_once("\r\n\r\n").map_or("", |(_, b)| b);
    (StatusCode::from_u16(status).unwrap(), serde_json::from_str(body).unwrap_or(Value::Null))
}

/// A valid long CSV of exactly one byte more than the body limit (padded with blank lines, which
/// are skipped), so that its size is the only thing wrong with it, and the server has read all of
/// it when it finds it too large.
fn over_the_limit() -> String {
    let limit = tolplan::service::BODY_LIMIT_BYTES;
    let mut csv = String::from("characteristic,value\n");
    let mut i = 0u64;
    while csv.len() + 20 < limit {
        csv += &format!("nozzle,0.0{:05}\n", i % 100_000);
        i += 1;
    }
    while csv.len() <= limit {
        csv.push('\n');
    }
    assert_eq!(csv.len(), limit + 1);
    csv
}

/// Bad `measurements` in a JSON body, the same as a POST and as a PUT: (what, measurements,
/// status, field, a piece of the detail).
const BAD_JSON: &[(&str, &str, u16, Option<&str>, &str)] = &[
    ("a non-number", r#"{"nozzle": [0.01, "abc"]}"#, 400, Some("measurements.nozzle"), "an array of numbers"),
    ("a number out of range", r#"{"nozzle": [0.01, 1e999]}"#, 400, Some("measurements.nozzle[1]"), "out of range"),
    (
        "an unknown characteristic",
        r#"{"nozzle": [0.01, 0.02], "fins": [0.01, 0.02]}"#,
        422,
        Some("measurements.fins"),
        "\"fins\" is not a characteristic",
    ),
    ("fewer than 2 values", r#"{"nozzle": [0.01]}"#, 422, Some("measurements.nozzle"), "at least 2"),
    ("all values equal", r#"{"nozzle": {"values": [0.02, 0.02, 0.02]}}"#, 422, Some("measurements.nozzle"), "the spread is 0"),
    (
        "a subgroup of 1 among larger ones",
        r#"{"nozzle": {"values": [0.01, 0.02, 0.03], "subgroups": [1, 1, 2]}}"#,
        422,
        Some("measurements.nozzle[2]"),
        "subgroup \"2\"",
    ),
    (
        "fewer subgroups than values",
        r#"{"nozzle": {"values": [0.01, 0.02, 0.03], "subgroups": [1, 1]}}"#,
        422,
        Some("measurements.nozzle"),
        "2 subgroups",
    ),
    ("a name given twice", r#"{"nozzle": [0.01, 0.02], "nozzle": [0.1, 0.2]}"#, 422, Some("measurements.nozzle"), "given twice"),
    (
        "both values and magnitudes",
        r#"{"nozzle": {"values": [0.01, 0.02], "magnitudes": [0.1, 0.2]}}"#,
        422,
        Some("measurements.nozzle"),
        "exactly one of values, magnitudes and components",
    ),
    (
        "a misspelt series field",
        r#"{"nozzle": {"valeus": [0.01, 0.02]}}"#,
        400,
        Some("measurements.nozzle"),
        "one of values, magnitudes or components",
    ),
    ("a magnitude below 0", r#"{"warhead": {"magnitudes": [0.01, -0.02]}}"#, 422, Some("measurements.warhead[1]"), "≥ 0"),
    (
        "a magnitude of a scalar characteristic",
        r#"{"impulse": {"magnitudes": [0.1, 0.2]}}"#,
        422,
        Some("measurements.impulse"),
        "only tilts and offsets",
    ),
    ("no characteristic", r#"{}"#, 422, Some("measurements"), "at least one"),
];

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_bad_input_is_refused_naming_its_place_and_nothing_is_stored() {
    let app = TestApp::start(common::config("msets", "refusals", None)).await;
    let rocket = eight_rocket(&app).await;
    // A set to PUT to (and to see that its versions stay as they are).
    let set = json_of(post_csv(&app, &format!("?name=kept&rocket_id={rocket}"), "nozzle\n0.01\n0.02\n").await, StatusCode::CREATED).await;
    let set = set["id"].as_i64().unwrap();
    let query = format!("?name=bad&rocket_id={rocket}");
    let mut wrong = Vec::new();
    for &(what, csv, field, says) in common::bad_measurements::BAD_CSV {
        let post = Send::PostCsv { query: query.clone(), csv: csv.to_string() };
        wrong.extend(refused(&app, set, &format!("POST {what}"), post, invalid(field, says)).await.err());
        wrong.extend(refused(&app, set, &format!("PUT {what}"), Send::PutCsv(csv.to_string()), invalid(field, says)).await.err());
    }
    for &(what, measurements, status, field, says) in BAD_JSON {
        let refusal = || Refusal { status: StatusCode::from_u16(status).unwrap(), field: field.map(str::to_string), says };
        let post = Send::PostJson(format!(r#"{{"name": "bad", "rocket_id": {rocket}, "measurements": {measurements}}}"#));
        wrong.extend(refused(&app, set, &format!("POST JSON {what}"), post, refusal()).await.err());
        let put = Send::PutJson(format!(r#"{{"measurements": {measurements}}}"#));
        wrong.extend(refused(&app, set, &format!("PUT JSON {what}"), put, refusal()).await.err());
    }

    // The request around the data.
    let csv = || "nozzle\n0.01\n0.02\n".to_string();
    let good = r#"{"nozzle": [0.01, 0.02]}"#;
    let bad_request = |field: Option<&str>, says| Refusal { status: StatusCode::BAD_REQUEST, field: field.map(str::to_string), says };
    let too_large = || Refusal { status: StatusCode::PAYLOAD_TOO_LARGE, field: None, says: "over the limit" };
    let cases: Vec<(&str, Send, Refusal)> = vec![
        ("CSV without a name", Send::PostCsv { query: format!("?rocket_id={rocket}"), csv: csv() }, invalid("name", "?name=")),
        ("CSV without a rocket_id", Send::PostCsv { query: "?name=bad".into(), csv: csv() }, invalid("rocket_id", "rocket_id=")),
        ("CSV without a query", Send::PostCsv { query: String::new(), csv: csv() }, invalid("name", "?name=")),
        (
            "CSV with an empty name",
            Send::PostCsv { query: format!("?name=%20&rocket_id={rocket}"), csv: csv() },
            invalid("name", "must not be empty"),
        ),
        (
            "CSV for an unknown rocket_id",
            Send::PostCsv { query: "?name=bad&rocket_id=987654".into(), csv: csv() },
            invalid("rocket_id", "no rocket 987654"),
        ),
        (
            "CSV with a rocket_id not a number",
            Send::PostCsv { query: "?name=bad&rocket_id=x1".into(), csv: csv() },
            bad_request(None, "rocket_id"),
        ),
        (
            "CSV with a misspelt query parameter",
            Send::PostCsv { query: format!("?nmae=bad&rocket_id={rocket}"), csv: csv() },
            bad_request(None, "nmae"),
        ),
        ("a CSV file over the body limit (POST)", Send::PostCsv { query: query.clone(), csv: over_the_limit() }, too_large()),
        ("a CSV file over the body limit (PUT)", Send::PutCsv(over_the_limit()), too_large()),
        (
            "a JSON body over the body limit (POST)",
            Send::Head { method: "POST", content_type: "application/json", length: tolplan::service::BODY_LIMIT_BYTES + 1 },
            too_large(),
        ),
        (
            "a JSON body over the body limit (PUT)",
            Send::Head { method: "PUT", content_type: "application/json", length: tolplan::service::BODY_LIMIT_BYTES + 1 },
            too_large(),
        ),
        (
            "JSON for an unknown rocket_id",
            Send::PostJson(format!(r#"{{"name": "bad", "rocket_id": 987654, "measurements": {good}}}"#)),
            invalid("rocket_id", "no rocket 987654"),
        ),
        (
            "JSON without a rocket_id",
            Send::PostJson(format!(r#"{{"name": "bad", "measurements": {good}}}"#)),
            bad_request(None, "rocket_id"),
        ),
        (
            "JSON with a misspelt field (POST)",
            Send::PostJson(format!(r#"{{"name": "bad", "rocket_id": {rocket}, "measurement": {good}}}"#)),
            bad_request(Some("measurement"), "unknown field `measurement`"),
        ),
        (
            "JSON with a misspelt field (PUT)",
            Send::PutJson(format!(r#"{{"measurement": {good}}}"#)),
            bad_request(Some("measurement"), "unknown field `measurement`"),
        ),
        (
            "JSON with an empty name",
            Send::PostJson(format!(r#"{{"name": " ", "rocket_id": {rocket}, "measurements": {good}}}"#)),
            invalid("name", "must not be empty"),
        ),
    ];
    for (what, send, expect) in cases {
        wrong.extend(refused(&app, set, what, send, expect).await.err());
    }
    assert!(wrong.is_empty(), "{} of the bad inputs were not refused as they should be:\n{}", wrong.len(), wrong.join("\n"));

    // Still only the one set, at version 1 (and the server answers the same data as before).
    let list = app.get("/api/measurement-sets").await;
    assert_eq!(list["measurement_sets"].as_array().unwrap().len(), 1, "{list}");
    let kept = app.get(&format!("/api/measurement-sets/{set}")).await;
    assert_eq!((kept["version"].as_i64(), kept["measurements"]["nozzle"]["values"].clone()), (Some(1), json!([0.01, 0.02])));
}

/// A field given twice at the top of a JSON body (not a characteristic in `measurements`, which the
/// table above has) is refused naming it, not read as its last value; nothing is stored.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_top_level_field_given_twice_is_refused_naming_it() {
    let app = TestApp::start(common::config("msets", "twice", None)).await;
    let rocket = eight_rocket(&app).await;
    let set = json_of(post_csv(&app, &format!("?name=kept&rocket_id={rocket}"), "nozzle\n0.01\n0.02\n").await, StatusCode::CREATED).await;
    let set = set["id"].as_i64().unwrap();
    let good = r#"{"nozzle": [0.01, 0.02]}"#;
    let body = format!(r#"{{"name": "a", "name": "b", "rocket_id": {rocket}, "measurements": {good}}}"#);
    // Whatever the status, the name must be refused (not the last one silently kept), and nothing stored.
    let before = app.get("/api/measurement-sets").await;
    let res = app
        .client
        .post(format!("{}/api/measurement-sets", app.base))
        .header(CONTENT_TYPE, "application/json")
        .body(body)
        .send()
        .await
        .unwrap();
    let status = res.status();
    let v: Value = res.json().await.unwrap();
    assert!(status.is_client_error(), "{status}: {v}");
    assert!(v["detail"].as_str().unwrap().contains("name"), "{v}");
    assert_eq!(app.get("/api/measurement-sets").await, before);
    let put = format!(r#"{{"measurements": {good}, "measurements": {{"nozzle": [0.5, 0.6]}}}}"#);
    let res = app
        .client
        .put(format!("{}/api/measurement-sets/{set}", app.base))
        .header(CONTENT_TYPE, "application/json")
        .body(put)
        .send()
        .await
        .unwrap();
    let status = res.status();
    let v: Value = res.json().await.unwrap();
    assert!(status.is_client_error(), "{status}: {v}");
    assert!(v["detail"].as_str().unwrap().contains("measurements"), "{v}");
    assert_eq!(app.get(&format!("/api/measurement-sets/{set}/versions")).await["versions"].as_array().unwrap().len(), 1);
}

/// A characteristic's column given twice in a wide file is refused, as a column name given twice
/// is (`nozzle,nozzle` is: `row 1, column 2`), whatever units the two headers carry.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_characteristic_given_twice_in_a_wide_header_is_refused() {
    let app = TestApp::start(common::config("msets", "twice_header", None)).await;
    let rocket = eight_rocket(&app).await;
    let set = json_of(post_csv(&app, &format!("?name=kept&rocket_id={rocket}"), "nozzle\n0.01\n0.02\n").await, StatusCode::CREATED).await;
    let set = set["id"].as_i64().unwrap();
    let mut wrong = Vec::new();
    for (what, csv) in [
        ("plain twice (refused today)", "nozzle,nozzle\n0.01,0.5\n0.02,0.6\n"),
        ("with and without a unit", "nozzle [deg],nozzle\n0.01,0.5\n0.02,0.6\n"),
        ("with the unit in two cases", "nozzle [deg],nozzle [DEG]\n0.01,0.5\n0.02,0.6\n"),
        ("magnitudes with and without a unit", "nozzle:magnitude,nozzle:magnitude [deg]\n0.01,0.5\n0.02,0.6\n"),
    ] {
        let post = Send::PostCsv { query: format!("?name=bad&rocket_id={rocket}"), csv: csv.to_string() };
        wrong.extend(refused(&app, set, &format!("POST {what}"), post, invalid("row 1, column 2", "given twice")).await.err());
        wrong.extend(
            refused(&app, set, &format!("PUT {what}"), Send::PutCsv(csv.to_string()), invalid("row 1, column 2", "given twice"))
                .await
                .err(),
        );
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// A set the capability report cannot compute is refused where it enters, as a set of equal values
/// is (report.rs: "a stored set was checked where it entered, so [not_computed] stays empty unless
/// the design changed under it").
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_set_whose_capability_cannot_be_computed_is_refused() {
    let app = TestApp::start(common::config("msets", "not_computed", None)).await;
    let rocket = eight_rocket(&app).await;
    let set = json_of(post_csv(&app, &format!("?name=kept&rocket_id={rocket}"), "nozzle\n0.01\n0.02\n").await, StatusCode::CREATED).await;
    let set = set["id"].as_i64().unwrap();
    let mut wrong = Vec::new();
    for (what, csv) in [
        ("values equal within every subgroup", "subgroup,nozzle\na,0.01\na,0.01\nb,0.02\nb,0.02\n"),
        ("values whose sum overflows", "nozzle\n1e308\n-1e308\n"),
        ("a spread below the smallest normal number", "nozzle\n0\n5e-324\n"),
    ] {
        let post = Send::PostCsv { query: format!("?name=bad&rocket_id={rocket}"), csv: csv.to_string() };
        wrong.extend(refused(&app, set, &format!("POST {what}"), post, invalid("column nozzle", "nozzle")).await.err());
        wrong.extend(
            refused(&app, set, &format!("PUT {what}"), Send::PutCsv(csv.to_string()), invalid("column nozzle", "nozzle")).await.err(),
        );
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
