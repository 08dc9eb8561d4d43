//! Why an evaluation failed, and which of those failures are the caller's.

use super::runner::McError;
use super::stats::StatsError;
use crate::error::{Shown, ValidationError};
use crate::flight::scenario::MIN_QE_DEG;
use crate::flight::{AimError, FlightError};
use crate::rocket::Unit;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvaluationError {
    /// The request broke a rule of its own ([`super::EvaluationRequest::validate`]).
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    /// Laying the launcher for a target range failed (the range is out of reach, or a flight of the
    /// elevation search failed).
    #[error(transparent)]
    Aim(#[from] AimError),
    /// A single flight at the laid elevation failed: the ideal rocket's at the elevation the request
    /// gives, or one flown with [`super::Prepared::fly`]. (With a target range, the ideal rocket's
    /// failures belong to the aiming: [`EvaluationError::Aim`].)
    #[error("the flight at the laid elevation failed: {0}")]
    Flight(FlightError),
    /// The ideal rocket flies but not with a characteristic's error at one of its limits
    /// ([`super::limits`]).
    #[error(transparent)]
    AtLimit(Box<LimitFailure>),
    /// The flight of a rocket given its errors failed: one of the linear surface's perturbed
    /// flights (at 3σ of low quality, beyond the limits), or [`super::Prepared::fly`]'s. Not the
    /// ideal rocket's, nor its elevation's.
    #[error("the flight of a perturbed rocket failed: {0}")]
    Perturbed(FlightError),
    /// A sample's flight failed, or the run was cancelled.
    #[error(transparent)]
    MonteCarlo(#[from] McError),
    #[error(transparent)]
    Stats(#[from] StatsError),
    /// The impacts given for the statistics are not the run's whole set.
    #[error("{got} impacts given for a run of {expected} samples")]
    SampleCount { expected: u64, got: usize },
}

impl EvaluationError {
    /// What is the caller's fault, as the field and the rule it broke: an invalid request, a target
    /// range out of the rocket's reach in the scenario (`aim.range_m`), an elevation at which the
    /// ideal rocket cannot fly (`aim.qe_deg`), or a limit the rocket cannot fly at
    /// (`characteristics[i].usl`, a field of the design). `None` for a failure of the model or of
    /// the run.
    pub fn as_validation(&self) -> Option<ValidationError> {
        match self {
            EvaluationError::Invalid(e) => Some(e.clone()),
            EvaluationError::Aim(AimError::BeyondMaxRange { target_m, max_range_m }) => Some(ValidationError::new(
                "aim.range_m",
                format!(
                    "must be at most the rocket's maximum range in this scenario, {max_range_m:.0} m (got {} m)",
                    crate::error::Shown(target_m.round())
                ),
            )),
            EvaluationError::Aim(AimError::BelowMinRange { target_m, min_range_m }) => Some(ValidationError::new(
                "aim.range_m",
                format!(
                    "must be at least the rocket's range at the lowest elevation ({MIN_QE_DEG}°) in this scenario, {min_range_m:.0} m (got {target_m:.0} m)"
                ),
            )),
            EvaluationError::Flight(e) => {
                Some(ValidationError::new("aim.qe_deg", format!("the ideal rocket cannot fly at this elevation: {e}")))
            }
            EvaluationError::AtLimit(f) => Some(f.as_validation()),
            EvaluationError::Aim(_)
            | EvaluationError::Perturbed(_)
            | EvaluationError::MonteCarlo(_)
            | EvaluationError::Stats(_)
            | EvaluationError::SampleCount { .. } => None,
        }
    }
}

// The failure of a flight at a limit ([`super::limits`]), kept here so that the error does not
// import the module that flies.

/// Which specification limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Upper,
    Lower,
}

impl Side {
    /// The limit's field in a characteristic.
    pub fn field(self) -> &'static str {
        match self {
            Side::Upper => "usl",
            Side::Lower => "lsl",
        }
    }

    fn words(self) -> &'static str {
        match self {
            Side::Upper => "upper",
            Side::Lower => "lower",
        }
    }
}

/// Why the rocket at a limit cannot fly.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Failure {
    /// The flight model's own failure (stuck in the tube, no impact, the integration).
    #[error("{0}")]
    Flight(FlightError),
    /// The flight ended with an impact that is not a point on the ground.
    #[error("its impact is not a finite point (range {range_m} m, drift {drift_m} m)")]
    NonFinite { range_m: f64, drift_m: f64 },
}

/// The rocket with one characteristic's error at a limit, which cannot fly.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {}", self.field(), self.rule())]
pub struct LimitFailure {
    /// The characteristic's index in the design.
    pub characteristic: usize,
    pub name: String,
    pub side: Side,
    /// The limit, in `unit`.
    pub limit: f64,
    pub unit: Unit,
    /// A vector kind's roll angle φ, degrees.
    pub phi_deg: Option<f64>,
    pub failure: Failure,
}

impl LimitFailure {
    /// The field of the design it names: `characteristics[i].usl` or `.lsl`.
    pub fn field(&self) -> String {
        format!("characteristics[{}].{}", self.characteristic, self.side.field())
    }

    /// The rule, in words.
    pub fn rule(&self) -> String {
        let roll = self.phi_deg.map_or(String::new(), |phi| format!(" at roll angle {phi}°"));
        format!(
            "the ideal rocket flies, but not with {:?}'s error at its {} limit ({} {}{roll}): {}; narrow the limits or change the design",
            self.name,
            self.side.words(),
            Shown(self.limit),
            self.unit.as_str(),
            self.failure
        )
    }

    pub fn as_validation(&self) -> ValidationError {
        ValidationError::new(self.field(), self.rule())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_callers_faults_name_their_field() {
        let beyond = EvaluationError::Aim(AimError::BeyondMaxRange { target_m: 30_000.0, max_range_m: 20_400.4 });
        let v = beyond.as_validation().unwrap();
        assert_eq!(v.field, "aim.range_m");
        assert!(v.rule.contains("20400 m") && v.rule.contains("30000 m"), "{}", v.rule);
        let below = EvaluationError::Aim(AimError::BelowMinRange { target_m: 10.0, min_range_m: 1200.0 });
        let v = below.as_validation().unwrap();
        assert_eq!(v.field, "aim.range_m");
        assert!(v.rule.contains("1200 m") && v.rule.contains("10 m"), "{}", v.rule);
        assert_eq!(EvaluationError::Flight(FlightError::StuckInTube).as_validation().unwrap().field, "aim.qe_deg");
        let invalid = EvaluationError::Invalid(ValidationError::new("samples", "too many"));
        assert_eq!(invalid.as_validation(), Some(ValidationError::new("samples", "too many")));
    }

    #[test]
    fn failures_of_the_model_or_the_run_are_not_the_callers() {
        for e in [
            EvaluationError::Aim(AimError::NoConvergence),
            EvaluationError::Aim(AimError::Flight(FlightError::StuckInTube)),
            EvaluationError::Perturbed(FlightError::StuckInTube),
            EvaluationError::MonteCarlo(McError::Cancelled),
            EvaluationError::MonteCarlo(McError::Flight { sample: 3, error: FlightError::NoImpact(300.0) }),
            EvaluationError::Stats(StatsError::NonFinite),
            EvaluationError::SampleCount { expected: 10, got: 9 },
        ] {
            assert_eq!(e.as_validation(), None, "{e}");
        }
    }
}
