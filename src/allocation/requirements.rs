//! Requirement sheets: requirements as engineers write them (the paper's area, the 95 % ellipse,
//! σ or probable error in range and deflection, CEP, the probability of a box or a disk), each
//! holding in every condition it names (a scenario: range, site, wind, motor temperature), solved
//! for the cheapest mix with proof; and the dual, the best precision within a budget
//! (docs/requirements.md).
//!
//! Each requirement in each condition is one [`Limit`] of the allocation [`Problem`] on that
//! condition's surface. The probable errors, the CEP and the probabilities depend on the impacts'
//! shape, which is not normal (a tilt at a uniform roll angle is heavy-tailed): the optimiser holds
//! each to the normal formula with a shape factor (`spread`, or the PE's factor), taken from the
//! surface's model of the impacts ([`Surface::model_draws`]) at the chosen mix and settled as the
//! 95 % ellipse's q is ([`super::goal`]): solved again at the chosen mix's own factors until the
//! choice keeps them, else at the largest met. The proof is exact for the problem at those factors,
//! and the answer says so. Each cell's predicted value is the model's own, from its draws, with its
//! interval.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::budget::best_within;
use super::goal::{AreaKind, RADIUS_ROUNDS, area_factor, named_at, variances, whole_mix};
use super::plan::solve;
use super::problem::{Limit, Measure, Mix, Problem};
use super::search::{Certificate, Found, Options};
use crate::cost::CostTable;
use crate::dispersion::stats::chi2_2_95;
use crate::dispersion::stats::empirical::{Estimate, quantile_estimate, share_estimate};
use crate::dispersion::stats::impact::ImpactStatistic;
use crate::dispersion::stats::normal2d::{PE_PER_SD, box_probability, cep, disk_probability};
use crate::dispersion::surface::{ModelDraws, Surface};
use crate::error::{Shown, ValidationError, invalid};
use crate::quality::QualityMix;

/// What a requirement bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RequirementKind {
    /// The paper's area (the ellipse on the two 95 % prediction intervals), m².
    PaperArea,
    /// The ellipse that holds 95 % of the rockets, m².
    Ellipse95Area,
    /// The standard deviation in range, m.
    SdRange,
    /// The standard deviation in deflection (drift), m.
    SdDeflection,
    /// The probable error in range (half the width of the central 50 %; 0.6745 σ when normal), m.
    PeRange,
    PeDeflection,
    /// The circular error probable about the mean point of impact, m.
    Cep,
    /// The probability of landing inside a box about the aim point, at least.
    Box,
    /// The probability of landing inside a disk about the aim point, at least.
    Circle,
}

impl RequirementKind {
    pub fn is_probability(self) -> bool {
        matches!(self, RequirementKind::Box | RequirementKind::Circle)
    }

    fn is_spread(self) -> bool {
        matches!(self, RequirementKind::SdRange | RequirementKind::SdDeflection | RequirementKind::PeRange | RequirementKind::PeDeflection)
    }

    /// Its name on the wire (`pe_range`).
    pub fn as_str(self) -> &'static str {
        match self {
            RequirementKind::PaperArea => "paper_area",
            RequirementKind::Ellipse95Area => "ellipse95_area",
            RequirementKind::SdRange => "sd_range",
            RequirementKind::SdDeflection => "sd_deflection",
            RequirementKind::PeRange => "pe_range",
            RequirementKind::PeDeflection => "pe_deflection",
            RequirementKind::Cep => "cep",
            RequirementKind::Box => "box",
            RequirementKind::Circle => "circle",
        }
    }

    /// The unit of its limit and value.
    pub fn unit(self) -> &'static str {
        match self {
            RequirementKind::PaperArea | RequirementKind::Ellipse95Area => "m²",
            RequirementKind::Box | RequirementKind::Circle => "probability",
            _ => "m",
        }
    }
}

/// One requirement as written: a kind, its limit and the conditions it holds in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Requirement {
    pub kind: RequirementKind,
    /// The largest value allowed: m² for an area; m for σ, PE and CEP.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// σ or PE as a fraction of the condition's range (1/200 = 0.005), instead of `max`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_fraction_of_range: Option<f64>,
    /// A box's whole length in range and width in deflection, m, centred on the aim point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width_m: Option<f64>,
    /// A disk's radius about the aim point, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
    /// A box's or a disk's least probability, in (0.5, 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_probability: Option<f64>,
    /// A box's mean point of impact off the aim point (range, deflection), m: a systematic error the
    /// surface does not carry (its model puts the mean point on the aim point). Inside the box.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias_m: Option<[f64; 2]>,
    /// The names of the conditions it must hold in; all when empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub conditions: Vec<String>,
}

