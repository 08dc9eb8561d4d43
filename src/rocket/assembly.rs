//! An imperfect rocket: the design's parts moved, and its thrust, fins and motor changed, by the
//! errors of its characteristics, and its mass properties through the burn (paper §2.2–2.4, §4.2,
//! eq. (16)–(17)).

use nalgebra::{Matrix3, Vector3};

use super::Rocket;
use super::effect::Effect;
use super::imperfection::Imperfections;
use super::inertia::MassProperties;

/// Mass properties at one instant, with what the flight model needs from them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassState {
    pub mass_kg: f64,
    /// dm/dt, kg/s (≤ 0).
    pub mass_rate_kg_s: f64,
    /// Centre of gravity CR, m from the nose tip, G-CS axes.
    pub cg_m: Vector3<f64>,
    /// Inertia tensor I_R^G about CR, kg·m².
    pub inertia_kg_m2: Matrix3<f64>,
    /// Its inverse, 1/(kg·m²), for Ω = I⁻¹H.
    pub inertia_inv: Matrix3<f64>,
}

/// A rocket as built, with its manufacturing errors applied; plain values, cheap to copy.
#[derive(Debug, Clone, Copy)]
pub struct ImperfectRocket {
    /// Everything but the propellant (paper §2: m_L, ρ_L, I_L), as built.
    pub platform: MassProperties,
    /// The propellant grain at ignition, as installed.
    pub propellant: MassProperties,
    pub burn_time_s: f64,
    /// Unit thrust direction in G-CS, eq. (1).
    pub thrust_axis: Vector3<f64>,
    /// The nozzle exit on the axis, m from the nose tip: where the thrust acts (but for
    /// `thrust_offset_m`) and the gas leaves (the jet damping's arm).
    pub nozzle_point_m: Vector3<f64>,
    /// The thrust line's displacement off the axis, parallel to it, m (G-CS, normal to x_G): the
    /// sum of the `thrust_offset` errors, each e·n(φ). The thrust acts at `nozzle_point_m` plus this,
    /// so eq. (2)'s moment gains this × F_T.
    pub thrust_offset_m: Vector3<f64>,
    /// The warhead's outer axis in G-CS (x_G turned by δ_HC).
    pub warhead_axis: Vector3<f64>,
    /// Unit direction of the warhead's extra normal force N_H, eq. (22): normal to the warhead axis,
    /// in the disturbance plane, towards the tilt (of the tilt that carries the nose).
    pub warhead_force_direction: Vector3<f64>,
    /// Where N_H acts: the station x_Hn on the turned warhead axis, m from the nose tip.
    pub warhead_force_point_m: Vector3<f64>,
    /// δ_HC, rad: the tilt of the group that carries the nose.
    pub warhead_chamber_delta_rad: f64,
    /// The fins' cant off the design's, rad: adds C_lδ·Δcant to C_l0.
    pub extra_fin_cant_rad: f64,
    /// The side force of misaligned fins per unit q·S·C_lδ, N (G-CS, fixed in the body): a fin k at
    /// incidence ε pushes along its normal n_k = x_G × r_k with C_N = C_lδ·d/(n·r_cp)·ε, which makes its
    /// roll moment 1/n of what a cant ε of all n fins makes (the roll moment of cant is C_lδ·cant).
    pub fin_force_per_qs_cl: Vector3<f64>,
    /// Σ p_k × (that force of fin k), about the nose tip, per unit q·S·C_lδ: the moment about the
    /// centre of gravity is this less cg × `fin_force_per_qs_cl`.
    pub fin_moment_nose_per_qs_cl: Vector3<f64>,
    /// The thrust curve's scale: (1 + the impulse characteristics' deviations)(1 + the scenario's).
    pub impulse_factor: f64,
    /// The aerodynamic reference point RP, m from the nose tip.
    pub moment_reference_m: Vector3<f64>,
    // Precomputed about the nose tip, so that the burn needs no per-part work: the propellant's
    // mass, first moment and tensor all scale with m_P(t)/m_P0 (eq. (16)), the platform's are fixed.
    platform_inertia_nose_kg_m2: Matrix3<f64>,
    propellant_inertia_nose_kg_m2: Matrix3<f64>,
    burnout: MassState,
}

fn station(s_m: f64) -> Vector3<f64> {
    Vector3::new(-s_m, 0.0, 0.0)
}

