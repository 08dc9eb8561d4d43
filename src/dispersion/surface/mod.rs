//! The dispersion surface (docs/design.md, "Dispersion surface"): each characteristic's contribution to the range and drift
//! variances, from Monte Carlo runs with one error active at a time (common random numbers), and
//! its check against direct runs of mixed plans.
//!
//! For small errors the impact deviation is close to linear in each error, and with independent
//! errors the variances add: Var ≈ v0 + Σ_i a_i·s_i², where s_i² is the characteristic's mean squared
//! error: σ_i² + μ_i² for a vector kind (δ ~ N(μ, σ²) at a uniform φ, so E[δ²] = σ² + μ²), σ_i² for a
//! scalar one (its mean moves the mean impact, not the spread about it). v0 is the variance of the
//! scenario's other dispersions, from a run with every characteristic perfect. The paper's area then
//! follows as π k² √(Var_range · Var_drift) with k = t(0.975, n−1)·√(1 + 1/n).
//!
//! Where that additive model misses a mixed run by more than [`ADDITIVE_TOLERANCE`] of area, the
//! missing terms are fitted from the mixed runs: a c_ij·s_i·s_j term per pair of characteristics in
//! each variance, with c_ij ≥ 0 so that the variances stay posynomials in Cp (which the allocation's
//! geometric programme needs).
//!
//! Which mixed plans check a surface is the caller's choice ([`plan`] takes them; the paper's ten
//! are `paper::surface_check_plans`, any product's [`generic_checks`]), so this module knows nothing
//! of the paper.

mod contour;
mod nnls;
mod role;

pub use contour::{ModelContours, ModelDraws};
pub use role::{RunRole, generic_checks, plan, single_error_mix};

use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};

use super::stats::prediction_factor;
use super::{EvaluationError, EvaluationRequest, EvaluationResult, evaluate};
use crate::error::ValidationError;
use crate::flight::{FlightOptions, Scenario};
use crate::quality::QualityMix;
use crate::rocket::{Characteristic, Rocket};
use nnls::nonnegative_least_squares;

/// One Monte Carlo run's variances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunVariance {
    pub mix: QualityMix,
    pub n: usize,
    pub range_var_m2: f64,
    pub drift_var_m2: f64,
    pub area_m2: f64,
    /// The standard deviation of ln(area) of this run ([`crate::dispersion::Dispersion::area_log_sd`]);
    /// 0 for a run stored before it was kept.
    #[serde(default)]
    pub log_area_sd: f64,
}

/// Largest relative residual of the area for the additive surface to be accepted: our choice (the
/// design notes, docs/design.md, ask only that the fit be accurate enough).
pub const ADDITIVE_TOLERANCE: f64 = 0.05;

/// An interaction of two characteristics: coef·s_i·s_j in each variance, m² per unit_i·unit_j.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairTerm {
    pub names: [String; 2],
    pub range_m2_per_unit2: f64,
    pub drift_m2_per_unit2: f64,
}

