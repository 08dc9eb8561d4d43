//! Process-capability figures: the indices Cp, Cpk, Cpu, Cpl (within-subgroup σ), Pp, Ppk (overall
//! σ) and the expected parts per million out of specification, each with a confidence interval.
//!
//! The formulas follow Minitab's "Methods and formulas for Normal Capability Analysis" (the indices,
//! the pooled within σ with c4(d), the χ² interval of Cp and Bissell's interval of Cpk), Bissell
//! (1990, "How reliable is your capability index?", Applied Statistics 39:331–340) and Montgomery,
//! "Introduction to Statistical Quality Control" (the control-chart constants c4, d₂, d₃, D₄).
//! Where we depart from Minitab it is said at the item, with the reason:
//!
//! * the overall σ is the sample standard deviation s without c4, so that (n − 1)s²/σ² ~ χ²(n − 1)
//!   and the Pp interval is exact;
//! * the moving-range within σ gets the degrees of freedom derived from the exact variance of MR̄
//!   ([`moving_range_df`], about 0.605(n − 1)), not Minitab's n − 1, which overstates the precision
//!   (its Cp interval would cover about 87 % instead of 95 % at n = 125);
//! * the Cp interval divides by c4(ν + 1) when σ̂ is an unbiased σ̂ (pooled s_p/c4, MR̄/d₂): then
//!   it is the exact χ² pivot for the pooled σ, and the mean-matched χ² approximation for MR̄/d₂;
//! * the ppm interval is a delta-method interval on the probit scale (`ppm_figure`; with one limit
//!   it is the ppm at the ends of Bissell's interval).
//!
//! Φ is computed with `libm::erfc` (good to an ulp; statrs' own erfc is good to about 3e-11); the
//! quantiles (χ², normal) come from statrs.

use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};
use statrs::function::gamma::ln_gamma;
use thiserror::Error;

/// A confidence interval, in the unit of its figure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Interval {
    pub low: f64,
    pub high: f64,
}

/// A figure and its two-sided confidence interval (at the [`Figures::confidence`] level).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    pub value: f64,
    pub interval: Interval,
}

/// The specification limits, in the unit of the values. At least one is needed; Cp and Pp need both.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Limits {
    pub lsl: Option<f64>,
    pub usl: Option<f64>,
}

/// How the within (short-term) σ was estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WithinMethod {
    /// Pooled standard deviation of the subgroups, s_p/c4(d).
    Pooled,
    /// Average moving range of span 2, MR̄/d₂.
    MovingRange,
    /// RMS magnitude of a half-normal (runout) model, √(Σr²/n); within = overall.
    HalfNormal,
}

/// The capability figures of one characteristic.
///
/// Cp, Cpk, Cpu and Cpl use `sigma_within`; Pp and Ppk use `sigma_overall`. Cp and Pp are given
/// only with both limits; Cpk (Ppk) is the smaller of the Cpu, Cpl (Ppu, Ppl) that the limits
/// allow. `ppm_within` and `ppm_overall` are the expected parts per million outside the limits
/// under the normal model with the mean and the within or overall σ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figures {
    /// Number of values.
    pub n: usize,
    /// The mean of the values (of the magnitudes, for the half-normal model).
    pub mean: f64,
    pub sigma_within: f64,
    pub within_method: WithinMethod,
    /// Degrees of freedom of `sigma_within` (effective, for the moving range).
    pub within_df: f64,
    pub sigma_overall: f64,
    pub overall_df: f64,
    /// The confidence level of every interval, e.g. 0.95.
    pub confidence: f64,
    pub cp: Option<Estimate>,
    pub cpk: Option<Estimate>,
    pub cpu: Option<Estimate>,
    pub cpl: Option<Estimate>,
    pub pp: Option<Estimate>,
    pub ppk: Option<Estimate>,
    pub ppm_within: Estimate,
    pub ppm_overall: Estimate,
}

/// Why no figures could be computed. The data layer checks these first (with row numbers); the
/// statistics return them rather than panic or produce NaN. Indices are 0-based positions.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StatsError {
    #[error("{n} value(s): a capability analysis needs at least 2")]
    TooFewValues { n: usize },
    #[error("all values are equal ({value}): the standard deviation is 0, so no index can be computed")]
    ZeroSpread { value: f64 },
    #[error("every subgroup's values are equal among themselves: the within-subgroup standard deviation is 0, so no index can be computed")]
    ZeroWithinSpread,
    #[error("subgroup {index} has one value while others have more: use subgroups of 2 or more values, or no subgroups")]
    MixedSubgroupSizes { index: usize },
    #[error("subgroup {index} is empty")]
    EmptySubgroup { index: usize },
    #[error("the subgroup sizes add up to {sum}, not to the {n} values")]
    SubgroupSizesMismatch { sum: usize, n: usize },
    #[error("value {index} is not a finite number")]
    NonFinite { index: usize },
    #[error("magnitude {index} is negative ({value})")]
    NegativeMagnitude { index: usize, value: f64 },
    #[error("no specification limit was given")]
    NoLimits,
    #[error("the specification limits are not usable (lsl {lsl:?}, usl {usl:?}): they must be finite, with lsl < usl")]
    InvalidLimits { lsl: Option<f64>, usl: Option<f64> },
    #[error("the confidence level {confidence} is not between 0 and 1")]
    InvalidConfidence { confidence: f64 },
    #[error("the values are too large to compute with (a sum overflowed)")]
    Overflow,
}

/// d₂ for moving ranges of span 2: E|x₂ − x₁| = σ·2/√π for independent normal x (Montgomery,
/// Appendix VI: 1.128).
pub const D2: f64 = std::f64::consts::FRAC_2_SQRT_PI;

/// d₃ for span 2: the standard deviation of |x₂ − x₁|/σ, √(2 − 4/π) ≈ 0.8525 (Montgomery: 0.853).
pub fn d3() -> f64 {
    (2.0 - 4.0 / std::f64::consts::PI).sqrt()
}

/// D₄ for span 2: the MR chart's UCL factor 1 + 3d₃/d₂ ≈ 3.2665 (Montgomery: 3.267). D₃ = 0.
pub fn d4() -> f64 {
    1.0 + 3.0 * d3() / D2
}

/// c4(n) = √(2/(n − 1))·Γ(n/2)/Γ((n − 1)/2), so that E(s) = c4(n)σ for n normal values
/// (Montgomery, Appendix VI). Through ln Γ, for real n > 1 (the moving range's effective ν + 1 is
/// not an integer); NaN for n ≤ 1, where it is not defined.
pub fn c4(n: f64) -> f64 {
    if n.is_nan() || n <= 1.0 {
        return f64::NAN;
    }
    (2.0 / (n - 1.0)).sqrt() * (ln_gamma(n / 2.0) - ln_gamma((n - 1.0) / 2.0)).exp()
}

