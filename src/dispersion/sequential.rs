//! Runs sized by the precision they need: a run of at most `samples` rockets that stops at the
//! first check whose 95 % interval of the paper's area is narrow enough (issue 29, item 2).
//!
//! **The checks** are at 100 rockets and then each about a quarter more, on multiples of
//! [`CHECK_STEP`] ([`check_points`]): 100, 150, 200, 250, 350, 450, 600, 750, 950, … A run is
//! cut into batches of [`CHECK_STEP`] so that every check is where a batch ends, and the check
//! at n reads the first n impacts only. Where the run stops is therefore a function of its
//! request alone (the impacts depend only on seed and sample), whatever the thread count, the
//! number of workers or the order their batches are committed in. Geometric spacing bounds the
//! checks of a run of N at O(log N), each O(n), so a run whose precision is out of reach costs a
//! few of its own results; the price is up to a quarter more rockets than the precision needed.
//!
//! **The interval** is the one the result states: the control-variate interval where the run
//! has a control and it was used ([`super::stats::control`]), else the plain one. Its width is
//! measured as the relative half-width (hi − lo) / (2 · area).
//!
//! **The first check at 100**: the controlled interval's coverage is measured at 100 rockets
//! (`tests/numerics/control_variate.rs`); below that the jackknife's t with n − 6 degrees of
//! freedom is less tested. Stopping at the first narrow-enough check also biases the coverage
//! towards the run's luckier prefixes; on the reference design the controlled interval at 100 is
//! far inside the default ([`DEFAULT_PRECISION`]), so runs stop at the first check and the
//! coverage is the fixed-size one.

use super::linear::LinearPredictor;
use super::{EvaluationError, EvaluationResult, Prepared};

/// The first check, rockets.
pub const FIRST_CHECK: u64 = 100;
/// The checks' grid, rockets: every check is a multiple of it, and such a run's batches are this
/// size.
pub const CHECK_STEP: u64 = 50;

/// The default precision of a goal's confirming run: the relative half-width of the 95 %
/// interval of the paper's area that 1000 plain rockets give when the impacts are bivariate
/// normal. The area is ∝ √det Σ, and the sampling variance of ln √det S from n normal pairs is
/// 1/n to first order, so the interval is exp(±1.96/√1000) = ×(1 ± 0.062). (The measured plain
/// intervals of 1000 flown rockets are ±7.7 to ±8.5 %, their tails being heavier: the default is
/// narrower than what a 1000-rocket confirming run gave.)
pub const DEFAULT_PRECISION: f64 = 0.062;

/// The checks of a run of at most `samples` rockets, below `samples` (which ends the run anyway):
/// [`FIRST_CHECK`], then each the last plus a quarter of it, rounded up to [`CHECK_STEP`].
pub fn check_points(samples: u64) -> Vec<u64> {
    let mut out = Vec::new();
    let mut c = FIRST_CHECK;
    while c < samples {
        out.push(c);
        c += (c / 4).div_ceil(CHECK_STEP).max(1) * CHECK_STEP;
    }
    out
}

/// The relative half-width of the interval of the paper's area that `r` states: the controlled
/// one where it has one and it was used, else the plain one.
pub fn area_half_width(r: &EvaluationResult) -> f64 {
    let (area, [lo, hi]) = match r.controlled.filter(|c| c.control_used) {
        Some(c) => (c.area_m2, c.area_ci95_m2),
        None => (r.dispersion.area_m2, r.dispersion.area_ci95_m2),
    };
    (hi - lo) / (2.0 * area)
}

/// The result of the first `range_m.len()` rockets of a run, with the control's estimates where
/// it has a control.
pub fn result_of(
    prepared: &Prepared,
    control: Option<&LinearPredictor>,
    range_m: &[f64],
    drift_m: &[f64],
) -> Result<EvaluationResult, EvaluationError> {
    let plain = prepared.prefix_result(range_m, drift_m)?;
    Ok(match control {
        Some(c) => c.control(prepared, plain, range_m, drift_m),
        None => plain,
    })
}

/// Where a run of at most `samples` with `precision` stops, given its first `range_m.len()`
/// impacts of which the checks up to `before` were already made: the first check after `before`
/// and within the impacts whose interval is at most `precision`, or the end when every impact is
/// in; `None` to go on. The answer is the rockets it stops at and their result.
pub fn stop(
    prepared: &Prepared,
    control: Option<&LinearPredictor>,
    precision: f64,
    range_m: &[f64],
    drift_m: &[f64],
    before: u64,
) -> Result<Option<(u64, EvaluationResult)>, EvaluationError> {
    let (have, samples) = (range_m.len() as u64, prepared.request().samples);
    for c in check_points(samples).into_iter().filter(|&c| before < c && c <= have) {
        let n = c as usize;
        let r = result_of(prepared, control, &range_m[..n], &drift_m[..n])?;
        if area_half_width(&r) <= precision {
            return Ok(Some((c, r)));
        }
    }
    if have < samples {
        return Ok(None);
    }
    Ok(Some((samples, result_of(prepared, control, range_m, drift_m)?)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_checks_start_at_100_and_grow_by_a_quarter_on_the_grid() {
        assert_eq!(check_points(1000), [100, 150, 200, 250, 350, 450, 600, 750, 950]);
        assert_eq!(check_points(100), Vec::<u64>::new());
        assert_eq!(check_points(101), [100]);
        let long = check_points(100_000);
        assert!(long.len() < 30, "{} checks", long.len());
        for w in long.windows(2) {
            assert_eq!(w[1] % CHECK_STEP, 0);
            // At most a quarter (rounded up to the grid) more rockets than the check before.
            assert!(w[1] - w[0] <= (w[0] / 4).div_ceil(CHECK_STEP) * CHECK_STEP);
        }
    }
}
