//! Manufacturing quality (paper §3): quality levels and process capability Cp, the specification
//! limits of the four steps (Table 2), the spread of each error (eq. (3)), and the sampling of the
//! errors (eq. (4)–(5)).

mod sampling;

pub use sampling::{StandardDraws, draws, imperfections};

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{ValidationError, invalid};

/// A manufacturing step, with the error it makes (paper §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Step {
    /// δ_H: the explosive's axis against the warhead's outer surface.
    Warhead,
    /// δ_HC: the warhead against the engine chamber.
    WarheadChamber,
    /// δ_P: the propellant grain in the chamber.
    Propellant,
    /// δ_N: the nozzle axis.
    Nozzle,
}

/// The four steps, in the order their random numbers are drawn.
pub const STEPS: [Step; 4] = [Step::Warhead, Step::WarheadChamber, Step::Propellant, Step::Nozzle];

impl Step {
    pub fn name(self) -> &'static str {
        match self {
            Step::Warhead => "warhead",
            Step::WarheadChamber => "warhead_chamber",
            Step::Propellant => "propellant",
            Step::Nozzle => "nozzle",
        }
    }

    /// Half the specification width, (USL − LSL)/2, degrees (paper Table 2).
    pub fn spec_half_width_deg(self) -> f64 {
        match self {
            Step::Warhead => 0.5,
            Step::WarheadChamber | Step::Propellant => 0.33,
            Step::Nozzle => 0.1146,
        }
    }

    fn index(self) -> usize {
        STEPS.iter().position(|&s| s == self).unwrap_or(0)
    }
}

impl FromStr for Step {
    type Err = ValidationError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        STEPS.into_iter().find(|step| step.name() == s).ok_or_else(|| {
            ValidationError::new("step", format!("unknown step {s:?}; the steps are warhead, warhead_chamber, propellant, nozzle"))
        })
    }
}

/// The three quality levels of paper Table 1, with Cp = Z/3: 0.8335, 1.165, 1.835. These Cp give
/// Table 2's σ to its printed digits (Table 1's own Cp column does not).
pub const LQ_CP: f64 = 0.8335;
pub const SQ_CP: f64 = 1.165;
pub const HQ_CP: f64 = 1.835;

/// Smallest Cp accepted: below it some rockets cannot be flown. Measured with the reference rocket,
/// 1000 rockets (seed 1) per run: with each step alone at Cp 0.05, and with all four at 0.05, every
/// rocket flew in each of five scenarios (13.7 km, 20.3 km, QE 0.5°, QE 85°, a 5000 m site with a
/// 60 m/s cross wind); at Cp 0.02 one to five rockets in 1000 with all four steps at that Cp failed
/// (the integrator's step fell below its minimum). 0.1 keeps a factor of 2 in σ from the last value
/// at which all flew; at Cp 0.1 with ±[`MAX_MEAN_SHIFT_DEG`] on every step, 32 000 rockets in eight
/// corner scenarios (both QE limits, 20.3 km, the site-altitude and wind limits, 89° N, the flat
/// Earth) all flew. Cp 0.1 is a process whose σ is 1.7 times the width of its specification.
pub const MIN_CP: f64 = 0.1;
/// Largest Cp accepted: a step of Cp 10 is as good as perfect. Its σ is a tenth of Cp 1's, and the
/// paper's area with every step at Cp 10 is 720 m², 1.0 % of the 71 950 m² at Cp 1 (σ_range 10 m at
/// 13.7 km; measured, 1000 rockets). The limit is not the flight's: σ·Cp stays within 0.3 % of its
/// Cp 1 value up to Cp 10⁵. A step with no error at all is `none`.
pub const MAX_CP: f64 = 10.0;

/// The rule a Cp breaks, if any: finite, > 0, and within [[`MIN_CP`], [`MAX_CP`]].
pub fn cp_rule(cp: f64) -> Result<f64, String> {
    if !(cp.is_finite() && cp > 0.0) {
        Err(format!("must be a finite number > 0 (got {})", crate::error::Shown(cp)))
    } else if !(MIN_CP..=MAX_CP).contains(&cp) {
        Err(format!("must be between {MIN_CP} and {MAX_CP} (got {}); a step with no error at all is none", crate::error::Shown(cp)))
    } else {
        Ok(cp)
    }
}

/// The quality of one step: a named level, a Cp in [[`MIN_CP`], [`MAX_CP`]], or no error at all (the
/// paper's Cases 6–9).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quality {
    Low,
    Standard,
    High,
    Cp(f64),
    Perfect,
}

impl Quality {
    /// The process capability, or `None` for a perfect step.
    pub fn cp(self) -> Option<f64> {
        match self {
            Quality::Low => Some(LQ_CP),
            Quality::Standard => Some(SQ_CP),
            Quality::High => Some(HQ_CP),
            Quality::Cp(cp) => Some(cp),
            Quality::Perfect => None,
        }
    }

