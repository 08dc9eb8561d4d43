//! What the planner is asked: plain commands with every value given (no wire defaults, no serde).
//! The API's request bodies ([`crate::service::api::requests`]) and the CLI's flags convert into
//! them; each command's `validate` checks its own rules, naming each field as the API's body does
//! (`target_area_m2`, `scenario.aim.range_m`, `held.nozzle`), so an error converted from either
//! side reads the same. What depends on a stored design (the mix's names, a limit the rocket cannot
//! fly at) is the planner's to check, with the design in hand.

use crate::allocation::goal::GoalSpec;
use crate::dispersion::EvaluationRequest;
use crate::dispersion::surface::Method;
use crate::error::ValidationError;
use crate::flight::Scenario;
use crate::quality::QualityMix;

/// Prefixes the field of a scenario's validation error with its place in a request body.
pub(crate) fn in_scenario(e: ValidationError) -> ValidationError {
    let scenario_fields = ["latitude_deg", "longitude_deg", "azimuth_deg", "site_altitude_m", "aim", "wind", "earth"];
    if scenario_fields.iter().any(|f| e.field == *f || e.field.starts_with(&format!("{f}."))) {
        ValidationError::new(format!("scenario.{}", e.field), e.rule)
    } else {
        e
    }
}

/// Prefixes a design's validation error with its place in a request body.
pub(crate) fn in_design(e: ValidationError) -> ValidationError {
    ValidationError::new(format!("design.{}", e.field), e.rule)
}

/// Prefixes the field of a flight check's validation error with its place in a request body: a
/// scenario's under `scenario.`, a characteristic's limit the rocket cannot fly at
/// ([`crate::dispersion::limits`]) under `design.`, since that is where the design enters.
pub(crate) fn in_request(e: ValidationError) -> ValidationError {
    if e.field.starts_with("characteristics") { in_design(e) } else { in_scenario(e) }
}

/// Fly `mix` as a Monte Carlo run of `samples` rockets.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluate {
    /// A stored rocket; the reference rocket when `None`.
    pub rocket_id: Option<i64>,
    pub scenario: Scenario,
    pub mix: QualityMix,
    pub samples: u64,
    pub seed: u64,
}

impl Evaluate {
    pub fn engine_request(&self) -> EvaluationRequest {
        EvaluationRequest { scenario: self.scenario.clone(), mix: self.mix.clone(), samples: self.samples, seed: self.seed }
    }

    pub fn validate(&self) -> Result<(), ValidationError> {
        self.engine_request().validate().map_err(in_scenario)
    }
}

/// Find the dispersion surface of a rocket in a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct FitSurface {
    pub rocket_id: Option<i64>,
    /// From the impact's derivatives, or from one Monte Carlo run per characteristic.
    pub method: Method,
    pub scenario: Scenario,
    /// Rockets per Monte Carlo run (a linear surface's fallback runs are sized to their precision,
    /// at least this).
    pub samples: u64,
    pub seed: u64,
}

impl FitSurface {
    /// The evaluation of one of the surface's runs.
    pub fn run(&self, mix: QualityMix) -> Evaluate {
        Evaluate { rocket_id: self.rocket_id, scenario: self.scenario.clone(), mix, samples: self.samples, seed: self.seed }
    }

    /// The scenario and sample count as an evaluation checks them (the mix is the design's to check;
    /// an empty one checks the rest).
    pub fn validate(&self) -> Result<(), ValidationError> {
        self.run(QualityMix::new()).validate()
    }
}

/// Longest goal name, characters.
pub const GOAL_NAME_MAX_CHARS: usize = 200;

/// Keep the cheapest mix of a cost table that meets a target on a surface, solved again whenever
/// the table changes, each solution confirmed by a Monte Carlo run.
#[derive(Debug, Clone, PartialEq)]
pub struct SetGoal {
    /// 1 to [`GOAL_NAME_MAX_CHARS`] characters, not all white space.
    pub name: String,
    pub cost_table_id: i64,
    pub spec: GoalSpec,
    /// The surface it is solved on; its `samples` are the confirming run's too.
    pub surface: FitSurface,
    /// Seed of the confirming run; `None` for the surface's (the same dice, which checks the
    /// surface's model). Another seed is an independent run, which checks the sampling error too.
    pub confirm_seed: Option<u64>,
}

impl SetGoal {
    pub fn validate(&self) -> Result<(), ValidationError> {
        self.spec.validate()?;
        self.spec.held.validate().map_err(|e| ValidationError::new(e.field.replacen("mix.", "held.", 1), e.rule))?;
        if self.name.trim().is_empty() || self.name.chars().count() > GOAL_NAME_MAX_CHARS {
            return Err(ValidationError::new("name", format!("must be 1 to {GOAL_NAME_MAX_CHARS} characters")));
        }
        self.surface.validate()
    }

    /// The confirming evaluation of a mix.
    pub fn confirmation(&self, mix: QualityMix) -> Evaluate {
        Evaluate { seed: self.confirm_seed.unwrap_or(self.surface.seed), ..self.surface.run(mix) }
    }
}
