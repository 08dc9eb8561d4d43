//! The linear dispersion surface: linear covariance analysis (first-order second-moment
//! propagation) from a handful of perturbed flights, with no sampling error.
//!
//! Each input (a characteristic of the design, or one of the scenario's other dispersions) moves
//! the impact by Δ. For small errors Δ is linear in the error:
//! - a vector kind (a tilt or offset δ at a roll angle φ, paper eq. (4)–(5)):
//!   Δ = δ·(cos φ·c + sin φ·s), with c and s the impact's derivatives (range, drift) at φ = 0° and
//!   φ = 90°;
//! - a scalar kind (a mass, impulse, cant, aim or wind error x): Δ = x·g.
//!
//! With δ ~ N(μ, σ²) and φ uniform and independent, E[Δ] = 0 and
//! Cov Δ = E[δ²]·E[cos²φ]·ccᵀ + E[δ²]·E[sin²φ]·ssᵀ = (σ² + μ²)/2 · (ccᵀ + ssᵀ)
//! (the cross term has E[cos φ sin φ] = 0); a scalar with x ~ N(μ, σ²) gives σ²·ggᵀ (its mean moves
//! the mean impact, not the spread). Independent inputs' covariances add. Per unit² of the input's
//! root-mean-square error these are exactly the coefficients of [`Surface`], so the optimiser takes
//! a linear surface unchanged; the range–drift covariance comes with them.
//!
//! The derivatives are central differences with the step h = σ at low quality (a characteristic)
//! or the scenario's σ (another dispersion): the secant over the span the errors actually take,
//! which is what their variance needs, while the integrator's impact error (under 1 cm at the
//! default tolerance) is 10⁻⁴ of the shifts a σ gives the inputs that matter (tens of metres).
//! [`check`] then flies each input at 3σ as well and says how far the response is from linear.

mod check;
mod predict;

pub use check::{LevelError, LinearityCheck};
pub use predict::{LinearPredictor, PredictionMoments};

use std::sync::Arc;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::pipeline::Prepared;
use super::{EvaluationError, EvaluationRequest, MIN_SAMPLES};
use crate::flight::{FlightOptions, OTHER_DISPERSIONS, Scenario};
use crate::quality::{HQ_CP, LQ_CP, QualityMix, SQ_CP};
use crate::rocket::{ErrorValue, Imperfections, Misalignment, Rocket};

use super::surface::{Method, RunRole, RunVariance, Surface, SurfaceError, single_error_mix};

/// The sample count whose prediction factor k a linear surface's paper area uses: the paper's
/// 1000-rocket runs (k = 1.9633; 1.9600 for an infinite run, 0.34 % less area). Fixed, so that the
/// plan does not move with the confirming run's size.
pub const AREA_SAMPLES: usize = 1000;

/// Largest variance error (either variance, at low quality) for an input's linear terms to stand;
/// beyond it the input's terms come from a Monte Carlo run.
pub const FALLBACK_TOLERANCE: f64 = 0.05;

/// An input's share of the all-low-quality variance below which its variance error cannot move
/// the surface by more than a tenth of [`FALLBACK_TOLERANCE`], and so never asks for a fallback.
pub const NEGLIGIBLE_SHARE: f64 = 0.01;

/// Largest shift deviation (rms |shift − linear prediction| over rms |linear prediction|) at σ and
/// at 3σ for an input's linear terms to stand, whatever its variance error says: the fourth-order
/// model's variance error can pass a response that is far from linear (the nozzle at 30 times its
/// limits: +2.0 % by the model, −13.5 % against 10 000 rockets). Fitted on the nozzle with its
/// limits scaled (`tests/numerics/linear_check.rs`): at ×5 the deviations are 0.046 and 0.140 and the terms
/// are within 5 % of a 10 000-rocket run (−1.4 % range, −3.7 % drift); at ×10 they are 0.092 and
/// 0.302 and the range term is 5.3 % low. The bounds are the geometric means of those pairs. The
/// reference rocket's and the eight-characteristic example's inputs stay under 0.015 and 0.045.
pub const SHIFT_DEVIATION_BOUND: [f64; 2] = [0.065, 0.206];

/// How a surface names its baseline when it came from a Monte Carlo run
/// ([`Surface::monte_carlo_terms`]).
pub const OTHER_DISPERSIONS_TERM: &str = "other dispersions";

