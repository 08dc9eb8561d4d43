//! Cost tables: for each manufacturing step, the cost per rocket of each quality level (with its Cp).

use serde::{Deserialize, Serialize};

use crate::error::{ValidationError, invalid};
use crate::quality::{STEPS, Step, cp_rule};

/// One quality level of a step and what it costs per rocket.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostLevel {
    pub level: String,
    pub cp: f64,
    pub cost: f64,
}

/// The levels on offer for one step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepCosts {
    pub step: Step,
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
    /// Every step of the rocket once, each with at least one level; level names unique within a
    /// step; Cp in [[`crate::quality::MIN_CP`], [`crate::quality::MAX_CP`]] (what the flight can use); cost finite and ≥ 0.
    pub fn validate(&self) -> Result<(), ValidationError> {
        let c = self.currency.trim();
        if c.is_empty() || c.len() > 12 {
            return invalid("currency", "must be a currency code of 1 to 12 characters");
        }
        for (i, s) in self.steps.iter().enumerate() {
            if self.steps[..i].iter().any(|o| o.step == s.step) {
                return invalid(format!("steps[{i}].step"), format!("{} is listed twice", s.step.name()));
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
                if !(l.cost.is_finite() && l.cost >= 0.0) {
                    return invalid(at("cost"), format!("must be a finite number >= 0 (got {})", crate::error::Shown(l.cost)));
                }
            }
        }
        if let Some(missing) = STEPS.iter().find(|s| !self.steps.iter().any(|o| o.step == **s)) {
            return invalid("steps", format!("the step {} is missing: every step needs its levels", missing.name()));
        }
        Ok(())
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
                {"step": "nozzle", "levels": [{"level": "LQ", "cp": 0.8335, "cost": 40.0}, {"level": "SQ", "cp": 1.165, "cost": 95.0}]}
            ]}"#,
        )
        .unwrap()
    }

    #[test]
    fn accepts_a_complete_table() {
        table().validate().unwrap();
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
        assert_eq!(field(|t| t.steps[1].levels.clear()), "steps[1].levels");
        assert_eq!(field(|t| drop(t.steps.remove(2))), "steps");
        assert_eq!(field(|t| t.steps[1].step = Step::Warhead), "steps[1].step");
        assert_eq!(field(|t| t.currency = String::new()), "currency");
        assert!(serde_json::from_str::<CostTable>(r#"{"currency": "EUR", "steps": [{"step": "fins", "levels": []}]}"#).is_err());
    }

    #[test]
    fn a_cp_the_flight_cannot_use_is_refused_with_the_field() {
        let refused = |cp: f64| {
            let mut t = table();
            t.steps[2].levels[0].cp = cp;
            t.validate().unwrap_err()
        };
        for cp in [5e-324, 0.05, 10.01] {
            let e = refused(cp);
            assert_eq!(e.field, "steps[2].levels[0].cp", "{cp}");
            assert!(e.rule.starts_with("must be between 0.1 and 10"), "{}", e.rule);
        }
        let mut t = table();
        t.steps[2].levels[0].cp = 10.0;
        t.validate().unwrap();
    }
}
