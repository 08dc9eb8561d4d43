//! The capability report of a measurement set: per characteristic, the figures with their
//! intervals, the control charts, the checks in words, and the measured quality a plan takes.
//!
//! Which limits the figures use: a signed series (and so a tilt measured in one plane) is judged
//! against the characteristic's two limits; a magnitude (or the size of two components) against
//! the one-sided upper limit of its size, the half-width (USL − LSL)/2 of the tilt's limits about
//! its nominal.

use serde::{Deserialize, Serialize};

use super::checks::{self, AndersonDarling, Chart, Check};
use super::data::{Form, MeasurementSet, Series};
use super::stats::{self, Figures, Limits};
use crate::rocket::Characteristic;

/// The confidence of every interval the report states.
pub const CONFIDENCE: f64 = 0.95;

/// The seed of the half-normal goodness-of-fit's parametric bootstrap (any fixed value: the report
/// must read the same every time).
const BOOTSTRAP_SEED: u64 = 27;

/// What a plan takes from a measured characteristic: the process as it made these parts (the
/// overall σ, which includes any drift between them, and the mean), and how sure each is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeasuredQuality {
    /// σ of the made value, in the characteristic's unit (the overall σ; for magnitudes the
    /// half-normal scale).
    pub sigma: f64,
    /// The process mean, in the characteristic's unit (the nominal for magnitudes: a tilt's
    /// direction is random, its signed mean taken as the nominal).
    pub mean: f64,
    /// Cp = (USL − LSL)/(6σ): the quality a mix gives the characteristic.
    pub cp: f64,
    /// The parts measured.
    pub n: usize,
    /// The degrees of freedom of σ²: ν σ̂²/σ² ~ χ²(ν) (n − 1 for signed values, n for magnitudes).
    pub sigma_df: f64,
    /// The standard error of the mean (0 when the mean is not estimated).
    pub mean_se: f64,
}

/// One characteristic's report.
#[derive(Debug, Clone, Serialize)]
pub struct CharacteristicCapability {
    pub characteristic: String,
    pub label: String,
    pub unit: &'static str,
    pub form: Form,
    /// The limits the figures are judged against.
    pub lsl: Option<f64>,
    pub usl: Option<f64>,
    pub figures: Figures,
    pub normality: AndersonDarling,
    /// I and MR charts, or X̄ and S with subgroups.
    pub charts: Vec<Chart>,
    pub checks: Vec<Check>,
    /// One sentence: what the figures can be trusted for, given the checks.
    pub trusted_for: String,
    /// The values the figures read (magnitudes for components), in production order.
    pub values: Vec<f64>,
    pub model: MeasuredQuality,
}

/// A set's report, one entry per measured characteristic in the design's order.
#[derive(Debug, Clone, Serialize)]
pub struct CapabilityReport {
    pub confidence: f64,
    pub characteristics: Vec<CharacteristicCapability>,
    /// A characteristic whose figures could not be computed, with the reason (a stored set was
    /// checked where it entered, so this stays empty unless the design changed under it).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub not_computed: Vec<NotComputed>,
}

#[derive(Debug, Clone, Serialize)]
pub struct NotComputed {
    pub characteristic: String,
    pub reason: String,
}

/// The report of every measured characteristic of `set`.
pub fn report(set: &MeasurementSet, list: &[Characteristic]) -> CapabilityReport {
    let mut out = CapabilityReport { confidence: CONFIDENCE, characteristics: Vec::new(), not_computed: Vec::new() };
    for c in list {
        let Some(series) = set.0.get(&c.name) else { continue };
        match characteristic(c, series) {
            Ok(r) => out.characteristics.push(r),
            Err(reason) => out.not_computed.push(NotComputed { characteristic: c.name.clone(), reason }),
        }
    }
    out
}

/// One characteristic's report.
pub fn characteristic(c: &Characteristic, series: &Series) -> Result<CharacteristicCapability, String> {
    let sample = series.sample();
    let magnitudes = series.form != Form::Signed;
    // Subgroups regroup the values (rows of one subgroup need not be adjacent).
    let (values, sizes) = match series.subgroup_order() {
        Some((sizes, order)) if sizes.iter().any(|n| *n > 1) => (order.iter().map(|&i| sample[i]).collect::<Vec<f64>>(), Some(sizes)),
        _ => (sample, None),
    };
    let n = values.len();
    let (lsl, usl, figures, normality) = if magnitudes {
        let limit = 0.5 * (c.usl - c.lsl);
        let f = stats::half_normal_figures(&values, limit, CONFIDENCE).map_err(|e| e.to_string())?;
        let ad = checks::anderson_darling_half_normal(&values, BOOTSTRAP_SEED).map_err(|e| e.to_string())?;
        (None, Some(limit), f, ad)
    } else {
        let limits = Limits { lsl: Some(c.lsl), usl: Some(c.usl) };
        let f = stats::normal_figures(&values, sizes.as_deref(), limits, CONFIDENCE).map_err(|e| e.to_string())?;
        let ad = checks::anderson_darling_normal(&values).map_err(|e| e.to_string())?;
        (Some(c.lsl), Some(c.usl), f, ad)
    };
    let (first, second) = match &sizes {
        Some(sizes) => checks::xbar_s(&values, sizes),
        None => checks::individuals_moving_range(&values),
    };
    let charts = vec![first, second];
    let checks = vec![
        checks::normality_check(&normality, if magnitudes { checks::Fitted::HalfNormal } else { checks::Fitted::Normal }),
        checks::stability_check(&charts),
        checks::data_check(&figures),
    ];
    let trusted_for = checks::trusted_for(&checks);
    let model = if magnitudes {
        MeasuredQuality {
            sigma: figures.sigma_overall,
            mean: c.nominal(),
            cp: (c.usl - c.lsl) / (6.0 * figures.sigma_overall),
            n,
            sigma_df: figures.overall_df,
            mean_se: 0.0,
        }
    } else {
        MeasuredQuality {
            sigma: figures.sigma_overall,
            mean: figures.mean,
            cp: (c.usl - c.lsl) / (6.0 * figures.sigma_overall),
            n,
            sigma_df: figures.overall_df,
            mean_se: figures.sigma_overall / (n as f64).sqrt(),
        }
    };
    Ok(CharacteristicCapability {
        characteristic: c.name.clone(),
        label: c.label.clone(),
        unit: c.unit.as_str(),
        form: series.form,
        lsl,
        usl,
        figures,
        normality,
        charts,
        checks,
        trusted_for,
        values,
        model,
    })
}
