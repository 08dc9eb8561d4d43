//! The `tolplan` binary: the trajectory command's JSON and CSV, and clear errors for bad input.

use std::process::Command;

fn tolplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tolplan")).args(args).output().expect("the binary runs")
}

#[test]
fn trajectory_json_has_the_documented_fields() {
    let out = tolplan(&["trajectory", "--range-m", "13700", "--max-range", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["qe_deg", "flight_time_s", "apex_m", "max_speed_m_s", "impact_speed_m_s", "range_m", "drift_m", "max_range_m"] {
        assert!(v[key].is_f64(), "missing {key} in {v}");
    }
    assert!((v["range_m"].as_f64().unwrap() - 13_700.0).abs() < 0.01);
    assert!((v["max_range_m"].as_f64().unwrap() / 20_400.0 - 1.0).abs() < 0.01);
}

#[test]
fn trajectory_at_a_given_elevation_writes_the_time_history() {
    let dir = std::env::temp_dir().join(format!("tolplan-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("history.csv");
    let out = tolplan(&["trajectory", "--qe-deg", "20", "--json", "--csv", csv.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["qe_deg"].as_f64().unwrap() - 20.0).abs() < 1e-12);
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    for col in [
        "time_s",
        "range_m",
        "drift_m",
        "altitude_m",
        "u_m_s",
        "v_m_s",
        "w_m_s",
        "alpha_deg",
        "beta_deg",
        "p_rad_s",
        "q_rad_s",
        "r_rad_s",
        "mass_kg",
        "thrust_n",
        "mach",
    ] {
        assert!(header.split(',').any(|c| c == col), "missing column {col}: {header}");
    }
    // A row every 0.01 s (and at each step) over a flight of about 35 s.
    let times: Vec<f64> = text.lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert!(times.len() > 3400, "{} rows", times.len());
    assert!(times.windows(2).all(|w| w[1] > w[0] && w[1] - w[0] <= 0.01 + 1e-12), "rows out of order or further apart than 0.01 s");
    std::fs::remove_dir_all(&dir).ok();
}

fn assert_refused(args: &[&str], expected: &str) {
    let out = tolplan(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} was accepted");
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    assert!(stderr.contains(expected), "{args:?}: expected {expected:?} in {stderr}");
}

#[test]
fn bad_arguments_get_a_clear_message_and_a_non_zero_exit() {
    assert_refused(&["trajectory", "--range-m", "-5"], "--range-m: must be a finite number > 0");
    assert_refused(&["trajectory", "--qe-deg", "95"], "--qe-deg: must be a finite number in (0, 85]");
    assert_refused(&["trajectory", "--qe-deg", "nan"], "--qe-deg");
    assert_refused(&["trajectory", "--range-m", "abc"], "invalid value 'abc'");
    assert_refused(&["trajectory", "--range-m", "13700", "--qe-deg", "20"], "cannot be used with");
    assert_refused(&["trajectory", "--range-m", "30000"], "beyond the maximum range");
    assert_refused(&["trajectory", "--rtol", "0"], "--rtol: must be a number in (0, 1)");
    assert_refused(&["trajectory", "--design", "/nonexistent/design.json"], "cannot read /nonexistent/design.json");
    assert_refused(&["trajectory", "--csv", "/nonexistent/dir/out.csv"], "cannot write /nonexistent/dir/out.csv");
    assert_refused(&["trajectory", "--wind-speed-m-s", "-3"], "--wind-speed-m-s");
    assert_refused(&["trajectory", "--csv-interval-s", "-1"], "--csv-interval-s: must be a finite number >= 0 (got -1)");
    assert_refused(&["frobnicate"], "unrecognized subcommand");
}

#[test]
fn a_bad_design_file_is_refused_with_the_field() {
    let dir = std::env::temp_dir().join(format!("tolplan-cli-design-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = tolplan(&["design"]);
    let mut v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    v["aerodynamics"]["mach"][1] = serde_json::json!(5.0);
    let path = dir.join("design.json");
    std::fs::write(&path, v.to_string()).unwrap();
    assert_refused(&["trajectory", "--design", path.to_str().unwrap()], "aerodynamics.mach[2]: must be strictly greater");
    std::fs::write(&path, "{\"name\": 3}").unwrap();
    assert_refused(&["trajectory", "--design", path.to_str().unwrap()], "not a valid document");
    std::fs::remove_dir_all(&dir).ok();
}

const COST_TABLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/static/examples/cost-table.json");

#[test]
fn optimize_json_has_the_documented_fields() {
    let out = tolplan(&["optimize", "--cost-table", COST_TABLE, "--target-area-m2", "60000", "--samples", "40", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for step in ["warhead", "warhead_chamber", "propellant", "nozzle"] {
        assert!(["LQ", "SQ", "HQ"].contains(&v["mix"][step].as_str().unwrap()), "{}", v["mix"]);
    }
    for key in ["cost", "area_m2", "lower_bound", "gap"] {
        assert!(v[key].is_f64(), "{key}");
    }
    assert_eq!(v["proved_optimal"], true);
    assert!(v["area_m2"].as_f64().unwrap() <= 60000.0);
    assert!(v["lower_bound"].as_f64().unwrap() <= v["cost"].as_f64().unwrap());
    assert_eq!(v["confirmation"]["state"], "done");
    assert!(v["confirmation"]["area_m2"].is_f64());
}

#[test]
fn optimize_refuses_bad_goals_and_tables() {
    let dir = std::env::temp_dir().join(format!("tolplan-cli-cost-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    assert_refused(&["optimize", "--cost-table", COST_TABLE, "--target-area-m2", "-1"], "--target-area-m2: must be a finite number > 0");
    assert_refused(&["optimize", "--cost-table", COST_TABLE, "--target-area-m2", "6e4", "--confidence", "1.5"], "--confidence");
    assert_refused(&["optimize", "--cost-table", COST_TABLE, "--target-area-m2", "6e4", "--samples", "2"], "--samples");
    assert_refused(&["optimize", "--cost-table", "/nonexistent.json", "--target-area-m2", "6e4"], "cannot read /nonexistent.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(COST_TABLE).unwrap()).unwrap();
    v["steps"][3]["levels"][1]["cost"] = serde_json::json!(-5.0);
    let path = dir.join("bad.json");
    std::fs::write(&path, v.to_string()).unwrap();
    assert_refused(
        &["optimize", "--cost-table", path.to_str().unwrap(), "--target-area-m2", "6e4"],
        "steps[3].levels[1].cost: must be a finite number >= 0",
    );
    v["steps"][3]["levels"][1]["cost"] = serde_json::json!(95.0);
    v["steps"].as_array_mut().unwrap().remove(0);
    std::fs::write(&path, v.to_string()).unwrap();
    assert_refused(
        &["optimize", "--cost-table", path.to_str().unwrap(), "--target-area-m2", "6e4"],
        "--held warhead: the cost table does not price \"warhead\"",
    );
    assert_refused(&["reoptimize", "--db", "/nonexistent/tolplan.db"], "no database at /nonexistent/tolplan.db");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_mix_with_every_error_perfect_is_evaluated() {
    // Every rocket flies the ideal trajectory: no spread, no correlation (statrs's t distribution
    // used to be asked for the p of a 0/0 correlation, and panicked).
    let mix = "warhead=none,warhead_chamber=none,propellant=none,nozzle=none";
    let out = tolplan(&["evaluate", "--mix", mix]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for samples in ["4", "5"] {
        let out = tolplan(&["evaluate", "--mix", mix, "--samples", samples, "--json"]);
        assert!(out.status.success(), "{samples}: {}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let d = &v["dispersion"];
        assert_eq!((d["range"]["sd_m"].as_f64(), d["drift"]["sd_m"].as_f64()), (Some(0.0), Some(0.0)), "{d}");
        assert_eq!((d["correlation"].as_f64(), d["correlation_p"].as_f64(), d["area_m2"].as_f64()), (Some(0.0), Some(1.0), Some(0.0)));
        assert_eq!(d["range"]["mean_m"], v["ideal"]["range_m"]);
    }
}

#[test]
fn a_target_out_of_reach_names_the_range_flag() {
    let mix = "warhead=LQ,warhead_chamber=LQ,propellant=LQ,nozzle=LQ";
    assert_refused(
        &["evaluate", "--mix", mix, "--samples", "4", "--range-m", "30000"],
        "--range-m: must be at most the rocket's maximum range",
    );
}

#[test]
fn numbers_the_flight_cannot_use_are_refused_with_the_flag() {
    let mix = |cp: &str| format!("warhead=SQ,warhead_chamber=HQ,propellant={cp},nozzle=LQ");
    assert_refused(&["evaluate", "--mix", &mix("5e-324"), "--samples", "4"], "propellant: Cp must be between 0.1 and 10");
    assert_refused(&["evaluate", "--mix", &mix("20"), "--samples", "4"], "propellant: Cp must be between 0.1 and 10");
    assert_refused(&["trajectory", "--qe-deg", "5e-324"], "--qe-deg: must be a finite number in (0, 85] and at least 0.5");
    assert_refused(&["trajectory", "--qe-deg", "0.3"], "--qe-deg");
}

#[test]
fn optimize_exits_3_when_no_mix_meets_the_target_and_says_so() {
    // 1000 m² is far below the smallest area any mix of the table reaches.
    for json in [false, true] {
        let mut args = vec!["optimize", "--cost-table", COST_TABLE, "--target-area-m2", "1000", "--samples", "40", "--no-confirm"];
        if json {
            args.push("--json");
        }
        let out = tolplan(&args);
        assert_eq!(out.status.code(), Some(3), "json {json}: {}", String::from_utf8_lossy(&out.stderr));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("no mix meets the target of 1000 m²"), "{stderr}");
        if json {
            let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            assert_eq!(v["feasible"], false, "the answer is printed before the exit");
        } else {
            assert!(String::from_utf8_lossy(&out.stdout).contains("no mix meets 1000 m²"));
        }
    }
    // Confirmed, it is one answer: the run shows the target missed, and there is nothing to correct
    // toward (before, three rounds printed "the surface is corrected" for the same mix).
    let out = tolplan(&["optimize", "--cost-table", COST_TABLE, "--target-area-m2", "1000", "--samples", "40", "--json"]);
    assert_eq!(out.status.code(), Some(3));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["rounds"], serde_json::json!([]), "no correction rounds: {}", v["rounds"]);
    assert_eq!(v["confirmation"]["verdict"]["missed_at_95"], true);
    let out = tolplan(&["optimize", "--cost-table", COST_TABLE, "--target-area-m2", "1000", "--samples", "40"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(!text.contains("corrected") && text.contains("no mix meets it"), "{text}");
    // A target that is met exits 0.
    let out = tolplan(&["optimize", "--cost-table", COST_TABLE, "--target-area-m2", "60000", "--samples", "40", "--no-confirm"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn evaluate_writes_its_impacts_as_csv() {
    let dir = std::env::temp_dir().join(format!("tolplan-cli-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("impacts.csv");
    let mix = "warhead=SQ,warhead_chamber=SQ,propellant=SQ,nozzle=LQ";
    let out = tolplan(&["evaluate", "--mix", mix, "--samples", "12", "--seed", "4", "--json", "--csv", csv.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("sample,range_m,drift_m,time_s"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 12);
    for (row, impact) in rows.iter().zip(v["impacts"].as_array().unwrap()) {
        assert_eq!(row[0], impact["sample"].as_f64().unwrap());
        // Written with Rust's shortest round-trip formatting: the same numbers as the JSON.
        assert_eq!(row[1], impact["range_m"].as_f64().unwrap());
        assert_eq!(row[2], impact["drift_m"].as_f64().unwrap());
    }
    assert_refused(&["evaluate", "--mix", mix, "--samples", "4", "--csv", "/nonexistent/dir/x.csv"], "cannot write /nonexistent/dir/x.csv");
}

#[test]
fn the_version_names_the_model_version() {
    let out = tolplan(&["--version"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.trim(), format!("tolplan {} (model {})", env!("CARGO_PKG_VERSION"), tolplan::planning::MODEL_VERSION));
}

#[test]
fn paper_writes_an_index_of_the_nine_scatters_on_one_scale() {
    let dir = std::env::temp_dir().join(format!("tolplan-cli-paper-{}", std::process::id()));
    let out = tolplan(&["paper", "--samples", "8", "--seed", "3", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let index = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    // Self-contained: nothing fetched from elsewhere.
    assert!(!index.contains("http://") && !index.contains("https://") && !index.contains("//cdn"), "{index}");
    assert!(index.contains("<table") && index.contains("grid-template-columns"));
    // The grid and the scales' shared frame, from the SVGs themselves.
    let frame = |svg: &str| {
        let head = svg.lines().next().unwrap().to_string();
        let ticks = &svg[svg.find(r#"<g class="ticks""#).unwrap()..];
        (head, ticks[..ticks.find("</g>").unwrap()].to_string())
    };
    let first = frame(&std::fs::read_to_string(dir.join("case_1.svg")).unwrap());
    for c in summary["cases"].as_array().unwrap() {
        let k = c["case"].as_u64().unwrap();
        assert!(index.contains(&format!(r#"<img src="case_{k}.svg""#)), "case {k}");
        let svg = std::fs::read_to_string(dir.join(format!("case_{k}.svg"))).unwrap();
        assert_eq!(frame(&svg), first, "case {k} on the same scale as case 1");
        // The table row: our figures beside the paper's.
        let f1 = |key: &str| format!("<td>{:.1}</td>", c[key].as_f64().unwrap());
        let row = index.lines().find(|l| l.starts_with(&format!("<tr><td>{k}</td>"))).unwrap_or_else(|| panic!("row {k}"));
        for want in [
            f1("sigma_range_m"),
            f1("sigma_drift_m"),
            format!(r#"<td class="paper">{:.1}</td>"#, c["paper_sigma_range_m"].as_f64().unwrap()),
            format!("<td>{:.0}</td>", c["area_m2"].as_f64().unwrap()),
            format!(r#"<td class="paper">{:.0}</td>"#, c["paper_area_m2"].as_f64().unwrap()),
            format!("<td>{:.3}</td>", c["area_ratio_to_case_1"].as_f64().unwrap()),
            c["label"].as_str().unwrap().to_string(),
        ] {
            assert!(row.contains(&want), "case {k}: {want} in {row}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn worker_refuses_a_bad_flag_with_one_line_naming_it() {
    for (args, flag) in [(["--workers", "0"], "--workers"), (["--threads", "0"], "--threads"), (["--lease-s", "0.5"], "--lease-s")] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_tolplan"))
            .arg("worker")
            .args(["--db", "/nonexistent-dir-for-a-worker-test/t.db"])
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(flag) && err.trim_end().lines().count() == 1, "{args:?}: {err}");
    }
}

/// A worker creates and migrates nothing: pointed at a missing database (a mistyped `--db`) or at
/// one no `serve` migrated, it exits 1 with one line saying so, and leaves no file behind; after
/// `tolplan migrate`, it starts.
#[test]
fn worker_refuses_a_missing_or_unmigrated_database() {
    let dir = std::env::temp_dir().join(format!("tolplan-cli-worker-db-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let worker = |db: &std::path::Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_tolplan")).args(["worker", "--db", db.to_str().unwrap()]).output().unwrap()
    };
    let missing = dir.join("typo.db");
    let empty = dir.join("empty.db");
    std::fs::write(&empty, b"").unwrap();
    for (db, says) in [(&missing, "no database at"), (&empty, "lacks migration 1")] {
        let out = worker(db);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{}: {err}", db.display());
        assert_eq!(err.trim_end().lines().count(), 1, "one line: {err:?}");
        assert!(err.contains(says) && err.contains("tolplan migrate"), "{err}");
    }
    assert!(!missing.exists(), "the worker made the database it was pointed at");
    assert_eq!(std::fs::metadata(&empty).unwrap().len(), 0, "the worker wrote to the empty file");
    // Migrated, the same database is taken: the worker says it works (and is stopped).
    let out = tolplan(&["migrate", "--db", missing.to_str().unwrap()]);
    assert!(out.status.success() && String::from_utf8_lossy(&out.stdout).contains("is migrated"), "{out:?}");
    let (mut child, line) = crate::common::spawn_tolplan(None, &["worker", "--db", missing.to_str().unwrap()], &[]);
    assert!(line.starts_with("working on"), "{line}");
    child.kill().unwrap();
    let _ = child.wait();
    std::fs::remove_dir_all(&dir).ok();
}

/// `serve` that cannot start says so in one line, with nothing logged before it: a database it
/// cannot make, an address another process holds.
#[test]
fn serve_that_cannot_start_says_so_in_one_line() {
    let held = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = held.local_addr().unwrap().to_string();
    let dir = std::env::temp_dir().join(format!("tolplan-cli-serve-start-{}", std::process::id()));
    let db = dir.join("t.db");
    for (args, says) in [
        (vec!["serve", "--db", "/dev/null/sub/t.db"], "cannot open the database /dev/null/sub/t.db"),
        (vec!["serve", "--db", db.to_str().unwrap(), "--bind", &addr], "cannot listen on"),
    ] {
        let out = tolplan(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: one line, got {err:?}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `paper --design` flies the nine cases on a design file (the calibration table's alternatives
/// were flown so): the reference design as `tolplan design` prints it gives the same summary, bit
/// for bit, as the built-in rocket; a design whose changed grain moves the cases gives another;
/// and one without the paper's four characteristics is refused naming `--design`.
#[test]
fn paper_flies_the_nine_cases_on_a_design_file() {
    let dir = std::env::temp_dir().join(format!("tolplan-cli-paper-design-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let design = tolplan(&["design"]);
    assert!(design.status.success());
    let reference = dir.join("reference.json");
    std::fs::write(&reference, &design.stdout).unwrap();
    let summary = |args: &[&str], out: &str| -> String {
        let out_dir = dir.join(out);
        let mut all = vec!["paper", "--samples", "8", "--seed", "3", "--out", out_dir.to_str().unwrap()];
        all.extend_from_slice(args);
        let run = tolplan(&all);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        std::fs::read_to_string(out_dir.join("summary.json")).unwrap()
    };
    let built_in = summary(&[], "built-in");
    assert_eq!(summary(&["--design", reference.to_str().unwrap()], "from-file"), built_in);
    // The grain turning about its centre (the calibration table's C) changes the cases.
    let mut d: serde_json::Value = serde_json::from_slice(&design.stdout).unwrap();
    let propellant = d["characteristics"].as_array_mut().unwrap().iter_mut().find(|c| c["name"] == "propellant").unwrap();
    propellant["pivot_station_m"] = serde_json::json!(1.63);
    let centre = dir.join("centre.json");
    std::fs::write(&centre, d.to_string()).unwrap();
    assert_ne!(summary(&["--design", centre.to_str().unwrap()], "centre"), built_in);
    // Without the nozzle's characteristic there are no paper's cases to fly.
    d["characteristics"].as_array_mut().unwrap().retain(|c| c["name"] != "nozzle");
    let short = dir.join("short.json");
    std::fs::write(&short, d.to_string()).unwrap();
    let out = tolplan(&["paper", "--samples", "8", "--design", short.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--design") && err.contains("warhead, warhead_chamber, propellant, nozzle") && err.lines().count() == 1, "{err}");
}

/// `tolplan prune` on a database `serve` made: `--dry-run` reports what would go and drops
/// nothing; then it drops the impacts of the evaluation unused for longer than `--keep-days`,
/// keeps its statistics and the impacts of the recent one, and says so; `--json` reports the
/// same as one object. Bad flags are one line naming the flag.
#[test]
fn prune_reports_and_drops_the_impacts_unused_for_its_days() {
    use tolplan::store::Store;
    use tolplan::store::evaluations::{ImpactRow, NewEvaluation};
    let dir = std::env::temp_dir().join(format!("tolplan-cli-prune-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let db = dir.join("t.db");
    let rt = tokio::runtime::Runtime::new().unwrap();
    let (old, recent) = rt.block_on(async {
        let store = Store::open(&db).await.unwrap();
        let mut ids = Vec::new();
        for (key, samples) in [("old", 30), ("recent", 20)] {
            let id = store
                .submit_evaluation(NewEvaluation { key, request_json: "{}", samples, batch_samples: None }, 10)
                .await
                .unwrap()
                .unwrap()
                .evaluation_id();
            let b = store.claim_batch("w", 0.0, 1e12).await.unwrap().unwrap();
            let rows: Vec<ImpactRow> = (0..samples).map(|i| ImpactRow { sample: i, range_m: 1.0, drift_m: 2.0, time_s: 3.0 }).collect();
            store.commit_batch(&b, "w", &rows, |_| Ok("{}".into())).await.unwrap();
            ids.push(id);
        }
        // Last used 40 days ago.
        let long_ago = humantime::format_rfc3339_millis(std::time::SystemTime::now() - std::time::Duration::from_secs(40 * 86_400));
        sqlx::query("UPDATE evaluations SET used_at = $1 WHERE id = $2")
            .bind(long_ago.to_string())
            .bind(ids[0])
            .execute(&store.pool)
            .await
            .unwrap();
        store.pool.close().await;
        (ids[0], ids[1])
    });
    let d = db.to_str().unwrap();
    let out = tolplan(&["prune", "--db", d, "--dry-run"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.starts_with("would drop the impacts of 1 evaluation(s) unused since ") && text.contains(": 30 impacts"), "{text}");
    assert!(text.contains("kept the impacts of 0 evaluation(s) a goal refers to and 1 used since then"), "{text}");
    let out = tolplan(&["prune", "--db", d, "--keep-days", "30", "--json"]);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|_| panic!("{out:?}"));
    assert_eq!(
        (report["dry_run"].as_bool(), report["evaluations"].clone(), report["impacts"].as_i64()),
        (Some(false), serde_json::json!([old]), Some(30))
    );
    let left = rt.block_on(async {
        let store = Store::open(&db).await.unwrap();
        let left = (store.impacts(old).await.unwrap().len(), store.impacts(recent).await.unwrap().len());
        assert_eq!(store.evaluation(old).await.unwrap().unwrap().result_json.as_deref(), Some("{}"), "the statistics stay");
        left
    });
    assert_eq!(left, (0, 20));
    let out = tolplan(&["prune", "--db", d]);
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("dropped the impacts of 0 evaluation(s)"), "{out:?}");
    for (args, says) in [
        (vec!["prune", "--db", d, "--keep-days", "40000"], "--keep-days: must be an integer from 0 to 36500"),
        (vec!["prune", "--db", d, "--db-pool", "0"], "--db-pool: must be at least 1"),
        (vec!["prune", "--db", "/nonexistent/t.db"], "no database at /nonexistent/t.db"),
    ] {
        let out = tolplan(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(says) && err.trim_end().lines().count() == 1, "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `--db-pool` below what a process needs, and a `--db-password-file` that cannot be used, are
/// one line naming the flag and the rule, before anything starts; the password is never printed.
#[test]
fn db_pool_and_password_file_are_refused_with_their_rule() {
    let dir = std::env::temp_dir().join(format!("tolplan-cli-db-flags-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let secret = dir.join("password");
    std::fs::write(&secret, "hunter2-secret\n").unwrap();
    let empty = dir.join("empty");
    std::fs::write(&empty, "\n").unwrap();
    let url = "postgres://planner@127.0.0.1:1/tolplan";
    let (s, e) = (secret.to_str().unwrap(), empty.to_str().unwrap());
    for (args, says) in [
        (
            vec!["serve", "--db-pool", "2"],
            "--db-pool: must be at least 3 (one connection per worker, one for the duty pass, one for requests: --workers + 2)",
        ),
        (vec!["serve", "--workers", "4", "--db-pool", "201"], "--db-pool: must be at least 6"),
        (vec!["worker", "--workers", "3", "--db-pool", "2"], "--db-pool: must be at least 3 (one connection per worker: --workers)"),
        (vec!["migrate", "--db-pool", "0"], "--db-pool: must be at least 1"),
        (vec!["reoptimize", "--db-pool", "500"], "and at most 200 (got 500)"),
        (vec!["serve", "--db-password-file", s], "--db-password-file: only a PostgreSQL --db"),
        (vec!["worker", "--db", url, "--db-password-file", "/nonexistent/pw"], "--db-password-file: cannot read /nonexistent/pw"),
        (vec!["migrate", "--db", url, "--db-password-file", e], "holds no password"),
        (vec!["serve", "--db", "postgres://planner:x@127.0.0.1:1/t", "--db-password-file", s], "the --db URL has a password already"),
    ] {
        let out = tolplan(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(says) && err.trim_end().lines().count() == 1, "{args:?}: {err}");
        assert!(!err.contains("hunter2"), "{args:?} printed the password: {err}");
    }
    // Read and used: the connection to a port nothing listens on fails, naming the URL without it.
    let out = tolplan(&["migrate", "--db", url, "--db-password-file", s, "--db-timeout-s", "0.5"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("cannot migrate postgres://planner@127.0.0.1:1/tolplan") && !err.contains("hunter2"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Issue 26: a requirement sheet from the command line (the README's example): the two-range
/// sheet of the eight-characteristic example is solved, proved, and its binding cell marked; one
/// no mix meets exits 3 with its answer; a requirement almost right is refused naming its flag.
#[test]
fn optimize_solves_a_requirement_sheet_across_conditions() {
    let sheet = [
        "optimize",
        "--design",
        "static/examples/eight-characteristics.json",
        "--cost-table",
        "static/examples/eight-characteristics-costs.json",
        "--require",
        "pe_range<=0.0055R",
        "--require",
        "pe_deflection<=0.003R",
        "--condition",
        "range=13700,name=13.7km",
        "--condition",
        "range=20000,name=20km",
    ];
    let out = tolplan(&sheet);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("proof: optimal") && text.contains("157.00 EUR"), "{text}");
    let binding: Vec<&str> = text.lines().filter(|l| l.ends_with("binds")).collect();
    assert_eq!(binding.len(), 1, "{text}");
    assert!(binding[0].contains("pe_deflection") && binding[0].contains("20km"), "{text}");
    let json = tolplan(&[&sheet[..], &["--json"]].concat());
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(v["cells"].as_array().unwrap().len(), 4);
    assert_eq!(v["proved_optimal"], true);

    let out = tolplan(&["optimize", "--cost-table", "static/examples/cost-table.json", "--require", "cep<=5"]);
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no mix meets every requirement"));
    assert_refused(
        &["optimize", "--cost-table", "static/examples/cost-table.json", "--require", "cep>=5"],
        "--require cep>=5: an area, σ, PE or CEP is at most",
    );
    assert_refused(
        &["optimize", "--cost-table", "static/examples/cost-table.json", "--require", "box:400x200>=0.9@far"],
        "--require box:400x200>=0.9@far: is not a condition of the goal",
    );
}

/// The help a user reads without the README: `evaluate --help` says how an off-centre step is
/// written (`/cpk=K`, `/mean=M`, with an example that parses), and `tolplan --help` lists every
/// exit status a script can see.
#[test]
fn help_shows_the_cpk_syntax_and_the_exit_codes() {
    let out = tolplan(&["evaluate", "--help"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let help = String::from_utf8_lossy(&out.stdout);
    for text in ["/cpk=K", "/mean=M", "propellant=1.4/cpk=1.2"] {
        assert!(help.contains(text), "evaluate --help lacks {text:?}:\n{help}");
    }
    // The help's example is a mix the command accepts.
    let example = help.split_whitespace().find(|w| w.contains("/cpk=1.2")).expect("the example mix");
    let run = tolplan(&["evaluate", "--mix", example, "--samples", "20", "--json"]);
    assert!(run.status.success(), "the help's example {example} is refused: {}", String::from_utf8_lossy(&run.stderr));

    let out = tolplan(&["--help"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(help.contains("Exit status:"), "tolplan --help lacks the exit statuses:\n{help}");
    for (code, meaning) in [("0", "done"), ("1", "an error"), ("2", "does not parse"), ("3", "no mix that meets")] {
        let line = help
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{code}  ")))
            .unwrap_or_else(|| panic!("no exit status {code}:\n{help}"));
        assert!(line.contains(meaning), "exit status {code} says {line:?}, not {meaning:?}");
    }
}

/// Every subcommand `tolplan --help` lists is in the README's synopsis as `tolplan <name>`, so a
/// new command without docs fails here.
#[test]
fn the_readme_mentions_every_subcommand() {
    let out = tolplan(&["--help"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let help = String::from_utf8_lossy(&out.stdout);
    let names: Vec<&str> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter(|l| !l.starts_with("   ")) // a wrapped description, not a command
        .filter_map(|l| l.split_whitespace().next())
        .filter(|&n| n != "help")
        .collect();
    assert!(names.len() >= 15, "too few subcommands read from --help: {names:?}");
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let missing: Vec<&&str> = names.iter().filter(|n| !readme.contains(&format!("tolplan {n}"))).collect();
    assert!(missing.is_empty(), "the README never shows `tolplan <name>` for {missing:?}");
}
