//! Sheet goals: a goal whose target is a requirement sheet across conditions, or the best precision
//! for a budget ([`crate::allocation::requirements`]). Each condition has its own surface, cached
//! as every surface is; the answer is solved on all of them, and its confirming run flies the
//! binding condition (the cell nearest its limit, or past it), whose requirements it then reads off
//! the flown rockets ([`crate::allocation::flown`]).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::commands::{SheetAsk, SheetSpec};
use crate::allocation::flown::{FlownCell, flown_cells};
use crate::allocation::goal::{Solution, quality_mix};
use crate::allocation::requirements::{BudgetSolution, Cell, Condition, Requirement, SheetSolution, best_precision, solve_sheet};
use crate::cost::CostTable;
use crate::dispersion::pipeline::EvaluationResult;
use crate::dispersion::stats::impact::ImpactStatistic;
use crate::dispersion::surface::Surface;
use crate::error::ValidationError;
use crate::quality::QualityMix;

/// Which question a sheet goal asks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SheetPlan {
    Requirements,
    Budget,
}

/// A sheet goal's answer: the chosen mix and the sheet's or the budget's solution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SheetAnswer {
    pub plan: SheetPlan,
    /// Whether some mix meets the sheet (or fits the budget). When not, `mix` is the sheet's
    /// nearest miss, or the cheapest mix for a budget below it.
    pub feasible: bool,
    pub mix: BTreeMap<String, String>,
    pub mix_cp: BTreeMap<String, f64>,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub mix_cpk: BTreeMap<String, f64>,
    #[serde(default, skip_serializing_if = "QualityMix::is_empty")]
    pub held: QualityMix,
    pub cost: f64,
    pub currency: String,
    pub proved_optimal: bool,
    /// The condition the confirming run flies: the binding cell's.
    pub confirm_condition: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sheet: Option<SheetSolution>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget: Option<BudgetSolution>,
}

impl SheetAnswer {
    /// The model's cells, whichever the plan.
    pub fn cells(&self) -> &[Cell] {
        match (&self.sheet, &self.budget) {
            (Some(s), _) => &s.cells,
            (None, Some(b)) => &b.cells,
            (None, None) => &[],
        }
    }
}

/// A solution version's answer: one target area, or a sheet. Stored untagged: a row written before
/// sheets is an area goal's [`Solution`] as it was; a sheet's has `confirm_condition`, which no
/// area solution has.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum GoalAnswer {
    Sheet(Box<SheetAnswer>),
    Area(Box<Solution>),
}

impl GoalAnswer {
    pub fn feasible(&self) -> bool {
        match self {
            GoalAnswer::Sheet(s) => s.feasible,
            GoalAnswer::Area(a) => a.feasible,
        }
    }

    pub fn cost(&self) -> f64 {
        match self {
            GoalAnswer::Sheet(s) => s.cost,
            GoalAnswer::Area(a) => a.cost,
        }
    }

    pub fn mix(&self) -> &BTreeMap<String, String> {
        match self {
            GoalAnswer::Sheet(s) => &s.mix,
            GoalAnswer::Area(a) => &a.mix,
        }
    }

    pub fn as_area(&self) -> Option<&Solution> {
        match self {
            GoalAnswer::Area(a) => Some(a),
            GoalAnswer::Sheet(_) => None,
        }
    }

    /// The whole mix as the Monte Carlo takes it.
    pub fn quality_mix(&self) -> QualityMix {
        match self {
            GoalAnswer::Area(a) => a.quality_mix(),
            GoalAnswer::Sheet(s) => quality_mix(&s.held, &s.mix_cp, &s.mix_cpk),
        }
    }
}

/// The Cp and the Cpk (off centre) of each named level of `mix` in `table`.
fn levels_of(table: &CostTable, mix: &BTreeMap<String, String>) -> (BTreeMap<String, f64>, BTreeMap<String, f64>) {
    let (mut cp, mut cpk) = (BTreeMap::new(), BTreeMap::new());
    for step in &table.steps {
        let Some(level) = mix.get(&step.step).and_then(|name| step.levels.iter().find(|l| &l.level == name)) else { continue };
        cp.insert(step.step.clone(), level.cp);
        if let Some(k) = level.cpk.filter(|k| *k < level.cp) {
            cpk.insert(step.step.clone(), k);
        }
    }
    (cp, cpk)
}

/// The cheapest mix of `table` (each step's cheapest level) and its cost.
fn cheapest(table: &CostTable) -> (BTreeMap<String, String>, f64) {
    let mut mix = BTreeMap::new();
    let mut cost = 0.0;
    for step in &table.steps {
        if let Some(l) = step.levels.iter().min_by(|a, b| a.cost.total_cmp(&b.cost)) {
            mix.insert(step.step.clone(), l.level.clone());
            cost += l.cost;
        }
    }
    (mix, cost)
}

