//! `tolplan capability` on files of measured parts: the example CSV's report as JSON and as text,
//! and every bad file refused with exit 1 and one line on stderr naming the row and column (or
//! the JSON path), writing nothing (the command has no store: stdout stays empty, and the
//! directory holds only the input).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const EIGHT: [&str; 8] = ["warhead", "warhead_chamber", "propellant", "nozzle", "fin_cant", "fin_alignment", "warhead_mass", "impulse"];

fn example(file: &str) -> String {
    format!("{}/static/examples/{file}", env!("CARGO_MANIFEST_DIR"))
}

fn capability(data: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tolplan"))
        .args(["capability", "--design", &example("eight-characteristics.json"), "--data", data.to_str().unwrap()])
        .args(extra)
        .env("RUST_LOG", "warn")
        .output()
        .expect("the binary runs")
}

/// A fresh directory of this test's own.
fn dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tolplan-capability-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

/// Writes `contents` to `file` in `dir`, runs the command on it, and checks the refusal: exit 1,
/// nothing on stdout, one line on stderr holding each of `says`, no panic, and no file written.
fn assert_refused(dir: &Path, what: &str, file: &str, contents: &[u8], says: &[&str]) {
    let path = dir.join(file);
    std::fs::write(&path, contents).unwrap();
    let before = listing(dir);
    for extra in [&[][..], &["--json"][..]] {
        let out = capability(&path, extra);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{what} {extra:?}: {stderr}");
        assert!(out.stdout.is_empty(), "{what} {extra:?}: wrote {}", String::from_utf8_lossy(&out.stdout));
        assert!(!stderr.contains("panicked"), "{what}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{what}: one line: {stderr}");
        assert!(stderr.ends_with('\n'), "{what}: {stderr:?}");
        for s in says {
            assert!(stderr.contains(s), "{what}: {s:?} not in {stderr}");
        }
        assert_eq!(listing(dir), before, "{what}: a file was written");
    }
    std::fs::remove_file(&path).unwrap();
}

