//! Issue 29, item 1: the control-variate estimates of the spread, with each rocket's linear
//! prediction as the control, against the 100 000-rocket fixtures of statistics_coverage.rs.
//!
//! - **Precision**: on the reference rocket and the eight-characteristic example, three mixes each,
//!   the controlled 95 % interval of the paper's area from 100 rockets is no wider (relative, the
//!   ratio of its ends) than the plain one from 1000 rockets of the same run.
//! - **Coverage**: the fixtures' 100 000 rockets are 1000 disjoint runs of 100 (samples
//!   100·j … 100·j + 99 of the same seed: independent rockets, each with the draws the control
//!   reads); the controlled interval of each must cover the area the whole 100 000 give (σ with
//!   n − 1, at the 100-rocket run's prediction factor, so like is compared with like). The issue's
//!   200 seeds are the first 200 runs, held to 93–97 %; all 1000, to 93.5–96.5 % (3 standard
//!   errors of a count of 1000, 0.69 %, about 95 %).

use std::sync::Arc;

use tolplan::dispersion::linear::{LinearPredictor, build_linear};
use tolplan::dispersion::pipeline::Prepared;
use tolplan::dispersion::stats::control::{ControlledDispersion, controlled};
use tolplan::dispersion::stats::prediction_factor;
use tolplan::dispersion::{EvaluationRequest, dispersion};
use tolplan::flight::{Aim, FlightOptions, Scenario};
use tolplan::quality::QualityMix;
use tolplan::rocket::{Rocket, RocketDesign};

use crate::statistics_coverage::{FIXTURES, fixture};

/// A run's flown impacts and the controlled estimate of samples `range` of it.
struct Run {
    prepared: Prepared,
    predictor: LinearPredictor,
    range_m: Vec<f64>,
    drift_m: Vec<f64>,
}

impl Run {
    fn new(prepared: Prepared, range_m: Vec<f64>, drift_m: Vec<f64>) -> Self {
        let rocket = Arc::new(prepared.rocket().clone());
        let linear = build_linear(rocket, &prepared.request().scenario, &FlightOptions::default(), Default::default()).unwrap();
        let predictor = LinearPredictor::new(&prepared, &linear.sensitivities);
        Run { prepared, predictor, range_m, drift_m }
    }

    fn controlled(&self, samples: std::ops::Range<usize>) -> ControlledDispersion {
        let (r, d) = (&self.range_m[samples.clone()], &self.drift_m[samples.clone()]);
        let plain = dispersion(r, d).unwrap();
        let predicted = self.predictor.predict_all(samples.start as u64..samples.end as u64);
        let m = self.predictor.moments();
        let ideal = self.prepared.ideal();
        controlled(r, d, &predicted, [ideal.range_m, ideal.drift_m], m.mean_m, m.covariance_m2, &plain).unwrap()
    }
}

fn fixture_run(name: &'static str) -> Run {
    let f = fixture(name);
    Run::new(f.prepared(), f.range_m, f.drift_m)
}

/// `samples` rockets of `design` at `mix`, flown.
fn flown_run(design: &RocketDesign, mix: &str, seed: u64, samples: u64) -> Run {
    let request = EvaluationRequest {
        scenario: Scenario { aim: Aim::RangeM(13_700.0), ..Default::default() },
        mix: mix.parse::<QualityMix>().unwrap(),
        samples,
        seed,
    };
    let prepared = Prepared::new(Arc::new(Rocket::new(design.clone()).unwrap()), request, FlightOptions::default()).unwrap();
    let flown = prepared.run(0..samples, &|_| {}, &Default::default()).unwrap();
    let (r, d) = flown.iter().map(|s| (s.range_m, s.drift_m)).unzip();
    Run::new(prepared, r, d)
}

