//! What an evaluation is asked: the scenario, the quality mix, the error model's mean shifts, how
//! many rockets and the seed; and its validation where it enters.

use crate::error::{ValidationError, invalid};
use crate::flight::Scenario;
use crate::quality::{MeanShifts, QualityMix};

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
