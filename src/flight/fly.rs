//! The flight driver: launch tube, powered flight, coast, ground impact. It owns the integration
//! loop; the model only gives derivatives.
//!
//! The flight is integrated in segments that end where the right-hand side is not smooth, so that
//! the adaptive solver never steps across a kink: the lift-off from the stop, the thrust curve's
//! points and the end of the burn (known times), the tube exit and every Mach point of the
//! aerodynamic tables (events), and the ground (an event). The free flight is carried in the
//! non-rolling coordinates of [`super::nonrolling`]; what the flight reports is in G-CS.

use nalgebra::{SVector, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::model::{FlightState, G6dof, Outputs, STATE_LEN, TubeState};
use super::nonrolling;
use super::scenario::Environment;
use crate::integrate::{Adaptive, AdaptiveSettings, Dop853, Dopri5, EmbeddedPair, IntegrationError, Observer, Segment, Start, Stop};
use crate::rocket::{Imperfections, Rocket};

/// The adaptive method of the free flight.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Method {
    /// Dormand–Prince 5(4).
    Dopri5,
    /// DOP853, the default: for the same impact error about as fast as DOPRI5 (README, Speed).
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
    /// Keep the time history: a row at each accepted step, and with `history_interval_s` also on
    /// that time grid, from the dense output (the steps are long once the spin is out of the
    /// solver's coordinates: a median of 0.21 s in the coast).
    pub record_history: bool,
    /// Spacing of the history's time grid, s; `None` for the step ends alone.
    pub history_interval_s: Option<f64>,
}

