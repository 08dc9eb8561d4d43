//! Issue 29, item 3: does randomised quasi-Monte Carlo (Owen-scrambled Sobol' points) narrow the
//! estimates of the paper's area at equal flights, beside the control variate?
//!
//! **The draws.** A rocket of a run uses one random number per imperfect characteristic (its z),
//! one more for a vector kind (its roll angle's u), and one per spread other dispersion (its z):
//! 8 on the reference rocket, 12 on the eight-characteristic example. [`SobolDraws`] gives each of
//! them its own Sobol' dimension, point i of the run being Sobol' point i under a scramble seed:
//! z = Φ⁻¹(u) of the point's coordinate, φ = 2π·u directly, then the runner's own formulas
//! (`ErrorDraw::value_of`). A point depends only on (index, dimension, seed), so a QMC run is
//! bit-identical at any thread count, as the plain run is. The default draws are not touched.
//!
//! **The experiment** (`cargo test --release --test numerics qmc:: -- --ignored --nocapture`,
//! about 200 000 flights): on the reference rocket at all-LQ and the eight-characteristic example
//! at all-SQ, R = 200 randomisations of each method: for plain Monte Carlo the 200 disjoint runs
//! of 500 rockets of the 100 000-rocket fixtures (statistics_coverage.rs: independent rockets of
//! the draws the control reads), for QMC 500 Sobol' points under each of 200 scramble seeds. The
//! estimates of each from its first n rockets (n = 100, 128, 256, 400: a prefix of a scrambled
//! Sobol' sequence is a QMC run of n, and 128 and 256 are the sizes at which its prefixes are
//! nets): the plain area and the controlled one ([`controlled`], with the run's own linear
//! predictor, [`LinearPredictor::for_run`]). The first table gives the spread of ln area over the
//! R replicates of each and the QMC/MC variance ratio with its F interval (normal estimates
//! assumed) and a bootstrap's; the second, the interval a QMC run could state of itself, from k
//! independent scrambles of n / k points, beside plain MC's jackknife. docs/speed.md, "Quasi-Monte
//! Carlo (issue 29)", has the result and the decision. `TOLPLAN_QMC_REPLICATES` sets R (10–200).

use std::sync::Arc;

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use statrs::distribution::{ContinuousCDF, FisherSnedecor, Normal};
use tolplan::dispersion::linear::LinearPredictor;
use tolplan::dispersion::pipeline::Prepared;
use tolplan::dispersion::runner::MonteCarlo;
use tolplan::dispersion::stats::control::controlled;
use tolplan::dispersion::stats::t_975;
use tolplan::dispersion::{EvaluationRequest, dispersion};
use tolplan::flight::{Aim, FlightOptions, OtherDispersions, Scenario};
use tolplan::quality::{Quality, QualityMix, StandardDraws};
use tolplan::rocket::{Imperfections, Rocket};

use crate::statistics_coverage::fixture;

/// Scrambled Sobol' draws of a run's rockets: one dimension per random number a rocket uses.
struct SobolDraws<'a> {
    mc: MonteCarlo<'a>,
    /// Each characteristic's z dimension (its u is the next one for a vector kind); `None` for a
    /// perfect one, which draws nothing.
    characteristic_dims: Vec<Option<u32>>,
    /// Each other dispersion's dimension; `None` where the scenario does not spread it.
    other_dims: [Option<u32>; 5],
    dimensions: u32,
}

/// Half the spacing of the crate's coordinates (multiples of 2⁻²³ in [0, 1)): added, it puts each at
/// the centre of its cell, inside (0, 1), so Φ⁻¹ is finite.
const HALF_CELL: f64 = 1.0 / (1u64 << 24) as f64;

impl<'a> SobolDraws<'a> {
    fn new(mc: MonteCarlo<'a>) -> Self {
        let mut next = 0u32;
        let mut take = |k: u32| {
            let d = next;
            next += k;
            d
        };
        let characteristic_dims = mc.errors.iter().map(|e| (!e.is_perfect()).then(|| take(if e.vector { 2 } else { 1 }))).collect();
        let other_dims = std::array::from_fn(|k| (mc.other.draws[k].1 != 0.0).then(|| take(1)));
        assert!(next <= sobol_burley::NUM_DIMENSIONS, "{next} dimensions, the crate has {}", sobol_burley::NUM_DIMENSIONS);
        Self { mc, characteristic_dims, other_dims, dimensions: next }
    }

