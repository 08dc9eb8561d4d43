//! Dispersion statistics of the impact points (paper §5): location and spread, the 95 % prediction
//! interval of a single impact, the paper's dispersion area and the 95 % ellipse, the share of the
//! rockets inside each, the range–drift correlation with its test, skewness, kurtosis and the
//! Shapiro–Wilk test, and confidence intervals for the standard deviations and the areas.
//!
//! The impacts are not normal (excess kurtosis 0.4–1.3 in the tests' 100 000-rocket runs: a tilt
//! at a uniform roll angle is a heavy-tailed error), so no interval here is normal theory: the standard deviations take
//! Bonett's interval, the paper's area the delta method with the sample's fourth moments
//! ([`intervals`]), and the 95 % ellipse is the empirical one with a bootstrap interval
//! ([`contour`]). Their coverage is measured against 100 000-rocket runs (docs/statistics.md).
//!
//! A coordinate with no spread (every impact equal, as with every error perfect in a scenario
//! without other dispersion) is valid input with a defined answer: its standard deviation and the
//! widths of its intervals are 0; its skewness and excess kurtosis, undefined for a point mass
//! (0/0), are reported as 0, the normal distribution's values, so that nothing non-normal is
//! flagged; it has no Shapiro–Wilk test; and its correlation with the other coordinate is 0 with
//! p = 1, since Pearson's r is undefined when a variance is zero and there is no evidence of any
//! correlation. The areas are then 0.

pub mod contour;
pub mod control;
pub mod empirical;
pub mod impact;
pub mod intervals;
pub mod normal2d;

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal, StudentsT};

pub use contour::Ellipse95;
use intervals::PairMoments;

/// The version of the statistics that made a result, in every result and cache key beside the
/// model version: a change to an interval or a contour (not to the impacts) is a new one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum StatisticsVersion {
    /// Normal theory (χ² intervals, the ellipse at χ²₂(0.95)): results stored before there was a
    /// version read as this one.
    #[default]
    #[serde(rename = "tolplan-stats-1")]
    V1,
    /// The sample's fourth moments, the empirical 95 % ellipse and the shares inside the contours.
    #[serde(rename = "tolplan-stats-2")]
    V2,
    /// The 95 % ellipse's area interval from the spacing of the order statistics about its q, with
    /// Student's t (it was a bootstrap's, with the normal quantile, which covered 93.4–95.4 %).
    #[serde(rename = "tolplan-stats-3")]
    V3,
}

/// The statistics this build computes.
pub const STATISTICS_VERSION: StatisticsVersion = StatisticsVersion::V3;

/// Largest sample for which the Shapiro–Wilk test (Royston's approximation) is computed.
pub const SHAPIRO_WILK_MAX_N: usize = 5000;

/// Statistics of one coordinate of the impact points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AxisStats {
    pub mean_m: f64,
    /// Sample standard deviation (n − 1), m.
    pub sd_m: f64,
    /// 95 % confidence interval of the standard deviation (Bonett's, [`intervals::sd_interval`]), m.
    pub sd_ci95_m: [f64; 2],
    /// 95 % prediction interval of a single impact, x̄ ± t(0.975, n−1)·s·√(1 + 1/n), m.
    pub pi95_m: [f64; 2],
    /// Adjusted Fisher–Pearson skewness G1.
    pub skewness: f64,
    /// Adjusted excess kurtosis G2.
    pub excess_kurtosis: f64,
    /// Shapiro–Wilk W and p (None above [`SHAPIRO_WILK_MAX_N`] samples).
    pub shapiro_w: Option<f64>,
    pub shapiro_p: Option<f64>,
}

