//! Flight: the atmosphere, frames and Earth; the G6DOF right-hand side (`model`); the driver that
//! integrates a flight (`fly`); and aiming (`aim`). The rocket's aerodynamic table and thrust curve
//! belong to [`crate::rocket`]: the flight imports the rocket, never the reverse.

pub mod aim;
pub mod atmosphere;
pub mod earth;
pub mod fly;
pub mod frames;
pub mod model;
pub mod nonrolling;
pub mod scenario;
pub mod trig;

pub use aim::{AimError, ideal_flight_at_range, max_range, qe_for_range};
pub use earth::EarthModel;
pub use fly::{Flight, FlightError, FlightOptions, Impact, Method, TrajectoryPoint, fly};
pub use scenario::{Aim, Environment, OTHER_DISPERSIONS, OtherDispersions, Scenario, Wind};
