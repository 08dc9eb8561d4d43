//! What the planner is asked: plain commands with every value given (no wire defaults, no serde).
//! The API's request bodies ([`crate::service::api::requests`]) and the CLI's flags convert into
//! them; each command's `validate` checks its own rules, naming each field as the API's body does
//! (`target_area_m2`, `scenario.aim.range_m`, `held.nozzle`), so an error converted from either
//! side reads the same. What depends on a stored design (the mix's names, a limit the rocket cannot
//! fly at) is the planner's to check, with the design in hand.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::allocation::goal::GoalSpec;
use crate::allocation::requirements::{Requirement, validate_measure};
use crate::dispersion::EvaluationRequest;
use crate::dispersion::stats::impact::ImpactStatistic;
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
    /// Stop at the first check whose 95 % interval of the paper's area is at most this wide, as a
    /// fraction of the area (half-width); `samples` is then the most it flies
    /// ([`crate::dispersion::sequential`]). `None`: fly all `samples`.
    pub precision: Option<f64>,
    /// The impact statistics whose control-variate estimates its result carries (a requirement
    /// sheet's confirming run: [`crate::dispersion::stats::impact`]); none for other runs.
    pub statistics: Vec<ImpactStatistic>,
    /// Stop at the first check at which every one of `statistics` is as precise, controlled, as
    /// all `samples` plain rockets would make it ([`crate::dispersion::sequential::Rule`]): a sheet's
    /// confirming run whose cells are all such statistics.
    pub stop_when_as_precise: bool,
}

impl Evaluate {
    /// A run of all `samples` rockets that states its plain and controlled summary only: no
    /// precision to stop at, no impact statistics.
    pub fn plain(rocket_id: Option<i64>, scenario: Scenario, mix: QualityMix, samples: u64, seed: u64) -> Self {
        Evaluate { rocket_id, scenario, mix, samples, seed, precision: None, statistics: Vec::new(), stop_when_as_precise: false }
    }

    pub fn engine_request(&self) -> EvaluationRequest {
        EvaluationRequest { scenario: self.scenario.clone(), mix: self.mix.clone(), samples: self.samples, seed: self.seed }
    }

    pub fn validate(&self) -> Result<(), ValidationError> {
        self.engine_request().validate().map_err(in_scenario)?;
        validate_precision(self.precision, "precision")
    }
}

/// A run's precision ([`Evaluate::precision`]): `None`, or a relative half-width in (0, 1).
pub fn validate_precision(precision: Option<f64>, field: &str) -> Result<(), ValidationError> {
    match precision {
        Some(p) if !(p.is_finite() && p > 0.0 && p < 1.0) => Err(ValidationError::new(
            field,
            format!("must be a number > 0 and < 1, the 95 % interval's half-width over the area (got {p})"),
        )),
        _ => Ok(()),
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
        Evaluate::plain(self.rocket_id, self.scenario.clone(), mix, self.samples, self.seed)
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
    /// The target on one area and the held qualities. A sheet goal's target is its `sheet`: only
    /// `held` is read then.
    pub spec: GoalSpec,
    /// The surface it is solved on (a sheet's first condition's); its `samples` are the confirming
    /// run's too.
    pub surface: FitSurface,
    /// Seed of the confirming run; `None` for the surface's (the same dice, which checks the
    /// surface's model). Another seed is an independent run, which checks the sampling error too.
    pub confirm_seed: Option<u64>,
    /// The precision an area goal's confirming run stops at ([`Evaluate::precision`]), `samples`
    /// being the most it flies; `None` flies them all. For a sheet goal any number means its run
    /// stops once its controlled PE, CEP and probabilities are as precise as all `samples` plain
    /// rockets would make them ([`Evaluate::stop_when_as_precise`]), where every requirement of
    /// the condition it flies is such a statistic; `None` flies them all there too.
    pub confirm_precision: Option<f64>,
    /// Requirements across conditions, or the best precision for a budget, instead of the target.
    pub sheet: Option<SheetSpec>,
    /// Characteristics whose current process is measured: each may stay as measured (in place of,
    /// and priced as, the cost table's level it names) or move to another of the table's levels.
    pub measured: BTreeMap<String, MeasuredPlan>,
}

/// A characteristic's measured process in a goal: where it was measured, and, once the planner
/// has read the set (at the goal's creation), the quality it shows and the Cp the plan counts on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeasuredPlan {
    pub source: crate::capability::mix::MeasuredRef,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolved: Option<MeasuredLevel>,
}