/// The fitted surface: variance per squared unit of each characteristic's root-mean-square error,
/// in the order of `characteristics`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Surface {
    /// The characteristics it is fitted for, with their limits (what a mix's errors follow from).
    pub characteristics: Vec<Characteristic>,
    pub range_m2_per_unit2: Vec<f64>,
    pub drift_m2_per_unit2: Vec<f64>,
    /// The variances with every characteristic perfect (zero for a scenario with no other
    /// dispersions).
    pub baseline_range_var_m2: f64,
    pub baseline_drift_var_m2: f64,
    /// Samples per run, for the prediction-interval factor.
    pub n: usize,
    /// Interaction terms, fitted only when the additive model misses (empty otherwise).
    #[serde(default)]
    pub pairs: Vec<PairTerm>,
    /// How the coefficients were found.
    #[serde(default)]
    pub method: Method,
    /// The range–drift covariance per squared unit, like the variances (a linear surface; a Monte
    /// Carlo surface takes it as zero, none given).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub covariance_m2_per_unit2: Vec<f64>,
    #[serde(default)]
    pub baseline_covariance_m2: f64,
    /// A linear surface's largest area error by its linearity check, as a fraction: the half-width
    /// of its prediction's interval (it has no sampling error). 0 for a Monte Carlo surface.
    #[serde(default)]
    pub model_area_error: f64,
    /// A Monte Carlo surface's sampling error: the largest standard deviation of ln(area) among its
    /// single-error runs (a bound for any mix: a prediction's relative error is a share-weighted sum
    /// of the runs', whose standard deviation is at most the largest of theirs whatever their
    /// correlation). 0 when its runs did not keep it (then normal theory stands in).
    #[serde(default)]
    pub sampling_log_area_sd: f64,
    /// A linear surface's terms taken from Monte Carlo runs because its check found them not
    /// linear: the characteristics' names, and `other dispersions` for the baseline. Empty for a
    /// surface all of whose terms are its own method's.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub monte_carlo_terms: Vec<String>,
}

/// How a surface's coefficients are found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// One Monte Carlo run per characteristic with only its error active (the paper's method).
    #[default]
    MonteCarlo,
    /// Impact derivatives from perturbed flights (linear covariance analysis, [`crate::dispersion::linear`]).
    Linear,
}

impl Method {
    pub fn as_str(self) -> &'static str {
        match self {
            Method::MonteCarlo => "monte_carlo",
            Method::Linear => "linear",
        }
    }
}

/// One term of the predicted dispersion and its shares of it (fractions).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Contribution {
    /// A characteristic, `interactions` or `other dispersions`.
    pub name: String,
    pub range_var_m2: f64,
    pub drift_var_m2: f64,
    pub range_share: f64,
    pub drift_share: f64,
    /// Its share of the area: the area is π k²·√(Var_r·Var_d), so a term's part of d ln(area) is
    /// half the sum of its two variance shares.
    pub area_share: f64,
}

/// A mixed plan: the direct run's area against the surface's prediction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurfaceCheck {
    pub mix: QualityMix,
    pub direct_area_m2: f64,
    pub predicted_area_m2: f64,
    /// predicted / direct − 1.
    pub residual: f64,
}

/// The root-mean-square error of each characteristic of `list` in `mix`, in its unit (see the
/// module doc); a characteristic the mix leaves out, or gives a quality it cannot have, is perfect.
pub fn rms_errors(list: &[Characteristic], mix: &QualityMix) -> Vec<f64> {
    list.iter()
        .map(|c| {
            let Some(m) = mix.get(&c.name).and_then(|q| q.error_model(c, "mix").ok()) else { return 0.0 };
            let mean = m.mean - c.nominal();
            if c.kind.is_vector() { (m.sigma * m.sigma + mean * mean).sqrt() } else { m.sigma }
        })
        .collect()
}

impl Surface {
    /// Fits the coefficients from one run per characteristic in which only its error is active
    /// (`singles[k]` for `list[k]`), less the baseline.
    pub fn fit(list: &[Characteristic], singles: &[RunVariance], baseline: (f64, f64)) -> Self {
        let coefficient = |k: usize, var: f64, base: f64| {
            let s = rms_errors(list, &singles[k].mix)[k];
            if s > 0.0 { (var - base).max(0.0) / (s * s) } else { 0.0 }
        };
        Surface {
            characteristics: list.to_vec(),
            range_m2_per_unit2: (0..list.len()).map(|k| coefficient(k, singles[k].range_var_m2, baseline.0)).collect(),
            drift_m2_per_unit2: (0..list.len()).map(|k| coefficient(k, singles[k].drift_var_m2, baseline.1)).collect(),
            baseline_range_var_m2: baseline.0,
            baseline_drift_var_m2: baseline.1,
            n: singles.first().map_or(0, |r| r.n),
            pairs: Vec::new(),
            method: Method::MonteCarlo,
            covariance_m2_per_unit2: Vec::new(),
            baseline_covariance_m2: 0.0,
            model_area_error: 0.0,
            sampling_log_area_sd: singles.iter().map(|r| r.log_area_sd).fold(0.0, f64::max),
            monte_carlo_terms: Vec::new(),
        }
    }

