//! The request bodies as clients post them: strict (`deny_unknown_fields`, so a misspelt field is
//! refused with its name, not ignored) and with the API's defaults (1000 rockets, seed 1, the
//! linear method). Each converts into a planning command ([`crate::planning::commands`]) with
//! `TryFrom`, which checks the command's rules; the fields keep their names through it, so a
//! problem's `field` is the body's JSON path. They serialize too: a stored goal or surface is shown
//! back in the body's shape, defaults filled in.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::allocation::goal::{AreaKind, GoalSpec};
use crate::allocation::requirements::Requirement;
use crate::cost::CostTable;
use crate::dispersion::surface::Method;
use crate::error::ValidationError;
use crate::flight::Aim;
use crate::flight::Scenario;
use crate::planning::commands::{ConditionSpec, Evaluate, FitSurface, SetGoal, SheetAsk, SheetSpec};
use crate::quality::QualityMix;
use crate::rocket::RocketDesign;

fn default_confirm_precision() -> Option<f64> {
    Some(crate::dispersion::sequential::DEFAULT_PRECISION)
}

fn default_samples() -> u64 {
    1000
}

fn default_seed() -> u64 {
    1
}

fn default_method() -> Method {
    Method::Linear
}

/// Whole numbers as JSON Schema counts them: `42` and `42.0` alike. The spec's `integer` is any
/// number without a fractional part (JSON Schema 2020-12, which OpenAPI 3.1 uses), while serde's
/// integers refuse `42.0`: without this, a body the spec allows was refused with 400.
mod whole {
    use serde::{Deserialize, Deserializer, de::Error};

    fn of<'de, D: Deserializer<'de>, T: TryFrom<i128>>(n: serde_json::Number) -> Result<T, D::Error> {
        let whole = n.as_i128().or_else(|| n.as_f64().filter(|f| f.fract() == 0.0 && f.abs() < 2f64.powi(64)).map(|f| f as i128));
        let value = whole.ok_or_else(|| D::Error::custom(format!("must be a whole number, not {n}")))?;
        T::try_from(value).map_err(|_| D::Error::custom(format!("{n} is out of range")))
    }

    pub fn u64<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        of::<D, u64>(serde_json::Number::deserialize(d)?)
    }

    pub fn i64<'de, D: Deserializer<'de>>(d: D) -> Result<i64, D::Error> {
        of::<D, i64>(serde_json::Number::deserialize(d)?)
    }

    pub fn opt_u64<'de, D: Deserializer<'de>>(d: D) -> Result<Option<u64>, D::Error> {
        Option::<serde_json::Number>::deserialize(d)?.map(of::<D, u64>).transpose()
    }

    pub fn opt_i64<'de, D: Deserializer<'de>>(d: D) -> Result<Option<i64>, D::Error> {
        Option::<serde_json::Number>::deserialize(d)?.map(of::<D, i64>).transpose()
    }
}

/// `POST /api/evaluations`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvaluationBody {
    /// A stored rocket; the reference rocket when absent.
    #[serde(default, deserialize_with = "whole::opt_i64")]
    pub rocket_id: Option<i64>,
    #[serde(default)]
    pub scenario: Scenario,
    /// Qualities, or `{"measured": set}` entries (the quality the set's data show).
    pub mix: crate::capability::mix::RequestMix,
    #[serde(default = "default_samples", deserialize_with = "whole::u64")]
    pub samples: u64,
    #[serde(default = "default_seed", deserialize_with = "whole::u64")]
    pub seed: u64,
}

impl EvaluationBody {
    /// The command, with the mix its measured entries resolved to (see
    /// [`crate::planning::Planner::resolve_mix`]).
    pub fn command(self, mix: QualityMix) -> Result<Evaluate, ValidationError> {
        let command = Evaluate::plain(self.rocket_id, self.scenario, mix, self.samples, self.seed);
        command.validate()?;
        Ok(command)
    }
}

