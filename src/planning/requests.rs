//! What clients ask the planner for, and the canonical inputs under which it is stored: an
//! evaluation (a mix flown as a Monte Carlo run), a dispersion surface, and a goal. The cache keys
//! are SHA-256 hashes of the canonical inputs.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::allocation::goal::{AreaKind, GoalSpec};
use crate::dispersion::EvaluationRequest;
use crate::dispersion::surface::Method;
use crate::error::ValidationError;
use crate::flight::Scenario;
use crate::quality::QualityMix;
use crate::rocket::RocketDesign;

/// The model version in every cache key: bump it when a change to the physics changes the impacts,
/// so that stored answers are not served for a different model. A change to the statistics alone
/// is a new [`STATISTICS_VERSION`], also in every key.
pub const MODEL_VERSION: &str = "tolplan-model-4";

pub use crate::dispersion::stats::{STATISTICS_VERSION, StatisticsVersion};

pub(crate) fn default_samples() -> u64 {
    1000
}

pub(crate) fn default_seed() -> u64 {
    1
}

/// SHA-256 of `text`, in hex: the key of stored requests and designs.
pub fn sha256_hex(text: &str) -> String {
    Sha256::digest(text.as_bytes()).iter().map(|b| format!("{b:02x}")).collect()
}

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

/// An evaluation as a client posts it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvaluationBody {
    /// A stored rocket; the reference rocket when absent.
    #[serde(default)]
    pub rocket_id: Option<i64>,
    #[serde(default)]
    pub scenario: Scenario,
    pub mix: QualityMix,
    #[serde(default = "default_samples")]
    pub samples: u64,
    #[serde(default = "default_seed")]
    pub seed: u64,
}

/// The canonical inputs of an evaluation: everything its result depends on.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StoredRequest {
    pub model_version: String,
    /// The statistics its result is computed with (requests stored before there was one read as
    /// `tolplan-stats-1`).
    #[serde(default)]
    pub statistics_version: StatisticsVersion,
    pub rocket_id: Option<i64>,
    pub design: RocketDesign,
    pub scenario: Scenario,
    pub mix: QualityMix,
    pub samples: u64,
    pub seed: u64,
}

impl StoredRequest {
    /// The canonical request of `body` for `design`; the request's own rules are checked (fields as
    /// JSON paths of the body).
    pub fn new(body: &EvaluationBody, design: RocketDesign) -> Result<Self, ValidationError> {
        let req = Self {
            model_version: MODEL_VERSION.into(),
            statistics_version: STATISTICS_VERSION,
            rocket_id: body.rocket_id,
            design,
            scenario: body.scenario.clone(),
            mix: body.mix.clone(),
            samples: body.samples,
            seed: body.seed,
        };
        req.engine_request().validate().map_err(in_scenario)?;
        Ok(req)
    }

    pub fn engine_request(&self) -> EvaluationRequest {
        EvaluationRequest { scenario: self.scenario.clone(), mix: self.mix.clone(), samples: self.samples, seed: self.seed }
    }

    /// SHA-256 of the canonical JSON (serde writes fields in declaration order, floats shortest
    /// round-trip), with the rocket as its full design so that equal designs share results.
    pub fn key(&self) -> String {
        let canonical = serde_json::json!({
            "model_version": self.model_version,
            "statistics_version": self.statistics_version,
            "design": self.design,
            "scenario": self.scenario,
            "mix": self.mix,
            "samples": self.samples,
            "seed": self.seed,
        });
        sha256_hex(&canonical.to_string())
    }
}

fn default_method() -> Method {
    Method::Linear
}

/// A dispersion surface as a client posts it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceBody {
    #[serde(default)]
    pub rocket_id: Option<i64>,
    /// `linear` (the default: impact derivatives, milliseconds) or `monte_carlo` (one run per
    /// characteristic, the paper's method). Surfaces stored before there were two are Monte Carlo
    /// ones (migration 0005 writes it into their requests).
    #[serde(default = "default_method")]
    pub method: Method,
    #[serde(default)]
    pub scenario: Scenario,
    #[serde(default = "default_samples")]
    pub samples: u64,
    #[serde(default = "default_seed")]
    pub seed: u64,
}

