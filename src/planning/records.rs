//! The stored documents, typed. The store keeps them as JSON text; this module is the one place
//! each is encoded and decoded, so that a renamed field fails to compile (or fails here, loudly),
//! never silently in a handler that reads it by a string key.
//!
//! The documents a request leaves (a goal, a surface, an evaluation's canonical inputs) are this
//! module's own types, not the wire's bodies: tolerant (an unknown field, one a later version
//! removed, is ignored; a field added since is `#[serde(default)]` with the meaning the rows
//! written before it had) and versioned (`"v"`, 1 for rows written before there was one). So a
//! change to the API never needs a migration of stored JSON. The core types inside them (the
//! scenario, the design, a mix) keep their own strictness: their fields are only ever added with
//! a default, never removed (docs/service.md, "Stored documents").

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::commands::{Evaluate, FitSurface, SetGoal, SheetSpec};
use super::error::PlanningError;
use super::sheets::GoalAnswer;
use crate::allocation::goal::{AreaKind, GoalSpec};
use crate::cost::CostTable;
use crate::dispersion::linear::LinearSurface;
use crate::dispersion::stats::impact::ImpactStatistic;
use crate::dispersion::surface::{CheckedSurface, Method, RunRole};
use crate::dispersion::{EvaluationRequest, EvaluationResult};
use crate::error::ValidationError;
use crate::flight::Scenario;
use crate::quality::QualityMix;
use crate::rocket::RocketDesign;
use crate::store::cost_tables::CostTableRow;
use crate::store::evaluations::{EvaluationRow, NewEvaluation};
use crate::store::goals::{GoalRow, Reason, SolutionRow};
use crate::store::jobs::JobRow;
use crate::store::listing::RunCounts;
use crate::store::rockets::RocketRow;
use crate::store::surfaces::SurfaceRow;

/// The model version in every cache key: bump it when a change to the physics changes the impacts,
/// so that stored answers are not served for a different model. A change to the statistics alone
/// is a new [`STATISTICS_VERSION`], also in every key.
pub const MODEL_VERSION: &str = "tolplan-model-4";

pub use crate::dispersion::stats::{STATISTICS_VERSION, StatisticsVersion};

/// The version of the documents this code writes.
pub const RECORD_VERSION: u32 = 1;

/// The version of a row written before documents carried one.
fn first_version() -> u32 {
    1
}

/// SHA-256 of `text`, in hex: the key of stored requests and designs.
pub fn sha256_hex(text: &str) -> String {
    Sha256::digest(text.as_bytes()).iter().map(|b| format!("{b:02x}")).collect()
}

/// The canonical inputs of an evaluation: everything its result depends on (stored as its request).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StoredRequest {
    #[serde(default = "first_version")]
    pub v: u32,
    pub model_version: String,
    /// The statistics its result is computed with (requests stored before there was one read as
    /// `tolplan-stats-1`).
    #[serde(default)]
    pub statistics_version: StatisticsVersion,
    #[serde(default)]
    pub rocket_id: Option<i64>,
    pub design: RocketDesign,
    pub scenario: Scenario,
    pub mix: QualityMix,
    pub samples: u64,
    pub seed: u64,
    /// A run that stops at this precision ([`Evaluate::precision`]); none before there were such.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub precision: Option<f64>,
    /// The impact statistics its result estimates with its control ([`Evaluate::statistics`]);
    /// none before there were such.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub statistics: Vec<ImpactStatistic>,
    /// It stops once its statistics are as precise as all its samples would make them
    /// ([`Evaluate::stop_when_as_precise`]); false before there were such.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub stop_when_as_precise: bool,
}

impl StoredRequest {
    /// The canonical request of `command` for `design`; the request's own rules are checked
    /// (fields as JSON paths of the API's body).
    pub fn new(command: &Evaluate, design: RocketDesign) -> Result<Self, ValidationError> {
        command.validate()?;
        Ok(Self {
            v: RECORD_VERSION,
            model_version: MODEL_VERSION.into(),
            statistics_version: STATISTICS_VERSION,
            rocket_id: command.rocket_id,
            design,
            scenario: command.scenario.clone(),
            mix: command.mix.clone(),
            samples: command.samples,
            seed: command.seed,
            precision: command.precision,
            statistics: command.statistics.clone(),
            stop_when_as_precise: command.stop_when_as_precise,
        })
    }

    /// Its submission to the store under `key` ([`Self::key`]) as `request_json` (its encoding):
    /// a run that may stop early is cut at its checks.
    pub fn submission<'a>(&self, key: &'a str, request_json: &'a str) -> NewEvaluation<'a> {
        NewEvaluation {
            key,
            request_json,
            samples: self.samples as i64,
            batch_samples: self.sized().then_some(crate::dispersion::sequential::CHECK_STEP as i64),
        }
    }

