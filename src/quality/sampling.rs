//! Sampling the four errors with common random numbers (paper eq. (4)–(5)).
//!
//! Sample `i` of seed `s` has its own ChaCha8 stream (seed `s`, stream `i`), so a sample never
//! depends on which thread draws it or on the samples before it: a run is the same at any thread
//! count, and a batch `[a, b)` is that slice of the whole run. Each sample draws, for the steps in
//! [`STEPS`](super::STEPS) order, one standard normal z and one uniform u; a mix turns them into
//! δ = μ + σ·z and φ = 2π·u. Every mix sees the same z and u (common random numbers), so mixes are
//! compared on the same dice; a perfect step still consumes its draws.

use rand::RngExt;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::rocket::{Imperfections, Misalignment};

/// The standard draws of one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StandardDraws {
    pub z: [f64; 4],
    pub u: [f64; 4],
}

/// The draws of sample `sample` of run `seed`.
pub fn draws(seed: u64, sample: u64) -> StandardDraws {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(sample);
    let mut z = [0.0; 4];
    let mut u = [0.0; 4];
    for k in 0..4 {
        z[k] = rng.sample(StandardNormal);
        u[k] = rng.random::<f64>();
    }
    StandardDraws { z, u }
}

/// The errors of one rocket: δ_k = μ_k + σ_k·z_k (eq. (5)), φ_k = 2π·u_k (eq. (4)), radians.
pub fn imperfections(sigmas_rad: &[f64; 4], shifts_rad: &[f64; 4], d: &StandardDraws) -> Imperfections {
    let m = |k: usize| Misalignment { delta_rad: shifts_rad[k] + sigmas_rad[k] * d.z[k], phi_rad: std::f64::consts::TAU * d.u[k] };
    Imperfections { warhead: m(0), warhead_chamber: m(1), propellant: m(2), nozzle: m(3) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_sample_has_its_own_reproducible_stream() {
        assert_eq!(draws(7, 12), draws(7, 12));
        assert_ne!(draws(7, 12), draws(7, 13));
        assert_ne!(draws(7, 12), draws(8, 12));
    }

    #[test]
    fn draws_have_the_right_moments() {
        // 20 000 samples: the mean of z within 4 standard errors (4/√20000 ≈ 0.028) of 0, its variance
        // within 0.04 of 1; u within [0, 1) with mean ½ ± 0.008.
        let n = 20_000;
        let all: Vec<StandardDraws> = (0..n).map(|i| draws(1, i)).collect();
        for k in 0..4 {
            let z: Vec<f64> = all.iter().map(|d| d.z[k]).collect();
            let mean = z.iter().sum::<f64>() / n as f64;
            let var = z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            assert!(mean.abs() < 0.028 && (var - 1.0).abs() < 0.04, "z[{k}]: {mean} {var}");
            let u_mean = all.iter().map(|d| d.u[k]).sum::<f64>() / n as f64;
            assert!((u_mean - 0.5).abs() < 0.008 && all.iter().all(|d| (0.0..1.0).contains(&d.u[k])));
        }
    }

    #[test]
    fn a_normal_delta_at_a_uniform_angle_is_not_normal_in_projection() {
        // The paper's error model (δ normal, φ uniform) gives an error vector δ·(cos φ, sin φ) whose
        // components have excess kurtosis E[z⁴]E[cos⁴φ]/(E[z²]E[cos²φ])² − 3 = 3·(3/8)/(1/4) − 3 = 1.5.
        // An impact dominated by one error inherits it, which is why our cases are not Gaussian.
        let n = 200_000;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let d = draws(11, i);
                d.z[3] * (std::f64::consts::TAU * d.u[3]).cos()
            })
            .collect();
        let m2 = x.iter().map(|v| v * v).sum::<f64>() / n as f64;
        let m4 = x.iter().map(|v| v.powi(4)).sum::<f64>() / n as f64;
        // Standard error of the excess kurtosis here is about 0.03; allow 0.1.
        assert!((m4 / (m2 * m2) - 3.0 - 1.5).abs() < 0.1, "{}", m4 / (m2 * m2) - 3.0);
    }

    #[test]
    fn common_random_numbers_scale_with_sigma() {
        let d = draws(3, 5);
        let a = imperfections(&[0.1, 0.2, 0.3, 0.4], &[0.0; 4], &d);
        let b = imperfections(&[0.2, 0.4, 0.6, 0.8], &[0.0; 4], &d);
        assert!((b.nozzle.delta_rad - 2.0 * a.nozzle.delta_rad).abs() < 1e-15);
        assert_eq!(a.nozzle.phi_rad, b.nozzle.phi_rad);
        let perfect = imperfections(&[0.0; 4], &[0.0; 4], &d);
        assert_eq!(perfect.warhead.delta_rad, 0.0);
    }
}
