//! The command line: argument parsing (clap) and the commands. `main.rs` only calls [`run`].

mod calibrate;
mod capability;
mod db_flags;
mod evaluate;
mod firing_table;
mod goal_run;
mod import_motor;
mod migrate;
mod optimize;
mod paper;
mod prune;
mod reoptimize;
mod sensitivities;
mod serve;
mod sheet;
mod trajectory;
mod worker;

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};
use serde::de::DeserializeOwned;
use thiserror::Error;

/// An error a command reports to the user: one line, then a non-zero exit.
#[derive(Debug, Error)]
pub enum CliError {
    #[error("{0}")]
    Invalid(#[from] tolplan::error::ValidationError),
    #[error("cannot read {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("cannot write {path}: {message}")]
    Write { path: PathBuf, message: String },
    #[error("{path}: not a valid document: {source}")]
    Parse { path: PathBuf, source: serde_json::Error },
    #[error("{0}")]
    Failed(String),
    /// `optimize` found no mix that meets the target (its answer, the smallest area, is printed).
    #[error("no mix meets the target of {target_area_m2:.0} m² (the smallest area is {smallest_area_m2:.0} m²)")]
    NoMixMeetsTarget { target_area_m2: f64, smallest_area_m2: f64 },
    /// `optimize --require` found no mix that meets every requirement (its answer is printed).
    #[error("no mix meets every requirement (the best reaches {worst_ratio:.3} of its worst limit)")]
    NoMixMeetsSheet { worst_ratio: f64 },
}

/// The exit status of each outcome: 0 done, 1 an error (bad input, a file, a failed run), 2 a
/// command line clap cannot parse (clap's own), 3 `optimize` with no mix meeting the target.
impl CliError {
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::NoMixMeetsTarget { .. } | CliError::NoMixMeetsSheet { .. } => EXIT_NO_MIX,
            _ => 1,
        }
    }
}

/// The exit status of `optimize` when no mix meets the target.
pub const EXIT_NO_MIX: u8 = 3;

/// The exit statuses of [`CliError::exit_code`] (and clap's 2), as `tolplan --help` lists them so
/// a script can tell "no plan" from "broken" without reading the source.
const EXIT_CODES_HELP: &str = "Exit status:
  0  done
  1  an error: bad input (one line on stderr naming the flag and the rule), a file that cannot be
     read or written, a failed run
  2  a command line that does not parse (clap's)
  3  optimize found no mix that meets the target or the requirement sheet (its answer is printed first)";

/// `--version`: the program's version and the model version its results are stored under (a
/// result of another model version is not reused).
static VERSION: std::sync::LazyLock<String> =
    std::sync::LazyLock::new(|| format!("{} (model {})", env!("CARGO_PKG_VERSION"), tolplan::planning::MODEL_VERSION));

#[derive(Debug, Parser)]
#[command(
    name = "tolplan",
    version = VERSION.as_str(),
    about = "Tolerance allocation for rocket manufacturing: quality mix -> impact dispersion -> cheapest mix",
    after_help = EXIT_CODES_HELP
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the planning service: the HTTP API under /api and the page at /.
    Serve(serve::Args),
    /// Run jobs only, for a `serve --workers 0` on the same database (PostgreSQL past one machine).
    Worker(worker::Args),
    /// Fly the ideal rocket and report its trajectory (flight time, apex, speeds, impact).
    Trajectory(trajectory::Args),
    /// Monte Carlo dispersion of one quality mix.
    Evaluate(evaluate::Args),
    /// The cheapest quality mix that meets a target dispersion area, proved optimal.
    Optimize(optimize::Args),
    /// The impact's derivatives with respect to each characteristic, and the linear surface's
    /// linearity check.
    Sensitivities(sensitivities::Args),
    /// The capability of measured parts (Cp, Cpk, Pp, Ppk with intervals, normality, stability)
    /// from a CSV or JSON file.
    Capability(capability::Args),
    /// Put a static-firing thrust curve (RASP .eng or CSV) into a design's motor: its burn time,
    /// shape and impulse, checked against the design's propellant mass.
    ImportMotor(import_motor::Args),
    /// Print a synthetic measurement set (wide CSV) for the eight-characteristic example: made-up
    /// parts from stated processes, one off-centre, one skewed, one that shifts halfway.
    SynthesizeMeasurements(capability::SynthesizeArgs),
    /// Re-solve every stored goal whose inputs changed since its last solution (for cron).
    Reoptimize(reoptimize::Args),
    /// Create the database if missing and apply this version's migrations (as `serve` does at
    /// start), for workers and cron jobs, which never do.
    Migrate(migrate::Args),
    /// Drop the impacts of evaluations no goal refers to and nobody used for --keep-days, their
    /// statistics kept (as `serve` does hourly); report what was dropped.
    Prune(prune::Args),
    /// The paper's nine cases and DOE with our model, beside the published figures.
    Paper(paper::Args),
    /// Print the built-in reference rocket design as JSON (a starting point for your own design).
    Design {
        /// Print the design format's JSON Schema instead (every field's meaning, unit and range; the
        /// service serves it at /api/schemas/design.json).
        #[arg(long)]
        schema: bool,
    },
    /// Re-run the calibration of the flight core (drag form factor, specific impulse) and compare
    /// it with the values in force; or, with --firing-table, fit a design's drag form factor and
    /// specific impulse to your own firing table.
    Calibrate(calibrate::Args),
    /// Print the firing table a design flies (elevation, range, time of flight, burn-out speed) as
    /// the CSV `calibrate --firing-table` reads.
    FiringTable(firing_table::Args),
}

