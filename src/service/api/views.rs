//! The API's answers: one `Serialize` type per response body, built from what the planner returns.
//! A handler returns one of these; none renders JSON by hand, and the states the API names are
//! enums here, not strings chosen in a handler. `openapi.yaml` describes the same shapes, and
//! `tests/api/openapi.rs` holds real responses to it.

use std::collections::BTreeMap;

use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};

use crate::allocation::goal::{AreaKind, NamedMix, Verdict};
use crate::cost::CostTable;
use crate::dispersion::EvaluationResult;
use crate::dispersion::surface::{Contribution, Method};
use crate::flight::Scenario;
use crate::planning::records::{
    Changes, CostTableRecord, EvaluationRecord, GoalRecord, RocketRecord, SolutionRecord, SurfaceRecord, SurfaceResult, SurfaceState,
};
use crate::planning::sheets::{GoalAnswer, SheetVerdict};
use crate::planning::{ConfirmationState, GoalStatus, JobRow, JobState, Reason, SolutionStatus, Tradeoff, now_s};
use crate::quality::QualityMix;
use crate::rocket::{Rocket, RocketDesign};
use crate::service::api::requests::{GoalBody, SurfaceBody};

/// A job, with its progress and an estimate of the time left.
#[derive(Debug, Clone, Serialize)]
pub struct JobView {
    pub id: i64,
    pub evaluation_id: i64,
    pub state: JobState,
    pub samples_total: i64,
    pub samples_done: i64,
    pub attempts: i64,
    pub error: Option<String>,
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
    /// samples_done / samples_total.
    pub progress: f64,
    /// From the rate so far since the job started; none until a batch has committed, 0 once done.
    pub seconds_left: Option<f64>,
}

impl From<JobRow> for JobView {
    fn from(job: JobRow) -> JobView {
        let progress = if job.samples_total > 0 { job.samples_done as f64 / job.samples_total as f64 } else { 0.0 };
        let seconds_left = match (job.started_at_s, job.state) {
            (Some(start), JobState::Running) if job.samples_done > 0 => {
                Some((now_s() - start).max(0.0) / job.samples_done as f64 * (job.samples_total - job.samples_done) as f64)
            }
            (_, JobState::Done) => Some(0.0),
            _ => None,
        };
        JobView {
            id: job.id,
            evaluation_id: job.evaluation_id,
            state: job.state,
            samples_total: job.samples_total,
            samples_done: job.samples_done,
            attempts: job.attempts,
            error: job.error,
            created_at: job.created_at,
            started_at: job.started_at,
            finished_at: job.finished_at,
            progress,
            seconds_left,
        }
    }
}

/// Where an evaluation stands: done once its result is stored, else its job's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EvaluationState {
    Queued,
    Running,
    Done,
    Failed,
    Cancelled,
    /// No result and no job: not seen in a store this version wrote.
    Unknown,
}

impl From<JobState> for EvaluationState {
    fn from(s: JobState) -> EvaluationState {
        match s {
            JobState::Queued => EvaluationState::Queued,
            JobState::Running => EvaluationState::Running,
            JobState::Done => EvaluationState::Done,
            JobState::Failed => EvaluationState::Failed,
            JobState::Cancelled => EvaluationState::Cancelled,
        }
    }
}

/// An evaluation's request as the API shows it (the stored design is the rocket's, by id).
#[derive(Debug, Clone, Serialize)]
pub struct EvaluationRequestView {
    pub mix: QualityMix,
    pub scenario: Scenario,
    pub samples: u64,
    pub seed: u64,
    pub rocket_id: Option<i64>,
    pub model_version: String,
}

/// Whether an evaluation's `impacts` is written as `null` (in a list, or before the run is done)
/// or left out of the head, for a finished answer to stream them after it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Impacts {
    Null,
    Streamed,
}

impl Impacts {
    fn streamed(&self) -> bool {
        *self == Impacts::Streamed
    }
}

impl Serialize for Impacts {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_none()
    }
}

