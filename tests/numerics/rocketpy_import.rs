//! A RocketPy-style rocket description (src/rocket/import/rocketpy.rs) becomes a tolplan design
//! that passes every check and keeps the described masses, and a part tolplan cannot map is
//! refused by name.

use tolplan::flight::{Environment, FlightOptions, Scenario, max_range};
use tolplan::rocket::Rocket;
use tolplan::rocket::import::rocketpy::RocketPyRocket;

fn calisto() -> serde_json::Value {
    serde_json::from_str(include_str!("../data/rocketpy-calisto.json")).unwrap()
}

/// RocketPy's Calisto example (its dimensions, a made-up thrust curve): the imported design is
/// built with every check (fit, flyability: stable, damped), its dry rocket keeps the given mass,
/// centre of gravity and pitch inertia to rounding, the whole rocket weighs the dry rocket, the
/// motor's dry mass and the grains, and it flies.
#[test]
fn a_rocketpy_rocket_imports_into_a_design_that_passes_the_checks() {
    let described: RocketPyRocket = serde_json::from_value(calisto()).unwrap();
    let import = described.to_design().unwrap();
    let rocket = Rocket::new(import.design.clone()).unwrap_or_else(|e| panic!("{e}"));
    let grains = 5.0 * 1815.0 * std::f64::consts::PI * (0.033f64.powi(2) - 0.015f64.powi(2)) * 0.12;
    let total = rocket.ideal_at_ignition();
    assert!((total.mass_kg - (14.426 + 1.815 + grains)).abs() < 1e-9, "{}", total.mass_kg);
    // The dry rocket's two cylinders: mass, centre (station 1.278, the origin of the tail-to-nose
    // frame, measured from the nose at 1.278) and pitch inertia about it.
    let airframe: Vec<_> = import.design.parts.iter().filter(|p| p.name.starts_with("airframe")).map(|p| p.mass_properties()).collect();
    let pair = tolplan::rocket::MassProperties::combine(&airframe);
    assert!((pair.mass_kg - 14.426).abs() < 1e-12);
    assert!((-pair.cg_m.x - 1.278).abs() < 1e-12, "{}", -pair.cg_m.x);
    assert!((pair.inertia_kg_m2[(1, 1)] / 6.321 - 1.0).abs() < 1e-9, "{}", pair.inertia_kg_m2[(1, 1)]);
    // The nozzle at the motor's origin (station 1.278 + 1.255) and the fins where RocketPy puts them.
    assert!((import.design.motor.nozzle_station_m - 2.533).abs() < 1e-12);
    let tolplan::rocket::AerodynamicsSpec::FromGeometry(g) = &import.design.aerodynamics else { panic!("from geometry") };
    assert!((g.from_geometry.fins[0].station_m - (1.278 + 1.04956)).abs() < 1e-12);
    assert!((import.thrust.total_impulse_n_s / (import.design.motor.specific_impulse_m_s * grains) - 1.0).abs() < 1e-12);
    assert!(import.ignored.iter().any(|i| i.starts_with("rocket.power_on_drag")));
    let env = Environment::new(&Scenario::default()).unwrap();
    let (_, range_m) = max_range(&rocket, &env, &FlightOptions::default()).unwrap();
    assert!(range_m > 1000.0, "{range_m}");
    println!(
        "imported: {} parts, {:.3} kg, max range {range_m:.0} m; roll inertia {:.4} kg·m² modelled for {:.4} given",
        import.design.parts.len(),
        total.mass_kg,
        import.roll_inertia_modelled_kg_m2,
        import.roll_inertia_given_kg_m2
    );
}

/// Parachutes, rail buttons and other parts tolplan cannot model are refused, each by name, in
/// one message; an unknown key is refused by the parser with its name.
#[test]
fn unmapped_parts_are_refused_by_name() {
    let mut v = calisto();
    v["parachutes"] = serde_json::json!([{"name": "Main", "cd_s": 10.0}, {"name": "Drogue", "cd_s": 1.0}]);
    v["rail_buttons"] = serde_json::json!({"upper_button_position": 0.08});
    let e = serde_json::from_value::<RocketPyRocket>(v).unwrap().to_design().unwrap_err();
    assert_eq!(e.field, "parachutes[0]");
    for name in ["parachutes[0] (\"Main\")", "parachutes[1] (\"Drogue\")", "rail_buttons"] {
        assert!(e.rule.contains(name), "{e}");
    }
    let mut v = calisto();
    v["nose"]["kind"] = serde_json::json!("powerseries");
    let e = serde_json::from_value::<RocketPyRocket>(v).unwrap().to_design().unwrap_err();
    assert_eq!(e.field, "nose.kind");
    let mut v = calisto();
    v["motor"]["thrust_source"] = serde_json::json!("Cesaroni_M1670.eng");
    let e = serde_json::from_value::<RocketPyRocket>(v).unwrap().to_design().unwrap_err();
    assert_eq!(e.field, "motor.thrust_source");
    let mut v = calisto();
    v["motor"]["thrust_source"][3] = serde_json::json!([0.1, 1900.0]);
    let e = serde_json::from_value::<RocketPyRocket>(v).unwrap().to_design().unwrap_err();
    assert_eq!(e.field, "motor.thrust_source[3].time_s", "{e}");
    let mut v = calisto();
    v["buttons"] = serde_json::json!(1);
    let e = serde_json::from_value::<RocketPyRocket>(v).unwrap_err().to_string();
    assert!(e.contains("buttons"), "{e}");
}
