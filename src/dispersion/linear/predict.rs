//! Each rocket's linear prediction: the impact shift the linear surface's derivatives give that
//! rocket's own draws, and the prediction's exact moments under the draws. It is the control of the
//! control-variate estimates ([`crate::dispersion::stats::control`]): it correlates with the
//! flown shift as closely as the response is linear, and its mean and covariance are known without
//! sampling error.
//!
//! Sample i of a run draws each characteristic's error and each other dispersion from its own
//! stream ([`crate::dispersion::runner`]); the prediction reads the same draws:
//! - a vector kind (δ at roll angle φ, eq. (4)–(5)): δ·(cos φ·c + sin φ·s);
//! - a scalar kind or another dispersion (x): x·g,
//!
//! with c, s and g the [`Sensitivity`] derivatives (per the input's unit; the draws are in SI). Its
//! moments, each input independent of the others:
//! - vector: mean 0 (φ is uniform), covariance E[δ²]/2·(ccᵀ + ssᵀ), E[δ²] = σ² + μ²;
//! - scalar: mean μ·g, covariance σ²·ggᵀ;
//!
//! which is the module doc's covariance of [`super`] without the pair terms (a pair term is no
//! single input's shift, so the prediction leaves it out, and so do its moments).

use super::{Input, Sensitivity, Target, inputs, run_derivatives};
use crate::dispersion::EvaluationError;
use crate::dispersion::pipeline::{EvaluationResult, Prepared};
use crate::dispersion::runner::{ErrorDraw, OtherDraws};
use rayon::prelude::*;

use crate::dispersion::stats::control::controlled;
use crate::dispersion::stats::impact::{ImpactStatistic, controlled_statistics};

/// The predictions of draws no rocket flew that a controlled impact statistic takes for the
/// predictions' distribution ([`LinearPredictor::unflown`]): T(q)'s sampling variance is
/// then a two-hundredth of T(p)'s at 1000 rockets, so it adds 0.5 % to the interval's variance.
pub const UNFLOWN_PREDICTIONS: u64 = 200_000;
use crate::rocket::{ErrorValue, Imperfections};

/// The prediction's exact mean shift and covariance under the run's draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictionMoments {
    /// E[shift] (range, drift), m.
    pub mean_m: [f64; 2],
    /// [Var range, Var drift, Cov], m².
    pub covariance_m2: [f64; 3],
}

/// One input's part of the prediction.
#[derive(Debug, Clone, Copy)]
struct Term {
    source: Source,
    /// 1 / (SI per unit): the draws are in SI, the derivatives per unit.
    per_si: f64,
    c: [f64; 2],
    /// Vector kinds only.
    s: Option<[f64; 2]>,
}

#[derive(Debug, Clone, Copy)]
enum Source {
    /// The characteristic's index in the rocket's list, and its draw.
    Characteristic(usize, ErrorDraw),
    Other(usize),
}

/// The linear prediction of every rocket of one run.
#[derive(Debug, Clone)]
pub struct LinearPredictor {
    terms: Vec<Term>,
    other: OtherDraws,
}

impl LinearPredictor {
    /// The predictor of `prepared`'s run from a linear surface's `sensitivities` of the same
    /// design and scenario. An input the run spreads but the list does not name has no term: the
    /// control then only explains less of the flown spread.
    pub fn new(prepared: &Prepared, sensitivities: &[Sensitivity]) -> Self {
        let mc = prepared.monte_carlo();
        let list: Vec<Input> = inputs(prepared.rocket(), &prepared.request().scenario);
        let terms = sensitivities
            .iter()
            .filter_map(|s| {
                let input = list.iter().find(|i| i.name == s.name)?;
                let source = match input.target {
                    Target::Characteristic(k) => Source::Characteristic(k, *mc.errors.get(k)?),
                    Target::Other(k) => Source::Other(k),
                };
                Some(Term { source, per_si: 1.0 / input.to_si, c: s.c_m_per_unit, s: s.s_m_per_unit.filter(|_| input.vector) })
            })
            .collect();
        Self { terms, other: *mc.other }
    }

    /// The predictor of `prepared`'s run from its own derivatives ([`run_derivatives`]: 4N + 1
    /// flights at most).
    pub fn for_run(prepared: &Prepared) -> Result<Self, EvaluationError> {
        Ok(Self::new(prepared, &run_derivatives(prepared)?))
    }

