//! A goal for a product: a dispersion surface, a cost table and a target area → the allocation
//! [`Problem`], and the plan written in the table's names (characteristic → level). A
//! characteristic the table does not price is held at the quality the goal gives.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::curve::CostCurve;
use super::plan::{Plan, solve};
use super::problem::{Choice, Level, Mix, Problem, Term, Variances};
use super::search::{Certificate, Options};
use crate::cost::CostTable;
use crate::dispersion::stats::{Z_975, chi2_2_95, prediction_factor};
use crate::dispersion::surface::{Contribution, Method, ModelContours, Surface, rms_errors};
use crate::error::{ValidationError, invalid};
use crate::quality::{Centring, Quality, QualityMix, QualitySpec};
use crate::rocket::Characteristic;

/// Which area the target is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AreaKind {
    /// The paper's: the ellipse on the half-widths of the two 95 % prediction intervals.
    #[default]
    Paper,
    /// The 95 % ellipse: the ellipse of the covariance's shape that holds 95 % of the rockets,
    /// π·q·√det Σ with q the quantile the impacts' distribution gives (not χ²₂(0.95)).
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

    /// The standard deviation of the log of this kind of area of run `d`: the run's own (fourth
    /// moments, or the 95 % ellipse's order statistics); normal theory for a result stored before the run
    /// kept it ([`crate::dispersion::stats::intervals::log_area_sd_normal`]).
    pub fn log_sd_of(self, d: &crate::dispersion::Dispersion) -> f64 {
        let own = match self {
            AreaKind::Paper => d.area_log_sd,
            AreaKind::Ellipse95 => d.ellipse95_log_sd,
        };
        if own > 0.0 { own } else { crate::dispersion::stats::intervals::log_area_sd_normal(d.n, d.correlation) }
    }

    /// Bounds of this kind of area of run `d` at the level of the normal quantile `z` (1.96
    /// two-sided 95 %, 1.645 one-sided): the paper's area's about its log's bias correction (sd², see
    /// [`crate::dispersion::stats::intervals::log_area_sd`]), the 95 % ellipse's about itself (no
    /// such bias was measured: −0.3 to +0.1 % at n = 1000), with Student's t at the same level.
    pub fn bounds_of(self, d: &crate::dispersion::Dispersion, z: f64) -> [f64; 2] {
        let sd = self.log_sd_of(d);
        let (shift, z) = match self {
            AreaKind::Paper => (if d.area_log_sd > 0.0 { sd * sd } else { 0.0 }, z),
            // Its sd is estimated from few order statistics: Student's t at the same level.
            AreaKind::Ellipse95 => (0.0, crate::dispersion::stats::contour::t_quantile(z, d.ellipse95_log_sd_df)),
        };
        crate::dispersion::stats::intervals::log_interval(self.of(d), sd, shift, z)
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
    /// The quality of each characteristic the cost table does not price.
    #[serde(default, skip_serializing_if = "QualityMix::is_empty")]
    pub held: QualityMix,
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

/// area / √(Var_range·Var_drift) for each kind, the 95 % ellipse's at squared radius `radius2`
/// (the surface's covariance is taken as zero: the measured correlations are |r| ≤ 0.023, so
/// √(1 − ρ²) ≥ 0.9997).
pub(super) fn area_factor(kind: AreaKind, n: usize, radius2: f64) -> f64 {
    match kind {
        AreaKind::Paper => std::f64::consts::PI * prediction_factor(n).powi(2),
        AreaKind::Ellipse95 => std::f64::consts::PI * radius2,
    }
}

/// The Cp at which a centred process has the mean squared error of `level` for characteristic `c`:
/// the level's own Cp for a centred level or a scalar kind; for a vector kind with Cpk,
/// s/√(σ² + μ²), since its variance contribution follows E[δ²] = σ² + μ² (see the surface).
fn variance_cp(c: &Characteristic, level: &crate::cost::CostLevel) -> f64 {
    let spec = QualitySpec { quality: Quality::Cp(level.cp), centring: level.cpk.map_or(Centring::Centred, Centring::Cpk) };
    let rms = rms_errors(std::slice::from_ref(c), &QualityMix::new().with(&c.name, spec))[0];
    if rms > 0.0 { c.spec_sixth() / rms } else { level.cp }
}

/// Checks that `table` and the goal's held qualities cover the characteristics of `list` exactly:
/// every one priced or held, none both, no other. Before any flight: a goal that could only fail
/// once its surface is fitted is refused at once.
pub fn check_coverage(list: &[Characteristic], table: &CostTable, goal: &GoalSpec) -> Result<(), ValidationError> {
    let names = || list.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ");
    let known = |n: &str| list.iter().any(|c| c.name == n);
    for (i, st) in table.steps.iter().enumerate() {
        if !known(&st.step) {
            return invalid(
                "cost_table_id",
                format!("the cost table prices {:?} (steps[{i}]), which is not a characteristic of the design ({})", st.step, names()),
            );
        }
    }
    for (name, q) in goal.held.iter() {
        let Some(c) = list.iter().find(|c| &c.name == name) else {
            return invalid(format!("held.{name}"), format!("is not a characteristic of the design ({})", names()));
        };
        if table.levels(name).is_some() {
            return invalid(format!("held.{name}"), "is priced by the cost table: it is chosen, not held");
        }
        q.error_model(c, &format!("held.{name}"))?;
    }
    if let Some(c) = list.iter().find(|c| table.levels(&c.name).is_none() && goal.held.get(&c.name).is_none()) {
        return invalid(
            format!("held.{}", c.name),
            format!("the cost table does not price {:?}: give the quality it is held at, or price it", c.name),
        );
    }
    Ok(())
}

/// A goal's allocation problem, and how its one limit reads as an area.
pub struct AreaProblem {
    pub problem: Problem,
    /// The area is area_factor·√(Var_range·Var_drift).
    pub area_factor: f64,
    /// The limit is on required_factor·area.
    pub required_factor: f64,
}

impl AreaProblem {
    /// The predicted area of a mix (without the required factor), m².
    pub fn area(&self, mix: &[usize]) -> f64 {
        self.area_at(&self.problem.cps(mix))
    }

    /// The predicted area at a Cp per step, m².
    pub fn area_at(&self, cp: &[f64]) -> f64 {
        let (r, d) = self.problem.conditions[0].at(cp);
        self.area_factor * (r * d).sqrt()
    }
}

/// The problem: σ_i = s_i/Cp_i (eq. (3)), so the surface's a_i·σ_i² is (a_i s_i²)·Cp_i⁻²; a
/// characteristic held at a quality adds a constant. A target on the 95 % ellipse takes its area at
/// squared radius `radius2` for every mix.
pub fn problem(surface: &Surface, table: &CostTable, goal: &GoalSpec, radius2: f64) -> Result<AreaProblem, ValidationError> {
    goal.validate()?;
    surface.validate()?;
    table.validate()?;
    check_coverage(&surface.characteristics, table, goal)?;
    let (steps, variances) = variances(surface, table, &goal.held);
    let required_factor = goal.confidence.map_or(1.0, |c| upper_factor(c, surface.log_area_sd()));
    let area_factor = area_factor(goal.area_kind, surface.n, radius2);
    Ok(AreaProblem {
        problem: Problem::single_area(steps, variances, area_factor, required_factor, goal.target_area_m2),
        area_factor,
        required_factor,
    })
}

/// The steps a table prices, and a surface's variances as posynomials in their Cp, the held
/// characteristics at their qualities. The surface, the table and their coverage are checked
/// already ([`check_coverage`]).
pub fn variances(surface: &Surface, table: &CostTable, held: &QualityMix) -> (Vec<Choice>, Variances) {
    let list = &surface.characteristics;
    let held_rms = rms_errors(list, held);
    let mut steps = Vec::new();
    // Per characteristic: its choice index, or none when held.
    let mut choice_of: Vec<Option<usize>> = Vec::with_capacity(list.len());
    for c in list {
        match table.levels(&c.name) {
            Some(levels) => {
                choice_of.push(Some(steps.len()));
                steps.push(Choice {
                    name: c.name.clone(),
                    levels: levels.iter().map(|l| Level { name: l.level.clone(), cp: variance_cp(c, l), cost: l.cost }).collect(),
                });
            }
            // Held (check_coverage made sure it is).
            None => choice_of.push(None),
        }
    }
    // Each error's root-mean-square as a monomial: s_k·Cp_j⁻¹ when chosen, a number when held.
    let factor = |k: usize| -> (f64, Option<usize>) {
        match choice_of[k] {
            Some(j) => (list[k].spec_sixth(), Some(j)),
            None => (held_rms[k], None),
        }
    };
    let term = |coef: f64, ks: &[usize]| {
        let mut t = Term::constant(coef);
        for &k in ks {
            let (x, j) = factor(k);
            t.coef_m2 *= x;
            if let Some(j) = j {
                match t.powers.iter_mut().find(|(i, _)| *i == j) {
                    Some(p) => p.1 += 1.0,
                    None => t.powers.push((j, 1.0)),
                }
            }
        }
        t
    };
    let mut range_terms: Vec<Term> = (0..list.len()).map(|k| term(surface.range_m2_per_unit2[k], &[k, k])).collect();
    let mut drift_terms: Vec<Term> = (0..list.len()).map(|k| term(surface.drift_m2_per_unit2[k], &[k, k])).collect();
    for pair in &surface.pairs {
        let (Some(i), Some(j)) = (surface.index(&pair.names[0]), surface.index(&pair.names[1])) else { continue };
        range_terms.push(term(pair.range_m2_per_unit2, &[i, j]));
        drift_terms.push(term(pair.drift_m2_per_unit2, &[i, j]));
    }
    range_terms.push(Term::constant(surface.baseline_range_var_m2));
    drift_terms.push(Term::constant(surface.baseline_drift_var_m2));
    (steps, Variances { range_terms, drift_terms })
}

/// One-sided upper confidence bound of an area over its estimate, exp(z_c·sd(ln area)).
fn upper_factor(confidence: f64, log_sd: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    (Normal::standard().inverse_cdf(confidence) * log_sd).exp()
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
    /// The range–drift correlation (0 for a Monte Carlo surface, which assumes it).
    #[serde(default)]
    pub correlation: f64,
    pub paper_area_m2: f64,
    pub paper_area_ci95_m2: [f64; 2],
    pub ellipse95_area_m2: f64,
    pub ellipse95_area_ci95_m2: [f64; 2],
    /// The 95 % ellipse's squared radius q by the surface's model of the impacts (χ²₂(0.95) = 5.99
    /// were they normal; solutions stored before it was kept read 0).
    #[serde(default)]
    pub ellipse95_radius2: f64,
    /// The share of the rockets inside the paper's ellipse, by the same model.
    #[serde(default)]
    pub paper_area_share: f64,
    /// The share the predicted 95 % ellipse holds at either end of its area's interval.
    #[serde(default)]
    pub ellipse95_share_ci95: [f64; 2],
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
    pub status: super::plan::ContinuousStatus,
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

/// The standard normal's 0.95 quantile: one-sided 95 % bounds.
pub const Z_95: f64 = 1.644_853_626_951_472_2;

/// Most correction rounds a goal makes after its first solve on given inputs.
pub const MAX_ROUNDS: i64 = 3;

/// The surface correction a solve was made on: each variance scaled by the confirming runs so far.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Correction {
    /// 1, 2 or 3: the round of correction.
    pub round: i64,
    pub range_variance_scale: f64,
    pub drift_variance_scale: f64,
}

/// What a confirming Monte Carlo run says of a solution: the solution is optimal for its surface;
/// the run says whether the rockets meet the target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// The run's area of the goal's kind and its 95 % interval.
    pub area_m2: f64,
    pub area_ci95_m2: [f64; 2],
    /// One-sided 95 % bounds of the area.
    pub lower95_m2: f64,
    pub upper95_m2: f64,
    /// The run's area is at most the target.
    pub meets_target: bool,
    /// The target holds at one-sided 95 %: the upper bound is at most the target.
    pub holds_at_95: bool,
    /// The run shows the target missed at one-sided 95 %: even the lower bound is above it. Only
    /// then is the surface corrected and the goal solved again (a miss within the run's sampling
    /// error is no evidence against the surface).
    pub missed_at_95: bool,
    pub range_sd_m: f64,
    pub drift_sd_m: f64,
    pub samples: usize,
    /// Judged on the run's control-variate estimates (the paper's area, or the 95 % ellipse's where
    /// the run was asked for it, with each rocket's linear prediction as the control), not on the
    /// plain ones; false for runs stored before them.
    #[serde(default)]
    pub controlled: bool,
}

