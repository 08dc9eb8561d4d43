//! Confidence intervals for the spread of the impacts that hold for the impacts we fly, which are
//! not normal: a tilt of normal size at a uniform roll angle gives a component δ·cos φ with an
//! excess kurtosis of 1.5, and the impacts' is 0.4–1.3 in the four 100 000-rocket runs of the tests. Normal theory (χ² intervals, the delta
//! method with normal fourth moments) is then too narrow by a factor of about √((2 + κ)/2); each
//! interval here takes the sample's own fourth moments instead. Their coverage against 100 000-rocket
//! runs is measured in `tests/numerics_coverage.rs` (see docs/statistics.md).

use statrs::distribution::{Beta, ContinuousCDF};

/// Bonett's (2006) interval for a standard deviation, at the normal quantile `z`:
/// σ² ∈ exp(ln(c·s²) ± z·c·√((γ̂₄ − (n − 3)/n)/(n − 1))), c = n/(n − z), with the kurtosis γ̂₄ =
/// n·Σ(x − m)⁴/(Σ(x − x̄)²)² about a trimmed mean m (trimming 1/(2√(n − 4)) of each tail). Under
/// normality it is close to the χ² interval; with heavy tails it widens as the sample's kurtosis says.
/// `x` has at least four values and a positive `var` (n − 1 divisor).
pub fn sd_interval(x: &[f64], mean: f64, var: f64, z: f64) -> [f64; 2] {
    let n = x.len() as f64;
    let m = trimmed_mean(x).unwrap_or(mean);
    let sum2: f64 = x.iter().map(|v| (v - mean).powi(2)).sum();
    let sum4: f64 = x.iter().map(|v| (v - m).powi(4)).sum();
    let gamma4 = n * sum4 / (sum2 * sum2);
    let c = n / (n - z);
    // γ̂₄ ≥ 1 > (n − 3)/n, so the root is real.
    let se = c * ((gamma4 - (n - 3.0) / n) / (n - 1.0)).sqrt();
    let centre = (c * var).ln();
    [(0.5 * (centre - z * se)).exp(), (0.5 * (centre + z * se)).exp()]
}

/// The mean of `x` with ⌊n·t⌋ values trimmed from each end, t = 1/(2√(n − 4)) (Bonett's choice);
/// none below 9 values, where t would trim a third or more.
fn trimmed_mean(x: &[f64]) -> Option<f64> {
    let n = x.len();
    if n < 9 {
        return None;
    }
    let cut = (n as f64 / (2.0 * ((n - 4) as f64).sqrt())).floor() as usize;
    let mut sorted = x.to_vec();
    sorted.sort_by(f64::total_cmp);
    let kept = &sorted[cut..n - cut];
    Some(kept.iter().sum::<f64>() / kept.len() as f64)
}

/// Moments of a pair of coordinates about their means, for [`log_area_sd`].
#[derive(Debug, Clone, Copy)]
pub struct PairMoments {
    pub n: usize,
    /// The correlation.
    pub rho: f64,
    /// n·Σdx⁴/(Σdx²)², n·Σdy⁴/(Σdy²)², n·Σdx²dy²/(Σdx²·Σdy²).
    pub gamma4_x: f64,
    pub gamma4_y: f64,
    pub gamma22: f64,
}

impl PairMoments {
    /// The moments of `x` and `y` (equal lengths, each with some spread) about `mx` and `my`.
    pub fn of(x: &[f64], y: &[f64], mx: f64, my: f64) -> Self {
        let n = x.len() as f64;
        let (mut s2x, mut s2y, mut sxy, mut s4x, mut s4y, mut s22) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for (a, b) in x.iter().zip(y) {
            let (dx, dy) = (a - mx, b - my);
            let (dx2, dy2) = (dx * dx, dy * dy);
            s2x += dx2;
            s2y += dy2;
            sxy += dx * dy;
            s4x += dx2 * dx2;
            s4y += dy2 * dy2;
            s22 += dx2 * dy2;
        }
        PairMoments {
            n: x.len(),
            rho: (sxy / (s2x * s2y).sqrt()).clamp(-1.0, 1.0),
            gamma4_x: n * s4x / (s2x * s2x),
            gamma4_y: n * s4y / (s2y * s2y),
            gamma22: n * s22 / (s2x * s2y),
        }
    }
}

