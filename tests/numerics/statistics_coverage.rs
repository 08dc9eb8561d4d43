//! Every interval and share the statistics state, against the truth of long runs of the rockets we
//! really fly (issue 23: normal theory was too narrow by a factor of about 1.9 for the area).
//!
//! The truth: four 100 000-rocket runs, kept as fixtures (`tests/data/impacts/`, made by the CLI
//! with the commands in each `.json`; flying them takes some 30 minutes of this machine, so they
//! are not flown here). [`fixtures_are_what_the_model_flies`] re-flies samples of each and compares
//! them bit for bit, so a fixture the model no longer flies fails loudly.
//!
//! The coverage runs: each seed draws n impacts with replacement from a fixture's 100 000 (ChaCha8
//! on the seed), i.e. an i.i.d. sample of the distribution those 100 000 rockets are, whose every
//! area, σ and share is known exactly from the 100 000. Over [`SEEDS`] seeds at n = 250 and
//! n = 1000, each 95 % interval must cover its truth in 93.5–96.5 % of them (and each one-sided
//! 95 % bound). With 2000 seeds the count's own standard error is 0.49 %, so a method with the right
//! coverage stays inside the band with a margin of 3 standard errors; the normal-theory intervals
//! this replaced covered 72–89 % (docs/statistics.md).

use std::sync::Arc;

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde_json::Value;
use tolplan::allocation::goal::{AreaKind, Verdict};
use tolplan::dispersion::pipeline::Prepared;
use tolplan::dispersion::stats::prediction_factor;
use tolplan::dispersion::{Dispersion, EvaluationRequest, dispersion};
use tolplan::flight::{Aim, FlightOptions, Scenario};
use tolplan::quality::QualityMix;
use tolplan::rocket::{Rocket, RocketDesign, reference_design};

const SEEDS: u64 = 2000;

pub(crate) struct Fixture {
    design: RocketDesign,
    pub(crate) mix: QualityMix,
    seed: u64,
    pub(crate) range_m: Vec<f64>,
    pub(crate) drift_m: Vec<f64>,
}

pub(crate) fn fixture(name: &'static str) -> Fixture {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/impacts/");
    let meta: Value = serde_json::from_str(&std::fs::read_to_string(format!("{dir}{name}.json")).unwrap()).unwrap();
    let bytes = std::fs::read(format!("{dir}{name}.bin")).unwrap();
    let values: Vec<f64> = bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).collect();
    let design = match meta["design"].as_str() {
        Some(path) => serde_json::from_str(&std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))).unwrap()).unwrap(),
        None => reference_design(),
    };
    assert_eq!(meta["model_version"], tolplan::planning::MODEL_VERSION, "{name}: re-make the fixture for this model");
    assert_eq!(values.len() as u64, 2 * meta["samples"].as_u64().unwrap());
    Fixture {
        design,
        mix: meta["mix"].as_str().unwrap().parse().unwrap(),
        seed: meta["seed"].as_u64().unwrap(),
        range_m: values.iter().step_by(2).copied().collect(),
        drift_m: values.iter().skip(1).step_by(2).copied().collect(),
    }
}

/// The reference rocket's all-LQ mix (the paper's Case 1), its SQ/SQ/SQ/LQ (Case 4), Case 9 (no
/// nozzle error, the others HQ) and the eight-characteristic example at SQ.
pub(crate) const FIXTURES: [&str; 4] = ["all_lq", "sq_sq_sq_lq", "case9", "eight_sq"];

impl Fixture {
    pub(crate) fn prepared(&self) -> Prepared {
        let request = EvaluationRequest {
            scenario: Scenario { aim: Aim::RangeM(13_700.0), ..Default::default() },
            mix: self.mix.clone(),
            samples: 100_000,
            seed: self.seed,
        };
        Prepared::new(Arc::new(Rocket::new(self.design.clone()).unwrap()), request, FlightOptions::default()).unwrap()
    }

    /// n impacts drawn with replacement on `seed`.
    fn resample(&self, n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| rng.random_range(0..self.range_m.len())).map(|i| (self.range_m[i], self.drift_m[i])).unzip()
    }
}