    /// Coordinate `dim` of point `index` under scramble `seed`, in (0, 1).
    fn uniform(index: u32, dim: u32, seed: u32) -> f64 {
        f64::from(sobol_burley::sample(index, dim, seed)) + HALF_CELL
    }

    /// Point `index`'s rocket: its imperfections and its launcher and wind moves, as the runner's
    /// sample makes them of its own streams.
    fn inputs(&self, index: u32, seed: u32) -> (Imperfections, [f64; 4]) {
        let normal = Normal::standard();
        let u = |d: u32| Self::uniform(index, d, seed);
        let errors = self
            .mc
            .errors
            .iter()
            .zip(&self.characteristic_dims)
            .map(|(e, dim)| match *dim {
                // A perfect characteristic's value draws nothing: it is no error.
                None => e.value(0),
                Some(d) => e.value_of(StandardDraws { z: normal.inverse_cdf(u(d)), u: if e.vector { u(d + 1) } else { 0.0 } }),
            })
            .collect();
        let other: [f64; 5] =
            std::array::from_fn(|k| self.other_dims[k].map_or(0.0, |d| self.mc.other.draws[k].1 * normal.inverse_cdf(u(d))));
        (Imperfections { errors, impulse_fraction: other[4] }, [other[0], other[1], other[2], other[3]])
    }

    /// Points `0..n` under `seed`, flown in parallel, in order: (range m, drift m, predicted shift).
    fn fly(&self, predictor: &LinearPredictor, n: u32, seed: u32) -> Vec<(f64, f64, [f64; 2])> {
        (0..n)
            .into_par_iter()
            .map(|i| {
                let (imp, launch) = self.inputs(i, seed);
                let (r, d, _) = self.mc.fly_perturbed(&imp, launch).unwrap_or_else(|e| panic!("point {i} of scramble {seed}: {e}"));
                (r, d, predictor.predict_inputs(&imp, launch))
            })
            .collect()
    }
}

/// The reference rocket at all-LQ with every other dispersion spread: every kind of draw.
fn spread_run() -> Prepared {
    let rocket = Arc::new(Rocket::reference());
    let scenario = Scenario {
        aim: Aim::RangeM(13_700.0),
        dispersions: OtherDispersions {
            aim_elevation_sd_mrad: 0.5,
            aim_azimuth_sd_mrad: 0.5,
            wind_speed_sd_m_s: 1.0,
            wind_direction_sd_deg: 5.0,
            impulse_sd_percent: 0.3,
        },
        ..Default::default()
    };
    let mix = QualityMix::uniform(&rocket.characteristics, Quality::Low);
    Prepared::new(rocket, EvaluationRequest { scenario, mix, samples: 1000, seed: 5 }, FlightOptions::default()).unwrap()
}

/// The prediction of given inputs is the run's own prediction, bit for bit, when the inputs are
/// the run's own draws (so the QMC rockets are controlled by the same predictor).
#[test]
fn the_prediction_of_given_inputs_is_that_of_the_runs_own_draws() {
    let prepared = spread_run();
    let predictor = LinearPredictor::for_run(&prepared).unwrap();
    let mc = prepared.monte_carlo();
    for i in 0..2000 {
        let launch = std::array::from_fn(|k| mc.other.z(k, i));
        let own = predictor.predict(i);
        assert_eq!(predictor.predict_inputs(&mc.imperfections(i), launch), own, "sample {i}");
        assert!(own.iter().all(|x| x.is_finite() && *x != 0.0), "sample {i}: {own:?}");
    }
}

