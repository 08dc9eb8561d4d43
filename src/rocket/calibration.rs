//! Every calibrated number of the reference rocket in force, in one place, with its target.
//!
//! The paper calibrated the drag law's form factor to the firing tables' maximum range; public data
//! leave the motor's effective specific impulse and the spin (groove lead, fin cant) unknown too
//! (`docs/rocket-data.md`). Only these are tuned. Everything else the paper reports about the ideal flight
//! (flight time, apex, impact speed at 13.7 km) is a prediction that the tests compare against.
//!
//! The numbers live with the rocket because the reference design is built from them; the searches
//! that find them fly the rocket and run Monte Carlo cases, so they live with the paper
//! (`paper::calibration`). `tolplan calibrate` re-runs those searches and prints the values
//! to paste here; a test checks that the values here still meet their targets.

/// The calibrated parameters of the reference design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// Form factor i of the drag law (Cx0 = i·cx43). Target: [`MAX_RANGE_TARGET_M`].
    pub drag_form_factor: f64,
    /// Effective specific impulse, m/s. Target: [`MAX_SPEED_TARGET_M_S`] on the 13.7 km trajectory.
    pub specific_impulse_m_s: f64,
    /// Groove lead, m per turn. Target: the paper's Case 6 ([`CASE6_SIGMA_RANGE_M`],
    /// [`CASE6_SIGMA_DRIFT_M`]), with the fin cant kept as given.
    pub groove_lead_m: f64,
    /// Fin cant, degrees. Placeholder (`docs/rocket-data.md` §2.1): Case 6 cannot identify it.
    pub fin_cant_deg: f64,
}

/// The values in force, from `tolplan calibrate` (see the README for the run).
pub const REFERENCE: Calibration =
    Calibration { drag_form_factor: 1.444077, specific_impulse_m_s: 1982.828, groove_lead_m: 16.56, fin_cant_deg: 1.0 };

/// Maximum range of the ideal rocket, m (firing tables, `docs/rocket-data.md` §6.1).
pub const MAX_RANGE_TARGET_M: f64 = 20_400.0;
/// Range of the paper's reference trajectory, m (paper §5).
pub const REFERENCE_RANGE_M: f64 = 13_700.0;
/// Maximum speed on the 13.7 km trajectory, m/s (paper §5).
pub const MAX_SPEED_TARGET_M_S: f64 = 702.0;

/// Case 6 of the paper (nozzle error alone, low quality): σ_range and σ_drift, m, from Table 4's
/// prediction-interval half-widths divided by t(0.975, 999)·√(1 + 1/1000) = 1.9633.
pub const CASE6_SIGMA_RANGE_M: f64 = 116.5;
pub const CASE6_SIGMA_DRIFT_M: f64 = 66.2;
