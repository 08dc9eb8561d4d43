//! The rocket design as a JSON document (serde), and its validation.
//!
//! A design lists the parts as parametric solids placed along the body axis, each with a role that
//! says which manufacturing error moves it (paper §2): the warhead group (`warhead`, `explosive`)
//! turns about the warhead–chamber joint, the `explosive` also turns inside the warhead, the single
//! `propellant` grain tilts in the chamber, and `body` parts (chamber, fins) and the `nozzle` stay
//! put. Stations are distances aft of the nose tip, in metres. Validation runs once, where a design
//! enters; every message names the field and the rule.

use super::characteristic::Characteristic;
use super::solid::Solid;
use crate::error::{ValidationError, invalid as fail};
use serde::{Deserialize, Serialize};

/// Which manufacturing error moves a part (paper §2.2–2.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PartRole {
    /// Fuze and warhead case: turn about the warhead–chamber joint by δ_HC.
    Warhead,
    /// The explosive fill: turns with the warhead by δ_HC and inside it by δ_H.
    Explosive,
    /// Chamber, fins and the rest of the platform: the reference (G-CS) geometry.
    Body,
    /// The nozzle: a platform part like `body`, the one the thrust leaves through (at
    /// `motor.nozzle_station_m`). Its offset off the axis is a `thrust_offset` characteristic, not
    /// a `part_offset`, which would move its mass only.
    Nozzle,
    /// The propellant grain: tilts in the chamber by δ_P; burns away during the motor's burn.
    Propellant,
}

/// One part: a solid at a station, with either its mass or its material density.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Part {
    pub name: String,
    pub role: PartRole,
    /// Station of the part's front face, m aft of the nose tip.
    pub station_m: f64,
    pub solid: Solid,
    /// Mass, kg. Give this or `density_kg_m3`, not both.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// Material density, kg/m³. Give this or `mass_kg`, not both.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density_kg_m3: Option<f64>,
}

/// The rocket motor: a neutral grain whose mass falls linearly with time (paper §4.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motor {
    /// Burn time t_a, s.
    pub burn_time_s: f64,
    /// Effective specific impulse, m/s (total impulse = this × propellant mass). Calibrated for the
    /// reference rocket, see [`super::calibration`].
    pub specific_impulse_m_s: f64,
    /// Station of the nozzle centre, the thrust's point of application, m aft of the nose.
    pub nozzle_station_m: f64,
    /// Radius of the nozzle exit, m (roll jet damping).
    pub nozzle_exit_radius_m: f64,
    /// Shape of the thrust curve; it is rescaled to the total impulse.
    pub thrust_profile: ThrustProfile,
}

/// Relative thrust against the fraction of burn time, linearly interpolated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrustProfile {
    /// From 0 to 1, strictly increasing.
    pub time_fraction: Vec<f64>,
    /// ≥ 0 at each point; only the shape matters.
    pub relative_thrust: Vec<f64>,
}

/// A coefficient table against Mach number, linearly interpolated and held constant outside.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DragLaw {
    pub name: String,
    pub mach: Vec<f64>,
    pub cx: Vec<f64>,
}

/// Aerodynamic coefficients (reference area πd²/4, reference length d), as in paper eq. (18)–(24).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Aerodynamics {
    /// The drag law (an etalon such as the 1943 or 1958 law) as a table.
    pub drag_law: DragLaw,
    /// Form factor i: Cx0(M) = i · cx_law(M). Calibrated for the reference rocket.
    pub drag_form_factor: f64,
    /// The Mach grid of every coefficient column below.
    pub mach: Vec<f64>,
    /// Normal-force slope C_Nα = C_zα, per rad (> 0); also the induced-drag C_xσ², as in the paper.
    pub cn_alpha_per_rad: Vec<f64>,
    /// Pitch-moment slope C_mα about `moment_reference_station_m`, per rad (< 0 when stable).
    pub cm_alpha_per_rad: Vec<f64>,
    /// Pitch damping C_mq, per unit q·d/(2V).
    pub cmq: Vec<f64>,
    /// C_mα̇, per unit α̇·d/(2V).
    pub cm_alpha_dot: Vec<f64>,
    /// Roll damping C_lp, per unit p·d/(2V).
    pub clp: Vec<f64>,
    /// Roll moment per radian of fin cant, C_lδ: C_l0 = C_lδ · fin cant.
    pub cl_delta_per_rad: Vec<f64>,
    /// Normal force of the misaligned warhead per radian of δ_HC, C_Nδ (paper eq. (22)).
    pub cn_delta_warhead_per_rad: Vec<f64>,
    /// Reference point RP of C_mα, m aft of the nose (paper eq. (19)).
    pub moment_reference_station_m: f64,
    /// Point of application x_Hn of the warhead normal force, m aft of the nose (paper eq. (23)).
    pub warhead_force_station_m: f64,
    /// Fin cant, degrees; sets the roll-driving moment. Calibrated against Case 6 (issue 3).
    pub fin_cant_deg: f64,
}