impl Default for FlightOptions {
    fn default() -> Self {
        Self { method: Method::Dop853, rtol: 1e-5, atol: 1e-4, max_time_s: 600.0, record_history: false, history_interval_s: Some(0.01) }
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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

    // 1. The tube: the rocket rests on its stop until the rising thrust lifts it, then travels
    //    along the tube until it is free. Both the lift-off (the acceleration's clamp) and the thrust
    //    curve's kinks end integration segments, as in the free flight.
    let travel_m = rocket.design.launcher.tube_travel_m;
    let burn_s = rocket.thrust.burn_time_s;
    let lead_m = rocket.design.launcher.groove_lead_m;
    let mut history = Vec::new();
    let t_lift = lift_off_s(&model).ok_or(FlightError::StuckInTube)?;
    let tube_solver = Adaptive::<Dopri5, 2>::new(settings, SVector::from([1.0, 1.0]));
    let mut recorder = Recorder::new(opts, &mut history, |t, y: &TubeState| tube_point(&model, t, y), |_: f64, _: &TubeState| {});
    let mut tube = None;
    let (mut t, mut y, mut h) = (t_lift, TubeState::zeros(), None);
    for t_end in segment_ends(rocket, t_lift, burn_s) {
        let start = Start { t_s: t, y, h_s: h };
        let seg = tube_solver.solve(|t, y| model.tube_derivatives(t, y), start, t_end, |_, y| [travel_m - y[0]], &mut recorder)?;
        work.add(&seg);
        (t, y, h) = (seg.t_s, seg.y, Some(seg.h_next_s));
        if seg.stop == Stop::Event(0) {
            tube = Some(seg);
            break;
        }
    }
    let tube = tube.ok_or(FlightError::StuckInTube)?;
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

/// From the tube exit to the ground, in the non-rolling coordinates of [`nonrolling`].
///
/// Integration segments end where the right-hand side is not smooth, so that no step straddles a
/// kink: at the thrust curve's points and burnout (known times), and where the Mach number crosses
/// a point of the aerodynamic tables (events). The apex is an event too, so that its height is
/// that of the located maximum rather than of the nearest step.
fn free_flight<P: EmbeddedPair<STATE_LEN>>(
    model: &G6dof,
    solver: Adaptive<P, STATE_LEN>,
    tube_exit: TubeExit,
    y_body: FlightState,
    opts: &FlightOptions,
    mut work: SolverWork,
    mut history: Vec<TrajectoryPoint>,
) -> Result<Flight, FlightError> {
    let (rocket, env, earth, qe_rad, psi) = (model.rocket, model.env, model.env.earth, model.qe_rad, model.env.azimuth_rad);
    let ground_m = env.site_altitude_m;
    let mut apex_m = f64::NEG_INFINITY;
    let mut max_speed_m_s: f64 = 0.0;
    let row = |t: f64, n: &FlightState| {
        let x = nonrolling::to_body(n);
        let (_, out) = model.evaluate(t, &x);
        point(model, t, &x, &out)
    };
    let peaks = |_: f64, n: &FlightState| {
        apex_m = apex_m.max(n[2] - ground_m);
        max_speed_m_s = max_speed_m_s.max(Vector3::new(n[3], n[4], n[5]).norm());
    };
    let mut recorder = Recorder::new(opts, &mut history, row, peaks);

    let mut cell = MachCell::containing(rocket.aero.kinks_mach(), model.mach(&y_body));
    let mut climbing = true;
    // At a step's end the roll and pitch are those of the solver's last stage, whose sines and
    // cosines the model keeps (`G6dof::roll_sin_cos`).
    let events = |cell: &MachCell, climbing: bool, n: &FlightState| {
        let mach = model.mach(&nonrolling::to_body_with(n, model.roll_sin_cos(n[9])));
        let climb_rate = if climbing { nonrolling::climb_rate_with(n, model.pitch_sin_cos(n[10])) } else { 1.0 };
        [n[2] - ground_m, climb_rate, mach - cell.below, cell.above - mach]
    };
    let (mut t, mut y, mut h) = (tube_exit.time_s, nonrolling::from_body(&y_body), None);
    for t_end in segment_ends(rocket, t, rocket.thrust.burn_time_s).chain([opts.max_time_s]) {
        while t < t_end {
            let seg = solver.solve(
                |t, n| nonrolling::derivatives(model, t, n),
                Start { t_s: t, y, h_s: h },
                t_end,
                |_, n| events(&cell, climbing, n),
                &mut recorder,
            )?;
            work.add(&seg);
            (t, y, h) = (seg.t_s, seg.y, Some(seg.h_next_s));
            match seg.stop {
                Stop::EndTime => {}
                Stop::Event(GROUND) => {
                    let pos = Vector3::new(y[0], y[1], y[2]);
                    let (range_m, drift_m) = earth.range_drift_m(&env.launch_position, psi, &pos);
                    let impact = Impact { time_s: t, range_m, drift_m, speed_m_s: Vector3::new(y[3], y[4], y[5]).norm() };
                    return Ok(Flight { qe_rad, impact, tube_exit, apex_m, max_speed_m_s, work, history });
                }
                Stop::Event(APEX) => climbing = false,
                // The cell moves by one kink per event. (A Mach number that turns back within the
                // located crossing's error, ~1e-5, of a kink would leave the cell one off and its
                // later kinks unmarked: a loss of accuracy, not of correctness.)
                Stop::Event(MACH_DOWN) => cell.step_down(),
                Stop::Event(index) => {
                    debug_assert_eq!(index, MACH_UP);
                    cell.step_up()
                }
            }
        }
    }
    Err(FlightError::NoImpact(opts.max_time_s))
}

/// The observer of one phase of a flight: `on_step` sees every step end (the flight's apex and top
/// speed, the same whether or not a history is kept), and the history, when it is kept, gets a row
/// per step end and per grid time, in strictly increasing time (a resumed segment's first point is
/// the last one's end, and is not repeated).
struct Recorder<'a, R, S> {
    rows: Option<&'a mut Vec<TrajectoryPoint>>,
    interval_s: Option<f64>,
    row: R,
    on_step: S,
}

impl<'a, R, S> Recorder<'a, R, S> {
    fn new(opts: &FlightOptions, rows: &'a mut Vec<TrajectoryPoint>, row: R, on_step: S) -> Self {
        let rows = opts.record_history.then_some(rows);
        Self { rows, interval_s: opts.history_interval_s.filter(|dt| *dt > 0.0), row, on_step }
    }
}

impl<const N: usize, R: FnMut(f64, &SVector<f64, N>) -> TrajectoryPoint, S: FnMut(f64, &SVector<f64, N>)> Observer<N>
    for Recorder<'_, R, S>
{
    fn step_end(&mut self, t: f64, y: &SVector<f64, N>) {
        (self.on_step)(t, y);
        self.sample(t, y);
    }

    fn sample_interval_s(&self) -> Option<f64> {
        self.rows.as_ref().and(self.interval_s)
    }

    fn sample(&mut self, t: f64, y: &SVector<f64, N>) {
        if let Some(rows) = self.rows.as_deref_mut()
            && rows.last().is_none_or(|r| t > r.time_s)
        {
            rows.push((self.row)(t, y));
        }
    }
}

/// Indices of the free flight's events.
const GROUND: usize = 0;
const APEX: usize = 1;
const MACH_DOWN: usize = 2;
const MACH_UP: usize = 3;

/// The interval between two neighbouring kinks of the aerodynamic tables that the Mach number is
/// in; unbounded beyond the first and the last.
#[derive(Debug, Clone, Copy)]
struct MachCell<'a> {
    kinks: &'a [f64],
    /// Number of kinks at or below the Mach number.
    index: usize,
    below: f64,
    above: f64,
}

