//! Runs sized by the precision they need: a run of at most `samples` rockets that stops at the
//! first check whose 95 % interval of the paper's area is narrow enough (issue 29, item 2), or,
//! for a requirement sheet's or a 95 % ellipse goal's confirming run, whose controlled PE, CEP,
//! probabilities and ellipse are as precise as all `samples` plain rockets would make them
//! ([`Rule`]).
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
use super::stats::impact::ImpactStatistic;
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

/// How narrow a check's intervals must be for a run to stop there.
#[derive(Debug, Clone, Copy)]
pub enum Rule<'a> {
    /// The paper's area's 95 % interval has a relative half-width of at most this
    /// ([`area_half_width`]): an area goal's confirming run.
    Area(f64),
    /// Every one of these impact statistics has a controlled interval no wider than the plain one
    /// the run's `samples` rockets would give, so the run stops as soon as its answer is as precise
    /// as flying them all would make it: a requirement sheet's confirming run, whose cells are all
    /// such statistics, or a 95 % ellipse goal's. `unflown` are the predictions of draws no rocket
    /// flew ([`LinearPredictor::unflown`]).
    AsPreciseAsAll { statistics: &'a [ImpactStatistic], unflown: &'a [[f64; 2]] },
}

/// Whether the controlled estimates of `r` (a run's first `r.samples` rockets) are as precise as
/// `samples` plain rockets would make them: each statistic's controlled interval is no wider than
/// its plain interval from those rockets times √(n / samples) (a statistic's interval narrows as
/// one over the root of the rockets). False for a statistic without a controlled estimate, or
/// whose control was not used.
pub fn as_precise_as(r: &EvaluationResult, statistics: &[ImpactStatistic], samples: u64) -> bool {
    let shrink = (r.samples as f64 / samples as f64).sqrt();
    statistics.iter().all(|s| {
        r.controlled_statistics
            .iter()
            .find(|c| c.statistic == *s)
            .is_some_and(|c| c.control_used && c.ci95[1] - c.ci95[0] <= (c.plain.ci95[1] - c.plain.ci95[0]) * shrink)
    })
}

/// Where a run of at most `samples` rockets stops, given that its first `have` rockets are in and
/// the checks up to `before` were made: the first check in (`before`, `have`] at which
/// `narrow_enough(n)` (of the first n rockets) holds, or `samples` once all are in; `None` to go
/// on.
pub fn stopping_point<E>(
    samples: u64,
    have: u64,
    before: u64,
    mut narrow_enough: impl FnMut(u64) -> Result<bool, E>,
) -> Result<Option<u64>, E> {
    for c in check_points(samples).into_iter().filter(|&c| before < c && c <= have) {
        if narrow_enough(c)? {
            return Ok(Some(c));
        }
    }
    Ok((have >= samples).then_some(samples))
}

/// The result of the first `range_m.len()` rockets of a run, as `rule` needs it: with the
/// controlled statistics a sheet's rule reads.
fn result_for(
    prepared: &Prepared,
    control: Option<&LinearPredictor>,
    rule: Rule,
    range_m: &[f64],
    drift_m: &[f64],
) -> Result<EvaluationResult, EvaluationError> {
    let r = result_of(prepared, control, range_m, drift_m)?;
    Ok(match (rule, control) {
        (Rule::AsPreciseAsAll { statistics, unflown }, Some(c)) => c.control_statistics(prepared, r, range_m, drift_m, statistics, unflown),
        _ => r,
    })
}

/// [`stopping_point`] by `rule` for a run given its first `range_m.len()` impacts: the rockets it
/// stops at and their result.
pub fn stop(
    prepared: &Prepared,
    control: Option<&LinearPredictor>,
    rule: Rule,
    range_m: &[f64],
    drift_m: &[f64],
    before: u64,
) -> Result<Option<(u64, EvaluationResult)>, EvaluationError> {
    let result = |n: u64| result_for(prepared, control, rule, &range_m[..n as usize], &drift_m[..n as usize]);
    let samples = prepared.request().samples;
    // The result of the last check made, which is the answer's when the run stops there.
    let mut last: Option<(u64, EvaluationResult)> = None;
    let stopped = stopping_point(samples, range_m.len() as u64, before, |n| {
        let r = result(n)?;
        let narrow = match rule {
            Rule::Area(precision) => area_half_width(&r) <= precision,
            Rule::AsPreciseAsAll { statistics, .. } => as_precise_as(&r, statistics, samples),
        };
        last = Some((n, r));
        Ok::<_, EvaluationError>(narrow)
    })?;
    match (stopped, last) {
        (Some(n), Some((m, r))) if n == m => Ok(Some((n, r))),
        (Some(n), _) => Ok(Some((n, result(n)?))),
        (None, _) => Ok(None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rule stops at the first check past `before` that is narrow enough, never at one it has
    /// not reached, and at the end once everything is in.
    #[test]
    fn the_rule_stops_at_the_first_narrow_enough_check_it_has_reached() {
        // A width that halves every time the rockets quadruple: 2 % at 100.
        let w = |n: u64| 0.02 * (100.0 / n as f64).sqrt();
        let within = |precision: f64| move |n: u64| Ok::<_, ()>(w(n) <= precision);
        assert_eq!(stopping_point(1000, 1000, 0, within(0.01)), Ok(Some(450)), "1 % needs 400: the check after");
        assert_eq!(stopping_point(1000, 400, 0, within(0.01)), Ok(None), "not reached yet");
        assert_eq!(stopping_point(1000, 500, 350, within(0.01)), Ok(Some(450)));
        assert_eq!(stopping_point(1000, 1000, 0, within(0.001)), Ok(Some(1000)), "out of reach: the end");
        assert_eq!(stopping_point(1000, 120, 0, within(0.05)), Ok(Some(100)));
        let mut asked = Vec::new();
        let _ = stopping_point(1000, 1000, 200, |n| {
            asked.push(n);
            within(0.01)(n)
        });
        assert_eq!(asked, [250, 350, 450], "only the checks past `before`, up to the stop");
    }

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
