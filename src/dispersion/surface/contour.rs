//! The contours of a predicted dispersion: what the surface's own model of the impacts gives for a
//! mix, sampled (no flights).
//!
//! The surface says each input's covariance contribution M_k per unit² of its root-mean-square
//! error. A vector input (a tilt or offset δ ~ N(μ, σ²) at a uniform roll angle φ, paper
//! eq. (4)–(5)) moves the impact by δ·A_k·(cos φ, sin φ) with A_k A_kᵀ = 2M_k (its distribution
//! depends on A_k only through that product, since φ is uniform), so its contribution is not
//! normal; scalar inputs, pair terms and the scenario's other dispersions are normal, and their
//! sum is one normal of covariance G. The predicted covariance is Σ = G + Σ_k (σ_k² + μ_k²)·M_k, the
//! surface's own. Of draws from that model this gives:
//! - the squared Mahalanobis radius q that holds 95 % of them, so the predicted 95 % ellipse is
//!   π·q·√det Σ (normal theory's q, χ²₂(0.95) = 5.99, would leave it 11–20 % small at the q of
//!   6.7–7.5 that the four test mixes of tests/numerics/statistics_coverage.rs give);
//! - the share of them inside the paper's ellipse (semi-axes k·σ_r and k·σ_d).
//!
//! The draws are from fixed streams, so a prediction is a function of the surface and the mix.

use rand::RngExt;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::Surface;
use crate::dispersion::stats::contour::{ELLIPSE_SHARE, mahalanobis2, quantile};
use crate::dispersion::stats::intervals::content_interval;
use crate::dispersion::stats::prediction_factor;
use crate::quality::QualityMix;

/// Draws of the surface's model per prediction: q's standard error is then about 0.7 % (for a
/// distance distributed as χ²₂, √(0.95·0.05/40 000)/(f(q)·q) with f the density at q), and the
/// share of the model's rockets inside the ellipse of that q is uncertain by ±0.21 points (95 %),
/// which [`ModelContours::share_ci95`] carries.
pub const MODEL_DRAWS: u64 = 40_000;
const CHUNK: u64 = 4_000;

/// What the surface's model says of a mix's contours.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModelContours {
    /// q of the 95 % ellipse.
    pub radius2: f64,
    /// The share of the rockets inside the paper's ellipse.
    pub paper_share: f64,
    /// The share of the rockets inside the predicted 95 % ellipse, as uncertain as the prediction is:
    /// two independent errors added in quadrature, each as a 95 % half-width. The area's: the share
    /// were the area at either end of the prediction's interval (q/s and q·s, s = exp(1.96·
    /// [`Surface::log_area_sd`])). The draws': q is a quantile of [`MODEL_DRAWS`] draws, so the share
    /// of the model's rockets inside its ellipse is Beta(k, N + 1 − k), k = 0.95·N
    /// ([`content_interval`]). The second is the whole interval of a linear surface, whose area
    /// error is small (issue 23: without it, the eight-characteristic example's ellipse at 40 000
    /// draws, q 6.74, held 94.77 % of 80 000 flown rockets against [95.00, 95.00] % stated; at
    /// 400 000 draws q is 6.82 against the flights' 6.86).
    pub share_ci95: [f64; 2],
}

/// The symmetric square root of the 2 × 2 positive semidefinite [a, c; c, b] (as [a, b, c]).
fn sqrt_psd([a, b, c]: [f64; 3]) -> [f64; 3] {
    let det = (a * b - c * c).max(0.0);
    let s = det.sqrt();
    let t = (a + b + 2.0 * s).max(0.0).sqrt();
    if t == 0.0 { [0.0; 3] } else { [(a + s) / t, (b + s) / t, c / t] }
}

fn apply([a, b, c]: [f64; 3], u: f64, v: f64) -> (f64, f64) {
    (a * u + c * v, c * u + b * v)
}

impl Surface {
    /// Each characteristic's covariance contribution per unit² as [Var_r, Var_d, Cov].
    fn per_unit2(&self, k: usize) -> [f64; 3] {
        [self.range_m2_per_unit2[k], self.drift_m2_per_unit2[k], self.covariance_m2_per_unit2.get(k).copied().unwrap_or(0.0)]
    }