/// The dispersion of a set of impacts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Dispersion {
    pub n: usize,
    pub range: AxisStats,
    pub drift: AxisStats,
    /// Pearson correlation of range and drift.
    pub correlation: f64,
    /// Two-sided p of the test of zero correlation (t with n − 2 degrees of freedom).
    pub correlation_p: f64,
    /// The paper's dispersion area: the ellipse whose semi-axes are the half-widths of the two
    /// prediction intervals, π/4 · (PI width range) · (PI width drift), m².
    pub area_m2: f64,
    /// 95 % confidence interval of `area_m2` (delta method on ln(s_r s_d) with the sample's fourth
    /// moments, centred for the log's bias, [`intervals::log_area_sd`]).
    pub area_ci95_m2: [f64; 2],
    /// The standard deviation of ln(`area_m2`) that interval is made from (one-sided bounds use it).
    #[serde(default)]
    pub area_log_sd: f64,
    /// The share of this run's impacts inside the paper's ellipse, and its 95 % (bootstrap) interval.
    #[serde(default)]
    pub area_share: f64,
    #[serde(default)]
    pub area_share_ci95: [f64; 2],
    /// The 95 % ellipse: the ellipse of the impacts' covariance shape that holds 95 % of the
    /// rockets, π·q·√det S with q the empirical quantile ([`contour`]), m².
    pub ellipse95_area_m2: f64,
    #[serde(default)]
    pub ellipse95_area_ci95_m2: [f64; 2],
    /// The standard deviation of ln(`ellipse95_area_m2`), and its degrees of freedom: its bounds
    /// take Student's t with these ([`contour::t_quantile`]; 0, the normal quantile, in results
    /// stored before statistics version 3).
    #[serde(default)]
    pub ellipse95_log_sd: f64,
    #[serde(default)]
    pub ellipse95_log_sd_df: f64,
    /// Its squared Mahalanobis radius q (5.99 for normal impacts).
    #[serde(default)]
    pub ellipse95_radius2: f64,
    /// 95 % interval of the share of further rockets inside the 95 % ellipse.
    #[serde(default)]
    pub ellipse95_share_ci95: [f64; 2],
    /// Which statistics made these numbers ([`STATISTICS_VERSION`]; results stored before there was
    /// one read as `tolplan-stats-1`).
    #[serde(default)]
    pub statistics_version: StatisticsVersion,
}

/// Why statistics cannot be computed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StatsError {
    #[error("at least 4 impacts are needed (got {0})")]
    TooFew(usize),
    #[error("range and drift have different lengths ({0} and {1})")]
    Mismatch(usize, usize),
    #[error("an impact is not finite")]
    NonFinite,
}

/// The 0.975 quantile of Student's t with `dof` degrees of freedom. statrs is accurate to 1e-13 up
/// to 10⁴ degrees of freedom and wrong beyond (stack.md); there the normal quantile with the
/// Cornish–Fisher expansion in 1/ν (Abramowitz & Stegun 26.7.5, three terms, error below 1e-12) is used.
pub fn t_975(dof: f64) -> f64 {
    if dof <= 1e4 {
        return StudentsT::new(0.0, 1.0, dof).map(|t| t.inverse_cdf(0.975)).unwrap_or(f64::NAN);
    }
    let z = Normal::standard().inverse_cdf(0.975);
    let (z3, z5, z7) = (z.powi(3), z.powi(5), z.powi(7));
    z + (z3 + z) / (4.0 * dof)
        + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * dof * dof)
        + (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * dof.powi(3))
}

