//! `tolplan calibrate`: re-run the flight core's calibration and compare it with the values in force.

use tolplan::flight::FlightOptions;
use tolplan::paper::calibration;
use tolplan::rocket::calibration::{self as values, REFERENCE};

use super::CliError;

pub fn run(spin: bool) -> Result<(), CliError> {
    if spin {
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
