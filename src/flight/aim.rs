//! Laying the launcher: the quadrant elevation that puts the ideal rocket at a range, and the
//! maximum range over all elevations.

use thiserror::Error;

use super::fly::{Flight, FlightError, FlightOptions, fly};
use super::scenario::{Environment, MIN_QE_DEG};
use crate::math::solve1d::{Solve1dError, maximize, root};
use crate::rocket::{Imperfections, Rocket};

/// Elevation bracket searched for the maximum range, degrees.
const MAX_RANGE_BRACKET_DEG: (f64, f64) = (25.0, 70.0);

#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum AimError {
    #[error(transparent)]
    Flight(#[from] FlightError),
    #[error("the target range {} m is beyond the maximum range {max_range_m:.0} m", crate::error::Shown(target_m.round()))]
    BeyondMaxRange { target_m: f64, max_range_m: f64 },
    #[error("the target range {target_m:.0} m is shorter than the range at {MIN_QE_DEG}° elevation ({min_range_m:.0} m)")]
    BelowMinRange { target_m: f64, min_range_m: f64 },
    #[error("the elevation search did not converge")]
    NoConvergence,
}

fn lift(e: Solve1dError<FlightError>) -> AimError {
    match e {
        Solve1dError::Function(f) => AimError::Flight(f),
        Solve1dError::NoSolution => AimError::NoConvergence,
    }
}

fn ideal_range(rocket: &Rocket, env: &Environment, qe_rad: f64, opts: &FlightOptions) -> Result<f64, FlightError> {
    Ok(fly(rocket, &Imperfections::none(), env, qe_rad, opts)?.impact.range_m)
}

/// The maximum range of the ideal rocket: `(qe_rad, range_m)`, elevation to 1e-4°.
pub fn max_range(rocket: &Rocket, env: &Environment, opts: &FlightOptions) -> Result<(f64, f64), AimError> {
    let (lo, hi) = MAX_RANGE_BRACKET_DEG;
    maximize(|qe| ideal_range(rocket, env, qe, opts), lo.to_radians(), hi.to_radians(), 1e-4f64.to_radians()).map_err(lift)
}

/// The quadrant elevation, on the ascending branch, at which the ideal rocket lands at `range_m`,
/// to 1e-7 rad (about 1.4 mm of range at 13.7 km).
pub fn qe_for_range(rocket: &Rocket, env: &Environment, range_m: f64, opts: &FlightOptions) -> Result<f64, AimError> {
    let miss = |qe: f64| ideal_range(rocket, env, qe, opts).map(|r| r - range_m);
    let lo = MIN_QE_DEG.to_radians();
    let at_lo = miss(lo)?;
    if at_lo > 0.0 {
        return Err(AimError::BelowMinRange { target_m: range_m, min_range_m: at_lo + range_m });
    }
    // 40° lies below the maximum-range elevation of any plausible rocket; only if the target is
    // beyond it is the (costlier) maximum searched.
    let mut hi = 40f64.to_radians();
    if miss(hi)? < 0.0 {
        let (qe_max, r_max) = max_range(rocket, env, opts)?;
        if r_max < range_m {
            return Err(AimError::BeyondMaxRange { target_m: range_m, max_range_m: r_max });
        }
        hi = qe_max;
    }
    root(miss, lo, hi, 1e-7).map_err(lift)
}

/// Flies the ideal rocket at the elevation that puts it at `range_m`.
pub fn ideal_flight_at_range(rocket: &Rocket, env: &Environment, range_m: f64, opts: &FlightOptions) -> Result<Flight, AimError> {
    let qe = qe_for_range(rocket, env, range_m, opts)?;
    Ok(fly(rocket, &Imperfections::none(), env, qe, opts)?)
}