/// An evaluation: its request, its job and its result (the impacts follow the head when streamed).
#[derive(Debug, Clone, Serialize)]
pub struct EvaluationView {
    pub id: i64,
    pub state: EvaluationState,
    pub created_at: String,
    pub request: EvaluationRequestView,
    pub job: Option<JobView>,
    pub result: Option<EvaluationResult>,
    #[serde(skip_serializing_if = "Impacts::streamed")]
    pub impacts: Impacts,
    /// When the retention policy dropped its impacts (`impacts` is null then, and the CSV 410),
    /// until a resubmission has flown them again; absent while they are stored.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impacts_pruned_at: Option<String>,
}

impl EvaluationView {
    pub fn new(e: EvaluationRecord, impacts: Impacts) -> EvaluationView {
        let state = match (&e.result, &e.job) {
            (Some(_), _) => EvaluationState::Done,
            (None, Some(j)) => j.state.into(),
            (None, None) => EvaluationState::Unknown,
        };
        let r = e.request;
        EvaluationView {
            id: e.id,
            state,
            created_at: e.created_at,
            request: EvaluationRequestView {
                mix: r.mix,
                scenario: r.scenario,
                samples: r.samples,
                seed: r.seed,
                rocket_id: r.rocket_id,
                model_version: r.model_version,
            },
            job: e.job.map(JobView::from),
            result: e.result,
            impacts,
            impacts_pruned_at: e.impacts_pruned_at,
        }
    }

    /// Whether the answer is final: the result, with every impact stored.
    pub fn done(&self) -> bool {
        self.result.is_some() && self.impacts_pruned_at.is_none()
    }
}

/// 202 to a submitted evaluation: its id and its job.
#[derive(Debug, Clone, Serialize)]
pub struct EvaluationSubmittedView {
    pub evaluation_id: i64,
    pub job: JobView,
}

/// A surface's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceStateName {
    Computing,
    Done,
}

/// A dispersion surface: its request, its runs' progress and, once fitted, its result.
#[derive(Debug, Clone, Serialize)]
pub struct SurfaceView {
    pub id: i64,
    pub state: SurfaceStateName,
    pub created_at: String,
    pub request: SurfaceBody,
    pub runs_done: usize,
    pub runs_total: usize,
    pub result: Option<Box<SurfaceResult>>,
}

impl From<SurfaceRecord> for SurfaceView {
    fn from(s: SurfaceRecord) -> SurfaceView {
        let (state, runs_done, runs_total, result) = match s.state {
            SurfaceState::Done(r) => (SurfaceStateName::Done, r.evaluations.len(), r.evaluations.len(), Some(r)),
            SurfaceState::Computing { runs_done, runs_total } => (SurfaceStateName::Computing, runs_done, runs_total, None),
        };
        SurfaceView { id: s.id, state, created_at: s.created_at, request: s.request.into(), runs_done, runs_total, result }
    }
}

/// What drives the dispersion of a mix on a fitted surface.
#[derive(Debug, Clone, Serialize)]
pub struct ContributionsView {
    pub surface_id: i64,
    pub method: Method,
    pub mix: QualityMix,
    pub range_sd_m: f64,
    pub drift_sd_m: f64,
    pub paper_area_m2: f64,
    pub contributions: Vec<Contribution>,
    /// The measured entries of the mix: the set and version read, and the quality its data show.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub measured: BTreeMap<String, crate::planning::measurements::MeasuredSource>,
    /// With measured entries or a target: the area's intervals with and without the
    /// measurements' uncertainty, and whether the lot meets the target.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<crate::capability::propagate::AreaUncertainty>,
}

impl ContributionsView {
    pub fn new(surface_id: i64, p: crate::planning::surfaces::Prediction) -> Self {
        let (vr, vd, area) = p.surface.predict(&p.mix);
        ContributionsView {
            surface_id,
            method: p.surface.method,
            contributions: p.surface.contributions(&p.mix),
            mix: p.mix,
            range_sd_m: vr.sqrt(),
            drift_sd_m: vd.sqrt(),
            paper_area_m2: area,
            measured: p.measured,
            uncertainty: p.uncertainty,
        }
    }
}

