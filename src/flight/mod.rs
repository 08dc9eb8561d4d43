//! Flight: the atmosphere, aerodynamics, motor, frames and Earth; the G6DOF right-hand side
//! (`model`); the driver that integrates a flight (`fly`); and aiming (`aim`).

pub mod aero;
pub mod aim;
pub mod atmosphere;
pub mod earth;
pub mod fly;
pub mod frames;
pub mod model;
pub mod motor;
pub mod nonrolling;
pub mod scenario;
pub mod trig;

pub use aim::{AimError, ideal_flight_at_range, max_range, qe_for_range};
pub use earth::EarthModel;
pub use fly::{Flight, FlightError, FlightOptions, Impact, Method, TrajectoryPoint, fly};
pub use scenario::{Aim, Environment, Scenario, Wind};