    pub fn engine_request(&self) -> EvaluationRequest {
        EvaluationRequest { scenario: self.scenario.clone(), mix: self.mix.clone(), samples: self.samples, seed: self.seed }
    }

    /// Whether it may stop before its `samples` ([`crate::dispersion::sequential`]).
    pub fn sized(&self) -> bool {
        self.precision.is_some() || self.stop_when_as_precise
    }

    /// SHA-256 of the canonical JSON (serde writes fields in declaration order, floats shortest
    /// round-trip), with the rocket as its full design so that equal designs share results. The
    /// document's version is not in it: it says how the inputs are written, not what they are.
    pub fn key(&self) -> String {
        let mut canonical = serde_json::json!({
            "model_version": self.model_version,
            "statistics_version": self.statistics_version,
            "design": self.design,
            "scenario": self.scenario,
            "mix": self.mix,
            "samples": self.samples,
            "seed": self.seed,
        });
        // Only where there is one, so that the keys of runs without stay what they were.
        if let Some(p) = self.precision {
            canonical["precision"] = p.into();
        }
        if !self.statistics.is_empty() {
            canonical["statistics"] = serde_json::to_value(&self.statistics).expect("statistics are plain data");
        }
        if self.stop_when_as_precise {
            canonical["stop_when_as_precise"] = true.into();
        }
        sha256_hex(&canonical.to_string())
    }
}

/// The method of a surface stored before there were two: the paper's.
fn method_before_linear() -> Method {
    Method::MonteCarlo
}

/// A surface's request as stored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurfaceDoc {
    #[serde(default = "first_version")]
    pub v: u32,
    #[serde(default)]
    pub rocket_id: Option<i64>,
    #[serde(default = "method_before_linear")]
    pub method: Method,
    #[serde(default)]
    pub scenario: Scenario,
    pub samples: u64,
    pub seed: u64,
}

impl From<&FitSurface> for SurfaceDoc {
    fn from(c: &FitSurface) -> Self {
        Self { v: RECORD_VERSION, rocket_id: c.rocket_id, method: c.method, scenario: c.scenario.clone(), samples: c.samples, seed: c.seed }
    }
}

impl From<SurfaceDoc> for FitSurface {
    fn from(d: SurfaceDoc) -> Self {
        Self { rocket_id: d.rocket_id, method: d.method, scenario: d.scenario, samples: d.samples, seed: d.seed }
    }
}

/// The cache key of a surface: the rocket (as its full design), the scenario, samples, seed and
/// model version. The error models (the spec limits, δ normal and φ uniform, no mean shift) and
/// the check plans are fixed by the code, so `MODEL_VERSION` covers them: a change to them is a
/// new model version.
pub fn surface_key(surface: &FitSurface, design: &RocketDesign) -> String {
    let mut canonical = serde_json::json!({ "kind": "surface-1", "model_version": MODEL_VERSION, "statistics_version": STATISTICS_VERSION, "design": design, "scenario": surface.scenario, "samples": surface.samples, "seed": surface.seed });
    // A Monte Carlo surface keeps the key it had before there were two methods.
    if surface.method == Method::Linear {
        canonical["method"] = serde_json::json!(surface.method);
    }
    sha256_hex(&canonical.to_string())
}

/// A goal's request as stored (the field names are those of the API's body, which rows written
/// before there were records of their own hold).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GoalDoc {
    #[serde(default = "first_version")]
    pub v: u32,
    #[serde(default)]
    pub name: Option<String>,
    pub cost_table_id: i64,
    /// Absent for a sheet goal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_area_m2: Option<f64>,
    #[serde(default)]
    pub area_kind: AreaKind,
    #[serde(default)]
    pub confidence: Option<f64>,
    #[serde(default)]
    pub rocket_id: Option<i64>,
    #[serde(default)]
    pub scenario: Scenario,
    pub samples: u64,
    pub seed: u64,
    #[serde(default)]
    pub confirm_seed: Option<u64>,
    /// None for goals stored before confirming runs could stop early: they fly all their samples.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confirm_precision: Option<f64>,
    #[serde(default, skip_serializing_if = "QualityMix::is_empty")]
    pub held: QualityMix,
    #[serde(default = "method_before_linear")]
    pub method: Method,
    /// A sheet goal's conditions and requirements or budget (none before there were sheets).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sheet: Option<SheetSpec>,
    /// The characteristics whose process was measured, with what the set showed (none before
    /// measured processes).
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub measured: std::collections::BTreeMap<String, super::commands::MeasuredPlan>,
}

