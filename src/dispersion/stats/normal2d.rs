//! Probabilities of a normal impact distribution with independent axes: the probability of a disk
//! about the mean, the circular error probable (CEP), the probability of a box about the aim point
//! with the mean off it, and the standard deviation at which one axis reaches a probability. The
//! allocation's requirement kinds are evaluated with these (docs/requirements.md).
//!
//! The disk probability has no closed form for unequal σ; it is the one-dimensional integral
//! P = ∫ φ_σ₁(x)·[2Φ(√(r² − x²)/σ₂) − 1] dx over |x| ≤ r (σ₁ ≤ σ₂), taken in θ with x = r·sin θ, so
//! that the square root's end point is smooth, and cut at 12 σ₁ (the mass beyond is below 1e-32). A
//! 64-point Gauss–Legendre rule then integrates an analytic integrand whose widths are σ₁/r and
//! σ₂/r, not smaller: the error is at rounding level (tests: the circular closed form
//! 1 − exp(−r²/2σ²) to 1e-13, the one-axis limit 2Φ(r/σ) − 1 to 1e-13).

use std::sync::OnceLock;

use statrs::distribution::{ContinuousCDF, Normal};

use crate::math::solve1d::root;

/// Gauss–Legendre nodes per integral.
const NODES: usize = 64;

/// The standard normal's 0.75 quantile: a normal's probable error is this times its σ.
pub const PE_PER_SD: f64 = 0.674_489_750_196_081_7;

/// The circular normal's CEP over its σ, √(2 ln 2).
pub const CEP_PER_SD_CIRCULAR: f64 = 1.177_410_022_515_474_7;

/// Gauss–Legendre nodes and weights on [−1, 1]: each node by Newton's method on the Legendre
/// polynomial P_n from Tricomi's estimate cos(π(i − ¼)/(n + ½)), the weight 2/((1 − x²)P_n′(x)²).
fn gauss_legendre() -> &'static [(f64, f64)] {
    static RULE: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    RULE.get_or_init(|| {
        let n = NODES;
        // (P_n(x), P_n′(x)) by the three-term recurrence.
        let legendre = |x: f64| {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let k = k as f64;
                (p0, p1) = (p1, ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k);
            }
            (p1, n as f64 * (x * p1 - p0) / (x * x - 1.0))
        };
        let mut rule: Vec<(f64, f64)> = (1..=n)
            .map(|i| {
                let mut x = (std::f64::consts::PI * (i as f64 - 0.25) / (n as f64 + 0.5)).cos();
                for _ in 0..100 {
                    let (p, dp) = legendre(x);
                    let step = p / dp;
                    x -= step;
                    if step.abs() < 1e-16 {
                        break;
                    }
                }
                let (_, dp) = legendre(x);
                (x, 2.0 / ((1.0 - x * x) * dp * dp))
            })
            .collect();
        rule.sort_by(|a, b| a.0.total_cmp(&b.0));
        rule
    })
}

/// ∫ f over [a, b] by the rule.
fn integrate(a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    half * gauss_legendre().iter().map(|&(x, w)| w * f(mid + half * x)).sum::<f64>()
}

fn std_normal() -> Normal {
    Normal::standard()
}

/// Φ(x) from libm's erfc (musl's, good to an ulp or two): statrs 0.19's erf is good to 3e-11 only
/// (erf(1/√2) = 0.682689492109886 against 0.682689492137086), which would be the error of every
/// probability here.
fn phi(x: f64) -> f64 {
    0.5 * libm::erfc(-x * std::f64::consts::FRAC_1_SQRT_2)
}

/// The standard normal's quantile.
pub fn normal_quantile(p: f64) -> f64 {
    std_normal().inverse_cdf(p)
}

/// P(|X| ≤ t) for a standard normal X.
fn central(t: f64) -> f64 {
    if t.is_infinite() { 1.0 } else { libm::erf(t * std::f64::consts::FRAC_1_SQRT_2) }
}

/// The probability that a point of N(0, diag(σ₁², σ₂²)) lies within `radius` of the mean.
pub fn disk_probability(radius: f64, sd1: f64, sd2: f64) -> f64 {
    let (s1, s2) = if sd1 <= sd2 { (sd1, sd2) } else { (sd2, sd1) };
    if radius <= 0.0 {
        return 0.0;
    }
    if s2 == 0.0 {
        return 1.0;
    }
    if s1 == 0.0 {
        return central(radius / s2);
    }
    // x = r sin θ, θ ∈ [0, θ_max], the density's mass past 12 σ₁ dropped; symmetric in x.
    let theta_max = (12.0 * s1 / radius).min(1.0).asin();
    let density = |x: f64| (-0.5 * (x / s1).powi(2)).exp() / (s1 * (2.0 * std::f64::consts::PI).sqrt());
    2.0 * integrate(0.0, theta_max, |t| {
        let (sin, cos) = t.sin_cos();
        density(radius * sin) * central(radius * cos / s2) * radius * cos
    })
}

