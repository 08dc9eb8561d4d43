//! Each kind of characteristic against physics it must obey: a lateral offset moves the centre of
//! gravity by the closed-form amount, a mass deviation changes the mass properties as the
//! parallel-axis theorem says, a fin-cant deviation changes the spin as the roll-damping balance
//! says, an impulse deviation changes the burnout speed as the rocket equation says, one tilted
//! fin, moved round the body, moves the impact round the ideal point, and a thrust line off the axis
//! by e adds the moment e × F and moves the impact as a thrust tilt of e/l does.

use nalgebra::Vector3;
use serde_json::json;
use tolplan::flight::atmosphere::isa;
use tolplan::flight::model::{FlightState, G6dof};
use tolplan::flight::{EarthModel, Environment, FlightOptions, Scenario, fly};
use tolplan::rocket::{ErrorValue, Imperfections, Misalignment, Rocket, RocketDesign, reference_design};

/// The reference design with one more characteristic, and that characteristic's index.
fn design_with(extra: serde_json::Value) -> (RocketDesign, usize) {
    let mut d = reference_design();
    d.characteristics.push(serde_json::from_value(extra).unwrap());
    let k = d.characteristics.len() - 1;
    (d, k)
}

fn rocket_with(extra: serde_json::Value) -> (Rocket, usize) {
    let (d, k) = design_with(extra);
    (Rocket::new(d).unwrap(), k)
}

fn flat_env() -> Environment {
    Environment::new(&Scenario { earth: EarthModel::FlatNonRotating, ..Default::default() }).unwrap()
}

#[test]
fn a_part_offset_moves_the_centre_of_gravity_by_the_parts_share_of_the_offset() {
    // A group of mass m_g moved by e along n(φ) moves the rocket's centre by (m_g/m)·e along n(φ),
    // at ignition and, with the propellant gone, by m_g/m_burnout at burnout. The motor case moves
    // with its forward closure, which it holds with no clearance (alone, it is refused: a part
    // through its neighbour, `rocket::fit`).
    let (rocket, k) = rocket_with(
        json!({ "name": "motor_offset", "label": "motor case off the axis", "kind": "part_offset", "parts": ["forward_closure_and_igniter", "motor_case"], "unit": "mm", "lsl": -1.0, "usl": 1.0 }),
    );
    let mass = |name: &str| rocket.design.parts.iter().find(|p| p.name == name).unwrap().mass_kg.unwrap();
    let case_kg = mass("motor_case") + mass("forward_closure_and_igniter");
    let offset = Misalignment { delta_rad: 0.8e-3, phi_rad: 1.1 }; // 0.8 mm at 63°
    let body = rocket.assemble(&Imperfections::none().with(k, ErrorValue::Vector(offset)));
    let ideal = rocket.assemble(&Imperfections::none());
    for t_s in [0.0, 100.0] {
        let (s, s0) = (body.mass_state(t_s), ideal.mass_state(t_s));
        let expected = offset.direction() * (case_kg / s.mass_kg * offset.delta_rad);
        let lateral = Vector3::new(0.0, s.cg_m.y, s.cg_m.z);
        // Both are sums of a dozen terms of about 1e-4 m: 1e-15 m is rounding.
        assert!((lateral - expected).norm() < 1e-15, "t {t_s}: {lateral} vs {expected}");
        assert_eq!(s.mass_kg, s0.mass_kg);
        assert!((s.cg_m.x - s0.cg_m.x).abs() < 1e-15, "an offset does not move the centre along the axis");
    }
    // With the motor case and closure of 22.3 kg in a 66 kg rocket: about 0.27 mm at ignition.
    let cg0 = body.mass_state(0.0).cg_m;
    assert!((cg0.y.hypot(cg0.z) - 0.8e-3 * case_kg / body.mass_state(0.0).mass_kg).abs() < 1e-15);
}