impl Verdict {
    /// The verdict of run `r` on a target of `target_m2` on area `kind`: on the run's controlled
    /// estimates of the paper's area where it has them and they were used
    /// ([`crate::dispersion::stats::control`]), or of the 95 % ellipse's
    /// ([`crate::dispersion::stats::impact`], normal about it), else on its plain ones
    /// ([`Self::of`]).
    ///
    /// The controlled area is taken at the prediction factor k(`area_samples`) the goal's surface
    /// predicts with (the linear surface's 1000, [`crate::dispersion::linear::AREA_SAMPLES`]), not
    /// the run's own k(n): the estimate is of the rockets' spread, and the plan's area is that
    /// spread at its k. (A 200-rocket run's k² is 1.4 % above k(1000)², which the plain interval,
    /// ±20 % wide, hid; the controlled one, ±0.4 %, does not.)
    pub fn of_run(r: &crate::dispersion::EvaluationResult, kind: AreaKind, target_m2: f64, area_samples: usize) -> Self {
        if kind == AreaKind::Ellipse95 {
            // The controlled 95 % ellipse, where the run was asked for it (an ellipse goal's
            // confirming run): the one-sided bounds from its interval's sd.
            use crate::dispersion::stats::impact::ImpactStatistic;
            let ellipse = r.controlled_statistics.iter().find(|c| c.statistic == ImpactStatistic::Ellipse95Area && c.control_used);
            return match ellipse {
                Some(c) => {
                    let sd = (c.ci95[1] - c.ci95[0]) / (2.0 * Z_975);
                    let bounds = [c.value - Z_95 * sd, c.value + Z_95 * sd];
                    let d = &r.dispersion;
                    Self::judged(c.value, c.ci95, bounds, target_m2, [d.range.sd_m, d.drift.sd_m], c.n, true)
                }
                None => Self::of(&r.dispersion, kind, target_m2),
            };
        }
        let Some(c) = r.controlled.filter(|c| c.control_used) else {
            return Self::of(&r.dispersion, kind, target_m2);
        };
        use crate::dispersion::stats::prediction_factor;
        let scale = (prediction_factor(area_samples) / prediction_factor(c.n)).powi(2);
        let (area, ci95) = (c.area_m2 * scale, c.area_ci95_m2.map(|a| a * scale));
        let sd = c.area_log_sd;
        let bounds = crate::dispersion::stats::intervals::log_interval(area, sd, sd * sd, Z_95);
        Self::judged(area, ci95, bounds, target_m2, [c.range_sd_m, c.drift_sd_m], c.n, true)
    }