    /// σ of δ for `step`, degrees: (USL − LSL)/(6 Cp), paper eq. (3); zero for a perfect step.
    pub fn sigma_deg(self, step: Step) -> f64 {
        self.cp().map_or(0.0, |cp| 2.0 * step.spec_half_width_deg() / (6.0 * cp))
    }

    fn validate(self, field: &str) -> Result<Self, ValidationError> {
        match self {
            Quality::Cp(cp) => cp_rule(cp).map(Quality::Cp).or_else(|rule| invalid(field, format!("Cp {rule}"))),
            q => Ok(q),
        }
    }
}

impl fmt::Display for Quality {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Quality::Low => write!(f, "LQ"),
            Quality::Standard => write!(f, "SQ"),
            Quality::High => write!(f, "HQ"),
            Quality::Cp(cp) => write!(f, "{cp}"),
            Quality::Perfect => write!(f, "none"),
        }
    }
}

impl FromStr for Quality {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "LQ" | "lq" | "low" => Ok(Quality::Low),
            "SQ" | "sq" | "standard" => Ok(Quality::Standard),
            "HQ" | "hq" | "high" => Ok(Quality::High),
            "none" | "perfect" => Ok(Quality::Perfect),
            _ => match s.parse::<f64>() {
                Ok(cp) => cp_rule(cp).map(Quality::Cp).map_err(|rule| format!("Cp {rule}")),
                Err(_) => Err(format!("{s:?} is neither a level (LQ, SQ, HQ, none) nor a Cp")),
            },
        }
    }
}

impl Serialize for Quality {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Quality::Cp(cp) => s.serialize_f64(*cp),
            q => s.serialize_str(&q.to_string()),
        }
    }
}

impl<'de> Deserialize<'de> for Quality {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Number(f64),
            Name(String),
        }
        match Raw::deserialize(d)? {
            Raw::Number(cp) => Quality::Cp(cp).validate("cp").map_err(|e| serde::de::Error::custom(e.rule)),
            Raw::Name(name) => name.parse().map_err(serde::de::Error::custom),
        }
    }
}

/// A quality for each step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QualityMix {
    pub warhead: Quality,
    pub warhead_chamber: Quality,
    pub propellant: Quality,
    pub nozzle: Quality,
}

impl QualityMix {
    pub fn uniform(q: Quality) -> Self {
        Self { warhead: q, warhead_chamber: q, propellant: q, nozzle: q }
    }

    pub fn get(&self, step: Step) -> Quality {
        match step {
            Step::Warhead => self.warhead,
            Step::WarheadChamber => self.warhead_chamber,
            Step::Propellant => self.propellant,
            Step::Nozzle => self.nozzle,
        }
    }

    pub fn set(&mut self, step: Step, q: Quality) {
        match step {
            Step::Warhead => self.warhead = q,
            Step::WarheadChamber => self.warhead_chamber = q,
            Step::Propellant => self.propellant = q,
            Step::Nozzle => self.nozzle = q,
        }
    }

    /// σ of each step's δ in [`STEPS`] order, radians.
    pub fn sigmas_rad(&self) -> [f64; 4] {
        STEPS.map(|s| self.get(s).sigma_deg(s).to_radians())
    }

    /// Checks every Cp; the field is the step's name.
    pub fn validate(&self) -> Result<(), ValidationError> {
        for s in STEPS {
            self.get(s).validate(s.name())?;
        }
        Ok(())
    }
}

impl fmt::Display for QualityMix {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = STEPS.iter().map(|&s| format!("{}={}", s.name(), self.get(s))).collect();
        write!(f, "{}", parts.join(","))
    }
}

/// Parses `warhead=SQ,warhead_chamber=HQ,propellant=1.4,nozzle=LQ`; every step must be given once.
impl FromStr for QualityMix {
    type Err = ValidationError;
    fn from_str(text: &str) -> Result<Self, ValidationError> {
        let mut given: [Option<Quality>; 4] = [None; 4];
        for item in text.split(',').map(str::trim).filter(|i| !i.is_empty()) {
            let (name, value) =
                item.split_once('=').ok_or_else(|| ValidationError::new("mix", format!("{item:?} is not of the form step=quality")))?;
            let step: Step = name.trim().parse()?;
            let q: Quality = value.trim().parse().map_err(|rule| ValidationError::new(step.name(), rule))?;
            if given[step.index()].replace(q).is_some() {
                return invalid(step.name(), "is given twice");
            }
        }
        let mut mix = QualityMix::uniform(Quality::Perfect);
        for s in STEPS {
            match given[s.index()] {
                Some(q) => mix.set(s, q),
                None => return invalid(s.name(), "is missing: give every step (warhead, warhead_chamber, propellant, nozzle)"),
            }
        }
        Ok(mix)
    }
}

