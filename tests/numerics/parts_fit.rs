//! Parts that fit (issue 23, item 4): a tilted or offset part is checked at its characteristic's
//! limits against the parts around it, and a fill moves its case's bore with it.
//!
//! - The grain, tilted to its limit by the flight's own rotation, clears the motor case by what the
//!   check says (the surface's points turned one by one, not the check's formula).
//! - The reference design and the eight-characteristic example fit; a tolerance or an offset that
//!   puts a part through its neighbour, a warhead bore that cuts through its case, and model 3's
//!   layout (a 7.5 mm gap) are refused, naming the characteristic and the clearance.
//! - The explosive's tilt moves the case's bore with it: the centre of gravity moves by the fill's
//!   first moment less that of the case material its bore displaces (a closed form).

use nalgebra::Vector3;
use tolplan::rocket::fit::Relation;
use tolplan::rocket::{ErrorValue, Imperfections, Misalignment, Rocket, RocketDesign, Solid, reference_design};

fn eight() -> RocketDesign {
    serde_json::from_str(include_str!("../../static/examples/eight-characteristics.json")).unwrap()
}

fn part_index(d: &RocketDesign, name: &str) -> usize {
    d.parts.iter().position(|p| p.name == name).unwrap()
}

fn characteristic_index(d: &RocketDesign, name: &str) -> usize {
    d.characteristics.iter().position(|c| c.name == name).unwrap()
}

fn radii(solid: &Solid) -> (f64, f64, f64) {
    match *solid {
        Solid::Cylinder { length_m, outer_radius_m, inner_radius_m } => (length_m, outer_radius_m, inner_radius_m),
        Solid::Shell { length_m, front_radius_m, wall_thickness_m, .. } => (length_m, front_radius_m, front_radius_m - wall_thickness_m),
        _ => panic!("a cylinder or a shell"),
    }
}

#[test]
fn the_grain_tilted_to_its_limit_clears_the_case_by_what_the_check_says() {
    let rocket = Rocket::reference();
    let d = &rocket.design;
    let (grain, case) = (part_index(d, "propellant_grain"), part_index(d, "motor_case"));
    let k = characteristic_index(d, "propellant");
    let c = &d.characteristics[k];
    let (length_m, outer_m, _) = radii(&d.parts[grain].solid);
    let (_, _, case_bore_m) = radii(&d.parts[case].solid);
    let pivot = Vector3::new(-c.pivot_station_m.unwrap(), 0.0, 0.0);
    let front_m = d.parts[grain].station_m;
    // The grain's surface, turned by the flight's own rotation to the limit, in several directions:
    // the farthest any point of its two end circles gets from the axis.
    let mut farthest_m: f64 = 0.0;
    for phi_deg in [0.0, 37.0, 90.0, 200.0] {
        let rotation = Misalignment::from_deg(c.usl, phi_deg).rotation();
        for station_m in [front_m, front_m + length_m] {
            for i in 0..3600 {
                let psi = f64::from(i) / 3600.0 * std::f64::consts::TAU;
                let point = Vector3::new(-station_m, outer_m * psi.cos(), outer_m * psi.sin());
                let moved = pivot + rotation * (point - pivot);
                farthest_m = farthest_m.max(moved.y.hypot(moved.z));
            }
        }
    }
    let measured_m = case_bore_m - farthest_m;
    let clearances = rocket.clearances();
    let stated = clearances.iter().find(|x| x.characteristic == k && x.part == grain && x.neighbour == case).unwrap();
    assert_eq!(stated.relation, Relation::Bore);
    // 3600 points a circle find the farthest to within R·(1 − cos(π/3600)) = 2e-8 m.
    assert!((stated.at_limit_m - measured_m).abs() < 1e-7, "stated {} m, measured {} m", stated.at_limit_m, measured_m);
    assert!(measured_m > 0.0 && measured_m < 1e-3, "the grain clears the case at 0.33°, by under a millimetre: {measured_m}");
    assert!((stated.ideal_m - (case_bore_m - outer_m)).abs() < 1e-12);
    assert!(stated.fits_up_to == c.usl, "it fits at its limit");
    assert!((stated.station_m - (front_m + length_m)).abs() < 1e-12, "tightest at the aft end");
}