/// The stated precision of a fallback term: the 95 % interval (Bonett's, the one a result states
/// as `sd_ci95_m`, squared) of each variance, range and drift, of the term's Monte Carlo run lies
/// within ±5 % of the run's variance. 5 % is [`FALLBACK_TOLERANCE`]: a linear term is let stand
/// with a variance error up to it, so a term that fell back is held to the same standard, and its
/// error cannot move the surface by more than that (it moves a variance by its share of the
/// variance times its own error, at most the error). A run of the single-error run's variances
/// only: where a baseline is subtracted (a scenario with other dispersions), the term's relative
/// error is the run's times Var_run/Var_term.
pub const FALLBACK_PRECISION: f64 = 0.05;

/// Fewest rockets of a fallback run: the Monte Carlo surface's (the paper's) 1000, which a
/// near-normal response (κ ≈ 3 needs 3200) never goes below anyway.
pub const FALLBACK_MIN_SAMPLES: u64 = 1000;

/// Most rockets of a fallback run: the most an evaluation may have ([`super::MAX_SAMPLES`],
/// 100 000; some 4–7 minutes of both cores here). It reaches ±5 % up to a kurtosis of about 64; a
/// response with heavier tails than that ends at 100 000 with the precision it reached, stated as
/// not met.
pub const FALLBACK_MAX_SAMPLES: u64 = super::MAX_SAMPLES;

/// The normal quantile of the two-sided 95 % interval the precision is stated at.
const Z95: f64 = 1.959_963_984_540_054;

/// Headroom of a run's size over the formula: the run's own kurtosis scatters about the model's
/// (and the model is only fourth order), and an extension in the service flies the whole run
/// again, so the first run aims 10 % above the size the model says.
const SIZE_MARGIN: f64 = 1.1;

/// Rockets for a variance of kurtosis `kurtosis` to reach a 95 % interval within ±`precision`:
/// Bonett's interval is ln s² ± z·√((κ − 1)/n) (to O(1/n)), and its upper end is the farther one
/// in relative terms, so n = z²(κ − 1)/ln(1 + p)², times [`SIZE_MARGIN`], rounded up to a
/// thousand and clamped to [[`FALLBACK_MIN_SAMPLES`], [`FALLBACK_MAX_SAMPLES`]].
pub fn samples_for_precision(kurtosis: f64, precision: f64) -> u64 {
    // A kurtosis below 1 is impossible; 0 is a check stored before it was kept: take a normal one.
    let k = if kurtosis >= 1.0 { kurtosis } else { 3.0 };
    let n = Z95 * Z95 * (k - 1.0) / (1.0 + precision).ln().powi(2);
    with_margin(n).clamp(FALLBACK_MIN_SAMPLES, FALLBACK_MAX_SAMPLES)
}

/// `n` rockets with [`SIZE_MARGIN`], rounded up to a thousand (and at most
/// [`FALLBACK_MAX_SAMPLES`], so that a huge kurtosis cannot overflow the cast).
fn with_margin(n: f64) -> u64 {
    ((SIZE_MARGIN * n / 1000.0).ceil() * 1000.0).min(FALLBACK_MAX_SAMPLES as f64) as u64
}

/// The relative half-width a run's 95 % intervals of its variances reached, range and drift: the
/// farther end of the squared `sd_ci95_m` from s², over s².
pub fn achieved_precision(result: &super::EvaluationResult) -> [f64; 2] {
    let d = &result.dispersion;
    [&d.range, &d.drift].map(|a| {
        let v = a.sd_m * a.sd_m;
        if v > 0.0 { (a.sd_ci95_m[1].powi(2) / v - 1.0).max(1.0 - a.sd_ci95_m[0].powi(2) / v) } else { 0.0 }
    })
}

/// How one fallback term's run is sized and what it reached: stated with the surface so that a
/// user sees how sure the term is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FallbackTerm {
    /// The run: `single:<name>` (the characteristic's terms) or `baseline`.
    pub role: RunRole,
    /// The fourth-order model's kurtosis of the run's range and drift (the larger sizes the run).
    pub model_kurtosis: [f64; 2],
    /// The precision stated: each variance's 95 % interval within ± this, relative
    /// ([`FALLBACK_PRECISION`]).
    pub stated_precision: f64,
    /// Rockets the run was sized to up front ([`samples_for_precision`], at least the request's).
    pub planned_samples: u64,
    /// Rockets the term was taken from, once its run is done: the planned ones, or more when the
    /// run's own interval was still wider than stated and it was extended.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<u64>,
    /// The 95 % intervals' relative half-width the run reached, range and drift.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub achieved_precision: Option<[f64; 2]>,
    /// Whether both are within the stated precision (false only at [`FALLBACK_MAX_SAMPLES`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub precision_met: Option<bool>,
}