    /// The verdict of an area `area_m2` with its 95 % interval and one-sided 95 % bounds against
    /// `target_m2`, with the run's σs and size.
    fn judged(
        area_m2: f64,
        area_ci95_m2: [f64; 2],
        [lower, upper]: [f64; 2],
        target_m2: f64,
        sd_m: [f64; 2],
        samples: usize,
        controlled: bool,
    ) -> Self {
        Verdict {
            area_m2,
            area_ci95_m2,
            lower95_m2: lower,
            upper95_m2: upper,
            meets_target: area_m2 <= target_m2,
            holds_at_95: upper <= target_m2,
            missed_at_95: lower > target_m2,
            range_sd_m: sd_m[0],
            drift_sd_m: sd_m[1],
            samples,
            controlled,
        }
    }

    /// The verdict of run `d` on a target of `target_m2` on area `kind`.
    pub fn of(d: &crate::dispersion::Dispersion, kind: AreaKind, target_m2: f64) -> Self {
        Self::judged(kind.of(d), kind.bounds_of(d, Z_975), kind.bounds_of(d, Z_95), target_m2, [d.range.sd_m, d.drift.sd_m], d.n, false)
    }

    /// The correction this confirming run of `solution` calls for, if any: the run shows the target
    /// missed at one-sided 95 %, the goal is feasible, and fewer than [`MAX_ROUNDS`] corrections
    /// were made. An infeasible goal gets none: no mix meets its target, so there is nothing to
    /// correct toward, and its one answer is the smallest area reachable (a round would only store
    /// the same mix again). The CLI and the service both decide by this.
    pub fn correction_due(&self, solution: &Solution) -> Option<Correction> {
        let round = solution.correction.map_or(0, |c| c.round);
        (self.missed_at_95 && solution.feasible && round < MAX_ROUNDS).then(|| self.correction(solution))
    }