/// Where a goal stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalState {
    /// Its surface is still being computed.
    WaitingForSurface,
    /// The surface is done and the first solution is being written.
    Solving,
    Solved,
}

/// A goal's surface, in brief.
#[derive(Debug, Clone, Serialize)]
pub struct GoalSurfaceView {
    pub id: i64,
    pub state: SurfaceStateName,
    pub runs_done: usize,
    pub runs_total: usize,
}

/// Where a solution's confirming run stands, with its verdict once done.
#[derive(Debug, Clone, Serialize)]
pub struct ConfirmationView {
    pub state: ConfirmationState,
    pub evaluation_id: Option<i64>,
    pub area_m2: Option<f64>,
    pub confirmed: Option<bool>,
    pub verdict: Option<Verdict>,
    /// A sheet goal's: its binding condition's requirements read off the flown rockets.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sheet_verdict: Option<SheetVerdict>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub job: Option<JobView>,
}

/// One version of a goal's solution.
#[derive(Debug, Clone, Serialize)]
pub struct SolutionView {
    pub version: i64,
    pub reason: Reason,
    pub created_at: String,
    pub cost_table_version: i64,
    pub round: i64,
    pub changes: Changes,
    pub result: GoalAnswer,
    pub confirmation: ConfirmationView,
}

impl From<SolutionStatus> for SolutionView {
    fn from(s: SolutionStatus) -> SolutionView {
        let (r, c) = (s.record, s.confirmation);
        SolutionView {
            version: r.version,
            reason: r.reason,
            created_at: r.created_at,
            cost_table_version: r.cost_table_version,
            round: r.round,
            changes: r.changes,
            result: r.result,
            confirmation: ConfirmationView {
                state: c.state,
                evaluation_id: c.evaluation_id,
                area_m2: c.area_m2,
                confirmed: c.confirmed,
                verdict: c.verdict,
                sheet_verdict: c.sheet_verdict,
                job: c.job.map(JobView::from),
            },
        }
    }
}

/// A goal with its request, its surface and its latest solution.
#[derive(Debug, Clone, Serialize)]
pub struct GoalView {
    pub id: i64,
    pub name: String,
    pub created_at: String,
    pub state: GoalState,
    pub request: GoalBody,
    pub cost_table_id: i64,
    pub surface: GoalSurfaceView,
    /// The number of solution versions.
    pub versions: i64,
    pub solution: Option<SolutionView>,
}

impl From<GoalStatus> for GoalView {
    fn from(g: GoalStatus) -> GoalView {
        let state = match (&g.latest, g.surface_done) {
            (Some(_), _) => GoalState::Solved,
            (None, true) => GoalState::Solving,
            (None, false) => GoalState::WaitingForSurface,
        };
        GoalView {
            id: g.goal.id,
            name: g.goal.name,
            created_at: g.goal.created_at,
            state,
            request: g.goal.request.into(),
            cost_table_id: g.goal.cost_table_id,
            surface: GoalSurfaceView {
                id: g.goal.surface_id,
                state: if g.surface_done { SurfaceStateName::Done } else { SurfaceStateName::Computing },
                runs_done: g.surface_runs_done,
                runs_total: g.surface_runs_total,
            },
            versions: g.latest.as_ref().map_or(0, |l| l.record.version),
            solution: g.latest.map(SolutionView::from),
        }
    }
}

/// A solution version in brief, for the list of goals.
#[derive(Debug, Clone, Serialize)]
pub struct SolutionSummaryView {
    pub version: i64,
    pub reason: Reason,
    pub created_at: String,
    pub cost: f64,
    pub mix: BTreeMap<String, String>,
    pub feasible: bool,
    /// The predicted area of an area goal (none for a sheet).
    pub area_m2: Option<f64>,
}