impl Requirement {
    /// A requirement of `kind` with nothing else set.
    pub fn of(kind: RequirementKind) -> Self {
        Requirement {
            kind,
            max: None,
            max_fraction_of_range: None,
            length_m: None,
            width_m: None,
            radius_m: None,
            min_probability: None,
            bias_m: None,
            conditions: Vec::new(),
        }
    }

    /// Checks the fields its kind needs and refuses the others; `at` is its field path
    /// (`requirements[2]`), `conditions` the goal's condition names.
    pub fn validate(&self, at: &str, conditions: &[&str]) -> Result<(), ValidationError> {
        let positive = |name: &str, v: Option<f64>| -> Result<f64, ValidationError> {
            match v {
                Some(x) if x.is_finite() && x > 0.0 => Ok(x),
                Some(x) => invalid(format!("{at}.{name}"), format!("must be a finite number > 0 (got {})", Shown(x))),
                None => invalid(format!("{at}.{name}"), format!("is required for kind {}", self.kind.as_str())),
            }
        };
        let absent = |name: &str, given: bool| -> Result<(), ValidationError> {
            if given { invalid(format!("{at}.{name}"), format!("does not apply to kind {}", self.kind.as_str())) } else { Ok(()) }
        };
        let k = self.kind;
        if k.is_spread() {
            match (self.max, self.max_fraction_of_range) {
                (Some(_), Some(_)) => {
                    return invalid(format!("{at}.max_fraction_of_range"), "give max (m) or max_fraction_of_range, not both");
                }
                (None, Some(f)) => {
                    positive("max_fraction_of_range", Some(f))?;
                }
                (m, None) => {
                    positive("max", m)?;
                }
            }
        } else if k.is_probability() {
            absent("max", self.max.is_some())?;
            absent("max_fraction_of_range", self.max_fraction_of_range.is_some())?;
            let p = self.min_probability;
            match p {
                Some(p) if p > 0.5 && p < 1.0 => {}
                Some(p) => return invalid(format!("{at}.min_probability"), format!("must be above 0.5 and below 1 (got {})", Shown(p))),
                None => return invalid(format!("{at}.min_probability"), format!("is required for kind {}", self.kind.as_str())),
            }
        } else {
            positive("max", self.max)?;
            absent("max_fraction_of_range", self.max_fraction_of_range.is_some())?;
            absent("min_probability", self.min_probability.is_some())?;
        }
        if k == RequirementKind::Box {
            let (l, w) = (positive("length_m", self.length_m)?, positive("width_m", self.width_m)?);
            if let Some([br, bd]) = self.bias_m
                && !(br.is_finite() && bd.is_finite() && br.abs() < 0.5 * l && bd.abs() < 0.5 * w)
            {
                return invalid(
                    format!("{at}.bias_m"),
                    "must be finite and put the mean point inside the box (|range| < length_m/2, |deflection| < width_m/2)",
                );
            }
        } else {
            absent("length_m", self.length_m.is_some())?;
            absent("width_m", self.width_m.is_some())?;
            absent("bias_m", self.bias_m.is_some())?;
        }
        if k == RequirementKind::Circle {
            positive("radius_m", self.radius_m)?;
        } else {
            absent("radius_m", self.radius_m.is_some())?;
        }
        for (i, c) in self.conditions.iter().enumerate() {
            if !conditions.contains(&c.as_str()) {
                return invalid(format!("{at}.conditions[{i}]"), format!("is not a condition of the goal ({})", conditions.join(", ")));
            }
        }
        Ok(())
    }

    /// The statistic of a run's impacts it bounds, where it is one read off the impacts about their
    /// mean point (the PEs, the CEP, the disk, the box and the 95 % ellipse); `None` for σ and the
    /// paper's area, which the run's summary and its controlled block carry.
    pub fn impact_statistic(&self) -> Option<ImpactStatistic> {
        match self.kind {
            RequirementKind::PeRange => Some(ImpactStatistic::PeRange),
            RequirementKind::PeDeflection => Some(ImpactStatistic::PeDeflection),
            RequirementKind::Cep => Some(ImpactStatistic::Cep),
            RequirementKind::Circle => Some(ImpactStatistic::Circle { radius_m: self.radius_m.unwrap_or(0.0) }),
            RequirementKind::Box => Some(ImpactStatistic::Box {
                half_m: [0.5 * self.length_m.unwrap_or(0.0), 0.5 * self.width_m.unwrap_or(0.0)],
                bias_m: self.bias_m.unwrap_or([0.0; 2]),
            }),
            RequirementKind::Ellipse95Area => Some(ImpactStatistic::Ellipse95Area),
            RequirementKind::PaperArea | RequirementKind::SdRange | RequirementKind::SdDeflection => None,
        }
    }

