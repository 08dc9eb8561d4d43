//! Evaluating a quality mix: lay the launcher for the ideal rocket, fly the imperfect ones, and
//! summarise their impacts.

use std::sync::atomic::AtomicBool;

use serde::Serialize;

use super::runner::{ImpactSample, McError, MonteCarlo, run};
use super::stats::{Dispersion, StatsError, dispersion};
use crate::error::{ValidationError, invalid};
use crate::flight::{Aim, AimError, Environment, FlightOptions, Impact, Scenario, fly, qe_for_range};
use crate::quality::{MeanShifts, QualityMix};
use crate::rocket::{Imperfections, Rocket};

/// Fewest samples of an evaluation (the statistics need four).
pub const MIN_SAMPLES: u64 = 4;
/// Most samples of an evaluation.
pub const MAX_SAMPLES: u64 = 100_000;

/// What to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluationRequest {
    pub scenario: Scenario,
    pub mix: QualityMix,
    pub mean_shifts: MeanShifts,
    pub samples: u64,
    pub seed: u64,
}

impl EvaluationRequest {
    pub fn validate(&self) -> Result<(), ValidationError> {
        self.scenario.validate()?;
        self.mix.validate()?;
        if !(MIN_SAMPLES..=MAX_SAMPLES).contains(&self.samples) {
            return invalid("samples", format!("must be between {MIN_SAMPLES} and {MAX_SAMPLES} (got {})", self.samples));
        }
        for (field, v) in [
            ("mean_shifts.warhead_deg", self.mean_shifts.warhead_deg),
            ("mean_shifts.warhead_chamber_deg", self.mean_shifts.warhead_chamber_deg),
            ("mean_shifts.propellant_deg", self.mean_shifts.propellant_deg),
            ("mean_shifts.nozzle_deg", self.mean_shifts.nozzle_deg),
        ] {
            if !(v.is_finite() && v.abs() <= 5.0) {
                return invalid(field, format!("must be a finite angle within ±5° (got {v})"));
            }
        }
        Ok(())
    }
}

/// The answer: the dispersion of the mix, and every impact.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    pub mix: QualityMix,
    pub samples: u64,
    pub seed: u64,
    pub qe_deg: f64,
    /// Where the ideal rocket lands at that elevation.
    pub ideal: Impact,
    pub dispersion: Dispersion,
    pub impacts: Vec<ImpactSample>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvaluationError {
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    #[error(transparent)]
    Aim(#[from] AimError),
    #[error(transparent)]
    MonteCarlo(#[from] McError),
    #[error(transparent)]
    Stats(#[from] StatsError),
}

/// The elevation that lays the launcher for the scenario's aim.
pub fn lay(rocket: &Rocket, env: &Environment, aim: Aim, opts: &FlightOptions) -> Result<f64, AimError> {
    match aim {
        Aim::QeDeg(q) => Ok(q.to_radians()),
        Aim::RangeM(r) => qe_for_range(rocket, env, r, opts),
    }
}

/// Evaluates `req` for `rocket`, with `progress(samples done)` and cancellation.
pub fn evaluate(
    rocket: &Rocket,
    req: &EvaluationRequest,
    opts: &FlightOptions,
    progress: &(dyn Fn(u64) + Sync),
    cancel: &AtomicBool,
) -> Result<Evaluation, EvaluationError> {
    req.validate()?;
    let env = Environment::new(&req.scenario)?;
    let qe_rad = lay(rocket, &env, req.scenario.aim, opts)?;
    let ideal = fly(rocket, &Imperfections::none(), &env, qe_rad, opts).map_err(AimError::from)?.impact;
    let mc = MonteCarlo {
        rocket,
        env: &env,
        qe_rad,
        sigmas_rad: req.mix.sigmas_rad(),
        shifts_rad: req.mean_shifts.radians(),
        seed: req.seed,
        options: *opts,
    };
    let impacts = run(&mc, 0..req.samples, progress, cancel)?;
    let range: Vec<f64> = impacts.iter().map(|s| s.range_m).collect();
    let drift: Vec<f64> = impacts.iter().map(|s| s.drift_m).collect();
    Ok(Evaluation {
        mix: req.mix,
        samples: req.samples,
        seed: req.seed,
        qe_deg: qe_rad.to_degrees(),
        ideal,
        dispersion: dispersion(&range, &drift)?,
        impacts,
    })
}
