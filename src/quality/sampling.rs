//! Sampling the errors with common random numbers (paper eq. (4)–(5)), one stream per sample and
//! characteristic.
//!
//! The key of characteristic `name` in run `seed` is SHA-256("tolplan draws 1", seed, name); sample
//! `i` draws from ChaCha8 with that key on stream `i`. So a draw depends only on (seed, name, sample):
//! the same at any thread count, a batch `[a, b)` is that slice of the whole run, and adding or
//! removing a characteristic leaves every other's draws as they were. Each draw is one standard
//! normal z and one uniform u; a mix turns them into δ = μ + σ·z and φ = 2π·u (a vector kind) or
//! x = μ + σ·z (a scalar kind). Every mix sees the same z and u (common random numbers), so mixes and
//! designs are compared on the same dice.

use rand::RngExt;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::StandardNormal;
use sha2::{Digest, Sha256};

/// The key of one characteristic's draws in one run.
pub type DrawKey = [u8; 32];

/// The draws of one sample for one characteristic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StandardDraws {
    pub z: f64,
    pub u: f64,
}

/// The key of `name`'s draws in run `seed` (computed once per run, not per sample).
pub fn draw_key(seed: u64, name: &str) -> DrawKey {
    let mut h = Sha256::new();
    h.update(b"tolplan draws 1");
    h.update(seed.to_le_bytes());
    h.update(name.as_bytes());
    h.finalize().into()
}

/// The draws of sample `sample` under `key`.
pub fn draws(key: &DrawKey, sample: u64) -> StandardDraws {
    let mut rng = ChaCha8Rng::from_seed(*key);
    rng.set_stream(sample);
    StandardDraws { z: rng.sample(StandardNormal), u: rng.random::<f64>() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_sample_and_name_has_its_own_reproducible_stream() {
        let k = draw_key(7, "nozzle");
        assert_eq!(draws(&k, 12), draws(&k, 12));
        assert_ne!(draws(&k, 12), draws(&k, 13));
        assert_ne!(draws(&draw_key(8, "nozzle"), 12), draws(&k, 12));
        assert_ne!(draws(&draw_key(7, "fin_cant"), 12), draws(&k, 12));
        // The key is of (seed, name) alone.
        assert_eq!(draw_key(7, "nozzle"), k);
    }

    #[test]
    fn draws_have_the_right_moments() {
        // 20 000 samples: the mean of z within 4 standard errors (4/√20000 ≈ 0.028) of 0, its variance
        // within 0.04 of 1; u within [0, 1) with mean ½ ± 0.008; two names' z uncorrelated (|r| < 0.028).
        let n = 20_000;
        let (ka, kb) = (draw_key(1, "warhead"), draw_key(1, "nozzle"));
        let a: Vec<StandardDraws> = (0..n).map(|i| draws(&ka, i)).collect();
        let b: Vec<StandardDraws> = (0..n).map(|i| draws(&kb, i)).collect();
        let z: Vec<f64> = a.iter().map(|d| d.z).collect();
        let mean = z.iter().sum::<f64>() / n as f64;
        let var = z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        assert!(mean.abs() < 0.028 && (var - 1.0).abs() < 0.04, "{mean} {var}");
        let u_mean = a.iter().map(|d| d.u).sum::<f64>() / n as f64;
        assert!((u_mean - 0.5).abs() < 0.008 && a.iter().all(|d| (0.0..1.0).contains(&d.u)));
        let r = a.iter().zip(&b).map(|(x, y)| x.z * y.z).sum::<f64>() / n as f64;
        assert!(r.abs() < 0.028, "{r}");
    }

    #[test]
    fn a_normal_delta_at_a_uniform_angle_is_not_normal_in_projection() {
        // The paper's error model (δ normal, φ uniform) gives an error vector δ·(cos φ, sin φ) whose
        // components have excess kurtosis E[z⁴]E[cos⁴φ]/(E[z²]E[cos²φ])² − 3 = 3·(3/8)/(1/4) − 3 = 1.5.
        // An impact dominated by one error inherits it, which is why our cases are not Gaussian.
        let n = 200_000;
        let k = draw_key(11, "nozzle");
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let d = draws(&k, i);
                d.z * (std::f64::consts::TAU * d.u).cos()
            })
            .collect();
        let m2 = x.iter().map(|v| v * v).sum::<f64>() / n as f64;
        let m4 = x.iter().map(|v| v.powi(4)).sum::<f64>() / n as f64;
        // Standard error of the excess kurtosis here is about 0.03; allow 0.1.
        assert!((m4 / (m2 * m2) - 3.0 - 1.5).abs() < 0.1, "{}", m4 / (m2 * m2) - 3.0);
    }
}