/// Largest mean shift of δ accepted, degrees. A shift of the process mean beyond its specification
/// limits (half-widths 0.1146° to 0.5°, Table 2) makes every part out of specification; beyond 1°
/// some rockets cannot be flown. Measured with the reference rocket, 1000 rockets per run: with a
/// shift of 3° on every step at low quality, 5 to 17 rockets in 1000 failed (13.7 km, 20.3 km,
/// QE 85°), and with 2° at Cp 0.1 one did at QE 85°; with ±1° on every step at Cp [`MIN_CP`] all
/// 32 000 rockets of eight corner scenarios flew.
pub const MAX_MEAN_SHIFT_DEG: f64 = 1.0;

/// The error model: a mean shift of δ per step (paper §3.1), zero by default.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeanShifts {
    #[serde(default)]
    pub warhead_deg: f64,
    #[serde(default)]
    pub warhead_chamber_deg: f64,
    #[serde(default)]
    pub propellant_deg: f64,
    #[serde(default)]
    pub nozzle_deg: f64,
}

impl MeanShifts {
    pub fn radians(&self) -> [f64; 4] {
        [self.warhead_deg, self.warhead_chamber_deg, self.propellant_deg, self.nozzle_deg].map(f64::to_radians)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_give_table_2_sigmas() {
        // Paper Table 2, printed to three digits. All but two agree to rounding; the warhead's SQ and HQ
        // entries (0.142, 0.090) are one unit of the last digit below (USL − LSL)/(6 Cp) = 0.1431,
        // 0.0908, hence the tolerance of 1.2 units.
        let table = [
            (Step::Warhead, [0.200, 0.142, 0.090]),
            (Step::WarheadChamber, [0.132, 0.094, 0.060]),
            (Step::Propellant, [0.132, 0.094, 0.060]),
            (Step::Nozzle, [0.046, 0.033, 0.021]),
        ];
        for (step, sigmas) in table {
            for (q, printed) in [Quality::Low, Quality::Standard, Quality::High].into_iter().zip(sigmas) {
                assert!((q.sigma_deg(step) - printed).abs() < 0.0012, "{step:?} {q}: {}", q.sigma_deg(step));
            }
        }
        assert_eq!(Quality::Perfect.sigma_deg(Step::Nozzle), 0.0);
    }

    #[test]
    fn mix_parses_levels_and_custom_cp() {
        let mix: QualityMix = "warhead=SQ,warhead_chamber=HQ,propellant=1.4,nozzle=LQ".parse().unwrap();
        assert_eq!(mix.propellant, Quality::Cp(1.4));
        assert_eq!(mix.to_string().parse::<QualityMix>().unwrap(), mix);
    }

    #[test]
    fn bad_mixes_name_the_field() {
        let err = |s: &str| s.parse::<QualityMix>().unwrap_err();
        assert_eq!(err("warhead=SQ,warhead_chamber=HQ,propellant=0,nozzle=LQ").field, "propellant");
        assert_eq!(err("warhead=SQ,warhead_chamber=HQ,propellant=NaN,nozzle=LQ").field, "propellant");
        assert_eq!(err("warhead=SQ,fins=HQ,propellant=1,nozzle=LQ").field, "step");
        assert_eq!(err("warhead=SQ,warhead_chamber=HQ,propellant=1").field, "nozzle");
        assert_eq!(err("warhead=SQ,warhead=HQ,warhead_chamber=HQ,propellant=1,nozzle=LQ").field, "warhead");
        assert!(serde_json::from_str::<QualityMix>(r#"{"warhead":"SQ","warhead_chamber":-1,"propellant":"HQ","nozzle":"LQ"}"#).is_err());
        assert!(serde_json::from_str::<QualityMix>(r#"{"warhead":"SQ","warhead_chamber":"XQ","propellant":"HQ","nozzle":"LQ"}"#).is_err());
    }

    #[test]
    fn a_cp_the_flight_cannot_use_is_refused_with_the_step() {
        let mix = |cp: &str| format!("warhead=SQ,warhead_chamber=HQ,propellant={cp},nozzle=LQ").parse::<QualityMix>();
        for cp in ["5e-324", "0.09", "10.5", "1e300"] {
            let e = mix(cp).unwrap_err();
            assert_eq!(e.field, "propellant", "{cp}");
            assert!(e.rule.starts_with("Cp must be between 0.1 and 10"), "{cp}: {}", e.rule);
        }
        assert_eq!(mix("0.1").unwrap().propellant, Quality::Cp(MIN_CP));
        assert_eq!(mix("10").unwrap().propellant, Quality::Cp(MAX_CP));
        let built = QualityMix { nozzle: Quality::Cp(5e-324), ..QualityMix::uniform(Quality::Standard) };
        assert_eq!(built.validate().unwrap_err().field, "nozzle");
        assert_eq!(QualityMix { nozzle: Quality::Cp(20.0), ..built }.validate().unwrap_err().field, "nozzle");
        for json in [r#"5e-324"#, "0.05", "11"] {
            let text = format!(r#"{{"warhead":"SQ","warhead_chamber":{json},"propellant":"HQ","nozzle":"LQ"}}"#);
            assert!(serde_json::from_str::<QualityMix>(&text).is_err(), "{json}");
        }
    }
}