/// What a measured process offers a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeasuredLevel {
    pub version: i64,
    pub quality: crate::capability::report::MeasuredQuality,
    /// The Cp of the rms error at its one-sided upper confidence bound, at `confidence`.
    pub cp_bound: f64,
    /// Each measured characteristic's bound's confidence: c^(1/m) for m of them and the goal's
    /// confidence c (0.95 by default), so that all hold together with probability c.
    pub confidence: f64,
}

/// The name a measured process's level takes in a goal's table: `SQ (measured)`.
pub fn measured_level(level: &str) -> String {
    format!("{level} (measured)")
}

impl SetGoal {
    /// The cost table with each measured characteristic's current process in place of the level it
    /// names: at its bound's Cp and that level's price, named [`measured_level`]. The other levels
    /// stay on offer (a better one is an improvement). A name the table no longer has is refused
    /// with its field (`measured.<name>.level`).
    pub fn table_with_measured(&self, table: &crate::cost::CostTable) -> Result<crate::cost::CostTable, ValidationError> {
        let mut out = table.clone();
        for (name, plan) in &self.measured {
            let field = format!("measured.{name}");
            let Some(level) = &plan.source.level else {
                return Err(ValidationError::new(format!("{field}.level"), "name the cost table's level the current process prices as"));
            };
            let Some(step) = out.steps.iter_mut().find(|s| &s.step == name) else {
                return Err(ValidationError::new(
                    field,
                    "is not priced by the cost table: a measured process is an option among its levels",
                ));
            };
            let names: Vec<String> = step.levels.iter().map(|l| l.level.clone()).collect();
            let Some(priced) = step.levels.iter_mut().find(|l| &l.level == level) else {
                return Err(ValidationError::new(
                    format!("{field}.level"),
                    format!("{level:?} is not a level of {name} in the cost table ({})", names.join(", ")),
                ));
            };
            let Some(r) = &plan.resolved else { return Err(ValidationError::new(field, "its measurement set was not read")) };
            // The current process is what was measured: its level is the data's, at its price.
            *priced = crate::cost::CostLevel { level: measured_level(level), cp: r.cp_bound, cpk: None, cost: priced.cost };
        }
        Ok(out)
    }
}

/// Most conditions of a sheet: each is a surface of its own.
pub const MAX_CONDITIONS: usize = 12;

/// One scenario of a sheet goal: its name, the range it aims at, and its scenario (the goal's,
/// aimed at that range, with the condition's own site).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConditionSpec {
    pub name: String,
    pub range_m: f64,
    pub scenario: Scenario,
    /// The propellant's temperature, °C, when the condition sets one: the design's motor at that
    /// temperature ([`crate::rocket::RocketDesign::at_propellant_temp`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub propellant_temp_c: Option<f64>,
    /// The stored rocket of that derived design, which the planner adds when it stores the goal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rocket_id: Option<i64>,
}

/// What a sheet goal asks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SheetAsk {
    /// The cheapest mix meeting every requirement in every condition it names.
    Requirements(Vec<Requirement>),
    /// The mix of the best worst-condition `minimize` costing at most `per_rocket`.
    Budget { per_rocket: f64, minimize: Requirement },
}

/// A sheet goal's conditions and ask (docs/requirements.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SheetSpec {
    pub conditions: Vec<ConditionSpec>,
    pub ask: SheetAsk,
}

