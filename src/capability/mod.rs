//! Process capability from the engineer's own measurements: measurement sets read and checked
//! ([`data`]), the capability figures with their intervals ([`stats`]), the checks that say what
//! the figures can be trusted for ([`checks`]), the report of a set ([`report`]), the area of a
//! lot made by a measured process with its uncertainty ([`propagate`]), and the synthetic sets of
//! the examples ([`synthetic`]).

pub mod checks;
pub mod data;
pub mod mix;
pub mod propagate;
pub mod report;
pub mod stats;
pub mod synthetic;
