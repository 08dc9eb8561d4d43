//! `tolplan calibrate`: re-run the flight core's calibration and compare it with the values in
//! force; or, with `--firing-table`, fit a design's drag form factor and specific impulse to the
//! engineer's own firing table.

use std::path::PathBuf;

use tolplan::flight::FlightOptions;
use tolplan::paper::calibration;
use tolplan::paper::firing_table::{self, FiringTable, FiringTableFit, Residual};
use tolplan::rocket::RocketDesign;
use tolplan::rocket::calibration::{self as values, REFERENCE};

use super::{CliError, read_json};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Calibrate the groove lead against the paper's Case 6 instead (1000-rocket runs, about a
    /// minute).
    #[arg(long, conflicts_with = "firing_table")]
    spin: bool,
    /// Fit the design's drag form factor and specific impulse to this firing table instead (CSV
    /// with a header: elevation_deg,range_m and optionally time_of_flight_s, burnout_speed_m_s).
    #[arg(long, value_name = "FILE")]
    firing_table: Option<PathBuf>,
    /// With --firing-table: the design to calibrate (JSON, see `tolplan design`); the reference
    /// rocket if absent.
    #[arg(long, value_name = "FILE", requires = "firing_table")]
    design: Option<PathBuf>,
    /// With --firing-table: print the fit as one JSON object (the API's `fit`).
    #[arg(long, requires = "firing_table")]
    json: bool,
    /// With --firing-table: write the calibrated design (JSON) to this file.
    #[arg(long, value_name = "FILE", requires = "firing_table")]
    out: Option<PathBuf>,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    if let Some(table) = &args.firing_table {
        return run_table(args, table);
    }
    if args.spin {
        return run_spin();
    }
    let opts = FlightOptions { rtol: 1e-8, atol: 1e-7, ..Default::default() };
    let fail = |e: &dyn std::fmt::Display| CliError::Failed(e.to_string());
    let current = calibration::check(&REFERENCE, &opts).map_err(|e| fail(&e))?;
    let (found, check) = calibration::calibrate_flight_core(&REFERENCE, &opts).map_err(|e| fail(&e))?;
    println!(
        "targets: maximum range {} m; maximum speed {} m/s at {} m",
        values::MAX_RANGE_TARGET_M,
        values::MAX_SPEED_TARGET_M_S,
        values::REFERENCE_RANGE_M
    );
    println!(
        "in force:   drag_form_factor {:.6}  specific_impulse_m_s {:.3}  ->  max range {:.1} m at {:.3} deg, max speed {:.2} m/s",
        REFERENCE.drag_form_factor,
        REFERENCE.specific_impulse_m_s,
        current.max_range_m,
        current.max_range_qe_deg,
        current.reference_max_speed_m_s
    );
    println!(
        "calibrated: drag_form_factor {:.6}  specific_impulse_m_s {:.3}  ->  max range {:.1} m at {:.3} deg, max speed {:.2} m/s",
        found.drag_form_factor, found.specific_impulse_m_s, check.max_range_m, check.max_range_qe_deg, check.reference_max_speed_m_s
    );
    println!("(paste the calibrated values into src/rocket/calibration.rs, REFERENCE)");
    Ok(())
}

fn run_spin() -> Result<(), CliError> {
    let opts = FlightOptions::default();
    let fail = |e: &dyn std::fmt::Display| CliError::Failed(e.to_string());
    let current = calibration::check_spin(&REFERENCE, &opts).map_err(|e| fail(&e))?;
    let (found, check) = calibration::calibrate_groove_lead(&REFERENCE, &opts).map_err(|e| fail(&e))?;
    println!(
        "target: Case 6 (nozzle LQ alone), sigma range {} m, sigma drift {} m ({} rockets, seed {})",
        values::CASE6_SIGMA_RANGE_M,
        values::CASE6_SIGMA_DRIFT_M,
        calibration::SPIN_CALIBRATION_SAMPLES,
        calibration::SPIN_CALIBRATION_SEED
    );
    println!(
        "in force:   groove_lead_m {:.3}  fin_cant_deg {}  ->  sigma range {:.1} m, sigma drift {:.1} m",
        REFERENCE.groove_lead_m, REFERENCE.fin_cant_deg, current.sigma_range_m, current.sigma_drift_m
    );
    println!(
        "calibrated: groove_lead_m {:.3}  fin_cant_deg {}  ->  sigma range {:.1} m, sigma drift {:.1} m",
        found.groove_lead_m, found.fin_cant_deg, check.sigma_range_m, check.sigma_drift_m
    );
    println!("(paste the calibrated lead into src/rocket/calibration.rs, REFERENCE, then re-run `tolplan calibrate`)");
    Ok(())
}