    /// Whether it holds in the condition named `name`.
    pub fn applies_to(&self, name: &str) -> bool {
        self.conditions.is_empty() || self.conditions.iter().any(|c| c == name)
    }

    /// Its limit in the allocation's terms at a condition of range `range_m`: for the
    /// probabilities, the largest miss probability.
    fn limit_value(&self, range_m: f64) -> f64 {
        match (self.kind.is_probability(), self.max, self.max_fraction_of_range) {
            (true, ..) => 1.0 - self.min_probability.unwrap_or(1.0),
            (false, Some(m), _) => m,
            (false, None, Some(f)) => f * range_m,
            (false, None, None) => f64::NAN,
        }
    }

    /// The limit as the engineer reads it: m², m, or the least probability.
    fn written_limit(&self, range_m: f64) -> f64 {
        if self.kind.is_probability() { self.min_probability.unwrap_or(f64::NAN) } else { self.limit_value(range_m) }
    }
}

/// One condition of a goal: its name, its range and the surface of the design in it.
#[derive(Debug, Clone, Copy)]
pub struct Condition<'a> {
    pub name: &'a str,
    pub range_m: f64,
    pub surface: &'a Surface,
}

/// A shape factor per limit: 1, q or the PE's ratio before the first settling.
fn initial_shape(r: &Requirement) -> f64 {
    match r.kind {
        RequirementKind::Ellipse95Area => chi2_2_95(),
        RequirementKind::PeRange | RequirementKind::PeDeflection => PE_PER_SD,
        _ => 1.0,
    }
}

/// The measure of `r` on a surface of `n` runs at shape factor `shape`.
fn measure(r: &Requirement, n: usize, shape: f64) -> Measure {
    match r.kind {
        RequirementKind::PaperArea => Measure::Area { factor: area_factor(AreaKind::Paper, n, 0.0) },
        RequirementKind::Ellipse95Area => Measure::Area { factor: area_factor(AreaKind::Ellipse95, n, shape) },
        RequirementKind::SdRange => Measure::RangeSd { factor: 1.0 },
        RequirementKind::SdDeflection => Measure::DriftSd { factor: 1.0 },
        RequirementKind::PeRange => Measure::RangeSd { factor: shape },
        RequirementKind::PeDeflection => Measure::DriftSd { factor: shape },
        RequirementKind::Cep => Measure::Cep { spread: shape },
        RequirementKind::Circle => Measure::CircleMiss { radius_m: r.radius_m.unwrap_or(0.0), spread: shape },
        RequirementKind::Box => Measure::BoxMiss {
            half_m: [0.5 * r.length_m.unwrap_or(0.0), 0.5 * r.width_m.unwrap_or(0.0)],
            bias_m: r.bias_m.unwrap_or([0.0; 2]),
            spread: shape,
        },
    }
}

/// A requirement in a condition: which of each, and its limit.
#[derive(Debug, Clone, Copy)]
struct Cellref {
    requirement: usize,
    condition: usize,
}

/// The cells of a sheet: every requirement in every condition it applies to.
fn cells(requirements: &[Requirement], conditions: &[Condition]) -> Vec<Cellref> {
    let mut out = Vec::new();
    for (i, r) in requirements.iter().enumerate() {
        for (c, cond) in conditions.iter().enumerate() {
            if r.applies_to(cond.name) {
                out.push(Cellref { requirement: i, condition: c });
            }
        }
    }
    out
}

