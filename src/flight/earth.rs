//! The Earth: position kinematics (paper eq. (11)), the rotation of O-CS (eq. (15)), gravity, and
//! the range and drift of an impact.
//!
//! Two models. `RotatingSphere` is the paper's: a spherical Earth of radius 6 371 km turning at
//! Ω_E, position as (latitude φ_E, longitude λ, altitude h). Longitude here is Earth-fixed, so
//! `λ̇ = V_E / ((R+h) cos φ_E)`; the paper's eq. (11) subtracts Ω_E, which belongs to an inertial
//! longitude. Gravity falls as (R/(R+h))². `FlatNonRotating` is the textbook flat Earth with constant
//! g, position as (north, east, altitude) in metres, for comparison with tools that model it.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::atmosphere::G0_M_S2;
use super::trig::SinCosNear;

/// Mean Earth radius, m.
pub const EARTH_RADIUS_M: f64 = 6_371_000.0;
/// Earth's sidereal rotation rate, rad/s.
pub const EARTH_RATE_RAD_S: f64 = 7.292_115e-5;

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EarthModel {
    #[default]
    RotatingSphere,
    FlatNonRotating,
}

/// What the flight model needs of the Earth at one position and velocity, computed with one
/// `sin_cos` of the latitude.
#[derive(Debug, Clone, Copy)]
pub struct EarthKinematics {
    /// d/dt of the position components, eq. (11).
    pub position_rates: Vector3<f64>,
    /// Ω_E in O-CS.
    pub earth_rate_ned: Vector3<f64>,
    /// Angular velocity of O-CS against inertial space, in O-CS (eq. (15) before the
    /// transformation to G-CS): Ω_E plus the transport rate of moving over the sphere.
    pub frame_rate_ned: Vector3<f64>,
    /// Gravitational acceleration, m/s², down in O-CS.
    pub gravity_m_s2: f64,
}

impl EarthModel {
    /// Position rates, Earth and frame rotation and gravity at `pos` moving at `v_ned`;
    /// `latitude` gives the sine and cosine of the latitude `pos.x` (unused on the flat Earth).
    #[inline]
    pub fn kinematics(&self, pos: &Vector3<f64>, v_ned: &Vector3<f64>, latitude: &SinCosNear) -> EarthKinematics {
        match self {
            EarthModel::RotatingSphere => {
                let (s, c) = latitude.sin_cos(pos.x);
                let inv_r = 1.0 / (EARTH_RADIUS_M + pos.z);
                let position_rates = Vector3::new(v_ned.x * inv_r, v_ned.y * inv_r / c, -v_ned.z);
                let lambda_total = position_rates.y + EARTH_RATE_RAD_S;
                let k = EARTH_RADIUS_M * inv_r;
                EarthKinematics {
                    position_rates,
                    earth_rate_ned: Vector3::new(EARTH_RATE_RAD_S * c, 0.0, -EARTH_RATE_RAD_S * s),
                    frame_rate_ned: Vector3::new(lambda_total * c, -position_rates.x, -lambda_total * s),
                    gravity_m_s2: G0_M_S2 * k * k,
                }
            }
            EarthModel::FlatNonRotating => EarthKinematics {
                position_rates: Vector3::new(v_ned.x, v_ned.y, -v_ned.z),
                earth_rate_ned: Vector3::zeros(),
                frame_rate_ned: Vector3::zeros(),
                gravity_m_s2: G0_M_S2,
            },
        }
    }

    /// d/dt of the position components from the velocity in O-CS (NED), eq. (11).
    #[inline]
    pub fn position_rates(&self, pos: &Vector3<f64>, v_ned: &Vector3<f64>) -> Vector3<f64> {
        match self {
            EarthModel::RotatingSphere => {
                let r = EARTH_RADIUS_M + pos.z;
                Vector3::new(v_ned.x / r, v_ned.y / (r * pos.x.cos()), -v_ned.z)
            }
            EarthModel::FlatNonRotating => Vector3::new(v_ned.x, v_ned.y, -v_ned.z),
        }
    }

    /// Earth's rotation vector Ω_E in O-CS at the position.
    #[inline]
    pub fn earth_rate_ned(&self, pos: &Vector3<f64>) -> Vector3<f64> {
        match self {
            EarthModel::RotatingSphere => {
                let (s, c) = pos.x.sin_cos();
                Vector3::new(EARTH_RATE_RAD_S * c, 0.0, -EARTH_RATE_RAD_S * s)
            }
            EarthModel::FlatNonRotating => Vector3::zeros(),
        }
    }

