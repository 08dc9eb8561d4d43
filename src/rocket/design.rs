//! The rocket design as a JSON document (serde), and its validation.
//!
//! A design lists the parts as parametric solids placed along the body axis, each with a role that
//! says which manufacturing error moves it (paper §2): the warhead group (`warhead`, `explosive`)
//! turns about the warhead–chamber joint, the `explosive` also turns inside the warhead, the single
//! `propellant` grain tilts in the chamber, and `body` parts (chamber, fins) and the `nozzle` stay
//! put. Stations are distances aft of the nose tip, in metres. Validation runs once, where a design
//! enters; every message names the field and the rule.

use super::aero_geometry::{AeroGeometry, AeroOverrides};
use super::characteristic::Characteristic;
use super::coefficient_tables::{Aerodynamics, check_column, check_drag_law, check_grid};
use super::solid::Solid;
use crate::error::{ValidationError, invalid as fail};
use schemars::JsonSchema;
use serde::{Deserialize, Deserializer, Serialize};

/// Which manufacturing error moves a part (paper §2.2–2.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Part {
    /// The part's name, unique in the design; characteristics name their parts by it.
    pub name: String,
    /// Which manufacturing error moves it.
    pub role: PartRole,
    /// Station of the part's front face, m aft of the nose tip.
    pub station_m: f64,
    /// Its shape and size (`kind`: cylinder, cone, shell or fins).
    pub solid: Solid,
    /// Mass, kg. Give this or `density_kg_m3`, not both.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// Material density, kg/m³. Give this or `mass_kg`, not both.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density_kg_m3: Option<f64>,
}

/// The rocket motor: a neutral grain whose mass falls linearly with time (paper §4.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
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
    /// How the impulse and the burn time change with the propellant's temperature; none when the
    /// design does not say (then a condition at another temperature is refused).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub temperature: Option<MotorTemperature>,
}

/// Linear temperature coefficients of a motor about a reference temperature, within the range it
/// is qualified for: at temperature T the specific impulse is I_sp·(1 + a·(T − T₀)/100) and the
/// burn time t_b·(1 + b·(T − T₀)/100). A hot grain burns faster (b < 0) and gives a little more
/// impulse (a > 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MotorTemperature {
    /// The temperature the motor's `specific_impulse_m_s` and `burn_time_s` are for, °C.
    pub reference_c: f64,
    /// The lowest temperature the motor is qualified for, °C.
    pub min_c: f64,
    /// The highest temperature the motor is qualified for, °C.
    pub max_c: f64,
    /// a: the specific impulse's change, percent per °C.
    pub impulse_percent_per_c: f64,
    /// b: the burn time's change, percent per °C.
    pub burn_time_percent_per_c: f64,
}

/// Largest temperature coefficient accepted, percent per °C.
pub const MAX_TEMPERATURE_COEFFICIENT: f64 = 2.0;

/// Relative thrust against the fraction of burn time, linearly interpolated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ThrustProfile {
    /// From 0 to 1, strictly increasing.
    pub time_fraction: Vec<f64>,
    /// ≥ 0 at each point; only the shape matters.
    pub relative_thrust: Vec<f64>,
}

/// The launcher tube.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Launcher {
    /// Distance the rocket travels in the tube before free flight, m.
    pub tube_travel_m: f64,
    /// Lead of the helical groove, m of travel per turn (negative: left-handed). Spin in the tube is
    /// 2π·v/lead. Calibrated against Case 6 (issue 3).
    pub groove_lead_m: f64,
}

/// A complete rocket design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RocketDesign {
    /// The design's name (for people; a stored design is found by its id).
    pub name: String,
    /// Overall length from the nose tip to the tail, m. Every station lies in [0, length_m].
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
    /// The parts, as solids placed along the body axis; exactly one is the `propellant`.
    pub parts: Vec<Part>,
    /// The controlled characteristics, each with its specification limits (see
    /// [`super::characteristic`]). A design that lists none gets the paper's four, placed by the
    /// two legacy stations above.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub characteristics: Vec<Characteristic>,
    /// The rocket motor.
    pub motor: Motor,
    /// The aerodynamic coefficients: tables against Mach, or `{"from_geometry": {...}}` to estimate
    /// them from the outer shape (Barrowman's method; see [`super::aero_geometry`]).
    pub aerodynamics: AerodynamicsSpec,
    /// The launch tube.
    pub launcher: Launcher,
}

/// Where a design's aerodynamics come from: its own tables, or its outer geometry.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum AerodynamicsSpec {
    /// Estimated from the outer shape, with optional overrides.
    FromGeometry(GeometryAerodynamics),
    /// Tables against Mach, from wind-tunnel, CFD or an aerodynamicist's estimate.
    Tables(Aerodynamics),
}

