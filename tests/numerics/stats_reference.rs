//! The dispersion statistics against SciPy, an independent implementation. The reference values
//! and the script that made them are in `tests/data/` (see its provenance field).

use serde_json::Value;
use tolplan::dispersion::stats::{SHAPIRO_WILK_MAX_N, dispersion, t_975};

fn reference() -> Value {
    serde_json::from_str(include_str!("../data/reference_stats.json")).unwrap()
}

fn data(case: &Value) -> Vec<f64> {
    case["data"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()
}

#[test]
fn shapiro_wilk_skewness_and_kurtosis_match_scipy() {
    let r = reference();
    for case in r["normality"].as_array().unwrap() {
        let x = data(case);
        assert!(x.len() <= SHAPIRO_WILK_MAX_N);
        // dispersion() needs a second coordinate; give it the same data.
        let d = dispersion(&x, &x).unwrap();
        let name = case["name"].as_str().unwrap();
        let (w, p) = (d.range.shapiro_w.unwrap(), d.range.shapiro_p.unwrap());
        let (w_ref, p_ref) = (case["shapiro_w"].as_f64().unwrap(), case["shapiro_p"].as_f64().unwrap());
        // W to 1e-6 and p to 1e-5 relative or 1e-12 absolute: both implement Royston (1995); the
        // normality crate is documented to match SciPy to six digits.
        assert!((w - w_ref).abs() < 1e-6, "{name}: W {w} vs {w_ref}");
        assert!((p - p_ref).abs() < 1e-5 * p_ref + 1e-12, "{name}: p {p} vs {p_ref}");
        let g1 = case["skewness_adjusted"].as_f64().unwrap();
        let g2 = case["excess_kurtosis_adjusted"].as_f64().unwrap();
        assert!((d.range.skewness - g1).abs() < 1e-9, "{name}: skewness {} vs {g1}", d.range.skewness);
        assert!((d.range.excess_kurtosis - g2).abs() < 1e-9, "{name}: kurtosis {} vs {g2}", d.range.excess_kurtosis);
    }
}

#[test]
fn t_quantiles_match_scipy_at_every_sample_size() {
    // Relative 1e-11: statrs below 10⁴ degrees of freedom, the Cornish–Fisher expansion above.
    for q in reference()["quantiles"].as_array().unwrap() {
        let dof = q["dof"].as_f64().unwrap();
        let t = q["t_0975"].as_f64().unwrap();
        assert!((t_975(dof) / t - 1.0).abs() < 1e-11, "dof {dof}: {} vs {t}", t_975(dof));
    }
}

#[test]
fn correlation_and_its_test_match_scipy() {
    let r = reference();
    let find = |name: &str| r["normality"].as_array().unwrap().iter().find(|c| c["name"] == name).map(data).unwrap();
    let (x, y) = (find("near_normal_1000"), find("drift_1000"));
    let d = dispersion(&x, &y).unwrap();
    let (rr, rp) = (r["pearson"]["r"].as_f64().unwrap(), r["pearson"]["p"].as_f64().unwrap());
    assert!((d.correlation - rr).abs() < 1e-12, "r {} vs {rr}", d.correlation);
    assert!((d.correlation_p - rp).abs() < 1e-9, "p {} vs {rp}", d.correlation_p);
}

#[test]
fn standard_deviation_interval_is_bonetts() {
    // Bonett's (2006) interval, written again in Python from the paper's formula with SciPy's
    // trimmed mean (tests/data/make_reference_stats.py): to 1e-9 relative, rounding only.
    let r = reference();
    for (case, want) in r["normality"].as_array().unwrap().iter().zip(r["sd_intervals"].as_array().unwrap()) {
        assert_eq!(case["name"], want["name"]);
        let x = data(case);
        let d = dispersion(&x, &x).unwrap();
        for k in 0..2 {
            let w = want["bonett_sd_ci95"][k].as_f64().unwrap();
            assert!((d.range.sd_ci95_m[k] / w - 1.0).abs() < 1e-9, "{}: {:?} vs {w}", case["name"], d.range.sd_ci95_m);
        }
    }
    // The 95 % ellipse of normal impacts would have χ²₂(0.95) as its radius: in closed form against SciPy.
    assert!((-2.0 * 0.05f64.ln() - r["chi2_2_095"].as_f64().unwrap()).abs() < 1e-12);
}
