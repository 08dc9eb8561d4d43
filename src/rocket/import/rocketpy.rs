//! A rocket described as RocketPy describes one, as JSON with the names of RocketPy's own
//! constructor arguments (`Rocket(...)`, `add_nose`, `add_trapezoidal_fins`, `add_tail`,
//! `SolidMotor(...)`, `add_motor(position=…)`), turned into a tolplan design whose aerodynamics come
//! from its geometry.
//!
//! Why this form rather than an OpenRocket `.ork`: a `.ork` is a zipped XML tree of dozens of
//! component kinds (inner tubes, centering rings, mass components, shock cords, …) whose masses an
//! importer would have to sum and place, and whose flight settings live elsewhere; RocketPy's
//! description is already what a flight model needs — the dry rocket's mass, centre of gravity and
//! inertia, the motor's grains and dry mass, and the aerodynamic surfaces — and is what an engineer
//! who scripts RocketPy already writes.
//!
//! **Mapped**: the rocket's `radius`, `mass`, `inertia` (I₁₁ = I₂₂ about its centre of gravity, I₃₃),
//! `center_of_mass_without_motor` and `coordinate_system_orientation`; `power_off_drag` (a
//! coefficient, or `[[mach, cd], …]`) as the drag law with form factor 1; the nose (`length`, `kind`,
//! `position`), trapezoidal fin sets (`n`, `root_chord`, `tip_chord`, `span`, `position`,
//! `cant_angle`, `sweep_length`) and tails (`top_radius`, `bottom_radius`, `length`, `position`); a
//! solid motor's thrust curve (`thrust_source` as points), `burn_time`, `dry_mass`, `dry_inertia`,
//! `center_of_dry_mass_position`, `nozzle_radius`, `nozzle_position`, its grains (`grain_number`,
//! `grain_density`, `grain_outer_radius`, `grain_initial_inner_radius`, `grain_initial_height`,
//! `grain_separation`, `grains_center_of_mass_position`) and its orientation, at `motor_position`.
//!
//! **How the masses become parts**: the dry rocket is two solid cylinders of the body's radius
//! placed about its centre of gravity at ±a, with a chosen so that the pair has the given mass,
//! centre and pitch inertia exactly (the roll inertia is then the pair's, m·r²/2, which the summary
//! reports beside the given I₃₃). The motor's dry mass is two such cylinders likewise, and the grains
//! one hollow cylinder spanning the stack, with the grains' mass. A RocketPy rocket has no warhead,
//! so the design gets two characteristics to start from: the nozzle's thrust tilt (±2 mrad, the
//! paper's low quality) and the grain's tilt about its front face (±0.33°); edit them.
//!
//! **Not mapped, refused by name**: parachutes, rail buttons (tolplan launches from a tube),
//! air brakes, elliptical and free-form fins, power-series noses, a `thrust_source` given as a file
//! name (import it with `tolplan import-motor` instead), and liquid or hybrid motors.

use serde::Deserialize;

use super::thrust_import::{Point, ThrustImport};
use crate::error::{Shown, ValidationError, invalid as fail};
use crate::rocket::aero_geometry::{AeroGeometry, FinSet, Nose, NoseShape, Transition};
use crate::rocket::characteristic::{Characteristic, Kind, Unit};
use crate::rocket::coefficient_tables::DragLaw;
use crate::rocket::design::{AerodynamicsSpec, GeometryAerodynamics, Launcher, Motor, Part, PartRole, RocketDesign};
use crate::rocket::solid::Solid;

/// The Mach grid of an imported design's estimate.
pub const IMPORT_MACH: [f64; 10] = [0.0, 0.3, 0.5, 0.8, 0.9, 1.0, 1.1, 1.2, 1.5, 2.0];

