//! The paper's nine Monte Carlo cases (Table 4) and its DOE (Tables 5–6, [`doe`](mod@doe)), run with our
//! model and set beside the published figures; the calibration searches against the paper's and the
//! firing tables' figures ([`calibration`]), and of any design to the engineer's own firing table
//! ([`firing_table`]); the cases' scatters as SVG ([`svg`]).
//!
//! This module sits on top of the core: it imports the rocket, the flight and the dispersion, and
//! none of them imports it.

pub mod calibration;
pub mod doe;
pub mod firing_table;
pub mod svg;

pub use doe::{DOE_FACTORS, DOE_LEVELS, Doe, doe, largest_factor};

use std::sync::atomic::AtomicBool;

use serde::Serialize;

use crate::dispersion::stats::prediction_factor;
use crate::dispersion::{Dispersion, EvaluationError, EvaluationRequest, ImpactSample, evaluate};
use crate::flight::{FlightOptions, Scenario};
use crate::quality::{Quality, QualityMix};
use crate::rocket::Rocket;

/// A case of Table 4 with its published prediction intervals and area.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperCase {
    pub case: u32,
    pub label: &'static str,
    pub mix: QualityMix,
    pub pi_range_m: [f64; 2],
    pub pi_drift_m: [f64; 2],
    pub area_m2: f64,
}

impl PaperCase {
    /// The published standard deviations, from the prediction-interval half-widths divided by
    /// t(0.975, 999)·√(1 + 1/1000) = 1.9633.
    pub fn sigma_m(&self) -> (f64, f64) {
        let k = prediction_factor(1000);
        ((self.pi_range_m[1] - self.pi_range_m[0]) / (2.0 * k), (self.pi_drift_m[1] - self.pi_drift_m[0]) / (2.0 * k))
    }
}

/// The paper's four characteristics' names, in its order (the reference design's).
pub const PAPER_CHARACTERISTICS: [&str; 4] = ["warhead", "warhead_chamber", "propellant", "nozzle"];

fn mix(others: Quality, nozzle: Quality) -> QualityMix {
    let m = PAPER_CHARACTERISTICS[..3].iter().fold(QualityMix::new(), |m, n| m.with(n, others));
    m.with("nozzle", nozzle)
}

/// A mix of custom Cp for the four, in the paper's order.
fn cps(cp: [f64; 4]) -> QualityMix {
    PAPER_CHARACTERISTICS.iter().zip(cp).fold(QualityMix::new(), |m, (n, c)| m.with(n, Quality::Cp(c)))
}

/// Table 4 of the paper.
pub fn paper_cases() -> [PaperCase; 9] {
    use Quality::*;
    let c = |case, label, mix, r0, r1, d0, d1, area_m2| PaperCase { case, label, mix, pi_range_m: [r0, r1], pi_drift_m: [d0, d1], area_m2 };
    [
        c(1, "All LQ", mix(Low, Low), 13_458.0, 13_944.7, -141.6, 140.8, 107_948.3),
        c(2, "All SQ", mix(Standard, Standard), 13_521.7, 13_868.6, -96.9, 98.6, 53_264.9),
        c(3, "All HQ", mix(High, High), 13_590.3, 13_806.8, -67.8, 65.4, 22_649.2),
        c(4, "Nozzle LQ, others SQ", mix(Standard, Low), 13_459.9, 13_936.3, -133.2, 135.4, 100_500.4),
        c(5, "Nozzle LQ, others HQ", mix(High, Low), 13_460.9, 13_920.8, -132.9, 132.8, 95_972.1),
        c(6, "Nozzle LQ, no other errors", mix(Perfect, Low), 13_469.5, 13_926.8, -130.3, 129.8, 93_418.2),
        c(7, "No nozzle error, others LQ", mix(Low, Perfect), 13_611.5, 13_787.7, -52.3, 53.9, 14_696.7),
        c(8, "No nozzle error, others SQ", mix(Standard, Perfect), 13_637.5, 13_759.7, -37.8, 38.9, 7_361.4),
        c(9, "No nozzle error, others HQ", mix(High, Perfect), 13_660.4, 13_741.9, -23.9, 22.8, 2_989.3),
    ]
}