    /// [`MODEL_DRAWS`] impacts of the surface's model for `mix` about the mean point (see the
    /// module doc), from fixed streams; `None` when the predicted covariance is singular.
    pub fn model_draws(&self, mix: &QualityMix) -> Option<ModelDraws> {
        // The vector inputs: (σ, μ) of δ and A_k; the normal part's covariance G.
        let mut vectors: Vec<(f64, f64, [f64; 3])> = Vec::new();
        let s = super::rms_errors(&self.characteristics, mix);
        let mut g = [self.baseline_range_var_m2, self.baseline_drift_var_m2, self.baseline_covariance_m2];
        for (k, c) in self.characteristics.iter().enumerate() {
            let m = self.per_unit2(k);
            let Some(model) = mix.get(&c.name).and_then(|q| q.error_model(c, "mix").ok()) else { continue };
            if c.kind.is_vector() {
                if s[k] > 0.0 {
                    vectors.push((model.sigma, model.mean - c.nominal(), sqrt_psd(m.map(|x| 2.0 * x))));
                }
            } else {
                for (gi, mi) in g.iter_mut().zip(m) {
                    *gi += mi * s[k] * s[k];
                }
            }
        }
        for p in &self.pairs {
            if let (Some(i), Some(j)) = (self.index(&p.names[0]), self.index(&p.names[1])) {
                g[0] += p.range_m2_per_unit2 * s[i] * s[j];
                g[1] += p.drift_m2_per_unit2 * s[i] * s[j];
            }
        }
        let (vr, vd) = self.variances(&s);
        let sigma = [vr, vd, self.covariance(&s)];
        let det = sigma[0] * sigma[1] - sigma[2] * sigma[2];
        if det.is_nan() || det <= 0.0 {
            return None;
        }
        let root_g = sqrt_psd(g);
        let points: Vec<[f64; 2]> = (0..MODEL_DRAWS / CHUNK)
            .into_par_iter()
            .flat_map_iter(|chunk| {
                let mut rng = ChaCha8Rng::seed_from_u64(0x746f_6c70_6c61_6e4d);
                rng.set_stream(chunk);
                let vectors = &vectors;
                (0..CHUNK).map(move |_| {
                    let (mut x, mut y) = apply(root_g, rng.sample(StandardNormal), rng.sample(StandardNormal));
                    for &(sd, mean, a) in vectors {
                        let z: f64 = rng.sample(StandardNormal);
                        let (sin, cos) = (std::f64::consts::TAU * rng.random::<f64>()).sin_cos();
                        let (dx, dy) = apply(a, cos, sin);
                        let delta = mean + sd * z;
                        x += delta * dx;
                        y += delta * dy;
                    }
                    [x, y]
                })
            })
            .collect();
        Some(ModelDraws { points, sigma })
    }

    /// The contours the surface's model gives `mix` (see the module doc).
    pub fn contours(&self, mix: &QualityMix) -> ModelContours {
        let Some(draws) = self.model_draws(mix) else {
            return ModelContours { radius2: crate::dispersion::stats::chi2_2_95(), paper_share: 1.0, share_ci95: [ELLIPSE_SHARE; 2] };
        };
        let sigma = draws.sigma;
        let det = sigma[0] * sigma[1] - sigma[2] * sigma[2];
        let k = prediction_factor(self.n);
        let (a2, b2) = (k * k * sigma[0], k * k * sigma[1]);
        let inside = draws.points.iter().filter(|[x, y]| x * x / a2 + y * y / b2 <= 1.0).count();
        let mut d2: Vec<f64> = draws.points.iter().map(|&[x, y]| mahalanobis2(sigma, det, x, y)).collect();
        let radius2 = quantile(&mut d2, ELLIPSE_SHARE);
        let share = |r: f64| d2.partition_point(|&x| x <= r) as f64 / d2.len() as f64;
        let spread = (crate::dispersion::stats::Z_975 * self.log_area_sd()).exp();
        let held = share(radius2);
        let [draws_lo, draws_hi] = content_interval((ELLIPSE_SHARE * d2.len() as f64).round() as usize, d2.len(), 0.95);
        let (area_lo, area_hi) = (held - share(radius2 / spread), share(radius2 * spread) - held);
        ModelContours {
            radius2,
            paper_share: inside as f64 / MODEL_DRAWS as f64,
            share_ci95: [
                (held - area_lo.hypot(ELLIPSE_SHARE - draws_lo)).max(0.0),
                (held + area_hi.hypot(draws_hi - ELLIPSE_SHARE)).min(1.0),
            ],
        }
    }
}

/// Impacts of a surface's model, about the mean point, and their covariance as [Var_r, Var_d,
/// Cov] (the surface's prediction, which the draws have in expectation).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDraws {
    pub points: Vec<[f64; 2]>,
    pub sigma: [f64; 3],
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_square_root_squares_back() {
        for m in [[4.0, 9.0, 0.0], [5.0, 2.0, 1.5], [1.0, 4.0, 2.0], [0.0, 0.0, 0.0]] {
            let [a, b, c] = sqrt_psd(m);
            let back = [a * a + c * c, c * c + b * b, a * c + c * b];
            for (x, y) in back.iter().zip(m) {
                assert!((x - y).abs() < 1e-12, "{m:?} -> {back:?}");
            }
        }
    }
}
