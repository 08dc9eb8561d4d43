//! Dispersions no manufacturing step controls (the scenario's `dispersions`), against the flight's
//! own sensitivities: with every characteristic perfect, an aiming error of σ in elevation scatters
//! the range by |∂R/∂QE|·σ, one in azimuth the drift by R·σ, and an impulse spread the range by
//! |∂R/∂I|·σ; and a surface takes what they give as its baseline.

use std::sync::atomic::AtomicBool;

use tolplan::dispersion::surface::build;
use tolplan::dispersion::{EvaluationRequest, evaluate};
use tolplan::flight::{Environment, FlightOptions, OtherDispersions, Scenario, fly};
use tolplan::quality::{Quality, QualityMix};
use tolplan::rocket::{Imperfections, Rocket};

const N: u64 = 1000;

fn sd(scenario: &Scenario, rocket: &Rocket) -> (f64, f64, f64) {
    let mix = QualityMix::uniform(&rocket.characteristics, Quality::Perfect);
    let req = EvaluationRequest { scenario: scenario.clone(), mix, samples: N, seed: 2 };
    let e = evaluate(rocket, &req, &FlightOptions::default(), &|_| {}, &AtomicBool::new(false)).unwrap();
    (e.result.dispersion.range.sd_m, e.result.dispersion.drift.sd_m, e.result.qe_deg.to_radians())
}

#[test]
fn aiming_and_impulse_spreads_scatter_as_the_flights_sensitivities_say() {
    let rocket = Rocket::reference();
    let env = Environment::new(&Scenario::default()).unwrap();
    let opts = FlightOptions::default();
    let impact = |qe: f64, impulse: f64| {
        let imp = Imperfections { impulse_fraction: impulse, ..Imperfections::none() };
        fly(&rocket, &imp, &env, qe, &opts).unwrap().impact
    };
    // Normal errors through a nearly linear response: σ̂ from 1000 rockets is within 2.3 % of σ
    // (1σ), so 10 % is four standard errors, and covers the curvature over ±3σ.
    let close = |got: f64, want: f64, what: &str| assert!((got / want - 1.0).abs() < 0.10, "{what}: {got} m against {want} m");

    let elevation = Scenario { dispersions: OtherDispersions { aim_elevation_sd_mrad: 1.0, ..Default::default() }, ..Default::default() };
    let (range_sd, drift_sd, qe) = sd(&elevation, &rocket);
    let h = 1e-3;
    let dr_dqe = (impact(qe + h, 0.0).range_m - impact(qe - h, 0.0).range_m) / (2.0 * h);
    close(range_sd, dr_dqe.abs() * 1e-3, "elevation, range");
    assert!(drift_sd < 0.1 * range_sd, "an elevation error hardly moves the drift: {drift_sd}");

    let azimuth = Scenario { dispersions: OtherDispersions { aim_azimuth_sd_mrad: 1.0, ..Default::default() }, ..Default::default() };
    let (range_sd, drift_sd, _) = sd(&azimuth, &rocket);
    close(drift_sd, impact(qe, 0.0).range_m * 1e-3, "azimuth, drift");
    assert!(range_sd < 0.05 * drift_sd, "an azimuth error hardly moves the range: {range_sd}");

    let impulse = Scenario { dispersions: OtherDispersions { impulse_sd_percent: 1.0, ..Default::default() }, ..Default::default() };
    let (range_sd, _, _) = sd(&impulse, &rocket);
    let dr_di = (impact(qe, 0.01).range_m - impact(qe, -0.01).range_m) / 0.02;
    close(range_sd, dr_di.abs() * 0.01, "impulse, range");
}

#[test]
fn a_surface_takes_the_other_dispersions_as_its_baseline() {
    let rocket = Rocket::reference();
    let scenario = Scenario { dispersions: OtherDispersions { aim_azimuth_sd_mrad: 2.0, ..Default::default() }, ..Default::default() };
    let fitted = build(&rocket, &scenario, 200, 2, &[], &FlightOptions::default(), &|_, _| {}).unwrap();
    let s = &fitted.surface;
    // The baseline is the all-perfect run's variance: the azimuth's 2 mrad of a 13.7 km range, 27 m σ.
    assert!((s.baseline_drift_var_m2.sqrt() / 27.4 - 1.0).abs() < 0.2, "{}", s.baseline_drift_var_m2.sqrt());
    // The characteristics' coefficients are net of it: the nozzle's stays what it is without it.
    let bare = build(&rocket, &Scenario::default(), 200, 2, &[], &FlightOptions::default(), &|_, _| {}).unwrap();
    let k = s.index("nozzle").unwrap();
    let ratio = s.range_m2_per_unit2[k] / bare.surface.range_m2_per_unit2[k];
    assert!((ratio - 1.0).abs() < 0.15, "the nozzle's range coefficient moved by {ratio}");
    // And every mix's prediction includes it.
    let perfect = QualityMix::uniform(&rocket.characteristics, Quality::Perfect);
    assert_eq!(s.predict(&perfect).1, s.baseline_drift_var_m2);
    assert!(s.contributions(&perfect).iter().any(|c| c.name == "other dispersions" && c.drift_var_m2 > 0.0));
}