#[test]
fn a_part_mass_deviation_changes_mass_centre_and_inertia_by_the_parallel_axis_theorem() {
    for (unit, value, extra_of) in
        [("kg", 0.15, Box::new(|_m: f64| 0.15) as Box<dyn Fn(f64) -> f64>), ("percent", 0.02, Box::new(|m: f64| 0.02 * m))]
    {
        let (rocket, k) = rocket_with(
            json!({ "name": "case_mass", "label": "warhead case mass", "kind": "part_mass", "part": "warhead_case", "unit": unit, "lsl": -3.0, "usl": 3.0 }),
        );
        let group = rocket.groups.iter().find(|g| g.mass_by == Some(k)).unwrap().props;
        let dm = extra_of(group.mass_kg);
        let (s0, s1) = (
            rocket.assemble(&Imperfections::none()).mass_state(0.0),
            rocket.assemble(&Imperfections::none().with(k, ErrorValue::Scalar(value))).mass_state(0.0),
        );
        // The extra mass f·m_g (f = Δm/m_g) sits where the part is, with the part's own tensor × f.
        let f = dm / group.mass_kg;
        assert!((s1.mass_kg - (s0.mass_kg + dm)).abs() < 1e-12, "{unit}: mass");
        let x1 = (s0.cg_m.x * s0.mass_kg + group.cg_m.x * dm) / (s0.mass_kg + dm);
        assert!((s1.cg_m.x - x1).abs() < 1e-13, "{unit}: centre {} vs {x1}", s1.cg_m.x);
        // Parallel axis: I_t about the new centre = I_t,0 + m_0 (x_1 − x_0)² + f·(I_t,part + m_g (x_g − x_1)²).
        let it = s0.inertia_kg_m2[(1, 1)]
            + s0.mass_kg * (x1 - s0.cg_m.x).powi(2)
            + f * (group.inertia_kg_m2[(1, 1)] + group.mass_kg * (group.cg_m.x - x1).powi(2));
        assert!((s1.inertia_kg_m2[(1, 1)] - it).abs() < 1e-12 * it, "{unit}: transverse {} vs {it}", s1.inertia_kg_m2[(1, 1)]);
        assert!((s1.inertia_kg_m2[(2, 2)] - it).abs() < 1e-12 * it, "{unit}: the other transverse axis");
        let ix = s0.inertia_kg_m2[(0, 0)] + f * group.inertia_kg_m2[(0, 0)];
        assert!((s1.inertia_kg_m2[(0, 0)] - ix).abs() < 1e-12 * ix, "{unit}: roll {} vs {ix}", s1.inertia_kg_m2[(0, 0)]);
        // And it changes nothing lateral.
        assert!(s1.cg_m.y.abs() < 1e-15 && s1.cg_m.z.abs() < 1e-15);
    }
}

