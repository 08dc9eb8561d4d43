//! `tolplan calibrate --firing-table`: a design fitted to a firing table the test makes with
//! `tolplan firing-table` from a design of known values, printed and as JSON, the calibrated design
//! written with `--out`; and a table with one elevation refused on stderr with a non-zero exit.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tolplan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tolplan")).args(args).output().expect("the binary runs")
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tolplan-calibrate-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The reference design with its form factor × 1.07 and its specific impulse × 0.96, written to
/// `dir`; its two values.
fn known_design(dir: &Path) -> (PathBuf, [f64; 2]) {
    let out = tolplan(&["design"]);
    assert!(out.status.success());
    let mut d: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let i = d["aerodynamics"]["drag_form_factor"].as_f64().unwrap() * 1.07;
    let isp = d["motor"]["specific_impulse_m_s"].as_f64().unwrap() * 0.96;
    d["aerodynamics"]["drag_form_factor"] = i.into();
    d["motor"]["specific_impulse_m_s"] = isp.into();
    let path = dir.join("known.json");
    std::fs::write(&path, d.to_string()).unwrap();
    (path, [i, isp])
}

/// `tolplan firing-table` of `design` at 10–50°, ranges and times of flight kept.
fn table_of(design: &Path, dir: &Path) -> PathBuf {
    let out = tolplan(&["firing-table", "--design", design.to_str().unwrap(), "--elevations-deg", "10,20,30,40,50"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().next(), Some("elevation_deg,range_m,time_of_flight_s,burnout_speed_m_s"));
    assert_eq!(text.lines().count(), 6, "{text}");
    let kept: String = text.lines().map(|l| l.rsplit_once(',').unwrap().0.to_string() + "\n").collect();
    let path = dir.join("table.csv");
    std::fs::write(&path, kept).unwrap();
    path
}

#[test]
fn calibrate_fits_a_design_to_a_firing_table_and_writes_it() {
    let d = dir("fit");
    let (design, truth) = known_design(&d);
    let table = table_of(&design, &d);
    let out_design = d.join("calibrated.json");
    let out = tolplan(&["calibrate", "--firing-table", table.to_str().unwrap(), "--out", out_design.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for text in
        ["aerodynamics.drag_form_factor", "motor.specific_impulse_m_s", "95 % interval", "row 6", "time_of_flight_s", "spin: not fitted"]
    {
        assert!(stdout.contains(text), "no {text:?} in:\n{stdout}");
    }
    // The written design is the reference, named as calibrated, with the table's values.
    let written: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out_design).unwrap()).unwrap();
    assert!(written["name"].as_str().unwrap().ends_with(" (calibrated)"), "{}", written["name"]);
    let got = [written["aerodynamics"]["drag_form_factor"].as_f64().unwrap(), written["motor"]["specific_impulse_m_s"].as_f64().unwrap()];
    for (g, t) in got.iter().zip(truth) {
        assert!((g / t - 1.0).abs() < 1e-6, "{got:?} against {truth:?}");
    }

    // --json: the same fit as one object, every point's residuals in it.
    let out = tolplan(&["calibrate", "--design", design.to_str().unwrap(), "--firing-table", table.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let fit: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        (fit["observations"].as_u64(), fit["degrees_of_freedom"].as_u64(), fit["converged"].as_bool()),
        (Some(10), Some(8), Some(true))
    );
    let points = fit["points"].as_array().unwrap();
    assert_eq!(points.len(), 5);
    assert_eq!(points[0]["row"], "row 2");
    for key in ["observed", "fitted", "difference"] {
        assert!(points[4]["time_of_flight_s"][key].is_f64(), "{key}: {}", points[4]);
    }
    // Started from the true values, the fit stays there.
    for (p, t) in fit["parameters"].as_array().unwrap().iter().zip(truth) {
        assert!((p["value"].as_f64().unwrap() / t - 1.0).abs() < 1e-6, "{p}");
        assert!(p["interval_95"].as_array().is_some_and(|i| i.len() == 2), "{p}");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn calibrate_refuses_a_table_with_one_elevation() {
    let d = dir("one");
    let table = d.join("one.csv");
    std::fs::write(&table, "elevation_deg,range_m\n30,16360\n30,16420\n").unwrap();
    let out = tolplan(&["calibrate", "--firing-table", table.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(out.stdout.is_empty(), "{}", String::from_utf8_lossy(&out.stdout));
    assert!(stderr.contains("firing_table") && stderr.contains("one elevation cannot separate the drag from the impulse"), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
    // A bad cell names its row and column; --json without a table is clap's error (2).
    std::fs::write(&table, "elevation_deg,range_m\n10,8000\n20,ten km\n").unwrap();
    let out = tolplan(&["calibrate", "--firing-table", table.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("row 3, range_m: must be a number"), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(tolplan(&["calibrate", "--json"]).status.code(), Some(2));
    assert_eq!(tolplan(&["firing-table", "--elevations-deg", "10,95"]).status.code(), Some(1));
    std::fs::remove_dir_all(&d).ok();
}

/// The elevations of the example table.
const EXAMPLE_ELEVATIONS: &str = "10,15,20,25,30,35,40,45,50,55,60";

/// static/examples/reference-firing-table.csv is what `tolplan firing-table --elevations-deg
/// 10,15,...,60 --rounded` prints for the (calibrated) reference design: regenerated here, the same
/// text. The reference fitted to it stays within its intervals of its own values: the rounding
/// (1 m, 0.1 s, 0.1 m/s) is all that moves it.
#[test]
fn the_example_table_is_the_references_own() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("static/examples/reference-firing-table.csv");
    let committed = std::fs::read_to_string(&path).unwrap();
    let out = tolplan(&["firing-table", "--elevations-deg", EXAMPLE_ELEVATIONS, "--rounded"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let now = String::from_utf8(out.stdout).unwrap();
    assert_eq!(committed, now, "regenerate it: tolplan firing-table --elevations-deg {EXAMPLE_ELEVATIONS} --rounded");
    let out = tolplan(&["calibrate", "--firing-table", path.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let fit: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for p in fit["parameters"].as_array().unwrap() {
        let (start, value) = (p["start"].as_f64().unwrap(), p["value"].as_f64().unwrap());
        let (lo, hi) = (p["interval_95"][0].as_f64().unwrap(), p["interval_95"][1].as_f64().unwrap());
        assert!((value / start - 1.0).abs() < 1e-3 && lo <= start && start <= hi, "{p}");
    }
}