impl ImperfectRocket {
    /// Assembles the parts of `rocket` with the errors of `imp` (paper §2.3): each group of parts is
    /// moved by its tilts (about their pivots) and offsets in the design's order, so an inner tilt
    /// (the explosive's inside the warhead) comes before the outer one (the warhead's on the chamber);
    /// a part's mass deviation scales its density; the thrust axis tilts (eq. (1)) and its line moves
    /// off the axis; the fins' cant and incidence and the motor's impulse change as their
    /// characteristics say. A characteristic with no error leaves everything exactly as the ideal
    /// rocket has it.
    pub fn new(rocket: &Rocket, imp: &Imperfections) -> Self {
        let d = &rocket.design;
        let mut platform_parts = Vec::with_capacity(rocket.groups.len() + 2);
        let mut propellant_parts = Vec::with_capacity(1);
        for g in &rocket.groups {
            let mut props = g.props;
            if let (Some(k), Some(e)) = (g.mass_by, g.mass_by.and_then(|k| imp.error(k))) {
                let x = e.scalar();
                let factor = match rocket.effects[k] {
                    Effect::PartMass { percent: true, .. } => 1.0 + x,
                    _ => 1.0 + x / props.mass_kg,
                };
                props = props.scaled(factor);
            }
            // A fill's bore moves with it (see `super::fill`): the same moves, applied to both.
            let mut bodies = [props, g.bores];
            let n = if g.bores.mass_kg == 0.0 { 1 } else { 2 };
            for &k in &g.moved_by {
                let Some(e) = imp.error(k) else { continue };
                let m = e.vector();
                for body in &mut bodies[..n] {
                    *body = match &rocket.effects[k] {
                        Effect::PartTilt { pivot_station_m, .. } => body.rotated_about(&station(*pivot_station_m), &m.rotation()),
                        Effect::PartOffset { .. } => body.translated(&(m.direction() * m.delta_rad)),
                        _ => *body,
                    };
                }
            }
            let list = if g.burning { &mut propellant_parts } else { &mut platform_parts };
            list.extend_from_slice(&bodies[..n]);
        }
        let platform = MassProperties::combine(&platform_parts);
        let propellant = MassProperties::combine(&propellant_parts);

        let (mut thrust_axis, mut thrust_offset_m) = (Vector3::x(), Vector3::zeros());
        let (mut warhead_axis, mut warhead_force_direction) = (Vector3::x(), Vector3::zeros());
        let mut warhead_force_point_m = station(rocket.aerodynamics.warhead_force_station_m);
        let mut warhead_chamber_delta_rad = 0.0;
        let (mut extra_fin_cant_rad, mut fin_force, mut fin_moment) = (0.0, Vector3::zeros(), Vector3::zeros());
        let mut impulse_factor = 1.0 + imp.impulse_fraction;
        for (k, effect) in rocket.effects.iter().enumerate() {
            let Some(e) = imp.error(k) else { continue };
            match effect {
                Effect::ThrustTilt => thrust_axis = e.vector().axis(),
                Effect::ThrustOffset => {
                    let m = e.vector();
                    thrust_offset_m += m.direction() * m.delta_rad;
                }
                Effect::PartTilt { pivot_station_m, nose_force: true, .. } => {
                    let m = e.vector();
                    let joint = station(*pivot_station_m);
                    let (s, c) = m.delta_rad.sin_cos();
                    warhead_axis = m.axis();
                    warhead_force_direction = m.direction() * c - Vector3::x() * s;
                    warhead_force_point_m = joint + m.rotation() * (station(rocket.aerodynamics.warhead_force_station_m) - joint);
                    warhead_chamber_delta_rad = m.delta_rad;
                }
                Effect::FinCant => extra_fin_cant_rad += e.scalar(),
                Effect::FinTilt { fin } => {
                    if let Some(f) = rocket.fins {
                        let roll = std::f64::consts::TAU * f64::from(*fin) / f64::from(f.count);
                        let (s, c) = roll.sin_cos();
                        let (radial, normal) = (Vector3::new(0.0, c, s), Vector3::new(0.0, -s, c));
                        let r_cp = f.root_radius_m + 0.5 * f.span_m;
                        let force = normal * (d.reference_diameter_m / (f64::from(f.count) * r_cp) * e.scalar());
                        let point = station(f.mid_chord_station_m) + radial * r_cp;
                        fin_force += force;
                        fin_moment += point.cross(&force);
                    }
                }
                Effect::Impulse => impulse_factor *= 1.0 + e.scalar(),
                Effect::PartTilt { .. } | Effect::PartOffset { .. } | Effect::PartMass { .. } => {}
            }
        }

        let origin = Vector3::zeros();
        let mut rocket = Self {
            platform,
            propellant,
            burn_time_s: d.motor.burn_time_s,
            thrust_axis,
            nozzle_point_m: station(d.motor.nozzle_station_m),
            thrust_offset_m,
            warhead_axis,
            warhead_force_direction,
            warhead_force_point_m,
            warhead_chamber_delta_rad,
            extra_fin_cant_rad,
            fin_force_per_qs_cl: fin_force,
            fin_moment_nose_per_qs_cl: fin_moment,
            impulse_factor,
            moment_reference_m: station(rocket.aerodynamics.moment_reference_station_m),
            platform_inertia_nose_kg_m2: platform.inertia_about_kg_m2(&origin),
            propellant_inertia_nose_kg_m2: propellant.inertia_about_kg_m2(&origin),
            burnout: MassState {
                mass_kg: 0.0,
                mass_rate_kg_s: 0.0,
                cg_m: origin,
                inertia_kg_m2: Matrix3::zeros(),
                inertia_inv: Matrix3::zeros(),
            },
        };
        rocket.burnout = rocket.mass_state_at_fraction(0.0, 0.0);
        rocket
    }

