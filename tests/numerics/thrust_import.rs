//! A static-firing curve imported into the reference design: the made-up 122 mm-class motor of
//! `tests/data/tp122.eng` (26 points, 1.90 s, 20.5 kg, 26 kN at its peak) put into the design's
//! motor, the rocket built, and its own thrust curve integrated over its burn against the file's
//! points, summed here from the file's text; then flown. A CSV of the same points gives the same
//! import.

use tolplan::flight::{self, Environment, FlightOptions, Scenario};
use tolplan::rocket::import::{self, ThrustImport};
use tolplan::rocket::{Imperfections, Rocket, reference_design};

fn eng_text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/tp122.eng")).unwrap()
}

/// The file's header fields and its (time, thrust) points, read here without the importer.
fn file_points(text: &str) -> (Vec<String>, Vec<(f64, f64)>) {
    let mut lines = text.lines().filter(|l| !l.trim_start().starts_with(';') && !l.trim().is_empty());
    let header = lines.next().unwrap().split_whitespace().map(str::to_string).collect();
    let points = lines
        .map(|l| {
            let mut f = l.split_whitespace().map(|x| x.parse::<f64>().unwrap());
            (f.next().unwrap(), f.next().unwrap())
        })
        .collect();
    (header, points)
}

/// ∫ F dt of a piecewise-linear curve through (0, 0) and `points`, N·s.
fn trapezoid(points: &[(f64, f64)]) -> f64 {
    std::iter::once((0.0, 0.0))
        .chain(points.iter().copied())
        .collect::<Vec<_>>()
        .windows(2)
        .map(|w| (w[1].0 - w[0].0) * (w[0].1 + w[1].1) / 2.0)
        .sum()
}

#[test]
fn the_rocket_burns_the_files_impulse_over_the_files_time_and_flies() {
    let text = eng_text();
    let (header, points) = file_points(&text);
    assert!((20..=30).contains(&points.len()), "{} points", points.len());
    let file_impulse = trapezoid(&points);
    let file_burn_s = points.last().unwrap().0;
    let file_mass_kg: f64 = header[4].parse().unwrap();

    let curve = import::eng::parse(&text).unwrap();
    let design = import::apply_to(&reference_design(), &curve).unwrap();
    let rocket = Rocket::new(design).unwrap();

    // The rocket's own curve, integrated by the midpoint rule on a fine grid of its own (not its
    // breakpoints): exact on each linear piece but for the few cells that straddle a kink.
    let thrust = &rocket.thrust;
    let n = 200_000;
    let h = thrust.burn_time_s / n as f64;
    let flown_impulse: f64 = (0..n).map(|i| thrust.thrust_n((i as f64 + 0.5) * h) * h).sum();
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    assert!(rel(flown_impulse, file_impulse) < 1e-3, "impulse {flown_impulse} N·s, the file's {file_impulse}");
    assert!(rel(thrust.total_impulse_n_s(), file_impulse) < 1e-3, "{} against {file_impulse}", thrust.total_impulse_n_s());
    assert!(rel(thrust.burn_time_s, file_burn_s) < 1e-3, "burn {} s, the file's {file_burn_s}", thrust.burn_time_s);
    // Point for point: the rescaled profile is the file's curve.
    for &(t, f) in &points[..points.len() - 1] {
        assert!((thrust.thrust_n(t) - f).abs() < 1e-6 * curve.max_thrust_n, "at {t} s: {} N, the file's {f}", thrust.thrust_n(t));
    }
    let propellant_kg: f64 = rocket.groups.iter().filter(|g| g.burning).map(|g| g.props.mass_kg).sum();
    assert!(rel(propellant_kg, file_mass_kg) < 1e-3, "{propellant_kg} kg, the header's {file_mass_kg}");

    // Flown at the elevation that takes the reference rocket to 13.7 km: the curve carries about
    // the reference motor's impulse (40 684 against 40 648 N·s), so it lands within 10 % of it.
    let env = Environment::new(&Scenario::default()).unwrap();
    let opts = FlightOptions::default();
    let qe = flight::qe_for_range(&Rocket::reference(), &env, 13_700.0, &opts).unwrap();
    let f = flight::fly(&rocket, &Imperfections::none(), &env, qe, &opts).unwrap();
    assert!(f.impact.range_m > 0.0 && rel(f.impact.range_m, 13_700.0) < 0.10, "range {} m at {} deg", f.impact.range_m, qe.to_degrees());
    assert!(f.max_speed_m_s > 600.0 && f.max_speed_m_s < 800.0, "max speed {} m/s", f.max_speed_m_s);
}

#[test]
fn a_csv_of_the_same_points_gives_the_same_import() {
    let text = eng_text();
    let (_, points) = file_points(&text);
    let csv: String = std::iter::once("time_s,thrust_n\n".to_string()).chain(points.iter().map(|(t, f)| format!("{t},{f}\n"))).collect();
    let from_eng = import::eng::parse(&text).unwrap();
    let from_csv = import::thrust_csv::parse(&csv, &from_eng.name).unwrap();
    // The same but for what only a .eng header says.
    assert_eq!(from_csv.propellant_mass_kg, None);
    assert_eq!(ThrustImport { propellant_mass_kg: from_eng.propellant_mass_kg, ..from_csv.clone() }, from_eng);
    // And it makes the same motor.
    let design = reference_design();
    assert_eq!(import::apply_to(&design, &from_csv).unwrap().motor, import::apply_to(&design, &from_eng).unwrap().motor);
}