/// `--firing-table`: the fit of the design to the table, printed or as JSON, and the calibrated
/// design written with `--out`.
fn run_table(args: &Args, path: &PathBuf) -> Result<(), CliError> {
    let design: RocketDesign = match &args.design {
        Some(p) => read_json(p)?,
        None => tolplan::rocket::reference_design(),
    };
    let text = std::fs::read_to_string(path).map_err(|source| CliError::Read { path: path.clone(), source })?;
    let table = FiringTable::from_csv(&text)?;
    let calibrated = firing_table::calibrate(&design, &table)?;
    if let Some(out) = &args.out {
        let json = serde_json::to_string_pretty(&calibrated.design).map_err(|e| CliError::Failed(e.to_string()))?;
        std::fs::write(out, json + "\n").map_err(|e| CliError::Write { path: out.clone(), message: e.to_string() })?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&calibrated.fit).map_err(|e| CliError::Failed(e.to_string()))?);
    } else {
        print_fit(&design.name, &table, &calibrated.fit);
        if let Some(out) = &args.out {
            println!("calibrated design written to {} (named {:?})", out.display(), calibrated.design.name);
        }
    }
    Ok(())
}

fn print_fit(name: &str, table: &FiringTable, fit: &FiringTableFit) {
    let e = table.elevations_deg();
    println!(
        "{name}: {} points at {} elevations ({}–{}°), {} observations, 2 parameters ({} degrees of freedom)",
        table.points().len(),
        e.len(),
        e[0],
        e[e.len() - 1],
        fit.observations,
        fit.degrees_of_freedom
    );
    println!(
        "converged in {} iterations ({} flights); rms relative residual {:.2e}; correlation of the two {:.3}",
        fit.iterations, fit.flights, fit.rms.relative, fit.correlation
    );
    println!("{:<32} {:>12} {:>12} {:>27}", "parameter", "start", "fitted", "95 % interval");
    for p in &fit.parameters {
        let interval = p.interval_95.map_or("cannot be estimated".to_string(), |[lo, hi]| format!("{lo:.6} – {hi:.6}"));
        println!("{:<32} {:>12.6} {:>12.6} {:>27}", p.name, p.start, p.value, interval);
    }
    if let Some(note) = &fit.interval_note {
        println!("({note})");
    }
    println!("{:<9} {:>9}  {:<18} {:>12} {:>12} {:>11}", "row", "elevation", "quantity", "observed", "fitted", "difference");
    let line = |row: &str, e: f64, what: &str, r: &Residual| {
        println!("{row:<9} {e:>9.3}  {what:<18} {:>12.3} {:>12.3} {:>+11.3}", r.observed, r.fitted, r.difference);
    };
    for p in &fit.points {
        line(&p.row, p.elevation_deg, "range_m", &p.range_m);
        if let Some(r) = &p.time_of_flight_s {
            line(&p.row, p.elevation_deg, "time_of_flight_s", r);
        }
        if let Some(r) = &p.burnout_speed_m_s {
            line(&p.row, p.elevation_deg, "burnout_speed_m_s", r);
        }
    }
    let mut rms = vec![format!("range {:.3} m", fit.rms.range_m)];
    rms.extend(fit.rms.time_of_flight_s.map(|v| format!("time of flight {v:.3} s")));
    rms.extend(fit.rms.burnout_speed_m_s.map(|v| format!("burn-out speed {v:.3} m/s")));
    println!("rms residual: {}", rms.join(", "));
    println!("spin: {}", fit.spin);
}
