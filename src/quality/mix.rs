//! A quality per characteristic (a mix), its centring, and the error model it gives each
//! characteristic: σ from eq. (3) and a mean from the centring.
//!
//! A characteristic's made value X ~ N(μ, σ²) with σ = (USL − LSL)/(6 Cp). A centred process has μ at
//! the middle of the limits; a quality may instead give the mean, or Cpk = min(USL − μ, μ − LSL)/(3σ),
//! from which μ lies (1 − Cpk/Cp)·(USL − LSL)/2 above the middle (the shift is taken towards USL:
//! Cpk does not say which way). The error the flight sees is X less the nominal.

use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

use serde::de::{MapAccess, Visitor};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal};

use super::Quality;
use crate::error::{Shown, ValidationError, invalid};
use crate::rocket::Characteristic;

/// Where a process is centred.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Centring {
    /// At the middle of the specification.
    #[default]
    Centred,
    /// The process mean, in the characteristic's unit.
    Mean(f64),
    /// Cpk, with 0 < Cpk ≤ Cp.
    Cpk(f64),
}

/// A quality and its centring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QualitySpec {
    pub quality: Quality,
    pub centring: Centring,
}

impl From<Quality> for QualitySpec {
    fn from(quality: Quality) -> Self {
        QualitySpec { quality, centring: Centring::Centred }
    }
}

impl fmt::Display for QualitySpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.centring {
            Centring::Centred => write!(f, "{}", self.quality),
            Centring::Mean(m) => write!(f, "{}/mean={m}", self.quality),
            Centring::Cpk(k) => write!(f, "{}/cpk={k}", self.quality),
        }
    }
}

/// `LQ`, `1.4`, `none`, or with a centring `1.4/cpk=1.2`, `SQ/mean=0.05` (the CLI's form).
impl FromStr for QualitySpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (q, centring) = match s.split_once('/') {
            None => (s, Centring::Centred),
            Some((q, c)) => {
                let (key, value) = c.split_once('=').ok_or_else(|| format!("{c:?} is not of the form cpk=K or mean=M"))?;
                let v: f64 = value.trim().parse().map_err(|_| format!("{value:?} is not a number"))?;
                match key.trim() {
                    "cpk" => (q, Centring::Cpk(v)),
                    "mean" => (q, Centring::Mean(v)),
                    other => return Err(format!("{other:?} is neither cpk nor mean")),
                }
            }
        };
        Ok(QualitySpec { quality: q.trim().parse()?, centring })
    }
}

impl Serialize for QualitySpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let level = |m: &mut S::SerializeMap| match self.quality {
            Quality::Cp(cp) => m.serialize_entry("cp", &cp),
            q => m.serialize_entry("level", &q),
        };
        match self.centring {
            Centring::Centred => self.quality.serialize(s),
            Centring::Mean(v) => {
                let mut m = s.serialize_map(Some(2))?;
                level(&mut m)?;
                m.serialize_entry("mean", &v)?;
                m.end()
            }
            Centring::Cpk(v) => {
                let mut m = s.serialize_map(Some(2))?;
                level(&mut m)?;
                m.serialize_entry("cpk", &v)?;
                m.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for QualitySpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Full {
            #[serde(default)]
            level: Option<Quality>,
            #[serde(default)]
            cp: Option<f64>,
            #[serde(default)]
            mean: Option<f64>,
            #[serde(default)]
            cpk: Option<f64>,
        }
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Plain(Quality),
            Full(Full),
        }
        fn bad<E: serde::de::Error>(msg: impl fmt::Display) -> E {
            E::custom(msg)
        }
        match Raw::deserialize(d).map_err(|_: D::Error| {
            bad::<D::Error>(
                "a quality is a level (LQ, SQ, HQ, none), a Cp from 0.1 to 10, or an object {\"level\" or \"cp\", and \"mean\" or \"cpk\"}",
            )
        })? {
            Raw::Plain(quality) => Ok(quality.into()),
            Raw::Full(f) => {
                let quality = match (f.level, f.cp) {
                    (Some(q), None) => q,
                    (None, Some(cp)) => super::cp_rule(cp).map(Quality::Cp).map_err(|r| bad(format!("Cp {r}")))?,
                    _ => return Err(bad("give exactly one of level and cp")),
                };
                let centring = match (f.mean, f.cpk) {
                    (None, None) => Centring::Centred,
                    (Some(m), None) => Centring::Mean(m),
                    (None, Some(k)) => Centring::Cpk(k),
                    _ => return Err(bad("give at most one of mean and cpk")),
                };
                Ok(QualitySpec { quality, centring })
            }
        }
    }
}

