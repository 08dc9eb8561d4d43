//! One full 13.7 km trajectory of the reference rocket, in release mode: the cost that every
//! Monte Carlo sample pays. Run with `cargo bench --bench trajectory`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tolplan::flight::model::{FlightState, G6dof};
use tolplan::flight::nonrolling;
use tolplan::flight::{Environment, FlightOptions, Method, Scenario, fly, qe_for_range};
use tolplan::rocket::{Imperfections, Misalignment, Rocket};

fn imperfect() -> Imperfections {
    Imperfections::paper([
        Misalignment::from_deg(0.2, 10.0),
        Misalignment::from_deg(0.132, 100.0),
        Misalignment::from_deg(0.132, 220.0),
        Misalignment::from_deg(0.046, 300.0),
    ])
}

fn trajectory(c: &mut Criterion) {
    let rocket = Rocket::reference();
    let env = Environment::new(&Scenario::default()).unwrap();
    let opts = FlightOptions::default();
    let qe = qe_for_range(&rocket, &env, 13_700.0, &opts).unwrap();
    let mut group = c.benchmark_group("trajectory_13_7_km");
    for (name, imp, method) in [
        ("ideal_dop853", Imperfections::none(), Method::Dop853),
        ("imperfect_dop853", imperfect(), Method::Dop853),
        ("imperfect_dopri5", imperfect(), Method::Dopri5),
    ] {
        let o = FlightOptions { method, ..opts };
        group.bench_function(name, |b| b.iter(|| fly(black_box(&rocket), black_box(&imp), &env, qe, &o).unwrap().impact));
    }
    group.finish();

    // The right-hand side alone, in coasting flight, for per-evaluation cost.
    let model = G6dof::new(&rocket, rocket.assemble(&imperfect()), &env, qe);
    let h = model.body.mass_state(5.0).inertia_kg_m2 * nalgebra::Vector3::new(80.0, 0.1, -0.05);
    let x = FlightState::from_column_slice(&[0.786, 0.0, 900.0, 600.0, 0.5, -0.3, h.x, h.y, h.z, 12.0, 0.3, 0.01]);
    c.bench_function("g6dof_rhs", |b| b.iter(|| model.derivatives(black_box(5.0), black_box(&x))));
    // The same in the solver's non-rolling coordinates (the rotation in and out included).
    let n = nonrolling::from_body(&x);
    c.bench_function("g6dof_rhs_nonrolling", |b| b.iter(|| nonrolling::derivatives(&model, black_box(5.0), black_box(&n))));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(60);
    targets = trajectory
}
criterion_main!(benches);
