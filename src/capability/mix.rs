//! A mix as a request gives it, where a characteristic may take its quality from a measurement set:
//! `{"nozzle": {"measured": 12}, "warhead": "SQ", ...}`. The planner looks the set up
//! ([`crate::planning`]) and turns the entry into the quality the data show ([`MeasuredQuality`]:
//! Cp from the overall σ, the measured mean), keeping where it came from for the answer's
//! uncertainty ([`super::propagate`]).

use std::collections::BTreeMap;
use std::fmt;

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize};

use super::report::MeasuredQuality;
use crate::error::{Shown, ValidationError, invalid};
use crate::quality::{Centring, Quality, QualityMix, QualitySpec, cp_rule};
use crate::rocket::Characteristic;

/// A characteristic's quality taken from a measurement set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasuredRef {
    /// The measurement set's id.
    pub measured: i64,
    /// Its version; the latest when absent (the answer names the version read).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub version: Option<i64>,
    /// The cost table's level the current process prices as (goals only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub level: Option<String>,
}

/// One entry of a request's mix.
#[derive(Debug, Clone, PartialEq)]
pub enum MixEntry {
    Given(QualitySpec),
    Measured(MeasuredRef),
}

impl Serialize for MixEntry {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            MixEntry::Given(q) => q.serialize(s),
            MixEntry::Measured(m) => m.serialize(s),
        }
    }
}

/// An object with `measured` is a [`MeasuredRef`]; anything else is read as a quality, with the
/// quality's own messages.
impl<'de> Deserialize<'de> for MixEntry {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let value = serde_json::Value::deserialize(d)?;
        if value.as_object().is_some_and(|o| o.contains_key("measured")) {
            MeasuredRef::deserialize(value).map(MixEntry::Measured).map_err(de::Error::custom)
        } else {
            QualitySpec::deserialize(value).map(MixEntry::Given).map_err(de::Error::custom)
        }
    }
}

/// A request's mix: a quality or a measured reference per characteristic. A name given twice is
/// refused.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct RequestMix(pub BTreeMap<String, MixEntry>);

impl<'de> Deserialize<'de> for RequestMix {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct MixVisitor;
        impl<'de> Visitor<'de> for MixVisitor {
            type Value = RequestMix;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object of qualities by characteristic")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RequestMix, A::Error> {
                let mut out = BTreeMap::new();
                while let Some(name) = map.next_key::<String>()? {
                    if out.contains_key(&name) {
                        return Err(de::Error::custom(format!("\"{name}\" {}", crate::error::GIVEN_TWICE)));
                    }
                    out.insert(name, map.next_value()?);
                }
                Ok(RequestMix(out))
            }
        }
        d.deserialize_map(MixVisitor)
    }
}

impl From<QualityMix> for RequestMix {
    fn from(m: QualityMix) -> Self {
        RequestMix(m.iter().map(|(k, q)| (k.clone(), MixEntry::Given(*q))).collect())
    }
}

impl RequestMix {
    /// The entries that name a measurement set.
    pub fn measured(&self) -> impl Iterator<Item = (&String, &MeasuredRef)> {
        self.0.iter().filter_map(|(k, e)| match e {
            MixEntry::Measured(m) => Some((k, m)),
            MixEntry::Given(_) => None,
        })
    }

    /// The mix with every measured entry replaced by the quality its data show (`measured[name]`).
    pub fn resolve(&self, measured: &BTreeMap<String, MeasuredQuality>, list: &[Characteristic]) -> Result<QualityMix, ValidationError> {
        let mut mix = QualityMix::new();
        for (name, entry) in &self.0 {
            let spec = match entry {
                MixEntry::Given(q) => *q,
                MixEntry::Measured(_) => {
                    let field = format!("mix.{name}");
                    let Some(q) = measured.get(name) else { return invalid(field, "its measurement set was not read") };
                    let Some(c) = list.iter().find(|c| &c.name == name) else {
                        return invalid(field, "is not a characteristic of the design");
                    };
                    measured_spec(q, c, &field)?
                }
            };
            mix.set(name, spec);
        }
        Ok(mix)
    }
}