/// The description, as JSON.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RocketPyRocket {
    /// The design's name.
    #[serde(default)]
    pub name: Option<String>,
    pub rocket: RocketArgs,
    pub motor: MotorArgs,
    pub motor_position: f64,
    pub nose: NoseArgs,
    #[serde(default)]
    pub fins: Vec<FinArgs>,
    #[serde(default)]
    pub tails: Vec<TailArgs>,
    /// Tube travel of tolplan's launcher, m (RocketPy's rail length); default 3.
    #[serde(default)]
    pub rail_length: Option<f64>,
    // Parts tolplan cannot map: read so that the refusal can name them.
    #[serde(default)]
    pub parachutes: Vec<serde_json::Value>,
    #[serde(default)]
    pub rail_buttons: Option<serde_json::Value>,
    #[serde(default)]
    pub air_brakes: Vec<serde_json::Value>,
    #[serde(default)]
    pub elliptical_fins: Vec<serde_json::Value>,
    #[serde(default)]
    pub free_form_fins: Vec<serde_json::Value>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RocketArgs {
    pub radius: f64,
    pub mass: f64,
    /// (I₁₁, I₂₂, I₃₃) about the dry rocket's centre of gravity.
    pub inertia: [f64; 3],
    pub center_of_mass_without_motor: f64,
    pub coordinate_system_orientation: String,
    pub power_off_drag: Drag,
    #[serde(default)]
    pub power_on_drag: Option<Drag>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum Drag {
    Constant(f64),
    Curve(Vec<[f64; 2]>),
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorArgs {
    /// `solid` (the only kind mapped).
    #[serde(default = "solid")]
    pub kind: String,
    pub thrust_source: serde_json::Value,
    #[serde(default)]
    pub burn_time: Option<f64>,
    pub dry_mass: f64,
    pub dry_inertia: [f64; 3],
    pub center_of_dry_mass_position: f64,
    pub nozzle_radius: f64,
    pub nozzle_position: f64,
    pub grain_number: u32,
    pub grain_density: f64,
    pub grain_outer_radius: f64,
    pub grain_initial_inner_radius: f64,
    pub grain_initial_height: f64,
    #[serde(default)]
    pub grain_separation: f64,
    pub grains_center_of_mass_position: f64,
    pub coordinate_system_orientation: String,
    #[serde(default)]
    pub throat_radius: Option<f64>,
}

fn solid() -> String {
    "solid".into()
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoseArgs {
    pub length: f64,
    pub kind: String,
    pub position: f64,
    #[serde(default)]
    pub name: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FinArgs {
    pub n: u32,
    pub root_chord: f64,
    pub tip_chord: f64,
    pub span: f64,
    pub position: f64,
    #[serde(default)]
    pub cant_angle: f64,
    #[serde(default)]
    pub sweep_length: Option<f64>,
    #[serde(default)]
    pub name: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TailArgs {
    pub top_radius: f64,
    pub bottom_radius: f64,
    pub length: f64,
    pub position: f64,
    #[serde(default)]
    pub name: Option<String>,
}

/// What the import made, beside the design: what was matched exactly and what was not.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RocketPyImport {
    pub design: RocketDesign,
    /// The given dry rocket's I₃₃ and the one its two cylinders have, kg·m².
    pub roll_inertia_given_kg_m2: f64,
    pub roll_inertia_modelled_kg_m2: f64,
    pub thrust: ThrustImport,
    /// Fields read but not used by tolplan's model (`power_on_drag`, `throat_radius`).
    pub ignored: Vec<String>,
}

/// Stations from RocketPy coordinates: the rocket's axis runs nose-to-tail or tail-to-nose, and a
/// motor's nozzle-to-chamber or chamber-to-nozzle.
struct Frames {
    nose_z: f64,
    rocket_sign: f64,
    motor_z: f64,
    motor_sign: f64,
}

impl Frames {
    fn station(&self, z: f64) -> f64 {
        self.rocket_sign * (z - self.nose_z)
    }

    /// A motor coordinate's station.
    fn motor_station(&self, p: f64) -> f64 {
        self.station(self.motor_z) + self.motor_sign * p
    }
}

fn orientation(field: &str, value: &str, forward: &str, backward: &str) -> Result<f64, ValidationError> {
    match value {
        v if v == forward => Ok(1.0),
        v if v == backward => Ok(-1.0),
        _ => fail(field, format!("must be \"{forward}\" or \"{backward}\" (got {value:?})")),
    }
}

fn positive(field: &str, v: f64) -> Result<f64, ValidationError> {
    if v.is_finite() && v > 0.0 { Ok(v) } else { fail(field, format!("must be a finite number > 0 (got {})", Shown(v))) }
}

fn shape(kind: &str) -> Result<NoseShape, ValidationError> {
    match kind.replace(' ', "").to_lowercase().as_str() {
        "conical" => Ok(NoseShape::Conical),
        "ogive" | "tangent" | "tangentogive" => Ok(NoseShape::Ogive),
        "vonkarman" => Ok(NoseShape::VonKarman),
        "lvhaack" => Ok(NoseShape::LvHaack),
        "parabolic" => Ok(NoseShape::Parabolic),
        "elliptical" => Ok(NoseShape::Elliptical),
        _ => fail(
            "nose.kind",
            format!("{kind:?} cannot be mapped: tolplan's noses are conical, ogive, von karman, lvhaack, parabolic and elliptical"),
        ),
    }
}

/// A body as RocketPy gives it: its mass, centre of gravity (a station) and pitch inertia about it.
struct Lump {
    mass_kg: f64,
    centre_m: f64,
    pitch_inertia_kg_m2: f64,
}

/// Two solid cylinders of radius `r`, length `h`, each of half the lump's mass, at stations c ± a,
/// with the lump's mass, centre and pitch inertia about its centre exactly.
fn mass_pair(name: &str, role: PartRole, lump: Lump, r: f64, h: f64, at: &str) -> Result<[Part; 2], ValidationError> {
    let Lump { mass_kg: m, centre_m: c, pitch_inertia_kg_m2: i_kg_m2 } = lump;
    let own = m * (r * r / 4.0 + h * h / 12.0);
    if i_kg_m2 <= own {
        return fail(
            at,
            format!("the pitch inertia {} kg·m² is less than a {h} m cylinder of the body's radius would have", Shown(i_kg_m2)),
        );
    }
    let a = ((i_kg_m2 - own) / m).sqrt();
    let part = |suffix: &str, centre: f64| Part {
        name: format!("{name}_{suffix}"),
        role,
        station_m: centre - h / 2.0,
        solid: Solid::Cylinder { length_m: h, outer_radius_m: r, inner_radius_m: 0.0 },
        mass_kg: Some(m / 2.0),
        density_kg_m3: None,
    };
    Ok([part("forward", c - a), part("aft", c + a)])
}

impl RocketPyRocket {
    /// The design, or the first field that cannot be mapped. Every unmapped part is named at once.
    pub fn to_design(&self) -> Result<RocketPyImport, ValidationError> {
        let mut unmapped = Vec::new();
        for (i, p) in self.parachutes.iter().enumerate() {
            let name = p.get("name").and_then(|n| n.as_str()).map(|n| format!(" ({n:?})")).unwrap_or_default();
            unmapped.push(format!("parachutes[{i}]{name}: tolplan flies to impact, with no recovery"));
        }
        if self.rail_buttons.is_some() {
            unmapped.push("rail_buttons: tolplan launches from a tube (give rail_length for its travel)".into());
        }
        for (key, list, why) in [
            ("air_brakes", &self.air_brakes, "no control surfaces in the model"),
            ("elliptical_fins", &self.elliptical_fins, "only trapezoidal fins are estimated"),
            ("free_form_fins", &self.free_form_fins, "only trapezoidal fins are estimated"),
        ] {
            for i in 0..list.len() {
                unmapped.push(format!("{key}[{i}]: {why}"));
            }
        }
        if self.motor.kind != "solid" {
            unmapped.push(format!("motor.kind {:?}: only solid motors are mapped", self.motor.kind));
        }
        if let Some(first) = unmapped.first() {
            let field = first.split(':').next().unwrap_or("").split(' ').next().unwrap_or("").to_string();
            return fail(field, format!("cannot be mapped into a tolplan design: {}", unmapped.join("; ")));
        }
        let r = &self.rocket;
        let radius = positive("rocket.radius", r.radius)?;
        let mass = positive("rocket.mass", r.mass)?;
        let frames = Frames {
            nose_z: self.nose.position,
            rocket_sign: orientation(
                "rocket.coordinate_system_orientation",
                &r.coordinate_system_orientation,
                "nose_to_tail",
                "tail_to_nose",
            )?,
            motor_z: self.motor_position,
            motor_sign: -orientation(
                "motor.coordinate_system_orientation",
                &self.motor.coordinate_system_orientation,
                "nozzle_to_combustion_chamber",
                "combustion_chamber_to_nozzle",
            )?,
        };
        let m = &self.motor;
        let thrust = self.thrust()?;
        let nozzle_station_m = frames.motor_station(m.nozzle_position);
        let fins: Vec<FinSet> = self
            .fins
            .iter()
            .map(|f| FinSet {
                count: f.n,
                station_m: frames.station(f.position),
                root_chord_m: f.root_chord,
                tip_chord_m: f.tip_chord,
                span_m: f.span,
                sweep_length_m: f.sweep_length.unwrap_or(0.0),
                thickness_m: (f.root_chord / 20.0).min(0.005),
                cant_deg: f.cant_angle,
            })
            .collect();
        let transitions: Vec<Transition> = self
            .tails
            .iter()
            .map(|t| Transition {
                station_m: frames.station(t.position),
                length_m: t.length,
                front_radius_m: t.top_radius,
                aft_radius_m: t.bottom_radius,
            })
            .collect();
        let ends = fins
            .iter()
            .map(|f| f.station_m + f.root_chord_m.max(f.sweep_length_m + f.tip_chord_m))
            .chain(transitions.iter().map(|t| t.station_m + t.length_m))
            .chain([nozzle_station_m, self.nose.length]);
        let length_m = ends.fold(0.0, f64::max);

        // The grains: one hollow cylinder spanning the stack, centred on the grains' centre.
        let n = m.grain_number.max(1) as f64;
        let stack_m = n * positive("motor.grain_initial_height", m.grain_initial_height)? + (n - 1.0) * m.grain_separation;
        let grain_mass = n
            * positive("motor.grain_density", m.grain_density)?
            * std::f64::consts::PI
            * (m.grain_outer_radius.powi(2) - m.grain_initial_inner_radius.powi(2))
            * m.grain_initial_height;
        let grain_centre = frames.motor_station(m.grains_center_of_mass_position);
        let grain = Part {
            name: "propellant_grains".into(),
            role: PartRole::Propellant,
            station_m: grain_centre - stack_m / 2.0,
            solid: Solid::Cylinder {
                length_m: stack_m,
                outer_radius_m: m.grain_outer_radius,
                inner_radius_m: m.grain_initial_inner_radius,
            },
            mass_kg: Some(positive("motor grains' mass", grain_mass)?),
            density_kg_m3: None,
        };
        let lump = 0.02 * length_m;
        let dry = Lump { mass_kg: mass, centre_m: frames.station(r.center_of_mass_without_motor), pitch_inertia_kg_m2: r.inertia[0] };
        let dry = mass_pair("airframe", PartRole::Body, dry, radius, lump, "rocket.inertia")?;
        let motor_dry = Lump {
            mass_kg: positive("motor.dry_mass", m.dry_mass)?,
            centre_m: frames.motor_station(m.center_of_dry_mass_position),
            pitch_inertia_kg_m2: m.dry_inertia[0],
        };
        let motor_dry = mass_pair("motor_dry", PartRole::Body, motor_dry, m.grain_outer_radius, lump, "motor.dry_inertia")?;
        let mut parts: Vec<Part> = dry.into_iter().chain(motor_dry).collect();
        parts.push(grain);
        let drag_law = match &r.power_off_drag {
            Drag::Constant(cd) => DragLaw { name: "RocketPy power_off_drag (constant)".into(), mach: vec![0.0, 1.0], cx: vec![*cd, *cd] },
            Drag::Curve(points) => DragLaw {
                name: "RocketPy power_off_drag".into(),
                mach: points.iter().map(|p| p[0]).collect(),
                cx: points.iter().map(|p| p[1]).collect(),
            },
        };
        let characteristics = vec![
            Characteristic {
                name: "nozzle".into(),
                label: "Nozzle: thrust axis".into(),
                kind: Kind::ThrustTilt,
                parts: Vec::new(),
                part: None,
                pivot_station_m: None,
                nose_force: false,
                fin: None,
                unit: Unit::Deg,
                lsl: -0.1146,
                usl: 0.1146,
                nominal: None,
            },
            Characteristic {
                name: "propellant".into(),
                label: "Propellant grains in the motor".into(),
                kind: Kind::PartTilt,
                parts: vec!["propellant_grains".into()],
                part: None,
                pivot_station_m: Some(grain_centre - stack_m / 2.0),
                nose_force: false,
                fin: None,
                unit: Unit::Deg,
                lsl: -0.33,
                usl: 0.33,
                nominal: None,
            },
        ];
        let design = RocketDesign {
            name: self.name.clone().unwrap_or_else(|| "RocketPy rocket (imported)".into()),
            length_m,
            reference_diameter_m: 2.0 * radius,
            warhead_joint_station_m: None,
            propellant_pivot_station_m: None,
            parts,
            characteristics,
            motor: Motor {
                burn_time_s: thrust.burn_time_s,
                specific_impulse_m_s: thrust.total_impulse_n_s / grain_mass,
                nozzle_station_m,
                nozzle_exit_radius_m: positive("motor.nozzle_radius", m.nozzle_radius)?,
                thrust_profile: thrust.profile.clone(),
                temperature: None,
            },
            aerodynamics: AerodynamicsSpec::FromGeometry(GeometryAerodynamics {
                from_geometry: AeroGeometry {
                    nose: Nose { shape: shape(&self.nose.kind)?, length_m: self.nose.length, base_radius_m: None },
                    body_radius_m: None,
                    transitions,
                    fins,
                    drag_law: Some(drag_law),
                    drag_form_factor: 1.0,
                    // Up to Mach 2 (held beyond), where rockets described for RocketPy fly: the
                    // default grid's Mach 3.6 would refuse a small-finned rocket for an
                    // instability at a speed it never reaches. Extend `mach` if yours flies faster.
                    mach: Some(IMPORT_MACH.to_vec()),
                },
                overrides: Default::default(),
            }),
            launcher: Launcher {
                tube_travel_m: self.rail_length.unwrap_or(3.0),
                // No groove: a lead so long that the tube gives no spin (the fins' cant spins it).
                groove_lead_m: 1.0e6,
            },
        };
        let half = mass / 2.0;
        let mut ignored = Vec::new();
        if r.power_on_drag.is_some() {
            ignored.push("rocket.power_on_drag (tolplan's drag does not change when the motor burns)".into());
        }
        if m.throat_radius.is_some() {
            ignored.push("motor.throat_radius".into());
        }
        Ok(RocketPyImport {
            design,
            roll_inertia_given_kg_m2: r.inertia[2],
            roll_inertia_modelled_kg_m2: 2.0 * half * radius * radius / 2.0,
            thrust,
            ignored,
        })
    }

    /// The motor's curve: `thrust_source` as `[[t, F], …]` (a file name cannot be read here).
    fn thrust(&self) -> Result<ThrustImport, ValidationError> {
        let Some(rows) = self.motor.thrust_source.as_array() else {
            return fail(
                "motor.thrust_source",
                "give the curve's points as [[time_s, thrust_n], ...]; a file name or a constant cannot be read here (import a .eng with tolplan import-motor)",
            );
        };
        let mut points = Vec::with_capacity(rows.len());
        for (i, row) in rows.iter().enumerate() {
            let pair = row.as_array().filter(|p| p.len() == 2).and_then(|p| Some((p[0].as_f64()?, p[1].as_f64()?)));
            let Some((time_s, thrust_n)) = pair else {
                return fail(format!("motor.thrust_source[{i}]"), "must be a pair of numbers [time_s, thrust_n]");
            };
            points.push(Point { line: i, time_s, thrust_n });
        }
        // The points' errors name a file's line; here the line is the list's index.
        let mut import = ThrustImport::from_points("RocketPy thrust_source".into(), &points, None, false, rows.len()).map_err(|e| {
            let field = match e.field.strip_prefix("line ").map(|rest| rest.split_once(", ").unwrap_or((rest, ""))) {
                Some((i, "")) => format!("motor.thrust_source[{i}]"),
                Some((i, column)) => format!("motor.thrust_source[{i}].{column}"),
                None => e.field.clone(),
            };
            ValidationError::new(field, e.rule)
        })?;
        if let Some(b) = self.motor.burn_time
            && (b - import.burn_time_s).abs() > 1e-9 * b.max(1.0)
        {
            return fail(
                "motor.burn_time",
                format!("is {} s, but the thrust curve ends at {} s: give one or make them agree", Shown(b), Shown(import.burn_time_s)),
            );
        }
        import.name = "RocketPy thrust_source".into();
        Ok(import)
    }
}