/// `POST /api/surfaces`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceBody {
    #[serde(default, deserialize_with = "whole::opt_i64")]
    pub rocket_id: Option<i64>,
    /// `linear` (the default: impact derivatives, milliseconds) or `monte_carlo` (one run per
    /// characteristic, the paper's method).
    #[serde(default = "default_method")]
    pub method: Method,
    #[serde(default)]
    pub scenario: Scenario,
    #[serde(default = "default_samples", deserialize_with = "whole::u64")]
    pub samples: u64,
    #[serde(default = "default_seed", deserialize_with = "whole::u64")]
    pub seed: u64,
}

impl TryFrom<SurfaceBody> for FitSurface {
    type Error = ValidationError;

    fn try_from(b: SurfaceBody) -> Result<Self, ValidationError> {
        let command = FitSurface { rocket_id: b.rocket_id, method: b.method, scenario: b.scenario, samples: b.samples, seed: b.seed };
        command.validate()?;
        Ok(command)
    }
}

impl From<FitSurface> for SurfaceBody {
    fn from(c: FitSurface) -> Self {
        Self { rocket_id: c.rocket_id, method: c.method, scenario: c.scenario, samples: c.samples, seed: c.seed }
    }
}

/// `POST /api/optimisations`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalBody {
    /// Trimmed; "goal" when absent.
    #[serde(default)]
    pub name: Option<String>,
    #[serde(deserialize_with = "whole::i64")]
    pub cost_table_id: i64,
    /// The target on one area; or instead `requirements`, or `budget`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_area_m2: Option<f64>,
    #[serde(default)]
    pub area_kind: AreaKind,
    #[serde(default)]
    pub confidence: Option<f64>,
    #[serde(default, deserialize_with = "whole::opt_i64")]
    pub rocket_id: Option<i64>,
    #[serde(default)]
    pub scenario: Scenario,
    /// Rockets per Monte Carlo run of the surface and of the confirmation.
    #[serde(default = "default_samples", deserialize_with = "whole::u64")]
    pub samples: u64,
    #[serde(default = "default_seed", deserialize_with = "whole::u64")]
    pub seed: u64,
    /// Seed of the confirming run; by default the surface's.
    #[serde(default, deserialize_with = "whole::opt_u64")]
    pub confirm_seed: Option<u64>,
    /// An area goal's confirming run stops once its 95 % interval of the paper's area is this
    /// narrow (the half-width over the area), `samples` being the most it flies; `null` flies them
    /// all. By default [`crate::dispersion::sequential::DEFAULT_PRECISION`].
    #[serde(default = "default_confirm_precision")]
    pub confirm_precision: Option<f64>,
    /// The quality of each characteristic the cost table does not price.
    #[serde(default, skip_serializing_if = "QualityMix::is_empty")]
    pub held: QualityMix,
    /// How its surface is found: `linear` (the default) or `monte_carlo`.
    #[serde(default = "default_method")]
    pub method: Method,
    /// Requirements that must all hold, each in every condition or in those it names.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub requirements: Vec<Requirement>,
    /// The scenarios a sheet must hold in; by default the goal's own scenario, if it aims at a range.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub conditions: Vec<ConditionBody>,
    /// The best precision for a budget per rocket, instead of a target.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget: Option<BudgetBody>,
    /// Characteristics whose current process is measured: `{"nozzle": {"measured": set, "level":
    /// "LQ"}}`. Each may stay as measured (priced as `level`, with the target to hold at the goal's
    /// confidence, 95 % by default, given the data) or move to a level of the cost table.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub measured: BTreeMap<String, crate::capability::mix::MeasuredRef>,
}

/// One condition of a goal: the goal's scenario aimed at `range_m`, with its own site.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConditionBody {
    /// Unique within the goal; by default the range in km ("20 km").
    #[serde(default)]
    pub name: Option<String>,
    pub range_m: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub site_altitude_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub latitude_deg: Option<f64>,
    /// The propellant's temperature, °C: the design's motor at it, by its `motor.temperature`
    /// coefficients (refused when the design gives none, or outside their range).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub propellant_temp_c: Option<f64>,
}

