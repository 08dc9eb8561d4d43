//! Every calibrated number of the reference rocket, in one place, with its target.
//!
//! The paper calibrated the drag law's form factor to the firing tables' maximum range; public data
//! leave the motor's effective specific impulse and the spin (groove lead, fin cant) unknown too
//! (`rocket-data.md`). Only these are tuned. Everything else the paper reports about the ideal flight
//! (flight time, apex, impact speed at 13.7 km) is a prediction that the tests compare against.
//!
//! `tolplan calibrate` re-runs the search below and prints the values to paste here; a test checks
//! that the values here still meet their targets.

use crate::error::ValidationError;
use crate::flight::{AimError, Environment, FlightOptions, Scenario, ideal_flight_at_range, max_range};
use crate::rocket::{Rocket, RocketDesign, reference_design};
use crate::math::solve1d::{Solve1dError, root};

/// The calibrated parameters of the reference design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// Form factor i of the drag law (Cx0 = i·cx43). Target: [`MAX_RANGE_TARGET_M`].
    pub drag_form_factor: f64,
    /// Effective specific impulse, m/s. Target: [`MAX_SPEED_TARGET_M_S`] on the 13.7 km trajectory.
    pub specific_impulse_m_s: f64,
    /// Groove lead, m per turn. Placeholder from `rocket-data.md` §3 (10 rev/s at a 45 m/s exit);
    /// to be calibrated against the paper's Case 6 with the fin cant (issue 3).
    pub groove_lead_m: f64,
    /// Fin cant, degrees. Placeholder (`rocket-data.md` §2.1); to be calibrated with the groove lead.
    pub fin_cant_deg: f64,
}

/// The values in force, from `tolplan calibrate` (see the README for the run).
pub const REFERENCE: Calibration =
    Calibration { drag_form_factor: 1.444077, specific_impulse_m_s: 1982.828, groove_lead_m: 16.56, fin_cant_deg: 1.0 };

/// Maximum range of the ideal rocket, m (firing tables, `rocket-data.md` §6.1).
pub const MAX_RANGE_TARGET_M: f64 = 20_400.0;
/// Range of the paper's reference trajectory, m (paper §5).
pub const REFERENCE_RANGE_M: f64 = 13_700.0;
/// Maximum speed on the 13.7 km trajectory, m/s (paper §5).
pub const MAX_SPEED_TARGET_M_S: f64 = 702.0;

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
    Spin(String),
}

fn design_with(c: &Calibration) -> RocketDesign {
    let mut d = reference_design();
    d.aerodynamics.drag_form_factor = c.drag_form_factor;
    d.motor.specific_impulse_m_s = c.specific_impulse_m_s;
    d.launcher.groove_lead_m = c.groove_lead_m;
    d.aerodynamics.fin_cant_deg = c.fin_cant_deg;
    d
}

fn setup(c: &Calibration) -> Result<(Rocket, Environment), CalibrationError> {
    Ok((Rocket::new(design_with(c))?, Environment::new(&calibration_scenario())?))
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

/// Case 6 of the paper (nozzle error alone, low quality): σ_range and σ_drift, m, from Table 4's
/// prediction-interval half-widths divided by t(0.975, 999)·√(1 + 1/1000) = 1.9633.
pub const CASE6_SIGMA_RANGE_M: f64 = 116.5;
pub const CASE6_SIGMA_DRIFT_M: f64 = 66.2;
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
    use crate::dispersion::{EvaluationRequest, evaluate};
    use crate::quality::{MeanShifts, Quality, QualityMix};
    let rocket = Rocket::new(design_with(c))?;
    let req = EvaluationRequest {
        scenario: calibration_scenario(),
        mix: QualityMix { nozzle: Quality::Low, ..QualityMix::uniform(Quality::Perfect) },
        mean_shifts: MeanShifts::default(),
        samples: SPIN_CALIBRATION_SAMPLES,
        seed: SPIN_CALIBRATION_SEED,
    };
    let e = evaluate(&rocket, &req, opts, &|_| {}, &std::sync::atomic::AtomicBool::new(false))
        .map_err(|e| CalibrationError::Spin(e.to_string()))?;
    Ok(SpinCheck { sigma_range_m: e.dispersion.range.sd_m, sigma_drift_m: e.dispersion.drift.sd_m })
}

/// Calibrates the groove lead against Case 6: the lead in [6, 40] m that minimises
/// [`SpinCheck::misfit`] (Brent). The fin cant is not identifiable from Case 6 (the thrust
/// misalignment acts in the first tenths of a second after the tube, when the groove's spin still
/// dominates: from 0.1° to 3° of cant Case 6's σ moves by 2 %), so it is kept as given.
pub fn calibrate_groove_lead(start: &Calibration, opts: &FlightOptions) -> Result<(Calibration, SpinCheck), CalibrationError> {
    let misfit = |lead: f64| check_spin(&Calibration { groove_lead_m: lead, ..*start }, opts).map(|s| -s.misfit());
    let (lead, _) = crate::math::solve1d::maximize(misfit, 6.0, 40.0, 0.01).map_err(|e| match e {
        Solve1dError::Function(e) => e,
        Solve1dError::NoSolution => CalibrationError::NoConvergence,
    })?;
    let c = Calibration { groove_lead_m: lead, ..*start };
    Ok((c, check_spin(&c, opts)?))
}