    /// The surface with a pair term for every two characteristics, fitted to the mixed `runs` by
    /// nonnegative least squares on what the current surface leaves of each variance.
    pub fn with_pairs(&self, runs: &[RunVariance]) -> Surface {
        let base = Surface { pairs: Vec::new(), ..self.clone() };
        let n = self.characteristics.len();
        let pairs: Vec<[usize; 2]> = (0..n).flat_map(|i| (i + 1..n).map(move |j| [i, j])).collect();
        let design: Vec<Vec<f64>> = runs
            .iter()
            .map(|r| {
                let s = rms_errors(&self.characteristics, &r.mix);
                pairs.iter().map(|&[i, j]| s[i] * s[j]).collect()
            })
            .collect();
        let (range_left, drift_left): (Vec<f64>, Vec<f64>) = runs
            .iter()
            .map(|r| {
                let (vr, vd, _) = base.predict(&r.mix);
                (r.range_var_m2 - vr, r.drift_var_m2 - vd)
            })
            .unzip();
        let (cr, cd) = (nonnegative_least_squares(&design, &range_left), nonnegative_least_squares(&design, &drift_left));
        let name = |k: usize| self.characteristics[k].name.clone();
        Surface {
            pairs: pairs
                .iter()
                .enumerate()
                .map(|(k, &[i, j])| PairTerm { names: [name(i), name(j)], range_m2_per_unit2: cr[k], drift_m2_per_unit2: cd[k] })
                .filter(|p| p.range_m2_per_unit2 > 0.0 || p.drift_m2_per_unit2 > 0.0)
                .collect(),
            ..base
        }
    }

    /// The surface with every range term multiplied by `range` and every drift term by `drift` (the
    /// covariance by √(range·drift)): the correction a confirming run's variances make.
    pub fn scaled(&self, range: f64, drift: f64) -> Surface {
        if range == 1.0 && drift == 1.0 {
            return self.clone();
        }
        let cross = (range * drift).sqrt();
        Surface {
            range_m2_per_unit2: self.range_m2_per_unit2.iter().map(|c| c * range).collect(),
            drift_m2_per_unit2: self.drift_m2_per_unit2.iter().map(|c| c * drift).collect(),
            covariance_m2_per_unit2: self.covariance_m2_per_unit2.iter().map(|c| c * cross).collect(),
            baseline_range_var_m2: self.baseline_range_var_m2 * range,
            baseline_drift_var_m2: self.baseline_drift_var_m2 * drift,
            baseline_covariance_m2: self.baseline_covariance_m2 * cross,
            pairs: self
                .pairs
                .iter()
                .map(|p| PairTerm {
                    range_m2_per_unit2: p.range_m2_per_unit2 * range,
                    drift_m2_per_unit2: p.drift_m2_per_unit2 * drift,
                    ..p.clone()
                })
                .collect(),
            ..self.clone()
        }
    }