/// The CEP of N(0, diag(σ₁², σ₂²)): the radius of the disk about the mean that holds half the
/// points, to 1e-12 relative. It lies between max(0.6745·max σ, 1.1774·√(σ₁σ₂)) (the disk is inside
/// a strip; of all normals of one determinant, the circular one puts most in a disk) and
/// 1.1774·max σ (both σ raised to the larger: the disk probability only falls).
pub fn cep(sd1: f64, sd2: f64) -> f64 {
    let (lo_sd, hi_sd) = if sd1 <= sd2 { (sd1, sd2) } else { (sd2, sd1) };
    if hi_sd == 0.0 {
        return 0.0;
    }
    if lo_sd == 0.0 {
        return PE_PER_SD * hi_sd;
    }
    let lo = (PE_PER_SD * hi_sd).max(CEP_PER_SD_CIRCULAR * (lo_sd * hi_sd).sqrt());
    let hi = CEP_PER_SD_CIRCULAR * hi_sd;
    if hi - lo <= 1e-14 * hi {
        return hi;
    }
    root(|r| Ok::<_, ()>(disk_probability(r, lo_sd, hi_sd) - 0.5), lo * (1.0 - 1e-12), hi * (1.0 + 1e-12), 1e-13 * hi).unwrap_or(hi)
}

/// The probability of one axis's interval: P(|X| ≤ half) for X ~ N(bias, σ²) (the interval about
/// the aim point, the mean `bias` off it).
pub fn axis_probability(half: f64, bias: f64, sd: f64) -> f64 {
    if sd == 0.0 {
        return if bias.abs() <= half { 1.0 } else { 0.0 };
    }
    // Both tails from their own side, so that a probability near 1 keeps its digits.
    (1.0 - phi((bias - half) / sd) - phi((-half - bias) / sd)).clamp(0.0, 1.0)
}

/// The probability of the box |x| ≤ half[0], |y| ≤ half[1] about the aim point for independent
/// normal axes with means `bias` and standard deviations `sd`.
pub fn box_probability(half: [f64; 2], bias: [f64; 2], sd: [f64; 2]) -> f64 {
    axis_probability(half[0], bias[0], sd[0]) * axis_probability(half[1], bias[1], sd[1])
}

