//! The change of random numbers (each characteristic's draws keyed by its name, model 3) left the
//! paper's nine cases where they were: flown again at 5000 rockets with the physics of model 2, each
//! case's σ agrees with the value model 2 gave at 5000 rockets (recorded in
//! `tests/data/paper_cases_model2_5000.json`) within its sampling error.
//!
//! Model 3 also moved the propellant grain's pivot from its centre (1.63 m) to its front face
//! (0.78 m), a change of physics (docs/propellant-error.md). That change is undone here, as data,
//! so that this test sees the draws alone; what the pivot did to the cases is in the README.
//!
//! The test. The two runs use independent draws, so each σ̂ is compared with the other as two
//! estimates, each with standard error se(σ̂) ≈ σ/2·√(2/(n−1) + κ/n) (κ the excess kurtosis: the
//! cases' impacts are heavy-tailed, κ ≈ 1, which makes se 20 % larger than the normal-theory one).
//! z = (σ̂_new − σ̂_old)/√(se_new² + se_old²) must lie within ±3.19, the two-sided 95 % bound for the
//! 18 comparisons together (Bonferroni: 0.05/18 each).
//!
//! Why not the literal "within the 95 % interval of the old value": that interval ignores
//! the new value's own sampling error. With two independent estimates of the same σ, the new one
//! falls outside the old one's 95 % interval with probability P(|Z| > 1.96/√2) = 17 %, so of 18
//! comparisons about 3 would fail for no reason. The test counts and prints them anyway.

use std::sync::atomic::AtomicBool;

use serde_json::Value;
use tolplan::dispersion::{EvaluationRequest, evaluate};
use tolplan::flight::{FlightOptions, Scenario};
use tolplan::paper::paper_cases;
use tolplan::rocket::{Rocket, reference_design};

/// The σ's standard error from n samples with excess kurtosis κ (delta method on the variance).
fn sigma_se(sigma: f64, kurtosis: f64, n: f64) -> f64 {
    sigma / 2.0 * (2.0 / (n - 1.0) + kurtosis / n).sqrt()
}

#[test]
fn the_nine_cases_at_5000_rockets_agree_with_model_2_after_the_change_of_draws() {
    let recorded: Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/paper_cases_model2_5000.json")).unwrap(),
    )
    .unwrap();
    let n = recorded["samples"].as_u64().unwrap();
    assert_eq!(n, 5000);

    let mut design = reference_design();
    let grain = design.characteristics.iter_mut().find(|c| c.name == "propellant").unwrap();
    assert_eq!(grain.pivot_station_m, Some(0.78), "model 3 turns the grain about its front face");
    grain.pivot_station_m = Some(1.63); // model 2's: the grain's centre
    let rocket = Rocket::new(design).unwrap();

    let cancel = AtomicBool::new(false);
    let (mut worst, mut outside_literal) = (0.0f64, 0);
    let bound = 3.19; // Φ⁻¹(1 − 0.05/36)
    for (case, old) in paper_cases().into_iter().zip(recorded["cases"].as_array().unwrap()) {
        assert_eq!(old["case"], case.case);
        let req = EvaluationRequest { scenario: Scenario::default(), mix: case.mix.clone(), samples: n, seed: 1 };
        let d = evaluate(&rocket, &req, &FlightOptions::default(), &|_| {}, &cancel).unwrap().dispersion;
        for (axis, new_sigma, new_kurtosis) in
            [("range", d.range.sd_m, d.range.excess_kurtosis), ("drift", d.drift.sd_m, d.drift.excess_kurtosis)]
        {
            let old_sigma = old[format!("sigma_{axis}_m")].as_f64().unwrap();
            let old_kurtosis = old[format!("excess_kurtosis_{axis}")].as_f64().unwrap();
            let (se_old, se_new) = (sigma_se(old_sigma, old_kurtosis, n as f64), sigma_se(new_sigma, new_kurtosis, n as f64));
            let z = (new_sigma - old_sigma) / se_old.hypot(se_new);
            let literal = (new_sigma - old_sigma).abs() <= 1.96 * se_old;
            outside_literal += usize::from(!literal);
            println!(
                "case {} {axis}: model 2 {old_sigma:.2} m, now {new_sigma:.2} m ({:+.2} %), z {z:+.2}{}",
                case.case,
                100.0 * (new_sigma / old_sigma - 1.0),
                if literal { "" } else { ", outside the old value's own 95 % interval" }
            );
            worst = worst.max(z.abs());
            assert!(z.abs() < bound, "case {} {axis}: σ {new_sigma} m against model 2's {old_sigma} m, z = {z}", case.case);
        }
    }
    println!("largest |z| {worst:.2} (bound {bound}); {outside_literal} of 18 outside the old value's own 95 % interval");
}
