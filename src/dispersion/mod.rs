//! Dispersion: the Monte Carlo runner over imperfect rockets and the statistics of their impacts
//! (paper §3, §5). [`pipeline::Prepared`] is the one way to run an evaluation; [`evaluate`] runs
//! it whole.

pub mod doe;
mod error;
mod evaluate;
pub mod limits;
pub mod linear;
pub mod pipeline;
mod request;
pub mod runner;
pub mod sequential;
pub mod stats;
pub mod surface;

pub use error::EvaluationError;
pub use evaluate::{Evaluation, evaluate};
pub use pipeline::{EvaluationResult, Prepared, lay};
pub use request::{EvaluationRequest, MAX_SAMPLES, MIN_SAMPLES};
pub use runner::{ErrorDraw, ImpactSample, McError, MonteCarlo, OtherDraws, imperfections, run};
pub use stats::{AxisStats, Dispersion, StatsError, dispersion};