/// A characteristic's error at a quality, in the characteristic's unit and in SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorModel {
    /// σ of the made value, in the characteristic's unit.
    pub sigma: f64,
    /// The process mean, in the characteristic's unit.
    pub mean: f64,
    /// The error's mean, made value less nominal, in SI (rad, m, kg or fraction).
    pub error_mean_si: f64,
    /// σ in SI.
    pub sigma_si: f64,
    /// Cp, none for a perfect step.
    pub cp: Option<f64>,
    /// Cpk, none for a perfect step.
    pub cpk: Option<f64>,
}

impl QualitySpec {
    /// The error model of characteristic `c` at this quality; the field names the mix entry.
    pub fn error_model(&self, c: &Characteristic, field: &str) -> Result<ErrorModel, ValidationError> {
        let q = self.quality.validate(field)?;
        let to_si = c.unit.to_si();
        let Some(cp) = q.cp() else {
            if self.centring != Centring::Centred {
                return invalid(field, "a step with no error at all (none) has no mean or Cpk");
            }
            return Ok(ErrorModel { sigma: 0.0, mean: c.nominal(), error_mean_si: 0.0, sigma_si: 0.0, cp: None, cpk: None });
        };
        let sigma = c.spec_sixth() / cp;
        let half = 0.5 * (c.usl - c.lsl);
        let mean = match self.centring {
            Centring::Centred => c.centre(),
            Centring::Mean(m) => {
                if !(m.is_finite() && m > c.lsl && m < c.usl) {
                    return invalid(
                        field,
                        format!(
                            "the mean must lie within the limits ({}, {}) {} (got {})",
                            Shown(c.lsl),
                            Shown(c.usl),
                            c.unit.as_str(),
                            Shown(m)
                        ),
                    );
                }
                m
            }
            Centring::Cpk(k) => {
                if !(k.is_finite() && k > 0.0 && k <= cp) {
                    return invalid(field, format!("Cpk must be above 0 and at most Cp = {cp} (got {})", Shown(k)));
                }
                c.centre() + (1.0 - k / cp) * half
            }
        };
        let cpk = (c.usl - mean).min(mean - c.lsl) / (3.0 * sigma);
        Ok(ErrorModel { sigma, mean, error_mean_si: (mean - c.nominal()) * to_si, sigma_si: sigma * to_si, cp: Some(cp), cpk: Some(cpk) })
    }
}

/// A quality for each characteristic, by name. As JSON an object `{"nozzle": "SQ", "fin_cant": 1.4,
/// ...}`; a name given twice is refused (JSON objects would keep the last one silently).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct QualityMix(BTreeMap<String, QualitySpec>);

impl QualityMix {
    pub fn new() -> Self {
        Self::default()
    }

    /// Every characteristic of `list` at `q`.
    pub fn uniform(list: &[Characteristic], q: Quality) -> Self {
        Self(list.iter().map(|c| (c.name.clone(), q.into())).collect())
    }

    pub fn with(mut self, name: &str, q: impl Into<QualitySpec>) -> Self {
        self.set(name, q);
        self
    }

    pub fn set(&mut self, name: &str, q: impl Into<QualitySpec>) {
        self.0.insert(name.to_string(), q.into());
    }

    pub fn get(&self, name: &str) -> Option<&QualitySpec> {
        self.0.get(name)
    }

    pub fn iter(&self) -> impl Iterator<Item = (&String, &QualitySpec)> {
        self.0.iter()
    }