/// The launcher tube.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Launcher {
    /// Distance the rocket travels in the tube before free flight, m.
    pub tube_travel_m: f64,
    /// Lead of the helical groove, m of travel per turn (negative: left-handed). Spin in the tube is
    /// 2π·v/lead. Calibrated against Case 6 (issue 3).
    pub groove_lead_m: f64,
}

/// A complete rocket design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RocketDesign {
    pub name: String,
    pub length_m: f64,
    /// Reference diameter d, m; reference area S = πd²/4.
    pub reference_diameter_m: f64,
    /// Designs written before characteristics were data: the station of the warhead–chamber joint,
    /// the pivot of δ_HC and δ_H, m aft of the nose. Only read when `characteristics` is empty.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warhead_joint_station_m: Option<f64>,
    /// Likewise: the station about which the propellant grain tilts by δ_P (the support that
    /// locates the askew grain; the reference design's is its front face, docs/propellant-error.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub propellant_pivot_station_m: Option<f64>,
    pub parts: Vec<Part>,
    /// The controlled characteristics, each with its specification limits (see
    /// [`super::characteristic`]). A design that lists none gets the paper's four, placed by the
    /// two legacy stations above.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub characteristics: Vec<Characteristic>,
    pub motor: Motor,
    pub aerodynamics: Aerodynamics,
    pub launcher: Launcher,
}

fn check_positive(field: &str, v: f64) -> Result<(), ValidationError> {
    if v.is_finite() && v > 0.0 { Ok(()) } else { fail(field, format!("must be a finite number > 0 (got {})", crate::error::Shown(v))) }
}

fn check_station(field: &str, v: f64, length_m: f64) -> Result<(), ValidationError> {
    if v.is_finite() && (0.0..=length_m).contains(&v) {
        Ok(())
    } else {
        fail(field, format!("must lie on the body, between 0 and length_m = {length_m} (got {})", crate::error::Shown(v)))
    }
}

fn check_grid(field: &str, xs: &[f64]) -> Result<(), ValidationError> {
    if xs.len() < 2 {
        return fail(field, "needs at least 2 points");
    }
    if let Some(i) = xs.iter().position(|x| !x.is_finite()) {
        return fail(format!("{field}[{i}]"), "must be finite");
    }
    if let Some(i) = xs.windows(2).position(|w| w[1] <= w[0]) {
        return fail(format!("{field}[{}]", i + 1), "must be strictly greater than the point before (the table must be sorted)");
    }
    Ok(())
}

fn check_column(field: &str, ys: &[f64], n: usize) -> Result<(), ValidationError> {
    if ys.len() != n {
        return fail(field, format!("must have one value per Mach point ({n}), got {}", ys.len()));
    }
    if let Some(i) = ys.iter().position(|y| !y.is_finite()) {
        return fail(format!("{field}[{i}]"), "must be finite");
    }
    Ok(())
}

impl RocketDesign {
    /// Checks every field once; the error names the first field that breaks a rule. The
    /// characteristics are checked against the design when a [`super::Rocket`] is made of it.
    pub fn validate(&self) -> Result<(), ValidationError> {
        check_positive("length_m", self.length_m)?;
        check_positive("reference_diameter_m", self.reference_diameter_m)?;
        if self.characteristics.is_empty() {
            match (self.warhead_joint_station_m, self.propellant_pivot_station_m) {
                (Some(joint), Some(pivot)) => {
                    check_station("warhead_joint_station_m", joint, self.length_m)?;
                    check_station("propellant_pivot_station_m", pivot, self.length_m)?;
                }
                _ => {
                    return fail(
                        "characteristics",
                        "list the product's characteristics (or, as older designs did, give warhead_joint_station_m and propellant_pivot_station_m for the paper's four)",
                    );
                }
            }
        }
        self.validate_parts()?;
        self.validate_motor()?;
        self.validate_aerodynamics()?;
        check_positive("launcher.tube_travel_m", self.launcher.tube_travel_m)?;
        let lead = self.launcher.groove_lead_m;
        if !lead.is_finite() || lead == 0.0 {
            return fail(
                "launcher.groove_lead_m",
                format!("must be a finite, non-zero length per turn (got {})", crate::error::Shown(lead)),
            );
        }
        Ok(())
    }

