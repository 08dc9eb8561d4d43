//! The dispersion surface (design.md): each error's contribution to the range and drift variances,
//! from Monte Carlo runs with one error active at a time (common random numbers), and its check
//! against direct runs of mixed plans.
//!
//! For small errors the impact deviation is close to linear in each error vector, and with
//! independent errors and uniform φ the variances add: Var(σ) ≈ v0 + Σ_i a_i σ_i². The paper's area
//! then follows as π k² √(Var_range · Var_drift) with k = t(0.975, n−1)·√(1 + 1/n).
//!
//! Where that additive model misses a mixed run by more than [`ADDITIVE_TOLERANCE`] of area, the
//! missing terms are fitted from the mixed runs: a c_ij·σ_i·σ_j term per pair of steps in each
//! variance, with c_ij ≥ 0 so that the variances stay posynomials in Cp (which the allocation's
//! geometric programme needs).
//!
//! Which mixed plans check a surface is the caller's choice ([`plan`] takes them; the paper's ten
//! are `paper::surface_check_plans`), so this module knows nothing of the paper.

mod nnls;
mod role;

pub use role::{RunRole, plan, single_error_mix};

use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};

use super::stats::prediction_factor;
use super::{EvaluationError, EvaluationRequest, EvaluationResult, evaluate};
use crate::flight::{FlightOptions, Scenario};
use crate::quality::{MeanShifts, QualityMix, STEPS, Step};
use crate::rocket::Rocket;
use nnls::nonnegative_least_squares;

/// One Monte Carlo run's variances.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunVariance {
    pub mix: QualityMix,
    pub n: usize,
    pub range_var_m2: f64,
    pub drift_var_m2: f64,
    pub area_m2: f64,
}

/// Largest relative residual of the area for the additive surface to be accepted (design.md).
pub const ADDITIVE_TOLERANCE: f64 = 0.05;

/// An interaction of two steps: coef·σ_i·σ_j in each variance, m² per deg².
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairTerm {
    /// Indices into `quality::STEPS`, two different steps (checked when read back, since they
    /// index arrays).
    #[serde(deserialize_with = "step_pair")]
    pub steps: [usize; 2],
    pub range_m2_per_deg2: f64,
    pub drift_m2_per_deg2: f64,
}

fn step_pair<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[usize; 2], D::Error> {
    let [i, j] = <[usize; 2]>::deserialize(d)?;
    if i < STEPS.len() && j < STEPS.len() && i != j {
        Ok([i, j])
    } else {
        Err(serde::de::Error::custom(format!("steps must be two different step indices below {} (got [{i}, {j}])", STEPS.len())))
    }
}

/// The fitted surface: variance per squared degree of σ, per step in `quality::STEPS` order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Surface {
    pub range_m2_per_deg2: [f64; 4],
    pub drift_m2_per_deg2: [f64; 4],
    /// The variances with every error perfect (zero for a scenario with no other dispersions).
    pub baseline_range_var_m2: f64,
    pub baseline_drift_var_m2: f64,
    /// Samples per run, for the prediction-interval factor.
    pub n: usize,
    /// Interaction terms, fitted only when the additive model misses (empty otherwise).
    #[serde(default)]
    pub pairs: Vec<PairTerm>,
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

impl Surface {
    /// Fits the coefficients from one run per step in which only that step's error is active
    /// (`singles[k]` for `STEPS[k]`), less the baseline.
    pub fn fit(singles: &[RunVariance; 4], baseline: (f64, f64)) -> Self {
        let coefficient = |k: usize, var: f64, base: f64| {
            let s = singles[k].mix.get(STEPS[k]).sigma_deg(STEPS[k]);
            if s > 0.0 { (var - base).max(0.0) / (s * s) } else { 0.0 }
        };
        Surface {
            range_m2_per_deg2: std::array::from_fn(|k| coefficient(k, singles[k].range_var_m2, baseline.0)),
            drift_m2_per_deg2: std::array::from_fn(|k| coefficient(k, singles[k].drift_var_m2, baseline.1)),
            baseline_range_var_m2: baseline.0,
            baseline_drift_var_m2: baseline.1,
            n: singles[0].n,
            pairs: Vec::new(),
        }
    }