/// The binding condition of `cells` (the largest ratio to its limit); the first condition without
/// cells.
fn binding_condition(cells: &[Cell], first: &str) -> String {
    cells.iter().max_by(|a, b| a.ratio.total_cmp(&b.ratio)).map_or_else(|| first.to_string(), |c| c.condition.clone())
}

/// Solves `sheet` on its conditions' `surfaces` (in order) with `table` and the held qualities.
pub fn solve(sheet: &SheetSpec, surfaces: &[Surface], table: &CostTable, held: &QualityMix) -> Result<SheetAnswer, ValidationError> {
    let conditions: Vec<Condition> =
        sheet.conditions.iter().zip(surfaces).map(|(c, surface)| Condition { name: &c.name, range_m: c.range_m, surface }).collect();
    let first = sheet.conditions[0].name.as_str();
    Ok(match &sheet.ask {
        SheetAsk::Requirements(requirements) => {
            let s = solve_sheet(&conditions, table, held, requirements)?;
            SheetAnswer {
                plan: SheetPlan::Requirements,
                feasible: s.feasible,
                mix: s.mix.clone(),
                mix_cp: s.mix_cp.clone(),
                mix_cpk: s.mix_cpk.clone(),
                held: held.clone(),
                cost: s.cost,
                currency: s.currency.clone(),
                proved_optimal: s.proved_optimal,
                confirm_condition: binding_condition(&s.cells, first),
                sheet: Some(s),
                budget: None,
            }
        }
        SheetAsk::Budget { per_rocket, minimize } => {
            let b = best_precision(&conditions, table, held, minimize, *per_rocket)?;
            let (mix, cost) = match &b.best {
                Some(best) => (best.mix.clone(), best.cost),
                None => cheapest(table),
            };
            let (mix_cp, mix_cpk) = levels_of(table, &mix);
            SheetAnswer {
                plan: SheetPlan::Budget,
                feasible: b.best.is_some(),
                mix,
                mix_cp,
                mix_cpk,
                held: held.clone(),
                cost,
                currency: b.currency.clone(),
                proved_optimal: b.proved_optimal,
                confirm_condition: binding_condition(&b.cells, first),
                sheet: None,
                budget: Some(b),
            }
        }
    })
}

/// What a sheet's confirming run says: each of the flown condition's requirements read off the
/// rockets, beside the model's value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SheetVerdict {
    pub condition: String,
    /// The rockets the run flew: fewer than its samples where it stopped once its controlled
    /// statistics were as precise as all of them would make them.
    pub samples: u64,
    pub cells: Vec<FlownCell>,
    /// Every flown cell with a limit meets it.
    pub meets: bool,
    /// Some cell's model value lies outside the run's 95 % interval.
    pub model_differs: bool,
    /// Cells that need the impacts were left out: the retention policy dropped them.
    pub impacts_pruned: bool,
}

/// The requirements of `sheet`: its list, or the budget's measure.
fn requirements_of(sheet: &SheetSpec) -> Vec<Requirement> {
    match &sheet.ask {
        SheetAsk::Requirements(list) => list.clone(),
        SheetAsk::Budget { minimize, .. } => vec![minimize.clone()],
    }
}

/// The impact statistics of `sheet`'s requirements in the condition named `condition`, each once:
/// those its confirming run there estimates with its control ([`crate::dispersion::stats::impact`]).
pub fn impact_statistics(sheet: &SheetSpec, condition: &str) -> Vec<ImpactStatistic> {
    let mut out: Vec<ImpactStatistic> = Vec::new();
    for s in requirements_of(sheet).iter().filter(|r| r.applies_to(condition)).filter_map(Requirement::impact_statistic) {
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

/// Whether every requirement of `sheet` in the condition named `condition` is an impact
/// statistic, with a controlled estimate, so that the run there may stop once they are precise
/// enough (σ and the areas are read plain, from the run's summary).
pub fn all_impact_statistics(sheet: &SheetSpec, condition: &str) -> bool {
    requirements_of(sheet).iter().filter(|r| r.applies_to(condition)).all(|r| r.impact_statistic().is_some())
}

/// The verdict of a confirming run (`result`, and its impacts `impacts`) on `answer`, for `sheet`.
pub fn verdict(sheet: &SheetSpec, answer: &SheetAnswer, result: &EvaluationResult, impacts: &[[f64; 2]]) -> SheetVerdict {
    let requirements = requirements_of(sheet);
    let cells: Vec<&Cell> = answer.cells().iter().filter(|c| c.condition == answer.confirm_condition).collect();
    let flown = flown_cells(&requirements, &cells, &result.dispersion, impacts, &result.controlled_statistics);
    SheetVerdict {
        condition: answer.confirm_condition.clone(),
        samples: result.samples,
        meets: flown.iter().all(|c| c.meets != Some(false)),
        model_differs: flown.iter().any(|c| c.model_differs),
        impacts_pruned: flown.len() < cells.len(),
        cells: flown,
    }
}
