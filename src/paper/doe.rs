//! The paper's DOE (Tables 5–6): a full two-level factorial over the errors' δ and φ, each run one
//! flight of the 13.7 km trajectory, and its main-effects regression.

use std::sync::Arc;

use serde::Serialize;

use crate::dispersion::doe::{Effect, full_factorial, main_effects};
use crate::dispersion::{EvaluationError, EvaluationRequest, Prepared};
use crate::flight::{Aim, FlightOptions, Scenario};
use crate::quality::{Quality, QualityMix};
use crate::rocket::calibration::REFERENCE_RANGE_M;
use crate::rocket::{ErrorValue, Imperfections, Misalignment, Rocket};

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

/// Runs in the full factorial of seven two-level factors.
const DOE_RUNS: u64 = 1 << DOE_FACTORS.len();

/// Runs the DOE: every run is one flight, at the elevation laid for the ideal rocket at 13.7 km.
pub fn doe(rocket: &Rocket, opts: &FlightOptions) -> Result<Doe, EvaluationError> {
    use rayon::prelude::*;
    // The pipeline lays the launcher; the request's mix and seed are unused, since the DOE gives
    // each flight its errors itself.
    let request = EvaluationRequest {
        scenario: Scenario { aim: Aim::RangeM(REFERENCE_RANGE_M), ..Scenario::default() },
        mix: QualityMix::uniform(&rocket.characteristics, Quality::Low),
        samples: DOE_RUNS,
        seed: 0,
    };
    let prepared = Prepared::new(Arc::new(rocket.clone()), request, *opts)?;
    // The paper's four, by name, in its order.
    let index = |name: &str| {
        rocket.characteristic(name).ok_or_else(|| {
            EvaluationError::Invalid(crate::error::ValidationError::new(
                "design",
                format!("the DOE needs the paper's characteristic {name:?}"),
            ))
        })
    };
    let ks = [index("warhead")?, index("warhead_chamber")?, index("propellant")?, index("nozzle")?];
    let sigma = |k: usize| Quality::Low.sigma(&rocket.characteristics[ks[k]]);
    let design = full_factorial(DOE_FACTORS.len());
    let flights: Vec<(f64, f64)> = design
        .par_iter()
        .map(|l| {
            let delta = |k: usize, level: f64| sigma(k) * if level > 0.0 { 2.0 } else { 1.0 };
            let phi = |level: f64| if level > 0.0 { 90.0 } else { 0.0 };
            let m = [
                Misalignment::from_deg(delta(0, l[0]), 0.0),
                Misalignment::from_deg(delta(1, l[1]), phi(l[4])),
                Misalignment::from_deg(delta(2, l[2]), phi(l[5])),
                Misalignment::from_deg(delta(3, l[3]), phi(l[6])),
            ];
            let imp = ks.iter().zip(m).fold(Imperfections::none(), |imp, (&k, m)| imp.with(k, ErrorValue::Vector(m)));
            prepared.fly(&imp).map(|impact| (impact.range_m, impact.drift_m))
        })
        .collect::<Result<_, _>>()?;
    let range: Vec<f64> = flights.iter().map(|f| f.0).collect();
    let drift: Vec<f64> = flights.iter().map(|f| f.1).collect();
    let fit = |y: &[f64]| main_effects(&DOE_FACTORS, &design, y).unwrap_or_default();
    Ok(Doe { levels: DOE_LEVELS, range: fit(&range), drift: fit(&drift) })
}

/// The largest factor by |coefficient| (intercept excluded).
pub fn largest_factor(effects: &[Effect]) -> Option<&Effect> {
    effects.iter().skip(1).max_by(|a, b| a.coefficient.abs().total_cmp(&b.coefficient.abs()))
}
