//! The flight driver: launch tube, powered flight, coast, ground impact. It owns the integration
//! loop; the model only gives derivatives.
//!
//! The flight is integrated in segments that end where the right-hand side is not smooth, so that
//! the adaptive solver never steps across a kink: the tube exit (an event), the end of the burn
//! (thrust and mass flow stop), and the ground (an event located on the dense output).

use nalgebra::{SVector, Vector3};
use serde::Serialize;
use thiserror::Error;

use super::model::{FlightState, G6dof, Outputs, STATE_LEN, TubeState};
use super::scenario::Environment;
use crate::integrate::{Adaptive, AdaptiveSettings, Dop853, Dopri5, EmbeddedPair, IntegrationError, Segment, Stop};
use crate::rocket::{Imperfections, Rocket};

/// The adaptive method of the free flight.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Method {
    /// Dormand–Prince 5(4).
    Dopri5,
    /// DOP853: fewer evaluations at the default tolerance (see the README's benchmark).
    #[default]
    Dop853,
}

/// Integration accuracy of a flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightOptions {
    pub method: Method,
    /// Relative tolerance of the adaptive solver.
    pub rtol: f64,
    /// Absolute tolerance, in SI units of each state component (positions in metres).
    pub atol: f64,
    /// Longest flight before giving up, s.
    pub max_time_s: f64,
    /// Keep the time history (each accepted step).
    pub record_history: bool,
}

impl Default for FlightOptions {
    fn default() -> Self {
        Self { method: Method::Dop853, rtol: 1e-6, atol: 1e-5, max_time_s: 600.0, record_history: false }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum FlightError {
    #[error("integration failed: {0}")]
    Integration(#[from] IntegrationError),
    #[error("the rocket did not leave the launch tube (thrust too low to lift it)")]
    StuckInTube,
    #[error("no ground impact within {0} s")]
    NoImpact(f64),
}

/// The ground impact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Impact {
    /// Time from ignition, s.
    pub time_s: f64,
    /// Along the firing azimuth from the launcher, m.
    pub range_m: f64,
    /// Across it, positive to the right, m.
    pub drift_m: f64,
    pub speed_m_s: f64,
}

/// The rocket at the tube exit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TubeExit {
    pub time_s: f64,
    pub speed_m_s: f64,
    pub spin_rad_s: f64,
}

/// One row of the time history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrajectoryPoint {
    pub time_s: f64,
    pub range_m: f64,
    pub drift_m: f64,
    pub altitude_m: f64,
    pub u_m_s: f64,
    pub v_m_s: f64,
    pub w_m_s: f64,
    pub speed_m_s: f64,
    pub alpha_deg: f64,
    pub beta_deg: f64,
    pub p_rad_s: f64,
    pub q_rad_s: f64,
    pub r_rad_s: f64,
    pub mass_kg: f64,
    pub thrust_n: f64,
    pub mach: f64,
}

/// Work done by the solver.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct SolverWork {
    pub steps_accepted: usize,
    pub steps_rejected: usize,
    pub rhs_evaluations: usize,
}

/// A flown trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Flight {
    pub qe_rad: f64,
    pub impact: Impact,
    pub tube_exit: TubeExit,
    /// Highest point above the launch site, m.
    pub apex_m: f64,
    /// Highest kinematic speed, m/s.
    pub max_speed_m_s: f64,
    pub work: SolverWork,
    /// Empty unless [`FlightOptions::record_history`].
    pub history: Vec<TrajectoryPoint>,
}

