//! The errors of one rocket: a value per characteristic of its design, a vector kind's as a (δ, φ)
//! pair in G-CS (paper §2.2–2.4), a scalar kind's as one number, all in SI units.
//!
//! Convention, taken from the nozzle's eq. (1) and used for all four errors: a misalignment tilts a
//! part's axis from x_G by δ towards the disturbance direction `n(φ) = (0, −cos φ, sin φ)`, so the
//! tilted axis is `cos δ·x_G + sin δ·n(φ)` and eq. (1)'s thrust direction is reproduced exactly. The
//! rotation is about `x_G × n(φ)`, through the part's pivot. With φ uniform on [0, 2π) (eq. (4)) the
//! statistics do not depend on this choice of origin for φ.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use serde::{Deserialize, Serialize};

/// One misalignment: the angle δ in the disturbance plane and the plane's roll position φ, radians.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Misalignment {
    pub delta_rad: f64,
    pub phi_rad: f64,
}

impl Misalignment {
    pub fn from_deg(delta_deg: f64, phi_deg: f64) -> Self {
        Self { delta_rad: delta_deg.to_radians(), phi_rad: phi_deg.to_radians() }
    }

    /// The disturbance direction n(φ), a unit vector normal to x_G.
    pub fn direction(&self) -> Vector3<f64> {
        let (s, c) = self.phi_rad.sin_cos();
        Vector3::new(0.0, -c, s)
    }

    /// The tilted axis, `cos δ·x_G + sin δ·n(φ)`; for the nozzle this is eq. (1)'s thrust direction.
    pub fn axis(&self) -> Vector3<f64> {
        let (s, c) = self.delta_rad.sin_cos();
        Vector3::x() * c + self.direction() * s
    }

    /// The rotation that takes x_G to [`Self::axis`], about `x_G × n(φ)`.
    pub fn rotation(&self) -> Matrix3<f64> {
        let pivot_axis = Unit::new_normalize(Vector3::x().cross(&self.direction()));
        Rotation3::from_axis_angle(&pivot_axis, self.delta_rad).into_inner()
    }
}

/// One characteristic's error, in SI units (rad, m, kg or a fraction).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorValue {
    /// A tilt or an offset: its size at a roll angle (δ_rad or metres in `delta_rad`).
    Vector(Misalignment),
    /// A signed deviation.
    Scalar(f64),
}

impl ErrorValue {
    /// No error at all.
    pub fn is_zero(&self) -> bool {
        match self {
            ErrorValue::Vector(m) => m.delta_rad == 0.0,
            ErrorValue::Scalar(x) => *x == 0.0,
        }
    }

    /// The vector error, or none (a scalar's, or a kind mismatch, counts as no tilt).
    pub fn vector(&self) -> Misalignment {
        match self {
            ErrorValue::Vector(m) => *m,
            ErrorValue::Scalar(_) => Misalignment::default(),
        }
    }

    pub fn scalar(&self) -> f64 {
        match self {
            ErrorValue::Scalar(x) => *x,
            ErrorValue::Vector(_) => 0.0,
        }
    }
}

/// The errors of one rocket.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Imperfections {
    /// One per characteristic of the design, in its order; missing ones are no error.
    #[serde(default)]
    pub errors: Vec<ErrorValue>,
    /// The motor's total impulse off nominal from a spread no step controls (the scenario's),
    /// as a fraction.
    #[serde(default)]
    pub impulse_fraction: f64,
}

impl Imperfections {
    /// The ideal rocket.
    pub fn none() -> Self {
        Self::default()
    }

    /// The paper's four errors in its order (warhead, warhead-to-chamber, propellant, nozzle), which
    /// is the order the reference design, and any design without its own list, gives them.
    pub fn paper(errors: [Misalignment; 4]) -> Self {
        Self { errors: errors.into_iter().map(ErrorValue::Vector).collect(), impulse_fraction: 0.0 }
    }

    /// These errors with characteristic `k`'s set to `e`.
    pub fn with(mut self, k: usize, e: ErrorValue) -> Self {
        if self.errors.len() <= k {
            self.errors.resize(k + 1, ErrorValue::Scalar(0.0));
        }
        self.errors[k] = e;
        self
    }

    /// The error of characteristic `k` (none when not given).
    pub fn error(&self, k: usize) -> Option<&ErrorValue> {
        self.errors.get(k).filter(|e| !e.is_zero())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_reproduces_paper_eq_1() {
        let m = Misalignment::from_deg(0.3, 110.0);
        let (d, p) = (m.delta_rad, m.phi_rad);
        let eq1 = Vector3::new(d.cos(), -d.sin() * p.cos(), d.sin() * p.sin());
        assert!((m.axis() - eq1).norm() < 1e-15);
        assert!((m.rotation() * Vector3::x() - eq1).norm() < 1e-15);
    }

    #[test]
    fn rotation_is_orthonormal() {
        let r = Misalignment::from_deg(2.0, 33.0).rotation();
        assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-15);
        assert!((r.determinant() - 1.0).abs() < 1e-15);
    }
}
