//! Dispersion: the Monte Carlo runner over imperfect rockets and the statistics of their impacts
//! (paper §3, §5).

pub mod doe;
pub mod evaluate;
pub mod runner;
pub mod stats;
pub mod surface;
pub mod svg;

pub use evaluate::{Evaluation, EvaluationError, EvaluationRequest, MAX_SAMPLES, MIN_SAMPLES, evaluate, lay};
pub use runner::{ImpactSample, McError, MonteCarlo, run};
pub use stats::{AxisStats, Dispersion, StatsError, dispersion};