/// A goal's budget: the measure to make best (its worst condition's) within `per_rocket`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BudgetBody {
    pub per_rocket: f64,
    /// A requirement's kind and shape (a box's length and width, a disk's radius); its limits are
    /// not read, except `max_fraction_of_range`, whose presence measures σ or PE per range.
    pub minimize: Requirement,
}

/// A condition's name when none is given: its range in km.
fn range_name(range_m: f64) -> String {
    format!("{} km", range_m / 1000.0)
}

/// The sheet of a goal body, if it asks for one; the body's rules that mix the two kinds of goal.
fn sheet_of(b: &GoalBody) -> Result<Option<SheetSpec>, ValidationError> {
    let ask = match (b.target_area_m2, b.requirements.is_empty(), &b.budget) {
        (Some(_), true, None) => {
            if !b.conditions.is_empty() {
                return Err(ValidationError::new("conditions", "apply to requirements or a budget, not to target_area_m2"));
            }
            return Ok(None);
        }
        (None, false, None) => SheetAsk::Requirements(b.requirements.clone()),
        (None, true, Some(budget)) => SheetAsk::Budget { per_rocket: budget.per_rocket, minimize: budget.minimize.clone() },
        (None, true, None) => {
            return Err(ValidationError::new("target_area_m2", "is required, unless the goal gives requirements or a budget"));
        }
        (Some(_), false, _) => {
            return Err(ValidationError::new("requirements", "cannot be given with target_area_m2: give one or the other"));
        }
        (Some(_), true, Some(_)) => {
            return Err(ValidationError::new("budget", "cannot be given with target_area_m2: give one or the other"));
        }
        (None, false, Some(_)) => return Err(ValidationError::new("budget", "cannot be given with requirements: give one or the other")),
    };
    if b.confidence.is_some() {
        return Err(ValidationError::new("confidence", "applies to target_area_m2 only"));
    }
    let conditions = if b.conditions.is_empty() {
        match b.scenario.aim {
            Aim::RangeM(r) => {
                vec![ConditionSpec {
                    name: range_name(r),
                    range_m: r,
                    scenario: b.scenario.clone(),
                    propellant_temp_c: None,
                    rocket_id: None,
                }]
            }
            _ => {
                return Err(ValidationError::new(
                    "conditions",
                    "are required when the scenario aims by elevation: a requirement per range needs the range",
                ));
            }
        }
    } else {
        b.conditions
            .iter()
            .map(|c| {
                let mut scenario = b.scenario.clone();
                scenario.aim = Aim::RangeM(c.range_m);
                if let Some(h) = c.site_altitude_m {
                    scenario.site_altitude_m = h;
                }
                if let Some(l) = c.latitude_deg {
                    scenario.latitude_deg = l;
                }
                let name = c.name.as_deref().map(str::trim).map_or_else(|| range_name(c.range_m), str::to_string);
                ConditionSpec { name, range_m: c.range_m, scenario, propellant_temp_c: c.propellant_temp_c, rocket_id: None }
            })
            .collect()
    };
    Ok(Some(SheetSpec { conditions, ask }))
}

impl TryFrom<GoalBody> for SetGoal {
    type Error = ValidationError;

    fn try_from(b: GoalBody) -> Result<Self, ValidationError> {
        let sheet = sheet_of(&b)?;
        // A sheet's goal surface is its first condition's.
        let scenario = sheet.as_ref().map_or(b.scenario, |s| s.conditions[0].scenario.clone());
        let command = SetGoal {
            name: b.name.as_deref().map(str::trim).unwrap_or("goal").to_string(),
            cost_table_id: b.cost_table_id,
            spec: GoalSpec {
                target_area_m2: b.target_area_m2.unwrap_or(0.0),
                area_kind: b.area_kind,
                confidence: b.confidence,
                held: b.held,
            },
            surface: FitSurface { rocket_id: b.rocket_id, method: b.method, scenario, samples: b.samples, seed: b.seed },
            confirm_seed: b.confirm_seed,
            confirm_precision: b.confirm_precision,
            sheet,
            measured: b
                .measured
                .into_iter()
                .map(|(k, source)| (k, crate::planning::commands::MeasuredPlan { source, resolved: None }))
                .collect(),
        };
        command.validate()?;
        Ok(command)
    }
}

