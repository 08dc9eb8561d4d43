//! `tolplan import-motor`: a static-firing thrust curve (RASP `.eng` or CSV) put into a design's
//! motor, with the curve's summary and the propellant masses compared.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Serialize;
use tolplan::error::ValidationError;
use tolplan::rocket::import::{self, PropellantMasses, ThrustImport};
use tolplan::rocket::{Motor, Rocket, RocketDesign};

use super::{CliError, read_json};

#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("curve").required(true).args(["eng", "thrust_csv"])))]
pub struct Args {
    /// The rocket design (JSON, see `tolplan design`) whose motor takes the curve.
    #[arg(long, value_name = "FILE")]
    design: PathBuf,
    /// The thrust curve as a RASP .eng file (header, then `time_s thrust_n` a line).
    #[arg(long, value_name = "FILE")]
    eng: Option<PathBuf>,
    /// The thrust curve as CSV: `time_s,thrust_n` a row, with an optional header row.
    #[arg(long, value_name = "FILE")]
    thrust_csv: Option<PathBuf>,
    /// Write the design with the new motor here; without it the design goes to stdout and the
    /// summary to stderr.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// The summary as one JSON object: the import, the motor written and the masses compared.
    #[arg(long)]
    json: bool,
}

/// The JSON summary of `--json`: the import's fields, then the motor block written and the masses.
#[derive(Debug, Serialize)]
struct Report<'a> {
    #[serde(flatten)]
    import: &'a ThrustImport,
    motor: &'a Motor,
    propellant: PropellantMasses,
}

/// The curve in the file `path`, read in its format; a refusal names the flag, the file and the line.
fn read_curve(flag: &str, path: &Path, csv: bool) -> Result<ThrustImport, CliError> {
    let text = std::fs::read_to_string(path).map_err(|source| CliError::Read { path: path.to_owned(), source })?;
    let name = path.file_stem().map_or_else(|| "thrust curve".to_string(), |s| s.to_string_lossy().into_owned());
    let parsed = if csv { import::thrust_csv::parse(&text, &name) } else { import::eng::parse(&text) };
    parsed.map_err(|e| ValidationError::new(format!("{flag} {}, {}", path.display(), e.field), e.rule).into())
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let design: RocketDesign = read_json(&args.design)?;
    let curve = match (&args.eng, &args.thrust_csv) {
        (Some(path), _) => read_curve("--eng", path, false)?,
        (None, Some(path)) => read_curve("--thrust-csv", path, true)?,
        (None, None) => return Err(ValidationError::new("--eng", "give the curve: --eng FILE or --thrust-csv FILE").into()),
    };
    let applied = import::apply_to(&design, &curve)?;
    // The new motor must still fly the design out of its tube and stay stable: checked as a stored
    // design is.
    let rocket = Rocket::new(applied)?;
    let masses = import::propellant_masses(&design, &curve);
    let fail = |e: &dyn std::fmt::Display| CliError::Failed(e.to_string());
    let summary = if args.json {
        let report = Report { import: &curve, motor: &rocket.design.motor, propellant: masses };
        format!("{}\n", serde_json::to_string_pretty(&report).map_err(|e| fail(&e))?)
    } else {
        summary_text(&curve, &masses, &design.motor, &rocket.design.motor)
    };
    let json = serde_json::to_string_pretty(&rocket.design).map_err(|e| fail(&e))?;
    match &args.out {
        Some(path) => {
            std::fs::write(path, format!("{json}\n")).map_err(|e| CliError::Write { path: path.clone(), message: e.to_string() })?;
            print!("{summary}");
            if !args.json {
                println!("wrote the design with this motor to {}", path.display());
            }
        }
        None => {
            eprint!("{summary}");
            let mut out = std::io::stdout().lock();
            writeln!(out, "{json}").map_err(|e| fail(&e))?;
        }
    }
    Ok(())
}

/// The summary as the engineer reads it: the curve's figures, the masses side by side, the
/// specific impulse before and after.
fn summary_text(curve: &ThrustImport, masses: &PropellantMasses, before: &Motor, after: &Motor) -> String {
    let mut s = format!("{}\n", curve.name);
    let added = if curve.leading_zero_added { " (and the ignition point 0 s, 0 N put first, as RocketPy and OpenRocket do)" } else { "" };
    s += &format!("  points               {:>10}{added}\n", curve.points);
    s += &format!("  burn time            {:>10.3} s     (the last point's time; was {:.3} s)\n", curve.burn_time_s, before.burn_time_s);
    s += &format!("  total impulse        {:>10.1} N·s   (trapezoid rule over the points)\n", curve.total_impulse_n_s);
    s += &format!("  average thrust       {:>10.1} N\n", curve.average_thrust_n);
    s += &format!("  maximum thrust       {:>10.1} N\n", curve.max_thrust_n);
    match (masses.file_kg, masses.difference_percent) {
        (Some(file_kg), Some(diff)) => {
            s += &format!(
                "  propellant mass      {file_kg:>10.3} kg in the file, {:.3} kg in the design ({diff:+.2} %, at most ±{} %)\n",
                masses.design_kg, masses.max_difference_percent
            );
        }
        _ => s += &format!("  propellant mass      {:>10.3} kg in the design (the file states none)\n", masses.design_kg),
    }
    s += &format!(
        "  specific impulse     {:>10.1} m/s   (impulse / the design's propellant; was {:.1} m/s)\n",
        after.specific_impulse_m_s, before.specific_impulse_m_s
    );
    s
}