/// The quality a measured process has: Cp from its σ, and its mean (a magnitude's is the nominal,
/// so it is centred). Refused, naming the field, when the data give a Cp the flight cannot use or
/// a mean outside the limits.
pub fn measured_spec(q: &MeasuredQuality, c: &Characteristic, field: &str) -> Result<QualitySpec, ValidationError> {
    let cp = cp_rule(q.cp).map_err(|rule| ValidationError::new(field, format!("the measured process has Cp {:.4}: Cp {rule}", q.cp)))?;
    let centring = if q.mean == c.nominal() && c.nominal() == c.centre() { Centring::Centred } else { Centring::Mean(q.mean) };
    let spec = QualitySpec { quality: Quality::Cp(cp), centring };
    spec.error_model(c, field).map_err(|e| {
        ValidationError::new(field, format!("the measured mean {} {} gives no quality: {}", Shown(q.mean), c.unit.as_str(), e.rule))
    })?;
    Ok(spec)
}

/// The Cp of a measured characteristic's root-mean-square error at its one-sided upper confidence
/// bound, at `confidence`: what a plan may count on the process to do at least as well as. σ² is
/// bounded by the χ² pivot, νσ̂²/χ²_{1−c,ν}; for a tilt or offset with an estimated mean, its
/// distance from the nominal by |m̂ − nominal| + t_{c,n−1}·se as well, each then at √c so that both
/// hold together with probability at least c (x̄ and s are independent for normal data). The rms
/// error is √(σ² + m²) for a tilt or offset, σ for a scalar (see
/// [`crate::dispersion::surface::rms_errors`]), and the Cp is (USL − LSL)/6 over it.
pub fn bound_cp(q: &MeasuredQuality, c: &Characteristic, confidence: f64) -> f64 {
    use statrs::distribution::{ChiSquared, ContinuousCDF, StudentsT};
    let with_mean = c.kind.is_vector() && q.mean_se > 0.0;
    let each = if with_mean { confidence.sqrt() } else { confidence };
    let chi2 = ChiSquared::new(q.sigma_df).map(|d| d.inverse_cdf(1.0 - each)).unwrap_or(f64::NAN);
    let sigma2 = q.sigma_df * q.sigma * q.sigma / chi2;
    let offset = if with_mean {
        let t = StudentsT::new(0.0, 1.0, (q.n - 1) as f64).map(|d| d.inverse_cdf(each)).unwrap_or(f64::NAN);
        (q.mean - c.nominal()).abs() + t * q.mean_se
    } else if c.kind.is_vector() {
        q.mean - c.nominal()
    } else {
        0.0
    };
    c.spec_sixth() / (sigma2 + offset * offset).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rocket::reference_design;

    #[test]
    fn the_bound_holds_at_its_confidence_by_simulation() {
        // A tilt at σ 0.03°, mean 0.01° off nominal, 40 parts: in 4000 simulated studies the true
        // rms error's Cp must be at least the bound in about 95 % of them (sd 0.34 %).
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let c = reference_design().characteristics.into_iter().find(|c| c.name == "nozzle").unwrap();
        let (sigma, mean, n): (f64, f64, usize) = (0.03, 0.01, 40);
        let true_cp = c.spec_sixth() / (sigma * sigma + mean * mean).sqrt();
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(3);
        let trials = 4000;
        let held = (0..trials)
            .filter(|_| {
                let x: Vec<f64> = (0..n)
                    .map(|_| {
                        let z: f64 = StandardNormal.sample(&mut rng);
                        mean + sigma * z
                    })
                    .collect();
                let m = x.iter().sum::<f64>() / n as f64;
                let s = (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
                let q = MeasuredQuality { sigma: s, mean: m, cp: 0.0, n, sigma_df: (n - 1) as f64, mean_se: s / (n as f64).sqrt() };
                bound_cp(&q, &c, 0.95) <= true_cp
            })
            .count();
        let rate = held as f64 / trials as f64;
        // At least 95 % less 3 sd; the joint bound is conservative (each part at √0.95), so it
        // holds more often, but not always (under 99.5 %: it is a bound, not a guess).
        assert!((0.94..0.995).contains(&rate), "{rate}");
    }
}