/// Aerodynamics estimated from the outer shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GeometryAerodynamics {
    /// The nose, transitions and fin sets the coefficients are estimated from.
    pub from_geometry: AeroGeometry,
    /// Coefficients that replace the estimate's (measured ones, say).
    #[serde(default, skip_serializing_if = "is_default")]
    pub overrides: AeroOverrides,
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

impl AerodynamicsSpec {
    /// The tables, when the design gives them.
    pub fn tables(&self) -> Option<&Aerodynamics> {
        match self {
            Self::Tables(t) => Some(t),
            Self::FromGeometry(_) => None,
        }
    }

    /// The drag form factor i (Cx0 = i · cx_law), in either form.
    pub fn drag_form_factor(&self) -> f64 {
        match self {
            Self::Tables(t) => t.drag_form_factor,
            Self::FromGeometry(g) => g.from_geometry.drag_form_factor,
        }
    }

    /// The drag form factor, to set (a calibration fits it), in either form.
    pub fn drag_form_factor_mut(&mut self) -> &mut f64 {
        match self {
            Self::Tables(t) => &mut t.drag_form_factor,
            Self::FromGeometry(g) => &mut g.from_geometry.drag_form_factor,
        }
    }

    /// The tables, to edit, when the design gives them.
    pub fn tables_mut(&mut self) -> Option<&mut Aerodynamics> {
        match self {
            Self::Tables(t) => Some(t),
            Self::FromGeometry(_) => None,
        }
    }
}

/// The two forms are told apart by the key `from_geometry`, so that an error inside either names
/// its own field (an untagged enum would only say that neither form matched). The object is read
/// whole first, refusing a key given twice as every other object does.
impl<'de> Deserialize<'de> for AerodynamicsSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let object = deserializer.deserialize_map(UniqueKeys)?;
        let value = serde_json::Value::Object(object);
        let nested = |e: serde_path_to_error::Error<serde_json::Error>| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            if path == "." { D::Error::custom(inner) } else { D::Error::custom(format!("{path}: {inner}")) }
        };
        if value.get("from_geometry").is_some() {
            serde_path_to_error::deserialize(&value).map(Self::FromGeometry).map_err(nested)
        } else {
            serde_path_to_error::deserialize(&value).map(Self::Tables).map_err(nested)
        }
    }
}

/// Reads a JSON object into a map, refusing a repeated key.
struct UniqueKeys;