    /// Fraction of the propellant left at time `t_s` after ignition: 1 − t/t_a, clamped (§4.2).
    pub fn propellant_fraction(&self, t_s: f64) -> f64 {
        (1.0 - t_s / self.burn_time_s).clamp(0.0, 1.0)
    }

    /// Mass at time `t_s`, kg.
    pub fn mass_kg(&self, t_s: f64) -> f64 {
        self.platform.mass_kg + self.propellant_fraction(t_s) * self.propellant.mass_kg
    }

    /// Mass, centre of gravity and tensor about it at time `t_s` (paper eq. (16)–(17)).
    ///
    /// Eq. (17) is applied about the fixed nose tip and then moved to CR once:
    /// `I_R = I_L,O + f·I_P,O − m (|ρ_R|² E − ρ_R ρ_Rᵀ)`, with `f = m_P(t)/m_P0`; this equals the
    /// paper's sum of each part's tensor moved to CR and costs one 3×3 update per call.
    pub fn mass_state(&self, t_s: f64) -> MassState {
        *self.mass_state_in(t_s, &mut None)
    }

    /// [`Self::mass_state`] without a copy after the burn: the burnout state itself, or the state
    /// at `t_s` written into `during_burn`. The flight's right-hand side reads it at every
    /// evaluation, most of them after the burn, where copying the 23 numbers cost more than
    /// reading the few it needs.
    #[inline]
    pub fn mass_state_in<'a>(&'a self, t_s: f64, during_burn: &'a mut Option<MassState>) -> &'a MassState {
        if t_s >= self.burn_time_s {
            return &self.burnout;
        }
        let rate = -self.propellant.mass_kg / self.burn_time_s;
        during_burn.insert(self.mass_state_at_fraction(self.propellant_fraction(t_s), if t_s >= 0.0 { rate } else { 0.0 }))
    }

    fn mass_state_at_fraction(&self, f: f64, mass_rate_kg_s: f64) -> MassState {
        let mass_kg = self.platform.mass_kg + f * self.propellant.mass_kg;
        let cg_m = (self.platform.cg_m * self.platform.mass_kg + self.propellant.cg_m * (f * self.propellant.mass_kg)) / mass_kg;
        let about_nose = self.platform_inertia_nose_kg_m2 + self.propellant_inertia_nose_kg_m2 * f;
        let inertia_kg_m2 = about_nose - super::inertia::parallel_axis_kg_m2(mass_kg, &cg_m);
        // A physical inertia tensor is positive definite, so the inverse exists.
        let inertia_inv = inertia_kg_m2.try_inverse().unwrap_or_else(Matrix3::zeros);
        MassState { mass_kg, mass_rate_kg_s, cg_m, inertia_kg_m2, inertia_inv }
    }
}