impl FallbackTerm {
    /// The rockets a run of `n` that reached `achieved` must be extended to, if any: n·(ln(1 + w)/
    /// ln(1 + p))² with w the wider of the two, with the same headroom and rounding as the first
    /// size, and more than n; `None` when it met the precision or is at the most.
    pub fn extension(&self, n: u64, achieved: [f64; 2]) -> Option<u64> {
        let w = achieved[0].max(achieved[1]);
        if w <= self.stated_precision || n >= FALLBACK_MAX_SAMPLES {
            return None;
        }
        let ratio = ((1.0 + w).ln() / (1.0 + self.stated_precision).ln()).powi(2);
        Some(with_margin(ratio * n as f64).max(n + 1000).min(FALLBACK_MAX_SAMPLES))
    }

    /// This term with its run's outcome.
    pub fn done(&self, n: u64, achieved: [f64; 2]) -> FallbackTerm {
        FallbackTerm {
            samples: Some(n),
            achieved_precision: Some(achieved),
            precision_met: Some(achieved.iter().all(|w| *w <= self.stated_precision)),
            ..self.clone()
        }
    }
}

/// One input's impact derivatives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sensitivity {
    /// The characteristic's name, or the other dispersion's (`scenario.wind_speed`, ...).
    pub name: String,
    /// The unit the derivatives are per.
    pub unit: String,
    /// A magnitude at a uniform roll angle (c and s), else a scalar (g in `c_m_per_unit`).
    pub vector: bool,
    /// The central-difference step, in `unit`.
    pub step: f64,
    /// ∂(range, drift)/∂δ at φ = 0° (vector), or ∂(range, drift)/∂x (scalar), m per unit.
    pub c_m_per_unit: [f64; 2],
    /// ∂(range, drift)/∂δ at φ = 90° (vector kinds only), m per unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub s_m_per_unit: Option<[f64; 2]>,
}

impl Sensitivity {
    /// (Var_range, Var_drift, Cov) per unit² of the input's root-mean-square error (see the module
    /// doc): E[δ²]/2·(ccᵀ + ssᵀ) for a vector kind, ggᵀ for a scalar one.
    pub fn covariance_per_unit2(&self) -> [f64; 3] {
        let [cr, cd] = self.c_m_per_unit;
        match self.s_m_per_unit {
            Some([sr, sd]) => [0.5 * (cr * cr + sr * sr), 0.5 * (cd * cd + sd * sd), 0.5 * (cr * cd + sr * sd)],
            None => [cr * cr, cd * cd, cr * cd],
        }
    }
}

/// A linear surface with what it was built from and its honesty check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearSurface {
    pub surface: Surface,
    /// The design's characteristics, then the scenario's other dispersions that are spread.
    pub sensitivities: Vec<Sensitivity>,
    pub checks: Vec<LinearityCheck>,
    /// The characteristics whose terms must come from Monte Carlo runs (their check failed), and
    /// whether the baseline must (an other dispersion failed).
    pub fallback: Vec<String>,
    pub baseline_fallback: bool,
    /// Each fallback run's stated precision, its size, and (once fitted) what it reached; in the
    /// order of [`Self::fallback_plan`]. Empty for a surface stored before it was kept (its runs
    /// had the request's sample count).
    #[serde(default)]
    pub fallback_terms: Vec<FallbackTerm>,
    /// Flights for the derivatives (at most 4N + 1) and for the check.
    pub flights_sensitivities: usize,
    pub flights_check: usize,
}

/// What an input is, for the flights that perturb it.
#[derive(Debug, Clone)]
struct Input {
    name: String,
    unit: &'static str,
    vector: bool,
    /// σ at low quality (characteristics) or the scenario's σ, in `unit`.
    sigma: f64,
    /// SI per unit.
    to_si: f64,
    /// Characteristics: the Cp of LQ, SQ, HQ; an other dispersion: its one σ.
    levels: Vec<(String, f64)>,
    target: Target,
}

#[derive(Debug, Clone, Copy)]
enum Target {
    /// The k-th characteristic's error.
    Characteristic(usize),
    /// The k-th other dispersion (OTHER_DISPERSIONS order): 0–3 move the launch, 4 the impulse.
    Other(usize),
}

fn inputs(rocket: &Rocket, scenario: &Scenario) -> Vec<Input> {
    let mut out: Vec<Input> = rocket
        .characteristics
        .iter()
        .enumerate()
        .map(|(k, c)| Input {
            name: c.name.clone(),
            unit: c.unit.as_str(),
            vector: c.kind.is_vector(),
            sigma: c.spec_sixth() / LQ_CP,
            to_si: c.unit.to_si(),
            levels: vec![("LQ".into(), LQ_CP), ("SQ".into(), SQ_CP), ("HQ".into(), HQ_CP)],
            target: Target::Characteristic(k),
        })
        .collect();
    let units = ["mrad", "mrad", "m/s", "deg", "percent"];
    let to_si = [1e-3, 1e-3, 1.0, std::f64::consts::PI / 180.0, 0.01];
    for (k, sigma) in scenario.dispersions.sigmas().into_iter().enumerate() {
        if sigma > 0.0 {
            out.push(Input {
                name: OTHER_DISPERSIONS[k].0.into(),
                unit: units[k],
                vector: false,
                sigma,
                to_si: to_si[k],
                levels: vec![("scenario".into(), 1.0)],
                target: Target::Other(k),
            });
        }
    }
    out
}