    /// The index of characteristic `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.characteristics.iter().position(|c| c.name == name)
    }

    /// Predicted (Var_range, Var_drift) from each characteristic's root-mean-square error, in the
    /// order of `characteristics`.
    pub fn variances(&self, s: &[f64]) -> (f64, f64) {
        let (mut vr, mut vd) = (self.baseline_range_var_m2, self.baseline_drift_var_m2);
        for (k, sk) in s.iter().enumerate() {
            vr += self.range_m2_per_unit2[k] * sk * sk;
            vd += self.drift_m2_per_unit2[k] * sk * sk;
        }
        for p in &self.pairs {
            if let (Some(i), Some(j)) = (self.index(&p.names[0]), self.index(&p.names[1])) {
                vr += p.range_m2_per_unit2 * s[i] * s[j];
                vd += p.drift_m2_per_unit2 * s[i] * s[j];
            }
        }
        (vr, vd)
    }

    /// Predicted range–drift covariance from the root-mean-square errors, m² (zero where the surface
    /// has no covariance terms).
    pub fn covariance(&self, s: &[f64]) -> f64 {
        self.baseline_covariance_m2 + self.covariance_m2_per_unit2.iter().zip(s).map(|(c, sk)| c * sk * sk).sum::<f64>()
    }

    /// The standard deviation of the log of a predicted area: a Monte Carlo surface's sampling error
    /// (its runs' own, from their fourth moments; normal theory for a surface whose runs did not keep
    /// it, [`super::stats::intervals::log_area_sd_normal`]); a linear surface's model error, its
    /// check's largest area error taken as a 95 % bound.
    pub fn log_area_sd(&self) -> f64 {
        match self.method {
            Method::MonteCarlo if self.sampling_log_area_sd > 0.0 => self.sampling_log_area_sd,
            Method::MonteCarlo => super::stats::intervals::log_area_sd_normal(self.n, 0.0),
            Method::Linear => (1.0 + self.model_area_error).ln() / super::stats::Z_975,
        }
    }

    /// What drives the dispersion of `mix` (the "contributors" of tolerance analysis): each term of
    /// the predicted variances, one per characteristic (coefficient × its rms error²), then
    /// `interactions` (the pair terms, when fitted) and `other dispersions` (the baseline), with its
    /// shares, largest area share first (a Pareto table). The terms add up to
    /// [`Surface::variances`] and each kind of share to 1.
    pub fn contributions(&self, mix: &QualityMix) -> Vec<Contribution> {
        let s = rms_errors(&self.characteristics, mix);
        let mut terms: Vec<(String, f64, f64)> = self
            .characteristics
            .iter()
            .enumerate()
            .map(|(k, c)| (c.name.clone(), self.range_m2_per_unit2[k] * s[k] * s[k], self.drift_m2_per_unit2[k] * s[k] * s[k]))
            .collect();
        let (vr, vd) = self.variances(&s);
        let (sum_r, sum_d) = terms.iter().fold((0.0, 0.0), |(r, d), t| (r + t.1, d + t.2));
        let (base_r, base_d) = (self.baseline_range_var_m2, self.baseline_drift_var_m2);
        if !self.pairs.is_empty() {
            terms.push(("interactions".into(), vr - sum_r - base_r, vd - sum_d - base_d));
        }
        if base_r > 0.0 || base_d > 0.0 {
            terms.push(("other dispersions".into(), base_r, base_d));
        }
        let share = |x: f64, total: f64| if total > 0.0 { x / total } else { 0.0 };
        let mut out: Vec<Contribution> = terms
            .into_iter()
            .map(|(name, r, d)| {
                let (range_share, drift_share) = (share(r, vr), share(d, vd));
                Contribution {
                    name,
                    range_var_m2: r,
                    drift_var_m2: d,
                    range_share,
                    drift_share,
                    area_share: 0.5 * (range_share + drift_share),
                }
            })
            .collect();
        out.sort_by(|a, b| b.area_share.total_cmp(&a.area_share));
        out
    }

    /// Predicted (Var_range, Var_drift, paper's area) for a mix.
    pub fn predict(&self, mix: &QualityMix) -> (f64, f64, f64) {
        let (vr, vd) = self.variances(&rms_errors(&self.characteristics, mix));
        let k = prediction_factor(self.n);
        (vr, vd, std::f64::consts::PI * k * k * (vr * vd).sqrt())
    }

    /// The surface against direct runs of mixed plans.
    pub fn check(&self, runs: &[RunVariance]) -> Vec<SurfaceCheck> {
        runs.iter()
            .map(|r| {
                let (_, _, predicted) = self.predict(&r.mix);
                SurfaceCheck {
                    mix: r.mix.clone(),
                    direct_area_m2: r.area_m2,
                    predicted_area_m2: predicted,
                    residual: predicted / r.area_m2 - 1.0,
                }
            })
            .collect()
    }

    /// Checks that a stored surface is whole: one coefficient per characteristic, pair terms of two
    /// of them.
    pub fn validate(&self) -> Result<(), ValidationError> {
        let n = self.characteristics.len();
        let cov = self.covariance_m2_per_unit2.len();
        if self.range_m2_per_unit2.len() != n || self.drift_m2_per_unit2.len() != n || (cov != 0 && cov != n) {
            return Err(ValidationError::new("surface", format!("needs one coefficient per characteristic ({n})")));
        }
        for p in &self.pairs {
            if self.index(&p.names[0]).is_none() || self.index(&p.names[1]).is_none() || p.names[0] == p.names[1] {
                return Err(ValidationError::new("surface.pairs", format!("{:?} is not a pair of its characteristics", p.names)));
            }
        }
        Ok(())
    }
}

