//! The dispersion of a lot made by a measured process: the σ and mean a plan takes from the data
//! are estimates, so the area predicted from them is one too. This carries their uncertainty
//! through a dispersion surface to the area, and answers whether the lot meets a target.
//!
//! A measured characteristic k enters the surface through its mean-square error
//! s_k² = σ_k² + m_k² (a tilt or offset, m its mean off the nominal; a scalar's mean moves the mean
//! impact, not the spread, so there s_k² = σ_k²). With σ̂² on ν degrees of freedom
//! (νσ̂²/σ² ~ χ²(ν)) and m̂ ~ N(m, se²), independent for normal data:
//! Var(σ̂²) = 2σ⁴/ν and Var(m̂²) = 4m²se² + 2se⁴.
//! The paper's area is A = π k² √(V_range V_drift), so to first order (the delta method)
//! Var(ln Â) = Σ_k (∂ ln A/∂s_k²)² Var(ŝ_k²), with ∂ ln A/∂s_k² = ½ (∂V_r/∂s_k² / V_r + ∂V_d/∂s_k² / V_d),
//! taken from the surface by a central difference (so pair terms count too). The interval is
//! Â·exp(±z·sd) on the log scale, where A's skew lives. [`bootstrap`] checks it: resamples of the
//! estimates, each through the surface.
//!
//! The surface's own error (a linear surface's model error, a Monte Carlo surface's sampling
//! error) is independent of the parts measured; the combined interval adds the two log variances.

use std::collections::BTreeMap;

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::{ChiSquared, Distribution, StandardNormal};
use serde::Serialize;

use super::report::MeasuredQuality;
use super::stats::Interval;
use crate::dispersion::stats::{Z_975, prediction_factor};
use crate::dispersion::surface::{Surface, rms_errors};
use crate::quality::QualityMix;

/// One measured characteristic's part of the area's uncertainty.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CapabilityTerm {
    pub characteristic: String,
    /// Parts measured.
    pub n: usize,
    /// Its share of Var(ln Â) from the capability estimates (the shares add to 1).
    pub share: f64,
}

/// How many more parts of one characteristic would settle whether the lot meets its target.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MoreParts {
    pub characteristic: String,
    /// Parts to measure beyond those measured; none when no number of them would settle it
    /// (the others' uncertainty, or the surface's, is enough to leave it open).
    pub parts: Option<usize>,
}

/// Whether the lot meets a target area.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TargetAnswer {
    pub target_area_m2: f64,
    /// P(true area ≤ target | the data): Φ((ln T − ln Â)/sd), with the combined sd.
    pub probability_meets: f64,
    /// Whether the 95 % interval lies on one side of the target.
    pub settled: bool,
    /// When it is not settled: the measured characteristic whose uncertainty counts most, and
    /// about how many more of its parts would settle it (the estimates held where they are).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub more_parts: Option<MoreParts>,
}

/// The predicted area of a mix with measured characteristics, with its intervals.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AreaUncertainty {
    /// The paper's area, m².
    pub area_m2: f64,
    /// The 95 % interval the prediction has without the measurements' uncertainty (the surface's).
    pub surface_interval: Interval,
    /// The 95 % interval from the capability estimates alone.
    pub capability_interval: Interval,
    /// The 95 % interval with both.
    pub interval: Interval,
    pub log_sd_surface: f64,
    pub log_sd_capability: f64,
    /// The measured characteristics, largest share of the uncertainty first.
    pub terms: Vec<CapabilityTerm>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target: Option<TargetAnswer>,
}

/// The paper's area of the surface at mean-square errors `s2` (in the order of its
/// characteristics), m².
fn area_at(surface: &Surface, s2: &[f64]) -> f64 {
    let s: Vec<f64> = s2.iter().map(|v| v.max(0.0).sqrt()).collect();
    let (vr, vd) = surface.variances(&s);
    let k = prediction_factor(surface.n);
    std::f64::consts::PI * k * k * (vr * vd).max(0.0).sqrt()
}

/// Var(ŝ²) of one measured characteristic (see the module's documentation).
fn s2_variance(q: &MeasuredQuality, offset: f64, vector: bool) -> f64 {
    let sigma2 = q.sigma * q.sigma;
    let v_sigma2 = 2.0 * sigma2 * sigma2 / q.sigma_df;
    if !vector {
        return v_sigma2;
    }
    let se2 = q.mean_se * q.mean_se;
    v_sigma2 + 4.0 * offset * offset * se2 + 2.0 * se2 * se2
}

/// `(index, Var(ŝ²), ∂ ln A/∂s²)` of each measured characteristic the surface knows.
fn gradient(surface: &Surface, s2: &[f64], measured: &BTreeMap<String, MeasuredQuality>) -> Vec<(usize, f64, f64)> {
    let ln_a = |s2: &[f64]| area_at(surface, s2).ln();
    measured
        .iter()
        .filter_map(|(name, q)| {
            let k = surface.index(name)?;
            let c = &surface.characteristics[k];
            let offset = q.mean - c.nominal();
            let var = s2_variance(q, offset, c.kind.is_vector());
            // A central difference in s² with a step of 10⁻⁴ of it: the area is smooth (a square
            // root of quadratics), so the truncation error is ~10⁻⁸ of the slope, and the rounding
            // error ~10⁻¹²: far below what the interval needs.
            let h = 1e-4 * s2[k].max(f64::MIN_POSITIVE);
            let (mut up, mut down) = (s2.to_vec(), s2.to_vec());
            up[k] += h;
            down[k] = (down[k] - h).max(0.0);
            let slope = (ln_a(&up) - ln_a(&down)) / (up[k] - down[k]);
            Some((k, var, slope))
        })
        .collect()
}