impl From<&SolutionRecord> for SolutionSummaryView {
    fn from(l: &SolutionRecord) -> SolutionSummaryView {
        SolutionSummaryView {
            version: l.version,
            reason: l.reason,
            created_at: l.created_at.clone(),
            cost: l.result.cost(),
            mix: l.result.mix().clone(),
            feasible: l.result.feasible(),
            area_m2: l.result.as_area().map(|a| a.area_m2),
        }
    }
}

/// A goal in the list of goals.
#[derive(Debug, Clone, Serialize)]
pub struct GoalSummaryView {
    pub id: i64,
    pub name: String,
    pub cost_table_id: i64,
    pub surface_id: i64,
    pub created_at: String,
    pub latest: Option<SolutionSummaryView>,
}

impl GoalSummaryView {
    pub fn new(g: GoalRecord, latest: Option<&SolutionRecord>) -> GoalSummaryView {
        GoalSummaryView {
            id: g.id,
            name: g.name,
            cost_table_id: g.cost_table_id,
            surface_id: g.surface_id,
            created_at: g.created_at,
            latest: latest.map(SolutionSummaryView::from),
        }
    }
}

/// Every version of a goal's solution, oldest first.
#[derive(Debug, Clone, Serialize)]
pub struct HistoryView {
    pub id: i64,
    pub versions: Vec<SolutionView>,
}

/// The ideal rocket's mass properties at ignition.
#[derive(Debug, Clone, Serialize)]
pub struct MassPropertiesView {
    pub mass_kg: f64,
    pub cg_from_nose_m: f64,
    pub ix_kg_m2: f64,
    pub iy_kg_m2: f64,
    pub iz_kg_m2: f64,
}

impl MassPropertiesView {
    /// None for a design that cannot be built (a stored design always can).
    pub fn of(design: &RocketDesign) -> Option<MassPropertiesView> {
        let rocket = Rocket::new(design.clone()).ok()?;
        let m = rocket.ideal_at_ignition();
        Some(MassPropertiesView {
            mass_kg: m.mass_kg,
            cg_from_nose_m: -m.cg_m.x,
            ix_kg_m2: m.inertia_kg_m2[(0, 0)],
            iy_kg_m2: m.inertia_kg_m2[(1, 1)],
            iz_kg_m2: m.inertia_kg_m2[(2, 2)],
        })
    }
}

/// The ideal rocket's mass and centre of gravity at one instant.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct MassPointView {
    pub mass_kg: f64,
    /// Centre of gravity, m aft of the nose tip.
    pub cg_from_nose_m: f64,
}

/// The centre of pressure at one Mach number, and the static margin about both centres of gravity.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct PressureCentreView {
    pub mach: f64,
    pub cn_alpha_per_rad: f64,
    /// m aft of the nose tip: moment reference − C_mα/C_Nα · d.
    pub cp_from_nose_m: f64,
    /// (x_cp − x_cg)/d at launch and at burn-out, calibres (> 0: stable).
    pub static_margin_launch_calibres: f64,
    pub static_margin_burnout_calibres: f64,
}

/// `POST /api/rockets/preview`: what a design would be if stored, for the editor's side view. A
/// design that cannot be built is a 422 naming the field, as a POST of it would be.
#[derive(Debug, Clone, Serialize)]
pub struct DesignPreviewView {
    pub launch: MassPointView,
    pub burnout: MassPointView,
    pub mass_properties: MassPropertiesView,
    /// The centre of pressure on the coefficients' Mach grid.
    pub centre_of_pressure: Vec<PressureCentreView>,
    /// The coefficient tables the flight would use (a design's own, or those from its geometry).
    pub aerodynamics: crate::rocket::Aerodynamics,
}