/// One perturbed flight: input `at` moved by `x` (in its unit) at roll angle `phi_rad`.
#[derive(Debug, Clone, Copy)]
struct Point {
    input: usize,
    x: f64,
    phi_rad: f64,
}

fn fly_point(p: &Prepared, list: &[Input], pt: Point) -> Result<[f64; 2], EvaluationError> {
    let input = &list[pt.input];
    let n = p.rocket().characteristics.len();
    let mut imp = Imperfections { errors: vec![ErrorValue::Scalar(0.0); n], impulse_fraction: 0.0 };
    for (k, c) in p.rocket().characteristics.iter().enumerate() {
        if c.kind.is_vector() {
            imp.errors[k] = ErrorValue::Vector(Misalignment::default());
        }
    }
    let mut launch = [0.0; 4];
    let x_si = pt.x * input.to_si;
    match input.target {
        Target::Characteristic(k) if input.vector => {
            imp.errors[k] = ErrorValue::Vector(Misalignment { delta_rad: x_si, phi_rad: pt.phi_rad })
        }
        Target::Characteristic(k) => imp.errors[k] = ErrorValue::Scalar(x_si),
        Target::Other(4) => imp.impulse_fraction = x_si,
        Target::Other(k) => launch[k] = x_si,
    }
    let (range_m, drift_m, _) = p.monte_carlo().fly_perturbed(&imp, launch).map_err(EvaluationError::Perturbed)?;
    Ok([range_m, drift_m])
}

/// The points of an input at amplitude `a` (in its unit): ±a along φ = 0° then along φ = 90°
/// (vector), or ±a (scalar).
fn points(input: usize, vector: bool, a: f64) -> Vec<Point> {
    let half_pi = std::f64::consts::FRAC_PI_2;
    let mut v = vec![Point { input, x: a, phi_rad: 0.0 }, Point { input, x: -a, phi_rad: 0.0 }];
    if vector {
        v.push(Point { input, x: a, phi_rad: half_pi });
        v.push(Point { input, x: -a, phi_rad: half_pi });
    }
    v
}

/// Each input's central-difference derivatives from its ±σ flights `near_f` (in the order
/// [`points`] gives them).
fn sensitivities_from(list: &[Input], near_f: &[[f64; 2]]) -> Vec<Sensitivity> {
    let mut at = 0;
    list.iter()
        .map(|inp| {
            let odd = |ax: usize| {
                let (plus, minus) = (near_f[at + 2 * ax], near_f[at + 2 * ax + 1]);
                std::array::from_fn(|c| 0.5 * (plus[c] - minus[c]) / inp.sigma)
            };
            let s = Sensitivity {
                name: inp.name.clone(),
                unit: inp.unit.into(),
                vector: inp.vector,
                step: inp.sigma,
                c_m_per_unit: odd(0),
                s_m_per_unit: inp.vector.then(|| odd(1)),
            };
            at += if inp.vector { 4 } else { 2 };
            s
        })
        .collect()
}

/// The derivatives of `prepared`'s own run: the ±σ flights of every input (4N + 1 at most) about
/// its laid elevation, without the check or the limits' flights. What a Monte Carlo run's control
/// ([`LinearPredictor`]) is made of.
pub fn run_derivatives(prepared: &Prepared) -> Result<Vec<Sensitivity>, EvaluationError> {
    let list = inputs(prepared.rocket(), &prepared.request().scenario);
    let near: Vec<Point> = list.iter().enumerate().flat_map(|(i, inp)| points(i, inp.vector, inp.sigma)).collect();
    let near_f: Vec<[f64; 2]> = near.par_iter().map(|&pt| fly_point(prepared, &list, pt)).collect::<Result<_, _>>()?;
    Ok(sensitivities_from(&list, &near_f))
}

/// How a linear surface is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearOptions {
    /// See [`FALLBACK_TOLERANCE`].
    pub fallback_tolerance: f64,
    /// Fly the 3σ check (else the surface has no check and asks for no fallback).
    pub check: bool,
}

impl Default for LinearOptions {
    fn default() -> Self {
        Self { fallback_tolerance: FALLBACK_TOLERANCE, check: true }
    }
}