/// The standard deviation of ln(s_x·s_y), hence of the log of the paper's area π·k²·s_r·s_d, by
/// the delta method with the sample's fourth moments:
///
/// Var(ln s_x² + ln s_y²) ≈ Var(s_x²)/σ_x⁴ + Var(s_y²)/σ_y⁴ + 2·Cov(s_x², s_y²)/(σ_x²σ_y²), with
/// Var(s²)/σ⁴ = (γ₄ − (n − 3)/(n − 1))/n and Cov(s_x², s_y²)/(σ_x²σ_y²) = (γ₂₂ − 1)/n + 2ρ²/(n(n − 1))
/// (the exact moments of sample variances), and ln(s_x s_y) is half of it. For a bivariate normal
/// sample (γ₄ = 3, γ₂₂ = 1 + 2ρ²) this is √((1 + ρ²)/(n − 1)) to O(1/n²), which is
/// [`log_area_sd_normal`]; the impacts' kurtosis and the dependence of range and drift beyond
/// their correlation (uncorrelated is not independent: corr(ln s_r, ln s_d) is 0.07–0.12 over
/// 250-rocket samples of the test runs, where ρ is under 0.02) enter through γ₄ and γ₂₂.
///
/// ln(s_r s_d) is biased low by about half of Var(ln s_r² + ln s_d²)/4 = this sd² (E ln X ≈ ln EX −
/// Var X/(2(EX)²) for each sample variance), so the interval is centred there:
/// area·exp(sd² ± z·sd) ([`log_interval`]). Without the shift the one-sided upper bound covered
/// 93.1–94.4 % and the lower one 94.9–95.9 % at n = 250 and 1000 (docs/statistics.md).
pub fn log_area_sd(m: &PairMoments) -> f64 {
    let n = m.n as f64;
    let own = |g4: f64| (g4 - (n - 3.0) / (n - 1.0)) / n;
    let cross = (m.gamma22 - 1.0) / n + 2.0 * m.rho * m.rho / (n * (n - 1.0));
    let var = own(m.gamma4_x) + own(m.gamma4_y) + 2.0 * cross;
    0.5 * var.max(0.0).sqrt()
}

/// The interval exp(shift ± z·log_sd)·value: a log-normal interval about `value`, centred `shift`
/// above it.
pub fn log_interval(value: f64, log_sd: f64, shift: f64, z: f64) -> [f64; 2] {
    [value * (shift - z * log_sd).exp(), value * (shift + z * log_sd).exp()]
}

/// The normal-theory value of [`log_area_sd`]: √((1 + ρ²)/(n − 1)), for a stored result or a surface
/// that has no fourth moments (made before they were kept).
pub fn log_area_sd_normal(n: usize, rho: f64) -> f64 {
    ((1.0 + rho * rho) / (n.max(2) - 1) as f64).sqrt()
}

/// The central `level` interval of the content of a region bounded by the k-th of n order
/// statistics of a continuous distance: the share of further rockets inside it is Beta(k, n + 1 − k)
/// (distribution-free for a region of fixed shape; here the shape is estimated too, which widens
/// it by a few percent: see docs/statistics.md).
pub fn content_interval(k: usize, n: usize, level: f64) -> [f64; 2] {
    let tail = 0.5 * (1.0 - level);
    match Beta::new(k as f64, (n + 1 - k.min(n)) as f64) {
        Ok(b) => [b.inverse_cdf(tail), b.inverse_cdf(1.0 - tail)],
        Err(_) => [f64::NAN; 2],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_normal_limit_of_the_log_area_sd_is_the_closed_form() {
        // Normal fourth moments: γ₄ = 3, γ₂₂ = 1 + 2ρ².
        for (n, rho) in [(250usize, 0.0), (1000, 0.3), (5000, -0.6)] {
            let m = PairMoments { n, rho, gamma4_x: 3.0, gamma4_y: 3.0, gamma22: 1.0 + 2.0 * rho * rho };
            let (got, want) = (log_area_sd(&m), log_area_sd_normal(n, rho));
            // Equal to O(1/n²): the two differ by the (n − 3)/(n − 1) and 2ρ²/(n(n − 1)) terms.
            assert!((got / want - 1.0).abs() < 3.0 / n as f64, "n {n} ρ {rho}: {got} vs {want}");
        }
    }

    #[test]
    fn heavier_tails_widen_the_area_interval() {
        let normal = PairMoments { n: 1000, rho: 0.0, gamma4_x: 3.0, gamma4_y: 3.0, gamma22: 1.0 };
        // A tilt at a uniform roll angle: kurtosis 4.5 on each axis.
        let tilted = PairMoments { gamma4_x: 4.5, gamma4_y: 4.5, ..normal };
        let ratio = log_area_sd(&tilted) / log_area_sd(&normal);
        // √((3.5 + 3.5)/(2 + 2)) = 1.32.
        assert!((ratio - (7.0f64 / 4.0).sqrt()).abs() < 0.01, "{ratio}");
    }

    #[test]
    fn the_content_interval_is_the_beta_quantiles() {
        // k = 950 of n = 1000: Beta(950, 51), whose quantiles SciPy gives as 0.934610, 0.961795
        // (statrs inverts the CDF numerically; 1e-5 is well inside what either needs).
        let [lo, hi] = content_interval(950, 1000, 0.95);
        assert!((lo - 0.934_610).abs() < 1e-5 && (hi - 0.961_795).abs() < 1e-5, "{lo} {hi}");
    }
}