impl DesignPreviewView {
    pub fn of(rocket: &Rocket) -> DesignPreviewView {
        let ideal = rocket.assemble(&crate::rocket::Imperfections::none());
        let point = |t: f64| {
            let m = ideal.mass_state(t);
            MassPointView { mass_kg: m.mass_kg, cg_from_nose_m: -m.cg_m.x }
        };
        let (launch, burnout) = (point(0.0), point(f64::INFINITY));
        let a = &rocket.aerodynamics;
        let d = rocket.design.reference_diameter_m;
        let centre_of_pressure = a
            .mach
            .iter()
            .enumerate()
            .map(|(i, &mach)| {
                let cp = a.moment_reference_station_m - a.cm_alpha_per_rad[i] / a.cn_alpha_per_rad[i] * d;
                PressureCentreView {
                    mach,
                    cn_alpha_per_rad: a.cn_alpha_per_rad[i],
                    cp_from_nose_m: cp,
                    static_margin_launch_calibres: (cp - launch.cg_from_nose_m) / d,
                    static_margin_burnout_calibres: (cp - burnout.cg_from_nose_m) / d,
                }
            })
            .collect();
        let m = rocket.ideal_at_ignition();
        DesignPreviewView {
            launch,
            burnout,
            mass_properties: MassPropertiesView {
                mass_kg: m.mass_kg,
                cg_from_nose_m: -m.cg_m.x,
                ix_kg_m2: m.inertia_kg_m2[(0, 0)],
                iy_kg_m2: m.inertia_kg_m2[(1, 1)],
                iz_kg_m2: m.inertia_kg_m2[(2, 2)],
            },
            centre_of_pressure,
            aerodynamics: a.clone(),
        }
    }
}

/// A design with its mass properties: a stored rocket, or the reference (no id, no time).
#[derive(Debug, Clone, Serialize)]
pub struct RocketView {
    pub id: Option<i64>,
    pub name: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub created_at: Option<String>,
    pub design: RocketDesign,
    pub mass_properties: Option<MassPropertiesView>,
}

impl RocketView {
    pub fn reference(design: RocketDesign) -> RocketView {
        RocketView { id: None, name: design.name.clone(), created_at: None, mass_properties: MassPropertiesView::of(&design), design }
    }
}

impl From<RocketRecord> for RocketView {
    fn from(r: RocketRecord) -> RocketView {
        RocketView {
            id: Some(r.id),
            name: r.design.name.clone(),
            created_at: Some(r.created_at),
            mass_properties: MassPropertiesView::of(&r.design),
            design: r.design,
        }
    }
}

/// A rocket in the list of rockets.
#[derive(Debug, Clone, Serialize)]
pub struct RocketSummaryView {
    pub id: i64,
    pub name: String,
    pub created_at: String,
}

impl From<RocketRecord> for RocketSummaryView {
    fn from(r: RocketRecord) -> RocketSummaryView {
        RocketSummaryView { id: r.id, name: r.design.name, created_at: r.created_at }
    }
}

/// One version of a cost table; after a `PUT`, with the goals the duty pass is to solve again on it.
#[derive(Debug, Clone, Serialize)]
pub struct CostTableView {
    pub id: i64,
    pub name: String,
    pub version: i64,
    pub created_at: String,
    pub table: CostTable,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goals_to_solve: Option<Vec<i64>>,
}

impl From<CostTableRecord> for CostTableView {
    fn from(t: CostTableRecord) -> CostTableView {
        CostTableView { id: t.id, name: t.name, version: t.version, created_at: t.created_at, table: t.table, goals_to_solve: None }
    }
}

/// Every version of a cost table, oldest first.
#[derive(Debug, Clone, Serialize)]
pub struct CostTableVersionsView {
    pub versions: Vec<CostTableView>,
}

/// The non-dominated mixes of a cost table on a surface.
#[derive(Debug, Clone, Serialize)]
pub struct TradeoffView {
    pub cost_table_id: i64,
    pub cost_table_version: i64,
    pub surface_id: i64,
    pub area_kind: AreaKind,
    pub currency: String,
    pub points: Option<Vec<NamedMix>>,
}

