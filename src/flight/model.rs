//! The G6DOF flight model (paper §4): the right-hand side of the equations of motion of an
//! imperfect rocket, and of its launch-tube phase. It returns derivatives and knows nothing of
//! integration.
//!
//! State (eq. (12)): `[φ_E, λ, h, u_K, v_K, w_K, H_x, H_y, H_z, φ_G, θ_G, ψ_G]`: position (see
//! [`EarthModel`](super::earth::EarthModel)), kinematic velocity of the centre of gravity against the
//! Earth in G-CS (m/s), angular momentum about the centre of gravity in G-CS (kg·m²/s), and the Euler
//! angles of G-CS against O-CS (rad). The angular velocity is Ω = I⁻¹H; carrying H rather than Ω is
//! what lets the inertia tensor be a full, time-varying matrix.
//!
//! Variable mass. The propellant burns at a constant rate (§4.2) and the rocket's momentum and
//! angular momentum include the unburnt grain. The exhaust carries away angular momentum, which gives
//! the jet-damping moment `−|ṁ| [r_e × (Ω × r_e) + k_e² p x_G]` with r_e from the centre of gravity to
//! the nozzle and k_e² = r_exit²/2 for the roll of the gas in the exit plane (`docs/rocket-data.md` §1:
//! ≈40 % of the aerodynamic pitch damping during the burn). Left out, and small here: the motion of
//! the centre of gravity inside the body during the burn (≈0.1 m/s along the axis) and the Coriolis
//! force of the gas flowing down the chamber.

use nalgebra::{SVector, Vector3};

use super::atmosphere::{AirTable, isa};
use super::frames::EulerTrig;
use super::scenario::Environment;
use super::trig::{KeptSinCos, SinCosNear};
use crate::rocket::{ImperfectRocket, Rocket};

/// Number of state components of the free flight, eq. (12).
pub const STATE_LEN: usize = 12;
pub type FlightState = SVector<f64, STATE_LEN>;
/// Tube phase: `[distance travelled along the tube (m), speed along it (m/s)]`.
pub type TubeState = SVector<f64, 2>;

/// Quantities computed on the way to the derivatives, kept for output.
#[derive(Debug, Clone, Copy, Default)]
pub struct Outputs {
    pub mach: f64,
    /// Speed against the air, m/s.
    pub airspeed_m_s: f64,
    pub alpha_rad: f64,
    pub beta_rad: f64,
    pub thrust_n: f64,
    pub mass_kg: f64,
    /// Ω_G = I⁻¹H, rad/s (p, q, r).
    pub omega_g_rad_s: Vector3<f64>,
    /// Kinematic velocity in O-CS (north, east, down), m/s.
    pub velocity_ned_m_s: Vector3<f64>,
}

/// The G6DOF right-hand side for one imperfect rocket in one environment.
#[derive(Debug, Clone)]
pub struct G6dof<'a> {
    pub rocket: &'a Rocket,
    pub body: ImperfectRocket,
    pub env: &'a Environment,
    /// Quadrant elevation of the launcher, rad (the tube phase runs along it).
    pub qe_rad: f64,
    s_ref_m2: f64,
    d_ref_m: f64,
    exit_gyration_m2: f64,
    latitude: SinCosNear,
    yaw: SinCosNear,
    /// The roll's and the pitch's last sine and cosine (see [`KeptSinCos`]).
    roll: KeptSinCos,
    pitch: KeptSinCos,
    air: &'static AirTable,
}

/// The tabulated standard atmosphere, built once per process.
static AIR: std::sync::LazyLock<AirTable> = std::sync::LazyLock::new(AirTable::new);

impl<'a> G6dof<'a> {
    pub fn new(rocket: &'a Rocket, body: ImperfectRocket, env: &'a Environment, qe_rad: f64) -> Self {
        Self {
            rocket,
            body,
            env,
            qe_rad,
            s_ref_m2: rocket.reference_area_m2(),
            d_ref_m: rocket.design.reference_diameter_m,
            exit_gyration_m2: rocket.design.motor.nozzle_exit_radius_m.powi(2) / 2.0,
            latitude: SinCosNear::new(env.launch_position.x),
            yaw: SinCosNear::new(env.azimuth_rad),
            roll: KeptSinCos::default(),
            pitch: KeptSinCos::default(),
            air: &AIR,
        }
    }

    /// Derivatives of the free-flight state at time `t_s` after ignition.
    #[inline]
    pub fn derivatives(&self, t_s: f64, x: &FlightState) -> FlightState {
        self.evaluate(t_s, x).0
    }