    /// Gravitational acceleration at altitude `h_m`, m/s² (down in O-CS).
    #[inline]
    pub fn gravity_m_s2(&self, h_m: f64) -> f64 {
        match self {
            EarthModel::RotatingSphere => {
                let k = EARTH_RADIUS_M / (EARTH_RADIUS_M + h_m);
                G0_M_S2 * k * k
            }
            EarthModel::FlatNonRotating => G0_M_S2,
        }
    }

    /// Per-component scale that turns position components into metres, for the error test.
    pub fn position_to_metres(&self) -> Vector3<f64> {
        match self {
            EarthModel::RotatingSphere => Vector3::new(EARTH_RADIUS_M, EARTH_RADIUS_M, 1.0),
            EarthModel::FlatNonRotating => Vector3::new(1.0, 1.0, 1.0),
        }
    }

    /// The position of a site at latitude/longitude (degrees) and altitude.
    pub fn site(&self, latitude_deg: f64, longitude_deg: f64, altitude_m: f64) -> Vector3<f64> {
        match self {
            EarthModel::RotatingSphere => Vector3::new(latitude_deg.to_radians(), longitude_deg.to_radians(), altitude_m),
            EarthModel::FlatNonRotating => Vector3::new(0.0, 0.0, altitude_m),
        }
    }

    /// The position moved by a short NED displacement (first order: for the tube's few metres).
    pub fn displaced(&self, pos: &Vector3<f64>, d_ned_m: &Vector3<f64>) -> Vector3<f64> {
        pos + self.position_rates(pos, d_ned_m)
    }

    /// Range along the firing azimuth and drift to its right, m, of `pos` from `launch`.
    ///
    /// On the sphere these are the along-track and cross-track distances of the great circle that
    /// leaves the launch point at the azimuth.
    pub fn range_drift_m(&self, launch: &Vector3<f64>, azimuth_rad: f64, pos: &Vector3<f64>) -> (f64, f64) {
        match self {
            EarthModel::RotatingSphere => {
                let (lat1, lon1, lat2, lon2) = (launch.x, launch.y, pos.x, pos.y);
                let dlon = lon2 - lon1;
                // Angular distance (haversine) and initial bearing of the launch-to-point great circle.
                let a = ((lat2 - lat1) / 2.0).sin().powi(2) + lat1.cos() * lat2.cos() * (dlon / 2.0).sin().powi(2);
                let delta = 2.0 * a.sqrt().atan2((1.0 - a).sqrt());
                let bearing = (dlon.sin() * lat2.cos()).atan2(lat1.cos() * lat2.sin() - lat1.sin() * lat2.cos() * dlon.cos());
                let cross = (delta.sin() * (bearing - azimuth_rad).sin()).asin();
                let along = (delta.cos() / cross.cos()).clamp(-1.0, 1.0).acos() * (bearing - azimuth_rad).cos().signum();
                (along * EARTH_RADIUS_M, cross * EARTH_RADIUS_M)
            }
            EarthModel::FlatNonRotating => {
                let (s, c) = azimuth_rad.sin_cos();
                let (dn, de) = (pos.x - launch.x, pos.y - launch.y);
                (dn * c + de * s, -dn * s + de * c)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_along_a_meridian_is_arc_length() {
        let e = EarthModel::RotatingSphere;
        let launch = e.site(45.0, 15.0, 0.0);
        let dlat = 13_700.0 / EARTH_RADIUS_M;
        let (range, drift) = e.range_drift_m(&launch, 0.0, &Vector3::new(launch.x + dlat, launch.y, 0.0));
        assert!((range - 13_700.0).abs() < 1e-6 && drift.abs() < 1e-6, "{range} {drift}");
    }

    #[test]
    fn drift_is_positive_to_the_right() {
        // Firing north, a point to the east is drift > 0; the same holds on the flat Earth.
        let e = EarthModel::RotatingSphere;
        let launch = e.site(45.0, 15.0, 0.0);
        // 10 km north, then 100 m east along that parallel (the east distance uses its latitude).
        let lat2 = launch.x + 10_000.0 / EARTH_RADIUS_M;
        let p = Vector3::new(lat2, launch.y + 100.0 / (EARTH_RADIUS_M * lat2.cos()), 0.0);
        let (range, drift) = e.range_drift_m(&launch, 0.0, &p);
        assert!((range - 10_000.0).abs() < 0.01 && (drift - 100.0).abs() < 1e-3, "{range} {drift}");
        let f = EarthModel::FlatNonRotating;
        let (r, d) = f.range_drift_m(&Vector3::zeros(), 90f64.to_radians(), &Vector3::new(-50.0, 1000.0, 0.0));
        assert!((r - 1000.0).abs() < 1e-9 && (d - 50.0).abs() < 1e-9);
    }
}