    /// The correction after `solution` (solved on `prior`, if corrected already): each variance
    /// scaled by the run's over the prediction.
    pub fn correction(&self, solution: &Solution) -> Correction {
        let prior = solution.correction.unwrap_or(Correction { round: 0, range_variance_scale: 1.0, drift_variance_scale: 1.0 });
        let ratio = |run: f64, predicted: f64| if predicted > 0.0 { (run / predicted).powi(2) } else { 1.0 };
        Correction {
            round: prior.round + 1,
            range_variance_scale: prior.range_variance_scale * ratio(self.range_sd_m, solution.predicted.range_sd_m),
            drift_variance_scale: prior.drift_variance_scale * ratio(self.drift_sd_m, solution.predicted.drift_sd_m),
        }
    }
}

/// Whether the sampling error of a Monte Carlo surface could change the choice.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SamplingRisk {
    /// The chosen mix's predicted area at the upper end of its one-sided 95 % interval.
    pub chosen_upper95_m2: f64,
    /// The chosen mix may miss the target within the surface's sampling error (its upper bound is
    /// above the target), and then the runner-up (or a dearer mix) would take its place.
    pub runner_up_could_overtake: bool,
    /// The cheaper mix closest to the target meets it within the sampling error (its lower bound
    /// is at most the target), and so could take the chosen mix's place.
    pub cheaper_could_qualify: bool,
}

/// A solved goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// Whether some mix meets the target. When not, `mix` is the cheapest of the smallest area.
    pub feasible: bool,
    pub mix: BTreeMap<String, String>,
    pub mix_cp: BTreeMap<String, f64>,
    /// Cpk of the chosen levels that are not centred.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub mix_cpk: BTreeMap<String, f64>,
    /// The characteristics held at the goal's qualities (the table does not price them).
    #[serde(default, skip_serializing_if = "QualityMix::is_empty")]
    pub held: QualityMix,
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
    /// The surface it is optimal for (`proved_optimal` is a proof for that surface, not for the
    /// rockets: the confirming run is the judge).
    #[serde(default)]
    pub surface_method: Method,
    /// The terms of a linear surface that came from Monte Carlo runs (its check found them not
    /// linear): the prediction above is made with them. Absent when there are none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub monte_carlo_terms: Vec<String>,
    /// The surface's correction by confirming runs, from round 1 (none on a first solve).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub correction: Option<Correction>,
    /// What drives the chosen mix's predicted dispersion, largest area share first.
    #[serde(default)]
    pub contributions: Vec<Contribution>,
    /// A Monte Carlo surface: whether its sampling error could change the choice.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampling: Option<SamplingRisk>,
}

impl Solution {
    /// The whole mix as the Monte Carlo takes it: each chosen level by its Cp (and Cpk), and the
    /// held characteristics at their qualities.
    pub fn quality_mix(&self) -> QualityMix {
        quality_mix(&self.held, &self.mix_cp, &self.mix_cpk)
    }
}

/// A mix in the table's names, with the table's Cp of each level (and its Cpk in `cpk`).
fn named_with_cpk(ap: &AreaProblem, table: &CostTable, mix: &Mix) -> (NamedMix, BTreeMap<String, f64>) {
    named_at(&ap.problem, table, mix, ap.area(mix))
}

