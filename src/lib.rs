//! tolplan: from manufacturing quality to rocket impact dispersion to the cheapest tolerance mix.
//!
//! The method is Trzun, Vrdoljak & Cajner, *The Effect of Manufacturing Quality on Rocket
//! Precision*: manufacturing errors change an imperfect rocket's mass properties and geometry
//! ([`rocket`]); the G6DOF model flies it ([`flight`], integrated by [`integrate`]); a Monte Carlo
//! over many rockets gives the dispersion.

pub mod allocation;
pub mod capability;
pub mod cost;
pub mod dispersion;
pub mod error;
pub mod flight;
pub mod integrate;
pub mod math;
pub mod paper;
pub mod planning;
pub mod quality;
pub mod rocket;
pub mod runtime;
pub mod service;
pub mod store;