impl From<&SetGoal> for GoalDoc {
    fn from(g: &SetGoal) -> Self {
        Self {
            v: RECORD_VERSION,
            name: Some(g.name.clone()),
            cost_table_id: g.cost_table_id,
            target_area_m2: g.sheet.is_none().then_some(g.spec.target_area_m2),
            area_kind: g.spec.area_kind,
            confidence: g.spec.confidence,
            rocket_id: g.surface.rocket_id,
            scenario: g.surface.scenario.clone(),
            samples: g.surface.samples,
            seed: g.surface.seed,
            confirm_seed: g.confirm_seed,
            confirm_precision: g.confirm_precision,
            held: g.spec.held.clone(),
            method: g.surface.method,
            sheet: g.sheet.clone(),
            measured: g.measured.clone(),
        }
    }
}

impl GoalDoc {
    /// The goal it records; `name` is the stored goal's (its own column).
    fn command(self, name: String) -> SetGoal {
        SetGoal {
            name,
            cost_table_id: self.cost_table_id,
            // A sheet goal has no target area; its spec carries the held qualities only.
            spec: GoalSpec {
                target_area_m2: self.target_area_m2.unwrap_or(0.0),
                area_kind: self.area_kind,
                confidence: self.confidence,
                held: self.held,
            },
            surface: FitSurface {
                rocket_id: self.rocket_id,
                method: self.method,
                scenario: self.scenario,
                samples: self.samples,
                seed: self.seed,
            },
            confirm_seed: self.confirm_seed,
            confirm_precision: self.confirm_precision,
            sheet: self.sheet,
            measured: self.measured,
        }
    }
}

/// Decodes one stored document; `what` names it in the error.
pub(crate) fn decode<T: DeserializeOwned>(text: &str, what: &str) -> Result<T, PlanningError> {
    serde_json::from_str(text).map_err(|e| PlanningError::Internal(format!("stored {what} does not decode: {e}")))
}

/// Encodes a document for the store.
pub(crate) fn encode<T: Serialize>(value: &T) -> Result<String, PlanningError> {
    serde_json::to_string(value).map_err(|e| PlanningError::Internal(format!("cannot encode: {e}")))
}

#[derive(Debug, Clone)]
pub struct RocketRecord {
    pub id: i64,
    pub created_at: String,
    pub design: RocketDesign,
}

impl RocketRecord {
    pub(crate) fn decode(row: RocketRow) -> Result<Self, PlanningError> {
        Ok(Self { id: row.id, created_at: row.created_at, design: decode(&row.design_json, "rocket design")? })
    }
}

#[derive(Debug, Clone)]
pub struct CostTableRecord {
    pub id: i64,
    pub name: String,
    pub version: i64,
    pub created_at: String,
    pub table: CostTable,
}

impl CostTableRecord {
    pub(crate) fn decode(row: CostTableRow) -> Result<Self, PlanningError> {
        Ok(Self {
            id: row.id,
            name: row.name,
            version: row.version,
            created_at: row.created_at,
            table: decode(&row.table_json, "cost table")?,
        })
    }
}

/// A measurement set's version, with the characteristics of its design (what its report reads).
#[derive(Debug, Clone)]
pub struct MeasurementSetRecord {
    pub id: i64,
    pub name: String,
    pub rocket_id: i64,
    pub version: i64,
    pub created_at: String,
    pub set: crate::capability::data::MeasurementSet,
    pub characteristics: Vec<crate::rocket::Characteristic>,
}

impl MeasurementSetRecord {
    pub(crate) fn decode(
        row: crate::store::measurements::MeasurementSetRow,
        characteristics: Vec<crate::rocket::Characteristic>,
    ) -> Result<Self, PlanningError> {
        Ok(Self {
            id: row.id,
            name: row.name,
            rocket_id: row.rocket_id,
            version: row.version,
            created_at: row.created_at,
            set: decode(&row.data_json, "measurement set")?,
            characteristics,
        })
    }
}

/// An evaluation with its newest job.
#[derive(Debug, Clone)]
pub struct EvaluationRecord {
    pub id: i64,
    pub created_at: String,
    pub request: StoredRequest,
    /// The summary, once every batch is done.
    pub result: Option<EvaluationResult>,
    pub job: Option<JobRow>,
    /// When its impacts were dropped by the retention policy, until a resubmission has flown them
    /// again (the result stays).
    pub impacts_pruned_at: Option<String>,
}

impl EvaluationRecord {
    pub(crate) fn decode(row: EvaluationRow, job: Option<JobRow>) -> Result<Self, PlanningError> {
        Ok(Self {
            id: row.id,
            created_at: row.created_at,
            request: decode(&row.request_json, "evaluation request")?,
            result: row.result_json.as_deref().map(|r| decode(r, "evaluation result")).transpose()?,
            job,
            impacts_pruned_at: row.impacts_pruned_at,
        })
    }
}

/// Which evaluation played which part in a surface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunLink {
    pub role: RunRole,
    pub evaluation_id: i64,
}