/// The area of `mix` on `surface`, its intervals, and (with a target) whether the lot meets it.
/// `measured` gives the characteristics whose quality in `mix` came from measurements.
pub fn propagate(
    surface: &Surface,
    mix: &QualityMix,
    measured: &BTreeMap<String, MeasuredQuality>,
    target_area_m2: Option<f64>,
) -> AreaUncertainty {
    let s: Vec<f64> = rms_errors(&surface.characteristics, mix);
    let s2: Vec<f64> = s.iter().map(|v| v * v).collect();
    let area = area_at(surface, &s2);
    let grad = gradient(surface, &s2, measured);
    let parts: Vec<f64> = grad.iter().map(|(_, var, slope)| slope * slope * var).collect();
    let var_cap: f64 = parts.iter().sum();
    let sd_surface = surface.log_area_sd();
    let sd_cap = var_cap.sqrt();
    let sd = (sd_surface * sd_surface + var_cap).sqrt();
    let interval = |sd: f64| Interval { low: area * (-Z_975 * sd).exp(), high: area * (Z_975 * sd).exp() };
    let mut terms: Vec<CapabilityTerm> = grad
        .iter()
        .zip(&parts)
        .map(|((k, _, _), p)| {
            let name = &surface.characteristics[*k].name;
            CapabilityTerm { characteristic: name.clone(), n: measured[name].n, share: if var_cap > 0.0 { p / var_cap } else { 0.0 } }
        })
        .collect();
    terms.sort_by(|a, b| b.share.total_cmp(&a.share));
    let target = target_area_m2.map(|t| {
        let gap = t.ln() - area.ln();
        let probability_meets = if sd > 0.0 {
            super::stats::normal_cdf(gap / sd)
        } else if gap >= 0.0 {
            1.0
        } else {
            0.0
        };
        let settled = gap.abs() >= Z_975 * sd;
        let more_parts = (!settled).then(|| terms.first()).flatten().map(|widest| {
            let i = grad.iter().position(|(k, _, _)| surface.characteristics[*k].name == widest.characteristic).unwrap_or(0);
            let others = sd * sd - parts[i];
            // The term shrinks as 1/ν, ν ≈ n for a large set: the n' with
            // others + parts[i]·n/n' = (gap/z)², if the others leave room.
            let room = (gap / Z_975).powi(2) - others;
            let n = widest.n as f64;
            let parts_needed = (room > 0.0 && parts[i] > 0.0).then(|| (parts[i] * n / room - n).ceil().max(1.0) as usize);
            MoreParts { characteristic: widest.characteristic.clone(), parts: parts_needed }
        });
        TargetAnswer { target_area_m2: t, probability_meets, settled, more_parts }
    });
    AreaUncertainty {
        area_m2: area,
        surface_interval: interval(sd_surface),
        capability_interval: interval(sd_cap),
        interval: interval(sd),
        log_sd_surface: sd_surface,
        log_sd_capability: sd_cap,
        terms,
        target,
    }
}

/// The percentile interval (2.5 % and 97.5 %) of the area over `resamples` parametric resamples of
/// the capability estimates, each through the surface: σ*² = σ̂²·χ²(ν)/ν and m* = m̂ + se·Z, with
/// the other characteristics as `mix` gives them. Seeded; the capability part only (no surface
/// error), to compare with [`AreaUncertainty::capability_interval`].
pub fn bootstrap(
    surface: &Surface,
    mix: &QualityMix,
    measured: &BTreeMap<String, MeasuredQuality>,
    resamples: usize,
    seed: u64,
) -> Interval {
    let s: Vec<f64> = rms_errors(&surface.characteristics, mix);
    let s2: Vec<f64> = s.iter().map(|v| v * v).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let chosen: Vec<(usize, MeasuredQuality, Option<ChiSquared<f64>>)> =
        measured.iter().filter_map(|(name, q)| Some((surface.index(name)?, *q, ChiSquared::new(q.sigma_df).ok()))).collect();
    let mut areas: Vec<f64> = (0..resamples)
        .map(|_| {
            let mut s2 = s2.clone();
            for (k, q, chi2) in &chosen {
                let c = &surface.characteristics[*k];
                let ratio = chi2.map_or(1.0, |d| d.sample(&mut rng) / q.sigma_df);
                let sigma2 = q.sigma * q.sigma * ratio;
                let z: f64 = StandardNormal.sample(&mut rng);
                let offset = q.mean - c.nominal() + q.mean_se * z;
                s2[*k] = if c.kind.is_vector() { sigma2 + offset * offset } else { sigma2 };
            }
            area_at(surface, &s2)
        })
        .collect();
    areas.sort_by(f64::total_cmp);
    let at = |p: f64| areas[((p * resamples as f64).floor() as usize).min(resamples - 1)];
    Interval { low: at(0.025), high: at(0.975) }
}