/// Every random number has its dimension, each coordinate of the first 512 points falls one to
/// a cell of width 1/512 (the prefix is stratified, the property QMC rests on), and the first
/// two dimensions are a (0, 9, 2)-net: one point in each of the 2ᵃ × 2⁹⁻ᵃ boxes.
#[test]
fn the_sobol_draws_are_stratified_in_every_dimension() {
    let prepared = spread_run();
    let draws = SobolDraws::new(prepared.monte_carlo());
    // Four tilts of two numbers each, and five other dispersions of one.
    assert_eq!(draws.dimensions, 4 * 2 + 5);
    let n = 512u32;
    for seed in [0, 7] {
        for dim in 0..draws.dimensions {
            let mut cells = vec![0u32; n as usize];
            for i in 0..n {
                let u = SobolDraws::uniform(i, dim, seed);
                assert!(0.0 < u && u < 1.0, "{u}");
                cells[(u * f64::from(n)) as usize] += 1;
            }
            assert!(cells.iter().all(|&c| c == 1), "seed {seed}, dimension {dim}: {cells:?}");
        }
        for a in 0..=9 {
            let mut boxes = vec![0u32; n as usize];
            for i in 0..n {
                let (x, y) = (SobolDraws::uniform(i, 0, seed), SobolDraws::uniform(i, 1, seed));
                boxes[((x * f64::from(1 << a)) as usize) << (9 - a) | (y * f64::from(1 << (9 - a))) as usize] += 1;
            }
            assert!(boxes.iter().all(|&c| c == 1), "seed {seed}, boxes 2^{a} × 2^{}", 9 - a);
        }
    }
    // The draws are the runner's formulas of them: point 3's first tilt is δ = σ·Φ⁻¹(u₀) at 2π·u₁.
    let (imp, launch) = draws.inputs(3, 7);
    let e = &prepared.monte_carlo().errors[0];
    let u = |d| SobolDraws::uniform(3, d, 7);
    assert_eq!(imp.errors[0], e.value_of(StandardDraws { z: Normal::standard().inverse_cdf(u(0)), u: u(1) }));
    assert!(launch.iter().chain([&imp.impulse_fraction]).all(|x| x.is_finite() && *x != 0.0), "{launch:?}");
}

/// A QMC run is the same at any thread count, and another scramble seed is another run.
#[test]
fn a_qmc_run_is_bit_identical_at_any_thread_count() {
    let prepared = spread_run();
    let predictor = LinearPredictor::for_run(&prepared).unwrap();
    let draws = SobolDraws::new(prepared.monte_carlo());
    let on = |threads: usize, seed: u32| {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| draws.fly(&predictor, 12, seed))
    };
    let one = on(1, 3);
    assert_eq!(one, on(2, 3));
    assert_eq!(one, on(3, 3));
    assert_ne!(one, on(2, 4));
}

/// Replicates of each method and the sizes read from each (prefixes of 500).
const REPLICATES: usize = 200;
const BLOCK: usize = 500;
const SIZES: [usize; 4] = [100, 128, 256, 400];

/// The ways a QMC run of n could state its own interval: k independent scrambles of m = n / k
/// points, the interval from the spread of their k estimates (t with k − 1 degrees of freedom).
const SPLITS: [(usize, usize); 4] = [(4, 25), (4, 32), (4, 100), (10, 40)];

/// One flown rocket: (range m, drift m, predicted shift m).
type Flown = (f64, f64, [f64; 2]);

/// The estimates of one set of rockets.
#[derive(Debug, Clone, Copy)]
struct Estimate {
    plain_m2: f64,
    controlled_m2: f64,
    control_used: bool,
    /// The controlled interval's half-width in ln area, as the run states it (t·sd, the jackknife's).
    stated_half_log: f64,
    /// The mean squared shift from the ideal impact (range, drift), m²: unbiased under either
    /// sampling (a sample variance is not under QMC: its n − 1 over-corrects a mean that varies less).
    second_moment_m2: [f64; 2],
}

fn estimate(prepared: &Prepared, predictor: &LinearPredictor, rockets: &[Flown]) -> Estimate {
    let m = predictor.moments();
    let ideal = prepared.ideal();
    let (r, d): (Vec<f64>, Vec<f64>) = rockets.iter().map(|x| (x.0, x.1)).unzip();
    let p: Vec<[f64; 2]> = rockets.iter().map(|x| x.2).collect();
    let plain = dispersion(&r, &d).unwrap();
    let c = controlled(&r, &d, &p, [ideal.range_m, ideal.drift_m], m.mean_m, m.covariance_m2, &plain).unwrap();
    let n = rockets.len() as f64;
    Estimate {
        plain_m2: plain.area_m2,
        controlled_m2: c.area_m2,
        control_used: c.control_used,
        stated_half_log: t_975(n - 6.0) * c.area_log_sd,
        second_moment_m2: [
            r.iter().map(|x| (x - ideal.range_m).powi(2)).sum::<f64>() / n,
            d.iter().map(|x| (x - ideal.drift_m).powi(2)).sum::<f64>() / n,
        ],
    }
}

