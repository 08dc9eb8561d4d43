//! Tolerance allocation: the cheapest quality mix that meets a target dispersion area, with proof
//! (docs/design.md, "Allocation").

pub mod budget;
pub mod conic;
pub mod curve;
pub mod exhaustive;
pub mod flown;
pub mod goal;
mod json;
pub mod plan;
pub mod problem;
pub mod requirements;
pub mod search;
pub mod synthetic;

pub use problem::{Choice, Level, Limit, Measure, Mix, Problem, Term, Variances};
