//! The runs a surface is fitted from and checked against, and the role of each: a single-error
//! run per step, then the mixed check plans the caller gives.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::ValidationError;
use crate::quality::{Quality, QualityMix, STEPS, Step};

/// What a run is for. Written (displayed, parsed, serialised) as `single:<step>`, e.g.
/// `single:warhead`, or `check:NN` with the check's number from 1, at least two digits, e.g.
/// `check:01`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RunRole {
    /// Only this step's error, at low quality; the other steps perfect. Fits the step's terms.
    Single(Step),
    /// The n-th mixed plan of the checks (1-based). Checks the fit, and fits the pair terms when
    /// the additive model misses.
    Check(usize),
}

impl fmt::Display for RunRole {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunRole::Single(step) => write!(f, "single:{}", step.name()),
            RunRole::Check(n) => write!(f, "check:{n:02}"),
        }
    }
}

impl FromStr for RunRole {
    type Err = ValidationError;
    fn from_str(s: &str) -> Result<Self, ValidationError> {
        let refuse = || {
            ValidationError::new("role", format!("{s:?} is not a run role: single:<step> or check:NN (NN from 01, two digits at least)"))
        };
        let role = match s.split_once(':') {
            Some(("single", step)) => RunRole::Single(step.parse().map_err(|_| refuse())?),
            Some(("check", n)) if n.bytes().all(|b| b.is_ascii_digit()) => match n.parse::<usize>() {
                Ok(n) if n >= 1 => RunRole::Check(n),
                _ => return Err(refuse()),
            },
            _ => return Err(refuse()),
        };
        // One spelling per role ("check:1" and "check:001" are not "check:01").
        if role.to_string() == s { Ok(role) } else { Err(refuse()) }
    }
}

impl Serialize for RunRole {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for RunRole {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        text.parse().map_err(|e: ValidationError| serde::de::Error::custom(e.rule))
    }
}

/// The single-error run of `step`: that step at low quality, the others perfect.
pub fn single_error_mix(step: Step) -> QualityMix {
    let mut m = QualityMix::uniform(Quality::Perfect);
    m.set(step, Quality::Low);
    m
}

/// The runs of a surface: the four single-error runs in [`STEPS`] order, then `checks` as
/// `check:01`, `check:02`, … in the order given.
pub fn plan(checks: &[QualityMix]) -> Vec<(RunRole, QualityMix)> {
    STEPS
        .iter()
        .map(|&s| (RunRole::Single(s), single_error_mix(s)))
        .chain(checks.iter().enumerate().map(|(k, &m)| (RunRole::Check(k + 1), m)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roles_read_and_write_as_todays_strings() {
        for (role, text) in [
            (RunRole::Single(Step::Warhead), "single:warhead"),
            (RunRole::Single(Step::WarheadChamber), "single:warhead_chamber"),
            (RunRole::Check(1), "check:01"),
            (RunRole::Check(10), "check:10"),
            (RunRole::Check(123), "check:123"),
        ] {
            assert_eq!(role.to_string(), text);
            assert_eq!(text.parse::<RunRole>().unwrap(), role);
            assert_eq!(serde_json::to_string(&role).unwrap(), format!("\"{text}\""));
            assert_eq!(serde_json::from_str::<RunRole>(&format!("\"{text}\"")).unwrap(), role);
        }
    }

    #[test]
    fn anything_else_is_refused() {
        for text in [
            "",
            "single",
            "single:",
            "single:fins",
            "check:",
            "check:00",
            "check:1",
            "check:001",
            "check:-1",
            "check:+1",
            "check:x1",
            "Check:01",
            "single:warhead ",
            "mixed:01",
        ] {
            let e = text.parse::<RunRole>().unwrap_err();
            assert_eq!(e.field, "role", "{text:?}");
            assert!(serde_json::from_str::<RunRole>(&format!("{text:?}")).is_err(), "{text:?}");
        }
        assert!(serde_json::from_str::<RunRole>("3").is_err());
    }

    #[test]
    fn the_plan_is_the_singles_then_the_checks_in_order() {
        let checks = [QualityMix::uniform(Quality::High), QualityMix::uniform(Quality::Cp(1.4))];
        let p = plan(&checks);
        assert_eq!(p.len(), 6);
        for (k, step) in STEPS.iter().enumerate() {
            assert_eq!(p[k], (RunRole::Single(*step), single_error_mix(*step)));
            assert_eq!(p[k].1.get(*step), Quality::Low);
        }
        assert_eq!(p[4], (RunRole::Check(1), checks[0]));
        assert_eq!(p[5], (RunRole::Check(2), checks[1]));
        assert_eq!(plan(&[]).len(), 4);
    }
}