impl<'de> serde::de::Visitor<'de> for UniqueKeys {
    type Value = serde_json::Map<String, serde_json::Value>;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("an object: the coefficient tables, or {\"from_geometry\": {...}}")
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut out = serde_json::Map::new();
        while let Some((key, value)) = map.next_entry::<String, serde_json::Value>()? {
            if out.contains_key(&key) {
                return Err(serde::de::Error::custom(format!("\"{key}\" {}", crate::error::GIVEN_TWICE)));
            }
            out.insert(key, value);
        }
        Ok(out)
    }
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

    /// The design with its motor at propellant temperature `t_c`, °C: the impulse and burn time
    /// scaled by its coefficients ([`MotorTemperature`]), named for it; the coefficients are not
    /// carried over (the derived motor is one temperature's). Refused (field `at`) when the design
    /// gives no coefficients or `t_c` lies outside the qualified range.
    pub fn at_propellant_temp(&self, t_c: f64, at: &str) -> Result<RocketDesign, ValidationError> {
        let Some(k) = self.motor.temperature else {
            return fail(at, "the design gives no motor.temperature coefficients of impulse and burn time");
        };
        if !(t_c.is_finite() && k.min_c <= t_c && t_c <= k.max_c) {
            return fail(at, format!("must lie in the motor's qualified range, {} to {} °C (got {t_c})", k.min_c, k.max_c));
        }
        let dt = t_c - k.reference_c;
        let mut d = self.clone();
        d.motor.specific_impulse_m_s *= 1.0 + k.impulse_percent_per_c * dt / 100.0;
        d.motor.burn_time_s *= 1.0 + k.burn_time_percent_per_c * dt / 100.0;
        d.motor.temperature = None;
        d.name = format!("{} (propellant at {t_c} °C)", self.name);
        Ok(d)
    }

    fn validate_motor(&self) -> Result<(), ValidationError> {
        let m = &self.motor;
        if let Some(k) = m.temperature {
            for (field, v) in [("reference_c", k.reference_c), ("min_c", k.min_c), ("max_c", k.max_c)] {
                if !v.is_finite() {
                    return fail(format!("motor.temperature.{field}"), "must be a finite number");
                }
            }
            if !(k.min_c <= k.reference_c && k.reference_c <= k.max_c) {
                return fail("motor.temperature.reference_c", "must lie within min_c and max_c");
            }
            for (field, v) in [("impulse_percent_per_c", k.impulse_percent_per_c), ("burn_time_percent_per_c", k.burn_time_percent_per_c)] {
                if !(v.is_finite() && v.abs() <= MAX_TEMPERATURE_COEFFICIENT) {
                    return fail(
                        format!("motor.temperature.{field}"),
                        format!("must be finite, at most {MAX_TEMPERATURE_COEFFICIENT} %/°C either way"),
                    );
                }
            }
            // At either end of the range the motor must still burn and push: factors above one half.
            let worst = |c: f64| (k.min_c - k.reference_c).abs().max((k.max_c - k.reference_c).abs()) * c.abs() / 100.0;
            if worst(k.impulse_percent_per_c).max(worst(k.burn_time_percent_per_c)) >= 0.5 {
                return fail("motor.temperature", "changes the impulse or the burn time by half or more within the qualified range");
            }
        }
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
        match &self.aerodynamics {
            AerodynamicsSpec::Tables(a) => self.validate_tables(a),
            AerodynamicsSpec::FromGeometry(g) => g.from_geometry.validate("aerodynamics.from_geometry", self.length_m),
        }
    }

    /// Checks coefficient tables: the design's own, or those estimated from its geometry.
    pub(super) fn validate_tables(&self, a: &Aerodynamics) -> Result<(), ValidationError> {
        check_drag_law("aerodynamics.drag_law", &a.drag_law)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    fn qualified() -> RocketDesign {
        let mut d = crate::rocket::reference_design();
        d.motor.temperature = Some(MotorTemperature {
            reference_c: 15.0,
            min_c: -40.0,
            max_c: 50.0,
            impulse_percent_per_c: 0.05,
            burn_time_percent_per_c: -0.3,
        });
        d
    }

    /// The derived motor is the linear law exactly: at +50 °C (35 °C above the reference) the
    /// impulse is up 1.75 % and the burn time down 10.5 %; at the reference it is the design's.
    #[test]
    fn a_motor_at_another_temperature_follows_its_coefficients() {
        let d = qualified();
        let hot = d.at_propellant_temp(50.0, "t").unwrap();
        assert!((hot.motor.specific_impulse_m_s / d.motor.specific_impulse_m_s - 1.0175).abs() < 1e-12);
        assert!((hot.motor.burn_time_s / d.motor.burn_time_s - 0.895).abs() < 1e-12);
        assert_eq!(hot.motor.temperature, None, "a derived motor is one temperature's");
        assert!(hot.validate().is_ok());
        let same = d.at_propellant_temp(15.0, "t").unwrap();
        assert_eq!((same.motor.specific_impulse_m_s, same.motor.burn_time_s), (d.motor.specific_impulse_m_s, d.motor.burn_time_s));
        // The hot motor pushes harder for less time: the same impulse curve, rescaled.
        let (r_hot, r_ref) = (crate::rocket::Rocket::new(hot).unwrap(), crate::rocket::Rocket::new(d.clone()).unwrap());
        assert!(r_hot.design.motor.burn_time_s < r_ref.design.motor.burn_time_s);
    }

    #[test]
    fn temperatures_and_coefficients_out_of_their_rules_are_refused_with_the_field() {
        let e = crate::rocket::reference_design().at_propellant_temp(20.0, "conditions[1].propellant_temp_c").unwrap_err();
        assert_eq!(e.field, "conditions[1].propellant_temp_c");
        assert!(e.rule.contains("no motor.temperature"), "{e:?}");
        let e = qualified().at_propellant_temp(60.0, "x").unwrap_err();
        assert!(e.rule.contains("-40 to 50"), "{e:?}");
        let mut d = qualified();
        d.motor.temperature.as_mut().unwrap().burn_time_percent_per_c = 2.5;
        assert_eq!(d.validate().unwrap_err().field, "motor.temperature.burn_time_percent_per_c");
        let mut d = qualified();
        d.motor.temperature.as_mut().unwrap().reference_c = 80.0;
        assert_eq!(d.validate().unwrap_err().field, "motor.temperature.reference_c");
        let mut d = qualified();
        let k = d.motor.temperature.as_mut().unwrap();
        (k.min_c, k.max_c, k.burn_time_percent_per_c) = (-200.0, 200.0, -1.0);
        assert_eq!(d.validate().unwrap_err().field, "motor.temperature");
    }
}
