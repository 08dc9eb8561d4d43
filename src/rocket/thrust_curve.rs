//! Thrust against time: the design's thrust profile scaled to the total impulse I_sp·m_P0.
//!
//! The propellant mass falls linearly over the burn (paper §4.2), while the thrust follows the
//! profile; total impulse, not instantaneous I_sp, is what the shape preserves.

use super::design::Motor;
use crate::math::interpolate;

#[derive(Debug, Clone, PartialEq)]
pub struct ThrustCurve {
    pub burn_time_s: f64,
    time_s: Vec<f64>,
    thrust_n: Vec<f64>,
}

impl ThrustCurve {
    pub fn new(motor: &Motor, propellant_mass_kg: f64) -> Self {
        let p = &motor.thrust_profile;
        // Mean of the piecewise-linear shape over [0, 1] (trapezoid rule: exact here).
        let mean: f64 =
            p.time_fraction.windows(2).zip(p.relative_thrust.windows(2)).map(|(t, f)| (t[1] - t[0]) * (f[0] + f[1]) / 2.0).sum();
        let mean_thrust_n = motor.specific_impulse_m_s * propellant_mass_kg / motor.burn_time_s;
        Self {
            burn_time_s: motor.burn_time_s,
            time_s: p.time_fraction.iter().map(|f| f * motor.burn_time_s).collect(),
            thrust_n: p.relative_thrust.iter().map(|f| f / mean * mean_thrust_n).collect(),
        }
    }

    /// Thrust at `t_s` after ignition, N; zero outside the burn.
    pub fn thrust_n(&self, t_s: f64) -> f64 {
        if !(0.0..self.burn_time_s).contains(&t_s) { 0.0 } else { interpolate(&self.time_s, &self.thrust_n, t_s) }
    }

    /// The times where the thrust curve has a kink, s (its table's points), for the flight to end
    /// its integration segments there.
    pub fn breakpoints_s(&self) -> &[f64] {
        &self.time_s
    }

    /// ∫ F dt over the burn, N·s.
    pub fn total_impulse_n_s(&self) -> f64 {
        self.time_s.windows(2).zip(self.thrust_n.windows(2)).map(|(t, f)| (t[1] - t[0]) * (f[0] + f[1]) / 2.0).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rocket::reference_design;

    #[test]
    fn total_impulse_is_isp_times_propellant_mass() {
        let motor = reference_design().motor;
        let curve = ThrustCurve::new(&motor, 20.5);
        let expected = motor.specific_impulse_m_s * 20.5;
        assert!((curve.total_impulse_n_s() - expected).abs() < 1e-9 * expected);
        assert_eq!(curve.thrust_n(-0.1), 0.0);
        assert_eq!(curve.thrust_n(motor.burn_time_s), 0.0);
    }
}