    /// Derivatives and the intermediate quantities, eq. (7)–(24).
    pub fn evaluate(&self, t_s: f64, x: &FlightState) -> (FlightState, Outputs) {
        self.evaluate_with_roll(t_s, x, self.roll_sin_cos(x[9]))
    }

    /// The sine and cosine of a roll angle φ_G, libm's, kept for the next call with the same angle.
    #[inline]
    pub fn roll_sin_cos(&self, phi_rad: f64) -> (f64, f64) {
        self.roll.sin_cos(phi_rad)
    }

    /// The sine and cosine of a pitch angle θ_G, libm's, kept for the next call with the same angle.
    #[inline]
    pub fn pitch_sin_cos(&self, theta_rad: f64) -> (f64, f64) {
        self.pitch.sin_cos(theta_rad)
    }

    /// [`G6dof::evaluate`] with the sine and cosine of the roll angle φ_G = x[9] given (the
    /// non-rolling integration has them already).
    // Always inlined into its two callers, so that the state and the derivatives stay in registers
    // (left to the compiler, it was called, and a 120-rocket evaluation ran 4 % more instructions).
    #[inline(always)]
    pub fn evaluate_with_roll(&self, t_s: f64, x: &FlightState, roll_sin_cos: (f64, f64)) -> (FlightState, Outputs) {
        let body = &self.body;
        let earth = &self.env.earth;
        let mut during_burn = None;
        let ms = body.mass_state_in(t_s, &mut during_burn);
        let pos = Vector3::new(x[0], x[1], x[2]);
        let v_k = Vector3::new(x[3], x[4], x[5]);
        let h_g = Vector3::new(x[6], x[7], x[8]);
        let (phi, theta, psi) = (x[9], x[10], x[11]);

        let trig = EulerTrig::from_sin_cos(roll_sin_cos, self.pitch_sin_cos(theta), self.yaw.sin_cos(psi));
        debug_assert!((roll_sin_cos.0 - phi.sin()).abs() < 1e-12, "roll sine of another angle");
        let l = trig.l_go();
        let omega_g = ms.inertia_inv * h_g;
        let v_ned = l.transpose() * v_k;
        let ek = earth.kinematics(&pos, &v_ned, &self.latitude);
        let pos_rate = ek.position_rates; // eq. (11)
        let omega_o_g = l * ek.frame_rate_ned; // eq. (15)
        let omega_rel = omega_g - omega_o_g;
        let s_dot = trig.euler_rates(&omega_rel); // eq. (9)–(10)

        // Air-relative velocity and incidence (§4.1): σ = atan(√(v²+w²)/u), split into α and β
        // along the airflow plane.
        let wind_g = l * self.env.wind_ned_m_s;
        let v_air = v_k - wind_g;
        let speed = v_air.norm();
        let transverse = (v_air.y * v_air.y + v_air.z * v_air.z).sqrt();
        let sigma = incidence_angle(transverse, v_air.x);
        let per_transverse = if transverse > 0.0 { sigma / transverse } else { 0.0 };
        let (alpha, beta) = (per_transverse * v_air.z, per_transverse * v_air.y);

        let air = self.air.at(pos.z);
        let mach = speed / air.speed_of_sound_m_s; // the same number as `G6dof::mach`
        let c = self.rocket.aero.at(mach);
        let qs = 0.5 * air.density_kg_m3 * speed * speed * self.s_ref_m2;

        // Eq. (24): the induced drag sees the warhead's incidence, σ_Hn, the angle between the air
        // velocity and the turned warhead axis (σ itself for an aligned warhead).
        let sigma_hn = if body.warhead_chamber_delta_rad == 0.0 || speed == 0.0 {
            sigma
        } else {
            incidence_angle(v_air.cross(&body.warhead_axis).norm(), v_air.dot(&body.warhead_axis))
        };
        // Eq. (18)/(20) with the paper's C_xσ² = C_zα; forces oppose the incidence.
        let cn = c.cn_alpha_per_rad;
        let f_aero = Vector3::new(-(c.cx0 + cn * sigma_hn * sigma_hn), -cn * beta, -cn * alpha) * qs;
        // Eq. (22): the warhead's extra normal force N_H = q S C_Nδ δ_HC in its disturbance plane.
        let f_warhead = body.warhead_force_direction * (qs * c.cn_delta_warhead_per_rad * body.warhead_chamber_delta_rad);

        let thrust_n = self.rocket.thrust.thrust_n(t_s) * body.impulse_factor;
        let f_thrust = body.thrust_axis * thrust_n; // eq. (1)
        // Misaligned fins: a force fixed in the body, proportional to q S C_lδ (see ImperfectRocket).
        let qs_cl = qs * c.cl_delta_per_rad;
        let f_fins = body.fin_force_per_qs_cl * qs_cl;

        // Eq. (7), with Ω_G inertial: the Coriolis term a_c = Ω_E × V_K completes 2 Ω_E × V_K.
        let gravity_g = l.column(2) * ek.gravity_m_s2;
        let omega_e_g = l * ek.earth_rate_ned;
        let v_dot = (f_aero + f_warhead + f_thrust + f_fins) / ms.mass_kg + gravity_g - omega_g.cross(&v_k) - omega_e_g.cross(&v_k);

        // Eq. (19)/(21) about RP, with rates relative to O-CS made non-dimensional by d/(2V).
        let k = if speed > 0.0 { self.d_ref_m / (2.0 * speed) } else { 0.0 };
        let (alpha_dot, beta_dot) =
            if c.cm_alpha_dot != 0.0 { incidence_rates(&v_air, &(v_dot + omega_rel.cross(&wind_g))) } else { (0.0, 0.0) };
        let qsd = qs * self.d_ref_m;
        let m_rp = Vector3::new(
            c.cl0 + c.cl_delta_per_rad * body.extra_fin_cant_rad + c.clp * omega_rel.x * k,
            c.cm_alpha_per_rad * alpha + c.cm_alpha_dot * alpha_dot * k + c.cmq * omega_rel.y * k,
            // Yaw: C_nβ = −C_mα, C_nr = C_mq; β̇ ≈ −r, so C_nβ̇ = −C_mα̇ damps like C_nr.
            -c.cm_alpha_per_rad * beta - c.cm_alpha_dot * beta_dot * k + c.cmq * omega_rel.z * k,
        ) * qsd;
        // Moved to the actual centre of gravity (§4.3), and eq. (23) as a cross product.
        let m_fins = (body.fin_moment_nose_per_qs_cl - ms.cg_m.cross(&body.fin_force_per_qs_cl)) * qs_cl;
        let m_aero =
            m_rp + (body.moment_reference_m - ms.cg_m).cross(&f_aero) + (body.warhead_force_point_m - ms.cg_m).cross(&f_warhead) + m_fins;
        let r_nozzle = body.nozzle_point_m - ms.cg_m;
        // Eq. (2) as a cross product, about the actual centre of gravity, with the thrust line off
        // the axis by a thrust offset: (r_nozzle + e) × F_T. The jet damping keeps the arm r_nozzle.
        let m_thrust = (r_nozzle + body.thrust_offset_m).cross(&f_thrust);
        let burn_rate = -ms.mass_rate_kg_s;
        let m_jet = -(r_nozzle.cross(&omega_g.cross(&r_nozzle)) + Vector3::x() * (self.exit_gyration_m2 * omega_g.x)) * burn_rate;
        let h_dot = m_aero + m_thrust + m_jet - omega_g.cross(&h_g); // eq. (8)

        let dx = FlightState::from([
            pos_rate.x, pos_rate.y, pos_rate.z, v_dot.x, v_dot.y, v_dot.z, h_dot.x, h_dot.y, h_dot.z, s_dot.x, s_dot.y, s_dot.z,
        ]);
        let out = Outputs {
            mach,
            airspeed_m_s: speed,
            alpha_rad: alpha,
            beta_rad: beta,
            thrust_n,
            mass_kg: ms.mass_kg,
            omega_g_rad_s: omega_g,
            velocity_ned_m_s: v_ned,
        };
        (dx, out)
    }

