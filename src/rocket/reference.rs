//! The built-in reference design: the paper's 122 mm rocket (9M22U class, paper §5).
//!
//! Published values ([B] in `docs/rocket-data.md`): length 2.87 m, launch mass 66.6 kg, propellant 20.5 kg,
//! warhead 18.4 kg (taken to include the fuze) of which 6.4 kg explosive, Ix0 = 0.1499 kg·m²,
//! Iy0 = Iz0 = 41.58 kg·m², burn time 1.88 s. The layout of the parts, their dimensions and the
//! aerodynamic coefficients are estimates ([E], `docs/rocket-data.md` §2 and §4); the part masses were
//! chosen so the assembled ideal rocket has the published mass properties (a test checks all of them
//! within 1 %). The calibrated values come from [`super::calibration`].

use super::aero_geometry::{AeroGeometry, FinSet, Nose, NoseShape};
use super::calibration::{Calibration, REFERENCE};
use super::coefficient_tables::{Aerodynamics, drag_law_1943};
use super::design::{AerodynamicsSpec, GeometryAerodynamics, Launcher, Motor, Part, PartRole, RocketDesign, ThrustProfile};
use super::solid::Solid;

/// Estimated coefficients, `docs/rocket-data.md` §4 ([E]: slender body + four fins), joined smoothly
/// between the subsonic (M ≤ 0.8) and supersonic (M ≈ 2) columns given there.
fn aerodynamics(c: &Calibration) -> Aerodynamics {
    let mach = vec![0.0, 0.8, 1.0, 1.2, 1.5, 2.0, 3.0];
    Aerodynamics {
        drag_law: drag_law_1943(),
        drag_form_factor: c.drag_form_factor,
        cn_alpha_per_rad: vec![6.0, 6.0, 6.6, 7.2, 7.6, 8.0, 8.0],
        cm_alpha_per_rad: vec![-30.0, -30.0, -36.0, -42.0, -46.0, -50.0, -50.0],
        // rocket-data gives the sum Cmq + Cmα̇; it is carried in Cmq.
        cmq: vec![-1100.0, -1100.0, -1200.0, -1300.0, -1400.0, -1500.0, -1500.0],
        cm_alpha_dot: vec![0.0; 7],
        clp: vec![-9.0, -9.0, -10.0, -11.0, -12.0, -13.0, -13.0],
        cl_delta_per_rad: vec![5.0, 5.0, 5.8, 6.5, 7.2, 8.0, 8.0],
        // Slender-body nose: C_Nα ≈ 2 per rad, acting at 2/3 of the 0.25 m nose.
        cn_delta_warhead_per_rad: vec![2.0; 7],
        mach,
        moment_reference_station_m: 1.34,
        warhead_force_station_m: 0.17,
        fin_cant_deg: c.fin_cant_deg,
    }
}

/// The reference rocket's outer shape ([E], `docs/rocket-data.md` §2.1): a 0.25 m cone (the
/// fuze's 8 mm blunt tip is left out), a plain cylindrical body, and four fins of 0.15 m chord and
/// 0.08 m span at 2.72 m, canted by the calibrated cant. The wrap-around fins are taken as flat.
pub fn reference_geometry(c: &Calibration) -> AeroGeometry {
    AeroGeometry {
        nose: Nose { shape: NoseShape::Conical, length_m: 0.25, base_radius_m: None },
        body_radius_m: None,
        transitions: Vec::new(),
        fins: vec![FinSet {
            count: 4,
            station_m: 2.72,
            root_chord_m: 0.15,
            tip_chord_m: 0.15,
            span_m: 0.08,
            sweep_length_m: 0.0,
            thickness_m: 0.003,
            cant_deg: c.fin_cant_deg,
        }],
        drag_law: Some(drag_law_1943()),
        drag_form_factor: c.drag_form_factor,
        mach: None,
    }
}

/// The reference design with its aerodynamics estimated from [`reference_geometry`] instead of
/// its tables (the check of the estimate against the tabled rocket's flight).
pub fn reference_design_from_geometry() -> RocketDesign {
    let mut d = reference_design();
    d.aerodynamics = AerodynamicsSpec::FromGeometry(GeometryAerodynamics {
        from_geometry: reference_geometry(&REFERENCE),
        overrides: Default::default(),
    });
    d.name = format!("{} (aerodynamics from geometry)", d.name);
    d
}

fn part(name: &str, role: PartRole, station_m: f64, solid: Solid, mass_kg: f64) -> Part {
    Part { name: name.into(), role, station_m, solid, mass_kg: Some(mass_kg), density_kg_m3: None }
}

/// The reference design as a document (the same JSON a user can post), with the calibration in
/// force.
pub fn reference_design() -> RocketDesign {
    reference_design_with(&REFERENCE)
}

