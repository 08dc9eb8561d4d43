//! The firing scenario as data: launch site, azimuth, aim, wind, Earth model.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::earth::EarthModel;
use crate::error::{ValidationError, invalid};

/// How the launcher is laid: at a target range (the elevation is solved for the ideal rocket) or at
/// a given quadrant elevation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Aim {
    RangeM(f64),
    QeDeg(f64),
}

/// A horizontal wind, constant with height (paper §4.1: no vertical wind).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wind {
    pub speed_m_s: f64,
    /// Direction the wind blows from, degrees clockwise from north (meteorological).
    pub from_deg: f64,
}

/// Dispersions no manufacturing step controls, drawn in every run and priced by nothing (zero by
/// default). They enter a dispersion surface as its baseline, so that a target can be the rocket's
/// whole dispersion.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OtherDispersions {
    /// σ of the launcher's elevation about the laid one, mrad.
    #[serde(default)]
    pub aim_elevation_sd_mrad: f64,
    /// σ of the launcher's azimuth about the firing azimuth, mrad.
    #[serde(default)]
    pub aim_azimuth_sd_mrad: f64,
    /// σ of the wind speed about the scenario's, m/s (a drawn speed below zero is zero).
    #[serde(default)]
    pub wind_speed_sd_m_s: f64,
    /// σ of the direction the wind blows from, about the scenario's, degrees.
    #[serde(default)]
    pub wind_direction_sd_deg: f64,
    /// σ of the motor's total impulse (lot to lot, propellant temperature), percent.
    #[serde(default)]
    pub impulse_sd_percent: f64,
}

/// The names the other dispersions draw their random numbers under (keyed like characteristics,
/// with a `.` no characteristic name may hold), with the field each σ comes from.
pub const OTHER_DISPERSIONS: [(&str, &str); 5] = [
    ("scenario.aim_elevation", "dispersions.aim_elevation_sd_mrad"),
    ("scenario.aim_azimuth", "dispersions.aim_azimuth_sd_mrad"),
    ("scenario.wind_speed", "dispersions.wind_speed_sd_m_s"),
    ("scenario.wind_direction", "dispersions.wind_direction_sd_deg"),
    ("scenario.impulse", "dispersions.impulse_sd_percent"),
];

impl OtherDispersions {
    pub fn is_none(&self) -> bool {
        *self == Self::default()
    }

    /// The σ of each, in [`OTHER_DISPERSIONS`] order.
    pub fn sigmas(&self) -> [f64; 5] {
        [self.aim_elevation_sd_mrad, self.aim_azimuth_sd_mrad, self.wind_speed_sd_m_s, self.wind_direction_sd_deg, self.impulse_sd_percent]
    }

    /// Largest σ accepted, in [`OTHER_DISPERSIONS`] order: 20 mrad of aim (over a degree), 20 m/s of
    /// wind, 180° of direction, 10 % of impulse; beyond them the linear error budget this is for
    /// has no meaning, and the flight's limits (60 m/s of wind) would be met.
    pub const MAX: [f64; 5] = [20.0, 20.0, 20.0, 180.0, 10.0];

    fn validate(&self) -> Result<(), ValidationError> {
        for ((_, field), (v, max)) in OTHER_DISPERSIONS.iter().zip(self.sigmas().into_iter().zip(Self::MAX)) {
            if !(v.is_finite() && (0.0..=max).contains(&v)) {
                return invalid(*field, format!("must be a finite number in [0, {max}] (got {})", crate::error::Shown(v)));
            }
        }
        Ok(())
    }
}

fn default_latitude() -> f64 {
    45.0
}

fn default_aim() -> Aim {
    Aim::RangeM(13_700.0)
}

/// A scenario. Every field has a default: 45° N, firing north from sea level at 13.7 km, no wind,
/// on the rotating Earth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    #[serde(default = "default_latitude")]
    pub latitude_deg: f64,
    #[serde(default)]
    pub longitude_deg: f64,
    /// Firing azimuth, degrees clockwise from north.
    #[serde(default)]
    pub azimuth_deg: f64,
    /// Altitude of the launch site and of the ground at the target, m.
    #[serde(default)]
    pub site_altitude_m: f64,
    #[serde(default = "default_aim")]
    pub aim: Aim,
    #[serde(default)]
    pub wind: Wind,
    #[serde(default)]
    pub earth: EarthModel,
    /// Dispersions besides the manufacturing errors (none by default).
    #[serde(default, skip_serializing_if = "OtherDispersions::is_none")]
    pub dispersions: OtherDispersions,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            latitude_deg: default_latitude(),
            longitude_deg: 0.0,
            azimuth_deg: 0.0,
            site_altitude_m: 0.0,
            aim: default_aim(),
            wind: Wind::default(),
            earth: EarthModel::default(),
            dispersions: OtherDispersions::default(),
        }
    }
}

/// Largest quadrant elevation accepted, degrees (the Euler angles are singular at 90°).
pub const MAX_QE_DEG: f64 = 85.0;

/// Smallest quadrant elevation accepted, degrees, and the lowest the aiming searches from, so that
/// a given elevation and a solved one have one lower limit. Below it there is no trajectory to aim:
/// the ideal reference rocket lands 15 m from the launcher at 0.5° (63 m at 1°), dropping off the
/// tube. The flight itself fails only far lower, where the tube exit's height above the ground is
/// below the resolution of the altitude and the ground is never crossed ("no ground impact"):
/// measured, below 1e-155° at sea level, 5e-13° at −500 m and 9e-12° at 5000 m (5e-324° fails
/// everywhere). From 0.2° up, 1000 rockets at low quality and at Cp 0.1 all flew.
pub const MIN_QE_DEG: f64 = 0.5;

