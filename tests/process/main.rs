//! tolplan as a program: the command line, the server's sockets and flags against the built
//! binary, the page in a real browser, schemathesis against the served spec, and the source's
//! layering. One test binary (see docs/testing.md): `cargo test --release --test process`.

#[path = "../common/mod.rs"]
mod common;

mod architecture;
mod browser;
mod browser_capability;
mod browser_editor;
mod browser_report;
mod calibrate_cli;
mod capability_cli;
mod cli;
mod connections;
mod import_motor_cli;
mod readme_examples;
mod schemathesis;