/// Flies `rocket` with `imperfections` from the launcher at quadrant elevation `qe_rad`.
pub fn fly(
    rocket: &Rocket,
    imperfections: &Imperfections,
    env: &Environment,
    qe_rad: f64,
    opts: &FlightOptions,
) -> Result<Flight, FlightError> {
    let model = G6dof::new(rocket, rocket.assemble(imperfections), env, qe_rad);
    let settings = AdaptiveSettings { rtol: opts.rtol, atol: opts.atol, h_max_s: 1.0, ..Default::default() };
    let mut work = SolverWork::default();

    // 1. The tube: travel along it until the rocket is free.
    let travel_m = rocket.design.launcher.tube_travel_m;
    let burn_s = rocket.thrust.burn_time_s;
    let lead_m = rocket.design.launcher.groove_lead_m;
    let mut history = Vec::new();
    let tube = Adaptive::<Dopri5, 2>::new(settings, SVector::from([1.0, 1.0])).integrate(
        |t, y: &TubeState| model.tube_derivatives(t, y),
        0.0,
        TubeState::zeros(),
        burn_s,
        |_, y| travel_m - y[0],
        |t, y| {
            if opts.record_history {
                history.push(tube_point(&model, t, y));
            }
        },
    )?;
    work.add(&tube);
    if tube.stop != Stop::Event {
        return Err(FlightError::StuckInTube);
    }
    // The exit row is the first row of the free flight.
    history.pop();
    let tube_exit = TubeExit { time_s: tube.t_s, speed_m_s: tube.y[1], spin_rad_s: std::f64::consts::TAU * tube.y[1] / lead_m };

    // 2. Free flight from the tube exit: velocity along the chamber axis, the groove's spin on top of
    //    the Earth's rotation (the tube is fixed to the Earth), H = I Ω.
    let earth = env.earth;
    let psi = env.azimuth_rad;
    let (st, ct) = qe_rad.sin_cos();
    let (sp, cp) = psi.sin_cos();
    let tube_axis_ned = Vector3::new(ct * cp, ct * sp, -st);
    let pos0 = earth.displaced(&env.launch_position, &(tube_axis_ned * travel_m));
    let roll0 = std::f64::consts::TAU * travel_m / lead_m;
    let l = super::frames::l_go(roll0, qe_rad, psi);
    let omega0 = l * earth.earth_rate_ned(&pos0) + Vector3::new(tube_exit.spin_rad_s, 0.0, 0.0);
    let h0 = model.body.mass_state(tube_exit.time_s).inertia_kg_m2 * omega0;
    let y = FlightState::from_column_slice(&[pos0.x, pos0.y, pos0.z, tube_exit.speed_m_s, 0.0, 0.0, h0.x, h0.y, h0.z, roll0, qe_rad, psi]);

    let mut scale = FlightState::repeat(1.0);
    scale.fixed_rows_mut::<3>(0).copy_from(&earth.position_to_metres().map(|m| 1.0 / m));
    match opts.method {
        Method::Dopri5 => free_flight(&model, Adaptive::<Dopri5, STATE_LEN>::new(settings, scale), tube_exit, y, opts, work, history),
        Method::Dop853 => free_flight(&model, Adaptive::<Dop853, STATE_LEN>::new(settings, scale), tube_exit, y, opts, work, history),
    }
}

