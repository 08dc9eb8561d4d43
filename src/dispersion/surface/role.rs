//! The runs a surface is fitted from and checked against, and the role of each: the baseline (every
//! characteristic perfect, when the scenario has other dispersions), a single-error run per
//! characteristic, then the mixed check plans the caller gives.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::ValidationError;
use crate::quality::{Quality, QualityMix};
use crate::rocket::Characteristic;

/// What a run is for. Written (displayed, parsed, serialised) as `baseline`, `single:<name>`, e.g.
/// `single:warhead`, or `check:NN` with the check's number from 1, at least two digits, e.g.
/// `check:01`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RunRole {
    /// Every characteristic perfect: what the scenario's other dispersions alone give.
    Baseline,
    /// Only this characteristic's error, at low quality, the others perfect. Fits its terms.
    Single(String),
    /// The n-th mixed plan of the checks (1-based). Checks the fit, and fits the pair terms when
    /// the additive model misses.
    Check(usize),
}

impl fmt::Display for RunRole {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunRole::Baseline => write!(f, "baseline"),
            RunRole::Single(name) => write!(f, "single:{name}"),
            RunRole::Check(n) => write!(f, "check:{n:02}"),
        }
    }
}

impl FromStr for RunRole {
    type Err = ValidationError;
    fn from_str(s: &str) -> Result<Self, ValidationError> {
        let refuse = || {
            ValidationError::new(
                "role",
                format!("{s:?} is not a run role: baseline, single:<name> or check:NN (NN from 01, two digits at least)"),
            )
        };
        let role = match s.split_once(':') {
            None if s == "baseline" => RunRole::Baseline,
            Some(("single", name))
                if !name.is_empty() && name.bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_') =>
            {
                RunRole::Single(name.to_string())
            }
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

/// The single-error run of `name`: that characteristic at low quality, the others perfect.
pub fn single_error_mix(list: &[Characteristic], name: &str) -> QualityMix {
    QualityMix::uniform(list, Quality::Perfect).with(name, Quality::Low)
}

/// The runs of a surface: the baseline when `baseline` (a scenario with other dispersions), one
/// single-error run per characteristic in the design's order, then `checks` as `check:01`,
/// `check:02`, … in the order given.
pub fn plan(list: &[Characteristic], baseline: bool, checks: &[QualityMix]) -> Vec<(RunRole, QualityMix)> {
    baseline
        .then(|| (RunRole::Baseline, QualityMix::uniform(list, Quality::Perfect)))
        .into_iter()
        .chain(list.iter().map(|c| (RunRole::Single(c.name.clone()), single_error_mix(list, &c.name))))
        .chain(checks.iter().enumerate().map(|(k, m)| (RunRole::Check(k + 1), m.clone())))
        .collect()
}

/// Check plans for any product: every characteristic at LQ, at SQ and at HQ, then two mixes of
/// custom Cp that cycle through the characteristics (so that no two are at the same Cp in both).
pub fn generic_checks(list: &[Characteristic]) -> Vec<QualityMix> {
    let cycle = |cps: &[f64]| list.iter().enumerate().fold(QualityMix::new(), |m, (k, c)| m.with(&c.name, Quality::Cp(cps[k % cps.len()])));
    vec![
        QualityMix::uniform(list, Quality::Low),
        QualityMix::uniform(list, Quality::Standard),
        QualityMix::uniform(list, Quality::High),
        cycle(&[1.0, 1.4, 0.9, 1.6, 1.2]),
        cycle(&[1.5, 0.9, 1.2, 1.0, 1.3, 0.85]),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rocket::reference_design;

    #[test]
    fn roles_read_and_write_as_strings() {
        for (role, text) in [
            (RunRole::Baseline, "baseline"),
            (RunRole::Single("warhead".into()), "single:warhead"),
            (RunRole::Single("warhead_chamber".into()), "single:warhead_chamber"),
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
            "single:Fins",
            "check:",
            "check:00",
            "check:1",
            "check:001",
            "check:-1",
            "check:x1",
            "Check:01",
            "single:warhead ",
            "mixed:01",
            "baseline:1",
        ] {
            let e = text.parse::<RunRole>().unwrap_err();
            assert_eq!(e.field, "role", "{text:?}");
            assert!(serde_json::from_str::<RunRole>(&format!("{text:?}")).is_err(), "{text:?}");
        }
        assert!(serde_json::from_str::<RunRole>("3").is_err());
    }

    #[test]
    fn the_plan_is_the_baseline_the_singles_then_the_checks_in_order() {
        let list = reference_design().characteristics;
        let checks = [QualityMix::uniform(&list, Quality::High), QualityMix::uniform(&list, Quality::Cp(1.4))];
        let p = plan(&list, false, &checks);
        assert_eq!(p.len(), 6);
        for (k, c) in list.iter().enumerate() {
            assert_eq!(p[k], (RunRole::Single(c.name.clone()), single_error_mix(&list, &c.name)));
            assert_eq!(p[k].1.get(&c.name).unwrap().quality, Quality::Low);
            assert_eq!(p[k].1.len(), 4);
        }
        assert_eq!(p[4], (RunRole::Check(1), checks[0].clone()));
        assert_eq!(p[5], (RunRole::Check(2), checks[1].clone()));
        assert_eq!(plan(&list, false, &[]).len(), 4);
        let with_baseline = plan(&list, true, &[]);
        assert_eq!(with_baseline[0], (RunRole::Baseline, QualityMix::uniform(&list, Quality::Perfect)));
        assert_eq!(with_baseline.len(), 5);
        assert_eq!(generic_checks(&list).len(), 5);
    }
}