/// The log of the long-running commands (`serve`, `worker`): to stderr, `RUST_LOG` or info, with
/// colour only on a terminal (a log file or a pipe gets plain text).
fn init_log() {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info,sqlx=warn".into()))
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Serve(args) => serve::run(&args),
        Command::Worker(args) => worker::run(&args),
        Command::Trajectory(args) => trajectory::run(&args),
        Command::Evaluate(args) => evaluate::run(&args),
        Command::Paper(args) => paper::run(&args),
        Command::Optimize(args) => optimize::run(&args),
        Command::Reoptimize(args) => reoptimize::run(&args),
        Command::Migrate(args) => migrate::run(&args),
        Command::Prune(args) => prune::run(&args),
        Command::Sensitivities(args) => sensitivities::run(&args),
        Command::Capability(args) => capability::run(&args),
        Command::SynthesizeMeasurements(args) => capability::synthesize(&args),
        Command::ImportMotor(args) => import_motor::run(&args),
        Command::Design { schema } => {
            let json = if schema {
                serde_json::to_string_pretty(&tolplan::rocket::schema::design_schema())
            } else {
                serde_json::to_string_pretty(&tolplan::rocket::reference_design())
            }
            .map_err(|e| CliError::Failed(e.to_string()))?;
            println!("{json}");
            Ok(())
        }
        Command::Calibrate(args) => calibrate::run(&args),
        Command::FiringTable(args) => firing_table::run(&args),
    }
}

/// Reads and parses a JSON document; unknown fields and wrong types are named by serde's message.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T, CliError> {
    let text = std::fs::read_to_string(path).map_err(|source| CliError::Read { path: path.to_owned(), source })?;
    serde_json::from_str(&text).map_err(|source| CliError::Parse { path: path.to_owned(), source })
}

/// A mix in the design's order of its characteristics: `warhead=SQ,nozzle=HQ`.
pub(crate) fn mix_text(rocket: &tolplan::rocket::Rocket, m: &std::collections::BTreeMap<String, String>) -> String {
    rocket.characteristics.iter().filter_map(|c| m.get(&c.name).map(|l| format!("{}={l}", c.name))).collect::<Vec<_>>().join(",")
}