/// From the tube exit to the ground.
fn free_flight<P: EmbeddedPair<STATE_LEN>>(
    model: &G6dof,
    solver: Adaptive<P, STATE_LEN>,
    tube_exit: TubeExit,
    mut y: FlightState,
    opts: &FlightOptions,
    mut work: SolverWork,
    mut history: Vec<TrajectoryPoint>,
) -> Result<Flight, FlightError> {
    let (rocket, env, earth, qe_rad, psi) = (model.rocket, model.env, model.env.earth, model.qe_rad, model.env.azimuth_rad);
    let burn_s = rocket.thrust.burn_time_s;
    let ground_m = env.site_altitude_m;
    let mut apex_m = f64::NEG_INFINITY;
    let mut max_speed_m_s: f64 = 0.0;
    let mut observe = |t: f64, x: &FlightState| {
        apex_m = apex_m.max(x[2] - ground_m);
        let speed = Vector3::new(x[3], x[4], x[5]).norm();
        max_speed_m_s = max_speed_m_s.max(speed);
        if opts.record_history {
            let (_, out) = model.evaluate(t, x);
            history.push(point(model, t, x, &out));
        }
    };

    // 3. Powered flight, in segments between the thrust curve's kinks up to burnout, then the coast
    //    to the ground.
    let mut t = tube_exit.time_s;
    let ends: Vec<f64> =
        rocket.thrust.breakpoints_s().iter().copied().filter(|&b| b > t && b < burn_s).chain([burn_s, opts.max_time_s]).collect();
    for t_end in ends {
        if t >= t_end {
            continue;
        }
        let seg = solver.integrate(|t, x| model.derivatives(t, x), t, y, t_end, |_, x| x[2] - ground_m, &mut observe)?;
        work.add(&seg);
        t = seg.t_s;
        y = seg.y;
        if seg.stop == Stop::Event {
            let pos = Vector3::new(y[0], y[1], y[2]);
            let (range_m, drift_m) = earth.range_drift_m(&env.launch_position, psi, &pos);
            let impact = Impact { time_s: t, range_m, drift_m, speed_m_s: Vector3::new(y[3], y[4], y[5]).norm() };
            return Ok(Flight { qe_rad, impact, tube_exit, apex_m, max_speed_m_s, work, history });
        }
    }
    Err(FlightError::NoImpact(opts.max_time_s))
}

impl SolverWork {
    fn add<const N: usize>(&mut self, seg: &Segment<N>) {
        self.steps_accepted += seg.steps_accepted;
        self.steps_rejected += seg.steps_rejected;
        self.rhs_evaluations += seg.rhs_evaluations;
    }
}

/// A row of the time history inside the tube: moving along the tube axis, spun by the groove.
fn tube_point(model: &G6dof, t: f64, y: &TubeState) -> TrajectoryPoint {
    let (travel_m, speed_m_s) = (y[0], y[1]);
    let (sin_qe, cos_qe) = model.qe_rad.sin_cos();
    let air = super::atmosphere::isa(model.env.site_altitude_m + travel_m * sin_qe);
    TrajectoryPoint {
        time_s: t,
        range_m: travel_m * cos_qe,
        drift_m: 0.0,
        altitude_m: travel_m * sin_qe,
        u_m_s: speed_m_s,
        v_m_s: 0.0,
        w_m_s: 0.0,
        speed_m_s,
        alpha_deg: 0.0,
        beta_deg: 0.0,
        p_rad_s: std::f64::consts::TAU * speed_m_s / model.rocket.design.launcher.groove_lead_m,
        q_rad_s: 0.0,
        r_rad_s: 0.0,
        mass_kg: model.body.mass_kg(t),
        thrust_n: model.rocket.thrust.thrust_n(t),
        mach: speed_m_s / air.speed_of_sound_m_s,
    }
}

fn point(model: &G6dof, t: f64, x: &FlightState, out: &Outputs) -> TrajectoryPoint {
    let env = model.env;
    let (range_m, drift_m) = env.earth.range_drift_m(&env.launch_position, env.azimuth_rad, &Vector3::new(x[0], x[1], x[2]));
    TrajectoryPoint {
        time_s: t,
        range_m,
        drift_m,
        altitude_m: x[2] - env.site_altitude_m,
        u_m_s: x[3],
        v_m_s: x[4],
        w_m_s: x[5],
        speed_m_s: Vector3::new(x[3], x[4], x[5]).norm(),
        alpha_deg: out.alpha_rad.to_degrees(),
        beta_deg: out.beta_rad.to_degrees(),
        p_rad_s: out.omega_g_rad_s.x,
        q_rad_s: out.omega_g_rad_s.y,
        r_rad_s: out.omega_g_rad_s.z,
        mass_kg: out.mass_kg,
        thrust_n: out.thrust_n,
        mach: out.mach,
    }
}
