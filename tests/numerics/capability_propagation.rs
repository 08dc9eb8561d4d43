//! The area of a lot made by measured processes (capability::propagate): the delta-method interval
//! against a parametric bootstrap through the same surface, its coverage by simulation, and the
//! calibration of "the probability that the lot meets the target".

use std::collections::BTreeMap;
use std::sync::Arc;

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use tolplan::capability::data::from_csv;
use tolplan::capability::mix::measured_spec;
use tolplan::capability::propagate::{bootstrap, propagate};
use tolplan::capability::report::{MeasuredQuality, report};
use tolplan::dispersion::linear::build_linear;
use tolplan::dispersion::surface::Surface;
use tolplan::flight::{Aim, FlightOptions, Scenario};
use tolplan::quality::{Quality, QualityMix};
use tolplan::rocket::{Rocket, RocketDesign};

fn eight() -> RocketDesign {
    serde_json::from_str(include_str!("../../static/examples/eight-characteristics.json")).unwrap()
}

fn surface(design: &RocketDesign) -> Surface {
    let scenario = Scenario { aim: Aim::RangeM(13_700.0), ..Default::default() };
    let rocket = Arc::new(Rocket::new(design.clone()).unwrap());
    build_linear(rocket, &scenario, &FlightOptions::default(), Default::default()).unwrap().surface
}

/// The example's measured qualities, and the mix they give.
fn measured_mix(design: &RocketDesign) -> (QualityMix, BTreeMap<String, MeasuredQuality>) {
    let set = from_csv(include_str!("../../static/examples/eight-characteristics-measurements.csv"), &design.characteristics).unwrap();
    let r = report(&set, &design.characteristics);
    assert_eq!(r.characteristics.len(), 8);
    let mut mix = QualityMix::new();
    let mut measured = BTreeMap::new();
    for c in &r.characteristics {
        let ch = design.characteristics.iter().find(|x| x.name == c.characteristic).unwrap();
        mix.set(&c.characteristic, measured_spec(&c.model, ch, "mix").unwrap());
        measured.insert(c.characteristic.clone(), c.model);
    }
    (mix, measured)
}

#[test]
fn the_linear_propagation_agrees_with_a_parametric_bootstrap_on_the_example() {
    let design = eight();
    let s = surface(&design);
    let (mix, measured) = measured_mix(&design);
    let u = propagate(&s, &mix, &measured, None);
    // 4000 resamples: the 2.5 % quantile's own relative error is then about
    // √(p(1−p)/n)/f(q)·/q ≈ 0.6 % here, well inside the 5 % the ends must agree to.
    let b = bootstrap(&s, &mix, &measured, 4000, 11);
    let (low, high) = (u.capability_interval.low / b.low - 1.0, u.capability_interval.high / b.high - 1.0);
    eprintln!(
        "area {:.0} m²: delta method [{:.0}, {:.0}], bootstrap [{:.0}, {:.0}] ({:+.2} %, {:+.2} %); widest {}",
        u.area_m2,
        u.capability_interval.low,
        u.capability_interval.high,
        b.low,
        b.high,
        100.0 * low,
        100.0 * high,
        u.terms[0].characteristic
    );
    assert!(low.abs() < 0.05 && high.abs() < 0.05, "{low} {high}");
    // The interval is not the surface's alone: the measurements widen it (50 parts each).
    assert!(u.capability_interval.high / u.capability_interval.low > 1.2, "{u:?}");
    let shares: f64 = u.terms.iter().map(|t| t.share).sum();
    assert!((shares - 1.0).abs() < 1e-9, "{shares}");
}

/// One simulated study: `n` parts of each characteristic drawn from the true process (its
/// σ and mean), the measured qualities estimated as the report estimates them.
fn simulated(design: &RocketDesign, truth: &QualityMix, n: usize, rng: &mut ChaCha8Rng) -> BTreeMap<String, MeasuredQuality> {
    design
        .characteristics
        .iter()
        .map(|c| {
            let m = truth.get(&c.name).unwrap().error_model(c, "mix").unwrap();
            let x: Vec<f64> = (0..n)
                .map(|_| {
                    let z: f64 = StandardNormal.sample(rng);
                    m.mean + m.sigma * z
                })
                .collect();
            let mean = x.iter().sum::<f64>() / n as f64;
            let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
            let q = MeasuredQuality {
                sigma: sd,
                mean,
                cp: (c.usl - c.lsl) / (6.0 * sd),
                n,
                sigma_df: (n - 1) as f64,
                mean_se: sd / (n as f64).sqrt(),
            };
            (c.name.clone(), q)
        })
        .collect()
}

fn mix_of(design: &RocketDesign, measured: &BTreeMap<String, MeasuredQuality>) -> QualityMix {
    let mut mix = QualityMix::new();
    for c in &design.characteristics {
        mix.set(&c.name, measured_spec(&measured[&c.name], c, "mix").unwrap());
    }
    mix
}

#[test]
fn the_capability_interval_covers_the_true_area_and_the_probability_is_calibrated() {
    let design = eight();
    // The surface's own error is left out (0): what is tested is the capability part.
    let s = Surface { model_area_error: 0.0, ..surface(&design) };
    // The truth: every characteristic at SQ, the nozzle off-centre (a mean of a third of its
    // half-width), so that means count too.
    let nozzle = design.characteristics.iter().find(|c| c.name == "nozzle").unwrap();
    let truth = QualityMix::uniform(&design.characteristics, Quality::Standard).with(
        "nozzle",
        tolplan::quality::QualitySpec { quality: Quality::Standard, centring: tolplan::quality::Centring::Mean(nozzle.usl / 3.0) },
    );
    let true_area = s.predict(&truth).2;
    for (n, seed) in [(30usize, 1u64), (125, 2)] {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (mut covered, mut confident) = (0, 0);
        let trials = 2000;
        for _ in 0..trials {
            let measured = simulated(&design, &truth, n, &mut rng);
            let u = propagate(&s, &mix_of(&design, &measured), &measured, Some(true_area));
            covered += usize::from(u.capability_interval.low <= true_area && true_area <= u.capability_interval.high);
            // A lot whose true area is exactly the target: "meets it with 95 % confidence" should
            // be said about 5 % of the time, no more.
            confident += usize::from(u.target.unwrap().probability_meets >= 0.95);
        }
        let coverage = covered as f64 / trials as f64;
        let false_confidence = confident as f64 / trials as f64;
        eprintln!("n {n}: coverage {:.2} %, P(meets) ≥ 0.95 in {:.2} % at the target", 100.0 * coverage, 100.0 * false_confidence);
        // 2000 trials: the binomial sd at 95 % is 0.49 %, so 93.5–96.5 % is ±3 sd.
        assert!((0.935..=0.965).contains(&coverage), "n {n}: {coverage}");
        // At 5 %, sd 0.49 %: up to 6.5 % (3 sd) and at least 3.5 %, else the probability is miscalibrated.
        assert!((0.035..=0.065).contains(&false_confidence), "n {n}: {false_confidence}");
    }
}
