//! The paper's nine Monte Carlo cases (Table 4) and its DOE (Tables 5–6), run with our model and
//! set beside the published figures.

use std::sync::atomic::AtomicBool;

use serde::Serialize;

use crate::dispersion::doe::{Effect, full_factorial, main_effects};
use crate::dispersion::stats::prediction_factor;
use crate::dispersion::{Dispersion, EvaluationError, EvaluationRequest, ImpactSample, evaluate};
use crate::flight::{Environment, FlightOptions, Scenario, fly, qe_for_range};
use crate::quality::{MeanShifts, Quality, QualityMix, STEPS};
use crate::rocket::{Imperfections, Misalignment, Rocket};

/// A case of Table 4 with its published prediction intervals and area.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperCase {
    pub case: u32,
    pub label: &'static str,
    pub mix: QualityMix,
    pub pi_range_m: [f64; 2],
    pub pi_drift_m: [f64; 2],
    pub area_m2: f64,
}

impl PaperCase {
    /// The published standard deviations, from the prediction-interval half-widths divided by
    /// t(0.975, 999)·√(1 + 1/1000) = 1.9633.
    pub fn sigma_m(&self) -> (f64, f64) {
        let k = prediction_factor(1000);
        ((self.pi_range_m[1] - self.pi_range_m[0]) / (2.0 * k), (self.pi_drift_m[1] - self.pi_drift_m[0]) / (2.0 * k))
    }
}

fn mix(others: Quality, nozzle: Quality) -> QualityMix {
    QualityMix { nozzle, ..QualityMix::uniform(others) }
}

/// Table 4 of the paper.
pub fn paper_cases() -> [PaperCase; 9] {
    use Quality::*;
    let c = |case, label, mix, r0, r1, d0, d1, area_m2| PaperCase { case, label, mix, pi_range_m: [r0, r1], pi_drift_m: [d0, d1], area_m2 };
    [
        c(1, "All LQ", mix(Low, Low), 13_458.0, 13_944.7, -141.6, 140.8, 107_948.3),
        c(2, "All SQ", mix(Standard, Standard), 13_521.7, 13_868.6, -96.9, 98.6, 53_264.9),
        c(3, "All HQ", mix(High, High), 13_590.3, 13_806.8, -67.8, 65.4, 22_649.2),
        c(4, "Nozzle LQ, others SQ", mix(Standard, Low), 13_459.9, 13_936.3, -133.2, 135.4, 100_500.4),
        c(5, "Nozzle LQ, others HQ", mix(High, Low), 13_460.9, 13_920.8, -132.9, 132.8, 95_972.1),
        c(6, "Nozzle LQ, no other errors", mix(Perfect, Low), 13_469.5, 13_926.8, -130.3, 129.8, 93_418.2),
        c(7, "No nozzle error, others LQ", mix(Low, Perfect), 13_611.5, 13_787.7, -52.3, 53.9, 14_696.7),
        c(8, "No nozzle error, others SQ", mix(Standard, Perfect), 13_637.5, 13_759.7, -37.8, 38.9, 7_361.4),
        c(9, "No nozzle error, others HQ", mix(High, Perfect), 13_660.4, 13_741.9, -23.9, 22.8, 2_989.3),
    ]
}

/// One case as flown.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    pub paper: PaperCase,
    pub dispersion: Dispersion,
    #[serde(skip)]
    pub impacts: Vec<ImpactSample>,
}

/// The DOE factors of Tables 5–6 (the paper has no φ_H factor).
pub const DOE_FACTORS: [&str; 7] = ["A: delta_H", "B: delta_HC", "C: delta_P", "D: delta_N", "F: phi_HC", "G: phi_P", "H: phi_N"];

/// The DOE's design and levels: a full 2⁷ factorial (128 single flights); each δ at one or two times
/// its low-quality σ, each φ at 0° or 90°; φ_H = 0.
#[derive(Debug, Clone, Serialize)]
pub struct Doe {
    pub levels: &'static str,
    pub range: Vec<Effect>,
    pub drift: Vec<Effect>,
}

pub const DOE_LEVELS: &str = "full 2^7 factorial, 128 flights of the 13.7 km trajectory: each delta at 1x (low) or 2x (high) its low-quality sigma, each phi at 0 deg (low) or 90 deg (high), phi_H = 0";

/// Runs the DOE.
pub fn doe(rocket: &Rocket, opts: &FlightOptions) -> Result<Doe, EvaluationError> {
    use rayon::prelude::*;
    let env = Environment::new(&Scenario::default())?;
    let qe = qe_for_range(rocket, &env, 13_700.0, opts)?;
    let sigma = |k: usize| Quality::Low.sigma_deg(STEPS[k]);
    let design = full_factorial(7);
    let flights: Vec<(f64, f64)> = design
        .par_iter()
        .map(|l| {
            let delta = |k: usize, level: f64| sigma(k) * if level > 0.0 { 2.0 } else { 1.0 };
            let phi = |level: f64| if level > 0.0 { 90.0 } else { 0.0 };
            let imp = Imperfections {
                warhead: Misalignment::from_deg(delta(0, l[0]), 0.0),
                warhead_chamber: Misalignment::from_deg(delta(1, l[1]), phi(l[4])),
                propellant: Misalignment::from_deg(delta(2, l[2]), phi(l[5])),
                nozzle: Misalignment::from_deg(delta(3, l[3]), phi(l[6])),
            };
            fly(rocket, &imp, &env, qe, opts).map(|f| (f.impact.range_m, f.impact.drift_m))
        })
        .collect::<Result<_, _>>()
        .map_err(crate::flight::AimError::from)?;
    let range: Vec<f64> = flights.iter().map(|f| f.0).collect();
    let drift: Vec<f64> = flights.iter().map(|f| f.1).collect();
    let fit = |y: &[f64]| main_effects(&DOE_FACTORS, &design, y).unwrap_or_default();
    Ok(Doe { levels: DOE_LEVELS, range: fit(&range), drift: fit(&drift) })
}

/// The largest factor by |coefficient| (intercept excluded).
pub fn largest_factor(effects: &[Effect]) -> Option<&Effect> {
    effects.iter().skip(1).max_by(|a, b| a.coefficient.abs().total_cmp(&b.coefficient.abs()))
}

/// Runs the nine cases with `samples` rockets each and seed `seed`; `progress(case, done)`.
pub fn run_cases(
    rocket: &Rocket,
    samples: u64,
    seed: u64,
    opts: &FlightOptions,
    progress: &(dyn Fn(u32, u64) + Sync),
) -> Result<Vec<CaseResult>, EvaluationError> {
    let cancel = AtomicBool::new(false);
    paper_cases()
        .into_iter()
        .map(|paper| {
            let req =
                EvaluationRequest { scenario: Scenario::default(), mix: paper.mix, mean_shifts: MeanShifts::default(), samples, seed };
            let e = evaluate(rocket, &req, opts, &|done| progress(paper.case, done), &cancel)?;
            Ok(CaseResult { paper, dispersion: e.dispersion, impacts: e.impacts })
        })
        .collect()
}