/// The problem of a sheet at shape factors `shapes` (one per cell).
fn sheet_problem(
    conditions: &[Condition],
    table: &CostTable,
    held: &QualityMix,
    requirements: &[Requirement],
    cellrefs: &[Cellref],
    shapes: &[f64],
) -> Problem {
    let built: Vec<_> = conditions.iter().map(|c| variances(c.surface, table, held)).collect();
    let steps = built[0].0.clone();
    let limits = cellrefs
        .iter()
        .zip(shapes)
        .map(|(cell, &shape)| {
            let r = &requirements[cell.requirement];
            let cond = &conditions[cell.condition];
            Limit { condition: cell.condition, measure: measure(r, cond.surface.n, shape), max: r.limit_value(cond.range_m) }
        })
        .collect();
    Problem { steps, conditions: built.into_iter().map(|b| b.1).collect(), limits }
}

/// The model's value of `r` from its draws about the mean point, with its interval (probabilities
/// as the probability inside, not the miss), and the shape factor at which the normal formula the
/// optimiser holds gives that value.
fn model_value(r: &Requirement, draws: &ModelDraws) -> (Estimate, f64) {
    let [vr, vd, _] = draws.sigma;
    let (sr, sd) = (vr.sqrt(), vd.sqrt());
    let n = draws.points.len();
    let abs_of = |k: usize| -> Vec<f64> { draws.points.iter().map(|p| p[k].abs()).collect() };
    let median = |mut v: Vec<f64>| quantile_estimate(&mut v, 0.5).unwrap_or(Estimate { value: 0.0, ci95: [0.0; 2] });
    // The factor s at which `normal(s)`, falling in s, equals the model's probability `p`.
    let solve_spread = |normal: &dyn Fn(f64) -> f64, p: f64| {
        let f = |ln_s: f64| Ok::<_, ()>(normal(ln_s.exp()) - p);
        crate::math::solve1d::root(f, (0.25f64).ln(), 4f64.ln(), 1e-10).map_or(1.0, f64::exp)
    };
    match r.kind {
        RequirementKind::PeRange => {
            let e = median(abs_of(0));
            (e, if sr > 0.0 { e.value / sr } else { PE_PER_SD })
        }
        RequirementKind::PeDeflection => {
            let e = median(abs_of(1));
            (e, if sd > 0.0 { e.value / sd } else { PE_PER_SD })
        }
        RequirementKind::Cep => {
            let e = median(draws.points.iter().map(|p| p[0].hypot(p[1])).collect());
            let normal = cep(sr, sd);
            (e, if normal > 0.0 { e.value / normal } else { 1.0 })
        }
        RequirementKind::Circle => {
            let radius = r.radius_m.unwrap_or(0.0);
            let inside = draws.points.iter().filter(|p| p[0].hypot(p[1]) <= radius).count();
            let e = share_estimate(inside, n);
            (e, solve_spread(&|s| disk_probability(radius, s * sr, s * sd), e.value))
        }
        RequirementKind::Box => {
            let half = [0.5 * r.length_m.unwrap_or(0.0), 0.5 * r.width_m.unwrap_or(0.0)];
            let bias = r.bias_m.unwrap_or([0.0; 2]);
            let inside = draws.points.iter().filter(|p| (p[0] + bias[0]).abs() <= half[0] && (p[1] + bias[1]).abs() <= half[1]).count();
            let e = share_estimate(inside, n);
            (e, solve_spread(&|s| box_probability(half, bias, [s * sr, s * sd]), e.value))
        }
        // Not from the draws: σ and the paper's area are the variances' own; the 95 % ellipse's
        // comes from the contours.
        _ => (Estimate { value: f64::NAN, ci95: [f64::NAN; 2] }, 1.0),
    }
}

/// One requirement in one condition, as the answer reads it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// The requirement's index in the goal's list.
    pub requirement: usize,
    pub kind: RequirementKind,
    pub condition: String,
    pub unit: String,
    /// The limit as written: the most m² or m, or the least probability (none in a budget plan,
    /// which minimises the value).
    pub limit: Option<f64>,
    /// The chosen mix's value by the surface's model of the impacts (its draws), with its 95 %
    /// interval; σ and the paper's area are the predicted variances' own.
    pub predicted: f64,
    pub predicted_ci95: [f64; 2],
    /// The value the optimiser held to the limit: the normal formula at the settled shape factor.
    pub optimised_value: f64,
    pub shape_factor: f64,
    /// How far inside the limit: limit − value (value − limit for a probability); negative when it
    /// is not met (none without a limit).
    pub margin: Option<f64>,
    /// The optimiser's value over its limit (the probabilities' miss over the allowed miss).
    pub ratio: f64,
    /// The cell of the largest ratio: the one that binds.
    pub binds: bool,
}