/// Mean and sample variance.
fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (mean, x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0))
}

/// The ratio of the sample variances of `num` and `den`, with its 95 % interval from F(r₁ − 1,
/// r₂ − 1) (normal replicates assumed) and a percentile bootstrap's (2000 resamples, assuming
/// nothing of their shape), as "ratio [lo, hi; bootstrap lo, hi]".
fn variance_ratio(num: &[f64], den: &[f64], seed: u64) -> String {
    let (q, m) = (mean_var(num).1, mean_var(den).1);
    let ratio = q / m;
    let f = FisherSnedecor::new((num.len() - 1) as f64, (den.len() - 1) as f64).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut resample = |x: &[f64]| mean_var(&(0..x.len()).map(|_| x[rng.random_range(0..x.len())]).collect::<Vec<_>>()).1;
    let mut boot: Vec<f64> = (0..2000).map(|_| resample(num) / resample(den)).collect();
    boot.sort_by(f64::total_cmp);
    format!("{ratio:.2} [{:.2}, {:.2}; {:.2}, {:.2}]", ratio / f.inverse_cdf(0.975), ratio / f.inverse_cdf(0.025), boot[49], boot[1949])
}

/// sd in percent of ln area.
fn sd_percent(x: &[f64]) -> f64 {
    100.0 * mean_var(x).1.sqrt()
}

