//! Generic numerics with no physics in them: piecewise-linear interpolation in a table and
//! one-dimensional root finding and maximisation. Both the rocket's tables and the flight use them,
//! so they sit below both.

mod piecewise_linear;
pub mod solve1d;

pub use piecewise_linear::interpolate;