    /// `result` (the plain summary of `prepared`'s rockets `range_m`, `drift_m`, samples 0, 1, …
    /// in order) with its controlled estimates (`None` where there can be none, see
    /// [`controlled`]).
    pub fn control(&self, prepared: &Prepared, mut result: EvaluationResult, range_m: &[f64], drift_m: &[f64]) -> EvaluationResult {
        let predicted = self.predict_all(0..range_m.len() as u64);
        let m = self.moments();
        let ideal = prepared.ideal();
        result.controlled =
            controlled(range_m, drift_m, &predicted, [ideal.range_m, ideal.drift_m], m.mean_m, m.covariance_m2, &result.dispersion);
        result
    }

    /// The predictions of the [`UNFLOWN_PREDICTIONS`] samples past `prepared`'s run's last: draws
    /// no rocket of it flies, for the predictions' distribution in [`Self::control_statistics`].
    pub fn unflown(&self, prepared: &Prepared) -> Vec<[f64; 2]> {
        let past = prepared.request().samples;
        (past..past + UNFLOWN_PREDICTIONS).into_par_iter().map(|i| self.predict(i)).collect()
    }

    /// `result` (as [`Self::control`] takes it) with the controlled estimates of `statistics`
    /// ([`controlled_statistics`]): the run's own predictions as the control, and `unflown`
    /// ([`Self::unflown`]) for the predictions' distribution. The bootstrap is seeded by the run's
    /// seed.
    pub fn control_statistics(
        &self,
        prepared: &Prepared,
        mut result: EvaluationResult,
        range_m: &[f64],
        drift_m: &[f64],
        statistics: &[ImpactStatistic],
        unflown: &[[f64; 2]],
    ) -> EvaluationResult {
        if statistics.is_empty() {
            return result;
        }
        let flown: Vec<[f64; 2]> = range_m.iter().zip(drift_m).map(|(&r, &d)| [r, d]).collect();
        let predicted = self.predict_all(0..flown.len() as u64);
        result.controlled_statistics = controlled_statistics(statistics, &flown, &predicted, unflown, prepared.request().seed);
        result
    }

    /// Sample `sample`'s predicted shift from the ideal impact (range, drift), m.
    pub fn predict(&self, sample: u64) -> [f64; 2] {
        self.predict_with(|_, draw| draw.value(sample), |k| self.other.z(k, sample))
    }

    /// The predicted shift of a rocket of the run flown with `imperfections` (one error per
    /// characteristic, in the rocket's order, and the impulse fraction) and the launcher and wind
    /// moved by `launch`, as [`crate::dispersion::runner::MonteCarlo::fly_perturbed`] takes them.
    /// It is for draws made otherwise than by the run's own streams (the quasi-Monte Carlo
    /// experiment of tests/numerics/qmc.rs); of a sample's own draws it is [`Self::predict`] bit
    /// for bit. `imperfections` must have the run's characteristics.
    pub fn predict_inputs(&self, imperfections: &Imperfections, launch: [f64; 4]) -> [f64; 2] {
        self.predict_with(|k, _| imperfections.errors[k], |k| if k < launch.len() { launch[k] } else { imperfections.impulse_fraction })
    }

    /// The prediction of the errors `error` gives each characteristic term (its index and draw)
    /// and the SI values `other` gives each other dispersion (its index).
    fn predict_with(&self, error: impl Fn(usize, &ErrorDraw) -> ErrorValue, other: impl Fn(usize) -> f64) -> [f64; 2] {
        let mut out = [0.0; 2];
        for t in &self.terms {
            let shift = match t.source {
                Source::Characteristic(k, draw) => match error(k, &draw) {
                    ErrorValue::Vector(m) => {
                        let (sin, cos) = m.phi_rad.sin_cos();
                        let d = m.delta_rad * t.per_si;
                        let s = t.s.unwrap_or([0.0; 2]);
                        [d * (cos * t.c[0] + sin * s[0]), d * (cos * t.c[1] + sin * s[1])]
                    }
                    ErrorValue::Scalar(x) => [x * t.per_si * t.c[0], x * t.per_si * t.c[1]],
                },
                Source::Other(k) => {
                    let x = other(k) * t.per_si;
                    [x * t.c[0], x * t.c[1]]
                }
            };
            out[0] += shift[0];
            out[1] += shift[1];
        }
        out
    }

    /// The predictions of samples `samples`, in order.
    pub fn predict_all(&self, samples: impl IntoIterator<Item = u64>) -> Vec<[f64; 2]> {
        samples.into_iter().map(|i| self.predict(i)).collect()
    }