    /// The Mach number of the state, exactly as [`G6dof::evaluate`] computes it, for the flight to
    /// find where it crosses the points of the aerodynamic tables.
    pub fn mach(&self, x: &FlightState) -> f64 {
        let v_k = Vector3::new(x[3], x[4], x[5]);
        let v_air = if self.env.wind_ned_m_s == Vector3::zeros() {
            v_k
        } else {
            let trig = EulerTrig::from_sin_cos(self.roll_sin_cos(x[9]), self.pitch_sin_cos(x[10]), self.yaw.sin_cos(x[11]));
            v_k - trig.l_go() * self.env.wind_ned_m_s
        };
        v_air.norm() / self.air.at(x[2]).speed_of_sound_m_s
    }

    /// The launch-tube phase: the rocket moves along the tube only, pushed by the axial thrust
    /// component against drag and the weight's component along the tube; it rests on its stop until
    /// the thrust lifts it. The tube takes the transverse forces and imposes the groove's spin.
    pub fn tube_derivatives(&self, t_s: f64, y: &TubeState) -> TubeState {
        let speed = y[1];
        let accel = self.tube_acceleration_m_s2(t_s, y);
        TubeState::new(speed, if speed <= 0.0 && accel < 0.0 { 0.0 } else { accel })
    }

