//! The numerics: the flight model against closed forms and the paper, the manufacturing errors,
//! the characteristics' physics, the Monte Carlo engine and its statistics against long runs, the
//! dispersion surfaces and their checks, and the allocation's optimum. One test binary (see
//! docs/testing.md): `cargo test --release --test numerics`.

#[path = "../common/mod.rs"]
mod common;

mod aero_geometry;
mod allocation_property;
mod capability_coverage;
mod capability_propagation;
mod capability_reference;
mod characteristic_draws;
mod characteristic_physics;
mod control_variate;
mod design_json;
mod earth_and_wind;
mod error_paths;
mod firing_table_fit;
mod linear_check;
mod monte_carlo;
mod optimum;
mod other_dispersions;
mod paper_cases;
mod parts_fit;
mod physics_closed_form;
mod qmc;
mod reference_rocket;
mod requirement_property;
mod requirement_sheet;
mod rocketpy_import;
mod statistics_coverage;
mod stats_reference;
mod thrust_import;
mod thrust_offset;
