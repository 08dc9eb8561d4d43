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
