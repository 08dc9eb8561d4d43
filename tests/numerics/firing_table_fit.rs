//! The calibration to a firing table (`paper::firing_table`): a table made by tolplan from a design
//! whose drag form factor and specific impulse are known gives them back from a design that starts
//! elsewhere, with ranges alone, with times of flight and with burn-out speeds; its 95 % intervals
//! cover the truth about 95 % of the time on noisy tables whose relative errors have one spread
//! (and too seldom when the errors are a constant number of metres); with two observations there is
//! no interval; and the tables that cannot be fitted are refused with their reason and rows.

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use tolplan::paper::firing_table::{self, FiringPoint, FiringTable, predict_table};
use tolplan::rocket::{RocketDesign, reference_design};

/// The reference with its form factor × 1.07 and its specific impulse × 0.96: the truth.
fn truth() -> (RocketDesign, [f64; 2]) {
    let mut d = reference_design();
    let values = [d.aerodynamics.drag_form_factor() * 1.07, d.motor.specific_impulse_m_s * 0.96];
    *d.aerodynamics.drag_form_factor_mut() = values[0];
    d.motor.specific_impulse_m_s = values[1];
    (d, values)
}

fn elevations() -> Vec<f64> {
    (0..10).map(|k| 10.0 + 5.0 * k as f64).collect() // 10°, 15°, … 55°
}

/// The fitted values over the truth, less 1, for a table of `points` fitted from the reference.
fn recovered(points: Vec<FiringPoint>, truth: [f64; 2]) -> (firing_table::FiringTableFit, [f64; 2]) {
    let table = FiringTable::from_points(points).unwrap();
    let c = firing_table::calibrate(&reference_design(), &table).unwrap();
    let off = [c.fit.parameters[0].value / truth[0] - 1.0, c.fit.parameters[1].value / truth[1] - 1.0];
    (c.fit, off)
}

#[test]
fn a_table_flown_by_a_known_design_gives_its_values_back() {
    let (design, values) = truth();
    let table = predict_table(&design, &elevations()).unwrap();
    let ranges_only: Vec<FiringPoint> =
        table.iter().map(|p| FiringPoint { time_of_flight_s: None, burnout_speed_m_s: None, ..*p }).collect();
    let with_times: Vec<FiringPoint> = table.iter().map(|p| FiringPoint { burnout_speed_m_s: None, ..*p }).collect();
    for (what, points) in [("ranges", ranges_only), ("ranges and times of flight", with_times), ("every column", table)] {
        let (fit, off) = recovered(points, values);
        println!(
            "{what}: form factor {:.7} (truth {:.7}, {:+.2e}), specific impulse {:.4} m/s (truth {:.4}, {:+.2e}); {} iterations, {} flights",
            fit.parameters[0].value, values[0], off[0], fit.parameters[1].value, values[1], off[1], fit.iterations, fit.flights
        );
        // Started 7 % and 4 % away, recovered to 0.5 %: the brief's bound (1e-8 was measured).
        assert!(off[0].abs() < 0.005 && off[1].abs() < 0.005, "{what}: {off:?}");
        assert!(fit.converged && fit.rms.range_m < 0.01, "{what}: {:?}", fit.rms);
        // Each interval is there, about the value, and tight: the residuals are the flights' own
        // error (the coverage of noisy tables is the next test's).
        for p in &fit.parameters {
            let [lo, hi] = p.interval_95.expect("an interval with n > p");
            assert!(lo < p.value && p.value < hi && hi - lo < 1e-4 * p.value, "{what}: {p:?}");
        }
        assert!(fit.spin.starts_with("not fitted"), "{}", fit.spin);
    }
}