/// The largest σ at which one axis's interval still holds probability `p` ∈ (0, 1): P(|X| ≤ half)
/// falls with σ while the mean is inside the interval (|bias| < half), from 1 to 0, so this is a
/// root in ln σ. 0 when the mean is not inside.
pub fn axis_sd_for(half: f64, bias: f64, p: f64) -> f64 {
    if bias.abs() >= half || p >= 1.0 {
        return 0.0;
    }
    if p <= 0.0 {
        return f64::INFINITY;
    }
    if bias == 0.0 {
        // Closed form: 2Φ(half/σ) − 1 = p.
        return half / normal_quantile(0.5 + 0.5 * p);
    }
    let f = |ln_sd: f64| Ok::<_, ()>(axis_probability(half, bias, ln_sd.exp()) - p);
    let (lo, hi) = ((half * 1e-6).ln(), (half * 1e6).ln());
    root(f, lo, hi, 1e-13).map_or(0.0, f64::exp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_integrates_polynomials_exactly() {
        // Degree 2·64 − 1 is exact; degree 20 to rounding.
        let i = integrate(-1.0, 1.0, |x| x.powi(20));
        assert!((i - 2.0 / 21.0).abs() < 1e-15, "{i}");
        assert!((integrate(0.0, std::f64::consts::PI, f64::sin) - 2.0).abs() < 1e-14);
    }

    #[test]
    fn a_circular_disk_has_its_closed_form() {
        for &(r, s) in &[(1.0f64, 1.0f64), (0.1, 1.0), (3.0, 0.7), (50.0, 10.0), (1.0, 40.0)] {
            let exact = 1.0 - (-0.5 * (r / s) * (r / s)).exp();
            let p = disk_probability(r, s, s);
            assert!((p - exact).abs() < 1e-13, "r {r} σ {s}: {p} vs {exact}");
        }
        assert!((cep(3.0, 3.0) - CEP_PER_SD_CIRCULAR * 3.0).abs() < 1e-11);
    }

    #[test]
    fn a_flat_normal_tends_to_its_one_axis_limit() {
        for &(r, s) in &[(1.0, 1.0), (0.5, 2.0), (4.0, 1.5)] {
            let limit = central(r / s);
            // σ₁ = 1e-9·r: the disk is the strip to O(σ₁²/r²).
            let p = disk_probability(r, 1e-9 * r, s);
            assert!((p - limit).abs() < 1e-13, "{p} vs {limit}");
            assert_eq!(disk_probability(r, 0.0, s), limit);
        }
        assert!((cep(0.0, 2.0) - 2.0 * PE_PER_SD).abs() < 1e-15);
        assert!((cep(1e-7, 2.0) / (2.0 * PE_PER_SD) - 1.0).abs() < 1e-9);
    }

    /// An independent reference: the disk probability by a 4000 × 4000 midpoint grid on the box
    /// ±8σ (error ~1e-6 at these shapes).
    #[test]
    fn an_elongated_disk_agrees_with_a_grid() {
        for &(r, s1, s2) in &[(1.0, 0.5, 1.5), (2.0, 0.3, 3.0), (150.0, 60.0, 110.0)] {
            let n = 4000;
            let (hx, hy) = (16.0 * s1 / n as f64, 16.0 * s2 / n as f64);
            let mut sum = 0.0;
            for i in 0..n {
                let x = -8.0 * s1 + (i as f64 + 0.5) * hx;
                for j in 0..n {
                    let y = -8.0 * s2 + (j as f64 + 0.5) * hy;
                    if x * x + y * y <= r * r {
                        sum += (-0.5 * ((x / s1).powi(2) + (y / s2).powi(2))).exp();
                    }
                }
            }
            let grid = sum * hx * hy / (2.0 * std::f64::consts::PI * s1 * s2);
            let p = disk_probability(r, s1, s2);
            assert!((p - grid).abs() < 2e-4, "r {r} σ ({s1}, {s2}): {p} vs grid {grid}");
        }
    }

    #[test]
    fn the_cep_holds_half_and_sits_between_its_bounds() {
        for &(s1, s2) in &[(1.0, 2.0), (0.2, 5.0), (30.0, 31.0), (100.0, 40.0)] {
            let c = cep(s1, s2);
            assert!((disk_probability(c, s1, s2) - 0.5).abs() < 1e-12, "({s1}, {s2})");
            let (lo, hi) = (f64::min(s1, s2), f64::max(s1, s2));
            assert!(c >= CEP_PER_SD_CIRCULAR * (lo * hi).sqrt() - 1e-12 && c >= PE_PER_SD * hi - 1e-12 && c <= CEP_PER_SD_CIRCULAR * hi);
        }
        // The textbook approximation CEP ≈ 0.615 σ_min + 0.562 σ_max is good to about 1 % in
        // σ_min/σ_max ≥ 0.3 (a check on the exact value, not a definition).
        for ratio in [0.3, 0.5, 0.8, 1.0] {
            let approx = 0.615 * ratio + 0.562;
            assert!((cep(ratio, 1.0) / approx - 1.0).abs() < 0.012, "ratio {ratio}: {} vs {approx}", cep(ratio, 1.0));
        }
    }

    #[test]
    fn a_box_axis_falls_with_sigma_and_inverts() {
        for &(half, bias) in &[(100.0, 0.0), (100.0, 30.0), (50.0, -45.0)] {
            let mut last = 1.0;
            for k in 1..60 {
                let p = axis_probability(half, bias, k as f64 * 5.0);
                // Strictly once it leaves 1 in the last digit.
                assert!(p <= last && (p < last || p > 1.0 - 1e-15), "not falling at σ {}", k * 5);
                last = p;
            }
            for p in [0.5, 0.9, 0.99] {
                let sd = axis_sd_for(half, bias, p);
                assert!((axis_probability(half, bias, sd) - p).abs() < 1e-10, "half {half} bias {bias} p {p}");
            }
        }
        assert_eq!(axis_sd_for(10.0, 12.0, 0.9), 0.0);
        assert!((box_probability([1.0, 2.0], [0.0, 0.0], [1.0, 1.0]) - central(1.0) * central(2.0)).abs() < 1e-15);
    }
}