/// The predicted dispersion of the chosen mix in one condition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConditionPrediction {
    pub name: String,
    pub range_m: f64,
    pub range_sd_m: f64,
    pub deflection_sd_m: f64,
    pub paper_area_m2: f64,
    pub ellipse95_area_m2: f64,
}

/// A point of a sheet's trade-off: a mix and its worst ratio (≤ 1 meets every requirement).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SheetPoint {
    pub mix: BTreeMap<String, String>,
    pub cost: f64,
    pub worst_ratio: f64,
}

/// A solved sheet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SheetSolution {
    /// Whether some mix meets every requirement in every condition. When not, `mix` is the
    /// cheapest of the smallest worst ratio.
    pub feasible: bool,
    pub mix: BTreeMap<String, String>,
    pub mix_cp: BTreeMap<String, f64>,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub mix_cpk: BTreeMap<String, f64>,
    #[serde(default, skip_serializing_if = "QualityMix::is_empty")]
    pub held: QualityMix,
    pub cost: f64,
    pub currency: String,
    pub cells: Vec<Cell>,
    pub conditions: Vec<ConditionPrediction>,
    pub runner_up: Option<SheetPoint>,
    pub proved_optimal: bool,
    pub certificate: Certificate,
    /// What the proof covers.
    pub proof: String,
    /// Whether the shape factors settled (the choice kept its own); else the problem was solved at
    /// the largest met.
    pub settled: bool,
    pub tradeoff: Option<Vec<SheetPoint>>,
}

/// What a sheet's shapes settled to: the problem at them, its chosen mix, and whether settled.
struct SettledSheet {
    problem: Problem,
    shapes: Vec<f64>,
    settled: bool,
}

/// The shape factor of every cell at `mix`.
fn shapes_at(
    problem: &Problem,
    table: &CostTable,
    held: &QualityMix,
    conditions: &[Condition],
    requirements: &[Requirement],
    cellrefs: &[Cellref],
    mix: &Mix,
) -> (Vec<f64>, Vec<Option<Estimate>>) {
    let (named, cpk) = named_at(problem, table, mix, 0.0);
    let whole = whole_mix(&named, &cpk, held);
    let draws: Vec<Option<ModelDraws>> = conditions.iter().map(|c| c.surface.model_draws(&whole)).collect();
    cellrefs
        .iter()
        .map(|cell| {
            let r = &requirements[cell.requirement];
            let cond = &conditions[cell.condition];
            match (r.kind, &draws[cell.condition]) {
                (RequirementKind::Ellipse95Area, _) => (cond.surface.contours(&whole).radius2, None),
                (RequirementKind::PaperArea | RequirementKind::SdRange | RequirementKind::SdDeflection, _) => (1.0, None),
                (_, Some(d)) => {
                    let (e, s) = model_value(r, d);
                    (s, Some(e))
                }
                (_, None) => (initial_shape(r), None),
            }
        })
        .unzip()
}

fn settle(
    conditions: &[Condition],
    table: &CostTable,
    held: &QualityMix,
    requirements: &[Requirement],
    cellrefs: &[Cellref],
    choose: impl Fn(&Problem) -> Option<Found>,
) -> SettledSheet {
    let mut shapes: Vec<f64> = cellrefs.iter().map(|c| initial_shape(&requirements[c.requirement])).collect();
    let mut largest = shapes.clone();
    for _ in 0..RADIUS_ROUNDS {
        let problem = sheet_problem(conditions, table, held, requirements, cellrefs, &shapes);
        let Some(best) = choose(&problem) else { return SettledSheet { problem, shapes, settled: true } };
        let (own, _) = shapes_at(&problem, table, held, conditions, requirements, cellrefs, &best.mix);
        if own.iter().zip(&shapes).all(|(a, b)| (a - b).abs() <= 1e-12 * a.abs()) {
            return SettledSheet { problem, shapes, settled: true };
        }
        largest.iter_mut().zip(&own).for_each(|(l, o)| *l = l.max(*o));
        shapes = own;
    }
    let problem = sheet_problem(conditions, table, held, requirements, cellrefs, &largest);
    SettledSheet { problem, shapes: largest, settled: false }
}