impl<'a> MachCell<'a> {
    fn containing(kinks: &'a [f64], mach: f64) -> Self {
        Self::at(kinks, kinks.partition_point(|&k| k <= mach))
    }

    fn at(kinks: &'a [f64], index: usize) -> Self {
        let below = if index == 0 { f64::NEG_INFINITY } else { kinks[index - 1] };
        let above = kinks.get(index).copied().unwrap_or(f64::INFINITY);
        Self { kinks, index, below, above }
    }

    fn step_down(&mut self) {
        *self = Self::at(self.kinks, self.index.saturating_sub(1));
    }

    fn step_up(&mut self) {
        *self = Self::at(self.kinks, (self.index + 1).min(self.kinks.len()));
    }
}

/// Ends of the integration segments from `t_s` up to the end of the burn: the thrust curve's kinks,
/// then burnout.
fn segment_ends(rocket: &Rocket, t_s: f64, burn_s: f64) -> impl Iterator<Item = f64> + '_ {
    rocket.thrust.breakpoints_s().iter().copied().filter(move |&b| b > t_s && b < burn_s).chain([burn_s])
}

/// When the rocket, at rest on its stop, starts to move: the first time its acceleration along
/// the tube turns positive (the thrust curve rises from zero), located to 1e-12 s. `None` if the
/// thrust never lifts it.
fn lift_off_s(model: &G6dof) -> Option<f64> {
    let accel = |t: f64| model.tube_acceleration_m_s2(t, &TubeState::zeros());
    if accel(0.0) > 0.0 {
        return Some(0.0);
    }
    // The thrust rises along its first segments; the lift-off is in the first one whose end moves it.
    let mut lo = 0.0;
    for hi in model.rocket.thrust.breakpoints_s().iter().copied().filter(|&b| b > 0.0) {
        if accel(hi) > 0.0 {
            return crate::math::solve1d::root(|t| Ok::<_, ()>(accel(t)), lo, hi, 1e-12).ok();
        }
        lo = hi;
    }
    None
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
        thrust_n: model.rocket.thrust.thrust_n(t) * model.body.impulse_factor,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flight::Scenario;
    use crate::rocket::{ErrorValue, Misalignment};

    #[test]
    fn mach_cells_step_between_neighbouring_kinks() {
        let kinks = [0.4, 0.8, 1.0];
        let mut cell = MachCell::containing(&kinks, 0.9);
        assert_eq!((cell.below, cell.above), (0.8, 1.0));
        cell.step_up();
        assert_eq!((cell.below, cell.above), (1.0, f64::INFINITY));
        cell.step_up();
        assert_eq!((cell.below, cell.above), (1.0, f64::INFINITY));
        let mut cell = MachCell::containing(&kinks, 0.1);
        assert_eq!((cell.below, cell.above), (f64::NEG_INFINITY, 0.4));
        cell.step_down();
        assert_eq!(cell.above, 0.4);
        // On a kink, the cell above it.
        assert_eq!(MachCell::containing(&kinks, 0.8).below, 0.8);
    }

    #[test]
    fn the_rocket_leaves_its_stop_when_the_thrust_lifts_it() {
        let rocket = Rocket::reference();
        let env = Environment::new(&Scenario::default()).unwrap();
        let model = G6dof::new(&rocket, rocket.assemble(&Imperfections::none()), &env, 0.3);
        let t = lift_off_s(&model).unwrap();
        assert!(t > 0.0 && t < rocket.thrust.breakpoints_s()[1], "{t}");
        // There the thrust balances the weight's component along the tube.
        let balance = rocket.thrust.thrust_n(t) - model.body.mass_kg(t) * env.earth.gravity_m_s2(0.0) * 0.3f64.sin();
        assert!(balance.abs() < 1e-6, "{balance} N");
    }

    #[test]
    fn no_step_straddles_a_kink_of_the_mach_tables() {
        let rocket = Rocket::reference();
        let env = Environment::new(&Scenario::default()).unwrap();
        let imperfect = Imperfections::none().with(3, ErrorValue::Vector(Misalignment::from_deg(0.046, 300.0)));
        let opts = FlightOptions { record_history: true, history_interval_s: None, ..FlightOptions::default() };
        let f = fly(&rocket, &imperfect, &env, 18.45f64.to_radians(), &opts).unwrap();
        let kinks = rocket.aero.kinks_mach();
        let mut crossed = 0;
        for w in f.history.windows(2) {
            let (lo, hi) = (w[0].mach.min(w[1].mach), w[0].mach.max(w[1].mach));
            // The crossing is located on the interpolant of the step that first went past it, which
            // is only as accurate as the tolerance: a step may end a sliver short of the kink or
            // past it (at most 1.2e-5 in Mach here when written, well under a millisecond of
            // flight, whose straddle costs nothing measurable).
            let inside = kinks.iter().filter(|&&k| k > lo + 1e-4 && k < hi - 1e-4).count();
            assert_eq!(inside, 0, "a step from t = {} s (M {lo}) to {} s (M {hi}) crosses a kink", w[0].time_s, w[1].time_s);
            crossed += kinks.iter().filter(|&&k| (w[1].mach - k).abs() < 1e-4).count();
        }
        // The flight passes M 0.4 … 2.0 up and 2.0 … 0.9 down: some thirty kinks, each a step end.
        assert!(crossed > 20, "{crossed} kinks met");
        // The rows are strictly in time order: no point is recorded twice.
        assert!(f.history.windows(2).all(|w| w[1].time_s > w[0].time_s));
    }

    #[test]
    fn the_history_has_every_grid_time_and_does_not_change_the_flight() {
        let rocket = Rocket::reference();
        let env = Environment::new(&Scenario::default()).unwrap();
        let imperfect = Imperfections::none().with(0, ErrorValue::Vector(Misalignment::from_deg(0.2, 10.0)));
        let qe = 18.45f64.to_radians();
        let plain = fly(&rocket, &imperfect, &env, qe, &FlightOptions::default()).unwrap();
        let steps_only = FlightOptions { record_history: true, history_interval_s: None, ..FlightOptions::default() };
        let recorded_opts = FlightOptions { history_interval_s: Some(0.05), ..steps_only };
        let recorded = fly(&rocket, &imperfect, &env, qe, &recorded_opts).unwrap();
        assert_eq!((plain.impact, plain.apex_m, plain.max_speed_m_s), (recorded.impact, recorded.apex_m, recorded.max_speed_m_s));
        let h = &recorded.history;
        assert!(h.windows(2).all(|w| w[1].time_s > w[0].time_s));
        let grid = |h: &[TrajectoryPoint]| -> Vec<TrajectoryPoint> {
            h.iter().filter(|p| ((p.time_s / 0.05).round() * 0.05 - p.time_s).abs() < 1e-9).copied().collect()
        };
        let a = grid(h);
        assert_eq!(a.len(), (plain.impact.time_s / 0.05).floor() as usize); // 0.05, 0.10, … before the impact
        // The grid rows come from the dense output: at the same times, they agree with a run at a
        // far tighter tolerance.
        let tight = FlightOptions { rtol: 1e-10, atol: 1e-9, ..recorded_opts };
        let b = grid(&fly(&rocket, &imperfect, &env, qe, &tight).unwrap().history);
        assert_eq!(a.len(), b.len());
        let worst_alt = a.iter().zip(&b).map(|(p, q)| (p.altitude_m - q.altitude_m).abs()).fold(0.0, f64::max);
        let worst_alpha = a.iter().zip(&b).map(|(p, q)| (p.alpha_deg - q.alpha_deg).abs()).fold(0.0, f64::max);
        let largest_alpha = b.iter().map(|q| q.alpha_deg.abs()).fold(0.0, f64::max);
        // Measured when written: 0.4 mm and 6e-5° (of α up to 0.94°).
        assert!(worst_alt < 0.01, "altitude {worst_alt} m");
        assert!(worst_alpha < 1e-3 * largest_alpha, "α {worst_alpha}° of {largest_alpha}°");
        // With step ends alone, one row per accepted step (and the first).
        let coarse = fly(&rocket, &imperfect, &env, qe, &steps_only).unwrap();
        assert!(coarse.history.len() < h.len() / 2, "{} vs {}", coarse.history.len(), h.len());
    }
}
