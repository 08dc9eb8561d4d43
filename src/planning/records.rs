//! The stored documents, typed. The store keeps them as JSON text; this module is the one place
//! each is encoded and decoded, so that a renamed field fails to compile (or fails here, loudly),
//! never silently in a handler that reads it by a string key.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::error::PlanningError;
use super::requests::{GoalBody, StoredRequest, SurfaceBody};
use crate::allocation::goal::Solution;
use crate::cost::CostTable;
use crate::dispersion::EvaluationResult;
use crate::dispersion::linear::LinearSurface;
use crate::dispersion::surface::{CheckedSurface, RunRole};
use crate::rocket::RocketDesign;
use crate::store::cost_tables::CostTableRow;
use crate::store::evaluations::EvaluationRow;
use crate::store::goals::{GoalRow, Reason, SolutionRow};
use crate::store::jobs::JobRow;
use crate::store::rockets::RocketRow;
use crate::store::surfaces::SurfaceRow;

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

/// An evaluation with its newest job.
#[derive(Debug, Clone)]
pub struct EvaluationRecord {
    pub id: i64,
    pub created_at: String,
    pub request: StoredRequest,
    /// The summary, once every batch is done.
    pub result: Option<EvaluationResult>,
    pub job: Option<JobRow>,
}

impl EvaluationRecord {
    pub(crate) fn decode(row: EvaluationRow, job: Option<JobRow>) -> Result<Self, PlanningError> {
        Ok(Self {
            id: row.id,
            created_at: row.created_at,
            request: decode(&row.request_json, "evaluation request")?,
            result: row.result_json.as_deref().map(|r| decode(r, "evaluation result")).transpose()?,
            job,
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
    pub request: SurfaceBody,
    pub state: SurfaceState,
}

impl SurfaceRecord {
    pub(crate) fn decode_request(row: &SurfaceRow) -> Result<SurfaceBody, PlanningError> {
        decode(&row.request_json, "surface request")
    }

    pub(crate) fn decode_result(row: &SurfaceRow) -> Result<Option<SurfaceResult>, PlanningError> {
        row.result_json.as_deref().map(|r| decode(r, "surface result")).transpose()
    }
}

#[derive(Debug, Clone)]
pub struct GoalRecord {
    pub id: i64,
    pub name: String,
    pub created_at: String,
    pub cost_table_id: i64,
    pub surface_id: i64,
    pub request: GoalBody,
}

impl GoalRecord {
    pub(crate) fn decode(row: GoalRow) -> Result<Self, PlanningError> {
        Ok(Self {
            id: row.id,
            name: row.name,
            created_at: row.created_at,
            cost_table_id: row.cost_table_id,
            surface_id: row.surface_id,
            request: decode(&row.request_json, "goal")?,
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
    pub fn between(before: Option<&SolutionRecord>, now: &Solution, table_version: i64) -> Self {
        let Some(b) = before else {
            return Changes::default();
        };
        let mix_changes = now
            .mix
            .iter()
            .filter_map(|(step, level)| {
                let from = b.result.mix.get(step).cloned().unwrap_or_default();
                (&from != level).then(|| MixChange { step: step.clone(), from, to: level.clone() })
            })
            .collect();
        Changes {
            previous_version: Some(b.version),
            cost_table_version_before: Some(b.cost_table_version),
            cost_table_version_after: Some(table_version),
            cost_before: Some(b.result.cost),
            cost_after: Some(now.cost),
            cost_change: Some(now.cost - b.result.cost),
            feasible_before: Some(b.result.feasible),
            feasible_after: Some(now.feasible),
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
    pub result: Solution,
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