    /// The acceleration along the tube before the stop's reaction: negative at rest means that the
    /// stop holds the rocket.
    pub fn tube_acceleration_m_s2(&self, t_s: f64, y: &TubeState) -> f64 {
        let (travel, speed) = (y[0], y[1]);
        let mass = self.body.mass_kg(t_s);
        let sin_qe = self.qe_rad.sin();
        let air = isa(self.env.site_altitude_m + travel * sin_qe);
        let c = self.rocket.aero.at(speed / air.speed_of_sound_m_s);
        let drag = 0.5 * air.density_kg_m3 * speed * speed * self.s_ref_m2 * c.cx0;
        let axial_thrust = self.rocket.thrust.thrust_n(t_s) * self.body.impulse_factor * self.body.thrust_axis.x;
        (axial_thrust - drag) / mass - self.env.earth.gravity_m_s2(self.env.site_altitude_m) * sin_qe
    }
}

/// The total angle of attack `atan2(transverse, axial)`. Near zero incidence (|t/u| < 0.01, the
/// whole flight after the first tenths of a second) a five-term odd series replaces libm's `atan2`,
/// which was a tenth of the right-hand side's time; its truncation error there is below
/// 0.01¹¹/11 ≈ 1e-23 rad. The series is evaluated in Estrin's form to keep its dependency chain short.
#[inline]
pub fn incidence_angle(transverse: f64, axial: f64) -> f64 {
    if axial > 0.0 && transverse < 0.01 * axial {
        const K: [f64; 5] = [1.0, -1.0 / 3.0, 1.0 / 5.0, -1.0 / 7.0, 1.0 / 9.0];
        let x = transverse / axial;
        let x2 = x * x;
        let x4 = x2 * x2;
        x * ((K[0] + K[1] * x2) + x4 * ((K[2] + K[3] * x2) + x4 * K[4]))
    } else {
        transverse.atan2(axial)
    }
}

/// α̇ and β̇ from the air velocity and its rate in G-CS, through eq. (13)–(14): σ̇ and the airflow
/// roll rate φ̇, with α = σ cos φ and β = σ sin φ. At zero incidence the limits α̇ = ẇ/u, β̇ = v̇/u.
pub fn incidence_rates(v: &Vector3<f64>, v_dot: &Vector3<f64>) -> (f64, f64) {
    let (u, vv, w) = (v.x, v.y, v.z);
    let (ud, vd, wd) = (v_dot.x, v_dot.y, v_dot.z);
    let t2 = vv * vv + w * w;
    let speed2 = u * u + t2;
    if t2 <= 1e-18 * speed2 {
        return (wd / u, vd / u);
    }
    let t = t2.sqrt();
    let sigma = t.atan2(u);
    let sigma_dot = ((u * vd - ud * vv) * vv + (u * wd - ud * w) * w) / (speed2 * t); // eq. (13)
    let phi_dot = (vd * w - wd * vv) / t2; // eq. (14)
    let (cos_phi, sin_phi) = (w / t, vv / t);
    (sigma_dot * cos_phi - sigma * phi_dot * sin_phi, sigma_dot * sin_phi + sigma * phi_dot * cos_phi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn incidence_angle_series_matches_atan2() {
        for k in 0..=1000 {
            let t = 0.0101 * k as f64 / 1000.0;
            assert!((incidence_angle(t, 1.0) - t.atan2(1.0)).abs() < 1e-16, "{t}");
        }
        assert_eq!(incidence_angle(3.0, -1.0), 3f64.atan2(-1.0));
    }

    #[test]
    fn incidence_rates_match_finite_differences() {
        // α = σ w/√(v²+w²), β = σ v/√(v²+w²) along a straight line in velocity space.
        let v0 = Vector3::new(300.0, 4.0, -7.0);
        let vd = Vector3::new(-20.0, 30.0, 12.0);
        let angles = |v: Vector3<f64>| {
            let t = v.y.hypot(v.z);
            let s = t.atan2(v.x);
            (s * v.z / t, s * v.y / t)
        };
        let h = 1e-6;
        let (ap, bp) = angles(v0 + vd * h);
        let (am, bm) = angles(v0 - vd * h);
        let (ad, bd) = incidence_rates(&v0, &vd);
        assert!((ad - (ap - am) / (2.0 * h)).abs() < 1e-7, "{ad}");
        assert!((bd - (bp - bm) / (2.0 * h)).abs() < 1e-7, "{bd}");
    }
}