/// The reference design with other calibrated values (what the calibration searches fly).
pub fn reference_design_with(c: &Calibration) -> RocketDesign {
    use PartRole::*;
    let r = 0.061; // body radius, m
    let grain_front_m = 0.78; // the grain's front face, on its forward support
    // The motor case's wall and the grain's outer radius (both estimates) leave the grain a radial
    // gap of 10.5 mm: tilted about its front face to Table 2's limit of 0.33°, its 1.70 m reaches
    // 9.8 mm aft, so it fits (`super::fit`; up to 0.353°) with 0.7 mm to spare. Model 3's 3.5 mm
    // wall and 100 mm grain left 7.5 mm, and the limit put the grain 2.3 mm into the case. The
    // grain's 20.5 kg then needs a density of 1704 kg/m³ (double-base propellants are 1.55–1.66);
    // a 2 mm steel wall carries 10 MPa at 300 MPa of hoop stress. docs/model.md lists the choice
    // beside its alternatives.
    let case_wall_m = 0.0020;
    let parts = vec![
        part(
            "nose_and_fuze",
            Warhead,
            0.0,
            Solid::Cone { length_m: 0.25, front_radius_m: 0.008, aft_radius_m: r, front_inner_radius_m: 0.0, aft_inner_radius_m: 0.045 },
            3.0,
        ),
        part("warhead_case", Warhead, 0.25, Solid::Cylinder { length_m: 0.45, outer_radius_m: r, inner_radius_m: 0.042 }, 9.0),
        part("explosive", Explosive, 0.25, Solid::Cylinder { length_m: 0.43, outer_radius_m: 0.042, inner_radius_m: 0.0 }, 6.4),
        part(
            "forward_closure_and_igniter",
            Body,
            0.70,
            Solid::Cylinder { length_m: 0.06, outer_radius_m: r - case_wall_m, inner_radius_m: 0.0 },
            2.9,
        ),
        part(
            "motor_case",
            Body,
            0.70,
            Solid::Shell { length_m: 1.90, front_radius_m: r, aft_radius_m: r, wall_thickness_m: case_wall_m },
            19.4,
        ),
        part(
            "nozzle",
            Nozzle,
            2.60,
            Solid::Cone {
                length_m: 0.20,
                front_radius_m: 0.058,
                aft_radius_m: 0.045,
                front_inner_radius_m: 0.02,
                aft_inner_radius_m: 0.04,
            },
            3.4,
        ),
        part("tail_housing", Body, 2.60, Solid::Shell { length_m: 0.27, front_radius_m: r, aft_radius_m: r, wall_thickness_m: 0.002 }, 1.7),
        part("fins", Body, 2.72, Solid::Fins { count: 4, span_m: 0.08, chord_m: 0.15, thickness_m: 0.003, root_radius_m: r }, 0.3),
        part(
            "propellant_grain",
            Propellant,
            grain_front_m,
            Solid::Cylinder { length_m: 1.70, outer_radius_m: 0.0485, inner_radius_m: 0.010 },
            20.5,
        ),
    ];
    let mut design = RocketDesign {
        name: "122 mm reference rocket (Trzun, Vrdoljak & Cajner)".into(),
        length_m: 2.87,
        reference_diameter_m: 0.122,
        // The paper's four characteristics, placed by these two stations (then listed, below).
        warhead_joint_station_m: Some(0.70),
        // The grain tilts about its front face, where it rests on its forward support. A grain
        // that burns on its inner and outer surfaces (paper §4.2) is free-standing, held between a
        // forward and an aft support with clearance to the case, so an askew grain turns about the
        // support that stayed on the axis, and its centre of gravity leaves the axis by L/2·sin δ_P
        // (a tilt about its own centre needs equal and opposite errors of both supports). The paper
        // turns its other two mass errors about a mating point too, the warhead–chamber joint
        // (§2.3). Of the two supports, the aft one is ruled out by the paper's Table 4: with it δ_P
        // alone would scatter more (σ 53.9 m in range) than Case 7's three errors together (44.9 m).
        // Measurements and reasoning: docs/propellant-error.md.
        propellant_pivot_station_m: Some(grain_front_m),
        parts,
        characteristics: Vec::new(),
        motor: Motor {
            burn_time_s: 1.88,
            specific_impulse_m_s: c.specific_impulse_m_s,
            nozzle_station_m: 2.78,
            nozzle_exit_radius_m: 0.04,
            // Neutral grain: 0.05 s rise, 0.10 s tail-off (docs/rocket-data.md §1, [E]).
            thrust_profile: ThrustProfile {
                time_fraction: vec![0.0, 0.05 / 1.88, 1.78 / 1.88, 1.0],
                relative_thrust: vec![0.0, 1.0, 1.0, 0.0],
            },
            // Not published ([NF] in docs/rocket-data.md): a design states its own.
            temperature: None,
        },
        aerodynamics: super::design::AerodynamicsSpec::Tables(aerodynamics(c)),
        launcher: Launcher { tube_travel_m: 3.0, groove_lead_m: c.groove_lead_m },
    };
    // Listed in the design, so that it reads as any product's does: the paper's four with Table 2's
    // specification limits.
    design.characteristics = super::effect::paper_characteristics(&design);
    design.warhead_joint_station_m = None;
    design.propellant_pivot_station_m = None;
    design
}
