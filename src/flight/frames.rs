//! Frames and Euler angles (paper §2.1, eq. (9)–(10)).
//!
//! O-CS is the vehicle-carried local north-east-down frame; G-CS is the body frame tied to the
//! chamber axis and the fins. Its attitude is given by the Euler angles (φ_G, θ_G, ψ_G) in the order
//! ψ about z, then θ about y, then φ about x, and `L_GO = L_x(φ) L_y(θ) L_z(ψ)` transforms O-CS
//! components into G-CS components. `L_x`, `L_y`, `L_z` are the passive (frame) rotations.

use nalgebra::{Matrix3, Vector3};

/// Sines and cosines of the Euler angles, computed once per right-hand side and shared by L_GO and
/// the Euler-rate equation.
#[derive(Debug, Clone, Copy)]
pub struct EulerTrig {
    sf: f64,
    cf: f64,
    st: f64,
    ct: f64,
    sp: f64,
    cp: f64,
}

impl EulerTrig {
    pub fn new(phi_rad: f64, theta_rad: f64, psi_rad: f64) -> Self {
        Self::with_yaw(phi_rad, theta_rad, psi_rad.sin_cos())
    }

    /// With the sine and cosine of ψ given (the flight computes them near the firing azimuth).
    #[inline]
    pub fn with_yaw(phi_rad: f64, theta_rad: f64, yaw_sin_cos: (f64, f64)) -> Self {
        Self::with_roll_yaw(phi_rad.sin_cos(), theta_rad, yaw_sin_cos)
    }

    /// With the sines and cosines of φ and ψ given.
    #[inline]
    pub fn with_roll_yaw(roll_sin_cos: (f64, f64), theta_rad: f64, yaw_sin_cos: (f64, f64)) -> Self {
        Self::from_sin_cos(roll_sin_cos, theta_rad.sin_cos(), yaw_sin_cos)
    }

    /// From the sines and cosines of φ, θ and ψ.
    #[inline]
    pub fn from_sin_cos((sf, cf): (f64, f64), (st, ct): (f64, f64), (sp, cp): (f64, f64)) -> Self {
        Self { sf, cf, st, ct, sp, cp }
    }

    /// `L_GO = L_x(φ) L_y(θ) L_z(ψ)`, O-CS → G-CS, written out to avoid two matrix products.
    pub fn l_go(&self) -> Matrix3<f64> {
        let Self { sf, cf, st, ct, sp, cp } = *self;
        Matrix3::new(
            ct * cp,
            ct * sp,
            -st,
            sf * st * cp - cf * sp,
            sf * st * sp + cf * cp,
            sf * ct,
            cf * st * cp + sf * sp,
            cf * st * sp - sf * cp,
            cf * ct,
        )
    }

    /// Euler-angle rates, `ṡ = R⁻¹ (Ω_G − Ω_O)` (eq. (9)–(10)); see [`euler_rates`].
    pub fn euler_rates(&self, omega_rel_g: &Vector3<f64>) -> Vector3<f64> {
        let Self { sf, cf, st, ct, .. } = *self;
        let (p, q, r) = (omega_rel_g.x, omega_rel_g.y, omega_rel_g.z);
        let qr = q * sf + r * cf;
        Vector3::new(p + qr * st / ct, q * cf - r * sf, qr / ct)
    }
}

/// `L_GO = L_x(φ) L_y(θ) L_z(ψ)`, O-CS → G-CS.
pub fn l_go(phi_rad: f64, theta_rad: f64, psi_rad: f64) -> Matrix3<f64> {
    EulerTrig::new(phi_rad, theta_rad, psi_rad).l_go()
}

/// Euler-angle rates from the body rate relative to O-CS, `ṡ = R⁻¹ (Ω_G − Ω_O)` (eq. (9)), with R of
/// eq. (10) inverted in closed form. Singular at θ = ±90°, which a rocket fired at 0–55° never reaches.
pub fn euler_rates(phi_rad: f64, theta_rad: f64, omega_rel_g: &Vector3<f64>) -> Vector3<f64> {
    EulerTrig::new(phi_rad, theta_rad, 0.0).euler_rates(omega_rel_g)
}

/// R of eq. (10): body rates from Euler-angle rates.
pub fn r_matrix(phi_rad: f64, theta_rad: f64) -> Matrix3<f64> {
    let (sf, cf) = phi_rad.sin_cos();
    let (st, ct) = theta_rad.sin_cos();
    Matrix3::new(1.0, 0.0, -st, 0.0, cf, sf * ct, 0.0, -sf, cf * ct)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lx(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c)
    }
    fn ly(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c)
    }
    fn lz(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
    }

    #[test]
    fn l_go_is_the_product_of_elementary_rotations_and_orthonormal() {
        for (f, t, p) in [(0.3, 0.4, 1.1), (-2.0, 0.9, -0.3), (5.0, -0.2, 3.0)] {
            let m = l_go(f, t, p);
            assert!((m - lx(f) * ly(t) * lz(p)).norm() < 1e-15);
            assert!((m * m.transpose() - Matrix3::identity()).norm() < 1e-15);
        }
    }

    #[test]
    fn elevated_body_axis_points_up_the_elevation() {
        // θ = 30°, ψ = 90° (east): x_G in NED is (0, cos 30°, −sin 30°).
        let m = l_go(0.0, 30f64.to_radians(), 90f64.to_radians());
        let x_ned = m.transpose() * Vector3::x();
        assert!((x_ned - Vector3::new(0.0, 0.866_025_403_784_438_6, -0.5)).norm() < 1e-15);
    }

    #[test]
    fn euler_rates_invert_eq_10() {
        let (f, t) = (0.7, 0.5);
        let rates = Vector3::new(0.3, -1.2, 2.0);
        let omega = r_matrix(f, t) * rates;
        assert!((euler_rates(f, t, &omega) - rates).norm() < 1e-14);
    }
}