/// A mix of `p` in the table's names, of area `area_m2`, and the Cpk of its levels off centre.
pub(super) fn named_at(p: &Problem, table: &CostTable, mix: &Mix, area_m2: f64) -> (NamedMix, BTreeMap<String, f64>) {
    let level = |s: &Choice, l: usize| table.levels(&s.name).and_then(|ls| ls.iter().find(|x| x.level == s.levels[l].name)).cloned();
    let mut cpk = BTreeMap::new();
    let mut cp = BTreeMap::new();
    for (s, &l) in p.steps.iter().zip(mix) {
        let t = level(s, l);
        cp.insert(s.name.clone(), t.as_ref().map_or(s.levels[l].cp, |t| t.cp));
        if let Some(k) = t.and_then(|t| t.cpk) {
            cpk.insert(s.name.clone(), k);
        }
    }
    let named = NamedMix {
        mix: p.steps.iter().zip(mix).map(|(s, &l)| (s.name.clone(), s.levels[l].name.clone())).collect(),
        cp,
        cost: p.cost(mix),
        area_m2,
    };
    (named, cpk)
}

fn named(p: &AreaProblem, table: &CostTable, mix: &Mix) -> NamedMix {
    named_with_cpk(p, table, mix).0
}

/// The predicted areas of `mix`. The 95 % ellipse takes the surface's range–drift covariance
/// (√det Σ) and the squared radius its model of the impacts gives the mix ([`Surface::contours`]);
/// the optimiser holds it to √(Var_r·Var_d), the bound at zero correlation, which keeps the
/// constraint a posynomial and costs at most the factor 1/√(1 − ρ²) of area (1.00001 at the
/// reference rocket's predicted ρ of 0.0052).
fn predicted(surface: &Surface, mix: &QualityMix, contours: ModelContours) -> Predicted {
    let (vr, vd, _) = surface.predict(mix);
    let cov = surface.covariance(&rms_errors(&surface.characteristics, mix));
    let spread = (Z_975 * surface.log_area_sd()).exp();
    let paper = area_factor(AreaKind::Paper, surface.n, contours.radius2) * (vr * vd).sqrt();
    let ellipse = area_factor(AreaKind::Ellipse95, surface.n, contours.radius2) * (vr * vd - cov * cov).max(0.0).sqrt();
    Predicted {
        range_sd_m: vr.sqrt(),
        drift_sd_m: vd.sqrt(),
        correlation: if vr > 0.0 && vd > 0.0 { cov / (vr * vd).sqrt() } else { 0.0 },
        paper_area_m2: paper,
        paper_area_ci95_m2: [paper / spread, paper * spread],
        ellipse95_area_m2: ellipse,
        ellipse95_area_ci95_m2: [ellipse / spread, ellipse * spread],
        ellipse95_radius2: contours.radius2,
        paper_area_share: contours.paper_share,
        ellipse95_share_ci95: contours.share_ci95,
    }
}

/// The trade-off curve of a cost table on a surface: every non-dominated mix, by increasing cost
/// (`None` past [`super::exhaustive::TRADEOFF_MAX_MIXES`] mixes). On the 95 % ellipse every mix's
/// area takes the squared radius of the cheapest mix's (each mix's own would need a sampling of the
/// model per mix; the radius moves by a few percent between mixes).
pub fn tradeoff(surface: &Surface, table: &CostTable, kind: AreaKind, held: &QualityMix) -> Result<Option<Vec<NamedMix>>, ValidationError> {
    let goal = GoalSpec { target_area_m2: 1.0, area_kind: kind, confidence: None, held: held.clone() };
    let first = problem(surface, table, &goal, chi2_2_95())?;
    let radius2 = match kind {
        AreaKind::Paper => chi2_2_95(),
        AreaKind::Ellipse95 => {
            let cheapest: Mix = first
                .problem
                .steps
                .iter()
                .map(|s| (0..s.levels.len()).min_by(|&a, &b| s.levels[a].cost.total_cmp(&s.levels[b].cost)).unwrap_or(0))
                .collect();
            let (named, cpk) = named_with_cpk(&first, table, &cheapest);
            surface.contours(&whole_mix(&named, &cpk, held)).radius2
        }
    };
    let p = problem(surface, table, &goal, radius2)?;
    Ok(super::exhaustive::tradeoff(&p.problem).map(|t| t.iter().map(|pt| named(&p, table, &pt.mix)).collect()))
}

/// The whole mix of a named mix (the table's levels by their Cp, and the Cpk of those off centre)
/// with the held qualities.
pub(super) fn whole_mix(named: &NamedMix, cpk: &BTreeMap<String, f64>, held: &QualityMix) -> QualityMix {
    quality_mix(held, &named.cp, cpk)
}

/// The held qualities with each chosen level at its Cp (and its Cpk, where `cpk` gives one).
pub fn quality_mix(held: &QualityMix, cp: &BTreeMap<String, f64>, cpk: &BTreeMap<String, f64>) -> QualityMix {
    let mut whole = held.clone();
    for (name, cp) in cp {
        let centring = cpk.get(name).map_or(Centring::Centred, |k| Centring::Cpk(*k));
        whole.set(name, QualitySpec { quality: Quality::Cp(*cp), centring });
    }
    whole
}