    /// The prediction's exact moments under the run's draws (see the module doc).
    pub fn moments(&self) -> PredictionMoments {
        let mut mean_m = [0.0; 2];
        let mut cov = [0.0; 3];
        let mut add = |w: f64, [a, b]: [f64; 2]| {
            cov[0] += w * a * a;
            cov[1] += w * b * b;
            cov[2] += w * a * b;
        };
        for t in &self.terms {
            match t.source {
                Source::Characteristic(_, draw) => {
                    let (sigma, mu) = (draw.sigma_si * t.per_si, draw.mean_si * t.per_si);
                    if draw.vector {
                        let e2 = sigma * sigma + mu * mu;
                        add(0.5 * e2, t.c);
                        add(0.5 * e2, t.s.unwrap_or([0.0; 2]));
                    } else {
                        mean_m[0] += mu * t.c[0];
                        mean_m[1] += mu * t.c[1];
                        add(sigma * sigma, t.c);
                    }
                }
                Source::Other(k) => {
                    let sigma = self.other.draws[k].1 * t.per_si;
                    add(sigma * sigma, t.c);
                }
            }
        }
        PredictionMoments { mean_m, covariance_m2: cov }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::dispersion::EvaluationRequest;
    use crate::dispersion::linear::build_linear;
    use crate::flight::{Aim, FlightOptions, OtherDispersions, Scenario};
    use crate::quality::{Quality, QualityMix};
    use crate::rocket::Rocket;

    /// The exact moments against 200 000 predictions of the run's own draws, on the reference
    /// rocket at all-LQ with aim, wind and impulse spread (so every kind of term is there). The
    /// tolerance: 4.5 standard errors of a mean (σ/√n) and of a variance (√((κ − 1)/n)·σ², κ ≤ 4.5
    /// for a tilt at a uniform angle), so a right formula fails about once in 10⁵ runs, while a
    /// missing factor ½ or a wrong unit is off by 100 % or more.
    #[test]
    fn the_exact_moments_are_those_of_the_predictions() {
        let rocket = Arc::new(Rocket::reference());
        let scenario = Scenario {
            aim: Aim::RangeM(13_700.0),
            dispersions: OtherDispersions {
                aim_elevation_sd_mrad: 0.5,
                wind_speed_sd_m_s: 1.0,
                impulse_sd_percent: 0.3,
                ..Default::default()
            },
            ..Default::default()
        };
        let mix = QualityMix::uniform(&rocket.characteristics, Quality::Low);
        let request = EvaluationRequest { scenario: scenario.clone(), mix, samples: 1000, seed: 11 };
        let prepared = Prepared::new(rocket.clone(), request, FlightOptions::default()).unwrap();
        let linear = build_linear(rocket, &scenario, &FlightOptions::default(), Default::default()).unwrap();
        let p = LinearPredictor::new(&prepared, &linear.sensitivities);
        assert_eq!(p.terms.len(), linear.sensitivities.len(), "every input has its term");
        let n = 200_000u64;
        let points = p.predict_all(0..n);
        let m = p.moments();
        let nf = n as f64;
        let mean = [0, 1].map(|k| points.iter().map(|x| x[k]).sum::<f64>() / nf);
        let var = [0, 1].map(|k| points.iter().map(|x| (x[k] - mean[k]).powi(2)).sum::<f64>() / (nf - 1.0));
        let cov = points.iter().map(|x| (x[0] - mean[0]) * (x[1] - mean[1])).sum::<f64>() / (nf - 1.0);
        for k in 0..2 {
            let sd = m.covariance_m2[k].sqrt();
            assert!((mean[k] - m.mean_m[k]).abs() < 4.5 * sd / nf.sqrt(), "mean {k}: {} vs {}", mean[k], m.mean_m[k]);
            let rel = (var[k] / m.covariance_m2[k] - 1.0).abs();
            assert!(rel < 4.5 * (3.5f64 / nf).sqrt(), "variance {k}: {} vs {} ({rel})", var[k], m.covariance_m2[k]);
        }
        let scale = (m.covariance_m2[0] * m.covariance_m2[1]).sqrt();
        assert!((cov - m.covariance_m2[2]).abs() < 4.5 * scale * (2.0 / nf).sqrt(), "covariance: {cov} vs {}", m.covariance_m2[2]);
    }
}
