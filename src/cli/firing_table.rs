//! `tolplan firing-table`: the firing table a design flies (range, time of flight and burn-out speed
//! at each elevation, in the calibration's scenario), as the CSV `tolplan calibrate --firing-table`
//! reads: to try a calibration on a table whose answer is known, or to compare a design with
//! rounds fired.

use std::path::PathBuf;

use tolplan::error::{Shown, ValidationError};
use tolplan::flight::scenario::{MAX_QE_DEG, MIN_QE_DEG};
use tolplan::paper::firing_table::{predict_table, to_csv};
use tolplan::rocket::RocketDesign;

use super::{CliError, read_json};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The design (JSON, see `tolplan design`); the reference rocket if absent.
    #[arg(long, value_name = "FILE")]
    design: Option<PathBuf>,
    /// The quadrant elevations, degrees, comma-separated.
    #[arg(long, value_name = "DEG,...", value_delimiter = ',', required = true, allow_negative_numbers = true)]
    elevations_deg: Vec<f64>,
    /// Round as a firing table prints: ranges to the metre, times to 0.1 s, speeds to 0.1 m/s.
    #[arg(long)]
    rounded: bool,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    if let Some(e) = args.elevations_deg.iter().find(|e| !(e.is_finite() && (MIN_QE_DEG..=MAX_QE_DEG).contains(*e))) {
        return Err(ValidationError::new(
            "--elevations-deg",
            format!("each must be from {MIN_QE_DEG}° to {MAX_QE_DEG}°, the elevations tolplan lays a launcher at (got {})", Shown(*e)),
        )
        .into());
    }
    let design: RocketDesign = match &args.design {
        Some(p) => read_json(p)?,
        None => tolplan::rocket::reference_design(),
    };
    let mut points = predict_table(&design, &args.elevations_deg)?;
    if args.rounded {
        // Divided by the power of ten, not multiplied by a step, so that 18.7 prints as 18.7.
        let to = |v: f64, decimals: i32| (v * 10f64.powi(decimals)).round() / 10f64.powi(decimals);
        for p in &mut points {
            p.range_m = to(p.range_m, 0);
            p.time_of_flight_s = p.time_of_flight_s.map(|t| to(t, 1));
            p.burnout_speed_m_s = p.burnout_speed_m_s.map(|v| to(v, 1));
        }
    }
    print!("{}", to_csv(&points));
    Ok(())
}