impl From<Tradeoff> for TradeoffView {
    fn from(t: Tradeoff) -> TradeoffView {
        TradeoffView {
            cost_table_id: t.cost_table.id,
            cost_table_version: t.cost_table.version,
            surface_id: t.surface_id,
            area_kind: t.area_kind,
            currency: t.cost_table.table.currency,
            points: t.points,
        }
    }
}

/// Whether the service can do its work.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HealthStatus {
    Ok,
    /// The database does not answer.
    Degraded,
}

#[derive(Debug, Clone, Serialize)]
pub struct HealthView {
    pub status: HealthStatus,
    pub database: bool,
    /// None when the database does not answer.
    pub queue_depth: Option<i64>,
}

/// A page of a list: `{"<key>": [items], "next": cursor or null}`, the key the resource's name.
#[derive(Debug, Clone)]
pub struct Page<T> {
    pub key: &'static str,
    pub items: Vec<T>,
    pub next: Option<String>,
}

impl<T: Serialize> Serialize for Page<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(2))?;
        map.serialize_entry(self.key, &self.items)?;
        map.serialize_entry("next", &self.next)?;
        map.end()
    }
}

/// A measurement set's version: its data as stored and its capability report.
#[derive(Debug, Clone, Serialize)]
pub struct MeasurementSetView {
    pub id: i64,
    pub name: String,
    pub rocket_id: i64,
    pub version: i64,
    pub created_at: String,
    pub measurements: crate::capability::data::MeasurementSet,
    pub capability: crate::capability::report::CapabilityReport,
}

impl From<crate::planning::records::MeasurementSetRecord> for MeasurementSetView {
    fn from(r: crate::planning::records::MeasurementSetRecord) -> Self {
        let capability = crate::capability::report::report(&r.set, &r.characteristics);
        MeasurementSetView {
            id: r.id,
            name: r.name,
            rocket_id: r.rocket_id,
            version: r.version,
            created_at: r.created_at,
            measurements: r.set,
            capability,
        }
    }
}

/// A measurement set in a list: which characteristics it measures and how many parts, without the
/// data and the report (`GET /api/measurement-sets/{id}` has them).
#[derive(Debug, Clone, Serialize)]
pub struct MeasurementSetSummaryView {
    pub id: i64,
    pub name: String,
    pub rocket_id: i64,
    pub version: i64,
    pub created_at: String,
    /// Characteristic → number of parts measured.
    pub parts: BTreeMap<String, usize>,
}

impl From<crate::planning::records::MeasurementSetRecord> for MeasurementSetSummaryView {
    fn from(r: crate::planning::records::MeasurementSetRecord) -> Self {
        MeasurementSetSummaryView {
            id: r.id,
            name: r.name,
            rocket_id: r.rocket_id,
            version: r.version,
            created_at: r.created_at,
            parts: r.set.0.iter().map(|(k, s)| (k.clone(), s.values.len())).collect(),
        }
    }
}

/// Every version of a measurement set, oldest first, without their reports.
#[derive(Debug, Clone, Serialize)]
pub struct MeasurementSetVersionsView {
    pub versions: Vec<MeasurementSetSummaryView>,
}

/// `POST /api/imports/thrust-curve`: the curve read from the file, and, with `?rocket_id=`, what
/// it does to that design. Nothing is stored: a client posts the design with the motor block to
/// keep it.
#[derive(Debug, Clone, Serialize)]
pub struct ThrustImportView {
    #[serde(flatten)]
    pub import: crate::rocket::import::ThrustImport,
    /// The stored design's motor with the curve in it; null without `rocket_id`.
    pub rocket: Option<ThrustImportRocketView>,
}

/// The curve applied to a stored design.
#[derive(Debug, Clone, Serialize)]
pub struct ThrustImportRocketView {
    pub rocket_id: i64,
    /// The design's `motor` with the curve's burn time, profile and specific impulse, to paste.
    pub motor: crate::rocket::Motor,
    pub propellant: crate::rocket::import::PropellantMasses,
}