impl From<SetGoal> for GoalBody {
    fn from(g: SetGoal) -> Self {
        let (requirements, budget, conditions) = match &g.sheet {
            None => (Vec::new(), None, Vec::new()),
            Some(s) => {
                let conditions = s
                    .conditions
                    .iter()
                    .map(|c| ConditionBody {
                        name: Some(c.name.clone()),
                        range_m: c.range_m,
                        site_altitude_m: Some(c.scenario.site_altitude_m),
                        latitude_deg: Some(c.scenario.latitude_deg),
                        propellant_temp_c: c.propellant_temp_c,
                    })
                    .collect();
                match &s.ask {
                    SheetAsk::Requirements(r) => (r.clone(), None, conditions),
                    SheetAsk::Budget { per_rocket, minimize } => {
                        (Vec::new(), Some(BudgetBody { per_rocket: *per_rocket, minimize: minimize.clone() }), conditions)
                    }
                }
            }
        };
        Self {
            name: Some(g.name),
            cost_table_id: g.cost_table_id,
            target_area_m2: g.sheet.is_none().then_some(g.spec.target_area_m2),
            area_kind: g.spec.area_kind,
            confidence: g.spec.confidence,
            rocket_id: g.surface.rocket_id,
            scenario: g.surface.scenario,
            samples: g.surface.samples,
            seed: g.surface.seed,
            confirm_seed: g.confirm_seed,
            confirm_precision: g.confirm_precision,
            held: g.spec.held,
            method: g.surface.method,
            requirements,
            conditions,
            budget,
            // The version the goal read, which it keeps.
            measured: g
                .measured
                .into_iter()
                .map(|(k, p)| {
                    let version = p.resolved.as_ref().map(|r| r.version).or(p.source.version);
                    (k, crate::capability::mix::MeasuredRef { version, ..p.source })
                })
                .collect(),
        }
    }
}

/// `POST /api/cost-tables` (JSON).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostTableBody {
    pub name: String,
    pub table: CostTable,
}

/// `PUT /api/cost-tables/{id}` (JSON).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostTableUpdate {
    pub table: CostTable,
}

/// Where a CSV body's name and currency come from (a JSON body carries its own).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvQuery {
    pub name: Option<String>,
    pub currency: Option<String>,
}

/// `GET /api/cost-tables/{id}/tradeoff`'s query.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TradeoffQuery {
    pub surface_id: i64,
    #[serde(default)]
    pub area_kind: AreaKind,
}

/// `POST /api/rockets`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RocketBody {
    pub design: RocketDesign,
}

/// `POST /api/surfaces/{id}/contributions`: a mix to break down.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContributionsBody {
    /// Qualities, or `{"measured": set}` entries (the quality the set's data show).
    pub mix: crate::capability::mix::RequestMix,
    /// A target area, m²: the answer says how probable it is that the lot meets it.
    #[serde(default)]
    pub target_area_m2: Option<f64>,
}

/// `POST /api/measurement-sets` (JSON): a named set of measured parts for a stored design.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasurementSetBody {
    pub name: String,
    #[serde(deserialize_with = "whole::i64")]
    pub rocket_id: i64,
    pub measurements: crate::capability::data::WireSet,
}

/// `PUT /api/measurement-sets/{id}` (JSON): the set's new data.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasurementSetUpdate {
    pub measurements: crate::capability::data::WireSet,
}

/// Where a CSV set's name and design come from (a JSON body carries its own).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasurementCsvQuery {
    pub name: Option<String>,
    pub rocket_id: Option<i64>,
}

/// `GET /api/measurement-sets/{id}?version=N`: an older version.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VersionQuery {
    pub version: Option<i64>,
}

/// `POST /api/imports/thrust-curve`'s query: the file's format, a name for a CSV's curve, and the
/// stored design to apply it to.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrustImportQuery {
    /// `eng` or `csv`; checked by the handler, so that a missing or unknown one is refused with
    /// the field.
    pub format: Option<String>,
    pub name: Option<String>,
    pub rocket_id: Option<i64>,
}
