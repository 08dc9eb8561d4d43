//! The flight model and integrators against closed forms: the vacuum parabola, the torque-free
//! rigid body, RK4's order, and the convergence of the adaptive solver on a full flight.
//!
//! These drive the model's right-hand side (`G6dof`) with the generic integrators directly, the
//! way the flight driver does, so that each piece is checked on its own.

use nalgebra::Vector3;
use tolplan::flight::frames::l_go;
use tolplan::flight::model::{FlightState, G6dof};
use tolplan::flight::{EarthModel, Environment, FlightOptions, Scenario, fly};
use tolplan::integrate::{Adaptive, AdaptiveSettings, Dop853, Stop, rk4};
use tolplan::quality::{Quality, QualityMix};
use tolplan::rocket::{ErrorValue, Imperfections, Misalignment, Rocket, reference_design};

/// The reference rocket with every aerodynamic coefficient zero: no forces but gravity and, during
/// the burn, thrust.
fn vacuum_rocket() -> Rocket {
    let mut d = reference_design();
    let a = d.aerodynamics.tables_mut().unwrap();
    a.drag_law.cx.iter_mut().for_each(|c| *c = 0.0);
    for col in
        [&mut a.cn_alpha_per_rad, &mut a.cm_alpha_per_rad, &mut a.cmq, &mut a.clp, &mut a.cl_delta_per_rad, &mut a.cn_delta_warhead_per_rad]
    {
        col.iter_mut().for_each(|c| *c = 0.0);
    }
    Rocket::new(d).unwrap()
}

/// The reference rocket with each aerodynamic table held at its first value, so that the right-hand
/// side is smooth (the real tables are piecewise linear in Mach, and their kinks cap any method's
/// observed order at the steps that cross them).
fn smooth_rocket() -> Rocket {
    let mut d = reference_design();
    let a = d.aerodynamics.tables_mut().unwrap();
    for col in [
        &mut a.drag_law.cx,
        &mut a.cn_alpha_per_rad,
        &mut a.cm_alpha_per_rad,
        &mut a.cmq,
        &mut a.clp,
        &mut a.cl_delta_per_rad,
        &mut a.cn_delta_warhead_per_rad,
    ] {
        let first = col[0];
        col.iter_mut().for_each(|c| *c = first);
    }
    Rocket::new(d).unwrap()
}

fn flat_env() -> Environment {
    Environment::new(&Scenario { earth: EarthModel::FlatNonRotating, ..Default::default() }).unwrap()
}

/// A free-flight state on the flat Earth: at (0, 0, h), velocity `v` along the body axis, body at
/// elevation `theta` and azimuth `psi`, angular momentum `h_g`.
fn state(h_m: f64, v_m_s: f64, theta: f64, psi: f64, h_g: Vector3<f64>) -> FlightState {
    FlightState::from_column_slice(&[0.0, 0.0, h_m, v_m_s, 0.0, 0.0, h_g.x, h_g.y, h_g.z, 0.0, theta, psi])
}

const AFTER_BURNOUT_S: f64 = 10.0;

#[test]
fn drag_free_thrust_free_flight_is_the_vacuum_parabola() {
    // Closed form over a flat Earth with g = 9.80665 m/s²: x(t) = v cos θ t, h(t) = h0 + v sin θ t − g t²/2.
    let rocket = vacuum_rocket();
    let env = flat_env();
    let model = G6dof::new(&rocket, rocket.assemble(&Imperfections::none()), &env, 0.0);
    let (h0, v0, theta, psi) = (100.0, 300.0, 40f64.to_radians(), 30f64.to_radians());
    let g = 9.80665;
    let solver = Adaptive::<Dop853, 12>::new(AdaptiveSettings { rtol: 1e-10, atol: 1e-10, ..Default::default() }, FlightState::repeat(1.0));
    let mut worst_m: f64 = 0.0;
    let seg = solver
        .integrate(
            |t, x| model.derivatives(t, x),
            AFTER_BURNOUT_S,
            state(h0, v0, theta, psi, Vector3::zeros()),
            AFTER_BURNOUT_S + 100.0,
            |_, x| x[2],
            |t, x| {
                let tau = t - AFTER_BURNOUT_S;
                let along = v0 * theta.cos() * tau;
                let expect = Vector3::new(along * psi.cos(), along * psi.sin(), h0 + v0 * theta.sin() * tau - g * tau * tau / 2.0);
                worst_m = worst_m.max((Vector3::new(x[0], x[1], x[2]) - expect).norm());
            },
        )
        .unwrap();
    assert_eq!(seg.stop, Stop::Event(0));
    let vz = v0 * theta.sin();
    let t_flight = (vz + (vz * vz + 2.0 * g * h0).sqrt()) / g;
    let range = v0 * theta.cos() * t_flight;
    let tau = seg.t_s - AFTER_BURNOUT_S;
    // Tolerances: 1e-10 relative on a 9 km, 40 s flight leaves micrometres; the event is located to
    // 1e-10 s. 1 mm is far above both and far below any modelling effect.
    assert!((tau - t_flight).abs() < 1e-6, "flight time {tau} vs {t_flight}");
    assert!((seg.y[0].hypot(seg.y[1]) - range).abs() < 1e-3, "range {} vs {range}", seg.y[0].hypot(seg.y[1]));
    assert!(worst_m < 1e-3, "largest deviation from the parabola {worst_m} m");
}

