//! The linear surface's honesty check catches nonlinearity (issue 23, item 3): the nozzle's limits
//! scaled 10, 15, 20 and 30 times (designs made here), each single-error term against a
//! 10 000-rocket Monte Carlo run of the nozzle alone at LQ. Every term whose variance is more than
//! 5 % off that run must fall back; the reference rocket's own terms must not.
//!
//! The run's own sampling error: the variance of 10 000 impacts of excess kurtosis 1.5–5 has a
//! relative standard error of 1.9–2.6 %, so a term measured 5 % off may be 1–9 % off in truth; the
//! bound of the check (`SHIFT_DEVIATION_BOUND`) was fitted on these runs (see its doc).
//!
//! A term that falls back is then taken as the surface takes it (`build_linear_complete`: a
//! single-error run sized to the stated precision, `FALLBACK_PRECISION`, on a seed of its own) and
//! must be within that precision of the 10 000-rocket run. Both are estimates: the fallback term's
//! 95 % interval is stated to lie within ±p (p = 5 %) and the reference run's own 95 % interval
//! (Bonett's, from its sample's kurtosis) is ±w. Two independent estimates of one variance differ,
//! in ln, by less than √(ln²(1 + p) + ln²(1 + w)) at 95 % (each log-variance estimate near normal
//! with sd ln(1 + ·)/1.96, the two added in quadrature), and that is the bound each of range and
//! drift is held to. A fallback of the old fixed 1000 rockets fails it both ways: its own interval
//! is ±13–17 % at these kurtoses (precision not met), and its term was 9 % low in σ at ×20–×30.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use tolplan::dispersion::linear::{LinearSurface, achieved_precision, build_linear, build_linear_complete};
use tolplan::dispersion::surface::RunRole;
use tolplan::dispersion::{EvaluationRequest, evaluate};
use tolplan::flight::{Aim, FlightOptions, Scenario};
use tolplan::quality::{Quality, QualityMix};
use tolplan::rocket::{Rocket, reference_design};

fn scaled(factor: f64) -> Rocket {
    let mut d = reference_design();
    let c = d.characteristics.iter_mut().find(|c| c.name == "nozzle").unwrap();
    c.lsl *= factor;
    c.usl *= factor;
    Rocket::new(d).unwrap()
}

fn scenario() -> Scenario {
    Scenario { aim: Aim::RangeM(13_700.0), ..Default::default() }
}

fn linear(rocket: &Rocket) -> LinearSurface {
    build_linear(Arc::new(rocket.clone()), &scenario(), &FlightOptions::default(), Default::default()).unwrap()
}

#[test]
fn the_reference_rockets_terms_stand() {
    let lin = linear(&Rocket::reference());
    assert!(lin.fallback.is_empty(), "{:?}", lin.checks);
    for c in &lin.checks {
        assert!(c.shift_deviation[0] < 0.02 && c.shift_deviation[1] < 0.05, "{c:?}");
    }
}

/// The reference run's seed, and the fallback run's: a different one, so that the comparison is
/// of two independent estimates.
const REFERENCE_SEED: u64 = 3;
const FALLBACK_SEED: u64 = 11;

