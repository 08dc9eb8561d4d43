//! The body of `POST /api/evaluations`, its validation, and its cache key.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::dispersion::EvaluationRequest;
use crate::error::ValidationError;
use crate::flight::Scenario;
use crate::quality::{MeanShifts, QualityMix};
use crate::rocket::RocketDesign;

/// The model version in every cache key: bump it when a change to the physics or the statistics
/// changes results, so that stored answers are not served for a different model.
pub const MODEL_VERSION: &str = "tolplan-model-2";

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

/// What a client posts.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvaluationBody {
    /// A stored rocket; the reference rocket when absent.
    #[serde(default)]
    pub rocket_id: Option<i64>,
    #[serde(default)]
    pub scenario: Scenario,
    pub mix: QualityMix,
    #[serde(default)]
    pub mean_shifts: MeanShifts,
    #[serde(default = "default_samples")]
    pub samples: u64,
    #[serde(default = "default_seed")]
    pub seed: u64,
}

/// The canonical inputs of an evaluation: everything its result depends on.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StoredRequest {
    pub model_version: String,
    pub rocket_id: Option<i64>,
    pub design: RocketDesign,
    pub scenario: Scenario,
    pub mix: QualityMix,
    pub mean_shifts: MeanShifts,
    pub samples: u64,
    pub seed: u64,
}

impl StoredRequest {
    pub fn new(body: &EvaluationBody, design: RocketDesign) -> Result<Self, ValidationError> {
        let req = Self {
            model_version: MODEL_VERSION.into(),
            rocket_id: body.rocket_id,
            design,
            scenario: body.scenario.clone(),
            mix: body.mix,
            mean_shifts: body.mean_shifts,
            samples: body.samples,
            seed: body.seed,
        };
        req.engine_request().validate()?;
        Ok(req)
    }

    pub fn engine_request(&self) -> EvaluationRequest {
        EvaluationRequest {
            scenario: self.scenario.clone(),
            mix: self.mix,
            mean_shifts: self.mean_shifts,
            samples: self.samples,
            seed: self.seed,
        }
    }

    /// SHA-256 of the canonical JSON (serde writes fields in declaration order, floats shortest
    /// round-trip), with the rocket as its full design so that equal designs share results.
    pub fn key(&self) -> String {
        let canonical = serde_json::json!({
            "model_version": self.model_version,
            "design": self.design,
            "scenario": self.scenario,
            "mix": self.mix,
            "mean_shifts": self.mean_shifts,
            "samples": self.samples,
            "seed": self.seed,
        });
        sha256_hex(&canonical.to_string())
    }
}