/// Builds the linear surface of `rocket` in `scenario`: the ideal flight (which lays the launcher
/// for a target range), the flights at each characteristic's limits ([`super::limits`]: a design
/// the rocket cannot fly at is refused, naming the limit), ±σ flights per input (at φ = 0° and 90°
/// for a vector kind: 4N + 1 flights at most), and the ±3σ flights of the check. The flights run on
/// rayon's pool.
pub fn build_linear(
    rocket: Arc<Rocket>,
    scenario: &Scenario,
    opts: &FlightOptions,
    lin: LinearOptions,
) -> Result<LinearSurface, EvaluationError> {
    let perfect = QualityMix::uniform(&rocket.characteristics, crate::quality::Quality::Perfect);
    let request = EvaluationRequest { scenario: scenario.clone(), mix: perfect, samples: MIN_SAMPLES, seed: 1 };
    let prepared = Prepared::new(rocket.clone(), request, *opts)?;
    // Limits the rocket cannot fly at are the design's to fix, and named; the ±3σ flights below
    // reach beyond them.
    prepared.fly_limits()?;
    let ideal = prepared.ideal();
    let f0 = [ideal.range_m, ideal.drift_m];
    let list = inputs(&rocket, scenario);
    let near: Vec<Point> = list.iter().enumerate().flat_map(|(i, inp)| points(i, inp.vector, inp.sigma)).collect();
    let far: Vec<Point> =
        if lin.check { list.iter().enumerate().flat_map(|(i, inp)| points(i, inp.vector, 3.0 * inp.sigma)).collect() } else { vec![] };
    let fly_all =
        |pts: &[Point]| -> Result<Vec<[f64; 2]>, EvaluationError> { pts.par_iter().map(|&pt| fly_point(&prepared, &list, pt)).collect() };
    let near_f = fly_all(&near)?;
    let far_f = fly_all(&far)?;
    // Each input's flights, in the order `points` gives them.
    let mut offsets = Vec::with_capacity(list.len());
    let mut at = 0;
    for inp in &list {
        offsets.push(at);
        at += if inp.vector { 4 } else { 2 };
    }
    let axis = |flights: &[[f64; 2]], i: usize, ax: usize| -> ([f64; 2], [f64; 2]) {
        let (plus, minus) = (flights[offsets[i] + 2 * ax], flights[offsets[i] + 2 * ax + 1]);
        // (odd, even) parts of the response at the amplitude: (f(a) − f(−a))/2, (f(a) + f(−a))/2 − f0.
        (std::array::from_fn(|c| 0.5 * (plus[c] - minus[c])), std::array::from_fn(|c| 0.5 * (plus[c] + minus[c]) - f0[c]))
    };
    let sensitivities = sensitivities_from(&list, &near_f);
    let surface = assemble(&rocket, &sensitivities);
    let (checks, model_area_error) = if lin.check {
        let responses: Vec<check::Response> = list
            .iter()
            .enumerate()
            .map(|(i, inp)| {
                let axes = if inp.vector { 2 } else { 1 };
                check::Response {
                    name: inp.name.clone(),
                    vector: inp.vector,
                    axes: (0..axes).map(|ax| (axis(&near_f, i, ax), axis(&far_f, i, ax))).collect(),
                    levels: inp
                        .levels
                        .iter()
                        .map(|(name, cp)| (name.clone(), *cp, if inp.levels.len() == 1 { 1.0 } else { LQ_CP / cp }))
                        .collect(),
                }
            })
            .collect();
        check::check(&responses, lin.fallback_tolerance)
    } else {
        (Vec::new(), 0.0)
    };
    let n_chars = rocket.characteristics.len();
    let fallback: Vec<String> = checks.iter().take(n_chars).filter(|c| c.falls_back).map(|c| c.name.clone()).collect();
    let baseline_fallback = checks.iter().skip(n_chars).any(|c| c.falls_back);
    let mut lin = LinearSurface {
        surface: Surface { model_area_error, ..surface },
        sensitivities,
        checks,
        fallback,
        baseline_fallback,
        fallback_terms: Vec::new(),
        flights_sensitivities: 1 + near.len(),
        flights_check: far.len(),
    };
    lin.fallback_terms = lin.size_fallback(!scenario.dispersions.is_none());
    Ok(lin)
}

impl LinearSurface {
    /// The Monte Carlo runs its fallback needs: the single-error run of each characteristic whose
    /// check failed, and the baseline when an other dispersion failed or when a single-error run
    /// carries the scenario's other dispersions (its variance less the baseline's is the term). No
    /// runs when every check holds.
    pub fn fallback_plan(&self, scenario_spreads: bool) -> Vec<(RunRole, QualityMix)> {
        let list = &self.surface.characteristics;
        let baseline = self.baseline_fallback || (scenario_spreads && !self.fallback.is_empty());
        baseline
            .then(|| (RunRole::Baseline, QualityMix::uniform(list, crate::quality::Quality::Perfect)))
            .into_iter()
            .chain(self.fallback.iter().map(|name| (RunRole::Single(name.clone()), single_error_mix(list, name))))
            .collect()
    }