/// Checks a sheet's inputs: at least one condition and one requirement, distinct condition names,
/// the same characteristics in every condition, each requirement's fields, and the table's
/// coverage.
pub fn validate(
    conditions: &[Condition],
    table: &CostTable,
    held: &QualityMix,
    requirements: &[Requirement],
) -> Result<(), ValidationError> {
    if conditions.is_empty() {
        return invalid("conditions", "must list at least one condition");
    }
    if requirements.is_empty() {
        return invalid("requirements", "must list at least one requirement");
    }
    let names: Vec<&str> = conditions.iter().map(|c| c.name).collect();
    for (i, c) in conditions.iter().enumerate() {
        if names[..i].contains(&c.name) {
            return invalid(format!("conditions[{i}].name"), format!("{:?} is given twice", c.name));
        }
        if c.surface.characteristics != conditions[0].surface.characteristics {
            return invalid(format!("conditions[{i}]"), "has other characteristics than the first condition: one design per goal");
        }
        c.surface.validate()?;
    }
    table.validate()?;
    let goal = super::goal::GoalSpec { target_area_m2: 1.0, area_kind: AreaKind::Paper, confidence: None, held: held.clone() };
    super::goal::check_coverage(&conditions[0].surface.characteristics, table, &goal)?;
    for (i, r) in requirements.iter().enumerate() {
        r.validate(&format!("requirements[{i}]"), &names)?;
    }
    if cells(requirements, conditions).is_empty() {
        return invalid("requirements", "no requirement applies to any condition");
    }
    Ok(())
}

/// The answer's cells, conditions and named mixes for the chosen `mix` of a settled sheet.
fn answer(
    s: &SettledSheet,
    table: &CostTable,
    held: &QualityMix,
    conditions: &[Condition],
    requirements: &[Requirement],
    cellrefs: &[Cellref],
    mix: &Mix,
) -> (Vec<Cell>, Vec<ConditionPrediction>) {
    let p = &s.problem;
    let (_, estimates) = shapes_at(p, table, held, conditions, requirements, cellrefs, mix);
    let cp = p.cps(mix);
    let values = p.values_at(&cp);
    let (named, cpk) = named_at(p, table, mix, 0.0);
    let whole = whole_mix(&named, &cpk, held);
    let predictions: Vec<ConditionPrediction> = conditions
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let (r, d) = p.conditions[i].at(&cp);
            let q = c.surface.contours(&whole).radius2;
            let cov = c.surface.covariance(&crate::dispersion::surface::rms_errors(&c.surface.characteristics, &whole));
            ConditionPrediction {
                name: c.name.to_string(),
                range_m: c.range_m,
                range_sd_m: r.sqrt(),
                deflection_sd_m: d.sqrt(),
                paper_area_m2: area_factor(AreaKind::Paper, c.surface.n, 0.0) * (r * d).sqrt(),
                ellipse95_area_m2: area_factor(AreaKind::Ellipse95, c.surface.n, q) * (r * d - cov * cov).max(0.0).sqrt(),
            }
        })
        .collect();
    let ratios: Vec<f64> = values.iter().zip(&p.limits).map(|(v, l)| v / l.max).collect();
    let binding = ratios.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).map(|(i, _)| i);
    let cells = cellrefs
        .iter()
        .enumerate()
        .map(|(i, cell)| {
            let r = &requirements[cell.requirement];
            let cond = &conditions[cell.condition];
            let pred = &predictions[cell.condition];
            let optimised = if r.kind.is_probability() { 1.0 - values[i] } else { values[i] };
            let predicted = match (r.kind, estimates[i]) {
                (_, Some(e)) => e,
                (RequirementKind::SdRange, _) => Estimate { value: pred.range_sd_m, ci95: [pred.range_sd_m; 2] },
                (RequirementKind::SdDeflection, _) => Estimate { value: pred.deflection_sd_m, ci95: [pred.deflection_sd_m; 2] },
                (RequirementKind::PaperArea, _) => Estimate { value: pred.paper_area_m2, ci95: [pred.paper_area_m2; 2] },
                (RequirementKind::Ellipse95Area, _) => Estimate { value: pred.ellipse95_area_m2, ci95: [pred.ellipse95_area_m2; 2] },
                _ => Estimate { value: optimised, ci95: [optimised; 2] },
            };
            let limit = r.written_limit(cond.range_m);
            Cell {
                requirement: cell.requirement,
                kind: r.kind,
                condition: cond.name.to_string(),
                unit: r.kind.unit().to_string(),
                limit: Some(limit),
                predicted: predicted.value,
                predicted_ci95: predicted.ci95,
                optimised_value: optimised,
                shape_factor: s.shapes[i],
                margin: Some(if r.kind.is_probability() { predicted.value - limit } else { limit - predicted.value }),
                ratio: ratios[i],
                binds: Some(i) == binding,
            }
        })
        .collect();
    (cells, predictions)
}

