//! Sine and cosine of an angle that stays close to a known one.
//!
//! The latitude and the Euler yaw ψ_G move by milliradians over a flight, yet libm's `sin_cos` was
//! a third of the right-hand side's time. Near the reference angle x0 the angle-addition formula
//! with Taylor series of the small offset is exact to rounding and several times cheaper; far from
//! it the libm call is used. This is the one piece of hand-written elementary mathematics in the
//! flight model, kept because the right-hand side runs millions of times per Monte Carlo batch.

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
        // sin d and cos d to the d⁷ and d⁸ terms.
        let sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)));
        let cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0)));
        (self.s0 * cd + self.c0 * sd, self.c0 * cd - self.s0 * sd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_libm_near_and_far() {
        for x0 in [0.0, 0.785, -1.2, 3.0] {
            let near = SinCosNear::new(x0);
            for k in -100..=100 {
                let x = x0 + 0.03 * k as f64 / 100.0;
                let (s, c) = near.sin_cos(x);
                let (se, ce) = x.sin_cos();
                assert!((s - se).abs() < 4e-16 && (c - ce).abs() < 4e-16, "x0 {x0}, x {x}: {s} {se}");
            }
        }
    }
}
