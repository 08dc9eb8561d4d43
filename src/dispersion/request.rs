//! What an evaluation is asked: the scenario, the quality mix, the error model's mean shifts, how
//! many rockets and the seed; and its validation where it enters.

use crate::error::{ValidationError, invalid};
use crate::flight::Scenario;
use crate::quality::{MAX_MEAN_SHIFT_DEG, MeanShifts, QualityMix};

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
            if !(v.is_finite() && v.abs() <= MAX_MEAN_SHIFT_DEG) {
                return invalid(field, format!("must be a finite angle within ±{MAX_MEAN_SHIFT_DEG}° (got {})", crate::error::Shown(v)));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_the_flight_cannot_use_are_refused_with_the_field() {
        let ok = EvaluationRequest {
            scenario: Scenario::default(),
            mix: QualityMix::uniform(crate::quality::Quality::Low),
            mean_shifts: MeanShifts { nozzle_deg: MAX_MEAN_SHIFT_DEG, ..MeanShifts::default() },
            samples: MIN_SAMPLES,
            seed: 0,
        };
        ok.validate().unwrap();
        let field = |r: EvaluationRequest| r.validate().unwrap_err().field;
        assert_eq!(
            field(EvaluationRequest { mean_shifts: MeanShifts { nozzle_deg: 1.5, ..MeanShifts::default() }, ..ok.clone() }),
            "mean_shifts.nozzle_deg"
        );
        assert_eq!(
            field(EvaluationRequest { mean_shifts: MeanShifts { warhead_deg: -5.0, ..MeanShifts::default() }, ..ok.clone() }),
            "mean_shifts.warhead_deg"
        );
        let at_qe = |q: f64| Scenario { aim: crate::flight::Aim::QeDeg(q), ..Scenario::default() };
        assert_eq!(field(EvaluationRequest { scenario: at_qe(5e-324), ..ok.clone() }), "aim.qe_deg");
        let tiny_cp = QualityMix { warhead_chamber: crate::quality::Quality::Cp(5e-324), ..ok.mix };
        assert_eq!(field(EvaluationRequest { mix: tiny_cp, ..ok.clone() }), "warhead_chamber");
        assert_eq!(field(EvaluationRequest { samples: MAX_SAMPLES + 1, ..ok }), "samples");
    }
}