/// Fits the additive surface and checks it; where it misses by more than [`ADDITIVE_TOLERANCE`],
/// fits the pair terms from the same mixed runs and checks again (that second check is in-sample).
pub fn fit_checked(list: &[Characteristic], singles: &[RunVariance], baseline: (f64, f64), mixed: &[RunVariance]) -> CheckedSurface {
    let additive = Surface::fit(list, singles, baseline);
    let worst = |s: &Surface| s.check(mixed).iter().map(|c| c.residual.abs()).fold(0.0, f64::max);
    let additive_max_abs_residual = worst(&additive);
    let surface = if additive_max_abs_residual > ADDITIVE_TOLERANCE { additive.with_pairs(mixed) } else { additive };
    let checks = surface.check(mixed);
    CheckedSurface {
        max_abs_residual: worst(&surface),
        additive_max_abs_residual,
        pairs_fitted: !surface.pairs.is_empty(),
        surface,
        checks,
    }
}

/// Why runs cannot be fitted.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SurfaceError {
    #[error("the single-error run {} is missing", RunRole::Single(.0.clone()))]
    MissingSingle(String),
    #[error("the run {0} is given twice")]
    Duplicate(RunRole),
    #[error("the baseline run is missing")]
    MissingBaseline,
}

/// Fits and checks the surface of `list` from its runs, given in any order: one single-error run
/// per characteristic, the baseline if there is one (else the baseline is zero: a scenario with no
/// dispersion besides the manufacturing errors), and any number of checks, taken in the order of
/// their numbers.
pub fn fit_from_runs(list: &[Characteristic], runs: &[(RunRole, RunVariance)]) -> Result<CheckedSurface, SurfaceError> {
    for (k, (role, _)) in runs.iter().enumerate() {
        if runs[..k].iter().any(|(r, _)| r == role) {
            return Err(SurfaceError::Duplicate(role.clone()));
        }
    }
    let find = |role: &RunRole| runs.iter().find(|(r, _)| r == role).map(|(_, v)| v.clone());
    let singles = list
        .iter()
        .map(|c| find(&RunRole::Single(c.name.clone())).ok_or_else(|| SurfaceError::MissingSingle(c.name.clone())))
        .collect::<Result<Vec<_>, _>>()?;
    let baseline = find(&RunRole::Baseline).map_or((0.0, 0.0), |b| (b.range_var_m2, b.drift_var_m2));
    let mut checks: Vec<(usize, RunVariance)> =
        runs.iter().filter_map(|(role, v)| if let RunRole::Check(n) = role { Some((*n, v.clone())) } else { None }).collect();
    checks.sort_by_key(|(n, _)| *n);
    let mixed: Vec<RunVariance> = checks.into_iter().map(|(_, v)| v).collect();
    Ok(fit_checked(list, &singles, baseline, &mixed))
}

