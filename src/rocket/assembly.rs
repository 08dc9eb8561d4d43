//! An imperfect rocket: the design's parts moved by the four manufacturing errors, and its mass
//! properties through the burn (paper §2.2–2.4, §4.2, eq. (16)–(17)).

use nalgebra::{Matrix3, Vector3};

use super::Rocket;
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
    /// Where the thrust acts, m from the nose tip.
    pub nozzle_point_m: Vector3<f64>,
    /// The warhead's outer axis in G-CS (x_G turned by δ_HC).
    pub warhead_axis: Vector3<f64>,
    /// Unit direction of the warhead's extra normal force N_H, eq. (22): normal to the warhead axis,
    /// in the disturbance plane, towards the tilt.
    pub warhead_force_direction: Vector3<f64>,
    /// Where N_H acts: the station x_Hn on the turned warhead axis, m from the nose tip.
    pub warhead_force_point_m: Vector3<f64>,
    /// δ_HC, rad.
    pub warhead_chamber_delta_rad: f64,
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
    /// Assembles the parts of `rocket` with the errors of `imp` (paper §2.3): the warhead group turns
    /// about the joint by δ_HC; the explosive turns first inside the warhead by δ_H about the same
    /// point; the grain turns about its pivot by δ_P; the nozzle axis tilts by δ_N.
    pub fn new(rocket: &Rocket, imp: &Imperfections) -> Self {
        let d = &rocket.design;
        let joint = station(d.warhead_joint_station_m);
        let r_hc = imp.warhead_chamber.rotation();
        let r_h = imp.warhead.rotation();
        let g = &rocket.groups;
        let warhead = g.warhead.rotated_about(&joint, &r_hc);
        let explosive = g.explosive.rotated_about(&joint, &(r_hc * r_h));
        let platform = MassProperties::combine([&g.body, &warhead, &explosive]);
        let propellant = g.propellant.rotated_about(&station(d.propellant_pivot_station_m), &imp.propellant.rotation());

        let warhead_axis = imp.warhead_chamber.axis();
        let (s, c) = imp.warhead_chamber.delta_rad.sin_cos();
        let warhead_force_direction = imp.warhead_chamber.direction() * c - Vector3::x() * s;
        let warhead_force_point_m = joint + r_hc * (station(d.aerodynamics.warhead_force_station_m) - joint);

        let origin = Vector3::zeros();
        let mut rocket = Self {
            platform,
            propellant,
            burn_time_s: d.motor.burn_time_s,
            thrust_axis: imp.nozzle.axis(),
            nozzle_point_m: station(d.motor.nozzle_station_m),
            warhead_axis,
            warhead_force_direction,
            warhead_force_point_m,
            warhead_chamber_delta_rad: imp.warhead_chamber.delta_rad,
            moment_reference_m: station(d.aerodynamics.moment_reference_station_m),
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
        if t_s >= self.burn_time_s {
            return self.burnout;
        }
        let rate = -self.propellant.mass_kg / self.burn_time_s;
        self.mass_state_at_fraction(self.propellant_fraction(t_s), if t_s >= 0.0 { rate } else { 0.0 })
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