/// Most solves of a goal on the 95 % ellipse while its squared radius settles.
pub(super) const RADIUS_ROUNDS: usize = 4;

/// What [`settled`] gives: the problem, its plan, the q it was solved at, and the chosen mix's
/// contours when they were sampled.
type Settled = (AreaProblem, Plan, f64, Option<ModelContours>);

/// The problem and its plan. On the 95 % ellipse the area's squared radius q depends on the mix
/// (how heavy its impacts' tails are), which a geometric programme cannot carry: the goal is solved
/// at q of the last chosen mix until the choice keeps its own q; if it has not settled in
/// [`RADIUS_ROUNDS`], at the largest q met, which no mix met has exceeded. The proof is then a proof
/// at that q.
fn settled(surface: &Surface, table: &CostTable, goal: &GoalSpec) -> Result<Settled, ValidationError> {
    let mut radius2 = chi2_2_95();
    let mut largest = radius2;
    for _ in 0..RADIUS_ROUNDS {
        let p = problem(surface, table, goal, radius2)?;
        let plan = solve(&p.problem, Options::default());
        if goal.area_kind != AreaKind::Ellipse95 {
            return Ok((p, plan, radius2, None));
        }
        let Some(best) = plan.best.as_ref() else { return Ok((p, plan, radius2, None)) };
        let (named, cpk) = named_with_cpk(&p, table, &best.mix);
        let own = surface.contours(&whole_mix(&named, &cpk, &goal.held));
        if (own.radius2 - radius2).abs() <= 1e-12 * own.radius2 {
            return Ok((p, plan, radius2, Some(own)));
        }
        largest = largest.max(own.radius2);
        radius2 = own.radius2;
    }
    let p = problem(surface, table, goal, largest)?;
    let plan = solve(&p.problem, Options::default());
    Ok((p, plan, largest, None))
}

/// What one level up on each step costs and saves in area, from `mix`.
fn marginals(p: &AreaProblem, plan: &Plan, mix: &Mix) -> Vec<StepMarginal> {
    let steps = &p.problem.steps;
    let area = p.area(mix);
    plan.marginals
        .iter()
        .map(|m| {
            let saved = m.to_level.map(|l| {
                let mut up = mix.clone();
                up[m.step] = l;
                area - p.area(&up)
            });
            StepMarginal {
                step: steps[m.step].name.clone(),
                from_level: steps[m.step].levels[mix[m.step]].name.clone(),
                to_level: m.to_level.map(|l| steps[m.step].levels[l].name.clone()),
                extra_cost: m.extra_cost,
                area_saved_m2: saved,
                cost_per_m2: m.extra_cost.zip(saved).and_then(|(extra, saved)| (saved > 0.0).then(|| extra / saved)),
            }
        })
        .collect()
}

