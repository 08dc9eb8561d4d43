//! Measurement sets: read and checked against their design where they enter (a bad value names its
//! row and column, and nothing is stored), stored with versions, and read back with their
//! capability report.

use std::collections::BTreeMap;

use super::Planner;
use super::error::{PlanningError, PlanningResult};
use super::listing::ItemPage;
use super::records::{MeasurementSetRecord, RocketRecord, encode};
use crate::capability::data::{self, MeasurementSet, WireSet};
use crate::capability::mix::RequestMix;
use crate::capability::report::MeasuredQuality;
use crate::error::ValidationError;
use crate::quality::QualityMix;
use crate::rocket::Characteristic;
use crate::store::measurements::SetVersionWrite;

/// A set as it arrives: a JSON body's `measurements`, or a CSV file.
#[derive(Debug)]
pub enum MeasurementInput {
    Json(WireSet),
    Csv(String),
}

impl MeasurementInput {
    /// The checked set for the design's characteristics. Beyond the data's own rules, each
    /// characteristic's figures must be computable (what those rules cannot see: no spread within
    /// any subgroup, numbers whose sums overflow), so that a stored set always has its report.
    pub fn read(self, list: &[Characteristic]) -> Result<MeasurementSet, ValidationError> {
        let (set, place): (MeasurementSet, fn(&str) -> String) = match self {
            MeasurementInput::Json(wire) => (wire.into_set(list)?, |name| format!("measurements.{name}")),
            MeasurementInput::Csv(text) => (data::from_csv(&text, list)?, |name| format!("column {name}")),
        };
        for (name, series) in &set.0 {
            let c = list.iter().find(|c| &c.name == name).expect("the set was checked against the list");
            crate::capability::report::characteristic(c, series)
                .map_err(|reason| ValidationError::new(place(name), format!("{name}: {reason}")))?;
        }
        Ok(set)
    }
}

impl Planner {
    async fn characteristics_of(&self, rocket_id: i64) -> PlanningResult<Vec<Characteristic>> {
        match self.store.rocket(rocket_id).await? {
            Some(row) => Ok(RocketRecord::decode(row)?.design.characteristics),
            None => Err(ValidationError::new("rocket_id", format!("no rocket {rocket_id}")).into()),
        }
    }

    pub async fn create_measurement_set(
        &self,
        name: &str,
        rocket_id: i64,
        input: MeasurementInput,
    ) -> PlanningResult<MeasurementSetRecord> {
        let name = name.trim();
        if name.is_empty() {
            return Err(ValidationError::new("name", "must not be empty").into());
        }
        let list = self.characteristics_of(rocket_id).await?;
        let set = input.read(&list)?;
        let row = self.store.create_measurement_set(name, rocket_id, &encode(&set)?).await?;
        MeasurementSetRecord::decode(row, list)
    }

    /// A new version of a set, checked against its design; the same data again write nothing.
    pub async fn update_measurement_set(
        &self,
        id: i64,
        input: MeasurementInput,
        if_match: Option<&[i64]>,
    ) -> PlanningResult<MeasurementSetRecord> {
        let latest = self.measurement_set(id, None).await?;
        let set = input.read(&latest.characteristics)?;
        let row = match self.store.add_measurement_set_version(id, &encode(&set)?, if_match).await? {
            SetVersionWrite::NoSet => return Err(not_found(id)),
            SetVersionWrite::Stale(latest) => return Err(PlanningError::Stale { current_version: latest.version }),
            SetVersionWrite::Unchanged(row) | SetVersionWrite::Written(row) => row,
        };
        MeasurementSetRecord::decode(row, latest.characteristics)
    }

    /// Version `version` of a set, or its latest.
    pub async fn measurement_set(&self, id: i64, version: Option<i64>) -> PlanningResult<MeasurementSetRecord> {
        let row = self.store.measurement_set(id, version).await?.ok_or_else(|| match version {
            Some(v) => PlanningError::NotFound(format!("measurement set {id} has no version {v}")),
            None => not_found(id),
        })?;
        let list = self.characteristics_of(row.rocket_id).await?;
        MeasurementSetRecord::decode(row, list)
    }

    pub async fn measurement_set_versions(&self, id: i64) -> PlanningResult<Vec<MeasurementSetRecord>> {
        let rows = self.store.measurement_set_versions(id).await?;
        let Some(first) = rows.first() else { return Err(not_found(id)) };
        let list = self.characteristics_of(first.rocket_id).await?;
        rows.into_iter().map(|r| MeasurementSetRecord::decode(r, list.clone())).collect()
    }

    pub async fn list_measurement_sets(&self, after: Option<i64>, limit: usize) -> PlanningResult<ItemPage<MeasurementSetRecord>> {
        let (page, limit) = super::listing::at(after, limit);
        let rows = self.store.list_measurement_sets(page).await?;
        let mut items = Vec::with_capacity(rows.len());
        for row in rows {
            let list = self.characteristics_of(row.rocket_id).await?;
            items.push(MeasurementSetRecord::decode(row, list)?);
        }
        Ok(ItemPage::of(items, limit, |r| r.id))
    }
}

fn not_found(id: i64) -> PlanningError {
    PlanningError::NotFound(format!("no measurement set {id}"))
}

/// Where a measured quality came from, and what the data show.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MeasuredSource {
    pub set_id: i64,
    pub version: i64,
    pub quality: MeasuredQuality,
}

