//! The free flight as the integrator carries it: eq. (12)'s state with the transverse components
//! of V_K and H resolved in the non-rolling frame.
//!
//! The paper's state lives in the body-fixed G-CS, which spins with the rocket (10 rev/s at the tube
//! exit, up to 19 rev/s after the burn), so every transverse component of V_K and H turns at the
//! spin rate even when the rocket's motion in space is slow. An adaptive solver must follow that
//! rotation, at three to four steps per revolution. Undoing the roll angle φ_G, the coordinates the
//! solver carries are those of the frame turned by ψ_G and θ_G only (the "non-rolling" or
//! "fixed-plane" frame of exterior ballistics, as in McCoy, *Modern Exterior Ballistics*), in which
//! an ideal rocket's state changes only as fast as its flight does; an imperfect rocket's
//! body-fixed asymmetries still drive a spin-rate oscillation, but only of their own, small size.
//!
//! The change of variables is exact: for a transverse pair (a_y, a_z) in G-CS,
//! `n = R(φ) a` with R(φ) = [[cos φ, −sin φ], [sin φ, cos φ]], and
//! `ṅ = R(φ) ȧ + φ̇ J n` with J = [[0, −1], [1, 0]]. The model still computes eq. (7)–(24) in
//! G-CS; only the solver's coordinates change, and everything the flight reports is turned back.

use super::model::{FlightState, G6dof, Outputs};

/// Indices of the first transverse (y) component of V_K and of H in the state of eq. (12); the z
/// component follows each.
const TRANSVERSE_PAIRS: [usize; 2] = [4, 7];
/// Index of the roll angle φ_G.
const ROLL: usize = 9;

/// Eq. (12)'s state in G-CS → the solver's coordinates.
pub fn from_body(x: &FlightState) -> FlightState {
    let (s, c) = x[ROLL].sin_cos();
    let mut n = *x;
    for i in TRANSVERSE_PAIRS {
        n[i] = c * x[i] - s * x[i + 1];
        n[i + 1] = s * x[i] + c * x[i + 1];
    }
    n
}

/// The solver's coordinates → eq. (12)'s state in G-CS.
pub fn to_body(n: &FlightState) -> FlightState {
    to_body_with(n, n[ROLL].sin_cos())
}

/// [`to_body`] with the roll's sine and cosine given.
#[inline]
pub fn to_body_with(n: &FlightState, (s, c): (f64, f64)) -> FlightState {
    let mut x = *n;
    for i in TRANSVERSE_PAIRS {
        x[i] = c * n[i] + s * n[i + 1];
        x[i + 1] = -s * n[i] + c * n[i + 1];
    }
    x
}

/// The rate of climb (−v_down, m/s) from the solver's coordinates: v_down = −sin θ u + cos θ n_z,
/// since the non-rolling frame is O-CS turned by ψ and θ alone.
pub fn climb_rate_m_s(n: &FlightState) -> f64 {
    climb_rate_with(n, n[10].sin_cos())
}

/// [`climb_rate_m_s`] with the pitch's sine and cosine given.
#[inline]
pub fn climb_rate_with(n: &FlightState, (st, ct): (f64, f64)) -> f64 {
    st * n[3] - ct * n[5]
}

/// The derivatives of the solver's coordinates, and the model's outputs, from one evaluation of
/// eq. (7)–(24); the roll's sine and cosine are computed once for both the model and the rotation
/// (and kept by the model for the event functions at the same state).
#[inline]
pub fn evaluate(model: &G6dof, t_s: f64, n: &FlightState) -> (FlightState, Outputs) {
    let roll = model.roll_sin_cos(n[ROLL]);
    let x = to_body_with(n, roll);
    let (dx, out) = model.evaluate_with_roll(t_s, &x, roll);
    let (s, c) = roll;
    let roll_rate = dx[ROLL];
    let mut dn = dx;
    for i in TRANSVERSE_PAIRS {
        dn[i] = c * dx[i] - s * dx[i + 1] - roll_rate * n[i + 1];
        dn[i + 1] = s * dx[i] + c * dx[i + 1] + roll_rate * n[i];
    }
    (dn, out)
}

