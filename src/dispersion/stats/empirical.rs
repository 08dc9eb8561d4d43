//! Distribution-free estimates from a sample of impacts (flown, or drawn from a surface's model):
//! a quantile with the order-statistic interval, and a share with the Clopper–Pearson interval.
//! The requirement kinds' probable errors, CEP and probabilities are read this way, so that no
//! normal shape is assumed (docs/requirements.md).

use serde::{Deserialize, Serialize};
use statrs::distribution::{Beta, Binomial, ContinuousCDF, DiscreteCDF};

/// A value with its 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    pub value: f64,
    pub ci95: [f64; 2],
}

/// The `p` quantile of `values` (sorted in place) and its distribution-free 95 % interval: the
/// order statistics of ranks l and u with P(l ≤ B < u) ≥ 0.95 for B ~ Binomial(n, p) (the number of
/// values below the true quantile). `None` for an empty sample.
pub fn quantile_estimate(values: &mut [f64], p: f64) -> Option<Estimate> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let at = |k: usize| values[k.min(n - 1)];
    let value = at(((p * n as f64).ceil() as usize).saturating_sub(1));
    let Ok(b) = Binomial::new(p, n as u64) else { return Some(Estimate { value, ci95: [value; 2] }) };
    // 1-based ranks: l the 2.5 % quantile of B, u one past its 97.5 % quantile.
    let lower = b.inverse_cdf(0.025) as usize;
    let upper = (b.inverse_cdf(0.975) as usize + 1).min(n);
    Some(Estimate { value, ci95: [at(lower.saturating_sub(1)), at(upper.saturating_sub(1))] })
}

/// The share k/n and its Clopper–Pearson 95 % interval.
pub fn share_estimate(k: usize, n: usize) -> Estimate {
    if n == 0 {
        return Estimate { value: f64::NAN, ci95: [f64::NAN; 2] };
    }
    let lo = if k == 0 { 0.0 } else { Beta::new(k as f64, (n - k + 1) as f64).map_or(0.0, |b| b.inverse_cdf(0.025)) };
    let hi = if k == n { 1.0 } else { Beta::new((k + 1) as f64, (n - k) as f64).map_or(1.0, |b| b.inverse_cdf(0.975)) };
    Estimate { value: k as f64 / n as f64, ci95: [lo, hi] }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    /// Coverage by simulation: over 2000 samples of 400 normals, the median's interval covers 0,
    /// and the share of |x| ≤ 1 its truth 0.6827, in 93.5–97.5 % of them (the intervals are exact or
    /// conservative: discrete ranks and counts).
    #[test]
    fn the_intervals_cover_their_truth() {
        let mut rng = ChaCha8Rng::seed_from_u64(26);
        let (mut median_covers, mut share_covers) = (0, 0);
        let truth = libm::erf(std::f64::consts::FRAC_1_SQRT_2);
        let runs = 2000;
        for _ in 0..runs {
            let mut x: Vec<f64> = (0..400).map(|_| StandardNormal.sample(&mut rng)).collect();
            let inside = x.iter().filter(|v| v.abs() <= 1.0).count();
            let m = quantile_estimate(&mut x, 0.5).unwrap();
            median_covers += usize::from(m.ci95[0] <= 0.0 && 0.0 <= m.ci95[1]);
            let s = share_estimate(inside, 400);
            share_covers += usize::from(s.ci95[0] <= truth && truth <= s.ci95[1]);
        }
        for (what, c) in [("median", median_covers), ("share", share_covers)] {
            let rate = c as f64 / runs as f64;
            assert!((0.935..=0.975).contains(&rate), "{what}: {rate}");
        }
    }
}
