//! `tolplan import-motor`: a thrust curve put into a design from the command line, the design
//! written where asked and flown by `trajectory`, the summary as text and JSON, and each bad input
//! refused with its flag, file and line.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tolplan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tolplan")).args(args).output().expect("the binary runs")
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tolplan-import-motor-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn eng_path() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/tp122.eng").to_string()
}

/// The reference design (`tolplan design`) in `dir`, and its path.
fn reference_file(dir: &Path) -> String {
    let out = tolplan(&["design"]);
    assert!(out.status.success());
    let path = dir.join("reference.json");
    std::fs::write(&path, &out.stdout).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn the_curve_goes_into_the_design_written_and_flown() {
    let d = dir("written");
    let design = reference_file(&d);
    let out_path = d.join("tp122.json");
    let out = tolplan(&["import-motor", "--design", &design, "--eng", &eng_path(), "--out", out_path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary = String::from_utf8_lossy(&out.stdout);
    for words in [
        "TP122",
        "burn time",
        "1.900 s",
        "total impulse",
        "maximum thrust",
        "26000.0 N",
        "20.500 kg in the file",
        "+0.00 %",
        "wrote the design",
    ] {
        assert!(summary.contains(words), "{words:?} missing from:\n{summary}");
    }
    let written: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out_path).unwrap()).unwrap();
    assert_eq!(written["motor"]["burn_time_s"], 1.9);

    // --json: the import's figures beside the motor written; the same motor as in the file.
    let out = tolplan(&["import-motor", "--design", &design, "--eng", &eng_path(), "--out", out_path.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["motor"], written["motor"]);
    let isp = v["motor"]["specific_impulse_m_s"].as_f64().unwrap();
    assert!((isp * v["propellant"]["design_kg"].as_f64().unwrap() / v["total_impulse_n_s"].as_f64().unwrap() - 1.0).abs() < 1e-12, "{v}");
    assert_eq!(v["profile"]["time_fraction"][0], 0.0);

    // Without --out the design goes to stdout (and the summary to stderr): it parses and flies.
    let out = tolplan(&["import-motor", "--design", &design, "--eng", &eng_path()]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("total impulse"));
    let piped: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(piped, written);
    let flown = tolplan(&["trajectory", "--design", out_path.to_str().unwrap(), "--range-m", "13700", "--json"]);
    assert!(flown.status.success(), "{}", String::from_utf8_lossy(&flown.stderr));
    let t: serde_json::Value = serde_json::from_slice(&flown.stdout).unwrap();
    assert!((t["range_m"].as_f64().unwrap() - 13_700.0).abs() < 0.01, "{t}");

    // A CSV of the same points makes the same design; it states no propellant mass.
    let text = std::fs::read_to_string(eng_path()).unwrap();
    let rows: Vec<String> =
        text.lines().filter(|l| !l.starts_with(';')).skip(1).map(|l| l.split_whitespace().collect::<Vec<_>>().join(",")).collect();
    let csv = d.join("tp122.csv");
    std::fs::write(&csv, format!("time_s,thrust_n\n{}\n", rows.join("\n"))).unwrap();
    let out = tolplan(&["import-motor", "--design", &design, "--thrust-csv", csv.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("the file states none"));
    assert_eq!(serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap(), written);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_inputs_are_refused_with_the_flag_the_file_and_the_line() {
    let d = dir("refused");
    let design = reference_file(&d);
    let text = std::fs::read_to_string(eng_path()).unwrap();
    let line = text.lines().position(|l| l == "0.500 23000").unwrap() + 1;
    let bad = d.join("bad.eng");
    std::fs::write(&bad, text.replacen("0.500 23000", "0.250 23000", 1)).unwrap();
    let heavy = d.join("heavy.eng");
    std::fs::write(&heavy, text.replacen("TP122 122 1700 0 20.5 46.2", "TP122 122 1700 0 22.0 46.2", 1)).unwrap();
    let bad_path = bad.to_str().unwrap();
    let cases: Vec<(Vec<&str>, String)> = vec![
        (
            vec!["--design", &design, "--eng", bad_path],
            format!("--eng {bad_path}, line {line}, time_s: must be greater than the time before"),
        ),
        (
            vec!["--design", &design, "--eng", heavy.to_str().unwrap()],
            "propellant_mass_kg: the file's 22 kg of propellant is +7.3 % off".into(),
        ),
        (vec!["--design", &design, "--eng", "/nonexistent/m.eng"], "cannot read /nonexistent/m.eng".into()),
    ];
    for (args, expected) in cases {
        let out = tolplan(&[&["import-motor"], &args[..]].concat());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains(&expected), "{args:?}: expected {expected:?} in {stderr}");
        assert!(out.stdout.is_empty(), "{args:?}: nothing written on a refusal");
    }
    // Both curves, or none: clap's own refusal (exit 2).
    let out = tolplan(&["import-motor", "--design", &design, "--eng", &eng_path(), "--thrust-csv", &eng_path()]);
    assert_eq!(out.status.code(), Some(2));
    let out = tolplan(&["import-motor", "--design", &design]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&d).ok();
}