impl SheetSpec {
    /// The rules that need no surface: at least one and at most [`MAX_CONDITIONS`] conditions,
    /// named once each, at a finite range > 0; each requirement's fields and names; a budget
    /// finite and > 0 with a measure of its kind's fields.
    pub fn validate(&self) -> Result<(), ValidationError> {
        if self.conditions.is_empty() || self.conditions.len() > MAX_CONDITIONS {
            return Err(ValidationError::new("conditions", format!("must list 1 to {MAX_CONDITIONS} conditions")));
        }
        let names: Vec<&str> = self.conditions.iter().map(|c| c.name.as_str()).collect();
        for (i, c) in self.conditions.iter().enumerate() {
            if c.name.trim().is_empty() || c.name.chars().count() > 60 {
                return Err(ValidationError::new(format!("conditions[{i}].name"), "must be 1 to 60 characters"));
            }
            if names[..i].contains(&c.name.as_str()) {
                return Err(ValidationError::new(format!("conditions[{i}].name"), format!("{:?} is given twice", c.name)));
            }
            if !(c.range_m.is_finite() && c.range_m > 0.0) {
                return Err(ValidationError::new(format!("conditions[{i}].range_m"), "must be a finite number > 0"));
            }
            c.scenario.validate().map_err(|e| ValidationError::new(format!("conditions[{i}].{}", e.field), e.rule))?;
            if c.propellant_temp_c.is_some_and(|t| !t.is_finite()) {
                return Err(ValidationError::new(format!("conditions[{i}].propellant_temp_c"), "must be a finite number"));
            }
        }
        match &self.ask {
            SheetAsk::Requirements(list) => {
                if list.is_empty() {
                    return Err(ValidationError::new("requirements", "must list at least one requirement"));
                }
                for (i, r) in list.iter().enumerate() {
                    r.validate(&format!("requirements[{i}]"), &names)?;
                }
                if !self.conditions.iter().any(|c| list.iter().any(|r| r.applies_to(&c.name))) {
                    return Err(ValidationError::new("requirements", "no requirement applies to any condition"));
                }
                Ok(())
            }
            SheetAsk::Budget { per_rocket, minimize } => {
                if !(per_rocket.is_finite() && *per_rocket > 0.0) {
                    return Err(ValidationError::new("budget.per_rocket", "must be a finite number > 0"));
                }
                validate_measure(minimize, "budget.minimize", &names)
            }
        }
    }
}

impl SetGoal {
    pub fn validate(&self) -> Result<(), ValidationError> {
        match &self.sheet {
            None => self.spec.validate()?,
            Some(sheet) => sheet.validate()?,
        }
        self.spec.held.validate().map_err(|e| ValidationError::new(e.field.replacen("mix.", "held.", 1), e.rule))?;
        validate_precision(self.confirm_precision, "confirm_precision")
            .map_err(|e| ValidationError::new(e.field, format!("{}, or null to fly every sample", e.rule)))?;
        if self.name.trim().is_empty() || self.name.chars().count() > GOAL_NAME_MAX_CHARS {
            return Err(ValidationError::new("name", format!("must be 1 to {GOAL_NAME_MAX_CHARS} characters")));
        }
        self.surface.validate()
    }

    /// The surface of each condition, in order: a sheet's conditions' scenarios on the goal's
    /// rocket, method, samples and seed; the goal's one surface otherwise.
    pub fn surfaces(&self) -> Vec<FitSurface> {
        match &self.sheet {
            None => vec![self.surface.clone()],
            Some(sheet) => sheet
                .conditions
                .iter()
                .map(|c| FitSurface {
                    scenario: c.scenario.clone(),
                    rocket_id: c.rocket_id.or(self.surface.rocket_id),
                    ..self.surface.clone()
                })
                .collect(),
        }
    }

    /// The confirming evaluation of a mix on `surface` (one of [`Self::surfaces`]).
    pub fn confirmation_on(&self, surface: &FitSurface, mix: QualityMix) -> Evaluate {
        let precision = if self.sheet.is_none() { self.confirm_precision } else { None };
        Evaluate { seed: self.confirm_seed.unwrap_or(self.surface.seed), precision, ..surface.run(mix) }
    }

    /// The confirming evaluation of a mix on the goal's surface.
    pub fn confirmation(&self, mix: QualityMix) -> Evaluate {
        self.confirmation_on(&self.surface, mix)
    }
}