#[test]
fn the_reference_design_and_the_example_fit_at_every_limit() {
    for design in [reference_design(), eight()] {
        let rocket = Rocket::new(design).unwrap();
        let clearances = rocket.clearances();
        assert!(!clearances.is_empty());
        for c in &clearances {
            assert!(c.at_limit_m >= 0.0, "{c:?}");
        }
        // The three tilts each have their question: the grain in the case, the warhead's bore in
        // its wall, the warhead's explosive face against the closure.
        let d = &rocket.design;
        let (explosive, case) = (part_index(d, "explosive"), part_index(d, "warhead_case"));
        let wall = clearances.iter().find(|c| c.relation == Relation::Wall).unwrap();
        assert_eq!((wall.part, wall.neighbour), (explosive, case));
        // 61 mm less the bore's 42 mm turned 0.5° about the joint, 0.45 m aft of the bore's front.
        let delta = 0.5f64.to_radians();
        assert!((wall.at_limit_m - (0.061 - 0.042 * delta.cos() - 0.45 * delta.sin())).abs() < 1e-12, "{wall:?}");
    }
}

/// The reference design changed by `edit`, made into a rocket: the refusal's field and rule.
fn refusal(edit: impl FnOnce(&mut RocketDesign)) -> (String, String) {
    let mut d = reference_design();
    edit(&mut d);
    let e = Rocket::new(d).expect_err("refused");
    (e.field, e.rule)
}

/// A `part_offset` of one part, ±`limit_mm`.
fn offset_of(part: &str, limit_mm: f64) -> tolplan::rocket::Characteristic {
    serde_json::from_value(serde_json::json!({
        "name": format!("{part}_offset"), "label": format!("{part} off the axis"), "kind": "part_offset", "parts": [part],
        "unit": "mm", "lsl": -limit_mm, "usl": limit_mm
    }))
    .unwrap()
}

#[test]
fn a_part_that_would_pass_through_its_neighbour_is_refused_naming_it() {
    let d = reference_design();
    let k = characteristic_index(&d, "propellant");
    // A wider tolerance on the grain.
    let (field, rule) = refusal(|d| {
        let c = &mut d.characteristics[k];
        (c.lsl, c.usl) = (-0.4, 0.4);
    });
    assert_eq!(field, format!("characteristics[{k}].usl"));
    for needle in ["0.4 deg", "\"propellant_grain\"", "\"motor_case\"", "10.50 mm", "±0.353 deg", "2.48 m"] {
        assert!(rule.contains(needle), "{needle:?} not in {rule}");
    }
    // The lower limit, when it is the wider (a tilt's nominal is 0, so it is given).
    let (field, _) = refusal(|d| {
        let c = &mut d.characteristics[k];
        (c.lsl, c.usl, c.nominal) = (-0.4, 0.1, Some(0.0));
    });
    assert_eq!(field, format!("characteristics[{k}].lsl"));
    // Model 3's layout: a 3.5 mm wall and a 100 mm grain left 7.5 mm, which the 0.33° limit overran.
    let (field, rule) = refusal(|d| {
        for p in &mut d.parts {
            match (p.name.as_str(), &mut p.solid) {
                ("motor_case", Solid::Shell { wall_thickness_m, .. }) => *wall_thickness_m = 0.0035,
                ("propellant_grain", Solid::Cylinder { outer_radius_m, .. }) => *outer_radius_m = 0.050,
                ("forward_closure_and_igniter", Solid::Cylinder { outer_radius_m, .. }) => *outer_radius_m = 0.0575,
                _ => {}
            }
        }
    });
    assert_eq!(field, format!("characteristics[{k}].usl"));
    assert!(rule.contains("2.29 mm into \"motor_case\"") && rule.contains("7.50 mm") && rule.contains("±0.252 deg"), "{rule}");
    // An offset of the grain wider than its gap.
    let (field, rule) = refusal(|d| d.characteristics.push(offset_of("propellant_grain", 11.0)));
    assert_eq!(field, "characteristics[4].usl");
    assert!(rule.contains("offset") && rule.contains("0.50 mm into \"motor_case\"") && rule.contains("±10.5 mm"), "{rule}");
    // The warhead's bore turned 3° about the joint cuts through its 19 mm wall at the front.
    let w = characteristic_index(&d, "warhead");
    let (field, rule) = refusal(|d| {
        let c = &mut d.characteristics[w];
        (c.lsl, c.usl) = (-3.0, 3.0);
    });
    assert_eq!(field, format!("characteristics[{w}].usl"));
    assert!(
        rule.contains("the bore that \"explosive\" fills") && rule.contains("wall of \"warhead_case\"") && rule.contains("0.25 m"),
        "{rule}"
    );
    // The motor case offset without the closure it holds with no clearance: the two touch.
    let (field, rule) = refusal(|d| d.characteristics.push(offset_of("motor_case", 1.0)));
    assert_eq!(field, "characteristics[4].usl");
    assert!(rule.contains("\"forward_closure_and_igniter\"") && rule.contains("touch with no error") && !rule.contains("e-"), "{rule}");
}