#[test]
fn fixtures_are_what_the_model_flies() {
    for name in FIXTURES {
        let f = fixture(name);
        let p = f.prepared();
        let mc = p.monte_carlo();
        for i in [0u64, 1, 4_321, 33_333, 77_777, 99_999] {
            let s = mc.sample(i).unwrap();
            assert_eq!(
                (s.range_m.to_bits(), s.drift_m.to_bits()),
                (f.range_m[i as usize].to_bits(), f.drift_m[i as usize].to_bits()),
                "{name} sample {i}: the model flies ({}, {}), the fixture holds ({}, {})",
                s.range_m,
                s.drift_m,
                f.range_m[i as usize],
                f.drift_m[i as usize]
            );
        }
    }
}

/// The population's truths for samples of size n.
struct Truth {
    sd: [f64; 2],
    paper_area_m2: f64,
    paper_share: f64,
    ellipse95_area_m2: f64,
}

fn pop_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (m, (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n).sqrt())
}

impl Truth {
    fn of(f: &Fixture, n: usize) -> Self {
        let ((mr, sr), (md, sd)) = (pop_sd(&f.range_m), pop_sd(&f.drift_m));
        let k = prediction_factor(n);
        let (a, b) = (k * sr, k * sd);
        let inside = f.range_m.iter().zip(&f.drift_m).filter(|&(&r, &d)| ((r - mr) / a).powi(2) + ((d - md) / b).powi(2) <= 1.0).count();
        Truth {
            sd: [sr, sd],
            paper_area_m2: std::f64::consts::PI * a * b,
            paper_share: inside as f64 / f.range_m.len() as f64,
            ellipse95_area_m2: population_ellipse(f).0,
        }
    }
}

/// The 95 % ellipse of the whole population (area, and (mean, covariance) to test points against).
fn population_ellipse(f: &Fixture) -> (f64, [f64; 2], [f64; 3]) {
    let ((mr, _), (md, _)) = (pop_sd(&f.range_m), pop_sd(&f.drift_m));
    let n = f.range_m.len() as f64;
    let (mut xx, mut yy, mut xy) = (0.0, 0.0, 0.0);
    for (r, d) in f.range_m.iter().zip(&f.drift_m) {
        xx += (r - mr).powi(2);
        yy += (d - md).powi(2);
        xy += (r - mr) * (d - md);
    }
    let cov = [xx / n, yy / n, xy / n];
    let det = cov[0] * cov[1] - cov[2] * cov[2];
    let mut d2: Vec<f64> = f.range_m.iter().zip(&f.drift_m).map(|(r, d)| distance2([mr, md], cov, det, *r, *d)).collect();
    let q = tolplan::dispersion::stats::contour::quantile(&mut d2, 0.95);
    (std::f64::consts::PI * q * det.sqrt(), [mr, md], cov)
}

fn distance2(mean: [f64; 2], cov: [f64; 3], det: f64, x: f64, y: f64) -> f64 {
    let (dx, dy) = (x - mean[0], y - mean[1]);
    (cov[1] * dx * dx - 2.0 * cov[2] * dx * dy + cov[0] * dy * dy) / det
}

/// The share of points `(x, y)` inside run `d`'s 95 % ellipse.
fn share_in_ellipse(d: &Dispersion, range_m: &[f64], drift_m: &[f64]) -> f64 {
    // The run's ellipse from its own statistics: mean, covariance (n − 1) and q.
    let (sr, sd) = (d.range.sd_m, d.drift.sd_m);
    let cov = [sr * sr, sd * sd, d.correlation * sr * sd];
    let det = cov[0] * cov[1] - cov[2] * cov[2];
    let mean = [d.range.mean_m, d.drift.mean_m];
    let inside = range_m.iter().zip(drift_m).filter(|&(&x, &y)| distance2(mean, cov, det, x, y) <= d.ellipse95_radius2).count();
    inside as f64 / range_m.len() as f64
}

#[derive(Default, Debug)]
struct Counts {
    area: usize,
    sd_range: usize,
    sd_drift: usize,
    upper95: usize,
    lower95: usize,
    ellipse_area: usize,
    ellipse_upper95: usize,
    paper_share: usize,
    ellipse_share: usize,
}

fn within(v: f64, [lo, hi]: [f64; 2]) -> bool {
    lo <= v && v <= hi
}