/// Var(|x₂ − x₁|)/σ² = 2 − 4/π: the variance of one moving range.
pub fn moving_range_variance() -> f64 {
    2.0 - 4.0 / std::f64::consts::PI
}

/// Cov(|x₂ − x₁|, |x₃ − x₂|)/σ² = 2√3/π + 1/3 − 4/π ≈ 0.16275: adjacent moving ranges share x₂.
///
/// D₁ = x₂ − x₁ and D₂ = x₃ − x₂ are normal with variance 2σ² and covariance −σ² (correlation
/// ρ = −½). For a standard bivariate normal E|XY| = (2/π)(√(1 − ρ²) + ρ·arcsin ρ), so
/// E|D₁||D₂| = 2σ²·(2/π)(√3/2 + π/12) = σ²(2√3/π + 1/3), less (E|D|)² = 4σ²/π.
pub fn moving_range_lag1_covariance() -> f64 {
    let pi = std::f64::consts::PI;
    2.0 * 3f64.sqrt() / pi + 1.0 / 3.0 - 4.0 / pi
}

/// Var(MR̄)/σ² for `ranges` = m moving ranges of span 2 of independent normal values (m = n − 1).
///
/// MR̄ = (1/m)Σ MRᵢ; ranges two or more apart share no value and are independent, adjacent ones
/// have the covariance of [`moving_range_lag1_covariance`], so
/// Var(MR̄) = σ²·[m(2 − 4/π) + 2(m − 1)(2√3/π + 1/3 − 4/π)]/m². NaN for m = 0.
pub fn moving_range_mean_variance(ranges: usize) -> f64 {
    if ranges == 0 {
        return f64::NAN;
    }
    let m = ranges as f64;
    (m * moving_range_variance() + 2.0 * (m - 1.0) * moving_range_lag1_covariance()) / (m * m)
}

/// The effective degrees of freedom ν of σ̂ = MR̄/d₂ from `n` individual values (n ≥ 2).
///
/// Derivation: σ̂ is unbiased, with CV(σ̂)² = Var(MR̄)/(d₂σ)² = (π/4)·Var(MR̄)/σ² from
/// [`moving_range_mean_variance`]. The χ² model of a σ estimate, σ̂ ∝ σ√(χ²_ν/ν), has
/// CV² ≈ 1/(2ν); matching the two gives ν = 1/(2·CV(σ̂)²) = 2m²/(π[m(2 − 4/π) + 2(m − 1)c]),
/// m = n − 1, c the lag-1 covariance. For large n, ν ≈ 0.605(n − 1): the moving range uses the
/// data about 60 % as efficiently as s. (Minitab states ν ≈ n − 1 for the average moving range.)
pub fn moving_range_df(n: usize) -> f64 {
    if n < 2 {
        return f64::NAN;
    }
    let cv2 = std::f64::consts::PI / 4.0 * moving_range_mean_variance(n - 1);
    1.0 / (2.0 * cv2)
}

/// Φ(z), the standard normal distribution function, through `libm::erfc` (accurate in both tails).
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

/// ln Φ(z), finite for every finite z: the Mills-ratio series below z = −35 (where Φ underflows
/// soon after), ln(1 − Φ(−z)) above 0.
pub fn ln_normal_cdf(z: f64) -> f64 {
    if z < -35.0 {
        let r = 1.0 / (z * z);
        let series = 1.0 - r * (1.0 - 3.0 * r * (1.0 - 5.0 * r * (1.0 - 7.0 * r)));
        -0.5 * z * z - (-z).ln() - 0.5 * (2.0 * std::f64::consts::PI).ln() + series.ln()
    } else if z > 0.0 {
        (-normal_cdf(-z)).ln_1p()
    } else {
        normal_cdf(z).ln()
    }
}

/// The standard normal quantile Φ⁻¹(p), for 0 < p < 1 (statrs).
fn normal_quantile(p: f64) -> f64 {
    match Normal::new(0.0, 1.0) {
        Ok(d) => d.inverse_cdf(p),
        Err(_) => f64::NAN,
    }
}

/// The χ² quantile χ²_{p,ν} (statrs), for ν > 0 and 0 < p < 1.
fn chi_squared_quantile(p: f64, df: f64) -> f64 {
    match ChiSquared::new(df) {
        Ok(d) => d.inverse_cdf(p),
        Err(_) => f64::NAN,
    }
}

/// A σ estimate and what its interval needs.
#[derive(Debug, Clone, Copy)]
struct SigmaFit {
    sigma: f64,
    /// ν of the χ² model (exact, or effective for the moving range).
    df: f64,
    /// Whether σ̂ is made unbiased (s_p/c4, MR̄/d₂): then σ̂ ≈ σ√(χ²_ν/ν)/c4(ν + 1), else σ̂ ≈ σ√(χ²_ν/ν).
    unbiased: bool,
}

impl SigmaFit {
    /// The factor k with σ̂/σ ≈ k·√(χ²_ν/ν): 1/c4(ν + 1) for an unbiased σ̂, else 1.
    fn pivot_factor(&self) -> f64 {
        if self.unbiased { 1.0 / c4(self.df + 1.0) } else { 1.0 }
    }
}

/// What every interval of one call shares.
#[derive(Debug, Clone, Copy)]
struct Level {
    confidence: f64,
    /// z_{1−α/2}.
    z: f64,
}

impl Level {
    fn new(confidence: f64) -> Result<Level, StatsError> {
        if !(confidence > 0.0 && confidence < 1.0) {
            return Err(StatsError::InvalidConfidence { confidence });
        }
        Ok(Level { confidence, z: normal_quantile(1.0 - (1.0 - confidence) / 2.0) })
    }

    fn alpha(&self) -> f64 {
        1.0 - self.confidence
    }
}

/// A spread index (USL − LSL)/(6σ̂) or the one-sided USL/(3σ̂) of the half-normal model, with the χ²
/// interval (Minitab's Cp interval): the true index is index·σ̂/σ ≈ index·k·√(χ²_ν/ν), so the
/// interval is index·k·√(χ²_{α/2,ν}/ν) to index·k·√(χ²_{1−α/2,ν}/ν), k = [`SigmaFit::pivot_factor`].
/// Exact for s (k = 1), for s_p/c4 (k = 1/c4) and for the half-normal RMS (ν = n); the mean- and
/// variance-matched approximation for MR̄/d₂.
fn spread_index(index: f64, fit: &SigmaFit, level: &Level) -> Estimate {
    let a = level.alpha();
    let k = fit.pivot_factor();
    let low = index * k * (chi_squared_quantile(a / 2.0, fit.df) / fit.df).sqrt();
    let high = index * k * (chi_squared_quantile(1.0 - a / 2.0, fit.df) / fit.df).sqrt();
    Estimate { value: index, interval: Interval { low, high } }
}