    /// The fallback runs' sizes from the check's model of each response: a single-error run's
    /// range and drift are its characteristic's response (plus the other dispersions' when the
    /// scenario spreads them: their fourth cumulants and variances add), the baseline's the other
    /// dispersions' together.
    fn size_fallback(&self, scenario_spreads: bool) -> Vec<FallbackTerm> {
        let n = self.surface.characteristics.len();
        // (variance, fourth cumulant) of each input's range and drift at its worst level.
        let cumulants = |c: &LinearityCheck| -> [(f64, f64); 2] {
            let [vr, vd] = c.share_at_worst;
            // Shares are of the totals; the kurtosis and cumulant only need relative variances
            // within one component, so the shares serve as variances.
            [(vr, c.model_kurtosis[0]), (vd, c.model_kurtosis[1])].map(|(v, k)| (v, (if k >= 1.0 { k } else { 3.0 } - 3.0) * v * v))
        };
        let others: [(f64, f64); 2] =
            std::array::from_fn(|c| self.checks.iter().skip(n).map(|ch| cumulants(ch)[c]).fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1)));
        let kurtosis = |parts: [(f64, f64); 2]| parts.map(|(v, c4)| if v > 0.0 { 3.0 + c4 / (v * v) } else { 3.0 });
        self.fallback_plan(scenario_spreads)
            .into_iter()
            .map(|(role, _)| {
                let parts = match &role {
                    RunRole::Single(name) => {
                        let own = self.checks.iter().find(|c| &c.name == name).map(cumulants).unwrap_or([(0.0, 0.0); 2]);
                        let with = if scenario_spreads { others } else { [(0.0, 0.0); 2] };
                        std::array::from_fn(|c| (own[c].0 + with[c].0, own[c].1 + with[c].1))
                    }
                    _ => others,
                };
                let model_kurtosis = kurtosis(parts);
                let planned_samples = samples_for_precision(model_kurtosis[0].max(model_kurtosis[1]), FALLBACK_PRECISION);
                FallbackTerm {
                    role,
                    model_kurtosis,
                    stated_precision: FALLBACK_PRECISION,
                    planned_samples,
                    samples: None,
                    achieved_precision: None,
                    precision_met: None,
                }
            })
            .collect()
    }

    /// The rockets of the fallback run `role`: its planned size, and never fewer than `requested`
    /// (the request's sample count; all of it for a surface stored before runs were sized).
    pub fn fallback_samples(&self, role: &RunRole, requested: u64) -> u64 {
        self.fallback_terms.iter().find(|t| &t.role == role).map_or(requested, |t| t.planned_samples.max(requested))
    }

    /// The surface, with the terms of [`Self::fallback_plan`] taken from its runs (given in any
    /// order): a fallen-back characteristic's variances from its single-error run less the
    /// baseline, and no covariance term (a Monte Carlo term assumes none), as a Monte Carlo surface
    /// fits them.
    pub fn with_monte_carlo(&self, runs: &[(RunRole, RunVariance)]) -> Result<Surface, SurfaceError> {
        let find = |role: &RunRole| runs.iter().find(|(r, _)| r == role).map(|(_, v)| v);
        let mut surface = self.surface.clone();
        let base = match find(&RunRole::Baseline) {
            Some(b) => (b.range_var_m2, b.drift_var_m2),
            None => (0.0, 0.0),
        };
        if self.baseline_fallback {
            if find(&RunRole::Baseline).is_none() {
                return Err(SurfaceError::MissingBaseline);
            }
            (surface.baseline_range_var_m2, surface.baseline_drift_var_m2, surface.baseline_covariance_m2) = (base.0, base.1, 0.0);
        }
        for name in &self.fallback {
            let k = surface.index(name).ok_or_else(|| SurfaceError::MissingSingle(name.clone()))?;
            let run = find(&RunRole::Single(name.clone())).ok_or_else(|| SurfaceError::MissingSingle(name.clone()))?;
            let one = Surface::fit(std::slice::from_ref(&surface.characteristics[k]), std::slice::from_ref(run), base);
            surface.range_m2_per_unit2[k] = one.range_m2_per_unit2[0];
            surface.drift_m2_per_unit2[k] = one.drift_m2_per_unit2[0];
            surface.covariance_m2_per_unit2[k] = 0.0;
        }
        surface.monte_carlo_terms = self.fallback.clone();
        if self.baseline_fallback {
            surface.monte_carlo_terms.push(OTHER_DISPERSIONS_TERM.into());
        }
        Ok(surface)
    }
}

