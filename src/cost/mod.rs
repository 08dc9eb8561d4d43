//! Cost tables: for each characteristic a table prices, the cost per rocket of each quality level
//! (its Cp, and its Cpk when the process is not centred). A table names characteristics as designs
//! do; which design it prices is the goal's (a characteristic the table leaves out is held at a
//! quality the goal gives).

mod csv;

pub use self::csv::{from_csv, to_csv};

use serde::{Deserialize, Serialize};

use crate::error::{Shown, ValidationError, invalid};
use crate::quality::cp_rule;

/// One quality level of a characteristic and what it costs per rocket.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostLevel {
    pub level: String,
    pub cp: f64,
    /// Cpk of the level, when its process is not centred (0 < Cpk ≤ Cp); centred when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cpk: Option<f64>,
    pub cost: f64,
}

/// The levels on offer for one characteristic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepCosts {
    /// The characteristic's name, as the design lists it.
    pub step: String,
    pub levels: Vec<CostLevel>,
}

/// A cost table, e.g. `{"currency": "EUR", "steps": [{"step": "nozzle", "levels": [{"level": "LQ",
/// "cp": 0.8335, "cost": 40.0}, ...]}, ...]}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostTable {
    pub currency: String,
    pub steps: Vec<StepCosts>,
}

impl CostTable {
    /// At least one characteristic, each once with at least one level; names as designs spell them;
    /// level names unique within a characteristic; Cp in [[`crate::quality::MIN_CP`],
    /// [`crate::quality::MAX_CP`]] (what the flight can use), Cpk in (0, Cp]; cost finite and ≥ 0.
    pub fn validate(&self) -> Result<(), ValidationError> {
        let c = self.currency.trim();
        if c.is_empty() || c.chars().count() > 12 {
            return invalid("currency", "must be a currency code of 1 to 12 characters");
        }
        if self.steps.is_empty() {
            return invalid("steps", "must price at least one characteristic");
        }
        for (i, s) in self.steps.iter().enumerate() {
            let name_ok = !s.step.is_empty()
                && s.step.len() <= 64
                && s.step.bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_');
            if !name_ok {
                return invalid(format!("steps[{i}].step"), "must be a characteristic's name: 1 to 64 characters of a-z, 0-9 and _");
            }
            if self.steps[..i].iter().any(|o| o.step == s.step) {
                return invalid(format!("steps[{i}].step"), format!("{} is listed twice", s.step));
            }
            if s.levels.is_empty() {
                return invalid(format!("steps[{i}].levels"), "must list at least one quality level");
            }
            for (j, l) in s.levels.iter().enumerate() {
                let at = |f: &str| format!("steps[{i}].levels[{j}].{f}");
                if l.level.trim().is_empty() {
                    return invalid(at("level"), "must not be empty");
                }
                if s.levels[..j].iter().any(|o| o.level == l.level) {
                    return invalid(at("level"), format!("{:?} is listed twice", l.level));
                }
                if let Err(rule) = cp_rule(l.cp) {
                    return invalid(at("cp"), rule);
                }
                if let Some(k) = l.cpk
                    && !(k.is_finite() && k > 0.0 && k <= l.cp)
                {
                    return invalid(at("cpk"), format!("must be above 0 and at most the level's Cp = {} (got {})", l.cp, Shown(k)));
                }
                if !(l.cost.is_finite() && l.cost >= 0.0) {
                    return invalid(at("cost"), format!("must be a finite number >= 0 (got {})", Shown(l.cost)));
                }
            }
        }
        Ok(())
    }

    /// The levels of characteristic `name`, if the table prices it.
    pub fn levels(&self, name: &str) -> Option<&[CostLevel]> {
        self.steps.iter().find(|s| s.step == name).map(|s| s.levels.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> CostTable {
        serde_json::from_str(
            r#"{"currency": "EUR", "steps": [
                {"step": "warhead", "levels": [{"level": "LQ", "cp": 0.8335, "cost": 10}, {"level": "HQ", "cp": 1.835, "cost": 30}]},
                {"step": "warhead_chamber", "levels": [{"level": "SQ", "cp": 1.165, "cost": 5}]},
                {"step": "propellant", "levels": [{"level": "SQ", "cp": 1.165, "cost": 5}]},
                {"step": "nozzle", "levels": [{"level": "LQ", "cp": 0.8335, "cost": 40.0}, {"level": "SQ", "cp": 1.165, "cpk": 1.0, "cost": 95.0}]}
            ]}"#,
        )
        .unwrap()
    }

    #[test]
    fn accepts_a_table_of_any_characteristics() {
        table().validate().unwrap();
        let mut t = table();
        t.steps[1].step = "fin_alignment".into();
        t.validate().unwrap();
        assert_eq!(table().levels("nozzle").unwrap()[1].cpk, Some(1.0));
        assert!(table().levels("fin_cant").is_none());
    }

    #[test]
    fn refuses_bad_tables_with_the_field() {
        let field = |edit: fn(&mut CostTable)| {
            let mut t = table();
            edit(&mut t);
            t.validate().unwrap_err().field
        };
        assert_eq!(field(|t| t.steps[3].levels[1].cost = -1.0), "steps[3].levels[1].cost");
        assert_eq!(field(|t| t.steps[3].levels[1].cost = f64::INFINITY), "steps[3].levels[1].cost");
        assert_eq!(field(|t| t.steps[0].levels[0].cp = 0.0), "steps[0].levels[0].cp");
        assert_eq!(field(|t| t.steps[3].levels[1].cpk = Some(1.2)), "steps[3].levels[1].cpk");
        assert_eq!(field(|t| t.steps[3].levels[1].cpk = Some(0.0)), "steps[3].levels[1].cpk");
        assert_eq!(field(|t| t.steps[1].levels.clear()), "steps[1].levels");
        assert_eq!(field(|t| t.steps.clear()), "steps");
        assert_eq!(field(|t| t.steps[1].step = "warhead".into()), "steps[1].step");
        assert_eq!(field(|t| t.steps[1].step = "Fin Alignment".into()), "steps[1].step");
        assert_eq!(field(|t| t.currency = String::new()), "currency");
        assert!(serde_json::from_str::<CostTable>(r#"{"currency": "EUR", "steps": [{"step": "fins", "levels": [], "x": 1}]}"#).is_err());
    }

    #[test]
    fn a_cp_the_flight_cannot_use_is_refused_with_the_level() {
        for cp in [5e-324, 0.05, 10.5, 1e300] {
            let mut t = table();
            t.steps[2].levels[0].cp = cp;
            let e = t.validate().unwrap_err();
            assert_eq!(e.field, "steps[2].levels[0].cp", "{cp}");
        }
    }
}
