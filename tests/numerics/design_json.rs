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

/// Every property of every object in the design's JSON Schema, with its path.
fn properties(schema: &serde_json::Value) -> Vec<(String, serde_json::Value)> {
    fn walk(node: &serde_json::Value, path: &str, out: &mut Vec<(String, serde_json::Value)>) {
        let Some(object) = node.as_object() else { return };
        if let Some(props) = object.get("properties").and_then(|p| p.as_object()) {
            for (name, p) in props {
                out.push((format!("{path}.{name}"), p.clone()));
                walk(p, &format!("{path}.{name}"), out);
            }
        }
        for key in ["oneOf", "anyOf", "allOf"] {
            for (i, s) in object.get(key).and_then(|v| v.as_array()).into_iter().flatten().enumerate() {
                walk(s, &format!("{path}.{key}[{i}]"), out);
            }
        }
        if let Some(items) = object.get("items") {
            walk(items, &format!("{path}[]"), out);
        }
    }
    let mut out = Vec::new();
    walk(schema, "design", &mut out);
    for (name, def) in schema["$defs"].as_object().unwrap() {
        walk(def, name, &mut out);
    }
    out
}

/// The served schema is generated from the types, and every field of every type has a
/// description (its doc comment): a field added without one fails here, naming it.
#[test]
fn every_field_of_the_design_schema_has_a_description() {
    let schema = tolplan::rocket::schema::design_schema();
    let props = properties(&schema);
    assert!(props.len() > 100, "the walk found only {} fields", props.len());
    let missing: Vec<&String> =
        props.iter().filter(|(_, p)| p.get("description").and_then(|d| d.as_str()).is_none_or(str::is_empty)).map(|(n, _)| n).collect();
    assert!(missing.is_empty(), "fields without a description: {missing:?}");
    // Spot checks that the walk reaches the nested types.
    for field in
        ["Motor.thrust_profile", "FinSet.sweep_length_m", "Aerodynamics.cmq", "Characteristic.pivot_station_m", "Solid.oneOf[3].count"]
    {
        assert!(props.iter().any(|(n, _)| n == field), "{field} not in the schema");
    }
}

/// The reference design, the designs of static/examples and a design from geometry validate
/// against the schema; a design with a wrong type or an unknown field does not.
#[test]
fn the_reference_and_example_designs_validate_against_the_schema() {
    let schema = tolplan::rocket::schema::design_schema();
    let validator = jsonschema::validator_for(&schema).expect("the schema compiles");
    let examples = format!("{}/static/examples", env!("CARGO_MANIFEST_DIR"));
    let mut designs = vec![
        ("reference".to_string(), serde_json::to_value(reference_design()).unwrap()),
        ("from geometry".to_string(), serde_json::to_value(tolplan::rocket::reference_design_from_geometry()).unwrap()),
    ];
    for entry in std::fs::read_dir(&examples).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
            // The examples directory also holds goals and cost tables: a design has parts.
            if v.get("parts").is_some() {
                designs.push((path.display().to_string(), v));
            }
        }
    }
    assert!(designs.len() >= 5, "{:?}", designs.iter().map(|d| &d.0).collect::<Vec<_>>());
    for (name, d) in &designs {
        let errors: Vec<String> = validator.iter_errors(d).map(|e| format!("{}: {e}", e.instance_path())).collect();
        assert!(errors.is_empty(), "{name}: {errors:?}");
        let parsed: RocketDesign = serde_json::from_value(d.clone()).unwrap_or_else(|e| panic!("{name}: {e}"));
        Rocket::new(parsed).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let mut bad = designs[0].1.clone();
    bad["length_m"] = serde_json::json!("long");
    assert!(!validator.is_valid(&bad));
    let mut bad = designs[0].1.clone();
    bad["motor"]["colour"] = serde_json::json!("red");
    assert!(!validator.is_valid(&bad));
    let mut bad = designs[1].1.clone();
    bad["aerodynamics"]["from_geometry"]["fins"][0]["count"] = serde_json::json!(9);
    assert!(!validator.is_valid(&bad), "a count outside 3–8 is outside the schema's range");
}

/// A design from geometry reads back as it was written, and a fault inside its geometry is named
/// with its path.
#[test]
fn a_design_from_geometry_round_trips_and_names_its_faults() {
    let d = tolplan::rocket::reference_design_from_geometry();
    let text = serde_json::to_string(&d).unwrap();
    assert_eq!(serde_json::from_str::<RocketDesign>(&text).unwrap(), d);
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["aerodynamics"]["from_geometry"]["fins"][0]["count"] = serde_json::json!("four");
    let e = serde_json::from_value::<RocketDesign>(v.clone()).unwrap_err().to_string();
    assert!(e.contains("from_geometry.fins[0].count"), "{e}");
    v["aerodynamics"]["from_geometry"]["fins"][0]["count"] = serde_json::json!(2);
    let parsed: RocketDesign = serde_json::from_value(v).unwrap();
    assert_eq!(Rocket::new(parsed).unwrap_err().field, "aerodynamics.from_geometry.fins[0].count");
}