#[test]
fn a_fin_cant_deviation_moves_the_roll_balance_as_the_damping_law_says() {
    // Paper eq. (19): M_x = q S d (C_l0 + C_lδ·Δ + C_lp·p d/(2V)). In steady flight the spin settles
    // where M_x = 0: p* = −(C_l0 + C_lδ Δ)·2V/(C_lp d), so a cant deviation Δ moves it by
    // −C_lδ Δ · 2V/(C_lp d). Checked on the model's right-hand side, after burnout (no jet damping),
    // spinning with no incidence on a flat Earth (no frame rates): dH_x/dt is zero at p*(Δ).
    let (rocket, k) =
        rocket_with(json!({ "name": "cant", "label": "fin cant", "kind": "fin_cant", "unit": "deg", "lsl": -0.3, "usl": 0.3 }));
    let env = flat_env();
    let delta = 0.1f64.to_radians();
    let body = rocket.assemble(&Imperfections::none().with(k, ErrorValue::Scalar(delta)));
    let model = G6dof::new(&rocket, body, &env, 0.0);
    let ix = body.mass_state(100.0).inertia_kg_m2[(0, 0)];
    let d = rocket.design.reference_diameter_m;
    let (h, v) = (3000.0, 400.0);
    let c = rocket.aero.at(v / isa(h).speed_of_sound_m_s);
    let p_star = |cant: f64| -(c.cl0 + c.cl_delta_per_rad * cant) * 2.0 * v / (c.clp * d);
    let roll_rate = |p: f64| {
        let x = FlightState::from_column_slice(&[0.0, 0.0, h, v, 0.0, 0.0, ix * p, 0.0, 0.0, 0.0, 0.5, 0.0]);
        model.derivatives(100.0, &x)[6]
    };
    let qsd = 0.5 * isa(h).density_kg_m3 * v * v * rocket.reference_area_m2() * d;
    let cant_moment = qsd * c.cl_delta_per_rad * delta;
    assert!(cant_moment > 0.0);
    // At the ideal rocket's balance the cant's moment is all that is left; at p*(Δ) nothing is.
    // Tolerance: the tabulated air against ISA at a point (1e-6 relative) and rounding.
    assert!((roll_rate(p_star(0.0)) - cant_moment).abs() < 1e-5 * cant_moment, "{} vs {cant_moment}", roll_rate(p_star(0.0)));
    assert!(roll_rate(p_star(delta)).abs() < 1e-5 * cant_moment, "{}", roll_rate(p_star(delta)));
    let shift = p_star(delta) - p_star(0.0);
    assert!((shift - (-c.cl_delta_per_rad * delta * 2.0 * v / (c.clp * d))).abs() < 1e-9 * shift.abs());

    // In flight the spin lags its balance. Its change obeys the same law integrated along the ideal
    // rocket's path: d(I_x Δp)/dt = q S d (C_lδ Δ + C_lp d/(2V) Δp) − ṁ r_e²/2 Δp, from the tube exit
    // (where the groove sets both spins equal). Integrated by the trapezoid rule on the flight's
    // 0.01 s history; the flights' own tolerance and the trapezoid leave well under 2 %.
    let opts = FlightOptions { record_history: true, ..FlightOptions::default() };
    let qe = 30f64.to_radians();
    let ideal = fly(&rocket, &Imperfections::none(), &env, qe, &opts).unwrap();
    let canted = fly(&rocket, &Imperfections::none().with(k, ErrorValue::Scalar(delta)), &env, qe, &opts).unwrap();
    let ideal_body = rocket.assemble(&Imperfections::none());
    let (s, r_e2) = (rocket.reference_area_m2(), rocket.design.motor.nozzle_exit_radius_m.powi(2) / 2.0);
    let rate = |pt: &tolplan::flight::TrajectoryPoint, dp: f64| {
        let ms = ideal_body.mass_state(pt.time_s);
        let c = rocket.aero.at(pt.mach);
        let q = 0.5 * isa(pt.altitude_m).density_kg_m3 * pt.speed_m_s * pt.speed_m_s;
        let ix = ms.inertia_kg_m2[(0, 0)];
        (q * s * d * (c.cl_delta_per_rad * delta + c.clp * d / (2.0 * pt.speed_m_s) * dp) + ms.mass_rate_kg_s * r_e2 * dp) / ix
    };
    let t_exit = ideal.tube_exit.time_s;
    let points: Vec<_> = ideal.history.iter().filter(|p| p.time_s >= t_exit).collect();
    let (mut dp, mut checked) = (0.0, 0);
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let h_s = b.time_s - a.time_s;
        // Trapezoid (Heun) for this linear ODE: predictor then corrector.
        let k1 = rate(a, dp);
        let k2 = rate(b, dp + h_s * k1);
        dp += 0.5 * h_s * (k1 + k2);
        for t_check in [2.0, 10.0, 30.0] {
            if a.time_s < t_check && b.time_s >= t_check {
                let at = |f: &tolplan::flight::Flight| f.history.iter().find(|p| p.time_s >= b.time_s - 1e-9).unwrap().p_rad_s;
                let flown = at(&canted) - at(&ideal);
                assert!(flown.abs() > 1.0, "t {t_check}: the cant changed the spin by {flown} rad/s only");
                assert!((flown - dp).abs() < 0.02 * dp.abs(), "t {t_check}: spin change {flown} rad/s flown vs {dp} from the damping law");
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 3);
}

#[test]
fn an_impulse_deviation_changes_the_burnout_speed_as_the_rocket_equation_says() {
    // With no aerodynamics and a constant thrust, a fixed body axis (nothing turns it) and a flat
    // Earth, the velocity along the axis gains c·ln(m_0/m_b) − g sin(QE)·t_b by burnout, with
    // c = I/m_P (Tsiolkovsky, the gravity term the same in both flights). An impulse deviation x
    // scales c by (1 + x): the burnout speed along the axis rises by x·c·ln(m_0/m_b).
    let (mut d, k) =
        design_with(json!({ "name": "impulse", "label": "total impulse", "kind": "impulse", "unit": "percent", "lsl": -3.0, "usl": 3.0 }));
    let a = d.aerodynamics.tables_mut().unwrap();
    a.drag_law.cx.iter_mut().for_each(|c| *c = 0.0);
    for col in
        [&mut a.cn_alpha_per_rad, &mut a.cm_alpha_per_rad, &mut a.cmq, &mut a.clp, &mut a.cl_delta_per_rad, &mut a.cn_delta_warhead_per_rad]
    {
        col.iter_mut().for_each(|c| *c = 0.0);
    }
    d.motor.thrust_profile.time_fraction = vec![0.0, 1.0];
    d.motor.thrust_profile.relative_thrust = vec![1.0, 1.0];
    let rocket = Rocket::new(d).unwrap();
    let env = flat_env();
    let qe = 45f64.to_radians();
    let opts = FlightOptions { record_history: true, ..FlightOptions::default() };
    let body = rocket.assemble(&Imperfections::none());
    let (m0, mb, t_b) = (body.mass_state(0.0).mass_kg, body.mass_state(1e9).mass_kg, rocket.design.motor.burn_time_s);
    let c = rocket.design.motor.specific_impulse_m_s;
    let axial_at_burnout = |x: f64| {
        let f = fly(&rocket, &Imperfections::none().with(k, ErrorValue::Scalar(x)), &env, qe, &opts).unwrap();
        // The first history row at or after burnout; body axis components (u along x_G).
        let p = f.history.iter().find(|p| p.time_s >= t_b).unwrap();
        let before = f.history.iter().rev().find(|p| p.time_s < t_b).unwrap();
        // u is linear in time just after burnout (only gravity acts): step back to t_b exactly.
        let g_axial = -tolplan::flight::atmosphere::G0_M_S2 * qe.sin();
        assert!(p.time_s - t_b < 0.011 && before.time_s < t_b);
        p.u_m_s - g_axial * (p.time_s - t_b)
    };
    let base = axial_at_burnout(0.0);
    for x in [0.02, -0.03] {
        let gain = axial_at_burnout(x) - base;
        let expected = x * c * (m0 / mb).ln();
        // The solver's tolerance (1e-5 relative on ~500 m/s) and the burnout located by the
        // history's grid: 0.5 % of a ~10 m/s gain.
        assert!((gain - expected).abs() < 5e-3 * expected.abs(), "x {x}: gain {gain} m/s vs {expected}");
    }
    // The rocket equation itself, for the ideal motor: u(t_b) = c ln(m0/mb) − g sin(QE) t_b.
    let expected = c * (m0 / mb).ln() - tolplan::flight::atmosphere::G0_M_S2 * qe.sin() * t_b;
    assert!((base - expected).abs() < 5e-3 * expected, "burnout speed {base} vs {expected}");
}

#[test]
fn one_tilted_fin_moved_round_the_body_moves_the_impact_round_the_ideal_point() {
    // A fin k of n at incidence ε pushes sideways in the body, and adds the roll moment of a cant
    // ε/n of all fins (see ImperfectRocket::fin_force_per_qs_cl). The body spins, so to first order
    // the side force moves the impact by A cos ψ + B sin ψ for a fin at roll position ψ: an ellipse
    // about the ideal point. The roll moment is the same for every fin; it changes the spin and so
    // the spin drift, a common shift c that a cant of ε/n alone gives. So the four fins' shifts
    // (ψ = 0°, 90°, 180°, 270°), less c, cancel in opposite pairs, and none is zero.
    let env = Environment::new(&Scenario::default()).unwrap();
    let qe = 18.4521f64.to_radians();
    let opts = FlightOptions::default();
    let ideal = fly(&Rocket::reference(), &Imperfections::none(), &env, qe, &opts).unwrap().impact;
    let tilt = 0.1f64.to_radians();
    let shift_of = |extra: serde_json::Value, x: f64| {
        let (rocket, k) = rocket_with(extra);
        let i = fly(&rocket, &Imperfections::none().with(k, ErrorValue::Scalar(x)), &env, qe, &opts).unwrap().impact;
        (i.range_m - ideal.range_m, i.drift_m - ideal.drift_m)
    };
    let shifts: Vec<(f64, f64)> = (0..4)
        .map(|fin| {
            shift_of(
                json!({ "name": "fin_tilt", "label": "one fin", "kind": "fin_tilt", "fin": fin, "unit": "deg", "lsl": -0.2, "usl": 0.2 }),
                tilt,
            )
        })
        .collect();
    let common =
        shift_of(json!({ "name": "cant", "label": "fin cant", "kind": "fin_cant", "unit": "deg", "lsl": -0.3, "usl": 0.3 }), tilt / 4.0);
    let size = |s: (f64, f64)| s.0.hypot(s.1);
    let around: Vec<(f64, f64)> = shifts.iter().map(|s| (s.0 - common.0, s.1 - common.1)).collect();
    let smallest = around.iter().copied().map(size).fold(f64::INFINITY, f64::min);
    // The impact is located to under 1 cm (tests/numerics/physics_closed_form.rs); these are decimetres.
    assert!(smallest > 0.2, "a 0.1° fin tilt should move the impact by decimetres: {shifts:?}, common {common:?}");
    for (a, b) in [(0, 2), (1, 3)] {
        let sum = (around[a].0 + around[b].0, around[a].1 + around[b].1);
        // Opposite fins cancel to within 5 % of a shift (or 2 cm, twice the impact's own error).
        assert!(size(sum) < (0.05 * size(around[a]).max(size(around[b]))).max(0.02), "fins {a} and {b}: {around:?} (sum {sum:?})");
    }
    // Successive fins are a quarter turn apart in the body: the four shifts are not along one line.
    let cross = around[0].0 * around[1].1 - around[0].1 * around[1].0;
    assert!(cross.abs() > 0.1 * size(around[0]) * size(around[1]), "{around:?}");
}

/// A `thrust_offset` characteristic of 1 mm limits either side, added to the reference design.
fn thrust_offset() -> serde_json::Value {
    json!({ "name": "thrust_line", "label": "thrust line off the axis", "kind": "thrust_offset", "unit": "mm", "lsl": -1.0, "usl": 1.0 })
}

#[test]
fn a_thrust_offset_adds_the_moment_e_cross_f_and_nothing_else() {
    // Eq. (2) with the thrust line moved off the axis by e·n(φ): the moment about the centre of
    // gravity gains (e·n) × F_T, of size F·e, normal to both the axis and n(φ); the force, and so
    // the acceleration, is that of the aligned thrust. Checked on the right-hand side mid-burn, in
    // flight at 300 m/s with a spin and a pitch rate, against the ideal rocket in the same state.
    let (rocket, k) = rocket_with(thrust_offset());
    let env = flat_env();
    let offset = Misalignment { delta_rad: 0.7e-3, phi_rad: 2.2 }; // 0.7 mm at 126°
    let ideal = G6dof::new(&rocket, rocket.assemble(&Imperfections::none()), &env, 0.5);
    let body = rocket.assemble(&Imperfections::none().with(k, ErrorValue::Vector(offset)));
    let model = G6dof::new(&rocket, body, &env, 0.5);
    let t_s = 1.0;
    let x = FlightState::from_column_slice(&[0.0, 0.0, 500.0, 300.0, 1.0, -2.0, 8.0, 3.0, -1.5, 0.4, 0.5, 0.1]);
    let (d0, out) = ideal.evaluate(t_s, &x);
    let d1 = model.derivatives(t_s, &x);
    let thrust = out.thrust_n;
    assert!(thrust > 1e4, "mid-burn: {thrust} N");
    let dh = Vector3::new(d1[6] - d0[6], d1[7] - d0[7], d1[8] - d0[8]);
    let expected = (offset.direction() * offset.delta_rad).cross(&(Vector3::x() * thrust));
    // Against F·e ≈ 15 N·m, the other moments (hundreds of N·m) cancel to rounding: 1e-9 relative.
    assert!((dh - expected).norm() < 1e-9 * expected.norm(), "{dh} vs {expected}");
    assert!((dh.norm() - thrust * offset.delta_rad).abs() < 1e-9 * dh.norm(), "|M| = F·e");
    assert!(
        dh.dot(&Vector3::x()).abs() < 1e-9 * dh.norm() && dh.dot(&offset.direction()).abs() < 1e-9 * dh.norm(),
        "normal to x_G and n(φ)"
    );
    // Nothing else changes: the position, velocity and attitude rates are the ideal rocket's.
    for i in (0..6).chain(9..12) {
        assert_eq!(d1[i], d0[i], "component {i}");
    }
    // The same moment as a thrust tilt of e/l about the centre of gravity (eq. (2), l its arm).
    let l = rocket.design.motor.nozzle_station_m + body.mass_state(t_s).cg_m.x;
    let tilt = Misalignment { delta_rad: (offset.delta_rad / l).asin(), phi_rad: offset.phi_rad };
    let tilted = G6dof::new(
        &rocket,
        rocket.assemble(&Imperfections::none().with(rocket.characteristic("nozzle").unwrap(), ErrorValue::Vector(tilt))),
        &env,
        0.5,
    );
    let d2 = tilted.derivatives(t_s, &x);
    let dh_tilt = Vector3::new(d2[6] - d0[6], d2[7] - d0[7], d2[8] - d0[8]);
    assert!((dh_tilt - expected).norm() < 1e-9 * expected.norm(), "tilt e/l: {dh_tilt} vs {expected}");
}

#[test]
fn a_thrust_offset_moves_the_impact_as_a_thrust_tilt_of_e_over_l() {
    // To first order the thrust line off the axis by e towards φ is the nozzle's tilt by e/l towards
    // the same φ (eq. (2): the moment F·e = F·l·sin δ), l the arm from the centre of gravity to the
    // nozzle exit, taken at the tube exit (before it the tube holds the rocket). Two things part
    // them, both of a few per cent: l grows as the grain burns (1.44 m at the tube exit, 1.56 m at
    // burnout), so the tilt's moment is up to 8 % larger late in the burn, when the speed is high and
    // a moment turns the path less; and the tilt also pushes sideways with F·δ, which the offset
    // does not (against the moment's effect, of the order of I_t/(m·l·V·τ) ≈ 4 %, with V ≈ 44 m/s
    // at the tube exit and τ ≈ 0.25 s in which the path is set). The two partly cancel (measured:
    // 1.6–1.7 % apart). Asserted: within 5 % of the tilt's shift, at three roll angles. It fails for
    // the arm at burnout (the tilt e/l_burnout is 10 % short), a moment of F·e·s_cg/s_nozzle (half),
    // the wrong sign (200 %, checked by flipping it) or a moment normal to the right one (≈140 %).
    let env = Environment::new(&Scenario::default()).unwrap();
    let qe = 18.4521f64.to_radians();
    let opts = FlightOptions::default();
    let (rocket, k) = rocket_with(thrust_offset());
    let nozzle = rocket.characteristic("nozzle").unwrap();
    let ideal_flight = fly(&rocket, &Imperfections::none(), &env, qe, &opts).unwrap();
    let ideal = ideal_flight.impact;
    let body = rocket.assemble(&Imperfections::none());
    let l = rocket.design.motor.nozzle_station_m + body.mass_state(ideal_flight.tube_exit.time_s).cg_m.x;
    assert!((1.40..1.48).contains(&l), "the arm at the tube exit, {l} m");
    let e = 1e-3;
    let shift = |k: usize, m: Misalignment| {
        let i = fly(&rocket, &Imperfections::none().with(k, ErrorValue::Vector(m)), &env, qe, &opts).unwrap().impact;
        (i.range_m - ideal.range_m, i.drift_m - ideal.drift_m)
    };
    let size = |s: (f64, f64)| s.0.hypot(s.1);
    for phi_deg in [0.0, 90.0, 225.0] {
        let phi_rad = f64::to_radians(phi_deg);
        let offset = shift(k, Misalignment { delta_rad: e, phi_rad });
        let tilt = shift(nozzle, Misalignment { delta_rad: (e / l).asin(), phi_rad });
        let miss = size((offset.0 - tilt.0, offset.1 - tilt.1)) / size(tilt);
        println!("φ {phi_deg}°: offset 1 mm {offset:?} m, tilt {:.3} mrad {tilt:?} m: apart by {:.1} %", 1e3 * e / l, 100.0 * miss);
        // Of the order of a hundred metres (the impact is located to under 1 cm).
        assert!(size(tilt) > 50.0, "φ {phi_deg}°: {tilt:?}");
        assert!(miss < 0.05, "φ {phi_deg}°: offset {offset:?} vs tilt {tilt:?}: apart by {:.1} % of the tilt's shift", 100.0 * miss);
    }
}