    /// The surface with a pair term for every two steps, fitted to the mixed `runs` by nonnegative
    /// least squares on what the current surface leaves of each variance.
    pub fn with_pairs(&self, runs: &[RunVariance]) -> Surface {
        let base = Surface { pairs: Vec::new(), ..self.clone() };
        let pairs: Vec<[usize; 2]> = (0..4).flat_map(|i| (i + 1..4).map(move |j| [i, j])).collect();
        let sigma = |m: &QualityMix, k: usize| m.get(STEPS[k]).sigma_deg(STEPS[k]);
        let design: Vec<Vec<f64>> =
            runs.iter().map(|r| pairs.iter().map(|&[i, j]| sigma(&r.mix, i) * sigma(&r.mix, j)).collect()).collect();
        let (range_left, drift_left): (Vec<f64>, Vec<f64>) = runs
            .iter()
            .map(|r| {
                let (vr, vd, _) = base.predict(&r.mix);
                (r.range_var_m2 - vr, r.drift_var_m2 - vd)
            })
            .unzip();
        let (cr, cd) = (nonnegative_least_squares(&design, &range_left), nonnegative_least_squares(&design, &drift_left));
        Surface {
            pairs: pairs
                .iter()
                .enumerate()
                .map(|(k, &steps)| PairTerm { steps, range_m2_per_deg2: cr[k], drift_m2_per_deg2: cd[k] })
                .filter(|p| p.range_m2_per_deg2 > 0.0 || p.drift_m2_per_deg2 > 0.0)
                .collect(),
            ..base
        }
    }

    /// Predicted (Var_range, Var_drift, paper's area) for a mix.
    pub fn predict(&self, mix: &QualityMix) -> (f64, f64, f64) {
        let (mut vr, mut vd) = (self.baseline_range_var_m2, self.baseline_drift_var_m2);
        for (k, step) in STEPS.iter().enumerate() {
            let s = mix.get(*step).sigma_deg(*step);
            vr += self.range_m2_per_deg2[k] * s * s;
            vd += self.drift_m2_per_deg2[k] * s * s;
        }
        for p in &self.pairs {
            let ss = mix.get(STEPS[p.steps[0]]).sigma_deg(STEPS[p.steps[0]]) * mix.get(STEPS[p.steps[1]]).sigma_deg(STEPS[p.steps[1]]);
            vr += p.range_m2_per_deg2 * ss;
            vd += p.drift_m2_per_deg2 * ss;
        }
        let k = prediction_factor(self.n);
        (vr, vd, std::f64::consts::PI * k * k * (vr * vd).sqrt())
    }

    /// The surface against direct runs of mixed plans.
    pub fn check(&self, runs: &[RunVariance]) -> Vec<SurfaceCheck> {
        runs.iter()
            .map(|r| {
                let (_, _, predicted) = self.predict(&r.mix);
                SurfaceCheck { mix: r.mix, direct_area_m2: r.area_m2, predicted_area_m2: predicted, residual: predicted / r.area_m2 - 1.0 }
            })
            .collect()
    }
}

/// Fits the additive surface and checks it; where it misses by more than [`ADDITIVE_TOLERANCE`],
/// fits the pair terms from the same mixed runs and checks again (that second check is in-sample).
pub fn fit_checked(singles: &[RunVariance; 4], baseline: (f64, f64), mixed: &[RunVariance]) -> CheckedSurface {
    let additive = Surface::fit(singles, baseline);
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
    #[error("the single-error run {} is missing", RunRole::Single(*.0))]
    MissingSingle(Step),
    #[error("the run {0} is given twice")]
    Duplicate(RunRole),
}

/// Fits and checks the surface from its runs, given in any order: one single-error run per step
/// (the baseline is zero: the scenario has no dispersion besides the manufacturing errors) and any
/// number of checks, taken in the order of their numbers.
pub fn fit_from_runs(runs: &[(RunRole, RunVariance)]) -> Result<CheckedSurface, SurfaceError> {
    for (k, (role, _)) in runs.iter().enumerate() {
        if runs[..k].iter().any(|(r, _)| r == role) {
            return Err(SurfaceError::Duplicate(*role));
        }
    }
    let single =
        |step: Step| runs.iter().find(|(role, _)| *role == RunRole::Single(step)).map(|(_, v)| *v).ok_or(SurfaceError::MissingSingle(step));
    let singles = [single(STEPS[0])?, single(STEPS[1])?, single(STEPS[2])?, single(STEPS[3])?];
    let mut checks: Vec<(usize, RunVariance)> =
        runs.iter().filter_map(|(role, v)| if let RunRole::Check(n) = role { Some((*n, *v)) } else { None }).collect();
    checks.sort_by_key(|(n, _)| *n);
    let mixed: Vec<RunVariance> = checks.into_iter().map(|(_, v)| v).collect();
    Ok(fit_checked(&singles, (0.0, 0.0), &mixed))
}