/// Solves a goal on a surface with a cost table.
pub fn solve_goal(surface: &Surface, table: &CostTable, goal: &GoalSpec) -> Result<Solution, ValidationError> {
    let (p, plan, radius2, contours) = settled(surface, table, goal)?;
    let best = plan.best.as_ref().ok_or_else(|| ValidationError::new("steps", "no mix to choose from"))?;
    let (chosen, chosen_cpk) = named_with_cpk(&p, table, &best.mix);
    let whole = whole_mix(&chosen, &chosen_cpk, &goal.held);
    let mut pred = predicted(surface, &whole, contours.unwrap_or_else(|| surface.contours(&whole)));
    if goal.area_kind == AreaKind::Ellipse95 && pred.ellipse95_radius2 < radius2 {
        // Not settled: the area the target was held to is at the larger radius.
        let scale = radius2 / pred.ellipse95_radius2;
        pred.ellipse95_area_m2 *= scale;
        pred.ellipse95_area_ci95_m2 = pred.ellipse95_area_ci95_m2.map(|a| a * scale);
        pred.ellipse95_radius2 = radius2;
    }
    let (area, ci) = match goal.area_kind {
        AreaKind::Paper => (pred.paper_area_m2, pred.paper_area_ci95_m2),
        AreaKind::Ellipse95 => (pred.ellipse95_area_m2, pred.ellipse95_area_ci95_m2),
    };
    let step_name = |i: usize| p.problem.steps[i].name.clone();
    let log_sd = surface.log_area_sd();
    let sampling = (surface.method == Method::MonteCarlo && plan.feasible).then(|| {
        let chosen_upper95_m2 = area * (Z_95 * log_sd).exp();
        // The cheaper mixes all miss the target; the one that misses least could qualify.
        let cheaper_least_area =
            plan.tradeoff.as_ref().and_then(|t| t.iter().filter(|pt| pt.cost < best.cost).map(|pt| p.area(&pt.mix)).reduce(f64::min));
        SamplingRisk {
            chosen_upper95_m2,
            runner_up_could_overtake: chosen_upper95_m2 * p.required_factor > goal.target_area_m2,
            cheaper_could_qualify: cheaper_least_area
                .is_some_and(|a| a * p.required_factor * (-Z_95 * log_sd).exp() <= goal.target_area_m2),
        }
    });
    Ok(Solution {
        surface_method: surface.method,
        monte_carlo_terms: surface.monte_carlo_terms.clone(),
        correction: None,
        contributions: surface.contributions(&whole),
        sampling,
        feasible: plan.feasible,
        mix: chosen.mix,
        mix_cp: chosen.cp,
        mix_cpk: chosen_cpk,
        held: goal.held.clone(),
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
        runner_up: plan.runner_up.as_ref().map(|r| RunnerUp { named: named(&p, table, &r.mix), margin: r.cost - best.cost }),
        marginals: marginals(&p, &plan, &best.mix),
        continuous: ContinuousOptimum {
            status: plan.continuous.status.clone(),
            cp: plan.continuous.cp.as_ref().map(|cp| cp.iter().enumerate().map(|(i, c)| (step_name(i), *c)).collect()),
            cost: plan.continuous.cost,
            area_m2: plan.continuous.cp.as_ref().map(|cp| p.area_at(cp)),
            curves: plan.continuous.curves.iter().enumerate().map(|(i, c)| (step_name(i), *c)).collect(),
        },
        smallest_area_m2: p.area(&super::plan::best_quality(&p.problem)),
        tradeoff: plan.tradeoff.as_ref().map(|t| t.iter().map(|pt| named(&p, table, &pt.mix)).collect()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A surface of the reference rocket's magnitude (nozzle dominant), with one pair term.
    fn surface() -> Surface {
        Surface {
            characteristics: crate::rocket::reference_design().characteristics,
            range_m2_per_unit2: vec![8_000.0, 60_000.0, 30_000.0, 5_500_000.0],
            drift_m2_per_unit2: vec![2_500.0, 20_000.0, 9_000.0, 2_000_000.0],
            baseline_range_var_m2: 0.0,
            baseline_drift_var_m2: 0.0,
            n: 1000,
            pairs: vec![crate::dispersion::surface::PairTerm {
                names: ["propellant".into(), "nozzle".into()],
                range_m2_per_unit2: 900.0,
                drift_m2_per_unit2: 300.0,
            }],
            method: crate::dispersion::surface::Method::MonteCarlo,
            covariance_m2_per_unit2: Vec::new(),
            baseline_covariance_m2: 0.0,
            model_area_error: 0.0,
            sampling_log_area_sd: 0.0,
            monte_carlo_terms: Vec::new(),
        }
    }

    fn table(levels_per_step: usize) -> CostTable {
        let levels = [("LQ", 0.8335, 10.0), ("SQ", 1.165, 16.0), ("HQ", 1.835, 30.0)];
        let steps: Vec<serde_json::Value> = surface()
            .characteristics
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let ls: Vec<serde_json::Value> = levels[..levels_per_step]
                    .iter()
                    .map(|(name, cp, cost)| serde_json::json!({"level": name, "cp": cp, "cost": cost * (1.0 + k as f64)}))
                    .collect();
                serde_json::json!({"step": c.name, "levels": ls})
            })
            .collect();
        serde_json::from_value(serde_json::json!({"currency": "EUR", "steps": steps})).unwrap()
    }

    fn goal(target_area_m2: f64) -> GoalSpec {
        GoalSpec { target_area_m2, area_kind: AreaKind::Paper, confidence: None, held: QualityMix::new() }
    }

    #[test]
    fn a_characteristic_the_table_leaves_out_is_held_or_refused() {
        let mut t = table(3);
        t.steps.retain(|s| s.step != "warhead");
        assert_eq!(solve_goal(&surface(), &t, &goal(60_000.0)).unwrap_err().field, "held.warhead");
        let held = GoalSpec { held: QualityMix::new().with("warhead", Quality::Standard), ..goal(60_000.0) };
        let s = solve_goal(&surface(), &t, &held).unwrap();
        assert!(!s.mix.contains_key("warhead") && s.quality_mix().get("warhead").unwrap().quality == Quality::Standard);
        assert_eq!(s.quality_mix().len(), 4);
        // Held at the quality the full table chose gives the same area for that mix.
        let full = solve_goal(&surface(), &table(3), &goal(60_000.0)).unwrap();
        let (_, _, a_full) = surface().predict(&full.quality_mix());
        assert!((a_full - full.predicted.paper_area_m2).abs() < 1e-9 * a_full);
        // A name the design does not have, or held and priced at once, is refused with its field.
        let stranger = GoalSpec { held: QualityMix::new().with("fin_cant", Quality::Low), ..goal(60_000.0) };
        assert_eq!(solve_goal(&surface(), &table(3), &stranger).unwrap_err().field, "held.fin_cant");
        let both = GoalSpec { held: QualityMix::new().with("nozzle", Quality::Low), ..goal(60_000.0) };
        assert_eq!(solve_goal(&surface(), &table(3), &both).unwrap_err().field, "held.nozzle");
        let mut odd = table(3);
        odd.steps[0].step = "fin_alignment".into();
        assert_eq!(solve_goal(&surface(), &odd, &goal(60_000.0)).unwrap_err().field, "cost_table_id");
    }

    #[test]
    fn an_off_centre_level_costs_area_as_its_mean_squared_error_says() {
        // The nozzle's SQ level off centre (Cpk 0.6 at Cp 1.165: the mean 0.49 of the half-width off
        // the middle) is worse than centred SQ: its variance Cp is lower.
        let mut t = table(3);
        let nozzle = t.steps.iter_mut().find(|s| s.step == "nozzle").unwrap();
        nozzle.levels[1].cpk = Some(0.6);
        let p = problem(&surface(), &t, &goal(60_000.0), chi2_2_95()).unwrap();
        let cp_var = p.problem.steps[3].levels[1].cp;
        let c = &surface().characteristics[3];
        let (sigma, mean) = (c.spec_sixth() / 1.165, (1.0 - 0.6 / 1.165) * 0.5 * (c.usl - c.lsl));
        assert!((cp_var - c.spec_sixth() / (sigma * sigma + mean * mean).sqrt()).abs() < 1e-12);
        assert!(cp_var < 1.165 && cp_var > 0.0, "{cp_var}");
        let s = solve_goal(&surface(), &t, &goal(60_000.0)).unwrap();
        if s.mix["nozzle"] == "SQ" {
            assert_eq!(s.mix_cpk.get("nozzle"), Some(&0.6));
            assert_eq!(s.mix_cp["nozzle"], 1.165, "the table's Cp is reported");
        }
        round_trip(&s);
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
        let goal = goal(60_000.0);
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
        let s = solve_goal(&surface(), &table(3), &goal(1.0)).unwrap();
        assert!(!s.feasible);
        assert_eq!((s.lower_bound, s.gap), (f64::INFINITY, f64::INFINITY));
        let v = round_trip(&s);
        assert!(v["lower_bound"].is_null() && v["gap"].is_null() && v["certificate"]["lower_bound"].is_null());
    }

    /// A run's dispersion with these σ, n and no correlation (the paper's area from them).
    fn run(range_sd: f64, drift_sd: f64, n: usize) -> crate::dispersion::Dispersion {
        let mut d = crate::dispersion::dispersion(&[0.0, 1.0, 2.0, 3.0, 4.0], &[1.0, 0.0, 2.0, 4.0, 3.0]).unwrap();
        d.n = n;
        d.correlation = 0.0;
        d.range.sd_m = range_sd;
        d.drift.sd_m = drift_sd;
        let k = prediction_factor(n);
        d.area_m2 = std::f64::consts::PI * k * k * range_sd * drift_sd;
        d.area_log_sd = crate::dispersion::stats::intervals::log_area_sd_normal(n, 0.0);
        d
    }

    #[test]
    fn a_verdict_corrects_only_a_miss_beyond_the_runs_sampling_error() {
        let s = solve_goal(&surface(), &table(3), &goal(60_000.0)).unwrap();
        let sd = crate::dispersion::stats::intervals::log_area_sd_normal(1000, 0.0);
        let at = |area_over_target: f64| {
            // Both σ scaled alike: the area by their product.
            let f = (area_over_target * 60_000.0 / s.predicted.paper_area_m2).sqrt();
            Verdict::of(&run(s.predicted.range_sd_m * f, s.predicted.drift_sd_m * f, 1000), AreaKind::Paper, 60_000.0)
        };
        // The paper's area's bounds are area·exp(sd² ± z·sd): missed when area/target > exp(z·sd − sd²),
        // held when area/target ≤ exp(−z·sd − sd²).
        let just_over = at((Z_95 * sd - sd * sd).exp() * 0.999);
        assert!(!just_over.meets_target && !just_over.missed_at_95 && !just_over.holds_at_95);
        let beyond = at((Z_95 * sd - sd * sd).exp() * 1.001);
        assert!(beyond.missed_at_95);
        let under = at((-Z_95 * sd - sd * sd).exp() * 0.999);
        assert!(under.holds_at_95 && under.meets_target);
        let not_quite = at((-Z_95 * sd - sd * sd).exp() * 1.001);
        assert!(!not_quite.holds_at_95 && not_quite.meets_target);
        // The correction is the run's variance over the prediction, compounded over rounds.
        let c = beyond.correction(&s);
        let expected = (beyond.range_sd_m / s.predicted.range_sd_m).powi(2);
        assert!((c.range_variance_scale - expected).abs() < 1e-12 && c.round == 1);
        let second = Solution { correction: Some(c), ..s.clone() };
        let c2 = beyond.correction(&second);
        assert!((c2.range_variance_scale - expected * expected).abs() < 1e-12 && c2.round == 2);
        // The scaled surface predicts the run's variances for that mix.
        let scaled = surface().scaled(c.range_variance_scale, c.drift_variance_scale);
        let (vr, vd, _) = scaled.predict(&s.quality_mix());
        assert!((vr.sqrt() / beyond.range_sd_m - 1.0).abs() < 1e-9 && (vd.sqrt() / beyond.drift_sd_m - 1.0).abs() < 1e-9);
    }

    #[test]
    fn one_level_per_step_is_solved() {
        let goal = goal(1e9);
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
