//! The calibration searches: the drag form factor and specific impulse against the firing tables'
//! maximum range and the paper's maximum speed, and the groove lead against the paper's Case 6.
//!
//! The values they find are pasted into [`crate::rocket::calibration`] (where the numbers in force
//! and their targets live, with the rocket they build); the searches fly the rocket and run Monte
//! Carlo cases, so they belong here, above the flight and the dispersion. `tolplan calibrate` runs
//! them; a test checks that the values in force still meet their targets.

use std::sync::atomic::AtomicBool;

use crate::dispersion::{EvaluationError, EvaluationRequest, evaluate};
use crate::error::ValidationError;
use crate::flight::{AimError, Environment, FlightOptions, Scenario, ideal_flight_at_range, max_range};
use crate::math::solve1d::{Solve1dError, maximize, root};
use crate::quality::{Quality, QualityMix};
use crate::rocket::calibration::{
    CASE6_SIGMA_DRIFT_M, CASE6_SIGMA_RANGE_M, Calibration, MAX_RANGE_TARGET_M, MAX_SPEED_TARGET_M_S, REFERENCE_RANGE_M,
};
use crate::rocket::{Rocket, reference_design_with};

/// The scenario of the calibration: the default one (45° N, firing north, sea level, no wind,
/// rotating Earth). The paper names no site; north keeps the Earth's rotation out of the range.
pub fn calibration_scenario() -> Scenario {
    Scenario::default()
}

/// What the flight core gives with a calibration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationCheck {
    pub max_range_m: f64,
    pub max_range_qe_deg: f64,
    pub reference_qe_deg: f64,
    pub reference_max_speed_m_s: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    #[error(transparent)]
    Aim(#[from] AimError),
    #[error("the calibration search did not converge")]
    NoConvergence,
    #[error("the Case 6 run failed: {0}")]
    Spin(EvaluationError),
}

fn setup(c: &Calibration) -> Result<(Rocket, Environment), CalibrationError> {
    Ok((Rocket::new(reference_design_with(c))?, Environment::new(&calibration_scenario())?))
}

/// The maximum range with calibration `c`: (elevation, range).
fn max_range_of(c: &Calibration, opts: &FlightOptions) -> Result<(f64, f64), CalibrationError> {
    let (rocket, env) = setup(c)?;
    Ok(max_range(&rocket, &env, opts)?)
}

/// The maximum speed on the reference trajectory with calibration `c`: (elevation, speed).
fn reference_speed_of(c: &Calibration, opts: &FlightOptions) -> Result<(f64, f64), CalibrationError> {
    let (rocket, env) = setup(c)?;
    let flight = ideal_flight_at_range(&rocket, &env, REFERENCE_RANGE_M, opts)?;
    Ok((flight.qe_rad, flight.max_speed_m_s))
}

/// Flies the reference rocket with calibration `c` and reports the calibrated quantities.
pub fn check(c: &Calibration, opts: &FlightOptions) -> Result<CalibrationCheck, CalibrationError> {
    let (qe_max, range_max) = max_range_of(c, opts)?;
    let (qe_ref, speed) = reference_speed_of(c, opts)?;
    Ok(CalibrationCheck {
        max_range_m: range_max,
        max_range_qe_deg: qe_max.to_degrees(),
        reference_qe_deg: qe_ref.to_degrees(),
        reference_max_speed_m_s: speed,
    })
}

fn solved<T>(r: Result<T, Solve1dError<CalibrationError>>) -> Result<T, CalibrationError> {
    r.map_err(|e| match e {
        Solve1dError::Function(e) => e,
        Solve1dError::NoSolution => CalibrationError::NoConvergence,
    })
}

/// Solves for the drag form factor and the specific impulse together (they interact: both change the
/// maximum range and the burnout speed), by alternating one-dimensional root searches until neither
/// moves by more than 1e-6 relative (at most 8 rounds). The spin parameters are kept as given.
pub fn calibrate_flight_core(start: &Calibration, opts: &FlightOptions) -> Result<(Calibration, CalibrationCheck), CalibrationError> {
    let mut c = *start;
    for _ in 0..8 {
        let before = c;
        c.drag_form_factor =
            solved(root(|i| Ok(max_range_of(&Calibration { drag_form_factor: i, ..c }, opts)?.1 - MAX_RANGE_TARGET_M), 1.0, 2.0, 1e-7))?;
        c.specific_impulse_m_s = solved(root(
            |isp| Ok(reference_speed_of(&Calibration { specific_impulse_m_s: isp, ..c }, opts)?.1 - MAX_SPEED_TARGET_M_S),
            0.8 * before.specific_impulse_m_s,
            1.2 * before.specific_impulse_m_s,
            1e-4,
        ))?;
        let moved = ((c.drag_form_factor - before.drag_form_factor) / before.drag_form_factor).abs()
            + ((c.specific_impulse_m_s - before.specific_impulse_m_s) / before.specific_impulse_m_s).abs();
        if moved < 1e-6 {
            return Ok((c, check(&c, opts)?));
        }
    }
    Err(CalibrationError::NoConvergence)
}

/// Rockets and seed of the Case 6 run used to calibrate the spin.
pub const SPIN_CALIBRATION_SAMPLES: u64 = 1000;
pub const SPIN_CALIBRATION_SEED: u64 = 1;

/// What Case 6 gives with a calibration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinCheck {
    pub sigma_range_m: f64,
    pub sigma_drift_m: f64,
}

impl SpinCheck {
    /// The misfit: squared logarithmic errors of both standard deviations, summed.
    pub fn misfit(&self) -> f64 {
        (self.sigma_range_m / CASE6_SIGMA_RANGE_M).ln().powi(2) + (self.sigma_drift_m / CASE6_SIGMA_DRIFT_M).ln().powi(2)
    }
}

/// Flies Case 6 (the nozzle error alone at low quality) with calibration `c`.
pub fn check_spin(c: &Calibration, opts: &FlightOptions) -> Result<SpinCheck, CalibrationError> {
    let rocket = Rocket::new(reference_design_with(c))?;
    let req = EvaluationRequest {
        scenario: calibration_scenario(),
        mix: QualityMix::uniform(&rocket.characteristics, Quality::Perfect).with("nozzle", Quality::Low),
        samples: SPIN_CALIBRATION_SAMPLES,
        seed: SPIN_CALIBRATION_SEED,
    };
    let e = evaluate(&rocket, &req, opts, &|_| {}, &AtomicBool::new(false)).map_err(CalibrationError::Spin)?;
    Ok(SpinCheck { sigma_range_m: e.dispersion.range.sd_m, sigma_drift_m: e.dispersion.drift.sd_m })
}

/// Calibrates the groove lead against Case 6: the lead in [6, 40] m that minimises
/// [`SpinCheck::misfit`] (Brent). The fin cant is not identifiable from Case 6 (the thrust
/// misalignment acts in the first tenths of a second after the tube, when the groove's spin still
/// dominates: from 0.1° to 3° of cant Case 6's σ moves by 2 %), so it is kept as given.
pub fn calibrate_groove_lead(start: &Calibration, opts: &FlightOptions) -> Result<(Calibration, SpinCheck), CalibrationError> {
    let misfit = |lead: f64| check_spin(&Calibration { groove_lead_m: lead, ..*start }, opts).map(|s| -s.misfit());
    let (lead, _) = solved(maximize(misfit, 6.0, 40.0, 0.01))?;
    let c = Calibration { groove_lead_m: lead, ..*start };
    Ok((c, check_spin(&c, opts)?))
}