fn point(p: &Problem, table: &CostTable, f: &Found) -> SheetPoint {
    SheetPoint { mix: named_at(p, table, &f.mix, 0.0).0.mix, cost: f.cost, worst_ratio: f.ratio }
}

/// What the proof of a sheet covers.
const PROOF: &str = "proved optimal for the stated requirements with the surfaces' predicted variances; the probable errors, the CEP and the probabilities by the normal formula at each cell's shape factor from the surface's model of the impacts at the chosen mix (the cells' predicted values are that model's own)";

/// Solves a requirement sheet: the cheapest mix meeting every requirement in every condition it
/// names.
pub fn solve_sheet(
    conditions: &[Condition],
    table: &CostTable,
    held: &QualityMix,
    requirements: &[Requirement],
) -> Result<SheetSolution, ValidationError> {
    validate(conditions, table, held, requirements)?;
    let cellrefs = cells(requirements, conditions);
    let s = settle(conditions, table, held, requirements, &cellrefs, |p| solve(p, Options::default()).best);
    let plan = solve(&s.problem, Options::default());
    let best = plan.best.as_ref().ok_or_else(|| ValidationError::new("steps", "no mix to choose from"))?;
    let (cells, predictions) = answer(&s, table, held, conditions, requirements, &cellrefs, &best.mix);
    let (named, cpk) = named_at(&s.problem, table, &best.mix, predictions[0].paper_area_m2);
    Ok(SheetSolution {
        feasible: plan.feasible,
        mix: named.mix,
        mix_cp: named.cp,
        mix_cpk: cpk,
        held: held.clone(),
        cost: best.cost,
        currency: table.currency.clone(),
        cells,
        conditions: predictions,
        runner_up: plan.runner_up.as_ref().map(|r| point(&s.problem, table, r)),
        proved_optimal: plan.certificate.proved_optimal && plan.feasible,
        certificate: plan.certificate.clone(),
        proof: PROOF.to_string(),
        settled: s.settled,
        tradeoff: plan
            .tradeoff
            .as_ref()
            .map(|t| t.iter().map(|pt| point(&s.problem, table, &Found { mix: pt.mix.clone(), cost: pt.cost, ratio: pt.ratio })).collect()),
    })
}

/// A budget plan's answer: the best precision within the budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BudgetSolution {
    pub budget: f64,
    pub currency: String,
    /// None when even the cheapest mix costs more than the budget.
    pub best: Option<SheetPoint>,
    /// The measure's cells at the best mix: its value per condition (the worst binds).
    pub cells: Vec<Cell>,
    pub runner_up: Option<SheetPoint>,
    pub proved_optimal: bool,
    pub proof: String,
    /// What the next 5 % and 10 % of budget would buy: the best at budget × 1.05 and × 1.10.
    pub more_budget: Vec<MoreBudget>,
    pub settled: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MoreBudget {
    pub budget: f64,
    pub best: Option<SheetPoint>,
    /// The worst condition's measure at that mix (the probability inside for a box or a disk).
    pub worst_value: Option<f64>,
}

/// The measure of a budget plan as a requirement whose limit is 1 unit: the worst ratio is then
/// the worst condition's value (the miss probability for a box or a disk).
fn unit_requirement(r: &Requirement) -> Requirement {
    let mut u = r.clone();
    if r.kind.is_probability() {
        u.min_probability = Some(0.0);
    } else if r.max_fraction_of_range.is_some() {
        u.max_fraction_of_range = Some(1.0);
    } else {
        u.max = Some(1.0);
    }
    u
}

/// The unit form of a budget plan's measure as validation takes it: a probability above 0.5 (the
/// unit form's 0 is the miss limit 1).
fn checked_unit(measure: &Requirement) -> Requirement {
    let mut checked = unit_requirement(measure);
    if checked.kind.is_probability() {
        checked.min_probability = Some(0.9);
    }
    checked
}

/// Checks a budget plan's measure on its own (its kind's shape fields), naming fields under `at`:
/// what a goal's submission can refuse before any surface is built.
pub fn validate_measure(measure: &Requirement, at: &str, conditions: &[&str]) -> Result<(), ValidationError> {
    checked_unit(measure).validate(at, conditions)
}

