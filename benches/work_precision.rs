//! Work against precision of the flight integration: for each method and tolerance, the impact
//! error of the ideal rocket and of 40 Monte Carlo rockets of the worst quality (Low on every step)
//! against runs at rtol 1e-12, with the right-hand-side evaluations and the time per flight.
//! Run with `cargo bench --bench work_precision`; docs/speed.md (Accuracy and work) quotes it, and the
//! default tolerance was chosen from it (worst error under 1 cm).

use std::time::Instant;

use tolplan::dispersion::{ErrorDraw, imperfections};
use tolplan::flight::{Environment, FlightOptions, Impact, Method, Scenario, fly};
use tolplan::quality::{Quality, QualityMix};
use tolplan::rocket::{Imperfections, Rocket};

const ROCKETS: u64 = 40;
const PASSES: usize = 5;

fn main() {
    let rocket = Rocket::reference();
    let env = Environment::new(&Scenario::default()).unwrap();
    let base = FlightOptions::default();
    let qe = 18.452f64.to_radians();
    let draws = ErrorDraw::of(&rocket, &QualityMix::uniform(&rocket.characteristics, Quality::Low), 7).unwrap();
    let rockets: Vec<Imperfections> = [Imperfections::none()].into_iter().chain((0..ROCKETS).map(|i| imperfections(&draws, i))).collect();
    let impacts = |o: &FlightOptions| -> (Vec<Impact>, usize) {
        let flights: Vec<_> = rockets.iter().map(|imp| fly(&rocket, imp, &env, qe, o).unwrap()).collect();
        let evaluations = flights.iter().map(|f| f.work.rhs_evaluations).sum::<usize>() / flights.len();
        (flights.into_iter().map(|f| f.impact).collect(), evaluations)
    };
    let (reference, _) = impacts(&FlightOptions { rtol: 1e-12, atol: 1e-11, ..base });
    println!("{} rockets (the ideal one and {ROCKETS} Low-quality ones, seed 7), QE 18.452 deg, atol = 10 rtol", rockets.len());
    println!("method   rtol    worst error m  mean error m  evaluations/flight  ms/flight (median of {PASSES} passes)");
    for method in [Method::Dop853, Method::Dopri5] {
        for rtol in [1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 1e-7] {
            let o = FlightOptions { method, rtol, atol: 10.0 * rtol, ..base };
            let (got, evaluations) = impacts(&o);
            let errors: Vec<f64> = got.iter().zip(&reference).map(|(a, b)| (a.range_m - b.range_m).hypot(a.drift_m - b.drift_m)).collect();
            let worst = errors.iter().copied().fold(0.0, f64::max);
            let mean = errors.iter().sum::<f64>() / errors.len() as f64;
            let mut times: Vec<f64> = (0..PASSES)
                .map(|_| {
                    let start = Instant::now();
                    std::hint::black_box(impacts(&o));
                    start.elapsed().as_secs_f64() * 1e3 / rockets.len() as f64
                })
                .collect();
            times.sort_by(f64::total_cmp);
            let default = if o == base { "  (default)" } else { "" };
            println!(
                "{:<8} {rtol:.0e}  {worst:>13.4}  {mean:>12.4}  {evaluations:>18}  {:>9.3}{default}",
                format!("{method:?}"),
                times[PASSES / 2]
            );
        }
    }
}