/// Bad JSON files (the API's `measurements`): (what, file, pieces of the message).
const BAD_JSON: &[(&str, &str, &[&str])] = &[
    (
        "an unknown characteristic",
        r#"{"nozzle": [0.01, 0.02], "fins": [0.01, 0.02]}"#,
        &["measurements.fins: ", "\"fins\" is not a characteristic"],
    ),
    ("fewer than 2 values", r#"{"nozzle": [0.01]}"#, &["measurements.nozzle: ", "at least 2"]),
    ("all values equal", r#"{"nozzle": {"values": [0.02, 0.02, 0.02]}}"#, &["measurements.nozzle: ", "the spread is 0"]),
    (
        "a subgroup of 1 among larger ones",
        r#"{"nozzle": {"values": [0.01, 0.02, 0.03], "subgroups": [1, 1, 2]}}"#,
        &["measurements.nozzle[2]: ", "subgroup \"2\""],
    ),
    (
        "both values and magnitudes",
        r#"{"nozzle": {"values": [0.01, 0.02], "magnitudes": [0.1, 0.2]}}"#,
        &["measurements.nozzle: ", "exactly one of"],
    ),
    (
        "a name given twice",
        r#"{"nozzle": [0.01, 0.02], "nozzle": [0.1, 0.2]}"#,
        &["bad.json", "\"nozzle\" is given twice", "line 1 column"],
    ),
    ("a non-number", r#"{"nozzle": [0.01, "abc"]}"#, &["bad.json", "line 1 column"]),
    ("a number out of range", r#"{"nozzle": [0.01, 1e999]}"#, &["bad.json", "out of range", "line 1 column"]),
    ("a misspelt series field", r#"{"nozzle": {"valeus": [0.01, 0.02]}}"#, &["bad.json", "line 1 column"]),
];

#[test]
fn bad_files_are_refused_with_one_line_naming_the_place() {
    let dir = dir("bad");
    for &(what, csv, field, says) in crate::common::bad_measurements::BAD_CSV {
        assert_refused(&dir, what, "bad.csv", csv.as_bytes(), &[&format!("error: {field}: "), says]);
    }
    for &(what, json, says) in BAD_JSON {
        assert_refused(&dir, what, "bad.json", json.as_bytes(), says);
    }
    // A file over the API's body limit (valid but for its size), and one that is not UTF-8.
    let limit = tolplan::service::BODY_LIMIT_BYTES;
    let mut big = String::from("characteristic,value\n");
    while big.len() <= limit {
        big += "nozzle,0.012345\n";
    }
    assert_refused(&dir, "a file over the body limit", "big.csv", big.as_bytes(), &["big.csv", "over the limit"]);
    assert_refused(&dir, "a file not UTF-8", "latin1.csv", b"nozzle [\xb0]\n0.01\n0.02\n", &["latin1.csv", "UTF-8"]);
    std::fs::remove_dir_all(&dir).ok();
}

/// The report in `--json`'s output: the document itself, or its `capability` (when the output
/// also carries a prediction).
fn report_of(v: &serde_json::Value) -> &serde_json::Value {
    v.get("capability").unwrap_or(v)
}

/// A document cut short for a message.
fn short(v: &serde_json::Value) -> String {
    v.to_string().chars().take(600).collect()
}

#[test]
fn the_example_csv_gives_a_report_of_the_eight_characteristics() {
    let data = PathBuf::from(example("eight-characteristics-measurements.csv"));
    let out = capability(&data, &["--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let report = report_of(&v)["characteristics"].as_array().unwrap_or_else(|| panic!("no characteristics in {}", short(&v)));
    assert_eq!(report.len(), 8);
    let mut names: Vec<&str> = report.iter().map(|c| c["characteristic"].as_str().unwrap()).collect();
    names.sort_unstable();
    let mut expected = EIGHT.to_vec();
    expected.sort_unstable();
    assert_eq!(names, expected);
    for c in report {
        assert_eq!(c["figures"]["n"], 50, "{}", c["characteristic"]);
        assert!(c["figures"]["cpk"]["value"].is_f64(), "{}", c["figures"]);
    }

    // As text: a paragraph per characteristic, headed by its name and 50 parts.
    let out = capability(&data, &[]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("capability of 8 measured characteristic(s)"), "{text}");
    for name in EIGHT {
        let head = text.lines().find(|l| l.starts_with(&format!("{name} ("))).unwrap_or_else(|| panic!("no {name} in {text}"));
        assert!(head.ends_with(": n 50"), "{head}");
    }
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));

    // The European export of a part of it reads too.
    let dir = dir("good");
    let path = dir.join("semicolons.csv");
    std::fs::write(&path, "\u{feff}part;nozzle [deg];warhead_mass [kg]\n1;0,01;0,125\n2;-0,02;-0,5\n3;0,005;1\n").unwrap();
    let out = capability(&path, &["--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let values = |name: &str| {
        report_of(&v)["characteristics"].as_array().unwrap().iter().find(|c| c["characteristic"] == name).map(|c| c["values"].clone())
    };
    assert_eq!(values("nozzle"), Some(serde_json::json!([0.01, -0.02, 0.005])), "{}", short(&v));
    assert_eq!(values("warhead_mass"), Some(serde_json::json!([0.125, -0.5, 1.0])), "{}", short(&v));
    std::fs::remove_dir_all(&dir).ok();
}

/// A characteristic's column given twice in a wide file is refused (as `nozzle,nozzle` is), whatever
/// units the two headers carry.
#[test]
fn a_characteristic_given_twice_in_a_wide_header_is_refused() {
    let dir = dir("twice");
    for (what, csv) in [
        ("plain twice (refused today)", "nozzle,nozzle\n0.01,0.5\n0.02,0.6\n"),
        ("with and without a unit", "nozzle [deg],nozzle\n0.01,0.5\n0.02,0.6\n"),
        ("with the unit in two cases", "nozzle [deg],nozzle [DEG]\n0.01,0.5\n0.02,0.6\n"),
    ] {
        assert_refused(&dir, what, "twice.csv", csv.as_bytes(), &["error: row 1, column 2: ", "given twice"]);
    }
    std::fs::remove_dir_all(&dir).ok();
}