/// A fitted surface as stored: the fit with its check, and its runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurfaceResult {
    #[serde(flatten)]
    pub fit: CheckedSurface,
    /// Whether the additive model alone met the tolerance.
    pub additive_within_tolerance: bool,
    pub tolerance: f64,
    pub evaluations: Vec<RunLink>,
    /// A linear surface's derivatives and linearity check (what it was built from).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear: Option<LinearSurface>,
}

/// Where a surface stands.
#[derive(Debug, Clone)]
pub enum SurfaceState {
    Computing { runs_done: usize, runs_total: usize },
    Done(Box<SurfaceResult>),
}

#[derive(Debug, Clone)]
pub struct SurfaceRecord {
    pub id: i64,
    pub created_at: String,
    pub request: FitSurface,
    pub state: SurfaceState,
}

impl SurfaceRecord {
    pub(crate) fn decode_request(row: &SurfaceRow) -> Result<FitSurface, PlanningError> {
        decode::<SurfaceDoc>(&row.request_json, "surface request").map(FitSurface::from)
    }

    pub(crate) fn decode_result(row: &SurfaceRow) -> Result<Option<SurfaceResult>, PlanningError> {
        row.result_json.as_deref().map(|r| decode(r, "surface result")).transpose()
    }

    /// The surface of `row`; `runs` says how far its runs are, if it has no fit yet.
    pub(crate) fn decode(row: &SurfaceRow, runs: RunCounts) -> Result<Self, PlanningError> {
        let state = match Self::decode_result(row)? {
            Some(result) => SurfaceState::Done(Box::new(result)),
            None => SurfaceState::Computing { runs_done: runs.done as usize, runs_total: runs.total as usize },
        };
        Ok(SurfaceRecord { id: row.id, created_at: row.created_at.clone(), request: Self::decode_request(row)?, state })
    }
}

#[derive(Debug, Clone)]
pub struct GoalRecord {
    pub id: i64,
    pub name: String,
    pub created_at: String,
    pub cost_table_id: i64,
    pub surface_id: i64,
    pub request: SetGoal,
}

impl GoalRecord {
    pub(crate) fn decode(row: GoalRow) -> Result<Self, PlanningError> {
        Ok(Self {
            id: row.id,
            created_at: row.created_at,
            cost_table_id: row.cost_table_id,
            surface_id: row.surface_id,
            request: decode::<GoalDoc>(&row.request_json, "goal")?.command(row.name.clone()),
            name: row.name,
        })
    }
}

/// One step's level that changed between two versions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MixChange {
    pub step: String,
    pub from: String,
    pub to: String,
}

/// What changed against the version before (`previous_version` none for the first; then every
/// other field is absent).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Changes {
    pub previous_version: Option<i64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost_table_version_before: Option<i64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost_table_version_after: Option<i64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost_before: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost_after: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost_change: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feasible_before: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feasible_after: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mix_changes: Option<Vec<MixChange>>,
}

impl Changes {
    /// From `before` (its version, the table version it was solved on, and its solution) to `now`.
    pub fn between(before: Option<&SolutionRecord>, now: &GoalAnswer, table_version: i64) -> Self {
        let Some(b) = before else {
            return Changes::default();
        };
        let mix_changes = now
            .mix()
            .iter()
            .filter_map(|(step, level)| {
                let from = b.result.mix().get(step).cloned().unwrap_or_default();
                (&from != level).then(|| MixChange { step: step.clone(), from, to: level.clone() })
            })
            .collect();
        Changes {
            previous_version: Some(b.version),
            cost_table_version_before: Some(b.cost_table_version),
            cost_table_version_after: Some(table_version),
            cost_before: Some(b.result.cost()),
            cost_after: Some(now.cost()),
            cost_change: Some(now.cost() - b.result.cost()),
            feasible_before: Some(b.result.feasible()),
            feasible_after: Some(now.feasible()),
            mix_changes: Some(mix_changes),
        }
    }
}

/// One version of a goal's solution.
#[derive(Debug, Clone)]
pub struct SolutionRecord {
    pub goal_id: i64,
    pub version: i64,
    pub reason: Reason,
    pub created_at: String,
    pub cost_table_version: i64,
    pub changes: Changes,
    pub result: GoalAnswer,
    pub confirm_evaluation_id: Option<i64>,
    /// 0 on new inputs, then each correction round.
    pub round: i64,
}

impl SolutionRecord {
    pub(crate) fn decode(row: SolutionRow) -> Result<Self, PlanningError> {
        Ok(Self {
            goal_id: row.goal_id,
            version: row.version,
            reason: row.reason,
            created_at: row.created_at,
            cost_table_version: row.cost_table_version,
            changes: decode(&row.changes_json, "solution changes")?,
            result: decode(&row.solution_json, "solution")?,
            confirm_evaluation_id: row.confirm_evaluation_id,
            round: row.round,
        })
    }
}
