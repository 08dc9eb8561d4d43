//! Monte Carlo throughput: a 1000-rocket case (the paper's Case 1, all low quality) on one and two
//! threads. Run with `cargo bench --bench monte_carlo`; criterion reports rockets per second.

use std::sync::atomic::AtomicBool;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::sync::Arc;

use tolplan::dispersion::{EvaluationRequest, Prepared};
use tolplan::flight::{FlightOptions, Scenario};
use tolplan::quality::{Quality, QualityMix};
use tolplan::rocket::Rocket;

const SAMPLES: u64 = 1000;

fn monte_carlo(c: &mut Criterion) {
    let rocket = Arc::new(Rocket::reference());
    let mix = QualityMix::uniform(&rocket.characteristics, Quality::Low);
    let request = EvaluationRequest { scenario: Scenario::default(), mix, samples: SAMPLES, seed: 1 };
    let prepared = Prepared::new(rocket, request, FlightOptions::default()).unwrap();
    let cancel = AtomicBool::new(false);
    let mut group = c.benchmark_group("case_1_1000_rockets");
    group.throughput(Throughput::Elements(SAMPLES));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        group.bench_function(format!("{threads}_threads"), |b| {
            b.iter(|| pool.install(|| prepared.run(0..SAMPLES, &|_| {}, &cancel).unwrap()))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = monte_carlo
}
criterion_main!(benches);