/// Bissell's (1990) interval of a one-sided index K = Cpu, Cpl or their minimum Cpk:
/// K ± z_{1−α/2}·√(1/(9n) + K²/(2ν)), the delta method with Var(x̄) = σ²/n and Var(σ̂)/σ² = 1/(2ν)
/// (Minitab's Cpk interval, with ν the degrees of freedom of the σ used).
fn bissell(index: f64, n: usize, df: f64, level: &Level) -> Estimate {
    let se = (1.0 / (9.0 * n as f64) + index * index / (2.0 * df)).sqrt();
    Estimate { value: index, interval: Interval { low: index - level.z * se, high: index + level.z * se } }
}

/// The indices of one σ: (two-sided spread index, upper, lower, minimum).
type IndexSet = (Option<Estimate>, Option<Estimate>, Option<Estimate>, Option<Estimate>);

/// Cp = (USL − LSL)/(6σ), Cpu = (USL − x̄)/(3σ), Cpl = (x̄ − LSL)/(3σ), Cpk = min(Cpu, Cpl) (or
/// the one given); the same formulas with the overall σ give Pp, Ppu, Ppl, Ppk.
fn indices(mean: f64, n: usize, fit: &SigmaFit, limits: &Limits, level: &Level) -> IndexSet {
    let spread = match (limits.lsl, limits.usl) {
        (Some(l), Some(u)) => Some(spread_index((u - l) / (6.0 * fit.sigma), fit, level)),
        _ => None,
    };
    let upper = limits.usl.map(|u| bissell((u - mean) / (3.0 * fit.sigma), n, fit.df, level));
    let lower = limits.lsl.map(|l| bissell((mean - l) / (3.0 * fit.sigma), n, fit.df, level));
    let minimum = match (&upper, &lower) {
        (Some(u), Some(l)) => Some(bissell(u.value.min(l.value), n, fit.df, level)),
        (Some(one), None) | (None, Some(one)) => Some(one.clone()),
        (None, None) => None,
    };
    (spread, upper, lower, minimum)
}

/// The expected ppm outside the limits, 1e6·(Φ((LSL − x̄)/σ̂) + Φ((x̄ − USL)/σ̂)), with its interval.
///
/// Method: the delta method on the probit scale. With a = (LSL − μ)/σ, b = (μ − USL)/σ and
/// P = Φ(a) + Φ(b), ∂P/∂μ = (φ(b) − φ(a))/σ and ∂P/∂σ = −(aφ(a) + bφ(b))/σ, so with Var(x̄) = σ²/n
/// and Var(σ̂) = σ²/(2ν): Var(P̂) ≈ (φ(b) − φ(a))²/n + (aφ(a) + bφ(b))²/(2ν). On g = Φ⁻¹(P),
/// se(ĝ) = √Var(P̂)/φ(g), and the interval is 1e6·Φ(ĝ ± z_{1−α/2}·se(ĝ)). The probit keeps the
/// ends inside (0, 1e6) and makes the distribution nearly symmetric. With one limit g = b, and
/// se(ĝ) = √(1/n + b²/(2ν)) = 3·(Bissell's se), so the interval is exactly the ppm at the two ends
/// of the Cpu (Cpl) interval; with two, the far tail enters through its own derivatives instead
/// of being ignored. The ratios φ(a)/φ(g), φ(b)/φ(g) are taken as exponentials of differences, so
/// a far tail that underflows gives 0, not NaN.
fn ppm_figure(mean: f64, n: usize, fit: &SigmaFit, limits: &Limits, level: &Level) -> Estimate {
    let a = limits.lsl.map(|l| (l - mean) / fit.sigma);
    let b = limits.usl.map(|u| (mean - u) / fit.sigma);
    let p: f64 = a.iter().chain(b.iter()).map(|&t| normal_cdf(t)).sum();
    let g = probit_of_out(p, a, b);
    // φ(t)/φ(g) = exp((g² − t²)/2).
    let ratio = |t: f64| (0.5 * (g * g - t * t)).exp();
    let (ra, rb) = (a.map(ratio).unwrap_or(0.0), b.map(ratio).unwrap_or(0.0));
    let d_mean = rb - ra;
    let d_sigma = a.map_or(0.0, |t| t * ra) + b.map_or(0.0, |t| t * rb);
    let se_g = (d_mean * d_mean / n as f64 + d_sigma * d_sigma / (2.0 * fit.df)).sqrt();
    let value = 1e6 * p;
    // min/max only absorb rounding where P is within an ulp of 0 or 1.
    let low = (1e6 * normal_cdf(g - level.z * se_g)).min(value);
    let high = (1e6 * normal_cdf(g + level.z * se_g)).max(value);
    Estimate { value, interval: Interval { low, high } }
}

/// g = Φ⁻¹(P) for the out-of-specification fraction P = Φ(a) + Φ(b), accurate at both ends: from P
/// itself up to ½, from the in-specification fraction Q = 1 − P above (g = −Φ⁻¹(Q), Q computed
/// without cancellation). Where P or Q underflows (the process more than ~38σ inside or outside),
/// the nearer tail max(a, b) stands for g.
fn probit_of_out(p: f64, a: Option<f64>, b: Option<f64>) -> f64 {
    let nearer = a.unwrap_or(f64::NEG_INFINITY).max(b.unwrap_or(f64::NEG_INFINITY));
    if p <= 0.5 {
        return if p > 0.0 { normal_quantile(p) } else { nearer };
    }
    // In specification: Φ(u) − Φ(l) with l = a = (LSL − μ)/σ and u = −b = (USL − μ)/σ.
    let q = match (a, b) {
        (Some(l), Some(minus_u)) if l >= 0.0 => normal_cdf(-l) - normal_cdf(minus_u),
        (Some(l), Some(minus_u)) => normal_cdf(-minus_u) - normal_cdf(l),
        (Some(l), None) => normal_cdf(-l),
        (None, Some(minus_u)) => normal_cdf(-minus_u),
        (None, None) => 1.0,
    };
    if q > 0.0 { -normal_quantile(q) } else { nearer }
}

