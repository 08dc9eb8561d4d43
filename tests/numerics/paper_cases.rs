//! `tolplan paper`: the nine cases' summary, impacts and scatters, and the published figures.

use std::process::Command;

use tolplan::paper::paper_cases;

#[test]
fn published_sigmas_follow_from_the_prediction_intervals() {
    // Figure 12 prints σ = 121.3 m and 68.4 m for Case 4; the rule PI half-width / 1.9633 gives them.
    let case4 = paper_cases()[3].clone();
    let (sr, sd) = case4.sigma_m();
    assert!((sr - 121.3).abs() < 0.05 && (sd - 68.4).abs() < 0.05, "{sr} {sd}");
    // The printed areas are π/4 × the interval widths.
    for c in paper_cases() {
        let area = std::f64::consts::FRAC_PI_4 * (c.pi_range_m[1] - c.pi_range_m[0]) * (c.pi_drift_m[1] - c.pi_drift_m[0]);
        assert!((area / c.area_m2 - 1.0).abs() < 1e-3, "case {}: {area} vs {}", c.case, c.area_m2);
    }
}

#[test]
fn paper_writes_the_summary_impacts_and_scatters() {
    let dir = std::env::temp_dir().join(format!("tolplan-paper-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_tolplan"))
        .args(["paper", "--samples", "12", "--seed", "5", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("largest effect"), "{text}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["samples"], 12);
    assert_eq!(v["seed"], 5);
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 9);
    for (k, c) in cases.iter().enumerate() {
        assert_eq!(c["case"], k as u64 + 1);
        for key in ["sigma_range_m", "sigma_drift_m", "area_m2", "ellipse95_area_m2", "correlation", "shapiro_range_p", "shapiro_drift_p"] {
            assert!(c[key].is_f64(), "case {}: {key} in {c}", k + 1);
        }
        for key in ["pi_range_m", "pi_drift_m"] {
            let pair = c[key].as_array().unwrap();
            assert!(pair.len() == 2 && pair[0].as_f64().unwrap() < pair[1].as_f64().unwrap());
        }
        let csv = std::fs::read_to_string(dir.join(format!("case_{}.csv", k + 1))).unwrap();
        assert_eq!(csv.lines().count(), 13, "a header and 12 impacts");
        let svg = std::fs::read_to_string(dir.join(format!("case_{}.svg", k + 1))).unwrap();
        assert!(
            svg.starts_with("<svg")
                && svg.matches(r#"<circle class="impact""#).count() == 12
                && svg.matches("<ellipse").count() == 1
                && svg.matches("<polygon").count() == 1
        );
    }
    assert_eq!(v["doe"]["range"].as_array().unwrap().len(), 8);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_sample_counts_are_refused() {
    for n in ["0", "3", "100001", "-1"] {
        let out = Command::new(env!("CARGO_BIN_EXE_tolplan")).args(["paper", "--samples", n]).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && stderr.contains("--samples: must be between 4 and 100000"), "{n}: {stderr}");
    }
}

#[test]
fn the_papers_conclusions_hold() {
    // Paper §5–6 with 400 rockets per case: better quality shrinks the area; with a low-quality
    // nozzle, raising every other step to high quality buys little (Cases 4–6 keep over 80 % of Case
    // 1's area; the paper: 93, 89, 87 %); without the nozzle error the area falls several-fold
    // (Cases 7–9 below 20 %; the paper: 14, 7, 3 %); the nozzle is the largest effect in the DOE for
    // range and drift; range and drift are uncorrelated (|r| < 0.1). The area ratios against the
    // paper's are in the README's table (1000 rockets; all nine within 11 % since the grain turns
    // about its forward support, docs/propellant-error.md).
    use tolplan::flight::FlightOptions;
    use tolplan::paper::{doe, largest_factor, run_cases};
    use tolplan::rocket::Rocket;
    let rocket = Rocket::reference();
    let opts = FlightOptions::default();
    let cases = run_cases(&rocket, 400, 1, &opts, &|_, _| {}).unwrap();
    let area = |k: usize| cases[k - 1].dispersion.area_m2;
    assert!(area(1) > area(2) && area(2) > area(3), "quality shrinks the area");
    for k in [4, 5, 6] {
        assert!(area(k) / area(1) > 0.8, "case {k}: {}", area(k) / area(1));
    }
    for k in [7, 8, 9] {
        assert!(area(k) / area(1) < 0.2, "case {k}: {}", area(k) / area(1));
    }
    for c in &cases {
        assert!(c.dispersion.correlation.abs() < 0.1, "case {}: r = {}", c.paper.case, c.dispersion.correlation);
    }
    let d = doe(&rocket, &opts).unwrap();
    for effects in [&d.range, &d.drift] {
        let top = largest_factor(effects).unwrap();
        assert!(top.factor.contains("_N"), "largest effect {}", top.factor);
    }
}
