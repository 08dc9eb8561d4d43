//! Generic ODE integrators: the adaptive embedded pairs Dormand–Prince 5(4) and DOP853, with dense
//! output, events (located on it, then reached by a step of their own, so that an event can mark a
//! kink of the right-hand side), resumable segments and output on a time grid; and a fixed-step
//! classical RK4 for convergence checks.
//!
//! This module knows nothing of rockets: a system is any `Fn(t, &y) -> dy/dt` on a fixed-size state.
//! It is hand-written rather than taken from a crate because the crates checked (`ode_solvers` 0.6,
//! `diffsol`, `russell_ode`) either lack event root-finding on the dense output, which the ground
//! impact needs to better than 1 cm, or are aimed at stiff problems and bring a second nalgebra type
//! family (`ode_solvers` 0.6 depends on nalgebra 0.34). The flight right-hand side runs millions of times per Monte
//! Carlo batch, so the stepper works on stack-allocated `SVector`s with no heap traffic per step.

mod adaptive;
mod dop853;
mod dopri5;
mod rk4;

pub use adaptive::{Adaptive, AdaptiveSettings, Dense, EmbeddedPair, Interpolate, Observer, Start};
pub use dop853::Dop853;
pub use dopri5::Dopri5;
pub use rk4::rk4;

use nalgebra::SVector;
use thiserror::Error;

/// A state vector of `N` components.
pub type State<const N: usize> = SVector<f64, N>;

/// Why an integration stopped early; a numerical outcome the caller decides about, not a panic.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum IntegrationError {
    /// The step size fell below `h_min_s` while the error test still failed.
    #[error("step size fell below the minimum at t = {t_s:.6} s (the problem is too stiff or discontinuous)")]
    StepTooSmall { t_s: f64 },
    /// More than `max_steps` steps were needed.
    #[error("more than {max_steps} steps were needed (stopped at t = {t_s:.3} s)")]
    TooManySteps { t_s: f64, max_steps: usize },
    /// The right-hand side produced NaN or infinity.
    #[error("the state became non-finite at t = {t_s:.6} s")]
    NonFinite { t_s: f64 },
}

/// How a segment of integration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// The end time was reached.
    EndTime,
    /// The event function of this index crossed zero from above; the state is at the located
    /// crossing.
    Event(usize),
}

/// The end of an integration segment, with its work counters.
#[derive(Debug, Clone, Copy)]
pub struct Segment<const N: usize> {
    pub t_s: f64,
    pub y: State<N>,
    pub stop: Stop,
    pub steps_accepted: usize,
    pub steps_rejected: usize,
    pub rhs_evaluations: usize,
    /// The step size the controller proposes for a continuation from `t_s`, s.
    pub h_next_s: f64,
}
