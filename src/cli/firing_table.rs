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
    print!("{}", to_csv(&predict_table(&design, &args.elevations_deg)?));
    Ok(())
}