#[test]
fn a_nozzle_far_from_linear_falls_back_to_a_term_within_its_stated_precision() {
    let mut failures = Vec::new();
    for factor in [10.0, 15.0, 20.0, 30.0] {
        let rocket = scaled(factor);
        let lin = linear(&rocket);
        let check = lin.checks.iter().find(|c| c.name == "nozzle").unwrap();
        let mut mix = QualityMix::uniform(&rocket.characteristics, Quality::Perfect);
        mix.set("nozzle", Quality::Low);
        let (vr, vd, _) = lin.surface.predict(&mix);
        let req = EvaluationRequest { scenario: scenario(), mix: mix.clone(), samples: 10_000, seed: REFERENCE_SEED };
        let e = evaluate(&rocket, &req, &FlightOptions::default(), &|_| {}, &AtomicBool::new(false)).unwrap();
        let d = &e.result.dispersion;
        let reference = [d.range.sd_m.powi(2), d.drift.sd_m.powi(2)];
        let reference_precision = achieved_precision(&e.result);
        let real = [vr / reference[0] - 1.0, vd / reference[1] - 1.0];
        eprintln!(
            "×{factor}: shift deviation {:.3} at σ, {:.3} at 3σ; the check's variance error {:+.3} / {:+.3}; against 10 000 rockets {:+.3} / {:+.3} (their own 95 % ±{:.3} / ±{:.3}, excess kurtosis {:.2} / {:.2}; the model's {:.2} / {:.2}); falls back: {}",
            check.shift_deviation[0],
            check.shift_deviation[1],
            check.levels[0].range_variance_error,
            check.levels[0].drift_variance_error,
            real[0],
            real[1],
            reference_precision[0],
            reference_precision[1],
            d.range.excess_kurtosis,
            d.drift.excess_kurtosis,
            check.model_kurtosis[0] - 3.0,
            check.model_kurtosis[1] - 3.0,
            check.falls_back
        );
        if real.iter().any(|r| r.abs() > 0.05) && !check.falls_back {
            failures.push(format!("×{factor}: the linear terms are {:+.1} % / {:+.1} % off and pass", 100.0 * real[0], 100.0 * real[1]));
        }
        if !check.falls_back {
            continue;
        }
        assert_eq!(lin.fallback, vec!["nozzle".to_string()]);
        // The term as the surface takes it, on a seed of its own.
        let (full, surface) =
            build_linear_complete(Arc::new(rocket.clone()), &scenario(), 1000, FALLBACK_SEED, &FlightOptions::default()).unwrap();
        let term = full.fallback_terms.iter().find(|t| t.role == RunRole::Single("nozzle".into())).unwrap();
        let achieved = term.achieved_precision.unwrap();
        let (fr, fd, _) = surface.predict(&mix);
        let fallback = [fr, fd];
        assert_eq!(surface.monte_carlo_terms, vec!["nozzle".to_string()]);
        let mut line = format!(
            "×{factor}: fallback run {} rockets (planned {}, model kurtosis {:.2} / {:.2}), its 95 % ±{:.3} / ±{:.3} (stated ±{:.3})",
            term.samples.unwrap(),
            term.planned_samples,
            term.model_kurtosis[0],
            term.model_kurtosis[1],
            achieved[0],
            achieved[1],
            term.stated_precision
        );
        if term.precision_met != Some(true) || achieved.iter().any(|a| *a > term.stated_precision) {
            failures.push(format!("×{factor}: the fallback run did not reach its stated precision: {term:?}"));
        }
        for (c, axis) in ["range", "drift"].into_iter().enumerate() {
            let off = (fallback[c] / reference[c]).ln();
            let allowed = ((1.0 + term.stated_precision).ln().powi(2) + (1.0 + reference_precision[c]).ln().powi(2)).sqrt();
            line += &format!("; {axis} {:+.3} of the reference (allowed ±{:.3})", off.exp() - 1.0, allowed.exp() - 1.0);
            if off.abs() > allowed {
                failures.push(format!(
                    "×{factor}: the fallback term's {axis} variance is {:+.1} % off the 10 000-rocket run, beyond ±{:.1} %",
                    100.0 * (off.exp() - 1.0),
                    100.0 * (allowed.exp() - 1.0)
                ));
            }
        }
        eprintln!("{line}");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Issue 23, item 3: a term whose share is negligible shows its variance error relative to the
/// total, not its own (which can be −96 % of almost nothing). `tolplan sensitivities` on the
/// eight-characteristic example, read as printed: each check row's three level cells, range/drift,
/// against the same check's JSON. A variance the input holds under `NEGLIGIBLE_SHARE` of is shown
/// as `error_of_total` with the mark T (two decimals, in %), any other as its own error (one
/// decimal); the mark is explained under the table.
#[test]
fn the_cli_shows_a_negligible_terms_error_against_the_total() {
    let design = format!("{}/static/examples/eight-characteristics.json", env!("CARGO_MANIFEST_DIR"));
    let run = |json: bool| {
        let mut args = vec!["sensitivities", "--design", design.as_str()];
        if json {
            args.push("--json");
        }
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_tolplan")).args(&args).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let lin: LinearSurface = serde_json::from_str(&run(true)).unwrap();
    let text = run(false);
    let mut marked = 0;
    for c in &lin.checks {
        let row = text
            .lines()
            .find(|l| l.trim_start().strip_prefix(c.name.as_str()).is_some_and(|r| r.starts_with(' ') && r.contains(" %")))
            .unwrap_or_else(|| panic!("no row for {}:\n{text}", c.name));
        let parts: Vec<&str> = row.split(" %").collect();
        assert!(parts.len() >= 6, "{row}");
        for (l, cell) in c.levels.iter().zip(&parts[2..5]) {
            let (r, d) = cell.trim().split_once('/').unwrap();
            for (k, shown) in [r.trim(), d.trim()].into_iter().enumerate() {
                let own = [l.range_variance_error, l.drift_variance_error][k];
                let negligible = c.share_at_worst[k] < tolplan::dispersion::linear::NEGLIGIBLE_SHARE;
                if negligible {
                    let v: f64 =
                        shown.strip_suffix('T').unwrap_or_else(|| panic!("{}: {shown} is not marked: {row}", c.name)).parse().unwrap();
                    assert!((v - 100.0 * l.error_of_total[k]).abs() <= 0.005 + 1e-9, "{}: {shown} against {:?}: {row}", c.name, l);
                    assert!(v.abs() < 100.0 * tolplan::dispersion::linear::NEGLIGIBLE_SHARE, "{}: {row}", c.name);
                    marked += 1;
                } else {
                    let v: f64 = shown.parse().unwrap_or_else(|_| panic!("{}: {shown}: {row}", c.name));
                    assert!((v - 100.0 * own).abs() <= 0.05 + 1e-9, "{}: {shown} against {own}: {row}", c.name);
                }
            }
        }
    }
    assert!(marked > 0, "the example has negligible terms (the fin cant's): {text}");
    assert!(text.contains("T: a term under 1 % of that variance"), "{text}");
}