fn coverage(f: &Fixture, n: usize) -> Counts {
    let truth = Truth::of(f, n);
    let per_seed: Vec<[bool; 9]> = (0..SEEDS)
        .into_par_iter()
        .map(|seed| {
            let (r, dr) = f.resample(n, 1_000_000 * n as u64 + seed);
            let d = dispersion(&r, &dr).unwrap();
            let paper = Verdict::of(&d, AreaKind::Paper, truth.paper_area_m2);
            let ellipse = Verdict::of(&d, AreaKind::Ellipse95, truth.ellipse95_area_m2);
            // The share of the whole population inside this run's ellipse: what its interval is of.
            let content = share_in_ellipse(&d, &f.range_m, &f.drift_m);
            [
                within(truth.paper_area_m2, d.area_ci95_m2),
                within(truth.sd[0], d.range.sd_ci95_m),
                within(truth.sd[1], d.drift.sd_ci95_m),
                truth.paper_area_m2 <= paper.upper95_m2,
                truth.paper_area_m2 >= paper.lower95_m2,
                within(truth.ellipse95_area_m2, d.ellipse95_area_ci95_m2),
                truth.ellipse95_area_m2 <= ellipse.upper95_m2,
                within(truth.paper_share, d.area_share_ci95),
                within(content, d.ellipse95_share_ci95),
            ]
        })
        .collect();
    let count = |k: usize| per_seed.iter().filter(|s| s[k]).count();
    Counts {
        area: count(0),
        sd_range: count(1),
        sd_drift: count(2),
        upper95: count(3),
        lower95: count(4),
        ellipse_area: count(5),
        ellipse_upper95: count(6),
        paper_share: count(7),
        ellipse_share: count(8),
    }
}

