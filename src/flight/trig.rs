//! Sine and cosine of an angle that stays close to a known one, and of one asked for again.
//!
//! The latitude and the Euler yaw ψ_G move by milliradians over a flight, yet libm's `sin_cos` was
//! a third of the right-hand side's time. Near the reference angle x0 the angle-addition formula
//! with Taylor series of the small offset is exact to rounding and several times cheaper; far from
//! it the libm call is used. This is the one piece of hand-written elementary mathematics in the
//! flight model, kept because the right-hand side runs millions of times per Monte Carlo batch.

use std::cell::Cell;

/// `sin_cos` that keeps the last angle it was asked for with its answer, and gives that answer
/// again when asked for the same angle (the same bits): libm's own value, so nothing changes but
/// the number of calls.
///
/// The flight asks twice for the same roll and pitch angles at every step's end: the solver's last
/// stage is the right-hand side at the step's end state, and the event functions (the Mach number
/// through the roll, the rate of climb through the pitch) are then evaluated at that same state.
/// Every other call is for a new angle and costs one comparison more than libm alone.
#[derive(Debug, Clone)]
pub struct KeptSinCos {
    /// (angle, sin, cos) of the last call.
    last: Cell<(f64, f64, f64)>,
}

impl Default for KeptSinCos {
    fn default() -> Self {
        let (s, c) = 0f64.sin_cos();
        Self { last: Cell::new((0.0, s, c)) }
    }
}

impl KeptSinCos {
    #[inline]
    pub fn sin_cos(&self, x: f64) -> (f64, f64) {
        let (kept, s, c) = self.last.get();
        if kept.to_bits() == x.to_bits() {
            return (s, c);
        }
        let (s, c) = x.sin_cos();
        self.last.set((x, s, c));
        (s, c)
    }
}

/// `sin_cos` near `x0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SinCosNear {
    x0: f64,
    s0: f64,
    c0: f64,
}

/// Largest offset served by the series: its truncation error is below 0.02⁸/8! ≈ 6e-19.
const MAX_OFFSET: f64 = 0.02;

impl SinCosNear {
    pub fn new(x0: f64) -> Self {
        let (s0, c0) = x0.sin_cos();
        Self { x0, s0, c0 }
    }

    #[inline]
    pub fn sin_cos(&self, x: f64) -> (f64, f64) {
        let d = x - self.x0;
        if d.abs() > MAX_OFFSET {
            return x.sin_cos();
        }
        let d2 = d * d;
        let d4 = d2 * d2;
        // sin d to the d⁷ term and cos d to the d⁸ term, with the coefficients as products (a
        // division would cost more than the series), in Estrin's form; cos d is carried as
        // cos d − 1 so that the 1 does not round the small terms away.
        const S: [f64; 4] = [1.0, -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0];
        const C: [f64; 4] = [-1.0 / 2.0, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0];
        let sd = d * ((S[0] + S[1] * d2) + d4 * (S[2] + S[3] * d2));
        let cd_minus_1 = d2 * ((C[0] + C[1] * d2) + d4 * (C[2] + C[3] * d2));
        (self.s0 + (self.s0 * cd_minus_1 + self.c0 * sd), self.c0 + (self.c0 * cd_minus_1 - self.s0 * sd))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_kept_pair_is_libms_for_every_angle_asked_again_or_not() {
        let kept = KeptSinCos::default();
        for x in [0.0, -0.0, 0.0, 1e-300, 3.7, 3.7, -3.7, 5000.123, 5000.123, f64::NAN, 0.0] {
            let (s, c) = kept.sin_cos(x);
            let (se, ce) = x.sin_cos();
            assert_eq!((s.to_bits(), c.to_bits()), (se.to_bits(), ce.to_bits()), "{x}");
        }
    }

    #[test]
    fn matches_libm_near_and_far() {
        for x0 in [0.0, 0.785, -1.2, 3.0] {
            let near = SinCosNear::new(x0);
            for k in -100..=100 {
                let x = x0 + 0.03 * k as f64 / 100.0;
                let (s, c) = near.sin_cos(x);
                let (se, ce) = x.sin_cos();
                assert!((s - se).abs() < 2.3e-16 && (c - ce).abs() < 2.3e-16, "x0 {x0}, x {x}: {s} {se}");
            }
        }
    }
}