fn eight_design() -> RocketDesign {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/static/examples/eight-characteristics.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

const EIGHT: [&str; 8] = ["warhead", "warhead_chamber", "propellant", "nozzle", "fin_cant", "fin_alignment", "warhead_mass", "impulse"];

fn eight_mix(levels: [&str; 8]) -> String {
    EIGHT.iter().zip(levels).map(|(c, q)| format!("{c}={q}")).collect::<Vec<_>>().join(",")
}

/// The relative width of an interval: the ratio of its ends (the area's intervals are log-normal).
fn width([lo, hi]: [f64; 2]) -> f64 {
    hi / lo
}

#[test]
fn the_controlled_area_from_100_rockets_is_as_precise_as_the_plain_one_from_1000() {
    let mut runs: Vec<(String, Run)> = FIXTURES.iter().map(|&n| (n.to_string(), fixture_run(n))).collect();
    let eight = eight_design();
    runs.push(("eight LQ".into(), flown_run(&eight, &eight_mix(["LQ"; 8]), 21, 1000)));
    runs.push(("eight HQ, SQ nozzle".into(), flown_run(&eight, &eight_mix(["HQ", "HQ", "HQ", "SQ", "HQ", "HQ", "HQ", "HQ"]), 22, 1000)));
    let mut failures = Vec::new();
    for (name, run) in &runs {
        let plain = dispersion(&run.range_m[..1000], &run.drift_m[..1000]).unwrap();
        let c = run.controlled(0..100);
        eprintln!(
            "{name}: controlled (100) area {:.0} m² [{:.0}, {:.0}] (width ×{:.4}), ρ = ({:.4}, {:.4}), used {}; plain (1000) {:.0} [{:.0}, {:.0}] (×{:.4})",
            c.area_m2,
            c.area_ci95_m2[0],
            c.area_ci95_m2[1],
            width(c.area_ci95_m2),
            c.rho[0],
            c.rho[1],
            c.control_used,
            plain.area_m2,
            plain.area_ci95_m2[0],
            plain.area_ci95_m2[1],
            width(plain.area_ci95_m2)
        );
        if width(c.area_ci95_m2) > width(plain.area_ci95_m2) {
            failures.push(name.clone());
        }
    }
    assert!(failures.is_empty(), "the controlled interval from 100 is wider than the plain one from 1000 for {failures:?}");
}

#[test]
fn the_controlled_area_interval_covers_the_100_000_rocket_area() {
    use rayon::prelude::*;
    let mut failures = Vec::new();
    for name in FIXTURES {
        let run = fixture_run(name);
        let n_all = run.range_m.len();
        let plain_all = dispersion(&run.range_m, &run.drift_m).unwrap();
        let controlled_all = run.controlled(0..n_all);
        // At the whole run's prediction factor, the two estimates of the same 100 000 rockets'
        // area: the controlled one inside the plain one's interval.
        let inside = plain_all.area_ci95_m2[0] <= controlled_all.area_m2 && controlled_all.area_m2 <= plain_all.area_ci95_m2[1];
        eprintln!(
            "{name}: 100 000 rockets, plain {:.1} m² [{:.1}, {:.1}], controlled {:.1} [{:.1}, {:.1}] (variance ratio {:.5}): {:+.3} %",
            plain_all.area_m2,
            plain_all.area_ci95_m2[0],
            plain_all.area_ci95_m2[1],
            controlled_all.area_m2,
            controlled_all.area_ci95_m2[0],
            controlled_all.area_ci95_m2[1],
            controlled_all.area_variance_ratio,
            100.0 * (controlled_all.area_m2 / plain_all.area_m2 - 1.0)
        );
        if !inside {
            failures.push(format!("{name}: the controlled area of all 100 000 is outside the plain one's interval"));
        }
        // The truth for runs of 100: the controlled estimate of all 100 000 at k(100).
        let k = (prediction_factor(100) / prediction_factor(n_all)).powi(2);
        let truth = controlled_all.area_m2 * k;
        let runs: Vec<ControlledDispersion> = (0..1000).into_par_iter().map(|j| run.controlled(100 * j..100 * (j + 1))).collect();
        let covers = |c: &ControlledDispersion| c.area_ci95_m2[0] <= truth && truth <= c.area_ci95_m2[1];
        let share = |list: &[ControlledDispersion]| list.iter().filter(|c| covers(c)).count() as f64 / list.len() as f64;
        let (first, all) = (share(&runs[..200]), share(&runs));
        let below = runs.iter().filter(|c| c.area_ci95_m2[1] < truth).count();
        let used = runs.iter().filter(|c| c.control_used).count();
        let ratio = runs.iter().map(|c| c.area_variance_ratio).sum::<f64>() / runs.len() as f64;
        eprintln!(
            "{name}: runs of 100 covered {:.1} % of the first 200, {:.1} % of 1000 ({below} entirely below the truth); control used in {used}; mean variance ratio {ratio:.4}",
            100.0 * first,
            100.0 * all
        );
        if !(0.93..=0.97).contains(&first) || !(0.935..=0.965).contains(&all) {
            failures.push(format!("{name}: {first:.3} of 200, {all:.3} of 1000"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// Issue 29, item 2: a run that stops at the first check narrow enough
/// (`dispersion::sequential`) states an interval that still covers. Each fixture's 100 000 rockets
/// are 200 disjoint runs of at most 500; the precision is 0.55 of the median half-width the first
/// check (100 rockets) gives on that fixture, so that runs stop at different checks (about 330
/// rockets are needed on average) and the rule's choice of a lucky prefix would show. The
/// interval at the stopping point must cover the controlled area of all 100 000 (at that run's
/// k(n)) in 90.5–99.5 % of the 200 runs (95 % ± 3 standard errors of a count of 200).
#[test]
fn a_run_stopped_at_its_precision_covers_the_100_000_rocket_area() {
    use rayon::prelude::*;
    use tolplan::dispersion::sequential::stopping_point;
    let half = |c: &ControlledDispersion| (c.area_ci95_m2[1] - c.area_ci95_m2[0]) / (2.0 * c.area_m2);
    let mut failures = Vec::new();
    for name in FIXTURES {
        let run = fixture_run(name);
        let n_all = run.range_m.len();
        let controlled_all = run.controlled(0..n_all);
        let mut first: Vec<f64> = (0..200).into_par_iter().map(|j| half(&run.controlled(500 * j..500 * j + 100))).collect();
        first.sort_by(f64::total_cmp);
        let precision = 0.55 * first[100];
        let stops: Vec<(usize, ControlledDispersion)> = (0..200)
            .into_par_iter()
            .map(|j| {
                let at = |n: u64| run.controlled(500 * j..500 * j + n as usize);
                let n = stopping_point(500, 500, 0, |n| Ok::<_, ()>(half(&at(n)) <= precision)).unwrap().unwrap();
                (n as usize, at(n))
            })
            .collect();
        let covered = stops
            .iter()
            .filter(|(n, c)| {
                let truth = controlled_all.area_m2 * (prediction_factor(*n) / prediction_factor(n_all)).powi(2);
                c.area_ci95_m2[0] <= truth && truth <= c.area_ci95_m2[1]
            })
            .count();
        let mut at: std::collections::BTreeMap<usize, usize> = Default::default();
        for (n, _) in &stops {
            *at.entry(*n).or_default() += 1;
        }
        let share = covered as f64 / stops.len() as f64;
        eprintln!("{name}: precision ±{:.3} %, stopped at {at:?}; covered {:.1} % of 200", 100.0 * precision, 100.0 * share);
        if !(0.905..=0.995).contains(&share) {
            failures.push(format!("{name}: covered {share:.3}"));
        }
        if at.len() < 2 || at.get(&500).is_some_and(|&k| k > 100) {
            failures.push(format!("{name}: the rule was not exercised: {at:?}"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}
