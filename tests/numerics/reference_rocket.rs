//! The reference 122 mm rocket against the paper (§5): its mass properties, and the ideal
//! trajectory at 13 700 m and the maximum range.

use tolplan::flight::{Environment, FlightOptions, Scenario, ideal_flight_at_range, max_range};
use tolplan::paper::calibration;
use tolplan::rocket::calibration::{self as values, REFERENCE};
use tolplan::rocket::{PartRole, Rocket};

fn within(value: f64, paper: f64, rel: f64) -> bool {
    (value / paper - 1.0).abs() <= rel
}

#[test]
fn ideal_mass_properties_match_the_paper_within_1_percent() {
    // Paper §5: m0 = 66.6 kg, m_P0 = 20.5 kg, m_H = 18.4 kg, m_E = 6.4 kg, Ix0 = 0.1499 kg·m²,
    // Iy0 = Iz0 = 41.58 kg·m², L = 2.87 m.
    let r = Rocket::reference();
    let all = r.ideal_at_ignition();
    let by_role = |roles: &[PartRole]| -> f64 {
        r.design.parts.iter().filter(|p| roles.contains(&p.role)).map(|p| p.mass_properties().mass_kg).sum()
    };
    let i = &all.inertia_kg_m2;
    for (name, value, paper) in [
        ("total mass", all.mass_kg, 66.6),
        ("propellant", by_role(&[PartRole::Propellant]), 20.5),
        ("warhead", by_role(&[PartRole::Warhead, PartRole::Explosive]), 18.4),
        ("explosive", by_role(&[PartRole::Explosive]), 6.4),
        ("Ix0", i[(0, 0)], 0.1499),
        ("Iy0", i[(1, 1)], 41.58),
        ("Iz0", i[(2, 2)], 41.58),
        ("length", r.design.length_m, 2.87),
    ] {
        assert!(within(value, paper, 0.01), "{name}: {value} against the paper's {paper}");
    }
    // The ideal rocket is axisymmetric: no products of inertia, centre of gravity on the axis.
    assert!(i[(0, 1)].abs() < 1e-12 && i[(0, 2)].abs() < 1e-12 && i[(1, 2)].abs() < 1e-12);
    assert!(all.cg_m.y.abs() < 1e-15 && all.cg_m.z.abs() < 1e-15);
}

#[test]
fn ideal_trajectory_at_13_7_km_matches_the_paper() {
    // Paper §5 (Figure 9): flight time 34 s, apex 1367 m, maximum speed 702 m/s, final speed
    // 307 m/s. Bounds from the issue: ±3 %, ±5 %, ±2 %, ±5 %. The maximum speed is calibrated (the
    // specific impulse); the other three are predictions.
    let rocket = Rocket::reference();
    let env = Environment::new(&Scenario::default()).unwrap();
    let f = ideal_flight_at_range(&rocket, &env, 13_700.0, &FlightOptions::default()).unwrap();
    assert!((f.impact.range_m - 13_700.0).abs() < 0.01, "aimed range {}", f.impact.range_m);
    assert!(within(f.impact.time_s, 34.0, 0.03), "flight time {}", f.impact.time_s);
    assert!(within(f.apex_m, 1367.0, 0.05), "apex {}", f.apex_m);
    assert!(within(f.max_speed_m_s, 702.0, 0.02), "maximum speed {}", f.max_speed_m_s);
    assert!(within(f.impact.speed_m_s, 307.0, 0.05), "impact speed {}", f.impact.speed_m_s);
}

#[test]
fn maximum_range_is_20_4_km() {
    let rocket = Rocket::reference();
    let env = Environment::new(&Scenario::default()).unwrap();
    let (qe, range) = max_range(&rocket, &env, &FlightOptions::default()).unwrap();
    assert!(within(range, 20_400.0, 0.01), "maximum range {range}");
    assert!((35.0..60.0).contains(&qe.to_degrees()), "elevation of maximum range {}", qe.to_degrees());
}

#[test]
fn calibrated_values_still_meet_their_targets() {
    // Tighter than the paper bounds: a change to the model that moves these by more than 0.1 %
    // needs `tolplan calibrate` to be run again and `rocket::calibration::REFERENCE` updated.
    let check = calibration::check(&REFERENCE, &FlightOptions::default()).unwrap();
    assert!(within(check.max_range_m, values::MAX_RANGE_TARGET_M, 0.001), "{check:?}");
    assert!(within(check.reference_max_speed_m_s, values::MAX_SPEED_TARGET_M_S, 0.001), "{check:?}");
}

#[test]
fn launch_tube_releases_the_rocket_at_the_groove_spin() {
    // rocket-data.md §6.2's point-mass estimate: about 45 m/s at the end of a 3 m tube. The spin at
    // the exit is the groove's, 2π v / lead.
    let rocket = Rocket::reference();
    let env = Environment::new(&Scenario::default()).unwrap();
    let f = ideal_flight_at_range(&rocket, &env, 13_700.0, &FlightOptions::default()).unwrap();
    let exit = f.tube_exit;
    assert!((40.0..50.0).contains(&exit.speed_m_s), "exit speed {}", exit.speed_m_s);
    let groove = std::f64::consts::TAU * exit.speed_m_s / rocket.design.launcher.groove_lead_m;
    assert!((exit.spin_rad_s - groove).abs() < 1e-12);
}