/// The mixed plans that check a dispersion surface, in this order: the paper's Cases 1–5 and 7–9
/// (Case 6 has the nozzle error alone, which a single-error run already covers), then two plans
/// with custom Cp, so that the check is not only on the three levels.
pub fn surface_check_plans() -> Vec<QualityMix> {
    let mut checks: Vec<QualityMix> = paper_cases().iter().filter(|c| c.case != 6).map(|c| c.mix.clone()).collect();
    checks.push(cps([1.0, 1.4, 0.9, 1.6]));
    checks.push(cps([1.5, 0.9, 1.2, 1.0]));
    checks
}

/// One case as flown.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    pub paper: PaperCase,
    pub dispersion: Dispersion,
    #[serde(skip)]
    pub impacts: Vec<ImpactSample>,
}

/// Runs the nine cases with `samples` rockets each and seed `seed`; `progress(case, done)`.
pub fn run_cases(
    rocket: &Rocket,
    samples: u64,
    seed: u64,
    opts: &FlightOptions,
    progress: &(dyn Fn(u32, u64) + Sync),
) -> Result<Vec<CaseResult>, EvaluationError> {
    let cancel = AtomicBool::new(false);
    paper_cases()
        .into_iter()
        .map(|paper| {
            let req = EvaluationRequest { scenario: Scenario::default(), mix: paper.mix.clone(), samples, seed };
            let e = evaluate(rocket, &req, opts, &|done| progress(paper.case, done), &cancel)?;
            Ok(CaseResult { paper, dispersion: e.dispersion, impacts: e.impacts })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dispersion::surface::{RunRole, plan};

    #[test]
    fn the_surface_is_checked_against_the_same_ten_plans_as_before() {
        let list = crate::rocket::reference_design().characteristics;
        let text: Vec<String> = plan(&list, false, &surface_check_plans()).iter().map(|(role, mix)| format!("{role} {mix}")).collect();
        assert_eq!(
            text,
            [
                "single:warhead nozzle=none,propellant=none,warhead=LQ,warhead_chamber=none",
                "single:warhead_chamber nozzle=none,propellant=none,warhead=none,warhead_chamber=LQ",
                "single:propellant nozzle=none,propellant=LQ,warhead=none,warhead_chamber=none",
                "single:nozzle nozzle=LQ,propellant=none,warhead=none,warhead_chamber=none",
                "check:01 nozzle=LQ,propellant=LQ,warhead=LQ,warhead_chamber=LQ",
                "check:02 nozzle=SQ,propellant=SQ,warhead=SQ,warhead_chamber=SQ",
                "check:03 nozzle=HQ,propellant=HQ,warhead=HQ,warhead_chamber=HQ",
                "check:04 nozzle=LQ,propellant=SQ,warhead=SQ,warhead_chamber=SQ",
                "check:05 nozzle=LQ,propellant=HQ,warhead=HQ,warhead_chamber=HQ",
                "check:06 nozzle=none,propellant=LQ,warhead=LQ,warhead_chamber=LQ",
                "check:07 nozzle=none,propellant=SQ,warhead=SQ,warhead_chamber=SQ",
                "check:08 nozzle=none,propellant=HQ,warhead=HQ,warhead_chamber=HQ",
                "check:09 nozzle=1.6,propellant=0.9,warhead=1,warhead_chamber=1.4",
                "check:10 nozzle=1,propellant=1.2,warhead=1.5,warhead_chamber=0.9",
            ]
        );
        assert_eq!(plan(&list, false, &surface_check_plans())[13].0, RunRole::Check(10));
    }
}