/// Builds the linear surface and, where its check asks, flies the Monte Carlo runs of its fallback
/// (seed `seed`, each sized to its stated precision and at least `samples` rockets, extended with
/// the same seed until its own interval is as narrow as stated: a run's impacts are a prefix of a
/// longer run's, [`super::runner`], so only the added rockets fly) and takes those terms from
/// them: the whole surface in one call, for the command line. The returned linear surface's
/// `fallback_terms` say what each run reached.
pub fn build_linear_complete(
    rocket: Arc<Rocket>,
    scenario: &Scenario,
    samples: u64,
    seed: u64,
    opts: &FlightOptions,
) -> Result<(LinearSurface, Surface), EvaluationError> {
    let mut lin = build_linear(rocket.clone(), scenario, opts, LinearOptions::default())?;
    let plan = lin.fallback_plan(!scenario.dispersions.is_none());
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let mut runs = Vec::with_capacity(plan.len());
    for ((role, mix), term) in plan.into_iter().zip(lin.fallback_terms.clone()) {
        let mut n = lin.fallback_samples(&role, samples);
        let mut impacts: Vec<(f64, f64)> = Vec::new();
        let result = loop {
            let req = EvaluationRequest { scenario: scenario.clone(), mix: mix.clone(), samples: n, seed };
            let prepared = Prepared::new(rocket.clone(), req, *opts)?;
            let more = prepared.run(impacts.len() as u64..n, &|_| {}, &cancel)?;
            impacts.extend(more.iter().map(|s| (s.range_m, s.drift_m)));
            let (range, drift): (Vec<f64>, Vec<f64>) = impacts.iter().copied().unzip();
            let result = prepared.result(&range, &drift)?;
            match term.extension(n, achieved_precision(&result)) {
                Some(next) => n = next,
                None => break result,
            }
        };
        let done = term.done(n, achieved_precision(&result));
        if let Some(t) = lin.fallback_terms.iter_mut().find(|t| t.role == role) {
            *t = done;
        }
        runs.push((role, RunVariance::of(&result)));
    }
    let surface =
        lin.with_monte_carlo(&runs).map_err(|e| EvaluationError::Invalid(crate::error::ValidationError::new("surface", e.to_string())))?;
    Ok((lin, surface))
}

