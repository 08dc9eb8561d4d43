//! The rocket design as a JSON document: round trip, and the validation of bad designs.

use tolplan::rocket::{Rocket, RocketDesign, Solid, reference_design};

#[test]
fn reference_design_round_trips_through_json() {
    let d = reference_design();
    let json = serde_json::to_string_pretty(&d).unwrap();
    let back: RocketDesign = serde_json::from_str(&json).unwrap();
    assert_eq!(back, d);
    let a = Rocket::new(back).unwrap().ideal_at_ignition();
    let b = Rocket::reference().ideal_at_ignition();
    assert_eq!(a, b);
}

#[test]
fn a_part_given_by_density_gets_its_mass_from_its_volume() {
    // A steel tube, 1.9 m × (61 mm − 59 mm): volume π(r_o² − r_i²)L, mass ρV.
    let mut d = reference_design();
    let case = d.parts.iter_mut().find(|p| p.name == "motor_case").unwrap();
    case.mass_kg = None;
    case.density_kg_m3 = Some(7850.0);
    let volume = std::f64::consts::PI * (0.061f64.powi(2) - 0.059f64.powi(2)) * 1.90;
    let mass = Rocket::new(d).unwrap().ideal_at_ignition().mass_kg;
    let reference = Rocket::reference().ideal_at_ignition().mass_kg;
    assert!((mass - (reference - 19.4 + 7850.0 * volume)).abs() < 1e-9);
}

fn rejected(edit: impl FnOnce(&mut RocketDesign)) -> (String, String) {
    let mut d = reference_design();
    edit(&mut d);
    let e = Rocket::new(d).unwrap_err();
    (e.field, e.rule)
}

#[test]
fn negative_dimension_is_refused_with_the_field() {
    let (field, rule) = rejected(|d| d.parts[1].solid = Solid::Cylinder { length_m: -0.45, outer_radius_m: 0.061, inner_radius_m: 0.042 });
    assert_eq!(field, "parts[1].solid");
    assert!(rule.contains("length_m must be a finite number > 0"), "{rule}");
}

#[test]
fn unsorted_table_is_refused() {
    let (field, rule) = rejected(|d| d.aerodynamics.tables_mut().unwrap().mach.swap(2, 3));
    assert_eq!(field, "aerodynamics.mach[3]");
    assert!(rule.contains("sorted"), "{rule}");
    let (field, _) = rejected(|d| d.aerodynamics.tables_mut().unwrap().drag_law.mach[5] = f64::NAN);
    assert_eq!(field, "aerodynamics.drag_law.mach[5]");
}

#[test]
fn impossible_mass_properties_are_refused() {
    let (field, _) = rejected(|d| d.parts[0].mass_kg = Some(0.0));
    assert_eq!(field, "parts[0].mass_kg");
    let (field, rule) = rejected(|d| d.parts[0].density_kg_m3 = Some(7800.0));
    assert_eq!(field, "parts[0].mass_kg");
    assert!(rule.contains("exactly one"), "{rule}");
    let (field, rule) = rejected(|d| d.parts.retain(|p| p.name != "propellant_grain"));
    assert_eq!(field, "parts");
    assert!(rule.contains("propellant"), "{rule}");
    let (field, _) = rejected(|d| d.parts[1].solid = Solid::Cylinder { length_m: 0.45, outer_radius_m: 0.04, inner_radius_m: 0.042 });
    assert_eq!(field, "parts[1].solid");
}

#[test]
fn geometry_must_fit_the_rocket() {
    let (field, rule) = rejected(|d| d.parts[8].station_m = 2.0);
    assert_eq!(field, "parts[8].solid");
    assert!(rule.contains("past the rocket's length_m"), "{rule}");
    // An older design, without a characteristics list, places the paper's four by two stations:
    // its warhead parts must lie forward of the joint.
    let (field, _) = rejected(|d| {
        d.characteristics.clear();
        d.warhead_joint_station_m = Some(0.5);
        d.propellant_pivot_station_m = Some(1.63);
    });
    assert_eq!(field, "parts[1].role");
    let (field, _) = rejected(|d| d.characteristics[1].pivot_station_m = Some(3.5));
    assert_eq!(field, "characteristics[1].pivot_station_m");
    let (field, _) = rejected(|d| d.motor.nozzle_station_m = 3.5);
    assert_eq!(field, "motor.nozzle_station_m");
}

#[test]
fn unknown_fields_and_wrong_types_are_refused_by_the_parser() {
    let mut v = serde_json::to_value(reference_design()).unwrap();
    v["motor"]["burn_time"] = serde_json::json!(1.9);
    let e = serde_json::from_value::<RocketDesign>(v).unwrap_err().to_string();
    assert!(e.contains("unknown field `burn_time`"), "{e}");
    let mut v = serde_json::to_value(reference_design()).unwrap();
    v["length_m"] = serde_json::json!("long");
    assert!(serde_json::from_value::<RocketDesign>(v).is_err());
}
