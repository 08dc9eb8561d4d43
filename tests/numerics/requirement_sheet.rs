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
use tolplan::dispersion::stats::empirical::{Estimate, quantile_estimate, share_estimate};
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
                c.limit.unwrap(),
                c.margin.unwrap(),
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

/// Holds `value` (what `said` states) to the flown `truth`: within `tolerance` of it, or its own
/// 95 % interval where that is wider. Prints both; records a failure in `failures`.
fn check_agreement(failures: &mut Vec<String>, what: &str, said: &str, value: f64, truth: &Estimate, tolerance: f64) {
    let allowed = (tolerance * truth.value).max(truth.value - truth.ci95[0]).max(truth.ci95[1] - truth.value);
    eprintln!(
        "{what}: {said} {value:.4}, flown {:.4} [{:.4}, {:.4}] ({:+.2} %, allowed ±{:.2} %)",
        truth.value,
        truth.ci95[0],
        truth.ci95[1],
        100.0 * (value / truth.value - 1.0),
        100.0 * allowed / truth.value
    );
    if (value - truth.value).abs() > allowed {
        failures.push(format!("{what}: {said} {value:.4} vs flown {:.4} (allowed ±{allowed:.4})", truth.value));
    }
}

/// Issue 26, item 6: the CEP and the box probability the surface's model of the impacts gives a
/// mix (40 000 draws of the linear model, the numbers a requirement cell states) against 100 000
/// flown rockets of that mix (the fixtures of statistics_coverage.rs): within 1 % of the flown
/// value, or the flown value's own 95 % interval where that is wider. The flown CEP is about the
/// flown mean point; the box is about the aim point (the ideal rocket's impact), so the flown
/// rockets' own bias is in it, and the model's (none) is not. Met for three of the four fixtures;
/// not for all-LQ (below), where the answer's controlled estimate from the confirming run meets it
/// (the next test).
#[test]
fn the_models_cep_and_box_probability_agree_with_100_000_flown_rockets() {
    let mut failures = Vec::new();
    for name in crate::statistics_coverage::FIXTURES {
        let f = crate::statistics_coverage::fixture(name);
        let p = f.prepared();
        let s = build_linear(Arc::new(p.rocket().clone()), &p.request().scenario, &FlightOptions::default(), Default::default())
            .unwrap()
            .surface;
        let draws = s.model_draws(&f.mix).unwrap();
        let ideal = p.ideal();
        let [vr, vd, _] = draws.sigma;
        let impacts: Vec<[f64; 2]> = f.range_m.iter().zip(&f.drift_m).map(|(&x, &y)| [x, y]).collect();
        let flown = tolplan::dispersion::stats::impact::ImpactStatistic::Cep.estimate(&impacts).unwrap();
        let mut model_cep: Vec<f64> = draws.points.iter().map(|p| p[0].hypot(p[1])).collect();
        let model = quantile_estimate(&mut model_cep, 0.5).unwrap();
        // All-LQ is the most nonlinear mix (the impact departs from linear by some 3 % at 3σ of
        // its nozzle): there the model misses the 1 % (CEP +1.72 %, the ±1σ box −1.25 %, measured
        // 2026-12-24), which this holds to 2 % so that a larger drift still fails. The sheet's
        // verdict states the confirming run's controlled estimate, which is within the 1 % there.
        let tolerance = if name == "all_lq" { 0.02 } else { 0.01 };
        let mut check = |what: String, model: f64, flown: Estimate| {
            check_agreement(&mut failures, &format!("{name} {what}"), "model", model, &flown, tolerance)
        };
        check("CEP (m)".into(), model.value, flown);
        // Boxes of ±1 and ±2 predicted σ about the aim point: about 47 % and 91 % inside.
        for k in [1.0, 2.0] {
            let half = [k * vr.sqrt(), k * vd.sqrt()];
            let inside = |x: f64, y: f64| x.abs() <= half[0] && y.abs() <= half[1];
            let flown_in = f.range_m.iter().zip(&f.drift_m).filter(|&(x, y)| inside(x - ideal.range_m, y - ideal.drift_m)).count();
            let model_in = draws.points.iter().filter(|p| inside(p[0], p[1])).count();
            let model = share_estimate(model_in, draws.points.len()).value;
            check(format!("box ±{k}σ probability"), model, share_estimate(flown_in, f.range_m.len()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Issue 26's CEP and box item: the controlled estimates a sheet's confirming run states
/// ([`LinearPredictor::control_statistics`], tolplan::dispersion::stats::impact) from 1000 rockets,
/// T(flown) − T(predicted, same rockets) + T(predicted, 200 000 draws no rocket flew), against the
/// same 100 000 flown rockets as the model's test above: within 1 % (or the flown interval) on all
/// four fixtures, all-LQ included, where the model alone misses by 1.7 %. The statistic T is the one
/// a cell states (the median distance from the mean point; the share inside a box about the mean
/// point). Each controlled interval, and that of the 95 % ellipse's area, also holds the 100 000
/// rockets' value, with the control used.
#[test]
fn a_confirming_runs_controlled_cep_and_box_probability_agree_with_100_000_flown_rockets() {
    use tolplan::dispersion::linear::LinearPredictor;
    use tolplan::dispersion::stats::impact::ImpactStatistic;
    const RUN: usize = 1000;
    let mut failures = Vec::new();
    for name in crate::statistics_coverage::FIXTURES {
        let f = crate::statistics_coverage::fixture(name);
        let p = f.prepared();
        let lin = build_linear(Arc::new(p.rocket().clone()), &p.request().scenario, &FlightOptions::default(), Default::default()).unwrap();
        let predictor = LinearPredictor::new(&p, &lin.sensitivities);
        let flown: Vec<[f64; 2]> = f.range_m.iter().zip(&f.drift_m).map(|(&r, &d)| [r, d]).collect();
        // The boxes of the model's test: ±1 and ±2 of the model's σ about the mean point.
        let [vr, vd, _] = lin.surface.model_draws(&f.mix).unwrap().sigma;
        let mut statistics = vec![ImpactStatistic::Cep, ImpactStatistic::Ellipse95Area];
        statistics.extend([1.0, 2.0].map(|k| ImpactStatistic::Box { half_m: [k * vr.sqrt(), k * vd.sqrt()], bias_m: [0.0; 2] }));
        let (range, drift) = (&f.range_m[..RUN], &f.drift_m[..RUN]);
        let unflown = predictor.unflown(&p);
        let result = predictor.control_statistics(&p, p.prefix_result(range, drift).unwrap(), range, drift, &statistics, &unflown);
        assert_eq!(result.controlled_statistics.len(), statistics.len(), "{name}");
        let said = format!("controlled from {RUN}");
        for c in &result.controlled_statistics {
            let what = format!("{name} {:?}", c.statistic);
            let truth = c.statistic.estimate(&flown).unwrap();
            if c.statistic == ImpactStatistic::Ellipse95Area {
                // A tail quantile: the control narrows its interval less (to ±1.8–2.7 %), and the
                // issue's 1 % is for the CEP and the boxes. Held to its interval below; measured
                // −1.30, +2.25, −1.38 and +0.94 % (2026-12-25).
                eprintln!("{what}: {said} {:.1}, flown {:.1} ({:+.2} %)", c.value, truth.value, 100.0 * (c.value / truth.value - 1.0));
            } else {
                check_agreement(&mut failures, &what, &said, c.value, &truth, 0.01);
            }
            let (width, plain) = (c.ci95[1] - c.ci95[0], c.plain.ci95[1] - c.plain.ci95[0]);
            eprintln!("  interval [{:.4}, {:.4}], {:.0} % of the plain one's width", c.ci95[0], c.ci95[1], 100.0 * width / plain);
            if !(c.control_used && c.ci95[0] <= truth.value && truth.value <= c.ci95[1]) {
                failures.push(format!("{what}: interval {:?} (control used {}) against flown {}", c.ci95, c.control_used, truth.value));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Every mix of a table with its cost and whole quality mix (the oracle's enumeration, by the
/// quality types rather than the allocation's problem).
fn every_mix(t: &CostTable) -> Vec<(f64, QualityMix)> {
    use tolplan::quality::{Centring, Quality, QualitySpec};
    let mut out = vec![(0.0, QualityMix::new())];
    for st in &t.steps {
        out = out
            .into_iter()
            .flat_map(|(cost, mix)| {
                st.levels.iter().map(move |l| {
                    let spec = QualitySpec { quality: Quality::Cp(l.cp), centring: l.cpk.map_or(Centring::Centred, Centring::Cpk) };
                    (cost + l.cost, mix.clone().with(&st.step, spec))
                })
            })
            .collect();
    }
    out
}

/// Issue 26: the dual plan's optimum is the best of a full enumeration, on the reference design
/// (the paper's area at 13.7 km, 81 mixes) and the eight-characteristic example (the worst range σ
/// over 13.7 and 20 km, 14 580 mixes), for three budgets each. Both
/// measures have no shape factor, so the enumeration evaluates exactly what the plan optimises,
/// from the surfaces' predictions.
#[test]
fn the_best_precision_for_a_budget_is_the_best_of_every_mix() {
    use tolplan::allocation::requirements::{RequirementKind, best_precision};
    let reference = Rocket::reference();
    let eight = Rocket::new(serde_json::from_str(&example("eight-characteristics.json")).unwrap()).unwrap();
    let cases: [(Rocket, &str, Vec<f64>, RequirementKind); 2] = [
        (reference, "cost-table.json", vec![13_700.0], RequirementKind::PaperArea),
        (eight, "eight-characteristics-costs.json", vec![13_700.0, 20_000.0], RequirementKind::SdRange),
    ];
    for (rocket, table_name, ranges, kind) in cases {
        let t = table(table_name);
        let surfaces: Vec<Surface> = ranges.iter().map(|&r| surface_at(&rocket, r)).collect();
        let names: Vec<String> = ranges.iter().map(|r| format!("{r} m")).collect();
        let conditions: Vec<Condition> =
            (0..ranges.len()).map(|i| Condition { name: &names[i], range_m: ranges[i], surface: &surfaces[i] }).collect();
        let value = |mix: &QualityMix| {
            surfaces
                .iter()
                .map(|s| {
                    let (vr, vd, _) = s.predict(mix);
                    match kind {
                        RequirementKind::PaperArea => {
                            let k = tolplan::dispersion::stats::prediction_factor(s.n);
                            std::f64::consts::PI * k * k * (vr * vd).sqrt()
                        }
                        _ => vr.sqrt(),
                    }
                })
                .fold(0.0, f64::max)
        };
        let all = every_mix(&t);
        let (lo, hi) = all.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), (c, _)| (lo.min(*c), hi.max(*c)));
        for q in [0.25, 0.5, 0.75] {
            let budget = lo + q * (hi - lo);
            let want = all.iter().filter(|(c, _)| *c <= budget).map(|(_, m)| value(m)).fold(f64::INFINITY, f64::min);
            let got = best_precision(&conditions, &t, &QualityMix::new(), &Requirement::of(kind), budget).unwrap();
            let best = got.best.as_ref().unwrap();
            eprintln!(
                "{table_name} budget {budget:.2}: best {:.4} at {:.2} ({} mixes enumerated: {want:.4}); +5 % {:?}, +10 % {:?}",
                best.worst_ratio,
                best.cost,
                all.len(),
                got.more_budget[0].worst_value,
                got.more_budget[1].worst_value
            );
            assert!(got.proved_optimal && best.cost <= budget);
            assert!((best.worst_ratio - want).abs() <= 1e-9 * want, "{table_name} budget {budget}: {} vs {want}", best.worst_ratio);
            assert!(got.more_budget.iter().all(|m| m.worst_value.unwrap() <= best.worst_ratio * (1.0 + 1e-12)));
        }
    }
}