fn check_coverage(name: &'static str) {
    let f = fixture(name);
    let mut failures = Vec::new();
    for n in [250, 1000] {
        let c = coverage(&f, n);
        eprintln!("{name} n = {n}: {c:?} of {SEEDS}");
        let within_band = |what: &str, hits: usize, [lo, hi]: [f64; 2], failures: &mut Vec<String>| {
            let share = hits as f64 / SEEDS as f64;
            if !(lo..=hi).contains(&share) {
                failures.push(format!(
                    "{name} n = {n}: {what} covered {:.1} % of {SEEDS} seeds, outside {:.1}–{:.1} %",
                    100.0 * share,
                    100.0 * lo,
                    100.0 * hi
                ));
            }
        };
        let band = |what: &str, hits: usize, failures: &mut Vec<String>| within_band(what, hits, [0.935, 0.965], failures);
        band("the area's 95 % interval", c.area, &mut failures);
        band("σ_range's 95 % interval", c.sd_range, &mut failures);
        band("σ_drift's 95 % interval", c.sd_drift, &mut failures);
        band("the confirming run's one-sided 95 % upper bound", c.upper95, &mut failures);
        band("the confirming run's one-sided 95 % lower bound", c.lower95, &mut failures);
        // The 95 % ellipse's area interval (the order statistics' spacing with Student's t) is
        // conservative at n = 250, 95.3–96.6 %, where the spacing overstates the sd a little
        // (docs/statistics.md): held to 93.5–97.0 %.
        let ellipse_band = |what: &str, hits: usize, failures: &mut Vec<String>| within_band(what, hits, [0.935, 0.970], failures);
        ellipse_band("the 95 % ellipse's area interval", c.ellipse_area, &mut failures);
        ellipse_band("the 95 % ellipse's one-sided upper bound", c.ellipse_upper95, &mut failures);
        // The share's bootstrap interval is conservative: it covered 96.1–97.6 % (a share is a count
        // of points inside an ellipse fitted to them, which the bootstrap's duplicated points
        // spread a little more than new samples do). It must not fall below 93.5 % nor rise past 98.5 %.
        within_band("the paper's ellipse's share interval", c.paper_share, [0.935, 0.985], &mut failures);
        band("the 95 % ellipse's share interval", c.ellipse_share, &mut failures);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn intervals_cover_on_the_reference_rocket_all_lq() {
    check_coverage("all_lq");
}

#[test]
fn intervals_cover_on_the_reference_rocket_sq_sq_sq_lq() {
    check_coverage("sq_sq_sq_lq");
}

#[test]
fn intervals_cover_on_the_eight_characteristic_example() {
    check_coverage("eight_sq");
}

/// The 95 % ellipse of a run, tested on further rockets of the same seed: it must hold the share
/// its own interval says, widened by the test rockets' binomial 95 % half-width. One run's interval
/// is a 95 % statement, so a single run misses it one time in twenty (the first 1000 rockets of the
/// eight-characteristic fixture do: 96.52 % held against its interval's 96.18 % + 0.30 %). So the
/// Monte Carlo ellipse is judged on 20 runs, the disjoint blocks of 1000 among the first 20 000
/// rockets, each against rockets 20 000–99 999 (80 000, half-width 0.15 %): at least 17 of 20 must
/// hold, which a well-calibrated interval fails with probability 1.6 % (binomial, p = 0.95) and
/// one that holds 85 % of the time passes with probability 0.35. The linear surface's predicted
/// ellipse is centred on the ideal rocket's impact, as the prediction is, and held to its interval
/// on the same 80 000; that interval carries the model's own 40 000 draws, without which the
/// eight-characteristic example missed (issue 23). The ellipse at normal theory's q = χ²₂(0.95) is printed
/// beside it: it held 91–94 % of these rockets.
#[test]
fn the_95_ellipse_holds_95_percent_of_further_rockets() {
    const BLOCKS: usize = 20;
    const MUST_HOLD: usize = 17;
    const TEST_FROM: usize = BLOCKS * 1000;
    let mut failures = Vec::new();
    for name in FIXTURES {
        let f = fixture(name);
        let (test_r, test_d) = (&f.range_m[TEST_FROM..], &f.drift_m[TEST_FROM..]);
        let tested = test_r.len() as f64;
        let slack = 1.96 * (0.95f64 * 0.05 / tested).sqrt();
        // The share held must lie in the stated interval, widened by the test rockets' own half-width.
        let inside = |held: f64, [lo, hi]: [f64; 2]| lo - slack <= held && held <= hi + slack;
        let mut holds = 0;
        for b in 0..BLOCKS {
            let block = b * 1000..(b + 1) * 1000;
            let d = dispersion(&f.range_m[block.clone()], &f.drift_m[block]).unwrap();
            let mc = share_in_ellipse(&d, test_r, test_d);
            let normal = share_in_ellipse(&Dispersion { ellipse95_radius2: tolplan::dispersion::stats::chi2_2_95(), ..d }, test_r, test_d);
            let [lo, hi] = d.ellipse95_share_ci95;
            let ok = inside(mc, d.ellipse95_share_ci95);
            holds += usize::from(ok);
            eprintln!(
                "{name} block {b}: Monte Carlo q {:.3}: holds {:.2} % of {tested} (its interval [{:.2}, {:.2}] %{}); at q = 5.99 {:.2} %",
                d.ellipse95_radius2,
                100.0 * mc,
                100.0 * lo,
                100.0 * hi,
                if ok { "" } else { ", missed" },
                100.0 * normal
            );
        }
        eprintln!("{name}: {holds} of {BLOCKS} Monte Carlo ellipses hold what their interval says");
        if holds < MUST_HOLD {
            failures.push(format!("{name}: only {holds} of {BLOCKS} Monte Carlo 95 % ellipses hold their stated share"));
        }

        let p = f.prepared();
        let lin = tolplan::dispersion::linear::build_linear(
            Arc::new(p.rocket().clone()),
            &p.request().scenario,
            &FlightOptions::default(),
            Default::default(),
        )
        .unwrap();
        let s = &lin.surface;
        let c = s.contours(&f.mix);
        let rms = tolplan::dispersion::surface::rms_errors(&s.characteristics, &f.mix);
        let (vr, vd) = s.variances(&rms);
        let cov = [vr, vd, s.covariance(&rms)];
        let det = cov[0] * cov[1] - cov[2] * cov[2];
        let ideal = p.ideal();
        let centre = [ideal.range_m, ideal.drift_m];
        let held = test_r.iter().zip(test_d).filter(|&(&x, &y)| distance2(centre, cov, det, x, y) <= c.radius2).count() as f64 / tested;
        let [lo, hi] = c.share_ci95;
        eprintln!(
            "{name}: linear q {:.3}: holds {:.2} % of {tested} (its interval [{:.2}, {:.2}] %)",
            c.radius2,
            100.0 * held,
            100.0 * lo,
            100.0 * hi
        );
        if !inside(held, c.share_ci95) {
            failures.push(format!(
                "{name}: the linear prediction's 95 % ellipse holds {:.2} %, outside [{:.2}, {:.2}] % (its interval and the test rockets' half-width)",
                100.0 * held,
                100.0 * (lo - slack),
                100.0 * (hi + slack)
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