/// The surface of `sensitivities` (the characteristics of `rocket` in its order, then the other
/// dispersions): each characteristic's covariance per unit², and the other dispersions' covariance
/// at their σ as the baseline.
fn assemble(rocket: &Rocket, sensitivities: &[Sensitivity]) -> Surface {
    let n = rocket.characteristics.len();
    let cov: Vec<[f64; 3]> = sensitivities.iter().map(Sensitivity::covariance_per_unit2).collect();
    let mut baseline = [0.0; 3];
    for (s, c) in sensitivities[n..].iter().zip(&cov[n..]) {
        for k in 0..3 {
            baseline[k] += s.step * s.step * c[k];
        }
    }
    Surface {
        characteristics: rocket.characteristics.clone(),
        range_m2_per_unit2: cov[..n].iter().map(|c| c[0]).collect(),
        drift_m2_per_unit2: cov[..n].iter().map(|c| c[1]).collect(),
        baseline_range_var_m2: baseline[0],
        baseline_drift_var_m2: baseline[1],
        n: AREA_SAMPLES,
        pairs: Vec::new(),
        method: Method::Linear,
        covariance_m2_per_unit2: cov[..n].iter().map(|c| c[2]).collect(),
        baseline_covariance_m2: baseline[2],
        // Set from the check, when there is one.
        model_area_error: 0.0,
        sampling_log_area_sd: 0.0,
        monte_carlo_terms: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The covariance of eq. (4)–(5)'s draws (the runner's own, [`crate::dispersion::ErrorDraw`],
    /// seed 1) through a linear response, by Monte Carlo, against (σ² + μ²)/2·(ccᵀ + ssᵀ). With
    /// 200 000 draws the sample variance's relative standard error is √((E[r⁴]/E[r²]² − 1)/n) =
    /// √(3.5/n) = 0.42 % (δ normal, r ∝ δ·cos(φ − θ): E[r⁴]/E[r²]² = 3·(3/8)/(1/2)² = 4.5), so the
    /// 1 % asked for is 2.4 standard errors. (Over 21 seeds of an independent sampler, rand's
    /// ChaCha8 with `rand_distr::Normal`, tried while writing this, the largest miss was 0.79 %.)
    #[test]
    fn the_vector_covariance_formula_is_e_delta_delta_t_of_eq_4_5() {
        let s = Sensitivity {
            name: "x".into(),
            unit: "deg".into(),
            vector: true,
            step: 0.05,
            c_m_per_unit: [-2400.0, 700.0],
            s_m_per_unit: Some([900.0, 1800.0]),
        };
        let [sr_, sd_] = s.s_m_per_unit.unwrap();
        for (mu, sigma) in [(0.0, 0.05), (0.03, 0.04)] {
            let draw = crate::dispersion::ErrorDraw { key: crate::quality::draw_key(1, "x"), sigma_si: sigma, mean_si: mu, vector: true };
            let n = 200_000u64;
            let (mut sr, mut sd, mut srr, mut sdd, mut srd) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for i in 0..n {
                let ErrorValue::Vector(m) = draw.value(i) else { unreachable!() };
                let (sn, cs) = m.phi_rad.sin_cos();
                let r = m.delta_rad * (cs * s.c_m_per_unit[0] + sn * sr_);
                let d = m.delta_rad * (cs * s.c_m_per_unit[1] + sn * sd_);
                (sr, sd, srr, sdd, srd) = (sr + r, sd + d, srr + r * r, sdd + d * d, srd + r * d);
            }
            let nf = n as f64;
            let mc = [srr / nf - (sr / nf).powi(2), sdd / nf - (sd / nf).powi(2), srd / nf - (sr / nf) * (sd / nf)];
            let e2 = sigma * sigma + mu * mu;
            let formula = s.covariance_per_unit2().map(|c| c * e2);
            for k in 0..2 {
                assert!((mc[k] / formula[k] - 1.0).abs() < 0.01, "μ {mu}: {k}: {} vs {}", mc[k], formula[k]);
            }
            // The covariance against the geometric mean of the variances (it may be near zero).
            let scale = (formula[0] * formula[1]).sqrt();
            assert!((mc[2] - formula[2]).abs() < 0.01 * scale, "μ {mu}: cov {} vs {}", mc[2], formula[2]);
        }
    }

    /// With a tolerance of zero every input that holds a share falls back; its terms then come from
    /// the single-error runs given (here synthetic), as a Monte Carlo surface fits them.
    #[test]
    fn a_failed_check_takes_its_terms_from_monte_carlo_runs() {
        let rocket = Arc::new(Rocket::reference());
        let strict = LinearOptions { fallback_tolerance: 0.0, check: true };
        let lin = build_linear(rocket.clone(), &Scenario::default(), &FlightOptions::default(), strict).unwrap();
        assert!(lin.fallback.contains(&"nozzle".to_string()), "{:?}", lin.checks);
        assert!(lin.flights_sensitivities <= 4 * 4 + 1 && lin.flights_check == 16);
        let plan = lin.fallback_plan(false);
        assert_eq!(plan.len(), lin.fallback.len(), "no baseline without other dispersions");
        let runs: Vec<(RunRole, RunVariance)> = plan
            .iter()
            .map(|(role, mix)| {
                (
                    role.clone(),
                    RunVariance { mix: mix.clone(), n: 1000, range_var_m2: 5000.0, drift_var_m2: 2000.0, area_m2: 1.0, log_area_sd: 0.0 },
                )
            })
            .collect();
        let surface = lin.with_monte_carlo(&runs).unwrap();
        let k = surface.index("nozzle").unwrap();
        let s = crate::dispersion::surface::rms_errors(&surface.characteristics, &single_error_mix(&surface.characteristics, "nozzle"))[k];
        assert!((surface.range_m2_per_unit2[k] - 5000.0 / (s * s)).abs() < 1e-9 * surface.range_m2_per_unit2[k]);
        assert_eq!(surface.covariance_m2_per_unit2[k], 0.0);
        assert_eq!(lin.with_monte_carlo(&[]).unwrap_err(), SurfaceError::MissingSingle(lin.fallback[0].clone()));
        // With the default tolerance none falls back, and the terms are the derivatives'.
        let lin = build_linear(rocket, &Scenario::default(), &FlightOptions::default(), LinearOptions::default()).unwrap();
        assert!(lin.fallback.is_empty() && !lin.baseline_fallback);
        assert_eq!(lin.with_monte_carlo(&[]).unwrap(), lin.surface);
    }

    #[test]
    fn a_scalars_covariance_is_its_variance_times_g_g_t() {
        let s =
            Sensitivity { name: "m".into(), unit: "kg".into(), vector: false, step: 0.1, c_m_per_unit: [30.0, -4.0], s_m_per_unit: None };
        assert_eq!(s.covariance_per_unit2(), [900.0, 16.0, -120.0]);
    }
}