impl SurfaceBody {
    /// The cache key: the rocket (as its full design), the scenario, samples, seed and model
    /// version. The error models (the spec limits, δ normal and φ uniform, no mean shift) and the
    /// check plans are fixed by the code, so `MODEL_VERSION` covers them: a change to them is a new
    /// model version.
    pub fn key(&self, design: &RocketDesign) -> String {
        let mut canonical = serde_json::json!({ "kind": "surface-1", "model_version": MODEL_VERSION, "statistics_version": STATISTICS_VERSION, "design": design, "scenario": self.scenario, "samples": self.samples, "seed": self.seed });
        // A Monte Carlo surface keeps the key it had before there were two methods.
        if self.method == Method::Linear {
            canonical["method"] = serde_json::json!(self.method);
        }
        sha256_hex(&canonical.to_string())
    }

    /// The evaluation of one of the surface's runs.
    pub fn run(&self, mix: QualityMix) -> EvaluationBody {
        EvaluationBody { rocket_id: self.rocket_id, scenario: self.scenario.clone(), mix, samples: self.samples, seed: self.seed }
    }

    /// The scenario and sample count as an evaluation checks them.
    pub fn validate(&self) -> Result<(), ValidationError> {
        // The mix is the design's to check; an empty one checks the rest.
        EvaluationRequest { scenario: self.scenario.clone(), mix: QualityMix::new(), samples: self.samples, seed: self.seed }
            .validate()
            .map_err(in_scenario)
    }
}

/// A goal as posted.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalBody {
    #[serde(default)]
    pub name: Option<String>,
    pub cost_table_id: i64,
    pub target_area_m2: f64,
    #[serde(default)]
    pub area_kind: AreaKind,
    #[serde(default)]
    pub confidence: Option<f64>,
    #[serde(default)]
    pub rocket_id: Option<i64>,
    #[serde(default)]
    pub scenario: Scenario,
    /// Rockets per Monte Carlo run of the surface and of the confirmation.
    #[serde(default = "default_samples")]
    pub samples: u64,
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Seed of the confirming run; by default the surface's (the same dice, which checks the
    /// surface's model). Another seed is an independent run, which checks the sampling error too.
    #[serde(default)]
    pub confirm_seed: Option<u64>,
    /// The quality of each characteristic the cost table does not price.
    #[serde(default, skip_serializing_if = "QualityMix::is_empty")]
    pub held: QualityMix,
    /// How its surface is found: `linear` (the default) or `monte_carlo`.
    #[serde(default = "default_method")]
    pub method: Method,
}

/// Longest goal name, characters.
pub const GOAL_NAME_MAX_CHARS: usize = 200;

impl GoalBody {
    pub fn spec(&self) -> GoalSpec {
        GoalSpec { target_area_m2: self.target_area_m2, area_kind: self.area_kind, confidence: self.confidence, held: self.held.clone() }
    }

    pub fn surface(&self) -> SurfaceBody {
        SurfaceBody {
            rocket_id: self.rocket_id,
            method: self.method,
            scenario: self.scenario.clone(),
            samples: self.samples,
            seed: self.seed,
        }
    }

    /// The name to store: trimmed, "goal" when absent.
    pub fn name(&self) -> Result<&str, ValidationError> {
        let name = self.name.as_deref().map(str::trim).unwrap_or("goal");
        if name.is_empty() || name.chars().count() > GOAL_NAME_MAX_CHARS {
            return Err(ValidationError::new("name", format!("must be 1 to {GOAL_NAME_MAX_CHARS} characters")));
        }
        Ok(name)
    }

    pub fn validate(&self) -> Result<(), ValidationError> {
        self.spec().validate()?;
        self.held.validate().map_err(|e| ValidationError::new(e.field.replacen("mix.", "held.", 1), e.rule))?;
        self.name()?;
        self.surface().validate()
    }

    /// The confirming evaluation of a mix.
    pub fn confirmation(&self, mix: QualityMix) -> EvaluationBody {
        EvaluationBody { seed: self.confirm_seed.unwrap_or(self.seed), ..self.surface().run(mix) }
    }
}
