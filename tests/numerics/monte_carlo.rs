//! The Monte Carlo engine: identical at any thread count, batches equal their slice of the whole
//! run, cancellation, and bad input refused with the field named.

use std::process::Command;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use tolplan::dispersion::{ErrorDraw, EvaluationRequest, McError, MonteCarlo, OtherDraws, evaluate, run};
use tolplan::flight::{Environment, FlightOptions, Scenario, qe_for_range};
use tolplan::quality::{Quality, QualityMix};
use tolplan::rocket::Rocket;

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(f)
}

#[test]
fn a_run_is_the_same_at_any_thread_count_and_batches_are_its_slices() {
    let rocket = Rocket::reference();
    let env = Environment::new(&Scenario::default()).unwrap();
    let opts = FlightOptions::default();
    let qe_rad = qe_for_range(&rocket, &env, 13_700.0, &opts).unwrap();
    let mix = QualityMix::uniform(&tolplan::rocket::reference_design().characteristics, Quality::Low);
    let (errors, errors_43) = (ErrorDraw::of(&rocket, &mix, 42).unwrap(), ErrorDraw::of(&rocket, &mix, 43).unwrap());
    let other = OtherDraws::none(Default::default());
    let mc = MonteCarlo { rocket: &rocket, env: &env, qe_rad, errors: &errors, other: &other, options: opts };
    let cancel = AtomicBool::new(false);
    let whole_1 = in_pool(1, || run(&mc, 0..24, &|_| {}, &cancel)).unwrap();
    let whole_2 = in_pool(2, || run(&mc, 0..24, &|_| {}, &cancel)).unwrap();
    assert_eq!(whole_1, whole_2);
    let batch = in_pool(2, || run(&mc, 10..17, &|_| {}, &cancel)).unwrap();
    assert_eq!(batch[..], whole_1[10..17]);
    // Different seeds give different rockets.
    let other = run(&MonteCarlo { errors: &errors_43, ..mc }, 0..4, &|_| {}, &cancel).unwrap();
    assert_ne!(other[0].range_m, whole_1[0].range_m);
}

#[test]
fn progress_counts_every_sample_and_cancel_stops_the_run() {
    let rocket = Rocket::reference();
    let req = EvaluationRequest {
        scenario: Scenario::default(),
        mix: QualityMix::uniform(&tolplan::rocket::reference_design().characteristics, Quality::Standard),
        samples: 12,
        seed: 3,
    };
    let seen = AtomicU64::new(0);
    let e = evaluate(
        &rocket,
        &req,
        &FlightOptions::default(),
        &|d| {
            seen.fetch_max(d, Ordering::Relaxed);
        },
        &AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(seen.load(Ordering::Relaxed), 12);
    assert_eq!(e.impacts.len(), 12);
    let cancelled = evaluate(&rocket, &req, &FlightOptions::default(), &|_| {}, &AtomicBool::new(true));
    assert!(matches!(cancelled, Err(tolplan::dispersion::EvaluationError::MonteCarlo(McError::Cancelled))));
}

fn tolplan(args: &[&str], threads: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tolplan")).args(args).env("RAYON_NUM_THREADS", threads).output().unwrap()
}

#[test]
fn evaluate_prints_the_same_bytes_on_one_and_two_threads() {
    let args = ["evaluate", "--mix", "warhead=SQ,warhead_chamber=HQ,propellant=1.4,nozzle=LQ", "--samples", "40", "--seed", "9", "--json"];
    let (one, two) = (tolplan(&args, "1"), tolplan(&args, "2"));
    assert!(one.status.success(), "{}", String::from_utf8_lossy(&one.stderr));
    assert_eq!(one.stdout, two.stdout);
    let v: serde_json::Value = serde_json::from_slice(&one.stdout).unwrap();
    assert_eq!(v["impacts"].as_array().unwrap().len(), 40);
    assert!(v["dispersion"]["area_m2"].as_f64().unwrap() > 0.0);
}

#[test]
fn bad_evaluate_input_names_the_field() {
    for (mix, samples, expected) in [
        ("warhead=SQ,warhead_chamber=HQ,propellant=0,nozzle=LQ", "10", "propellant: Cp must be a finite number > 0"),
        ("warhead=SQ,warhead_chamber=HQ,propellant=NaN,nozzle=LQ", "10", "propellant: Cp must be a finite number > 0"),
        ("warhead=SQ,warhead_chamber=HQ,propellant=-2,nozzle=LQ", "10", "propellant: Cp must be a finite number > 0"),
        ("warhead=SQ,fins=HQ,warhead_chamber=SQ,propellant=1,nozzle=LQ", "10", "mix.fins: is not a characteristic of the design"),
        ("warhead=SQ,propellant=1,nozzle=LQ", "10", "mix.warhead_chamber: is missing"),
        ("warhead=SQ,warhead_chamber=HQ,propellant=1,nozzle=LQ", "0", "--samples: must be between 4 and 100000"),
        ("warhead=SQ,warhead_chamber=HQ,propellant=1,nozzle=LQ", "100001", "--samples: must be between 4 and 100000"),
        ("warhead=SQ,warhead_chamber=HQ,propellant=1,nozzle=LQ", "-3", "--samples: must be between 4 and 100000"),
    ] {
        let out = tolplan(&["evaluate", "--mix", mix, "--samples", samples], "1");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && !stderr.contains("panicked"), "{mix} {samples}: {stderr}");
        assert!(stderr.contains(expected), "{mix} {samples}: expected {expected:?} in {stderr}");
    }
}

#[test]
fn at_the_validation_limits_every_rocket_flies() {
    // The limits are where the flight still flies every rocket (see quality::MIN_CP and
    // flight::scenario::MIN_QE_DEG for the measurements): each characteristic alone and all four at
    // the lowest Cp, then all four at it with their means just inside the upper limits (the largest
    // mean a quality may give), also at the lowest elevation. A change to the model that breaks this
    // needs the limits measured again.
    use tolplan::dispersion::{EvaluationRequest, Prepared};
    use tolplan::flight::Aim;
    use tolplan::flight::scenario::MIN_QE_DEG;
    use tolplan::quality::{Centring, MIN_CP, QualitySpec};
    let rocket = std::sync::Arc::new(Rocket::reference());
    let list = rocket.characteristics.clone();
    let lowest = Quality::Cp(MIN_CP);
    let mut mixes: Vec<QualityMix> = list.iter().map(|c| QualityMix::uniform(&list, Quality::Perfect).with(&c.name, lowest)).collect();
    mixes.push(QualityMix::uniform(&list, lowest));
    let shifted = list.iter().fold(QualityMix::new(), |m, c| {
        m.with(&c.name, QualitySpec { quality: lowest, centring: Centring::Mean(c.lsl + 0.99 * (c.usl - c.lsl)) })
    });
    let runs = mixes
        .into_iter()
        .map(|mix| (Scenario::default(), mix))
        .chain([(Scenario { aim: Aim::QeDeg(MIN_QE_DEG), ..Scenario::default() }, shifted.clone()), (Scenario::default(), shifted)]);
    for (scenario, mix) in runs {
        let req = EvaluationRequest { scenario, mix: mix.clone(), samples: 1000, seed: 1 };
        let p = Prepared::new(rocket.clone(), req, FlightOptions::default()).unwrap();
        let flown = p.run(0..1000, &|_| {}, &AtomicBool::new(false));
        assert!(flown.is_ok(), "{mix}: {:?}", flown.err());
    }
}
