//! A goal for the reference product: a dispersion surface, a cost table and a target area → the
//! allocation [`Problem`], and the plan written in the table's names (step → level).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::curve::CostCurve;
use super::plan::{Plan, solve};
use super::problem::{Choice, Level, Mix, Problem, Term};
use super::search::{Certificate, Options};
use crate::cost::CostTable;
use crate::dispersion::stats::{Z_975, chi2_2_95, log_area_sd, prediction_factor};
use crate::dispersion::surface::Surface;
use crate::error::{ValidationError, invalid};
use crate::quality::{Quality, QualityMix, STEPS};

/// Which area the target is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AreaKind {
    /// The paper's: the ellipse on the half-widths of the two 95 % prediction intervals.
    #[default]
    Paper,
    /// The probability-calibrated 95 % ellipse, π·χ²₂(0.95)·√det Σ.
    Ellipse95,
}

impl AreaKind {
    /// This kind of area of a Monte Carlo run's dispersion, m²: the one place an area is chosen
    /// by its kind.
    pub fn of(self, d: &crate::dispersion::Dispersion) -> f64 {
        match self {
            AreaKind::Paper => d.area_m2,
            AreaKind::Ellipse95 => d.ellipse95_area_m2,
        }
    }
}

/// What to solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSpec {
    pub target_area_m2: f64,
    #[serde(default)]
    pub area_kind: AreaKind,
    /// When given, the upper end of the one-sided interval at this confidence must meet the target,
    /// not only the prediction.
    #[serde(default)]
    pub confidence: Option<f64>,
}

impl GoalSpec {
    pub fn validate(&self) -> Result<(), ValidationError> {
        if !(self.target_area_m2.is_finite() && self.target_area_m2 > 0.0) {
            return invalid("target_area_m2", format!("must be a finite number > 0 (got {})", crate::error::Shown(self.target_area_m2)));
        }
        if let Some(c) = self.confidence
            && !(0.5..1.0).contains(&c)
        {
            return invalid("confidence", format!("must be at least 0.5 and below 1 (got {})", crate::error::Shown(c)));
        }
        Ok(())
    }
}

/// area / √(Var_range·Var_drift) for each kind (the surface's covariance is taken as zero: the
/// measured correlations are |r| ≤ 0.023, so √(1 − ρ²) ≥ 0.9997).
fn area_factor(kind: AreaKind, n: usize) -> f64 {
    match kind {
        AreaKind::Paper => std::f64::consts::PI * prediction_factor(n).powi(2),
        AreaKind::Ellipse95 => std::f64::consts::PI * chi2_2_95(),
    }
}

/// The problem: σ_i = s_i/Cp_i (eq. (3)), so the surface's a_i·σ_i² is (a_i s_i²)·Cp_i⁻².
pub fn problem(surface: &Surface, table: &CostTable, goal: &GoalSpec) -> Result<Problem, ValidationError> {
    table.validate()?;
    goal.validate()?;
    let steps = STEPS
        .iter()
        .map(|step| {
            let entry = table
                .steps
                .iter()
                .find(|s| s.step == *step)
                .ok_or_else(|| ValidationError::new("steps", format!("{} is missing", step.name())))?;
            Ok(Choice {
                name: step.name().to_string(),
                levels: entry.levels.iter().map(|l| Level { name: l.level.clone(), cp: l.cp, cost: l.cost }).collect(),
            })
        })
        .collect::<Result<Vec<_>, ValidationError>>()?;
    let s2 = |k: usize| Quality::Cp(1.0).sigma_deg(STEPS[k]).powi(2);
    let mut range_terms: Vec<Term> = (0..STEPS.len()).map(|k| Term::inverse_square(k, surface.range_m2_per_deg2[k] * s2(k))).collect();
    let mut drift_terms: Vec<Term> = (0..STEPS.len()).map(|k| Term::inverse_square(k, surface.drift_m2_per_deg2[k] * s2(k))).collect();
    for pair in &surface.pairs {
        let [i, j] = pair.steps;
        let sij = (s2(i) * s2(j)).sqrt();
        let powers = vec![(i, 1.0), (j, 1.0)];
        range_terms.push(Term { coef_m2: pair.range_m2_per_deg2 * sij, powers: powers.clone() });
        drift_terms.push(Term { coef_m2: pair.drift_m2_per_deg2 * sij, powers });
    }
    range_terms.push(Term::constant(surface.baseline_range_var_m2));
    drift_terms.push(Term::constant(surface.baseline_drift_var_m2));
    let required_factor = goal.confidence.map_or(1.0, |c| upper_factor(c, surface.n));
    Ok(Problem {
        steps,
        range_terms,
        drift_terms,
        area_factor: area_factor(goal.area_kind, surface.n),
        required_factor,
        target_area_m2: goal.target_area_m2,
    })
}

