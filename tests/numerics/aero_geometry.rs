//! Aerodynamics from geometry (src/rocket/aero_geometry.rs) against RocketPy's Barrowman estimates
//! of the same three shapes (tests/data/make_barrowman_reference.py made
//! tests/data/barrowman_reference.json with RocketPy 1.13.0), and the reference rocket flown with
//! its estimated coefficients against its tables.

use serde_json::Value;
use tolplan::flight::{Environment, FlightOptions, Scenario, max_range};
use tolplan::rocket::aero_geometry::AeroGeometry;
use tolplan::rocket::{Rocket, reference_design, reference_design_from_geometry};

fn reference() -> Value {
    serde_json::from_str(include_str!("../data/barrowman_reference.json")).unwrap()
}

/// The JSON geometry as tolplan reads it (the script's entries are tolplan's fields, less the
/// drag, which Barrowman's method does not give).
fn geometry(g: &Value) -> (AeroGeometry, f64, f64) {
    let mut shape = serde_json::json!({"nose": g["nose"], "transitions": g["transitions"], "fins": g["fins"], "drag_form_factor": 1.0});
    if shape["transitions"].as_array().unwrap().is_empty() {
        shape.as_object_mut().unwrap().remove("transitions");
    }
    (serde_json::from_value(shape).unwrap(), g["reference_diameter_m"].as_f64().unwrap(), g["length_m"].as_f64().unwrap())
}

/// The tolerances, subsonic: C_Nα within 5 %, the centre of pressure within 1 % of the body
/// length. The two implementations use the same equations, so they should agree to rounding; the
/// measured worst differences are printed (docs/model.md quotes them) and each component is held
/// to 1e-9 as well, so that a formula slip in one part cannot hide inside the tolerance.
#[test]
fn barrowman_agrees_with_rocketpy_on_three_shapes() {
    let reference = reference();
    let mut worst = (0.0f64, 0.0f64);
    for (name, entry) in reference["geometries"].as_object().unwrap() {
        let (g, d, length_m) = geometry(&entry["geometry"]);
        for row in entry["rows"].as_array().unwrap() {
            let mach = row["mach"].as_f64().unwrap();
            let b = g.breakdown(mach, d);
            let cn_ref = row["cn_alpha_per_rad"].as_f64().unwrap();
            let cp_ref = row["cp_station_m"].as_f64().unwrap();
            let cn_err = (b.cn_alpha_per_rad() / cn_ref - 1.0).abs();
            let cp_err = (b.cp_station_m() - cp_ref).abs() / length_m;
            assert!(cn_err < 0.05, "{name} at Mach {mach}: C_Nα {} against RocketPy's {cn_ref}", b.cn_alpha_per_rad());
            assert!(cp_err < 0.01, "{name} at Mach {mach}: centre {} m against RocketPy's {cp_ref} m", b.cp_station_m());
            worst = (worst.0.max(cn_err), worst.1.max(cp_err));
            let comps = &row["components"];
            let check = |label: &str, got: f64, key: &str| {
                let want = comps[label][key].as_f64().unwrap();
                assert!((got - want).abs() <= 1e-9 * want.abs().max(1.0), "{name} {label} {key} at Mach {mach}: {got} against {want}");
            };
            check("nose", b.nose.cn_alpha_per_rad, "cn_alpha_per_rad");
            check("nose", b.nose.cp_station_m, "cp_station_m");
            for (i, t) in b.transitions.iter().enumerate() {
                check(&format!("transitions[{i}]"), t.cn_alpha_per_rad, "cn_alpha_per_rad");
                check(&format!("transitions[{i}]"), t.cp_station_m, "cp_station_m");
            }
            for (i, f) in b.fins.iter().enumerate() {
                check(&format!("fins[{i}]"), f.cn_alpha_per_rad, "cn_alpha_per_rad");
                check(&format!("fins[{i}]"), f.cp_station_m, "cp_station_m");
            }
        }
    }
    println!("worst C_Nα difference {:.2e} (relative); worst centre difference {:.2e} of the length", worst.0, worst.1);
}

/// The roll derivatives of a design made from each shape agree with RocketPy's fin-set roll
/// forcing and damping (same strip theory and interference factors), to 1e-9.
#[test]
fn roll_forcing_and_damping_agree_with_rocketpy() {
    let reference = reference();
    for (name, entry) in reference["geometries"].as_object().unwrap() {
        let (g, d, _) = geometry(&entry["geometry"]);
        let cg = tolplan::rocket::aero_geometry::CgStations { launch_m: 1.0, burnout_m: 0.9 };
        let overrides = Default::default();
        let mut g = g;
        g.mach = Some(entry["rows"].as_array().unwrap().iter().map(|r| r["mach"].as_f64().unwrap()).collect());
        let est = g.estimate(&overrides, d, cg, "aerodynamics").unwrap();
        for (k, row) in entry["rows"].as_array().unwrap().iter().enumerate() {
            let fins = &row["components"]["fins[0]"];
            let (cl_delta, clp) = (fins["cl_delta_per_rad"].as_f64().unwrap(), fins["clp"].as_f64().unwrap());
            assert!((est.cl_delta_per_rad[k] / cl_delta - 1.0).abs() < 1e-9, "{name}: C_lδ {} against {cl_delta}", est.cl_delta_per_rad[k]);
            assert!((est.clp[k] / clp - 1.0).abs() < 1e-9, "{name}: C_lp {} against {clp}", est.clp[k]);
        }
    }
}

/// The reference rocket with its coefficients estimated from its shape reaches a maximum range
/// within 5 % of the tabled rocket's (the bound), both with the calibrated drag.
#[test]
fn the_reference_rocket_from_geometry_flies_as_far_as_its_tables_within_five_percent() {
    let opts = FlightOptions::default();
    let env = Environment::new(&Scenario::default()).unwrap();
    let (qe_t, tabled) = max_range(&Rocket::new(reference_design()).unwrap(), &env, &opts).unwrap();
    let (qe_g, estimated) = max_range(&Rocket::new(reference_design_from_geometry()).unwrap(), &env, &opts).unwrap();
    let off = estimated / tabled - 1.0;
    println!(
        "maximum range: tables {tabled:.0} m at {:.2}°, from geometry {estimated:.0} m at {:.2}° ({:+.2} %)",
        qe_t.to_degrees(),
        qe_g.to_degrees(),
        100.0 * off
    );
    assert!(off.abs() < 0.05, "from geometry {estimated} m against tables {tabled} m");
}
