//! Issue 26: a requirement sheet across two conditions (13.7 km and 20 km) of the
//! eight-characteristic example, with range PE ≤ 0.0055 R (1/182) and deflection PE ≤ 0.003 R (1/333), solved on the
//! linear surfaces of the two conditions (static/examples/two-ranges-sheet.json), with the
//! example's cost table and one where lot-matched impulse is dear and the HQ nozzle cheap.
//!
//! Near the rocket's longest range the range barely moves with a tilt (the range is flat in
//! elevation there) while the deflection grows with the time of flight, so the range PE binds at
//! 13.7 km and the deflection PE at 20 km; which of the two costs more to meet depends on the table.

use std::sync::Arc;

use serde_json::Value;
use tolplan::allocation::requirements::{Condition, Requirement, SheetSolution, solve_sheet};
use tolplan::cost::CostTable;
use tolplan::dispersion::linear::build_linear;
use tolplan::dispersion::surface::Surface;
use tolplan::flight::{Aim, FlightOptions, Scenario};
use tolplan::quality::QualityMix;
use tolplan::rocket::Rocket;

fn example(name: &str) -> String {
    std::fs::read_to_string(format!("{}/static/examples/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn surface_at(rocket: &Rocket, range_m: f64) -> Surface {
    let scenario = Scenario { aim: Aim::RangeM(range_m), ..Scenario::default() };
    build_linear(Arc::new(rocket.clone()), &scenario, &FlightOptions::default(), Default::default()).unwrap().surface
}

struct Sheet {
    names: Vec<String>,
    ranges: Vec<f64>,
    surfaces: Vec<Surface>,
    requirements: Vec<Requirement>,
}

impl Sheet {
    fn load() -> Sheet {
        let rocket = Rocket::new(serde_json::from_str(&example("eight-characteristics.json")).unwrap()).unwrap();
        let v: Value = serde_json::from_str(&example("two-ranges-sheet.json")).unwrap();
        let conditions = v["conditions"].as_array().unwrap();
        let names: Vec<String> = conditions.iter().map(|c| c["name"].as_str().unwrap().to_string()).collect();
        let ranges: Vec<f64> = conditions.iter().map(|c| c["range_m"].as_f64().unwrap()).collect();
        let surfaces = ranges.iter().map(|&r| surface_at(&rocket, r)).collect();
        Sheet { names, ranges, surfaces, requirements: serde_json::from_value(v["requirements"].clone()).unwrap() }
    }

    fn conditions(&self, only: Option<usize>) -> Vec<Condition<'_>> {
        (0..self.names.len())
            .filter(|&i| only.is_none_or(|o| o == i))
            .map(|i| Condition { name: &self.names[i], range_m: self.ranges[i], surface: &self.surfaces[i] })
            .collect()
    }

    fn solve(&self, table: &CostTable, only: Option<usize>) -> SheetSolution {
        solve_sheet(&self.conditions(only), table, &QualityMix::new(), &self.requirements).unwrap()
    }
}

fn table(name: &str) -> CostTable {
    serde_json::from_str(&example(name)).unwrap()
}

fn binding(s: &SheetSolution) -> (String, String) {
    let c = s.cells.iter().find(|c| c.binds).unwrap();
    (serde_json::to_value(c.kind).unwrap().as_str().unwrap().to_string(), c.condition.clone())
}

/// The worst ratio of a mix's cells in a solution of all conditions: the mix as `other` chose it,
/// evaluated on `all`'s problem by solving with that mix forced (one level per step).
fn worst_ratio_of(sheet: &Sheet, table: &CostTable, mix: &std::collections::BTreeMap<String, String>) -> f64 {
    let mut forced = table.clone();
    for st in &mut forced.steps {
        st.levels.retain(|l| l.level == mix[&st.step]);
    }
    let s = sheet.solve(&forced, None);
    s.cells.iter().map(|c| c.ratio).fold(0.0, f64::max)
}

#[test]
fn the_binding_condition_changes_with_the_cost_table_and_the_joint_plan_is_proved() {
    let sheet = Sheet::load();
    let mut seen = Vec::new();
    for name in ["eight-characteristics-costs.json", "eight-characteristics-costly-impulse.json"] {
        let t = table(name);
        let joint = sheet.solve(&t, None);
        eprintln!(
            "{name}: {} {:.2} {}, proved {} (lower bound {:.2}, {} nodes), binds {:?}",
            serde_json::to_string(&joint.mix).unwrap(),
            joint.cost,
            joint.currency,
            joint.proved_optimal,
            joint.certificate.lower_bound,
            joint.certificate.nodes_explored,
            binding(&joint)
        );
        for c in &joint.cells {
            eprintln!(
                "  {:?} at {}: predicted {:.2} [{:.2}, {:.2}] m, limit {:.2}, margin {:.2}, optimised {:.2} (shape {:.4}), ratio {:.4}{}",
                c.kind,
                c.condition,
                c.predicted,
                c.predicted_ci95[0],
                c.predicted_ci95[1],
                c.limit,
                c.margin,
                c.optimised_value,
                c.shape_factor,
                c.ratio,
                if c.binds { " BINDS" } else { "" }
            );
        }
        assert!(joint.feasible && joint.proved_optimal && joint.settled, "{name}");
        assert!(joint.cells.iter().all(|c| c.ratio <= 1.0 + 1e-12));
        seen.push(binding(&joint));
    }
    assert_ne!(seen[0], seen[1], "the binding cell is the same for both tables: {seen:?}");
    assert_ne!(seen[0].1, seen[1].1, "the binding condition is the same for both tables: {seen:?}");
}

/// The joint plan against the single-condition optima, on the sheet with the range PE loosened to
/// 0.0066 R (1/152) and the example's table: the optimum of each condition alone misses the other
/// condition, so the joint plan costs more than at least one of them. (On the example's own sheet
/// the 13.7 km optimum happens to meet 20 km too, with a worst ratio of 0.983.)
#[test]
fn each_single_condition_optimum_misses_the_other_condition() {
    let mut sheet = Sheet::load();
    sheet.requirements[0].max_fraction_of_range = Some(0.0066);
    let t = table("eight-characteristics-costs.json");
    let joint = sheet.solve(&t, None);
    assert!(joint.feasible && joint.proved_optimal && joint.settled);
    let mut singles = Vec::new();
    for only in 0..2 {
        let single = sheet.solve(&t, Some(only));
        assert!(single.proved_optimal && single.cost <= joint.cost + 1e-9);
        let worst = worst_ratio_of(&sheet, &t, &single.mix);
        eprintln!("{} alone: {:.2} EUR, worst ratio over both {worst:.4}; joint {:.2} EUR", sheet.names[only], single.cost, joint.cost);
        assert!(worst > 1.0, "the optimum of {} alone meets the other condition too", sheet.names[only]);
        singles.push(single.cost);
    }
    assert!(
        singles.iter().any(|&c| joint.cost > c + 1e-9),
        "the joint plan costs no more than every single optimum: {singles:?} vs {}",
        joint.cost
    );
}