/// One-sided upper confidence bound of an area over its estimate, exp(z_c·sd(ln area)).
fn upper_factor(confidence: f64, n: usize) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    (Normal::standard().inverse_cdf(confidence) * log_area_sd(n, 0.0)).exp()
}

/// A mix in the table's names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NamedMix {
    pub mix: BTreeMap<String, String>,
    pub cp: BTreeMap<String, f64>,
    pub cost: f64,
    pub area_m2: f64,
}

/// The predicted areas of a mix, both kinds, with 95 % intervals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Predicted {
    pub range_sd_m: f64,
    pub drift_sd_m: f64,
    pub paper_area_m2: f64,
    pub paper_area_ci95_m2: [f64; 2],
    pub ellipse95_area_m2: f64,
    pub ellipse95_area_ci95_m2: [f64; 2],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepMarginal {
    pub step: String,
    pub from_level: String,
    pub to_level: Option<String>,
    pub extra_cost: Option<f64>,
    pub area_saved_m2: Option<f64>,
    /// Currency per m² of area saved by one level up.
    pub cost_per_m2: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContinuousOptimum {
    pub status: String,
    pub cp: Option<BTreeMap<String, f64>>,
    pub cost: Option<f64>,
    pub area_m2: Option<f64>,
    /// The fitted cost–tolerance curve per step: cost = alpha + beta·Cp^k.
    pub curves: BTreeMap<String, CostCurve>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunnerUp {
    #[serde(flatten)]
    pub named: NamedMix,
    /// Its cost less the chosen mix's.
    pub margin: f64,
}

/// A solved goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// Whether some mix meets the target. When not, `mix` is the cheapest of the smallest area.
    pub feasible: bool,
    pub mix: BTreeMap<String, String>,
    pub mix_cp: BTreeMap<String, f64>,
    pub cost: f64,
    pub currency: String,
    pub area_kind: AreaKind,
    /// The predicted area of `area_kind`.
    pub area_m2: f64,
    pub area_ci95_m2: [f64; 2],
    pub target_area_m2: f64,
    pub confidence: Option<f64>,
    /// The area the target was held to: the prediction, or its upper bound at `confidence`.
    pub constrained_area_m2: f64,
    pub predicted: Predicted,
    /// +∞ (written as null) when no mix meets the target.
    #[serde(deserialize_with = "super::json::f64_or_infinity")]
    pub lower_bound: f64,
    /// +∞ (written as null) when no mix meets the target.
    #[serde(deserialize_with = "super::json::f64_or_infinity")]
    pub gap: f64,
    pub proved_optimal: bool,
    pub certificate: Certificate,
    pub runner_up: Option<RunnerUp>,
    pub marginals: Vec<StepMarginal>,
    pub continuous: ContinuousOptimum,
    pub smallest_area_m2: f64,
    /// Every non-dominated mix, by increasing cost.
    pub tradeoff: Option<Vec<NamedMix>>,
}

impl Solution {
    /// The chosen mix as the Monte Carlo takes it (each level by its Cp).
    pub fn quality_mix(&self) -> QualityMix {
        mix_of_cps(&self.mix_cp)
    }
}

/// A mix given as step name → Cp (steps not named are perfect).
pub fn mix_of_cps(cps: &BTreeMap<String, f64>) -> QualityMix {
    let mut m = QualityMix::uniform(Quality::Perfect);
    for step in STEPS {
        if let Some(cp) = cps.get(step.name()) {
            m.set(step, Quality::Cp(*cp));
        }
    }
    m
}

fn named(p: &Problem, mix: &Mix) -> NamedMix {
    NamedMix {
        mix: p.steps.iter().zip(mix).map(|(s, &l)| (s.name.clone(), s.levels[l].name.clone())).collect(),
        cp: p.steps.iter().zip(mix).map(|(s, &l)| (s.name.clone(), s.levels[l].cp)).collect(),
        cost: p.cost(mix),
        area_m2: p.area(mix),
    }
}

fn predicted(surface: &Surface, mix: &QualityMix) -> Predicted {
    let (vr, vd, _) = surface.predict(mix);
    let spread = (Z_975 * log_area_sd(surface.n, 0.0)).exp();
    let paper = area_factor(AreaKind::Paper, surface.n) * (vr * vd).sqrt();
    let ellipse = area_factor(AreaKind::Ellipse95, surface.n) * (vr * vd).sqrt();
    Predicted {
        range_sd_m: vr.sqrt(),
        drift_sd_m: vd.sqrt(),
        paper_area_m2: paper,
        paper_area_ci95_m2: [paper / spread, paper * spread],
        ellipse95_area_m2: ellipse,
        ellipse95_area_ci95_m2: [ellipse / spread, ellipse * spread],
    }
}

/// The trade-off curve of a cost table on a surface: every non-dominated mix, by increasing cost
/// (`None` past [`super::exhaustive::TRADEOFF_MAX_MIXES`] mixes).
pub fn tradeoff(surface: &Surface, table: &CostTable, kind: AreaKind) -> Result<Option<Vec<NamedMix>>, ValidationError> {
    let p = problem(surface, table, &GoalSpec { target_area_m2: 1.0, area_kind: kind, confidence: None })?;
    Ok(super::exhaustive::tradeoff(&p).map(|t| t.iter().map(|pt| named(&p, &pt.mix)).collect()))
}

/// Solves a goal on a surface with a cost table.
pub fn solve_goal(surface: &Surface, table: &CostTable, goal: &GoalSpec) -> Result<Solution, ValidationError> {
    let p = problem(surface, table, goal)?;
    let plan: Plan = solve(&p, Options::default());
    let best = plan.best.as_ref().ok_or_else(|| ValidationError::new("steps", "no mix to choose from"))?;
    let chosen = named(&p, &best.mix);
    let pred = predicted(surface, &mix_of_cps(&chosen.cp));
    let (area, ci) = match goal.area_kind {
        AreaKind::Paper => (pred.paper_area_m2, pred.paper_area_ci95_m2),
        AreaKind::Ellipse95 => (pred.ellipse95_area_m2, pred.ellipse95_area_ci95_m2),
    };
    let step_name = |i: usize| p.steps[i].name.clone();
    Ok(Solution {
        feasible: plan.feasible,
        mix: chosen.mix,
        mix_cp: chosen.cp,
        cost: best.cost,
        currency: table.currency.clone(),
        area_kind: goal.area_kind,
        area_m2: area,
        area_ci95_m2: ci,
        target_area_m2: goal.target_area_m2,
        confidence: goal.confidence,
        constrained_area_m2: area * p.required_factor,
        predicted: pred,
        lower_bound: plan.certificate.lower_bound,
        gap: plan.certificate.gap,
        proved_optimal: plan.certificate.proved_optimal && plan.feasible,
        certificate: plan.certificate.clone(),
        runner_up: plan.runner_up.as_ref().map(|r| RunnerUp { named: named(&p, &r.mix), margin: r.cost - best.cost }),
        marginals: plan
            .marginals
            .iter()
            .map(|m| StepMarginal {
                step: step_name(m.step),
                from_level: p.steps[m.step].levels[best.mix[m.step]].name.clone(),
                to_level: m.to_level.map(|l| p.steps[m.step].levels[l].name.clone()),
                extra_cost: m.extra_cost,
                area_saved_m2: m.area_saved_m2,
                cost_per_m2: m.cost_per_m2,
            })
            .collect(),
        continuous: ContinuousOptimum {
            status: plan.continuous.status.clone(),
            cp: plan.continuous.cp.as_ref().map(|cp| cp.iter().enumerate().map(|(i, c)| (step_name(i), *c)).collect()),
            cost: plan.continuous.cost,
            area_m2: plan.continuous.area_m2,
            curves: plan.continuous.curves.iter().enumerate().map(|(i, c)| (step_name(i), *c)).collect(),
        },
        smallest_area_m2: plan.smallest_area_m2,
        tradeoff: plan.tradeoff.as_ref().map(|t| t.iter().map(|pt| named(&p, &pt.mix)).collect()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A surface of the reference rocket's magnitude (nozzle dominant), with one pair term.
    fn surface() -> Surface {
        Surface {
            range_m2_per_deg2: [8_000.0, 60_000.0, 30_000.0, 5_500_000.0],
            drift_m2_per_deg2: [2_500.0, 20_000.0, 9_000.0, 2_000_000.0],
            baseline_range_var_m2: 0.0,
            baseline_drift_var_m2: 0.0,
            n: 1000,
            pairs: vec![crate::dispersion::surface::PairTerm { steps: [2, 3], range_m2_per_deg2: 900.0, drift_m2_per_deg2: 300.0 }],
        }
    }

    fn table(levels_per_step: usize) -> CostTable {
        let levels = [("LQ", 0.8335, 10.0), ("SQ", 1.165, 16.0), ("HQ", 1.835, 30.0)];
        let steps: Vec<serde_json::Value> = STEPS
            .iter()
            .enumerate()
            .map(|(k, s)| {
                let ls: Vec<serde_json::Value> = levels[..levels_per_step]
                    .iter()
                    .map(|(name, cp, cost)| serde_json::json!({"level": name, "cp": cp, "cost": cost * (1.0 + k as f64)}))
                    .collect();
                serde_json::json!({"step": s.name(), "levels": ls})
            })
            .collect();
        serde_json::from_value(serde_json::json!({"currency": "EUR", "steps": steps})).unwrap()
    }

    fn round_trip(s: &Solution) -> serde_json::Value {
        let text = serde_json::to_string(s).unwrap();
        let back: Solution = serde_json::from_str(&text).unwrap();
        assert_eq!(&back, s);
        // The same JSON again: nothing is lost or renamed on the way.
        assert_eq!(serde_json::to_string(&back).unwrap(), text);
        serde_json::from_str(&text).unwrap()
    }

    #[test]
    fn a_stored_solution_reads_back_equal() {
        let goal = GoalSpec { target_area_m2: 60_000.0, area_kind: AreaKind::Paper, confidence: None };
        let s = solve_goal(&surface(), &table(3), &goal).unwrap();
        assert!(s.feasible && s.runner_up.is_some() && s.tradeoff.is_some() && !s.marginals.is_empty());
        let v = round_trip(&s);
        // The runner-up's mix is flattened into it, as before.
        assert!(v["runner_up"]["mix"].is_object() && v["runner_up"]["margin"].is_f64(), "{}", v["runner_up"]);
        let with_confidence = GoalSpec { confidence: Some(0.9), area_kind: AreaKind::Ellipse95, ..goal };
        round_trip(&solve_goal(&surface(), &table(3), &with_confidence).unwrap());
    }

    #[test]
    fn an_infeasible_solution_reads_back_with_its_infinite_bound() {
        let goal = GoalSpec { target_area_m2: 1.0, area_kind: AreaKind::Paper, confidence: None };
        let s = solve_goal(&surface(), &table(3), &goal).unwrap();
        assert!(!s.feasible);
        assert_eq!((s.lower_bound, s.gap), (f64::INFINITY, f64::INFINITY));
        let v = round_trip(&s);
        assert!(v["lower_bound"].is_null() && v["gap"].is_null() && v["certificate"]["lower_bound"].is_null());
    }

    #[test]
    fn one_level_per_step_is_solved() {
        let goal = GoalSpec { target_area_m2: 1e9, area_kind: AreaKind::Paper, confidence: None };
        let s = solve_goal(&surface(), &table(1), &goal).unwrap();
        assert!(s.feasible && s.proved_optimal, "{s:?}");
        assert!(s.mix.values().all(|l| l == "LQ"));
        assert!(s.runner_up.is_none());
        assert!(s.marginals.iter().all(|m| m.to_level.is_none()));
        round_trip(&s);
        // Out of reach with the only mix there is: its cost and area, not a panic.
        let s = solve_goal(&surface(), &table(1), &GoalSpec { target_area_m2: 1.0, ..goal }).unwrap();
        assert!(!s.feasible && s.mix.values().all(|l| l == "LQ"));
        round_trip(&s);
    }
}