    fn validate_parts(&self) -> Result<(), ValidationError> {
        if self.parts.is_empty() {
            return fail("parts", "must list at least one part");
        }
        let count = |role| self.parts.iter().filter(|p| p.role == role).count();
        if count(PartRole::Propellant) != 1 {
            return fail(
                "parts",
                format!("must contain exactly one part with role \"propellant\" (found {})", count(PartRole::Propellant)),
            );
        }
        for (i, part) in self.parts.iter().enumerate() {
            let at = |f: &str| format!("parts[{i}].{f}");
            if part.name.trim().is_empty() {
                return fail(at("name"), "must not be empty");
            }
            part.solid.validate().or_else(|rule| fail(at("solid"), rule))?;
            check_station(&at("station_m"), part.station_m, self.length_m)?;
            let aft_m = part.station_m + part.solid.length_m();
            if aft_m > self.length_m * (1.0 + 1e-9) {
                return fail(at("solid"), format!("ends at {aft_m} m, past the rocket's length_m = {}", self.length_m));
            }
            if let (true, Some(joint)) = (self.characteristics.is_empty(), self.warhead_joint_station_m)
                && matches!(part.role, PartRole::Warhead | PartRole::Explosive)
                && aft_m > joint * (1.0 + 1e-9)
            {
                return fail(
                    at("role"),
                    format!("a warhead or explosive part must lie forward of warhead_joint_station_m = {joint} (it ends at {aft_m} m)"),
                );
            }
            match (part.mass_kg, part.density_kg_m3) {
                (Some(m), None) => check_positive(&at("mass_kg"), m)?,
                (None, Some(rho)) => check_positive(&at("density_kg_m3"), rho)?,
                _ => {
                    return fail(at("mass_kg"), "give exactly one of mass_kg and density_kg_m3");
                }
            }
        }
        Ok(())
    }

    fn validate_motor(&self) -> Result<(), ValidationError> {
        let m = &self.motor;
        check_positive("motor.burn_time_s", m.burn_time_s)?;
        check_positive("motor.specific_impulse_m_s", m.specific_impulse_m_s)?;
        check_station("motor.nozzle_station_m", m.nozzle_station_m, self.length_m)?;
        if !(m.nozzle_exit_radius_m.is_finite() && m.nozzle_exit_radius_m >= 0.0) {
            return fail("motor.nozzle_exit_radius_m", "must be a finite number >= 0");
        }
        let p = &m.thrust_profile;
        check_grid("motor.thrust_profile.time_fraction", &p.time_fraction)?;
        if p.time_fraction[0] != 0.0 || *p.time_fraction.last().unwrap_or(&0.0) != 1.0 {
            return fail("motor.thrust_profile.time_fraction", "must run from 0 to 1");
        }
        check_column("motor.thrust_profile.relative_thrust", &p.relative_thrust, p.time_fraction.len())?;
        if let Some(i) = p.relative_thrust.iter().position(|&f| f < 0.0) {
            return fail(format!("motor.thrust_profile.relative_thrust[{i}]"), "must be >= 0");
        }
        if p.relative_thrust.iter().all(|&f| f == 0.0) {
            return fail("motor.thrust_profile.relative_thrust", "must not be zero everywhere");
        }
        Ok(())
    }

    fn validate_aerodynamics(&self) -> Result<(), ValidationError> {
        let a = &self.aerodynamics;
        check_grid("aerodynamics.drag_law.mach", &a.drag_law.mach)?;
        check_column("aerodynamics.drag_law.cx", &a.drag_law.cx, a.drag_law.mach.len())?;
        if let Some(i) = a.drag_law.cx.iter().position(|&c| c < 0.0) {
            return fail(format!("aerodynamics.drag_law.cx[{i}]"), "drag must be >= 0");
        }
        check_positive("aerodynamics.drag_form_factor", a.drag_form_factor)?;
        check_grid("aerodynamics.mach", &a.mach)?;
        let n = a.mach.len();
        for (name, col) in [
            ("cn_alpha_per_rad", &a.cn_alpha_per_rad),
            ("cm_alpha_per_rad", &a.cm_alpha_per_rad),
            ("cmq", &a.cmq),
            ("cm_alpha_dot", &a.cm_alpha_dot),
            ("clp", &a.clp),
            ("cl_delta_per_rad", &a.cl_delta_per_rad),
            ("cn_delta_warhead_per_rad", &a.cn_delta_warhead_per_rad),
        ] {
            check_column(&format!("aerodynamics.{name}"), col, n)?;
        }
        if let Some(i) = a.cn_alpha_per_rad.iter().position(|&c| c < 0.0) {
            return fail(format!("aerodynamics.cn_alpha_per_rad[{i}]"), "the normal-force slope must be >= 0");
        }
        check_station("aerodynamics.moment_reference_station_m", a.moment_reference_station_m, self.length_m)?;
        check_station("aerodynamics.warhead_force_station_m", a.warhead_force_station_m, self.length_m)?;
        if !(a.fin_cant_deg.is_finite() && a.fin_cant_deg.abs() < 45.0) {
            return fail("aerodynamics.fin_cant_deg", "must be finite and within ±45°");
        }
        Ok(())
    }
}
