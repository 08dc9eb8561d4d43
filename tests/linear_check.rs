//! The linear surface's honesty check catches nonlinearity (issue 23, item 3): the nozzle's limits
//! scaled 10, 15, 20 and 30 times (designs made here), each single-error term against a
//! 10 000-rocket Monte Carlo run of the nozzle alone at LQ. Every term whose variance is more than
//! 5 % off that run must fall back; the reference rocket's own terms must not.
//!
//! The run's own sampling error: the variance of 10 000 impacts of excess kurtosis 1.5–5 has a
//! relative standard error of 1.9–2.6 %, so a term measured 5 % off may be 1–9 % off in truth; the
//! bound of the check (`SHIFT_DEVIATION_BOUND`) was fitted on these runs (see its doc).

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use tolplan::dispersion::linear::{LinearSurface, build_linear};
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

#[test]
fn a_nozzle_far_from_linear_falls_back() {
    let mut failures = Vec::new();
    for factor in [10.0, 15.0, 20.0, 30.0] {
        let rocket = scaled(factor);
        let lin = linear(&rocket);
        let check = lin.checks.iter().find(|c| c.name == "nozzle").unwrap();
        let mut mix = QualityMix::uniform(&rocket.characteristics, Quality::Perfect);
        mix.set("nozzle", Quality::Low);
        let (vr, vd, _) = lin.surface.predict(&mix);
        let req = EvaluationRequest { scenario: scenario(), mix, samples: 10_000, seed: 3 };
        let e = evaluate(&rocket, &req, &FlightOptions::default(), &|_| {}, &AtomicBool::new(false)).unwrap();
        let d = &e.result.dispersion;
        let real = [vr / d.range.sd_m.powi(2) - 1.0, vd / d.drift.sd_m.powi(2) - 1.0];
        eprintln!(
            "×{factor}: shift deviation {:.3} at σ, {:.3} at 3σ; the check's variance error {:+.3} / {:+.3}; against 10 000 rockets {:+.3} / {:+.3}; falls back: {}",
            check.shift_deviation[0],
            check.shift_deviation[1],
            check.levels[0].range_variance_error,
            check.levels[0].drift_variance_error,
            real[0],
            real[1],
            check.falls_back
        );
        if real.iter().any(|r| r.abs() > 0.05) && !check.falls_back {
            failures.push(format!("×{factor}: the linear terms are {:+.1} % / {:+.1} % off and pass", 100.0 * real[0], 100.0 * real[1]));
        }
        if check.falls_back {
            assert_eq!(lin.fallback, vec!["nozzle".to_string()]);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
