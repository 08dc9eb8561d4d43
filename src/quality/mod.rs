//! Manufacturing quality (paper §3): quality levels and process capability Cp, the spread of each
//! characteristic's error at a quality (eq. (3)), its centring (a mean, or Cpk), and the sampling of
//! the errors (eq. (4)–(5)). Everything is keyed by the characteristic's name, as the design lists it
//! (see [`crate::rocket::characteristic`]).

mod mix;
mod sampling;

pub use mix::{Centring, CharacteristicReport, ErrorModel, QualityMix, QualitySpec};
pub use sampling::{DrawKey, StandardDraws, draw_key, draws};

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{ValidationError, invalid};
use crate::rocket::Characteristic;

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

    /// σ of a characteristic at this quality, in its unit: (USL − LSL)/(6 Cp), paper eq. (3); zero
    /// for a perfect step.
    pub fn sigma(self, c: &Characteristic) -> f64 {
        self.cp().map_or(0.0, |cp| c.spec_sixth() / cp)
    }

    pub(crate) fn validate(self, field: &str) -> Result<Self, ValidationError> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rocket::reference_design;

    fn list() -> Vec<Characteristic> {
        reference_design().characteristics
    }

    #[test]
    fn levels_give_table_2_sigmas() {
        // Paper Table 2, printed to three digits. All but two agree to rounding; the warhead's SQ and HQ
        // entries (0.142, 0.090) are one unit of the last digit below (USL − LSL)/(6 Cp) = 0.1431,
        // 0.0908, hence the tolerance of 1.2 units.
        let table = [
            ("warhead", [0.200, 0.142, 0.090]),
            ("warhead_chamber", [0.132, 0.094, 0.060]),
            ("propellant", [0.132, 0.094, 0.060]),
            ("nozzle", [0.046, 0.033, 0.021]),
        ];
        let l = list();
        for (name, sigmas) in table {
            let c = l.iter().find(|c| c.name == name).unwrap();
            for (q, printed) in [Quality::Low, Quality::Standard, Quality::High].into_iter().zip(sigmas) {
                assert!((q.sigma(c) - printed).abs() < 0.0012, "{name} {q}: {}", q.sigma(c));
            }
        }
        assert_eq!(Quality::Perfect.sigma(&l[3]), 0.0);
    }

    #[test]
    fn mix_parses_levels_custom_cp_and_centring() {
        let mix: QualityMix = "warhead=SQ,warhead_chamber=HQ,propellant=1.4,nozzle=LQ/cpk=0.6".parse().unwrap();
        assert_eq!(mix.get("propellant").unwrap().quality, Quality::Cp(1.4));
        assert_eq!(mix.get("nozzle").unwrap().centring, Centring::Cpk(0.6));
        assert_eq!(mix.to_string().parse::<QualityMix>().unwrap(), mix);
        let json = serde_json::to_string(&mix).unwrap();
        assert_eq!(serde_json::from_str::<QualityMix>(&json).unwrap(), mix);
        assert!(json.contains(r#""nozzle":{"level":"LQ","cpk":0.6}"#), "{json}");
        let with_mean: QualityMix = serde_json::from_str(r#"{"nozzle": {"cp": 1.2, "mean": 0.02}}"#).unwrap();
        assert_eq!(with_mean.get("nozzle").unwrap().centring, Centring::Mean(0.02));
    }

    #[test]
    fn bad_mixes_name_the_field() {
        let l = list();
        let err = |s: &str| s.parse::<QualityMix>().and_then(|m| m.error_models(&l).map(|_| ())).unwrap_err();
        assert_eq!(err("warhead=SQ,warhead_chamber=HQ,propellant=0,nozzle=LQ").field, "mix.propellant");
        assert_eq!(err("warhead=SQ,warhead_chamber=HQ,propellant=NaN,nozzle=LQ").field, "mix.propellant");
        assert_eq!(err("warhead=SQ,fins=HQ,warhead_chamber=HQ,propellant=1,nozzle=LQ").field, "mix.fins");
        assert_eq!(err("warhead=SQ,warhead_chamber=HQ,propellant=1").field, "mix.nozzle");
        assert_eq!(err("warhead=SQ,warhead=HQ,warhead_chamber=HQ,propellant=1,nozzle=LQ").field, "mix.warhead");
        assert_eq!(err("warhead=SQ,warhead_chamber=HQ,propellant=1,nozzle=LQ/cpk=2").field, "mix.nozzle");
        assert_eq!(err("warhead=SQ,warhead_chamber=HQ,propellant=1,nozzle=none/cpk=1").field, "mix.nozzle");
        assert_eq!(err("warhead=SQ,warhead_chamber=HQ,propellant=1,nozzle=LQ/mean=0.5").field, "mix.nozzle");
        // JSON: a name given twice is refused, not kept last.
        assert!(serde_json::from_str::<QualityMix>(r#"{"warhead":"SQ","warhead":"HQ"}"#).unwrap_err().to_string().contains("twice"));
        assert!(serde_json::from_str::<QualityMix>(r#"{"warhead":"SQ","warhead_chamber":-1}"#).is_err());
        assert!(serde_json::from_str::<QualityMix>(r#"{"warhead":"XQ"}"#).is_err());
        assert!(serde_json::from_str::<QualityMix>(r#"{"warhead":{"cp":1,"level":"LQ"}}"#).is_err());
        assert!(serde_json::from_str::<QualityMix>(r#"{"warhead":{"cp":1,"mean":0,"cpk":1}}"#).is_err());
    }

    #[test]
    fn a_cp_the_flight_cannot_use_is_refused_with_the_characteristic() {
        let mix = |cp: &str| format!("warhead=SQ,warhead_chamber=HQ,propellant={cp},nozzle=LQ").parse::<QualityMix>();
        for cp in ["5e-324", "0.09", "10.5", "1e300"] {
            let e = mix(cp).unwrap_err();
            assert_eq!(e.field, "mix.propellant", "{cp}");
            assert!(e.rule.starts_with("Cp must be between 0.1 and 10"), "{cp}: {}", e.rule);
        }
        assert_eq!(mix("0.1").unwrap().get("propellant").unwrap().quality, Quality::Cp(MIN_CP));
        assert_eq!(mix("10").unwrap().get("propellant").unwrap().quality, Quality::Cp(MAX_CP));
        let built = QualityMix::uniform(&list(), Quality::Standard).with("nozzle", Quality::Cp(5e-324));
        assert_eq!(built.validate().unwrap_err().field, "mix.nozzle");
        for json in [r#"5e-324"#, "0.05", "11"] {
            let text = format!(r#"{{"warhead":"SQ","warhead_chamber":{json},"propellant":"HQ","nozzle":"LQ"}}"#);
            assert!(serde_json::from_str::<QualityMix>(&text).is_err(), "{json}");
        }
    }

    #[test]
    fn cpk_places_the_mean_and_the_report_counts_parts_out_of_specification() {
        let l = list();
        let nozzle = &l[3];
        // Cp 1 centred: ±3σ at the limits, 2700 ppm out (2·Φ(−3) = 0.0027).
        let centred = QualityMix::new().with("nozzle", Quality::Cp(1.0));
        let r = CharacteristicReport::new(
            nozzle,
            *centred.get("nozzle").unwrap(),
            centred.get("nozzle").unwrap().error_model(nozzle, "mix.nozzle").unwrap(),
        );
        assert!((r.ppm_out_of_spec - 2699.8).abs() < 0.1, "{}", r.ppm_out_of_spec);
        assert!((r.cpk.unwrap() - 1.0).abs() < 1e-12 && r.mean == 0.0);
        // Cp 1.33, Cpk 1: the mean 1σ off the middle, towards USL; 3σ to USL, 5σ to LSL.
        let q = QualitySpec { quality: Quality::Cp(4.0 / 3.0), centring: Centring::Cpk(1.0) };
        let m = q.error_model(nozzle, "mix.nozzle").unwrap();
        assert!((m.mean - m.sigma).abs() < 1e-15 && (m.cpk.unwrap() - 1.0).abs() < 1e-12);
        assert!((m.error_mean_si - m.mean.to_radians()).abs() < 1e-18);
        let r = CharacteristicReport::new(nozzle, q, m);
        let expected = 1e6 * (0.001_349_898 + 2.866_5e-7);
        assert!((r.ppm_out_of_spec - expected).abs() < 0.01, "{}", r.ppm_out_of_spec);
        // A perfect step has none out.
        let none = QualitySpec::from(Quality::Perfect);
        assert_eq!(CharacteristicReport::new(nozzle, none, none.error_model(nozzle, "x").unwrap()).ppm_out_of_spec, 0.0);
    }
}
