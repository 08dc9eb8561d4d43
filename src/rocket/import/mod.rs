//! Imports of data kept in other tools' formats, as pure functions of the file's text (the callers
//! read the files). Each format is a module of its own: a motor's static-firing thrust curve from a
//! RASP `.eng` file ([`eng`]) or a two-column CSV ([`thrust_csv`]), both giving one
//! [`ThrustImport`] that [`apply_to`] puts into a design.

pub mod eng;
pub mod rocketpy;
pub mod thrust_csv;
mod thrust_import;

pub use thrust_import::{MAX_PROPELLANT_DIFFERENCE_PERCENT, PropellantMasses, ThrustImport, apply_to, propellant_masses};
