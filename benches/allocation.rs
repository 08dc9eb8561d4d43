//! The optimiser's time: the synthetic 12 steps × 5 levels problem solved to proven optimality
//! (target < 1 s), and the reference rocket's 4 × 3 goal with its surface already fitted (the
//! cached case; target < 20 ms), both as the whole answer (certificate, runner-up, marginals,
//! continuous optimum, trade-off curve) and as the branch and bound alone.

use criterion::{Criterion, criterion_group, criterion_main};
use tolplan::allocation::goal::{AreaKind, GoalSpec, solve_goal};
use tolplan::allocation::plan::solve;
use tolplan::allocation::search::{Options, branch_and_bound};
use tolplan::allocation::synthetic::fixed_size;
use tolplan::cost::CostTable;
use tolplan::dispersion::surface::build;
use tolplan::flight::{FlightOptions, Scenario};
use tolplan::rocket::Rocket;

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("allocation");
    g.sample_size(20);
    let synthetic = fixed_size(1, 12, 5);
    assert!(branch_and_bound(&synthetic, Options::default()).certificate.proved_optimal);
    g.bench_function("12x5 branch and bound", |b| b.iter(|| branch_and_bound(&synthetic, Options::default())));
    g.bench_function("12x5 whole plan", |b| b.iter(|| solve(&synthetic, Options::default())));

    // The reference rocket's surface, fitted once (200 rockets per run, outside the timing).
    let rocket = Rocket::reference();
    let surface = build(&rocket, &Scenario::default(), 200, 1, &[], &FlightOptions::default(), &|_, _| {}).unwrap().surface;
    let table: CostTable = serde_json::from_str(include_str!("../static/examples/cost-table.json")).unwrap();
    let goal = GoalSpec { target_area_m2: 60_000.0, area_kind: AreaKind::Paper, confidence: None, held: Default::default() };
    g.bench_function("4x3 reference goal, cached surface", |b| b.iter(|| solve_goal(&surface, &table, &goal).unwrap()));
    g.finish();
}

criterion_group!(allocation, benches);
criterion_main!(allocation);