/// Checks the limits: at least one, finite, lsl < usl.
fn check_limits(limits: &Limits) -> Result<(), StatsError> {
    let invalid = || StatsError::InvalidLimits { lsl: limits.lsl, usl: limits.usl };
    match (limits.lsl, limits.usl) {
        (None, None) => Err(StatsError::NoLimits),
        (l, u) if l.is_some_and(|v| !v.is_finite()) || u.is_some_and(|v| !v.is_finite()) => Err(invalid()),
        (Some(l), Some(u)) if l >= u => Err(invalid()),
        _ => Ok(()),
    }
}

/// Checks the values: at least 2, all finite, not all equal.
pub(crate) fn check_values(values: &[f64]) -> Result<(), StatsError> {
    if values.len() < 2 {
        return Err(StatsError::TooFewValues { n: values.len() });
    }
    if let Some(index) = values.iter().position(|v| !v.is_finite()) {
        return Err(StatsError::NonFinite { index });
    }
    if values.iter().all(|&v| v == values[0]) {
        return Err(StatsError::ZeroSpread { value: values[0] });
    }
    Ok(())
}

/// Checks magnitudes: at least 2, all finite, none negative, not all 0.
pub(crate) fn check_magnitudes(magnitudes: &[f64]) -> Result<(), StatsError> {
    let n = magnitudes.len();
    if n < 2 {
        return Err(StatsError::TooFewValues { n });
    }
    if let Some(index) = magnitudes.iter().position(|v| !v.is_finite()) {
        return Err(StatsError::NonFinite { index });
    }
    if let Some(index) = magnitudes.iter().position(|&v| v < 0.0) {
        return Err(StatsError::NegativeMagnitude { index, value: magnitudes[index] });
    }
    if magnitudes.iter().all(|&v| v == 0.0) {
        return Err(StatsError::ZeroSpread { value: 0.0 });
    }
    Ok(())
}

/// The mean and the sum of squared deviations Σ(x − x̄)² of `values` (non-empty), shifted by the
/// first value so that equal values give exactly that value and 0.
pub(crate) fn mean_and_squares(values: &[f64]) -> (f64, f64) {
    let shift = values[0];
    let n = values.len() as f64;
    let mean_shifted = values.iter().map(|v| v - shift).sum::<f64>() / n;
    let squares = values.iter().map(|v| (v - shift - mean_shifted).powi(2)).sum();
    (shift + mean_shifted, squares)
}

/// Splits `values` into the subgroups of `sizes`, checking them; `Ok(None)` when there are no
/// subgroups or all are of size 1 (individual values).
pub(crate) fn subgroups<'a>(values: &'a [f64], sizes: Option<&[usize]>) -> Result<Option<Vec<&'a [f64]>>, StatsError> {
    let Some(sizes) = sizes else { return Ok(None) };
    if let Some(index) = sizes.iter().position(|&s| s == 0) {
        return Err(StatsError::EmptySubgroup { index });
    }
    let sum = sizes.iter().try_fold(0usize, |acc, &s| acc.checked_add(s)).unwrap_or(usize::MAX);
    if sum != values.len() {
        return Err(StatsError::SubgroupSizesMismatch { sum, n: values.len() });
    }
    if sizes.iter().all(|&s| s == 1) {
        return Ok(None);
    }
    if let Some(index) = sizes.iter().position(|&s| s == 1) {
        return Err(StatsError::MixedSubgroupSizes { index });
    }
    let mut groups = Vec::with_capacity(sizes.len());
    let mut start = 0;
    for &s in sizes {
        groups.push(&values[start..start + s]);
        start += s;
    }
    Ok(Some(groups))
}

/// The pooled within σ (Minitab's default for subgroups): s_p = √(ΣΣ(x − x̄ᵢ)²/Σ(nᵢ − 1)), divided
/// by c4(d) with d = Σ(nᵢ − 1) + 1 so that it is unbiased; ν = Σ(nᵢ − 1), and
/// ν·s_p²/σ² ~ χ²(ν) exactly for normal data. Subgroups of 2 or more values.
fn pooled_sigma(groups: &[&[f64]]) -> Result<SigmaFit, StatsError> {
    if groups.iter().all(|g| g.iter().all(|&v| v == g[0])) {
        return Err(StatsError::ZeroWithinSpread);
    }
    let squares: f64 = groups.iter().map(|g| mean_and_squares(g).1).sum();
    let df = groups.iter().map(|g| (g.len() - 1) as f64).sum::<f64>();
    let sp = (squares / df).sqrt();
    Ok(SigmaFit { sigma: sp / c4(df + 1.0), df, unbiased: true })
}

/// The mean moving range of span 2, MR̄ = Σ|xᵢ₊₁ − xᵢ|/(n − 1), of n ≥ 2 values.
pub fn mean_moving_range(values: &[f64]) -> f64 {
    let ranges = values.windows(2).map(|w| (w[1] - w[0]).abs());
    ranges.sum::<f64>() / (values.len().saturating_sub(1)).max(1) as f64
}

/// The moving-range within σ for individual values: MR̄/d₂ (unbiased), with the effective ν of
/// [`moving_range_df`]. The values are not all equal, so MR̄ > 0.
fn moving_range_sigma(values: &[f64]) -> SigmaFit {
    SigmaFit { sigma: mean_moving_range(values) / D2, df: moving_range_df(values.len()), unbiased: true }
}

/// Every number of `f` is finite (else a sum overflowed).
fn all_finite(f: &Figures) -> bool {
    let est = |e: &Estimate| e.value.is_finite() && e.interval.low.is_finite() && e.interval.high.is_finite();
    let opt = |e: &Option<Estimate>| e.as_ref().is_none_or(est);
    f.mean.is_finite()
        && f.sigma_within.is_finite()
        && f.sigma_overall.is_finite()
        && [&f.cp, &f.cpk, &f.cpu, &f.cpl, &f.pp, &f.ppk].into_iter().all(opt)
        && est(&f.ppm_within)
        && est(&f.ppm_overall)
}