    pub fn len(&self) -> usize {
        self.0.len()
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Checks the qualities on their own (Cp in range): what needs no design.
    pub fn validate(&self) -> Result<(), ValidationError> {
        for (name, q) in &self.0 {
            q.quality.validate(&format!("mix.{name}"))?;
        }
        Ok(())
    }

    /// The error model of each characteristic of `list`, in its order: every one must be given,
    /// and no other (fields `mix.<name>`).
    pub fn error_models(&self, list: &[Characteristic]) -> Result<Vec<ErrorModel>, ValidationError> {
        if let Some(unknown) = self.0.keys().find(|n| !list.iter().any(|c| &c.name == *n)) {
            let names: Vec<&str> = list.iter().map(|c| c.name.as_str()).collect();
            return invalid(format!("mix.{unknown}"), format!("is not a characteristic of the design (they are {})", names.join(", ")));
        }
        list.iter()
            .map(|c| {
                let field = format!("mix.{}", c.name);
                let q = self.0.get(&c.name).ok_or_else(|| {
                    ValidationError::new(
                        &field,
                        format!(
                            "is missing: give a quality for every characteristic ({})",
                            list.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ")
                        ),
                    )
                })?;
                q.error_model(c, &field)
            })
            .collect()
    }

    /// What the mix makes of each characteristic, for people (see [`CharacteristicReport`]).
    pub fn report(&self, list: &[Characteristic]) -> Result<Vec<CharacteristicReport>, ValidationError> {
        let models = self.error_models(list)?;
        Ok(list.iter().zip(models).map(|(c, m)| CharacteristicReport::new(c, self.0[&c.name], m)).collect())
    }
}

impl Serialize for QualityMix {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(s)
    }
}

impl<'de> Deserialize<'de> for QualityMix {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct MixVisitor;
        impl<'de> Visitor<'de> for MixVisitor {
            type Value = QualityMix;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an object with a quality per characteristic name")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<QualityMix, A::Error> {
                let mut out = BTreeMap::new();
                while let Some(name) = map.next_key::<String>()? {
                    if out.contains_key(&name) {
                        return Err(serde::de::Error::custom(format!("{name:?} {}", crate::error::GIVEN_TWICE)));
                    }
                    let q: QualitySpec = map.next_value()?;
                    out.insert(name, q);
                }
                Ok(QualityMix(out))
            }
        }
        d.deserialize_map(MixVisitor)
    }
}

impl fmt::Display for QualityMix {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = self.0.iter().map(|(n, q)| format!("{n}={q}")).collect();
        write!(f, "{}", parts.join(","))
    }
}

/// Parses `warhead=SQ,nozzle=LQ,fin_cant=1.4,impulse=SQ/cpk=1.0`; a name given twice is refused.
/// Whether the names are the design's is checked against it ([`QualityMix::error_models`]).
impl FromStr for QualityMix {
    type Err = ValidationError;
    fn from_str(text: &str) -> Result<Self, ValidationError> {
        let mut out = BTreeMap::new();
        for item in text.split(',').map(str::trim).filter(|i| !i.is_empty()) {
            let (name, value) =
                item.split_once('=').ok_or_else(|| ValidationError::new("mix", format!("{item:?} is not of the form name=quality")))?;
            let name = name.trim();
            let q: QualitySpec = value.trim().parse().map_err(|rule| ValidationError::new(format!("mix.{name}"), rule))?;
            if out.insert(name.to_string(), q).is_some() {
                return invalid(format!("mix.{name}"), "is given twice");
            }
        }
        Ok(QualityMix(out))
    }
}

/// A characteristic at a quality, as a planner reads it: σ in its unit, Cp, Cpk, the mean, and
/// the expected fraction out of specification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CharacteristicReport {
    pub name: String,
    pub label: String,
    pub unit: String,
    pub lsl: f64,
    pub usl: f64,
    pub quality: String,
    pub cp: Option<f64>,
    pub cpk: Option<f64>,
    pub mean: f64,
    pub sigma: f64,
    /// Expected parts out of specification per million, for a normal process:
    /// 10⁶·[Φ((LSL − μ)/σ) + Φ((μ − USL)/σ)]; 0 for a perfect step.
    pub ppm_out_of_spec: f64,
}

impl CharacteristicReport {
    pub fn new(c: &Characteristic, q: QualitySpec, m: ErrorModel) -> Self {
        let ppm = if m.sigma > 0.0 {
            let n = Normal::standard();
            1e6 * (n.cdf((c.lsl - m.mean) / m.sigma) + n.cdf((m.mean - c.usl) / m.sigma))
        } else {
            0.0
        };
        CharacteristicReport {
            name: c.name.clone(),
            label: c.label.clone(),
            unit: c.unit.as_str().to_string(),
            lsl: c.lsl,
            usl: c.usl,
            quality: q.to_string(),
            cp: m.cp,
            cpk: m.cpk,
            mean: m.mean,
            sigma: m.sigma,
            ppm_out_of_spec: ppm,
        }
    }
}