/// A request's mix with its measured entries looked up.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedMix {
    pub mix: QualityMix,
    pub measured: BTreeMap<String, MeasuredSource>,
}

impl ResolvedMix {
    /// The measured qualities by characteristic, as the propagation reads them.
    pub fn qualities(&self) -> BTreeMap<String, MeasuredQuality> {
        self.measured.iter().map(|(k, s)| (k.clone(), s.quality)).collect()
    }
}

impl Planner {
    /// The mix a request's entries give, each measured one as its data show; without measured
    /// entries no design is read.
    pub async fn plain_mix(&self, mix: &RequestMix, rocket_id: Option<i64>) -> PlanningResult<QualityMix> {
        if mix.measured().next().is_none() {
            return Ok(mix.resolve(&BTreeMap::new(), &[])?);
        }
        let design = self.design_of(rocket_id).await?;
        Ok(self.resolve_mix(mix, rocket_id, &design.characteristics).await?.mix)
    }

    /// The mix with each `{"measured": id}` entry replaced by the quality its set shows. The set
    /// must be of the same stored design (`rocket_id`) and measure the characteristic; each rule
    /// broken names the entry (`mix.<name>`).
    pub async fn resolve_mix(&self, mix: &RequestMix, rocket_id: Option<i64>, list: &[Characteristic]) -> PlanningResult<ResolvedMix> {
        let mut measured = BTreeMap::new();
        for (name, r) in mix.measured() {
            let field = format!("mix.{name}");
            let Some(c) = list.iter().find(|c| &c.name == name) else {
                let names: Vec<&str> = list.iter().map(|c| c.name.as_str()).collect();
                return Err(
                    ValidationError::new(field, format!("is not a characteristic of the design (they are {})", names.join(", "))).into()
                );
            };
            let set = match self.measurement_set(r.measured, r.version).await {
                Ok(set) => set,
                Err(PlanningError::NotFound(what)) => return Err(ValidationError::new(field, what).into()),
                Err(e) => return Err(e),
            };
            // The same design stored twice is the same rocket (a surface is cached by its design).
            if Some(set.rocket_id) != rocket_id && self.design_of(Some(set.rocket_id)).await? != self.design_of(rocket_id).await? {
                let design = rocket_id.map_or("the reference rocket (no rocket_id)".to_string(), |id| format!("rocket {id}"));
                return Err(ValidationError::new(
                    field,
                    format!("measurement set {} measures rocket {}, not {design}: give the set's rocket_id", set.id, set.rocket_id),
                )
                .into());
            }
            let Some(series) = set.set.0.get(name) else {
                let names: Vec<&String> = set.set.0.keys().collect();
                return Err(ValidationError::new(field, format!("measurement set {} has no {name} (it measures {names:?})", set.id)).into());
            };
            let report =
                crate::capability::report::characteristic(c, series).map_err(|reason| ValidationError::new(field.clone(), reason))?;
            measured.insert(name.clone(), MeasuredSource { set_id: set.id, version: set.version, quality: report.model });
        }
        let mut resolved = ResolvedMix { mix: QualityMix::new(), measured };
        resolved.mix = mix.resolve(&resolved.qualities(), list)?;
        Ok(resolved)
    }
}

impl Planner {
    /// Reads each measured process of a goal: its set (the version named, or the latest, which
    /// the goal then keeps), the quality its data show, and the Cp the plan counts on at the goal's
    /// confidence (see [`crate::capability::mix::bound_cp`]). Fields `measured.<name>`.
    pub(crate) async fn read_measured(&self, goal: &mut crate::planning::commands::SetGoal, list: &[Characteristic]) -> PlanningResult<()> {
        let m = goal.measured.len();
        if m == 0 {
            return Ok(());
        }
        let confidence = goal.spec.confidence.unwrap_or(DEFAULT_MEASURED_CONFIDENCE);
        let each = confidence.powf(1.0 / m as f64);
        let rocket_id = goal.surface.rocket_id;
        for (name, plan) in goal.measured.iter_mut() {
            let field = format!("measured.{name}");
            let one = RequestMix(BTreeMap::from([(name.clone(), crate::capability::mix::MixEntry::Measured(plan.source.clone()))]));
            let resolved = self.resolve_mix(&one, rocket_id, list).await.map_err(|e| match e {
                PlanningError::Invalid(v) => PlanningError::Invalid(ValidationError::new(v.field.replacen("mix.", "measured.", 1), v.rule)),
                e => e,
            })?;
            let source = &resolved.measured[name];
            let c = list.iter().find(|c| &c.name == name).expect("resolve_mix checked the name");
            let cp_bound = crate::capability::mix::bound_cp(&source.quality, c, each);
            crate::quality::cp_rule(cp_bound).map_err(|rule| {
                ValidationError::new(
                    &field,
                    format!("at {:.1} % confidence the measured process counts as Cp {cp_bound:.4}: Cp {rule}", 100.0 * each),
                )
            })?;
            plan.resolved = Some(crate::planning::commands::MeasuredLevel {
                version: source.version,
                quality: source.quality,
                cp_bound,
                confidence: each,
            });
        }
        Ok(())
    }
}

/// The confidence a goal's target must hold at, given the measurements, unless the goal gives one.
pub const DEFAULT_MEASURED_CONFIDENCE: f64 = 0.95;