/// The capability figures of normal values, in production order.
///
/// * `subgroup_sizes`: consecutive subgroups whose sizes add up to n; `None`, or all sizes 1,
///   means individual values. Subgroups of 1 mixed with larger ones are an error.
/// * mean x̄ = Σx/n; overall σ = s = √(Σ(x − x̄)²/(n − 1)) with ν = n − 1, no c4 (so that the Pp
///   interval is the exact χ² pivot; E(s) = c4(n)σ, so s runs low by 1 % at n = 25);
/// * within σ: pooled s_p/c4(d) with subgroups, MR̄/d₂ without ([`WithinMethod`]);
/// * indices: Cp = (USL − LSL)/(6σ_w), Cpu = (USL − x̄)/(3σ_w), Cpl = (x̄ − LSL)/(3σ_w),
///   Cpk = min(Cpu, Cpl); Pp, Ppk the same with σ_overall;
/// * intervals: Cp and Pp by the χ² pivot index·k·√(χ²_{α/2,ν}/ν) to index·k·√(χ²_{1−α/2,ν}/ν)
///   (k = 1/c4(ν + 1) for the unbiased within σ's, 1 for s: exact for pooled and overall, the
///   mean- and variance-matched approximation for the moving range); Cpk, Cpu, Cpl, Ppk by Bissell's
///   K ± z_{1−α/2}·√(1/(9n) + K²/(2ν)) with the ν of the σ used;
/// * ppm within and overall, 1e6·(Φ((LSL − x̄)/σ) + Φ((x̄ − USL)/σ)), with the probit-scale
///   delta-method interval (see `ppm_figure` in the source), which is the ppm at the ends of
///   Bissell's interval when there is one limit.
///
/// `confidence` is the two-sided level of every interval, e.g. 0.95.
pub fn normal_figures(values: &[f64], subgroup_sizes: Option<&[usize]>, limits: Limits, confidence: f64) -> Result<Figures, StatsError> {
    check_values(values)?;
    check_limits(&limits)?;
    let level = Level::new(confidence)?;
    let groups = subgroups(values, subgroup_sizes)?;
    let n = values.len();
    let (mean, squares) = mean_and_squares(values);
    let overall = SigmaFit { sigma: (squares / (n - 1) as f64).sqrt(), df: (n - 1) as f64, unbiased: false };
    let (within, within_method) = match &groups {
        Some(g) => (pooled_sigma(g)?, WithinMethod::Pooled),
        None => (moving_range_sigma(values), WithinMethod::MovingRange),
    };
    if !(mean.is_finite() && overall.sigma.is_finite() && within.sigma.is_finite()) {
        return Err(StatsError::Overflow);
    }
    if !(overall.sigma > 0.0 && within.sigma > 0.0) {
        // Values too close to each other for f64 (the all-equal case is caught above).
        return Err(StatsError::ZeroSpread { value: mean });
    }
    let (cp, cpu, cpl, cpk) = indices(mean, n, &within, &limits, &level);
    let (pp, _, _, ppk) = indices(mean, n, &overall, &limits, &level);
    let figures = Figures {
        n,
        mean,
        sigma_within: within.sigma,
        within_method,
        within_df: within.df,
        sigma_overall: overall.sigma,
        overall_df: overall.df,
        confidence,
        cp,
        cpk,
        cpu,
        cpl,
        pp,
        ppk,
        ppm_within: ppm_figure(mean, n, &within, &limits, &level),
        ppm_overall: ppm_figure(mean, n, &overall, &limits, &level),
    };
    if all_finite(&figures) { Ok(figures) } else { Err(StatsError::Overflow) }
}

/// The capability figures of tilts recorded as magnitudes r = |δ| (runout) against an upper
/// limit `usl` on the magnitude.
///
/// Model: the signed tilt δ ~ N(0, σ²), pointing in a uniformly random direction, so r is
/// half-normal with scale σ. σ̂ = √(Σr²/n) is the maximum-likelihood estimate and
/// nσ̂²/σ² ~ χ²(n) exactly, so the intervals of σ, of the index and of the ppm are exact χ²
/// intervals with ν = n.
///
/// Mapping onto [`Figures`]: Cpu = USL/(3σ̂) is the index of the signed model (centred at 0)
/// against its limit — equivalently the Cp of δ against ±USL — so the expected ppm above USL is
/// 1e6·P(|δ| > USL) = 1e6·2Φ(−3·Cpu) = 1e6·2Φ(−USL/σ̂), and its interval is that function at the
/// ends of the σ interval (monotone). Cpk = Ppk = Cpu, there is no Cp, Pp or Cpl; within =
/// overall = σ̂ with ν = n ([`WithinMethod::HalfNormal`]); `mean` is the mean magnitude Σr/n
/// (for display: E r = σ√(2/π)).
pub fn half_normal_figures(magnitudes: &[f64], usl: f64, confidence: f64) -> Result<Figures, StatsError> {
    check_magnitudes(magnitudes)?;
    let n = magnitudes.len();
    if !(usl.is_finite() && usl > 0.0) {
        return Err(StatsError::InvalidLimits { lsl: None, usl: Some(usl) });
    }
    let level = Level::new(confidence)?;
    let fit = half_normal_sigma(magnitudes);
    if !(fit.sigma.is_finite() && fit.sigma > 0.0) {
        return Err(StatsError::Overflow);
    }
    let cpu = spread_index(usl / (3.0 * fit.sigma), &fit, &level);
    // ppm(σ) = 2e6·Φ(−USL/σ) rises with σ; the σ interval is σ̂/(k√(χ²/ν)) at the index's ends.
    let ppm_at = |index: f64| 2e6 * normal_cdf(-3.0 * index);
    let ppm = Estimate { value: ppm_at(cpu.value), interval: Interval { low: ppm_at(cpu.interval.high), high: ppm_at(cpu.interval.low) } };
    let mean = magnitudes.iter().sum::<f64>() / n as f64;
    let figures = Figures {
        n,
        mean,
        sigma_within: fit.sigma,
        within_method: WithinMethod::HalfNormal,
        within_df: fit.df,
        sigma_overall: fit.sigma,
        overall_df: fit.df,
        confidence,
        cp: None,
        cpk: Some(cpu.clone()),
        cpu: Some(cpu.clone()),
        cpl: None,
        pp: None,
        ppk: Some(cpu),
        ppm_within: ppm.clone(),
        ppm_overall: ppm,
    };
    if all_finite(&figures) { Ok(figures) } else { Err(StatsError::Overflow) }
}

/// The half-normal scale MLE σ̂ = √(Σr²/n), ν = n (nσ̂²/σ² ~ χ²(n)), not unbiased.
fn half_normal_sigma(magnitudes: &[f64]) -> SigmaFit {
    let n = magnitudes.len() as f64;
    // Scaled by the largest magnitude so that squaring does not overflow.
    let top = magnitudes.iter().fold(0.0f64, |m, &v| m.max(v));
    let mean_square = magnitudes.iter().map(|r| (r / top).powi(2)).sum::<f64>() / n;
    SigmaFit { sigma: top * mean_square.sqrt(), df: n, unbiased: false }
}