#[test]
#[ignore = "the QMC experiment: about 200 000 flights (docs/speed.md, \"Quasi-Monte Carlo (issue 29)\")"]
fn qmc_against_plain_monte_carlo_beside_the_control_variate() {
    let replicates = std::env::var("TOLPLAN_QMC_REPLICATES").map_or(REPLICATES, |v| v.parse().expect("TOLPLAN_QMC_REPLICATES: a count"));
    assert!((10..=100_000 / BLOCK).contains(&replicates), "TOLPLAN_QMC_REPLICATES: 10 to {}", 100_000 / BLOCK);
    let started = std::time::Instant::now();
    let (mut spread_rows, mut interval_rows, mut failures) = (Vec::new(), Vec::new(), Vec::new());
    for (name, label) in [("all_lq", "reference, all LQ"), ("eight_sq", "eight characteristics, all SQ")] {
        let f = fixture(name);
        let prepared = f.prepared();
        let predictor = LinearPredictor::for_run(&prepared).unwrap();
        // Plain Monte Carlo: the fixture's disjoint runs (samples 500·j …, the draws the predictor reads).
        let mc: Vec<Vec<Flown>> = (0..replicates)
            .into_par_iter()
            .map(|j| {
                let s = BLOCK * j..BLOCK * (j + 1);
                let predicted = predictor.predict_all(s.start as u64..s.end as u64);
                s.zip(predicted).map(|(i, p)| (f.range_m[i], f.drift_m[i], p)).collect()
            })
            .collect();
        let draws = SobolDraws::new(prepared.monte_carlo());
        let qmc: Vec<Vec<Flown>> = (0..replicates as u32).map(|seed| draws.fly(&predictor, BLOCK as u32, seed)).collect();
        eprintln!("{label}: {} Sobol' dimensions, {:.0} s so far", draws.dimensions, started.elapsed().as_secs_f64());
        let at =
            |set: &[Vec<Flown>], n: usize| -> Vec<Estimate> { set.par_iter().map(|x| estimate(&prepared, &predictor, &x[..n])).collect() };
        for n in SIZES {
            let (m, q) = (at(&mc, n), at(&qmc, n));
            let ln = |e: &[Estimate], controlled: bool| -> Vec<f64> {
                e.iter().map(|x| if controlled { x.controlled_m2 } else { x.plain_m2 }.ln()).collect()
            };
            let unused = |e: &[Estimate]| e.iter().filter(|x| !x.control_used).count();
            spread_rows.push(format!(
                "| {label} | {n} | {replicates} | {:.2} % | {:.2} % | {} | {:.3} % | {:.3} % | {} | {}, {} |",
                sd_percent(&ln(&m, false)),
                sd_percent(&ln(&q, false)),
                variance_ratio(&ln(&q, false), &ln(&m, false), n as u64),
                sd_percent(&ln(&m, true)),
                sd_percent(&ln(&q, true)),
                variance_ratio(&ln(&q, true), &ln(&m, true), 1000 + n as u64),
                unused(&m),
                unused(&q),
            ));
            // Both methods estimate the same second moments: a draw mapped wrongly (a σ, a roll
            // angle) moves QMC's mean of them by more than five standard errors of the difference.
            for axis in 0..2 {
                let [[mm, mv], [qm, qv]] = [&m, &q].map(|e| {
                    let (mean, var) = mean_var(&e.iter().map(|x| x.second_moment_m2[axis]).collect::<Vec<_>>());
                    [mean, var]
                });
                let se = ((mv + qv) / replicates as f64).sqrt();
                if (qm - mm).abs() > 5.0 * se {
                    failures.push(format!(
                        "{label}, n = {n}, axis {axis}: QMC's mean squared shift {qm:.1} m² against MC's {mm:.1} (se {se:.1})"
                    ));
                }
            }
            // The difference of the means of ln area, its standard error, and the part of it the
            // log's bias (−Var/2, larger at the larger variance) accounts for.
            let diff = |controlled: bool| {
                let ((mm, mv), (qm, qv)) = (mean_var(&ln(&m, controlled)), mean_var(&ln(&q, controlled)));
                format!("{:+.5} ± {:.5} (the log's bias {:+.5})", qm - mm, ((mv + qv) / replicates as f64).sqrt(), (mv - qv) / 2.0)
            };
            eprintln!("{label}, n = {n}: mean ln area QMC − MC: plain {}, controlled {}", diff(false), diff(true));
        }
        // A QMC run's own interval: k scrambles of m points, pooled for the estimate.
        for (k, points) in SPLITS {
            let n = k * points;
            let groups: Vec<(f64, f64)> = (0..replicates / k)
                .into_par_iter()
                .map(|g| {
                    let parts = &qmc[g * k..(g + 1) * k];
                    let each: Vec<f64> = parts.iter().map(|x| estimate(&prepared, &predictor, &x[..points]).controlled_m2.ln()).collect();
                    let pooled: Vec<Flown> = parts.iter().flat_map(|x| x[..points].iter().copied()).collect();
                    let half = t_975(k as f64 - 1.0) * (mean_var(&each).1 / k as f64).sqrt();
                    (estimate(&prepared, &predictor, &pooled).controlled_m2.ln(), half)
                })
                .collect();
            let pooled: Vec<f64> = groups.iter().map(|g| g.0).collect();
            let half = groups.iter().map(|g| g.1).sum::<f64>() / groups.len() as f64;
            let (m, q) = (at(&mc, n), at(&qmc, n));
            let ln = |e: &[Estimate]| -> Vec<f64> { e.iter().map(|x| x.controlled_m2.ln()).collect() };
            let stated = m.iter().map(|x| x.stated_half_log).sum::<f64>() / m.len() as f64;
            interval_rows.push(format!(
                "| {label} | {n} | {k} × {points} | {} | {:.3} % | {:.3} % | {:.3} % | {:.3} % | {:.3} % |",
                groups.len(),
                100.0 * half,
                sd_percent(&pooled),
                100.0 * stated,
                sd_percent(&ln(&m)),
                sd_percent(&ln(&q)),
            ));
        }
    }
    eprintln!("\nThe spread of the estimates (sd of ln area over the R replicates):\n");
    eprintln!(
        "| design | n | R | plain area: MC sd | QMC sd | QMC/MC variance [F 95 %; bootstrap 95 %] | controlled area: MC sd | QMC sd | QMC/MC variance [F 95 %; bootstrap 95 %] | control unused (MC, QMC) |"
    );
    eprintln!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    spread_rows.iter().for_each(|r| eprintln!("{r}"));
    eprintln!("\nA QMC run's own interval of the controlled area (k scrambles of m points), beside plain MC's:\n");
    eprintln!(
        "| design | n | k × m | groups | QMC: mean stated half-width | sd of the pooled estimate | MC: mean stated half-width (jackknife) | MC sd | one QMC run of n: sd |"
    );
    eprintln!("| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    interval_rows.iter().for_each(|r| eprintln!("{r}"));
    eprintln!("\n({:.0} s in all)", started.elapsed().as_secs_f64());
    assert!(failures.is_empty(), "{failures:?}");
}
