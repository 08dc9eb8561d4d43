//! The request bodies as clients post them: strict (`deny_unknown_fields`, so a misspelt field is
//! refused with its name, not ignored) and with the API's defaults (1000 rockets, seed 1, the
//! linear method). Each converts into a planning command ([`crate::planning::commands`]) with
//! `TryFrom`, which checks the command's rules; the fields keep their names through it, so a
//! problem's `field` is the body's JSON path. They serialize too: a stored goal or surface is shown
//! back in the body's shape, defaults filled in.

use serde::{Deserialize, Serialize};

use crate::allocation::goal::{AreaKind, GoalSpec};
use crate::cost::CostTable;
use crate::dispersion::surface::Method;
use crate::error::ValidationError;
use crate::flight::Scenario;
use crate::planning::commands::{Evaluate, FitSurface, SetGoal};
use crate::quality::QualityMix;
use crate::rocket::RocketDesign;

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
    pub mix: QualityMix,
    #[serde(default = "default_samples", deserialize_with = "whole::u64")]
    pub samples: u64,
    #[serde(default = "default_seed", deserialize_with = "whole::u64")]
    pub seed: u64,
}

impl TryFrom<EvaluationBody> for Evaluate {
    type Error = ValidationError;

    fn try_from(b: EvaluationBody) -> Result<Self, ValidationError> {
        let command = Evaluate { rocket_id: b.rocket_id, scenario: b.scenario, mix: b.mix, samples: b.samples, seed: b.seed };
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
    pub target_area_m2: f64,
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
    /// The quality of each characteristic the cost table does not price.
    #[serde(default, skip_serializing_if = "QualityMix::is_empty")]
    pub held: QualityMix,
    /// How its surface is found: `linear` (the default) or `monte_carlo`.
    #[serde(default = "default_method")]
    pub method: Method,
}

impl TryFrom<GoalBody> for SetGoal {
    type Error = ValidationError;

    fn try_from(b: GoalBody) -> Result<Self, ValidationError> {
        let command = SetGoal {
            name: b.name.as_deref().map(str::trim).unwrap_or("goal").to_string(),
            cost_table_id: b.cost_table_id,
            spec: GoalSpec { target_area_m2: b.target_area_m2, area_kind: b.area_kind, confidence: b.confidence, held: b.held },
            surface: FitSurface { rocket_id: b.rocket_id, method: b.method, scenario: b.scenario, samples: b.samples, seed: b.seed },
            confirm_seed: b.confirm_seed,
        };
        command.validate()?;
        Ok(command)
    }
}

impl From<SetGoal> for GoalBody {
    fn from(g: SetGoal) -> Self {
        Self {
            name: Some(g.name),
            cost_table_id: g.cost_table_id,
            target_area_m2: g.spec.target_area_m2,
            area_kind: g.spec.area_kind,
            confidence: g.spec.confidence,
            rocket_id: g.surface.rocket_id,
            scenario: g.surface.scenario,
            samples: g.surface.samples,
            seed: g.surface.seed,
            confirm_seed: g.confirm_seed,
            held: g.spec.held,
            method: g.surface.method,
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
    pub mix: QualityMix,
}