/// The half-normal scale σ̂ = √(Σr²/n) of magnitudes (non-empty, finite, ≥ 0), for the checks.
pub fn half_normal_scale(magnitudes: &[f64]) -> f64 {
    half_normal_sigma(magnitudes).sigma
}

/// The pooled within σ̂ = s_p/c4(d) of subgroups of 2 or more values (for the X̄–S chart).
pub fn pooled_within_sigma(values: &[f64], subgroup_sizes: &[usize]) -> Result<f64, StatsError> {
    match subgroups(values, Some(subgroup_sizes))? {
        Some(groups) => Ok(pooled_sigma(&groups)?.sigma),
        None => Err(StatsError::MixedSubgroupSizes { index: 0 }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;
    use rand::SeedableRng;
    use rand::rngs::ChaCha8Rng;
    use rand_distr::StandardNormal;

    const BOTH: Limits = Limits { lsl: Some(-3.0), usl: Some(5.0) };

    #[test]
    fn control_chart_constants_match_the_tables() {
        // Montgomery, Appendix VI, to its printed digits (the table rounds, so half a unit of the
        // last digit), and in closed form where one exists.
        assert!((D2 - 1.128).abs() < 5e-4 && (D2 - 2.0 / std::f64::consts::PI.sqrt()).abs() < 1e-15);
        assert!((d3() - 0.853).abs() < 5e-4);
        assert!((d4() - 3.267).abs() < 5e-4);
        for (n, want) in [(2.0, 0.7979), (3.0, 0.8862), (5.0, 0.9400), (10.0, 0.9727), (25.0, 0.9896)] {
            assert!((c4(n) - want).abs() < 5e-5, "c4({n}) = {}", c4(n));
        }
        // Exact: c4(2) = √(2/π), c4(3) = √π/2; for large n, 1 − 1/(4n) − 7/(32n²) to O(n⁻³).
        assert!((c4(2.0) - (2.0 / std::f64::consts::PI).sqrt()).abs() < 1e-14);
        assert!((c4(3.0) - std::f64::consts::PI.sqrt() / 2.0).abs() < 1e-14);
        let n = 1000.0;
        assert!((c4(n) - (1.0 - 1.0 / (4.0 * n) - 7.0 / (32.0 * n * n))).abs() < 1e-9);
        assert!(c4(1.0).is_nan() && c4(0.5).is_nan());
    }

    #[test]
    fn moving_range_variance_matches_a_simulation() {
        // 200 000 samples of n = 10 standard normals (m = 9 ranges). The sample variance of MR̄ has a
        // relative standard error of about √(2/200 000) ≈ 0.3 % (MR̄ is nearly normal), so 1.5 % is
        // 5 standard errors; ignoring the covariance would be 28 % too low, and the lag-1
        // covariance itself (0.1627) is checked to 0.005 (its standard error is about 0.0017).
        let (samples, n) = (200_000, 10);
        let mut rng = ChaCha8Rng::seed_from_u64(20240611);
        let (mut sum, mut sum2, mut cross) = (0.0, 0.0, 0.0);
        for _ in 0..samples {
            let x: Vec<f64> = (0..n).map(|_| rng.sample(StandardNormal)).collect();
            let mr: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
            let mean = mr.iter().sum::<f64>() / mr.len() as f64;
            sum += mean;
            sum2 += mean * mean;
            cross += (mr[0] - D2) * (mr[1] - D2);
        }
        let s = samples as f64;
        let var = sum2 / s - (sum / s).powi(2);
        let want = moving_range_mean_variance(n - 1);
        assert!((var / want - 1.0).abs() < 0.015, "simulated {var}, derived {want}");
        assert!(((9.0 * moving_range_variance() / 81.0) / var - 1.0).abs() > 0.2);
        assert!((sum / s - D2).abs() < 0.002, "E MR = d2");
        assert!((cross / s - moving_range_lag1_covariance()).abs() < 0.005, "{}", cross / s);
        assert!((moving_range_lag1_covariance() - 0.16275).abs() < 1e-5);
    }

    #[test]
    fn moving_range_df_tends_to_sixty_percent_of_n() {
        // m = 1: ν = 2/(π(2 − 4/π)) = 1/(π − 2); large n: 2/(π(v + 2c)) ≈ 0.605 per range.
        assert!((moving_range_df(2) - 1.0 / (std::f64::consts::PI - 2.0)).abs() < 1e-12);
        let slope = 2.0 / (std::f64::consts::PI * (moving_range_variance() + 2.0 * moving_range_lag1_covariance()));
        assert!((slope - 0.6050).abs() < 1e-3, "{slope}");
        assert!((moving_range_df(10_001) / 10_000.0 - slope).abs() < 1e-4);
        assert!(moving_range_df(1).is_nan());
    }

    #[test]
    fn a_small_example_by_hand() {
        // x = 1, 2, 3, 4, 5, 6 in subgroups (1, 2, 3), (4, 5, 6); LSL 0, USL 8.
        // x̄ = 3.5; s² = 17.5/5 = 3.5; each subgroup SS = 2, s_p² = 4/4 = 1, d = 5,
        // c4(5) = 0.939986, σ_within = 1/0.939986. Moving ranges all 1: MR̄/d₂ = √π/2.
        let x = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let limits = Limits { lsl: Some(0.0), usl: Some(8.0) };
        let f = normal_figures(&x, Some(&[3, 3]), limits.clone(), 0.95).unwrap();
        assert_eq!((f.n, f.within_method, f.within_df, f.overall_df), (6, WithinMethod::Pooled, 4.0, 5.0));
        assert!((f.mean - 3.5).abs() < 1e-15);
        assert!((f.sigma_overall - 3.5f64.sqrt()).abs() < 1e-15);
        let sw = 1.0 / c4(5.0);
        assert!((f.sigma_within - sw).abs() < 1e-15 && (c4(5.0) - 0.939_985_6).abs() < 1e-7);
        let cp = f.cp.as_ref().unwrap();
        assert!((cp.value - 8.0 / (6.0 * sw)).abs() < 1e-14);
        assert!((f.pp.as_ref().unwrap().value - 8.0 / (6.0 * 3.5f64.sqrt())).abs() < 1e-14);
        // Cpu = (8 − 3.5)/(3σ) = 1.5/σ, Cpl = (3.5 − 0)/(3σ): the lower side is nearer, Cpk = Cpl.
        let cpk = f.cpk.as_ref().unwrap();
        assert!((f.cpu.as_ref().unwrap().value - 1.5 / sw).abs() < 1e-14);
        assert!((cpk.value - 3.5 / (3.0 * sw)).abs() < 1e-14 && cpk == f.cpl.as_ref().unwrap());
        // Bissell: ± 1.959964·√(1/54 + Cpk²/8).
        let half = 1.959_963_984_540_054 * (1.0 / 54.0 + cpk.value.powi(2) / 8.0).sqrt();
        assert!((cpk.interval.high - cpk.value - half).abs() < 1e-12);
        assert!((cpk.value - cpk.interval.low - half).abs() < 1e-12);
        // Cp: the exact pivot, 8/(6 s_p)·√(χ²_{0.025,4}/4) with χ²_{0.025,4} = 0.4844186 (tables).
        assert!((cp.interval.low - 8.0 / 6.0 * (0.484_418_6f64 / 4.0).sqrt()).abs() < 1e-6);
        assert!((cp.interval.high - 8.0 / 6.0 * (11.143_287f64 / 4.0).sqrt()).abs() < 1e-6);
        // ppm within: Φ(−3.5/σ) + Φ(−4.5/σ).
        let ppm = 1e6 * (normal_cdf(-3.5 / sw) + normal_cdf(-4.5 / sw));
        assert!((f.ppm_within.value - ppm).abs() < 1e-9 * ppm);
        assert!(f.ppm_within.interval.low < ppm && ppm < f.ppm_within.interval.high);

        let g = normal_figures(&x, None, limits.clone(), 0.95).unwrap();
        assert_eq!(g.within_method, WithinMethod::MovingRange);
        assert!((g.sigma_within - 1.0 / D2).abs() < 1e-15 && (g.within_df - moving_range_df(6)).abs() < 1e-15);
        // All subgroups of size 1 are individual values.
        assert_eq!(normal_figures(&x, Some(&[1; 6]), limits, 0.95).unwrap(), g);
    }

    #[test]
    fn one_limit_gives_one_sided_indices_and_the_ppm_of_bissells_ends() {
        let x = [9.8, 10.1, 10.0, 9.7, 10.4, 10.2, 9.9, 10.0, 10.3, 9.6];
        let f = normal_figures(&x, None, Limits { lsl: None, usl: Some(11.0) }, 0.95).unwrap();
        assert!(f.cp.is_none() && f.pp.is_none() && f.cpl.is_none());
        let (cpu, cpk) = (f.cpu.clone().unwrap(), f.cpk.clone().unwrap());
        assert_eq!(cpu, cpk);
        // With one limit the probit interval of the ppm is the ppm at the ends of Bissell's interval.
        let at = |k: f64| 1e6 * normal_cdf(-3.0 * k);
        assert!((f.ppm_within.interval.low / at(cpu.interval.high) - 1.0).abs() < 1e-9);
        assert!((f.ppm_within.interval.high / at(cpu.interval.low) - 1.0).abs() < 1e-9);
        assert!((f.ppm_within.value / at(cpu.value) - 1.0).abs() < 1e-12);
        let g = normal_figures(&x, None, Limits { lsl: Some(9.0), usl: None }, 0.95).unwrap();
        assert!(g.cpu.is_none() && g.cpl == g.cpk && g.cpl.is_some());
        // Mirrored about a USL of 10.5 (mean 10.5 + 0.5 above it), the out-of-specification
        // fraction is the in-specification fraction of the original: the probit interval is
        // computed from Q = 1 − P there and mirrors to an ulp of 1e6.
        let usl = Limits { lsl: None, usl: Some(10.5) };
        let (f, m) = (normal_figures(&x, None, usl.clone(), 0.95).unwrap(), normal_figures(&x.map(|v| 21.0 - v), None, usl, 0.95).unwrap());
        assert!(m.ppm_within.value > 5e5 && (m.ppm_within.value - (1e6 - f.ppm_within.value)).abs() < 1e-6);
        assert!((m.ppm_within.interval.low - (1e6 - f.ppm_within.interval.high)).abs() < 1e-6, "{m:?} {f:?}");
        assert!((m.ppm_within.interval.high - (1e6 - f.ppm_within.interval.low)).abs() < 1e-6);
    }

    #[test]
    fn far_tails_give_zero_ppm_not_nan() {
        let x = [0.0, 0.001, -0.001, 0.0005, -0.0002];
        let f = normal_figures(&x, None, Limits { lsl: Some(-10.0), usl: Some(10.0) }, 0.95).unwrap();
        assert_eq!(f.ppm_within.value, 0.0);
        assert!(f.ppm_within.interval.low == 0.0 && f.ppm_within.interval.high.is_finite());
        assert!(f.cpk.unwrap().value > 1000.0);
    }

    #[test]
    fn figures_are_finite_from_far_outside_to_far_inside_the_limits() {
        // The same 12 values shifted so that Cpk runs from about −40 to 60, two limits, one limit,
        // individuals and subgroups of 3: every number finite, ppm in [0, 1e6], intervals ordered.
        let base = [0.3, -0.1, 0.4, -0.5, 0.2, 0.0, -0.3, 0.1, 0.5, -0.2, -0.4, 0.05];
        for step in -40..=60 {
            let shift = -10.0 + 0.2 * f64::from(step);
            let x: Vec<f64> = base.iter().map(|v| v + shift).collect();
            for limits in [BOTH, Limits { lsl: None, usl: Some(5.0) }, Limits { lsl: Some(-3.0), usl: None }] {
                for sizes in [None, Some(&[3usize; 4][..])] {
                    let f = normal_figures(&x, sizes, limits.clone(), 0.95).unwrap();
                    assert!(all_finite(&f), "{shift} {f:?}");
                    for e in [&f.ppm_within, &f.ppm_overall] {
                        assert!((0.0..=1e6).contains(&e.value), "{shift} {e:?}");
                        assert!(e.interval.low <= e.value && e.value <= e.interval.high, "{shift} {e:?}");
                    }
                    let cpk = f.cpk.unwrap();
                    assert!(cpk.interval.low <= cpk.value && cpk.value <= cpk.interval.high);
                }
            }
        }
    }

    #[test]
    fn figures_serialize_with_snake_case_names() {
        let f = normal_figures(&[1.0, 2.0, 4.0, 3.0], None, BOTH, 0.9).unwrap();
        let json = serde_json::to_value(&f).unwrap();
        assert_eq!(json["within_method"], "moving_range");
        assert_eq!(json["confidence"], 0.9);
        assert!(json["cp"]["interval"]["low"].is_f64() && json["n"] == 4);
        let h = serde_json::to_value(half_normal_figures(&[1.0, 2.0], 9.0, 0.95).unwrap()).unwrap();
        assert_eq!(h["within_method"], "half_normal");
        assert!(h["cp"].is_null() && h["cpu"]["value"].is_f64());
    }

    #[test]
    fn every_error_is_returned_not_panicked() {
        let x = [1.0, 2.0, 3.0, 4.0];
        let lim = || BOTH;
        let err = |r: Result<Figures, StatsError>| r.unwrap_err();
        assert_eq!(err(normal_figures(&[1.0], None, lim(), 0.95)), StatsError::TooFewValues { n: 1 });
        assert_eq!(err(normal_figures(&[], None, lim(), 0.95)), StatsError::TooFewValues { n: 0 });
        assert_eq!(err(normal_figures(&[0.1; 7], None, lim(), 0.95)), StatsError::ZeroSpread { value: 0.1 });
        let msg = StatsError::ZeroSpread { value: 0.1 }.to_string();
        assert!(msg.contains("all values are equal") && msg.contains("standard deviation is 0"), "{msg}");
        assert_eq!(err(normal_figures(&[1.0, 1.0, 2.0, 2.0], Some(&[2, 2]), lim(), 0.95)), StatsError::ZeroWithinSpread);
        assert_eq!(err(normal_figures(&x, Some(&[1, 3]), lim(), 0.95)), StatsError::MixedSubgroupSizes { index: 0 });
        assert_eq!(err(normal_figures(&x, Some(&[2, 0, 2]), lim(), 0.95)), StatsError::EmptySubgroup { index: 1 });
        assert_eq!(err(normal_figures(&x, Some(&[2, 3]), lim(), 0.95)), StatsError::SubgroupSizesMismatch { sum: 5, n: 4 });
        assert_eq!(
            err(normal_figures(&x, Some(&[usize::MAX, 2]), lim(), 0.95)),
            StatsError::SubgroupSizesMismatch { sum: usize::MAX, n: 4 }
        );
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(err(normal_figures(&[1.0, 2.0, bad], None, lim(), 0.95)), StatsError::NonFinite { index: 2 });
            assert!(matches!(
                err(normal_figures(&x, None, Limits { lsl: Some(bad), usl: Some(5.0) }, 0.95)),
                StatsError::InvalidLimits { .. }
            ));
            assert_eq!(err(half_normal_figures(&[1.0, bad], 3.0, 0.95)), StatsError::NonFinite { index: 1 });
            assert!(matches!(err(normal_figures(&x, None, lim(), bad)), StatsError::InvalidConfidence { .. }));
        }
        assert_eq!(err(normal_figures(&x, None, Limits { lsl: None, usl: None }, 0.95)), StatsError::NoLimits);
        assert!(matches!(err(normal_figures(&x, None, Limits { lsl: Some(5.0), usl: Some(5.0) }, 0.95)), StatsError::InvalidLimits { .. }));
        for c in [0.0, 1.0, -0.5, 95.0] {
            assert_eq!(err(normal_figures(&x, None, lim(), c)), StatsError::InvalidConfidence { confidence: c });
        }
        assert_eq!(err(normal_figures(&[1e308, -1e308, 1e308], None, lim(), 0.95)), StatsError::Overflow);
        assert_eq!(err(half_normal_figures(&[1.0], 3.0, 0.95)), StatsError::TooFewValues { n: 1 });
        assert_eq!(err(half_normal_figures(&[0.0, 0.0], 3.0, 0.95)), StatsError::ZeroSpread { value: 0.0 });
        assert_eq!(err(half_normal_figures(&[1.0, -0.5], 3.0, 0.95)), StatsError::NegativeMagnitude { index: 1, value: -0.5 });
        assert!(matches!(err(half_normal_figures(&[1.0, 0.5], 0.0, 0.95)), StatsError::InvalidLimits { .. }));
        assert!(matches!(err(half_normal_figures(&[1.0, 0.5], 1.0, 1.5)), StatsError::InvalidConfidence { .. }));
    }

    #[test]
    fn half_normal_figures_are_exact_chi_squared() {
        // r = 1, 2, 2: σ̂² = 9/3 = 3; Cpu = USL/(3√3); the interval Cpu·√(χ²_{q,3}/3) with
        // χ²_{0.025,3} = 0.2157953, χ²_{0.975,3} = 9.348404 (tables).
        let f = half_normal_figures(&[1.0, 2.0, 2.0], 6.0, 0.95).unwrap();
        assert_eq!((f.within_method, f.within_df, f.overall_df), (WithinMethod::HalfNormal, 3.0, 3.0));
        assert!((f.sigma_within - 3f64.sqrt()).abs() < 1e-15 && f.sigma_overall == f.sigma_within);
        assert!((f.mean - 5.0 / 3.0).abs() < 1e-15);
        let cpu = f.cpu.clone().unwrap();
        let k = 6.0 / (3.0 * 3f64.sqrt());
        assert!((cpu.value - k).abs() < 1e-15);
        assert!((cpu.interval.low - k * (0.215_795_3f64 / 3.0).sqrt()).abs() < 1e-6);
        assert!((cpu.interval.high - k * (9.348_404f64 / 3.0).sqrt()).abs() < 1e-6);
        assert!(f.cp.is_none() && f.pp.is_none() && f.cpl.is_none() && f.cpk == f.cpu && f.ppk == f.cpu);
        // ppm = 2e6·Φ(−USL/σ̂), the interval in the opposite order of the index's.
        assert!((f.ppm_within.value - 2e6 * normal_cdf(-6.0 / 3f64.sqrt())).abs() < 1e-9);
        assert!((f.ppm_within.interval.high - 2e6 * normal_cdf(-3.0 * cpu.interval.low)).abs() < 1e-9);
        assert_eq!(f.ppm_within, f.ppm_overall);
    }

    #[test]
    fn ln_normal_cdf_is_accurate_in_both_tails() {
        // Against SciPy's log_ndtr / ndtr: ln Φ(−40) = −804.6084420137539, Φ(−10) = 7.61985302416047e-24,
        // ln Φ(8) = −6.220960574271742e-16; and continuous where the series takes over.
        assert!((ln_normal_cdf(-40.0) - (-804.608_442_013_753_9)).abs() < 1e-9, "{}", ln_normal_cdf(-40.0));
        assert!((ln_normal_cdf(-10.0) - 7.619_853_024_160_47e-24f64.ln()).abs() < 1e-12);
        assert!((ln_normal_cdf(-34.999) - ln_normal_cdf(-35.001)).abs() < 0.08);
        assert!((ln_normal_cdf(8.0) + 6.220_960_574_271_742e-16).abs() < 1e-25);
        assert!(ln_normal_cdf(-1e6).is_finite());
    }
}