#[test]
fn torque_free_body_keeps_angular_momentum_and_kinetic_energy() {
    // With no moment, H is constant in the inertial frame (here O-CS of the flat, non-rotating
    // Earth) and so is ½ Ωᵀ I Ω, also for a tensor with products of inertia.
    let rocket = vacuum_rocket();
    let env = flat_env();
    let imp = Imperfections::none()
        .with(1, ErrorValue::Vector(Misalignment::from_deg(3.0, 40.0)))
        .with(2, ErrorValue::Vector(Misalignment::from_deg(2.0, 200.0)));
    let body = rocket.assemble(&imp);
    let ms = body.mass_state(AFTER_BURNOUT_S);
    assert!(ms.inertia_kg_m2[(0, 1)].abs() > 1e-4 && ms.inertia_kg_m2[(0, 2)].abs() > 1e-4, "the test needs products of inertia");
    let model = G6dof::new(&rocket, body, &env, 0.0);
    let omega0 = Vector3::new(25.0, 0.4, -0.3);
    let x0 = state(5000.0, 300.0, 25f64.to_radians(), 0.0, ms.inertia_kg_m2 * omega0);
    let inertial_h = |x: &FlightState| l_go(x[9], x[10], x[11]).transpose() * Vector3::new(x[6], x[7], x[8]);
    let energy = |x: &FlightState| {
        let h = Vector3::new(x[6], x[7], x[8]);
        0.5 * h.dot(&(ms.inertia_inv * h))
    };
    let (h_start, e_start) = (inertial_h(&x0), energy(&x0));
    let solver = Adaptive::<Dop853, 12>::new(AdaptiveSettings { rtol: 1e-11, atol: 1e-11, ..Default::default() }, FlightState::repeat(1.0));
    let mut worst_h: f64 = 0.0;
    let mut worst_e: f64 = 0.0;
    solver
        .integrate(
            |t, x| model.derivatives(t, x),
            AFTER_BURNOUT_S,
            x0,
            AFTER_BURNOUT_S + 5.0,
            |_, _| 1.0,
            |_, x| {
                worst_h = worst_h.max((inertial_h(x) - h_start).norm() / h_start.norm());
                worst_e = worst_e.max((energy(x) - e_start).abs() / e_start);
            },
        )
        .unwrap();
    // 5 s at 25 rad/s is 20 turns; at 1e-11 the drift stays near 1e-9 (the invariants are not
    // built into the integrator, so this measures its accuracy).
    assert!(worst_h < 1e-8, "angular momentum drift {worst_h}");
    assert!(worst_e < 1e-8, "kinetic energy drift {worst_e}");
}

