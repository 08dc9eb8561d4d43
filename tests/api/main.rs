//! The service through its HTTP API (and the store under it): submissions, goals, cost tables,
//! races, crashes of the server between any two commits, conventions, refusals, the served spec.
//! Every test here runs on SQLite and, in `.ci/run`'s second pass, on PostgreSQL
//! (`TOLPLAN_TEST_BACKEND=postgres cargo test --release --test api`). One test binary (see
//! docs/testing.md).

#[path = "../common/mod.rs"]
mod common;

mod api_docs;
mod calibrations;
mod controlled_estimates;
mod cost_csv;
mod crash_resolve;
mod design_preview;
mod eight_characteristics;
mod fair_claims;
mod faults;
mod http_conventions;
mod impact_batches;
mod imports;
mod large_results;
mod linear_surface;
mod measured_goals;
mod measurement_sets;
mod one_workflow;
mod openapi;
mod passwords;
mod postgres;
mod pure_reads;
mod races;
mod refusals;
mod reoptimize;
mod retention;
mod service;
mod service_crash;
mod sheet_goals;
mod sized_confirmation;
mod stored_records;
mod strict_input;
mod worker_wake;