impl RunVariance {
    /// The variances of an evaluation's summary.
    pub fn of(e: &EvaluationResult) -> Self {
        let d = &e.dispersion;
        RunVariance { mix: e.mix, n: d.n, range_var_m2: d.range.sd_m.powi(2), drift_var_m2: d.drift.sd_m.powi(2), area_m2: d.area_m2 }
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

/// Flies the runs of [`plan`]`(checks)` (the four single-error ones, then the checks; none to fit
/// without checking) for `rocket` in `scenario`, `samples` rockets each with one seed (common
/// random numbers), and fits the surface. `progress(runs done, runs total)`.
pub fn build(
    rocket: &Rocket,
    scenario: &Scenario,
    samples: u64,
    seed: u64,
    checks: &[QualityMix],
    opts: &FlightOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<CheckedSurface, EvaluationError> {
    let plan = plan(checks);
    let cancel = AtomicBool::new(false);
    let mut out = Vec::with_capacity(plan.len());
    for (k, (_, mix)) in plan.iter().enumerate() {
        let req = EvaluationRequest { scenario: scenario.clone(), mix: *mix, mean_shifts: MeanShifts::default(), samples, seed };
        out.push(RunVariance::of(&evaluate(rocket, &req, opts, &|_| {}, &cancel)?.result));
        progress(k + 1, plan.len());
    }
    // The plan starts with the four single-error runs in STEPS order.
    let singles: [RunVariance; 4] = std::array::from_fn(|k| out[k]);
    // The scenario has no dispersion besides the manufacturing errors: the baseline is zero.
    Ok(fit_checked(&singles, (0.0, 0.0), &out[4..]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quality::Quality;

    /// The paper's ten check plans (Cases 1–5 and 7–9, then two with custom Cp), as
    /// `paper::surface_check_plans` gives them; written out because dispersion does not import
    /// the paper.
    fn check_plans() -> Vec<QualityMix> {
        use Quality::*;
        let mix = |others, nozzle| QualityMix { nozzle, ..QualityMix::uniform(others) };
        let cp = |w, wc, p, n| QualityMix { warhead: Cp(w), warhead_chamber: Cp(wc), propellant: Cp(p), nozzle: Cp(n) };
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

    /// The run a mix would give if Var_range = Σ A_k σ_k² + c_r σ_P σ_N and Var_drift likewise with
    /// B and c_d, at 1000 samples.
    fn synthetic(mix: QualityMix, (c_r, c_d): (f64, f64)) -> RunVariance {
        let sg = |k: usize| mix.get(STEPS[k]).sigma_deg(STEPS[k]);
        let vr = (0..4).map(|k| A[k] * sg(k) * sg(k)).sum::<f64>() + c_r * sg(2) * sg(3);
        let vd = (0..4).map(|k| B[k] * sg(k) * sg(k)).sum::<f64>() + c_d * sg(2) * sg(3);
        let k = prediction_factor(1000);
        RunVariance { mix, n: 1000, range_var_m2: vr, drift_var_m2: vd, area_m2: std::f64::consts::PI * k * k * (vr * vd).sqrt() }
    }

    /// The four single-error runs (each step at low quality, the others perfect).
    fn singles(pair: (f64, f64)) -> [RunVariance; 4] {
        std::array::from_fn(|k| {
            let mut m = QualityMix::uniform(Quality::Perfect);
            m.set(STEPS[k], Quality::Low);
            synthetic(m, pair)
        })
    }

    #[test]
    fn an_additive_response_is_reproduced_exactly() {
        // Synthetic variances that add exactly: Var = Σ a_k σ_k².
        let surface = Surface::fit(&singles((0.0, 0.0)), (0.0, 0.0));
        for (k, (fa, fb)) in surface.range_m2_per_deg2.iter().zip(&surface.drift_m2_per_deg2).enumerate() {
            assert!((fa - A[k]).abs() < 1e-9 * A[k] && (fb - B[k]).abs() < 1e-9 * B[k]);
        }
        let checks = surface.check(&[
            synthetic(QualityMix::uniform(Quality::Standard), (0.0, 0.0)),
            synthetic(QualityMix { nozzle: Quality::Cp(1.4), ..QualityMix::uniform(Quality::High) }, (0.0, 0.0)),
        ]);
        assert!(checks.iter().all(|c| c.residual.abs() < 1e-12));
    }

    #[test]
    fn a_missing_interaction_is_fitted_from_the_mixed_runs() {
        // Variances with a strong nozzle × propellant term the single-error runs cannot see.
        let c = (4000.0, 1500.0);
        let singles = singles(c);
        let mixed: Vec<RunVariance> = check_plans().into_iter().map(|m| synthetic(m, c)).collect();
        let fitted = fit_checked(&singles, (0.0, 0.0), &mixed);
        assert!(fitted.additive_max_abs_residual > ADDITIVE_TOLERANCE, "{}", fitted.additive_max_abs_residual);
        assert!(fitted.pairs_fitted);
        // Not to rounding: the pair columns of the check plans are nearly collinear (five of them
        // hold the three other steps at one level), and the interior-point solve stops at 1e-8.
        assert!(fitted.max_abs_residual < 1e-3, "{}", fitted.max_abs_residual);
        let p = fitted.surface.pairs.iter().find(|p| p.steps == [2, 3]).unwrap();
        assert!((p.range_m2_per_deg2 - c.0).abs() < 1e-2 * c.0 && (p.drift_m2_per_deg2 - c.1).abs() < 1e-2 * c.1, "{p:?}");
        // With no mixed run to miss, no pair terms are fitted.
        let plain = fit_checked(&singles, (0.0, 0.0), &[]);
        assert!(!plain.pairs_fitted);
    }

    /// The runs of the plan as (role, synthetic variances), with a pair term.
    fn planned_runs() -> Vec<(RunRole, RunVariance)> {
        plan(&check_plans()).into_iter().map(|(role, m)| (role, synthetic(m, (4000.0, 1500.0)))).collect()
    }

    #[test]
    fn runs_in_any_order_give_the_same_fit() {
        let runs = planned_runs();
        let singles: [RunVariance; 4] = std::array::from_fn(|k| runs[k].1);
        let mixed: Vec<RunVariance> = runs[4..].iter().map(|r| r.1).collect();
        let expected = fit_checked(&singles, (0.0, 0.0), &mixed);
        assert_eq!(fit_from_runs(&runs).unwrap(), expected);
        // As a store lists them: by role name, so the checks first and the singles alphabetically.
        let mut by_name = runs.clone();
        by_name.sort_by_key(|(role, _)| role.to_string());
        assert_eq!(fit_from_runs(&by_name).unwrap(), expected);
        let mut reversed = runs;
        reversed.reverse();
        assert_eq!(fit_from_runs(&reversed).unwrap(), expected);
    }

    #[test]
    fn a_missing_or_repeated_run_is_an_error() {
        let mut runs = planned_runs();
        runs.retain(|(role, _)| *role != RunRole::Single(Step::Propellant));
        assert_eq!(fit_from_runs(&runs).unwrap_err(), SurfaceError::MissingSingle(Step::Propellant));
        assert_eq!(fit_from_runs(&[]).unwrap_err(), SurfaceError::MissingSingle(Step::Warhead));
        assert!(SurfaceError::MissingSingle(Step::Propellant).to_string().contains("single:propellant"));
        let mut twice = planned_runs();
        twice.push(twice[5]);
        assert_eq!(fit_from_runs(&twice).unwrap_err(), SurfaceError::Duplicate(RunRole::Check(2)));
        // The singles alone fit without a check.
        let singles: Vec<(RunRole, RunVariance)> = planned_runs().into_iter().take(4).collect();
        let fitted = fit_from_runs(&singles).unwrap();
        assert!(fitted.checks.is_empty() && !fitted.pairs_fitted);
    }

    #[test]
    fn a_stored_surface_reads_back_equal() {
        let fitted = fit_from_runs(&planned_runs()).unwrap();
        assert!(fitted.pairs_fitted && fitted.checks.len() == 10);
        let text = serde_json::to_string(&fitted).unwrap();
        let back: CheckedSurface = serde_json::from_str(&text).unwrap();
        assert_eq!(back, fitted);
        assert_eq!(serde_json::to_string(&back).unwrap(), text);
        // What the service stores of it reads back alone too.
        let surface: Surface =
            serde_json::from_value(serde_json::from_str::<serde_json::Value>(&text).unwrap()["surface"].clone()).unwrap();
        assert_eq!(surface, fitted.surface);
        let run = planned_runs()[4].1;
        assert_eq!(serde_json::from_str::<RunVariance>(&serde_json::to_string(&run).unwrap()).unwrap(), run);
    }

    #[test]
    fn a_pair_term_of_no_step_is_refused_when_read() {
        let term = |steps: &str| format!(r#"{{"steps": {steps}, "range_m2_per_deg2": 1.0, "drift_m2_per_deg2": 2.0}}"#);
        assert!(serde_json::from_str::<PairTerm>(&term("[2, 3]")).is_ok());
        for bad in ["[2, 4]", "[7, 1]", "[1, 1]"] {
            assert!(serde_json::from_str::<PairTerm>(&term(bad)).is_err(), "{bad}");
        }
    }
}