#[test]
fn rk4_converges_at_fourth_order_on_the_flight_model() {
    // Halving the step divides the global error by 2⁴ = 16 once the steps resolve the spin
    // (ωh ≤ 0.3 here, from n = 200 steps per second); 14–18 allows for the higher-order terms.
    let rocket = smooth_rocket();
    let env = Environment::new(&Scenario::default()).unwrap();
    let imp = Imperfections::none()
        .with(3, ErrorValue::Vector(Misalignment::from_deg(0.05, 30.0)))
        .with(1, ErrorValue::Vector(Misalignment::from_deg(0.1, 120.0)));
    let model = G6dof::new(&rocket, rocket.assemble(&imp), &env, 0.0);
    let ms = model.body.mass_state(5.0);
    let lat = 45f64.to_radians();
    let x0 = FlightState::from_column_slice(&{
        let h = ms.inertia_kg_m2 * Vector3::new(60.0, 0.2, -0.1);
        [lat, 0.0, 1000.0, 500.0, 1.0, -2.0, h.x, h.y, h.z, 0.0, 0.3, 0.1]
    });
    let f = |t: f64, x: &FlightState| model.derivatives(t, x);
    // The reference: DOP853 at a tolerance far below RK4's errors here.
    let tight = Adaptive::<Dop853, 12>::new(AdaptiveSettings { rtol: 1e-13, atol: 1e-13, ..Default::default() }, FlightState::repeat(1.0));
    let exact = tight.integrate(f, 5.0, x0, 6.0, |_, _| 1.0, |_, _| {}).unwrap().y;
    // Error norm with positions in metres (latitude and longitude times the Earth's radius).
    let error = |n: usize| {
        let mut d = rk4(f, 5.0, x0, 6.0, n) - exact;
        d[0] *= tolplan::flight::earth::EARTH_RADIUS_M;
        d[1] *= tolplan::flight::earth::EARTH_RADIUS_M;
        d.amax()
    };
    let errors: Vec<f64> = [200, 400, 800, 1600].into_iter().map(error).collect();
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!((14.0..18.0).contains(&ratio), "error ratio {ratio} (errors {errors:?})");
    }
}

fn imperfect() -> Imperfections {
    Imperfections::paper([
        Misalignment::from_deg(0.2, 10.0),
        Misalignment::from_deg(0.13, 100.0),
        Misalignment::from_deg(0.13, 220.0),
        Misalignment::from_deg(0.046, 300.0),
    ])
}

#[test]
fn halving_the_tolerance_moves_the_impact_less_than_5_cm() {
    let rocket = Rocket::reference();
    let env = Environment::new(&Scenario::default()).unwrap();
    let qe = 18.45f64.to_radians();
    let base = FlightOptions::default();
    let half = FlightOptions { rtol: base.rtol / 2.0, atol: base.atol / 2.0, ..base };
    for imp in [Imperfections::none(), imperfect()] {
        let a = fly(&rocket, &imp, &env, qe, &base).unwrap().impact;
        let b = fly(&rocket, &imp, &env, qe, &half).unwrap().impact;
        let moved = (a.range_m - b.range_m).hypot(a.drift_m - b.drift_m);
        assert!(moved < 0.05, "impact moved {moved} m");
    }
}

#[test]
fn the_default_tolerance_puts_the_impact_within_a_centimetre_of_a_converged_run() {
    // The criterion the default tolerance was chosen by (README, Speed): against a run at
    // rtol 1e-12, whose own error is far below a millimetre, the impact point of the ideal rocket
    // and of 40 Monte Carlo rockets of the worst quality (Low on every step) is within 1 cm
    // (5.3 mm at worst when written).
    let rocket = Rocket::reference();
    let env = Environment::new(&Scenario::default()).unwrap();
    let qe = 18.45f64.to_radians();
    let tight = FlightOptions { rtol: 1e-12, atol: 1e-11, ..FlightOptions::default() };
    let draws = tolplan::dispersion::ErrorDraw::of(&rocket, &QualityMix::uniform(&rocket.characteristics, Quality::Low), 7).unwrap();
    let low = (0..40).map(|i| tolplan::dispersion::imperfections(&draws, i));
    for imp in [Imperfections::none()].into_iter().chain(low) {
        let a = fly(&rocket, &imp, &env, qe, &FlightOptions::default()).unwrap();
        let b = fly(&rocket, &imp, &env, qe, &tight).unwrap();
        let error = (a.impact.range_m - b.impact.range_m).hypot(a.impact.drift_m - b.impact.drift_m);
        assert!(error < 0.01, "impact error {error} m");
        assert!((a.apex_m - b.apex_m).abs() < 0.01, "apex {} vs {}", a.apex_m, b.apex_m);
        assert!((a.impact.time_s - b.impact.time_s).abs() < 1e-4, "flight time {} vs {}", a.impact.time_s, b.impact.time_s);
    }
}

