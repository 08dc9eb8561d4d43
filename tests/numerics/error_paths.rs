//! Each manufacturing error, alone, makes an imperfect rocket and moves its impact (paper §2).

use tolplan::flight::{Environment, FlightOptions, Impact, Scenario, fly, qe_for_range};
use tolplan::rocket::{ErrorValue, Imperfections, Misalignment, Rocket};

struct Setup {
    rocket: Rocket,
    env: Environment,
    qe: f64,
    opts: FlightOptions,
}

fn setup() -> Setup {
    let rocket = Rocket::reference();
    let env = Environment::new(&Scenario::default()).unwrap();
    let opts = FlightOptions::default();
    let qe = qe_for_range(&rocket, &env, 13_700.0, &opts).unwrap();
    Setup { rocket, env, qe, opts }
}

fn impact(s: &Setup, imp: &Imperfections) -> Impact {
    fly(&s.rocket, imp, &s.env, s.qe, &s.opts).unwrap().impact
}

#[test]
fn each_error_alone_makes_an_imperfect_rocket() {
    // Ideal: Iy = Iz, no products of inertia, centre of gravity on the axis. Each geometric error
    // breaks the symmetry of the tensor and moves the centre of gravity off the axis: the warhead
    // errors turn parts about the warhead–chamber joint, the grain turns about its forward support
    // (docs/propellant-error.md). The nozzle error moves no mass but turns the thrust off the axis.
    let r = Rocket::reference();
    let m = Misalignment::from_deg(0.3, 60.0);
    let cases = [
        ("warhead", Imperfections::none().with(0, ErrorValue::Vector(m)), true),
        ("warhead_chamber", Imperfections::none().with(1, ErrorValue::Vector(m)), true),
        ("propellant", Imperfections::none().with(2, ErrorValue::Vector(m)), true),
        (
            "all",
            Imperfections::none()
                .with(0, ErrorValue::Vector(m))
                .with(1, ErrorValue::Vector(m))
                .with(2, ErrorValue::Vector(m))
                .with(3, ErrorValue::Vector(m)),
            true,
        ),
    ];
    for (name, imp, moves_cg) in cases {
        let s = r.assemble(&imp).mass_state(0.0);
        let i = &s.inertia_kg_m2;
        assert!((i[(1, 1)] - i[(2, 2)]).abs() > 1e-7, "{name}: Iy = Iz");
        assert!(i[(0, 1)].abs() > 1e-6 && i[(0, 2)].abs() > 1e-6, "{name}: products of inertia {i}");
        let off_axis = s.cg_m.y.hypot(s.cg_m.z);
        assert_eq!(off_axis > 1e-6, moves_cg, "{name}: centre of gravity {off_axis} m off the axis");
    }
    let nozzle = r.assemble(&Imperfections::none().with(3, ErrorValue::Vector(m)));
    assert!(nozzle.thrust_axis.y.hypot(nozzle.thrust_axis.z) > 1e-3);
}

#[test]
fn each_error_alone_moves_the_impact() {
    // Each at about the paper's low-quality σ (Table 2). The integration error is about 2 cm
    // (`physics_closed_form`), so a move of 0.5 m is the error's and not the solver's.
    let s = setup();
    let ideal = impact(&s, &Imperfections::none());
    let cases = [
        ("warhead", Imperfections::none().with(0, ErrorValue::Vector(Misalignment::from_deg(0.2, 30.0)))),
        ("warhead_chamber", Imperfections::none().with(1, ErrorValue::Vector(Misalignment::from_deg(0.132, 30.0)))),
        ("propellant", Imperfections::none().with(2, ErrorValue::Vector(Misalignment::from_deg(0.132, 30.0)))),
        ("nozzle", Imperfections::none().with(3, ErrorValue::Vector(Misalignment::from_deg(0.046, 30.0)))),
    ];
    for (name, imp) in cases {
        let i = impact(&s, &imp);
        let moved = (i.range_m - ideal.range_m).hypot(i.drift_m - ideal.drift_m);
        assert!(moved > 0.5, "{name} moved the impact by only {moved} m");
    }
}

#[test]
fn nozzle_error_swept_in_roll_moves_the_impact_around_the_ideal_in_a_closed_loop() {
    // δ_N = 0.046° with φ_N at 8 values: the impact offsets from the ideal point go once around it
    // (winding number ±1), each offset well clear of the integration error.
    let s = setup();
    let ideal = impact(&s, &Imperfections::none());
    let angles: Vec<f64> = (0..8)
        .map(|k| {
            let imp = Imperfections::none().with(3, ErrorValue::Vector(Misalignment::from_deg(0.046, 45.0 * k as f64)));
            let i = impact(&s, &imp);
            let (dr, dd) = (i.range_m - ideal.range_m, i.drift_m - ideal.drift_m);
            assert!(dr.hypot(dd) > 5.0, "φ_N = {}°: offset only {} m", 45 * k, dr.hypot(dd));
            dd.atan2(dr)
        })
        .collect();
    let mut turn = 0.0;
    for k in 0..8 {
        let mut step = angles[(k + 1) % 8] - angles[k];
        while step > std::f64::consts::PI {
            step -= std::f64::consts::TAU;
        }
        while step < -std::f64::consts::PI {
            step += std::f64::consts::TAU;
        }
        // Consecutive offsets turn the same way, each by less than half a turn.
        assert!(step.abs() < 0.5 * std::f64::consts::PI, "step {k}: {step}");
        turn += step;
    }
    assert!((turn.abs() - std::f64::consts::TAU).abs() < 1e-9, "winding {}", turn / std::f64::consts::TAU);
}