/// The derivatives of the solver's coordinates.
#[inline]
pub fn derivatives(model: &G6dof, t_s: f64, n: &FlightState) -> FlightState {
    evaluate(model, t_s, n).0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flight::{Environment, Scenario};
    use crate::rocket::{ErrorValue, Imperfections, Misalignment, Rocket};

    fn state() -> FlightState {
        FlightState::from_column_slice(&[0.786, 0.3, 900.0, 600.0, 0.5, -0.3, 12.0, 0.4, -0.7, 41.3, 0.3, 0.01])
    }

    #[test]
    fn round_trip_is_the_identity() {
        let x = state();
        let back = to_body(&from_body(&x));
        assert!((back - x).amax() < 1e-12, "{back}");
        // A rotation: the transverse magnitudes are kept, the rest untouched.
        let n = from_body(&x);
        assert!((n[4].hypot(n[5]) - x[4].hypot(x[5])).abs() < 1e-12);
        assert_eq!((n[0], n[3], n[6], n[9]), (x[0], x[3], x[6], x[9]));
    }

    #[test]
    fn derivatives_are_the_chain_rule_of_the_models() {
        // d/dt from_body(x(t)) along the model's own flow, by central differences over x ± h·ẋ
        // (exact to second order in h), against the closed form.
        let rocket = Rocket::reference();
        let env = Environment::new(&Scenario::default()).unwrap();
        let imperfect = Imperfections::none().with(3, ErrorValue::Vector(Misalignment::from_deg(0.3, 40.0)));
        let model = G6dof::new(&rocket, rocket.assemble(&imperfect), &env, 0.3);
        let x = state();
        let dx = model.derivatives(1.0, &x);
        let h = 1e-6;
        let numeric = (from_body(&(x + dx * h)) - from_body(&(x - dx * h))) / (2.0 * h);
        let closed = derivatives(&model, 1.0, &from_body(&x));
        for i in 0..12 {
            let scale = closed[i].abs().max(1.0);
            assert!((numeric[i] - closed[i]).abs() < 1e-6 * scale, "component {i}: {} vs {}", numeric[i], closed[i]);
        }
    }

    #[test]
    fn climb_rate_is_the_models_altitude_rate() {
        let rocket = Rocket::reference();
        let env = Environment::new(&Scenario::default()).unwrap();
        let model = G6dof::new(&rocket, rocket.assemble(&Imperfections::none()), &env, 0.3);
        let x = state();
        let altitude_rate = model.derivatives(1.0, &x)[2];
        assert!((climb_rate_m_s(&from_body(&x)) - altitude_rate).abs() < 1e-12 * altitude_rate.abs(), "{altitude_rate}");
    }

    #[test]
    fn integrating_in_either_frame_gives_the_same_flight() {
        // Three seconds of an imperfect rocket's powered and coasting flight from the same state,
        // integrated in G-CS and in the solver's coordinates at tolerances far below the gap
        // asserted, then compared in G-CS.
        use crate::integrate::{Adaptive, AdaptiveSettings, Dop853};
        let rocket = Rocket::reference();
        let env = Environment::new(&Scenario::default()).unwrap();
        let imperfect = Imperfections::none()
            .with(0, ErrorValue::Vector(Misalignment::from_deg(0.2, 10.0)))
            .with(3, ErrorValue::Vector(Misalignment::from_deg(0.3, 40.0)));
        let model = G6dof::new(&rocket, rocket.assemble(&imperfect), &env, 0.3);
        let mut scale = FlightState::repeat(1.0);
        scale.fixed_rows_mut::<3>(0).copy_from(&env.earth.position_to_metres().map(|m| 1.0 / m));
        let solver = Adaptive::<Dop853, 12>::new(AdaptiveSettings { rtol: 1e-12, atol: 1e-11, ..Default::default() }, scale);
        let (t0, t1) = (1.9, 4.9);
        let x0 = FlightState::from_column_slice(&[0.786, 0.3, 200.0, 600.0, 0.5, -0.3, 12.0, 0.4, -0.7, 41.3, 0.3, 0.01]);
        let body = solver.integrate(|t, x| model.derivatives(t, x), t0, x0, t1, |_, _| 1.0, |_, _| {}).unwrap();
        let turned = solver.integrate(|t, n| derivatives(&model, t, n), t0, from_body(&x0), t1, |_, _| 1.0, |_, _| {}).unwrap();
        let back = to_body(&turned.y);
        for i in 0..12 {
            let tol = 1e-8 * body.y[i].abs().max(1.0);
            assert!((back[i] - body.y[i]).abs() < tol, "component {i}: {} vs {}", back[i], body.y[i]);
        }
        // The point of the change: fewer steps for the same flight (586 against 1017 when written;
        // this large nozzle error drives a strong spin-rate oscillation in either frame).
        assert!(4 * turned.steps_accepted < 3 * body.steps_accepted, "{} vs {}", turned.steps_accepted, body.steps_accepted);
    }
}