/// The best precision within `budget` per rocket: the mix minimising the worst condition's value
/// of `measure` (an area, σ, PE or CEP; for a box or a disk, maximising the worst probability),
/// with proof, the runner-up, and what 5 % and 10 % more would buy. `measure`'s limit fields are
/// ignored except `max_fraction_of_range`, whose presence measures σ or PE as a fraction of range.
pub fn best_precision(
    conditions: &[Condition],
    table: &CostTable,
    held: &QualityMix,
    measure: &Requirement,
    budget: f64,
) -> Result<BudgetSolution, ValidationError> {
    if !(budget.is_finite() && budget > 0.0) {
        return invalid("budget", format!("must be a finite number > 0 (got {})", Shown(budget)));
    }
    validate(conditions, table, held, std::slice::from_ref(&checked_unit(measure)))?;
    let requirements = [unit_requirement(measure)];
    let cellrefs = cells(&requirements, conditions);
    let s = settle(conditions, table, held, &requirements, &cellrefs, |p| best_within(p, budget, Options::default()).best);
    let out = best_within(&s.problem, budget, Options::default());
    let worst_value = |f: &Found| if measure.kind.is_probability() { 1.0 - f.ratio } else { f.ratio };
    let more_budget = [1.05, 1.10]
        .iter()
        .map(|k| {
            let b = budget * k;
            let more = best_within(&s.problem, b, Options::default()).best;
            MoreBudget { budget: b, worst_value: more.as_ref().map(worst_value), best: more.as_ref().map(|f| point(&s.problem, table, f)) }
        })
        .collect();
    // The unit limit is the optimiser's device, not the engineer's: the cells have none.
    let cells = match &out.best {
        Some(f) => answer(&s, table, held, conditions, &requirements, &cellrefs, &f.mix)
            .0
            .into_iter()
            .map(|c| Cell { limit: None, margin: None, ..c })
            .collect(),
        None => Vec::new(),
    };
    Ok(BudgetSolution {
        budget,
        currency: table.currency.clone(),
        best: out.best.as_ref().map(|f| point(&s.problem, table, f)),
        cells,
        runner_up: out.runner_up.as_ref().map(|f| point(&s.problem, table, f)),
        proved_optimal: out.proved_optimal,
        proof: PROOF.replace("proved optimal for the stated requirements", "proved the best within the budget"),
        more_budget,
        settled: s.settled,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_kind_is_named_as_on_the_wire() {
        use RequirementKind::*;
        for k in [PaperArea, Ellipse95Area, SdRange, SdDeflection, PeRange, PeDeflection, Cep, Box, Circle] {
            assert_eq!(serde_json::to_value(k).unwrap(), k.as_str());
        }
    }

    /// Almost right: each refused naming the field and the rule.
    #[test]
    fn a_requirement_without_its_fields_is_refused_with_them() {
        let conds = ["near"];
        let with = |f: &dyn Fn(&mut Requirement), kind| {
            let mut r = Requirement::of(kind);
            f(&mut r);
            r.validate("requirements[0]", &conds)
        };
        let e = with(&|_| {}, RequirementKind::Cep).unwrap_err();
        assert_eq!((e.field.as_str(), e.rule.contains("required")), ("requirements[0].max", true));
        let e = with(&|r| r.max = Some(10.0), RequirementKind::Box).unwrap_err();
        assert_eq!(e.field, "requirements[0].max");
        let e = with(&|r| r.min_probability = Some(0.4), RequirementKind::Circle).unwrap_err();
        assert_eq!(e.field, "requirements[0].min_probability");
        let e = with(
            &|r| {
                r.min_probability = Some(0.9);
                r.length_m = Some(100.0);
                r.width_m = Some(50.0);
                r.bias_m = Some([60.0, 0.0]);
            },
            RequirementKind::Box,
        )
        .unwrap_err();
        assert_eq!(e.field, "requirements[0].bias_m");
        let e = with(&|r| r.max = Some(0.0), RequirementKind::PeRange).unwrap_err();
        assert!(e.rule.contains("> 0"), "{e:?}");
        let e = with(
            &|r| {
                r.max = Some(30.0);
                r.conditions = vec!["far".into()];
            },
            RequirementKind::SdRange,
        )
        .unwrap_err();
        assert_eq!(e.field, "requirements[0].conditions[0]");
        assert!(with(&|r| r.max_fraction_of_range = Some(0.005), RequirementKind::PeDeflection).is_ok());
    }
}