impl RunVariance {
    /// The variances of an evaluation's summary.
    pub fn of(e: &EvaluationResult) -> Self {
        let d = &e.dispersion;
        RunVariance {
            mix: e.mix.clone(),
            n: d.n,
            range_var_m2: d.range.sd_m.powi(2),
            drift_var_m2: d.drift.sd_m.powi(2),
            area_m2: d.area_m2,
            log_area_sd: d.area_log_sd,
        }
    }
}

/// A fitted surface and its check against the mixed plans it was given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckedSurface {
    pub surface: Surface,
    pub checks: Vec<SurfaceCheck>,
    pub max_abs_residual: f64,
    /// The additive model's own worst residual (before any pair terms).
    pub additive_max_abs_residual: f64,
    /// Whether pair terms were fitted (the additive model missed by more than the tolerance).
    pub pairs_fitted: bool,
}

/// Flies the runs of [`plan`] (the baseline when the scenario has other dispersions, the
/// single-error ones, then the checks; none to fit without checking) for `rocket` in `scenario`,
/// `samples` rockets each with one seed (common random numbers), and fits the surface, once the
/// rocket has flown at each characteristic's limits ([`super::limits`]).
/// `progress(runs done, runs total)`.
pub fn build(
    rocket: &Rocket,
    scenario: &Scenario,
    samples: u64,
    seed: u64,
    checks: &[QualityMix],
    opts: &FlightOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<CheckedSurface, EvaluationError> {
    let list = &rocket.characteristics;
    // Before the runs: a limit the rocket cannot fly at is named, not met in a sample.
    super::limits::fly_limits(std::sync::Arc::new(rocket.clone()), scenario, opts)?;
    let plan = plan(list, !scenario.dispersions.is_none(), checks);
    let cancel = AtomicBool::new(false);
    let mut runs = Vec::with_capacity(plan.len());
    for (k, (role, mix)) in plan.iter().enumerate() {
        let req = EvaluationRequest { scenario: scenario.clone(), mix: mix.clone(), samples, seed };
        runs.push((role.clone(), RunVariance::of(&evaluate(rocket, &req, opts, &|_| {}, &cancel)?.result)));
        progress(k + 1, plan.len());
    }
    fit_from_runs(list, &runs).map_err(|e| EvaluationError::Invalid(ValidationError::new("surface", e.to_string())))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quality::Quality;
    use crate::rocket::reference_design;

    fn list() -> Vec<Characteristic> {
        reference_design().characteristics
    }

    /// Mixed plans over the four characteristics (the shape of the paper's ten).
    fn check_plans() -> Vec<QualityMix> {
        use Quality::*;
        let l = list();
        let mix = |others, nozzle| QualityMix::uniform(&l, others).with("nozzle", nozzle);
        let cp = |w, wc, p, n| {
            QualityMix::new().with("warhead", Cp(w)).with("warhead_chamber", Cp(wc)).with("propellant", Cp(p)).with("nozzle", Cp(n))
        };
        vec![
            mix(Low, Low),
            mix(Standard, Standard),
            mix(High, High),
            mix(Standard, Low),
            mix(High, Low),
            mix(Low, Perfect),
            mix(Standard, Perfect),
            mix(High, Perfect),
            cp(1.0, 1.4, 0.9, 1.6),
            cp(1.5, 0.9, 1.2, 1.0),
        ]
    }

    const A: [f64; 4] = [10.0, 200.0, 50.0, 9000.0];
    const B: [f64; 4] = [5.0, 80.0, 20.0, 3000.0];

    /// The run a mix would give if Var_range = Σ A_k s_k² + c_r s_P s_N and Var_drift likewise with
    /// B and c_d, at 1000 samples.
    fn synthetic(mix: QualityMix, (c_r, c_d): (f64, f64)) -> RunVariance {
        let s = rms_errors(&list(), &mix);
        let vr = (0..4).map(|k| A[k] * s[k] * s[k]).sum::<f64>() + c_r * s[2] * s[3];
        let vd = (0..4).map(|k| B[k] * s[k] * s[k]).sum::<f64>() + c_d * s[2] * s[3];
        let k = prediction_factor(1000);
        RunVariance {
            mix,
            n: 1000,
            range_var_m2: vr,
            drift_var_m2: vd,
            area_m2: std::f64::consts::PI * k * k * (vr * vd).sqrt(),
            log_area_sd: 0.0,
        }
    }

    fn singles(pair: (f64, f64)) -> Vec<RunVariance> {
        list().iter().map(|c| synthetic(single_error_mix(&list(), &c.name), pair)).collect()
    }

    #[test]
    fn an_additive_response_is_reproduced_exactly() {
        let surface = Surface::fit(&list(), &singles((0.0, 0.0)), (0.0, 0.0));
        for k in 0..4 {
            let (fa, fb) = (surface.range_m2_per_unit2[k], surface.drift_m2_per_unit2[k]);
            assert!((fa - A[k]).abs() < 1e-9 * A[k] && (fb - B[k]).abs() < 1e-9 * B[k]);
        }
        let checks = surface.check(&[
            synthetic(QualityMix::uniform(&list(), Quality::Standard), (0.0, 0.0)),
            synthetic(QualityMix::uniform(&list(), Quality::High).with("nozzle", Quality::Cp(1.4)), (0.0, 0.0)),
        ]);
        assert!(checks.iter().all(|c| c.residual.abs() < 1e-12));
    }

    #[test]
    fn a_vector_errors_mean_adds_to_its_variance_and_a_scalars_does_not() {
        use crate::quality::QualitySpec;
        let l = list();
        let centred = rms_errors(&l, &QualityMix::uniform(&l, Quality::Low));
        let shifted = QualityMix::uniform(&l, Quality::Low)
            .with("nozzle", QualitySpec { quality: Quality::Low, centring: crate::quality::Centring::Cpk(0.5) });
        let s = rms_errors(&l, &shifted);
        let c = &l[3];
        let sigma = c.spec_sixth() / crate::quality::LQ_CP;
        let mean = (1.0 - 0.5 / crate::quality::LQ_CP) * 0.5 * (c.usl - c.lsl);
        assert!((s[3] - (sigma * sigma + mean * mean).sqrt()).abs() < 1e-15);
        assert_eq!(s[..3], centred[..3]);
    }

    #[test]
    fn a_missing_interaction_is_fitted_from_the_mixed_runs() {
        // Variances with a strong nozzle × propellant term the single-error runs cannot see.
        let c = (4000.0, 1500.0);
        let mixed: Vec<RunVariance> = check_plans().into_iter().map(|m| synthetic(m, c)).collect();
        let fitted = fit_checked(&list(), &singles(c), (0.0, 0.0), &mixed);
        assert!(fitted.additive_max_abs_residual > ADDITIVE_TOLERANCE, "{}", fitted.additive_max_abs_residual);
        assert!(fitted.pairs_fitted);
        // Not to rounding: the pair columns of the check plans are nearly collinear (five of them
        // hold the three other steps at one level), and the interior-point solve stops at 1e-8.
        assert!(fitted.max_abs_residual < 1e-3, "{}", fitted.max_abs_residual);
        let p = fitted.surface.pairs.iter().find(|p| p.names == ["propellant".to_string(), "nozzle".to_string()]).unwrap();
        assert!((p.range_m2_per_unit2 - c.0).abs() < 1e-2 * c.0 && (p.drift_m2_per_unit2 - c.1).abs() < 1e-2 * c.1, "{p:?}");
        assert!(!fit_checked(&list(), &singles(c), (0.0, 0.0), &[]).pairs_fitted);
    }

    /// The runs of the plan as (role, synthetic variances), with a pair term.
    fn planned_runs() -> Vec<(RunRole, RunVariance)> {
        plan(&list(), false, &check_plans()).into_iter().map(|(role, m)| (role, synthetic(m, (4000.0, 1500.0)))).collect()
    }

    #[test]
    fn runs_in_any_order_give_the_same_fit() {
        let runs = planned_runs();
        let singles: Vec<RunVariance> = runs[..4].iter().map(|r| r.1.clone()).collect();
        let mixed: Vec<RunVariance> = runs[4..].iter().map(|r| r.1.clone()).collect();
        let expected = fit_checked(&list(), &singles, (0.0, 0.0), &mixed);
        assert_eq!(fit_from_runs(&list(), &runs).unwrap(), expected);
        let mut by_name = runs.clone();
        by_name.sort_by_key(|(role, _)| role.to_string());
        assert_eq!(fit_from_runs(&list(), &by_name).unwrap(), expected);
        let mut reversed = runs;
        reversed.reverse();
        assert_eq!(fit_from_runs(&list(), &reversed).unwrap(), expected);
    }

    #[test]
    fn a_baseline_run_is_the_constant_term() {
        let mut runs = planned_runs();
        let base = (300.0, 40.0);
        for (_, r) in runs.iter_mut() {
            r.range_var_m2 += base.0;
            r.drift_var_m2 += base.1;
        }
        let perfect = QualityMix::uniform(&list(), Quality::Perfect);
        runs.push((
            RunRole::Baseline,
            RunVariance { mix: perfect, n: 1000, range_var_m2: base.0, drift_var_m2: base.1, area_m2: 1.0, log_area_sd: 0.0 },
        ));
        let fitted = fit_from_runs(&list(), &runs).unwrap();
        assert_eq!((fitted.surface.baseline_range_var_m2, fitted.surface.baseline_drift_var_m2), base);
        assert!((fitted.surface.range_m2_per_unit2[3] - A[3]).abs() < 1e-9 * A[3]);
    }

    #[test]
    fn a_missing_or_repeated_run_is_an_error() {
        let mut runs = planned_runs();
        runs.retain(|(role, _)| *role != RunRole::Single("propellant".into()));
        assert_eq!(fit_from_runs(&list(), &runs).unwrap_err(), SurfaceError::MissingSingle("propellant".into()));
        assert_eq!(fit_from_runs(&list(), &[]).unwrap_err(), SurfaceError::MissingSingle("warhead".into()));
        assert!(SurfaceError::MissingSingle("propellant".into()).to_string().contains("single:propellant"));
        let mut twice = planned_runs();
        twice.push(twice[5].clone());
        assert_eq!(fit_from_runs(&list(), &twice).unwrap_err(), SurfaceError::Duplicate(RunRole::Check(2)));
        let singles: Vec<(RunRole, RunVariance)> = planned_runs().into_iter().take(4).collect();
        let fitted = fit_from_runs(&list(), &singles).unwrap();
        assert!(fitted.checks.is_empty() && !fitted.pairs_fitted);
    }

    #[test]
    fn a_stored_surface_reads_back_equal() {
        let fitted = fit_from_runs(&list(), &planned_runs()).unwrap();
        assert!(fitted.pairs_fitted && fitted.checks.len() == 10);
        let text = serde_json::to_string(&fitted).unwrap();
        let back: CheckedSurface = serde_json::from_str(&text).unwrap();
        assert_eq!(back, fitted);
        assert_eq!(serde_json::to_string(&back).unwrap(), text);
        back.surface.validate().unwrap();
        let mut broken = back.surface.clone();
        broken.pairs[0].names[1] = "fins".into();
        assert_eq!(broken.validate().unwrap_err().field, "surface.pairs");
    }
}
