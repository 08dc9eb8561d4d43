//! Monte Carlo throughput: a 1000-rocket case (the paper's Case 1, all low quality) on one and two
//! threads. Run with `cargo bench --bench monte_carlo`; criterion reports rockets per second.

use std::sync::atomic::AtomicBool;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use tolplan::dispersion::{MonteCarlo, run};
use tolplan::flight::{Environment, FlightOptions, Scenario, qe_for_range};
use tolplan::quality::{Quality, QualityMix};
use tolplan::rocket::Rocket;

const SAMPLES: u64 = 1000;

fn monte_carlo(c: &mut Criterion) {
    let rocket = Rocket::reference();
    let env = Environment::new(&Scenario::default()).unwrap();
    let options = FlightOptions::default();
    let qe_rad = qe_for_range(&rocket, &env, 13_700.0, &options).unwrap();
    let mix = QualityMix::uniform(Quality::Low);
    let mc = MonteCarlo { rocket: &rocket, env: &env, qe_rad, sigmas_rad: mix.sigmas_rad(), shifts_rad: [0.0; 4], seed: 1, options };
    let cancel = AtomicBool::new(false);
    let mut group = c.benchmark_group("case_1_1000_rockets");
    group.throughput(Throughput::Elements(SAMPLES));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        group.bench_function(format!("{threads}_threads"), |b| b.iter(|| pool.install(|| run(&mc, 0..SAMPLES, &|_| {}, &cancel).unwrap())));
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = monte_carlo
}
criterion_main!(benches);