impl Scenario {
    pub fn validate(&self) -> Result<(), ValidationError> {
        let finite_in = |field: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                invalid(field, format!("must be a finite number in [{lo}, {hi}] (got {})", crate::error::Shown(v)))
            }
        };
        finite_in("latitude_deg", self.latitude_deg, -89.0, 89.0)?;
        finite_in("longitude_deg", self.longitude_deg, -180.0, 180.0)?;
        finite_in("azimuth_deg", self.azimuth_deg, -360.0, 360.0)?;
        finite_in("site_altitude_m", self.site_altitude_m, -500.0, 5000.0)?;
        finite_in("wind.speed_m_s", self.wind.speed_m_s, 0.0, 60.0)?;
        finite_in("wind.from_deg", self.wind.from_deg, -360.0, 360.0)?;
        self.dispersions.validate()?;
        match self.aim {
            Aim::RangeM(r) if !(r.is_finite() && r > 0.0) => {
                invalid("aim.range_m", format!("must be a finite number > 0 (got {})", crate::error::Shown(r)))
            }
            Aim::QeDeg(q) if !(q.is_finite() && (MIN_QE_DEG..=MAX_QE_DEG).contains(&q)) => invalid(
                "aim.qe_deg",
                format!(
                    "must be a finite number in (0, {MAX_QE_DEG}] and at least {MIN_QE_DEG}, the lowest elevation the launcher is laid at (got {})",
                    crate::error::Shown(q)
                ),
            ),
            _ => Ok(()),
        }
    }
}

/// A validated scenario turned into what the flight model reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Environment {
    pub earth: EarthModel,
    /// Launch position (see [`EarthModel`] for its components).
    pub launch_position: Vector3<f64>,
    pub azimuth_rad: f64,
    pub site_altitude_m: f64,
    /// Wind velocity (the direction it blows towards) in O-CS, m/s.
    pub wind_ned_m_s: Vector3<f64>,
}

impl Environment {
    pub fn new(s: &Scenario) -> Result<Self, ValidationError> {
        s.validate()?;
        Ok(Self {
            earth: s.earth,
            launch_position: s.earth.site(s.latitude_deg, s.longitude_deg, s.site_altitude_m),
            azimuth_rad: s.azimuth_deg.to_radians(),
            site_altitude_m: s.site_altitude_m,
            wind_ned_m_s: wind_ned(s.wind),
        })
    }

    /// The same environment with another wind.
    pub fn with_wind(&self, wind: Wind) -> Self {
        Self { wind_ned_m_s: wind_ned(wind), ..*self }
    }
}

/// The velocity of a wind in O-CS: it blows towards the opposite of where it comes from.
fn wind_ned(w: Wind) -> Vector3<f64> {
    let (sin_from, cos_from) = w.from_deg.to_radians().sin_cos();
    Vector3::new(-w.speed_m_s * cos_from, -w.speed_m_s * sin_from, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenario_json_round_trips_with_defaults() {
        let s: Scenario = serde_json::from_str(r#"{"aim": {"qe_deg": 20.0}, "earth": "flat_non_rotating"}"#).unwrap();
        assert_eq!(s.aim, Aim::QeDeg(20.0));
        assert_eq!(s.latitude_deg, 45.0);
        let back: Scenario = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn rejects_unknown_fields_and_bad_values() {
        assert!(serde_json::from_str::<Scenario>(r#"{"latitude": 3}"#).is_err());
        let s = Scenario { aim: Aim::QeDeg(95.0), ..Default::default() };
        assert_eq!(s.validate().unwrap_err().field, "aim.qe_deg");
        let s = Scenario { wind: Wind { speed_m_s: f64::NAN, from_deg: 0.0 }, ..Default::default() };
        assert_eq!(s.validate().unwrap_err().field, "wind.speed_m_s");
    }

    #[test]
    fn a_west_wind_blows_east() {
        let env = Environment::new(&Scenario { wind: Wind { speed_m_s: 5.0, from_deg: 270.0 }, ..Default::default() }).unwrap();
        assert!((env.wind_ned_m_s - Vector3::new(0.0, 5.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn an_elevation_below_the_lowest_laid_is_refused() {
        for q in [5e-324, 1e-6, 0.49, 0.0, -1.0, 85.01] {
            let s = Scenario { aim: Aim::QeDeg(q), ..Default::default() };
            let e = s.validate().unwrap_err();
            assert_eq!(e.field, "aim.qe_deg", "{q}");
            assert!(e.rule.contains("at least 0.5"), "{}", e.rule);
        }
        for q in [MIN_QE_DEG, 20.0, MAX_QE_DEG] {
            Scenario { aim: Aim::QeDeg(q), ..Default::default() }.validate().unwrap();
        }
    }

    #[test]
    fn the_site_and_wind_limits_are_refused_just_beyond() {
        let field = |s: Scenario| s.validate().unwrap_err().field;
        assert_eq!(field(Scenario { latitude_deg: 89.5, ..Default::default() }), "latitude_deg");
        assert_eq!(field(Scenario { site_altitude_m: 5000.5, ..Default::default() }), "site_altitude_m");
        assert_eq!(field(Scenario { site_altitude_m: -501.0, ..Default::default() }), "site_altitude_m");
        assert_eq!(field(Scenario { wind: Wind { speed_m_s: 60.5, from_deg: 0.0 }, ..Default::default() }), "wind.speed_m_s");
        assert_eq!(field(Scenario { aim: Aim::RangeM(0.0), ..Default::default() }), "aim.range_m");
    }
}
