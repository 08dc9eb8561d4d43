//! The capability statistics (src/capability/) against SciPy and statsmodels. The reference values
//! and the script that made them are in `tests/data/` (see its provenance field): the script writes
//! every formula again in Python, with SciPy's quantiles and ln Γ, statsmodels' `normal_ad` for the
//! Anderson–Darling test, a numerical integral for the moving ranges' covariance, and its own run
//! rules.
//!
//! Tolerances. The point figures (mean, σ, Cp, Cpk, Cpu, Cpl, Pp, Ppk, the ppm) are the same closed
//! forms evaluated in double precision on both sides, so they agree to about 1e-14; they are held to
//! 1e-6 relative (all are far from 0 here, so relative is the meaningful scale). The interval ends
//! go through χ² and normal quantiles (statrs against SciPy, both good to about 1e-12) and are held
//! to 1e-3 relative. The Anderson–Darling A² and A*² are held to 1e-3 absolute; the p-value to 1e-6
//! relative: it is the same piecewise formula of A*², whose logarithm has a slope of at most 6 in
//! A*² (the 1.2937 − 5.709a + 0.0186a² piece), so a difference in A*² of 1e-9 (the two
//! implementations' log Φ differ by an ulp or so) moves p by under 1e-8 relative. The chart lines
//! are held to 1e-9 relative and the run-rule violations must be identical.

use serde_json::Value;
use tolplan::capability::checks::{
    Verdict, anderson_darling_half_normal, anderson_darling_normal, individuals_moving_range, stability_check, xbar_s,
};
use tolplan::capability::stats::{
    D2, Estimate, Figures, Limits, WithinMethod, c4, d3, d4, half_normal_figures, moving_range_df, moving_range_lag1_covariance,
    normal_figures,
};