/// How often, of `trials` noisy copies of the truth's table at 10–55° (ranges only, `noisy` adding
/// the error), each value's 95 % interval holds the truth.
fn coverage(trials: usize, seed: u64, noisy: impl Fn(f64, &mut ChaCha8Rng) -> f64) -> [usize; 2] {
    let (design, values) = truth();
    let table = predict_table(&design, &elevations()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut covered = [0, 0];
    for _ in 0..trials {
        let points: Vec<FiringPoint> = table
            .iter()
            .map(|p| FiringPoint { range_m: noisy(p.range_m, &mut rng), time_of_flight_s: None, burnout_speed_m_s: None, ..*p })
            .collect();
        let (fit, _) = recovered(points, values);
        for k in 0..2 {
            let [lo, hi] = fit.parameters[k].interval_95.unwrap();
            covered[k] += usize::from(lo <= values[k] && values[k] <= hi);
        }
    }
    covered
}

/// With a relative error of one spread (0.2 % of each range, σ), as the fit assumes, each 95 %
/// interval holds the truth in 88–100 of 100 tables (95 ± 2.3 σ of a binomial count). With a
/// constant error in metres (30 m, σ, at every range) the short ranges' relative errors are larger
/// than the long ones', the fit's single residual variance is wrong, and the intervals are too
/// narrow: they hold the truth in fewer than 92 of 100 (docs/model.md gives both). Measured when
/// written: 95 and 95; 88 and 88.
#[test]
fn the_intervals_cover_the_truth_when_the_relative_errors_have_one_spread() {
    let relative = Normal::new(0.0, 0.002).unwrap();
    let covered = coverage(100, 7, |r, rng| r * (1.0 + relative.sample(rng)));
    println!("relative error 0.2 %: covered form factor {} of 100, specific impulse {} of 100", covered[0], covered[1]);
    assert!(covered.iter().all(|c| (88..=100).contains(c)), "{covered:?} of 100");
    let metres = Normal::new(0.0, 30.0).unwrap();
    let covered = coverage(100, 8, |r, rng| r + metres.sample(rng));
    println!("error 30 m: covered form factor {} of 100, specific impulse {} of 100", covered[0], covered[1]);
    assert!(covered.iter().all(|c| *c < 92), "{covered:?} of 100: the intervals now hold with absolute errors; say so in docs/model.md");
}

#[test]
fn as_many_observations_as_parameters_give_no_interval() {
    let (design, values) = truth();
    let points: Vec<FiringPoint> = predict_table(&design, &[15.0, 40.0])
        .unwrap()
        .iter()
        .map(|p| FiringPoint { time_of_flight_s: None, burnout_speed_m_s: None, ..*p })
        .collect();
    let (fit, off) = recovered(points, values);
    assert!(off[0].abs() < 0.005 && off[1].abs() < 0.005, "{off:?}");
    assert_eq!(fit.degrees_of_freedom, 0);
    assert!(fit.parameters.iter().all(|p| p.interval_95.is_none() && p.standard_error.is_none()), "{:?}", fit.parameters);
    assert!(fit.interval_note.as_deref().is_some_and(|n| n.contains("cannot be estimated")), "{:?}", fit.interval_note);
}

#[test]
fn tables_that_cannot_be_fitted_are_refused_with_the_reason() {
    // One elevation, however many rounds.
    let one = "elevation_deg,range_m,time_of_flight_s\n30,16360,49.1\n30,16420,49.3\n30,16390,49.2\n";
    let e = FiringTable::from_csv(one).unwrap_err();
    assert_eq!(e.field, "firing_table");
    assert!(e.rule.contains("one elevation cannot separate the drag from the impulse"), "{e}");
    // A range that falls as the elevation rises, below 45°: both rows named.
    let falling = "elevation_deg,range_m\n10,8311\n20,13218\n30,12364\n40,18300\n";
    let e = FiringTable::from_csv(falling).unwrap_err();
    assert_eq!(e.field, "row 4, range_m");
    assert!(e.rule.contains("row 3 (20°)") && e.rule.contains("row 4 (30°)") && e.rule.contains("below 45°"), "{e}");
    // A motor half again as strong as the design's: the fit would leave the sane range.
    let mut strong = reference_design();
    strong.motor.specific_impulse_m_s *= 1.7;
    let table = FiringTable::from_points(predict_table(&strong, &[15.0, 30.0, 45.0]).unwrap()).unwrap();
    let e = firing_table::calibrate(&reference_design(), &table).unwrap_err();
    assert_eq!(e.field, "motor.specific_impulse_m_s", "{e}");
    assert!(e.rule.contains("sane range"), "{e}");
}