#[test]
fn a_fill_needs_a_bore_that_holds_it_and_moves_with_its_case() {
    let d = reference_design();
    let explosive = part_index(&d, "explosive");
    let (field, rule) = refusal(|d| {
        if let Solid::Cylinder { outer_radius_m, .. } = &mut d.parts[explosive].solid {
            *outer_radius_m = 0.030;
        }
    });
    assert_eq!(field, format!("parts[{explosive}].role"));
    assert!(rule.contains("no part's bore holds \"explosive\""), "{rule}");
    let hc = characteristic_index(&d, "warhead_chamber");
    let (field, rule) = refusal(|d| d.characteristics[hc].parts.retain(|p| p != "explosive"));
    assert_eq!(field, format!("characteristics[{hc}].parts"));
    assert!(rule.contains("\"warhead_case\" but not \"explosive\""), "{rule}");
}

/// The warhead error turns the explosive and its bore together about the joint: the platform's
/// first moment changes by the fill's, less that of the case material the bore would hold (at the
/// case's own density, its 9 kg over its volume), each centroid turned about the joint.
#[test]
fn the_warhead_error_moves_the_bore_with_the_explosive() {
    use std::f64::consts::PI;
    let rocket = Rocket::reference();
    let k = characteristic_index(&rocket.design, "warhead");
    let m = Misalignment::from_deg(0.4, 30.0);
    let ideal = rocket.assemble(&Imperfections::none()).platform;
    let built = rocket.assemble(&Imperfections::none().with(k, ErrorValue::Vector(m))).platform;
    let joint = Vector3::new(-0.70, 0.0, 0.0);
    let turned = |c: Vector3<f64>| joint + m.rotation() * (c - joint) - c;
    let case_density = 9.0 / (PI * (0.061f64.powi(2) - 0.042f64.powi(2)) * 0.45);
    let bore_kg = case_density * PI * 0.042f64.powi(2) * 0.45;
    let expected =
        turned(Vector3::new(-(0.25 + 0.43 / 2.0), 0.0, 0.0)) * 6.4 - turned(Vector3::new(-(0.25 + 0.45 / 2.0), 0.0, 0.0)) * bore_kg;
    let moved = built.cg_m * built.mass_kg - ideal.cg_m * ideal.mass_kg;
    assert!((built.mass_kg - ideal.mass_kg).abs() < 1e-12);
    assert!((moved - expected).norm() < 1e-12, "moved {moved:?}, expected {expected:?}");
    // The explosive (6.4 kg) is lighter than the case material of its bore (8.11 kg): the centre
    // of gravity moves away from the tilt, where a rigid charge turning in its case moved it towards.
    assert!(bore_kg > 6.4 && (bore_kg - 8.112).abs() < 1e-3, "{bore_kg}");
    assert!(moved.dot(&m.direction()) < 0.0);
}