fn reference() -> Value {
    serde_json::from_str(include_str!("../data/capability_reference.json")).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn close(what: &str, got: f64, want: f64, rel: f64) {
    assert!((got - want).abs() <= rel * want.abs(), "{what}: {got} vs {want} (relative {rel})");
}

/// An estimate: the value to 1e-6 relative, the interval ends to 1e-3 relative.
fn estimate(what: &str, got: Option<&Estimate>, want: &Value) {
    match (got, want.is_null()) {
        (None, true) => {}
        (Some(e), false) => {
            close(what, e.value, want["value"].as_f64().unwrap(), 1e-6);
            let ends = floats(&want["interval"]);
            close(&format!("{what} low"), e.interval.low, ends[0], 1e-3);
            close(&format!("{what} high"), e.interval.high, ends[1], 1e-3);
        }
        (got, _) => panic!("{what}: {got:?} vs {want}"),
    }
}

fn figures_of(case: &Value) -> Figures {
    let x = floats(&case["data"]);
    let sizes: Option<Vec<usize>> = case["subgroup_sizes"].as_array().map(|a| a.iter().map(|v| v.as_u64().unwrap() as usize).collect());
    let limits = Limits { lsl: case["limits"]["lsl"].as_f64(), usl: case["limits"]["usl"].as_f64() };
    normal_figures(&x, sizes.as_deref(), limits, case["confidence"].as_f64().unwrap()).unwrap()
}

#[test]
fn constants_match_scipy() {
    let c = &reference()["constants"];
    close("d2", D2, c["d2"].as_f64().unwrap(), 1e-15);
    close("d3", d3(), c["d3"].as_f64().unwrap(), 1e-15);
    close("d4", d4(), c["d4"].as_f64().unwrap(), 1e-15);
    for (n, want) in c["c4"].as_object().unwrap() {
        close(&format!("c4({n})"), c4(n.parse().unwrap()), want.as_f64().unwrap(), 1e-12);
    }
    // The closed form 2√3/π + 1/3 − 4/π against SciPy's numerical integral of E|D₁||D₂| − d₂²
    // (dblquad to 1e-12), and ν, which the Python builds on that integral.
    let cov = c["moving_range_lag1_covariance"].as_f64().unwrap();
    close("lag-1 covariance", moving_range_lag1_covariance(), cov, 1e-9);
    for (n, want) in c["moving_range_df"].as_object().unwrap() {
        close(&format!("moving_range_df({n})"), moving_range_df(n.parse().unwrap()), want.as_f64().unwrap(), 1e-9);
    }
}

#[test]
fn normal_figures_match_the_reference() {
    let r = reference();
    for case in r["normal"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let f = figures_of(case);
        assert_eq!(f.n as u64, case["n"].as_u64().unwrap(), "{name}");
        let method = match case["within_method"].as_str().unwrap() {
            "pooled" => WithinMethod::Pooled,
            _ => WithinMethod::MovingRange,
        };
        assert_eq!(f.within_method, method, "{name}");
        for (what, got) in [
            ("mean", f.mean),
            ("sigma_within", f.sigma_within),
            ("within_df", f.within_df),
            ("sigma_overall", f.sigma_overall),
            ("overall_df", f.overall_df),
        ] {
            close(&format!("{name} {what}"), got, case[what].as_f64().unwrap(), 1e-6);
        }
        for (what, got) in [("cp", &f.cp), ("cpk", &f.cpk), ("cpu", &f.cpu), ("cpl", &f.cpl), ("pp", &f.pp), ("ppk", &f.ppk)] {
            estimate(&format!("{name} {what}"), got.as_ref(), &case[what]);
        }
        estimate(&format!("{name} ppm_within"), Some(&f.ppm_within), &case["ppm_within"]);
        estimate(&format!("{name} ppm_overall"), Some(&f.ppm_overall), &case["ppm_overall"]);
    }
}

#[test]
fn anderson_darling_matches_statsmodels() {
    let r = reference();
    for case in r["normal"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let want = &case["anderson_darling"];
        let ad = anderson_darling_normal(&floats(&case["data"])).unwrap();
        assert!((ad.a2 - want["a2"].as_f64().unwrap()).abs() < 1e-3, "{name}: {ad:?} vs {want}");
        assert!((ad.a2_adjusted - want["a2_adjusted"].as_f64().unwrap()).abs() < 1e-3, "{name}: {ad:?} vs {want}");
        close(&format!("{name} p"), ad.p_value, want["p_value"].as_f64().unwrap(), 1e-6);
    }
    // The lognormal set is clearly not normal, the others are.
    let p = |name: &str| {
        r["normal"].as_array().unwrap().iter().find(|c| c["name"] == name).unwrap()["anderson_darling"]["p_value"].as_f64().unwrap()
    };
    assert!(p("lognormal_60_upper_only") < 1e-6 && p("centred_normal_50") > 0.05);
}

/// A chart's lines and violations against the reference's.
fn chart_matches(what: &str, chart: &tolplan::capability::checks::Chart, want: &Value) {
    let first = &chart.points[0];
    close(&format!("{what} centre"), first.center, want["center"].as_f64().unwrap(), 1e-9);
    close(&format!("{what} ucl"), first.ucl, want["ucl"].as_f64().unwrap(), 1e-9);
    match (first.lcl, want["lcl"].as_f64()) {
        (Some(l), Some(w)) => close(&format!("{what} lcl"), l, w, 1e-9),
        (None, None) => {}
        (l, w) => panic!("{what} lcl: {l:?} vs {w:?}"),
    }
    let got: Vec<(u64, u64)> = chart.violations.iter().map(|v| (v.index as u64, v.rule as u64)).collect();
    let expected: Vec<(u64, u64)> =
        want["violations"].as_array().unwrap().iter().map(|v| (v[0].as_u64().unwrap(), v[1].as_u64().unwrap())).collect();
    assert_eq!(got, expected, "{what} violations");
}

#[test]
fn control_charts_and_run_rules_match_the_reference() {
    let r = reference();
    for case in r["normal"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let x = floats(&case["data"]);
        let charts = &case["charts"];
        let (a, b) = match case["subgroup_sizes"].as_array() {
            Some(sizes) => {
                let sizes: Vec<usize> = sizes.iter().map(|v| v.as_u64().unwrap() as usize).collect();
                let (xbar, s) = xbar_s(&x, &sizes);
                chart_matches(&format!("{name} Xbar"), &xbar, &charts["xbar"]);
                chart_matches(&format!("{name} S"), &s, &charts["s"]);
                (xbar, s)
            }
            None => {
                let (i, mr) = individuals_moving_range(&x);
                // The MR chart has no LCL; the reference has none either.
                assert!(charts["mr"]["lcl"].is_null());
                chart_matches(&format!("{name} I"), &i, &charts["i"]);
                chart_matches(&format!("{name} MR"), &mr, &charts["mr"]);
                (i, mr)
            }
        };
        // A shift (rule 1 or 2 on the location chart) fails; any other signal warns.
        let shift = a.violations.iter().any(|v| v.rule == 1 || v.rule == 2);
        let any = !a.violations.is_empty() || !b.violations.is_empty();
        let verdict = stability_check(&[a, b]).verdict;
        let expected = if shift {
            Verdict::Fail
        } else if any {
            Verdict::Warn
        } else {
            Verdict::Pass
        };
        assert_eq!(verdict, expected, "{name}");
    }
    // The set with the shift of the mean halfway is flagged by a run (rule 2).
    let shift = r["normal"].as_array().unwrap().iter().find(|c| c["name"] == "mean_shift_80").unwrap();
    assert!(shift["charts"]["i"]["violations"].as_array().unwrap().iter().any(|v| v[1] == 2));
}

#[test]
fn half_normal_figures_match_the_reference() {
    let h = &reference()["half_normal"];
    let r = floats(&h["magnitudes"]);
    let f = half_normal_figures(&r, h["usl"].as_f64().unwrap(), h["confidence"].as_f64().unwrap()).unwrap();
    assert_eq!(f.n as u64, h["n"].as_u64().unwrap());
    close("mean", f.mean, h["mean"].as_f64().unwrap(), 1e-6);
    close("sigma", f.sigma_within, h["sigma"].as_f64().unwrap(), 1e-6);
    close("df", f.within_df, h["df"].as_f64().unwrap(), 1e-12);
    estimate("cpu", f.cpu.as_ref(), &h["cpu"]);
    estimate("cpk", f.cpk.as_ref(), &h["cpu"]);
    estimate("ppm", Some(&f.ppm_within), &h["ppm"]);
    // A² against SciPy's halfnorm; the p-value is a bootstrap of our own generator, not compared.
    let ad = anderson_darling_half_normal(&r, 1).unwrap();
    assert!((ad.a2 - h["anderson_darling_a2"].as_f64().unwrap()).abs() < 1e-3, "{ad:?}");
}
