//! What an evaluation is asked: the scenario, the quality of each characteristic (with its centring),
//! how many rockets and the seed; and its validation where it enters. The mix is checked against the
//! design's characteristics when the run is prepared ([`super::Prepared::new`]).

use crate::error::{ValidationError, invalid};
use crate::flight::Scenario;
use crate::quality::QualityMix;

/// Fewest samples of an evaluation (the statistics need four).
pub const MIN_SAMPLES: u64 = 4;
/// Most samples of an evaluation.
pub const MAX_SAMPLES: u64 = 100_000;

/// What to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluationRequest {
    pub scenario: Scenario,
    pub mix: QualityMix,
    pub samples: u64,
    pub seed: u64,
}

impl EvaluationRequest {
    /// What can be checked without the design: the scenario, each Cp, the sample count.
    pub fn validate(&self) -> Result<(), ValidationError> {
        self.scenario.validate()?;
        self.mix.validate()?;
        if !(MIN_SAMPLES..=MAX_SAMPLES).contains(&self.samples) {
            return invalid("samples", format!("must be between {MIN_SAMPLES} and {MAX_SAMPLES} (got {})", self.samples));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quality::Quality;
    use crate::rocket::reference_design;

    #[test]
    fn numbers_the_flight_cannot_use_are_refused_with_the_field() {
        let ok = EvaluationRequest {
            scenario: Scenario::default(),
            mix: QualityMix::uniform(&reference_design().characteristics, Quality::Low),
            samples: MIN_SAMPLES,
            seed: 0,
        };
        ok.validate().unwrap();
        let field = |r: EvaluationRequest| r.validate().unwrap_err().field;
        let at_qe = |q: f64| Scenario { aim: crate::flight::Aim::QeDeg(q), ..Scenario::default() };
        assert_eq!(field(EvaluationRequest { scenario: at_qe(5e-324), ..ok.clone() }), "aim.qe_deg");
        let tiny_cp = ok.mix.clone().with("warhead_chamber", Quality::Cp(5e-324));
        assert_eq!(field(EvaluationRequest { mix: tiny_cp, ..ok.clone() }), "mix.warhead_chamber");
        assert_eq!(field(EvaluationRequest { samples: MAX_SAMPLES + 1, ..ok }), "samples");
    }
}