#[test]
fn impact_lies_on_the_ground_to_better_than_a_centimetre() {
    // The event is located on the DOP853 interpolant and then reached by a step of its own; the
    // reported impact's altitude must be the ground's, and its position must agree with a run at a
    // tolerance 1000 times tighter to 1 cm once the trajectory itself is that accurate.
    let rocket = Rocket::reference();
    let env = Environment::new(&Scenario::default()).unwrap();
    let qe = 18.45f64.to_radians();
    let opts = FlightOptions { record_history: true, ..FlightOptions::default() };
    let f = fly(&rocket, &Imperfections::none(), &env, qe, &opts).unwrap();
    let last = f.history.last().unwrap();
    assert!(last.altitude_m.abs() < 0.01, "altitude at impact {}", last.altitude_m);
    let fine = |rtol: f64| FlightOptions { rtol, atol: rtol * 10.0, ..FlightOptions::default() };
    let a = fly(&rocket, &Imperfections::none(), &env, qe, &fine(1e-8)).unwrap().impact;
    let b = fly(&rocket, &Imperfections::none(), &env, qe, &fine(1e-11)).unwrap().impact;
    assert!((a.range_m - b.range_m).hypot(a.drift_m - b.drift_m) < 0.01);
}

#[test]
fn a_grain_tilted_about_a_pivot_moves_and_turns_as_a_rigid_hollow_cylinder() {
    // Closed form for a hollow cylinder of mass m, radii R and r, length L: I_x = m(R² + r²)/2 and
    // I_t = m(3(R² + r²) + L²)/12 about its centre. Tilted by δ towards n about a point of its axis a
    // distance d = s_c − s_p behind the pivot's station s_p, its centre moves to the pivot plus
    // d·(cos δ·(−x) − sin δ·n): laterally by −d·sin δ along n (ahead of the pivot: away from the tilt),
    // and its tensor about the centre becomes I_t·E + (I_x − I_t)·a aᵀ with a = cos δ·x + sin δ·n,
    // which has the product of inertia x·I·n = (I_x − I_t)·sin δ cos δ. The assembled rocket's centre
    // moves by m_P/m of the grain's shift, since nothing else moves (docs/propellant-error.md).
    let rocket = Rocket::reference();
    let grain = rocket.groups.iter().find(|g| g.burning).unwrap().props;
    let (m, big_r, r, length, front_m) = (20.5, 0.0485, 0.010, 1.70, 0.78);
    let (ix, it) = (m * (big_r * big_r + r * r) / 2.0, m * (3.0 * (big_r * big_r + r * r) + length * length) / 12.0);
    let centre_m = front_m + length / 2.0;
    assert!((grain.mass_kg - m).abs() < 1e-12 && (grain.cg_m - Vector3::new(-centre_m, 0.0, 0.0)).norm() < 1e-12);
    assert!((grain.inertia_kg_m2[(0, 0)] - ix).abs() < 1e-9 * ix && (grain.inertia_kg_m2[(1, 1)] - it).abs() < 1e-9 * it);

    let tilt = Misalignment::from_deg(0.3, 65.0);
    let (delta, n) = (tilt.delta_rad, tilt.direction());
    for pivot_m in [front_m, centre_m, front_m + length] {
        let moved = grain.rotated_about(&Vector3::new(-pivot_m, 0.0, 0.0), &tilt.rotation());
        let d = centre_m - pivot_m;
        let expected_cg = Vector3::new(-pivot_m - d * delta.cos(), 0.0, 0.0) - n * (d * delta.sin());
        assert!((moved.cg_m - expected_cg).norm() < 1e-14, "pivot {pivot_m}: {} vs {expected_cg}", moved.cg_m);
        let product = Vector3::x().dot(&(moved.inertia_kg_m2 * n));
        assert!((product - (ix - it) * delta.sin() * delta.cos()).abs() < 1e-12, "pivot {pivot_m}: {product}");
        let axial =
            (Vector3::x() * delta.cos() + n * delta.sin()).dot(&(moved.inertia_kg_m2 * (Vector3::x() * delta.cos() + n * delta.sin())));
        assert!((axial - ix).abs() < 1e-12, "pivot {pivot_m}: the grain's own axis keeps I_x");
    }

    // The reference design tilts the grain about its front face: the rocket's centre moves by
    // m_P/m · L/2 · sin δ, away from the tilt (0.26 mm per mrad).
    let k = rocket.characteristic("propellant").unwrap();
    assert_eq!(rocket.characteristics[k].pivot_station_m, Some(front_m));
    let s = rocket.assemble(&Imperfections::none().with(k, ErrorValue::Vector(tilt))).mass_state(0.0);
    let lateral = Vector3::new(0.0, s.cg_m.y, s.cg_m.z);
    let expected = -n * (m / s.mass_kg * length / 2.0 * delta.sin());
    assert!((lateral - expected).norm() < 1e-15, "{lateral} vs {expected}");
}