/// The prediction-interval factor t(0.975, n−1)·√(1 + 1/n): 1.9633 at n = 1000 (NaN below two
/// samples, where there is no interval).
pub fn prediction_factor(n: usize) -> f64 {
    t_975(n.saturating_sub(1) as f64) * (1.0 + 1.0 / n as f64).sqrt()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Statistics of one coordinate; `x` has at least four finite values.
fn axis(x: &[f64]) -> AxisStats {
    let n = x.len() as f64;
    let m = mean(x);
    let (m2, m3, m4) = x.iter().fold((0.0, 0.0, 0.0), |(a, b, c), v| {
        let d = v - m;
        (a + d * d, b + d * d * d, c + d * d * d * d)
    });
    // Equal values leave only the mean's rounding in the deviations: no spread (see the module doc).
    if m2 == 0.0 || x.iter().all(|&v| v == x[0]) {
        return AxisStats {
            mean_m: x[0],
            sd_m: 0.0,
            sd_ci95_m: [0.0, 0.0],
            pi95_m: [x[0], x[0]],
            skewness: 0.0,
            excess_kurtosis: 0.0,
            shapiro_w: None,
            shapiro_p: None,
        };
    }
    let var = m2 / (n - 1.0);
    let sd = var.sqrt();
    let (pm2, pm3, pm4) = (m2 / n, m3 / n, m4 / n);
    let g1 = pm3 / pm2.powf(1.5);
    let g2 = pm4 / (pm2 * pm2) - 3.0;
    let sd_ci95_m = intervals::sd_interval(x, m, var, Z_975);
    let half = prediction_factor(x.len()) * sd;
    let sw = if x.len() <= SHAPIRO_WILK_MAX_N { normality::shapiro_wilk(x.iter().copied()).ok() } else { None };
    AxisStats {
        mean_m: m,
        sd_m: sd,
        sd_ci95_m,
        pi95_m: [m - half, m + half],
        skewness: g1 * (n * (n - 1.0)).sqrt() / (n - 2.0),
        excess_kurtosis: ((n + 1.0) * g2 + 6.0) * (n - 1.0) / ((n - 2.0) * (n - 3.0)),
        shapiro_w: sw.as_ref().map(|c| c.statistic),
        shapiro_p: sw.as_ref().map(|c| c.p_value),
    }
}

/// The standard normal's 0.975 quantile.
pub const Z_975: f64 = 1.959_963_984_540_054;

/// The χ²₂ distribution's 0.95 quantile, in closed form −2 ln 0.05 = 5.9915: the radius² of the
/// 95 % ellipse of normal impacts (ours need 6.5–7.5, [`contour`]).
pub fn chi2_2_95() -> f64 {
    -2.0 * 0.05f64.ln()
}

/// Statistics of impacts given as ranges and drifts (m).
///
/// The area's confidence interval: the paper's area is proportional to s_r·s_d, so its interval is
/// area·exp(∓1.96·sd(ln(s_r s_d))) with that standard deviation from the sample's fourth moments
/// ([`intervals::log_area_sd`]).
pub fn dispersion(range_m: &[f64], drift_m: &[f64]) -> Result<Dispersion, StatsError> {
    let n = range_m.len();
    if n != drift_m.len() {
        return Err(StatsError::Mismatch(n, drift_m.len()));
    }
    if n < 4 {
        return Err(StatsError::TooFew(n));
    }
    if !range_m.iter().chain(drift_m).all(|v| v.is_finite()) {
        return Err(StatsError::NonFinite);
    }
    let (r, d) = (axis(range_m), axis(drift_m));
    let (mr, md) = (r.mean_m, d.mean_m);
    let cov = range_m.iter().zip(drift_m).map(|(a, b)| (a - mr) * (b - md)).sum::<f64>() / (n - 1) as f64;
    // No spread on an axis: no correlation, and no evidence of one (see the module doc).
    let (rho, correlation_p) = if r.sd_m > 0.0 && d.sd_m > 0.0 {
        let rho = (cov / (r.sd_m * d.sd_m)).clamp(-1.0, 1.0);
        let t = rho * ((n - 2) as f64 / (1.0 - rho * rho).max(f64::MIN_POSITIVE)).sqrt();
        (rho, StudentsT::new(0.0, 1.0, (n - 2) as f64).map_or(f64::NAN, |dist| 2.0 * (1.0 - dist.cdf(t.abs()))))
    } else {
        (0.0, 1.0)
    };
    let (half_r, half_d) = (0.5 * (r.pi95_m[1] - r.pi95_m[0]), 0.5 * (d.pi95_m[1] - d.pi95_m[0]));
    let area_m2 = std::f64::consts::PI * half_r * half_d;
    let spread = r.sd_m > 0.0 && d.sd_m > 0.0;
    let area_log_sd = if spread { intervals::log_area_sd(&PairMoments::of(range_m, drift_m, mr, md)) } else { 0.0 };
    let e = contour::ellipse95(range_m, drift_m, prediction_factor(n), Z_975);
    Ok(Dispersion {
        n,
        range: r,
        drift: d,
        correlation: rho,
        correlation_p,
        area_m2,
        area_ci95_m2: intervals::log_interval(area_m2, area_log_sd, area_log_sd * area_log_sd, Z_975),
        area_log_sd,
        area_share: e.paper_share,
        area_share_ci95: e.paper_share_ci95,
        ellipse95_area_m2: e.area_m2,
        ellipse95_area_ci95_m2: e.area_ci95_m2,
        ellipse95_log_sd: e.log_sd,
        ellipse95_log_sd_df: e.log_sd_df,
        ellipse95_radius2: e.radius2,
        ellipse95_share_ci95: e.share_ci95,
        statistics_version: STATISTICS_VERSION,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_case_1_area_from_its_intervals() {
        // Table 4, Case 1: PI widths 486.7 m and 282.4 m; π/4 · 486.7 · 282.4 = 107 948 m².
        let area = std::f64::consts::FRAC_PI_4 * (13_944.7 - 13_458.0) * (140.8 + 141.6);
        assert!((area - 107_948.3).abs() < 10.0);
        // The factor at n = 1000.
        assert!((prediction_factor(1000) - 1.9633).abs() < 1e-4);
    }

    #[test]
    fn refuses_too_few_or_bad_samples() {
        assert_eq!(dispersion(&[1.0, 2.0], &[1.0, 2.0]).unwrap_err(), StatsError::TooFew(2));
        assert_eq!(dispersion(&[1.0, 2.0, 3.0, f64::NAN], &[1.0, 2.0, 3.0, 4.0]).unwrap_err(), StatsError::NonFinite);
    }

    #[test]
    fn equal_impacts_have_no_spread_and_no_correlation() {
        for n in [4, 5, 12, 1000] {
            let (range, drift) = (vec![13_700.04; n], vec![15.1; n]);
            let d = dispersion(&range, &drift).unwrap();
            assert_eq!((d.range.mean_m, d.range.sd_m, d.range.pi95_m), (13_700.04, 0.0, [13_700.04; 2]), "n = {n}");
            assert_eq!((d.correlation, d.correlation_p), (0.0, 1.0), "n = {n}");
            assert_eq!((d.area_m2, d.area_ci95_m2, d.ellipse95_area_m2), (0.0, [0.0; 2], 0.0), "n = {n}");
            assert_eq!((d.drift.skewness, d.drift.excess_kurtosis, d.drift.shapiro_p), (0.0, 0.0, None));
            // Every number is finite, so the summary stores and reads back as JSON.
            let back: Dispersion = serde_json::from_str(&serde_json::to_string(&d).unwrap()).unwrap();
            assert_eq!(back, d);
        }
        // One axis constant, the other spread: still no correlation.
        let d = dispersion(&[5.0, 5.0, 5.0, 5.0], &[1.0, 2.0, 4.0, 3.0]).unwrap();
        assert_eq!((d.correlation, d.correlation_p, d.area_m2), (0.0, 1.0, 0.0));
        assert!(d.drift.sd_m > 0.0 && d.drift.shapiro_p.is_some());
    }

    #[test]
    fn four_impacts_are_enough() {
        let d = dispersion(&[1.0, 2.0, 4.0, 3.5], &[0.5, -1.0, 0.25, 2.0]).unwrap();
        assert_eq!(d.n, 4);
        for v in [d.range.sd_m, d.range.skewness, d.range.excess_kurtosis, d.correlation, d.correlation_p, d.area_m2, d.area_ci95_m2[1]] {
            assert!(v.is_finite(), "{d:?}");
        }
        // The bootstrap of a handful of impacts meets resamples with no area: still finite numbers,
        // so the summary stores as JSON (a NaN is written as null and would not read back: a 500
        // on every list that holds it). Four and six impacts of real runs gave NaN before resamples
        // without an area were left out; here 300 random sets of each size from 4 to 11.
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(9);
        for (n, _) in (4..12).flat_map(|n| (0..300).map(move |k| (n, k))) {
            let x: Vec<f64> = (0..n).map(|_| 13_700.0 + 100.0 * rng.random::<f64>()).collect();
            let y: Vec<f64> = (0..n).map(|_| 60.0 * rng.random::<f64>()).collect();
            let d = dispersion(&x, &y).unwrap();
            let all = [d.ellipse95_area_m2, d.ellipse95_log_sd, d.ellipse95_radius2, d.area_share, d.area_log_sd];
            for v in all.iter().chain(&d.ellipse95_area_ci95_m2).chain(&d.ellipse95_share_ci95).chain(&d.area_share_ci95) {
                assert!(v.is_finite(), "n = {n}: {d:?}");
            }
            let back: Dispersion = serde_json::from_str(&serde_json::to_string(&d).unwrap()).unwrap();
            assert_eq!(back, d);
        }
        // A perfect correlation is finite too (t is large, p is 0).
        let d = dispersion(&[1.0, 2.0, 3.0, 4.0], &[2.0, 4.0, 6.0, 8.0]).unwrap();
        assert!((d.correlation - 1.0).abs() < 1e-12 && d.correlation_p < 1e-12, "{d:?}");
    }

    #[test]
    fn the_prediction_factor_has_no_panic_below_two_samples() {
        assert!(prediction_factor(0).is_nan() && prediction_factor(1).is_nan());
    }
}
