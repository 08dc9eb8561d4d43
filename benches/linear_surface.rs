//! The linear surface's cost (issue targets on one core: under 50 ms for the reference rocket,
//! under 150 ms for the eight-characteristic example), as the derivatives alone (at most 4N + 1
//! flights, the ideal one laying the launcher) and with the 3σ linearity check; and the time from
//! `POST /api/optimisations` on a design the service has never seen to its confirmed solution, the
//! confirming run included: sized to the goal's precision (issue 29's target: ≤ 0.4 s on this
//! 2-core machine), and flying all its 1000 rockets, as before, for the ratio on the day's machine.
//!
//! The builds run in a one-thread rayon pool; the service uses rayon's global pool (both cores).

use std::sync::Arc;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use tolplan::dispersion::linear::{LinearOptions, build_linear};
use tolplan::flight::{FlightOptions, Scenario};
use tolplan::rocket::{Rocket, RocketDesign};

fn builds(c: &mut Criterion) {
    let one_core = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let mut g = c.benchmark_group("linear surface, one core");
    g.sample_size(20);
    let eight: RocketDesign = serde_json::from_str(include_str!("../static/examples/eight-characteristics.json")).unwrap();
    for (name, rocket) in [("reference", Rocket::reference()), ("eight characteristics", Rocket::new(eight).unwrap())] {
        let rocket = Arc::new(rocket);
        let scenario = Scenario::default();
        let opts = FlightOptions::default();
        let derivatives = LinearOptions { check: false, ..LinearOptions::default() };
        let lin = build_linear(rocket.clone(), &scenario, &opts, LinearOptions::default()).unwrap();
        eprintln!("{name}: {} flights for the derivatives, {} more for the check", lin.flights_sensitivities, lin.flights_check);
        g.bench_function(format!("{name}: derivatives"), |b| {
            b.iter(|| one_core.install(|| build_linear(rocket.clone(), &scenario, &opts, derivatives).unwrap()))
        });
        g.bench_function(format!("{name}: derivatives and check"), |b| {
            b.iter(|| one_core.install(|| build_linear(rocket.clone(), &scenario, &opts, LinearOptions::default()).unwrap()))
        });
    }
    g.finish();
}

/// Posts a new design (the reference under a new name each iteration: the caches key on the whole
/// design, so nothing is cached) and a goal on it, and reads the goal until its confirming run
/// is done.
fn post_to_confirmed(c: &mut Criterion) {
    let rt = tokio::runtime::Runtime::new().unwrap();
    let dir = std::env::temp_dir().join(format!("tolplan-bench-linear-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let base = rt.block_on(async {
        let config = tolplan::service::ServeConfig {
            bind: "127.0.0.1:0".parse().unwrap(),
            db: dir.join("bench.db"),
            workers: 1,
            token: None,
            cors_origins: vec![],
            static_dir: None,
            max_queue: 1000,
            lease_s: tolplan::runtime::worker::DEFAULT_LEASE_S,
            batch_samples: tolplan::store::batches::DEFAULT_BATCH_SAMPLES as u64,
            nightly_at: None,
            max_connections: None,
            header_timeout_s: tolplan::service::listener::DEFAULT_HEADER_TIMEOUT_S,
            shutdown_grace_s: tolplan::service::listener::DEFAULT_SHUTDOWN_GRACE_S,
            db_timeout_s: tolplan::store::DEFAULT_DB_TIMEOUT.as_secs_f64(),
            db_pool: None,
            db_password: None,
            keep_days: tolplan::store::retention::DEFAULT_KEEP_DAYS,
            surface_scale: 1.0,
        };
        let (tx, rx) = tokio::sync::oneshot::channel();
        tokio::spawn(async move {
            tolplan::service::serve(config, move |addr| {
                let _ = tx.send(addr);
            })
            .await
            .unwrap()
        });
        format!("http://{}", rx.await.unwrap())
    });
    let client = reqwest::Client::new();
    let table: serde_json::Value = serde_json::from_str(include_str!("../static/examples/cost-table.json")).unwrap();
    let table_id = rt.block_on(async {
        let r: serde_json::Value = client
            .post(format!("{base}/api/cost-tables"))
            .json(&serde_json::json!({"name": "bench", "table": table}))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        r["id"].as_i64().unwrap()
    });
    let mut iteration = 0u64;
    let mut g = c.benchmark_group("service");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    // The goal as posted (its confirming run stops at the default precision), and the same goal
    // flying every one of its 1000 rockets, as every confirming run did before issue 29.
    for (name, precision) in [("sized to its precision", None), ("flying all 1000", Some(serde_json::Value::Null))] {
        g.bench_function(format!("POST /api/optimisations on a new design to a confirmed solution, {name}"), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    iteration += 1;
                    let mut design = serde_json::to_value(tolplan::rocket::reference_design()).unwrap();
                    design["name"] = serde_json::json!(format!("bench {iteration}"));
                    let rocket: serde_json::Value = rt.block_on(async {
                        client
                            .post(format!("{base}/api/rockets"))
                            .json(&serde_json::json!({"design": design}))
                            .send()
                            .await
                            .unwrap()
                            .json()
                            .await
                            .unwrap()
                    });
                    let rocket_id = rocket["id"].as_i64().expect("a stored rocket");
                    let start = Instant::now();
                    rt.block_on(async {
                        let mut goal = serde_json::json!({"cost_table_id": table_id, "target_area_m2": 60000.0, "rocket_id": rocket_id});
                        if let Some(p) = &precision {
                            goal["confirm_precision"] = p.clone();
                        }
                        let g: serde_json::Value =
                            client.post(format!("{base}/api/optimisations")).json(&goal).send().await.unwrap().json().await.unwrap();
                        let id = g["id"].as_i64().unwrap();
                        loop {
                            let g: serde_json::Value =
                                client.get(format!("{base}/api/optimisations/{id}")).send().await.unwrap().json().await.unwrap();
                            if g["solution"]["confirmation"]["state"] == "done" {
                                break;
                            }
                            tokio::time::sleep(Duration::from_millis(10)).await;
                        }
                    });
                    total += start.elapsed();
                }
                total
            })
        });
    }
    g.finish();
}

criterion_group!(linear, builds, post_to_confirmed);
criterion_main!(linear);
