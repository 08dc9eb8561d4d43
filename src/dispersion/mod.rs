//! Dispersion: the Monte Carlo runner over imperfect rockets and the statistics of their impacts
//! (paper §3, §5).

pub mod runner;
pub mod stats;

pub use runner::{ImpactSample, McError, MonteCarlo, run};
pub use stats::{AxisStats, Dispersion, StatsError, dispersion};
