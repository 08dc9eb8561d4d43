//! The dispersion surface of the reference rocket against direct Monte Carlo runs, and what the
//! optimiser makes of it (issue 5): the paper's lesson — raise the nozzle first — must follow from
//! the flights and the costs, not be written in.

use std::sync::OnceLock;

use tolplan::allocation::goal::{AreaKind, GoalSpec, solve_goal};
use tolplan::cost::CostTable;
use tolplan::dispersion::surface::{CheckedSurface, build};
use tolplan::flight::{FlightOptions, Scenario};
use tolplan::paper::{paper_cases, surface_check_plans};
use tolplan::rocket::Rocket;

/// The surface at 1000 rockets per run, seed 1, with its ten checks: 14 000 flights, shared by the
/// tests of this file.
fn surface() -> &'static CheckedSurface {
    static S: OnceLock<CheckedSurface> = OnceLock::new();
    S.get_or_init(|| {
        let rocket = Rocket::reference();
        build(&rocket, &Scenario::default(), 1000, 1, &surface_check_plans(), &FlightOptions::default(), &|_, _| {}).unwrap()
    })
}

#[test]
fn the_surface_predicts_ten_mixed_plans_within_five_percent() {
    let s = surface();
    assert_eq!(s.checks.len(), 10);
    eprintln!("| mix | direct area m² | surface m² | residual |");
    for c in &s.checks {
        eprintln!("| {} | {:.0} | {:.0} | {:+.2} % |", c.mix, c.direct_area_m2, c.predicted_area_m2, 100.0 * c.residual);
    }
    for c in &s.checks {
        assert!(c.residual.abs() < 0.05, "{}: residual {:+.2} %", c.mix, 100.0 * c.residual);
    }
}

fn table(nozzle: [f64; 3], others: [f64; 3]) -> CostTable {
    let levels = |c: [f64; 3]| {
        format!(
            r#"[{{"level": "LQ", "cp": 0.8335, "cost": {}}}, {{"level": "SQ", "cp": 1.165, "cost": {}}}, {{"level": "HQ", "cp": 1.835, "cost": {}}}]"#,
            c[0], c[1], c[2]
        )
    };
    let steps: Vec<String> = ["warhead", "warhead_chamber", "propellant"]
        .iter()
        .map(|s| format!(r#"{{"step": "{s}", "levels": {}}}"#, levels(others)))
        .chain(std::iter::once(format!(r#"{{"step": "nozzle", "levels": {}}}"#, levels(nozzle))))
        .collect();
    serde_json::from_str(&format!(r#"{{"currency": "EUR", "steps": [{}]}}"#, steps.join(","))).unwrap()
}

#[test]
fn a_dear_nozzle_is_still_raised_first() {
    let cases = paper_cases();
    // Between the paper's Case 2 (all SQ, 53 265 m²) and Case 4 (nozzle LQ, others SQ, 100 500 m²).
    let target = 0.5 * (cases[1].area_m2 + cases[3].area_m2);
    // The nozzle's quality is dear, the others cheap.
    let t = table([40.0, 400.0, 1200.0], [1.0, 2.0, 3.0]);
    let goal = GoalSpec { target_area_m2: target, area_kind: AreaKind::Paper, confidence: None, held: Default::default() };
    let sol = solve_goal(&surface().surface, &t, &goal).unwrap();
    assert!(sol.feasible && sol.proved_optimal);
    assert_ne!(sol.mix["nozzle"], "LQ", "{:?}", sol.mix);
    assert!(sol.area_m2 <= target);
    // The cheapest mix that meets a target is on the trade-off curve, with the same area.
    let on_curve = sol.tradeoff.as_ref().unwrap().iter().find(|p| p.mix == sol.mix).expect("the chosen mix is non-dominated");
    assert!((on_curve.area_m2 - sol.area_m2).abs() <= 1e-9 * sol.area_m2 && on_curve.cost == sol.cost);
    // Raising every other step to HQ with the nozzle at LQ does not meet the target: buying the
    // cheap steps cannot stand in for the nozzle.
    let all_but_nozzle =
        sol.tradeoff.as_ref().unwrap().iter().find(|p| p.mix["nozzle"] == "LQ" && p.mix.values().filter(|l| *l == "HQ").count() == 3);
    assert!(all_but_nozzle.is_none_or(|p| p.area_m2 > target));
    // With the confidence bound required the mix costs at least as much.
    let sure = solve_goal(&surface().surface, &t, &GoalSpec { confidence: Some(0.95), ..goal }).unwrap();
    assert!(sure.cost >= sol.cost && sure.constrained_area_m2 <= target);
}
