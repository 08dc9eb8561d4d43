//! The paper's DOE (Tables 5–6): a full two-level factorial over the errors' δ and φ, each run one
//! flight of the 13.7 km trajectory, and its main-effects regression.

use serde::Serialize;

use crate::dispersion::doe::{Effect, full_factorial, main_effects};
use crate::dispersion::EvaluationError;
use crate::flight::{Environment, FlightOptions, Scenario, fly, qe_for_range};
use crate::quality::{Quality, STEPS};
use crate::rocket::{Imperfections, Misalignment, Rocket};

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

