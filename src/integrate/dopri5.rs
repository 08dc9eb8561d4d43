//! Dormand–Prince 5(4) (Dormand & Prince 1980; Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4–5),
//! with the fourth-order continuous extension of Hairer's DOPRI5 for dense output.
//!
//! The Butcher tableau is written as exact rationals. Local extrapolation: the fifth-order solution
//! is propagated and the embedded fourth-order one gives the error estimate.

use super::{IntegrationError, Segment, State, Stop};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// Fifth-order weights (also row 7 of the tableau: first same as last).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Error weights: fifth- minus fourth-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense-output coefficients of Hairer's DOPRI5 (contd5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Settings of the adaptive solver. The error test per component `i` is
/// `|err_i| ≤ atol·atol_scale_i + rtol·max(|y_i|, |y_new_i|)`, combined as an RMS norm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveSettings {
    /// Relative tolerance (dimensionless), > 0.
    pub rtol: f64,
    /// Absolute tolerance in the units of the scaled state (the system supplies the scale), > 0.
    pub atol: f64,
    /// Largest step, s.
    pub h_max_s: f64,
    /// Smallest step before giving up, s.
    pub h_min_s: f64,
    /// Most accepted plus rejected steps in one call.
    pub max_steps: usize,
}

impl Default for AdaptiveSettings {
    fn default() -> Self {
        Self { rtol: 1e-8, atol: 1e-8, h_max_s: 1.0, h_min_s: 1e-12, max_steps: 1_000_000 }
    }
}

/// The interpolant of one accepted step, `y(t0 + θh)` for θ ∈ [0, 1].
struct DenseStep<const N: usize> {
    t0: f64,
    h: f64,
    r: [State<N>; 5],
}

impl<const N: usize> DenseStep<N> {
    fn at(&self, t: f64) -> State<N> {
        let th = (t - self.t0) / self.h;
        let th1 = 1.0 - th;
        self.r[0] + (self.r[1] + (self.r[2] + (self.r[3] + self.r[4] * th1) * th) * th1) * th
    }
}

/// The adaptive Dormand–Prince 5(4) solver for a state of `N` components.
#[derive(Debug, Clone, Copy)]
pub struct Dopri5<const N: usize> {
    settings: AdaptiveSettings,
    atol: State<N>,
}

impl<const N: usize> Dopri5<N> {
    /// `atol_scale` converts the scalar absolute tolerance to each component's units, so that a
    /// latitude in radians and an altitude in metres can share one tolerance in metres.
    pub fn new(settings: AdaptiveSettings, atol_scale: State<N>) -> Self {
        Self { settings, atol: atol_scale * settings.atol }
    }

    pub fn settings(&self) -> &AdaptiveSettings {
        &self.settings
    }

    fn error_norm(&self, err: &State<N>, y0: &State<N>, y1: &State<N>) -> f64 {
        let mut sum = 0.0;
        for i in 0..N {
            let sc = self.atol[i] + self.settings.rtol * y0[i].abs().max(y1[i].abs());
            let e = err[i] / sc;
            sum += e * e;
        }
        (sum / N as f64).sqrt()
    }

    /// Starting step of Hairer's `hinit`: a step whose explicit-Euler error would be near tolerance.
    fn initial_step(&self, f: &impl Fn(f64, &State<N>) -> State<N>, t0: f64, y0: &State<N>, f0: &State<N>, span: f64) -> f64 {
        let zero = State::<N>::zeros();
        let d0 = self.error_norm(y0, &zero, &zero).max(0.0);
        let d1 = self.error_norm(f0, y0, y0);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        let h0 = h0.min(span);
        let f1 = f(t0 + h0, &(y0 + f0 * h0));
        let d2 = self.error_norm(&(f1 - f0), y0, y0) / h0;
        let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(0.2) };
        (100.0 * h0).min(h1).min(span).min(self.settings.h_max_s)
    }

    /// Integrates `dy/dt = f(t, y)` from `t0_s` until `t_end_s`, or until `event(t, y)` falls from a
    /// positive value to zero or below, whichever comes first. The crossing is located on the dense
    /// output to 1e-10 s. `observer` sees the initial point and every accepted step's end point
    /// (including the final, located one).
    pub fn integrate(
        &self,
        f: impl Fn(f64, &State<N>) -> State<N>,
        t0_s: f64,
        y0: State<N>,
        t_end_s: f64,
        event: impl Fn(f64, &State<N>) -> f64,
        mut observer: impl FnMut(f64, &State<N>),
    ) -> Result<Segment<N>, IntegrationError> {
        let s = &self.settings;
        let mut t = t0_s;
        let mut y = y0;
        let mut k1 = f(t, &y);
        let mut evaluations = 1usize;
        let mut g_old = event(t, &y);
        observer(t, &y);
        let mut seg = Segment { t_s: t, y, stop: Stop::EndTime, steps_accepted: 0, steps_rejected: 0, rhs_evaluations: 0 };
        if t_end_s <= t0_s {
            seg.rhs_evaluations = evaluations;
            return Ok(seg);
        }
        let mut h = self.initial_step(&f, t, &y, &k1, t_end_s - t0_s);
        evaluations += 1;
        let mut last_rejected = false;
        loop {
            if seg.steps_accepted + seg.steps_rejected >= s.max_steps {
                return Err(IntegrationError::TooManySteps { t_s: t, max_steps: s.max_steps });
            }
            let last = t + h >= t_end_s;
            if last {
                h = t_end_s - t;
            }
            let k2 = f(t + C2 * h, &(y + k1 * (A21 * h)));
            let k3 = f(t + C3 * h, &(y + (k1 * A31 + k2 * A32) * h));
            let k4 = f(t + C4 * h, &(y + (k1 * A41 + k2 * A42 + k3 * A43) * h));
            let k5 = f(t + C5 * h, &(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h));
            let k6 = f(t + h, &(y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h));
            let y_new = y + (k1 * B1 + k3 * B3 + k4 * B4 + k5 * B5 + k6 * B6) * h;
            let t_new = if last { t_end_s } else { t + h };
            let k7 = f(t_new, &y_new);
            evaluations += 6;
            let err_vec = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
            let err = self.error_norm(&err_vec, &y, &y_new);
            if !err.is_finite() || !y_new.iter().all(|v| v.is_finite()) {
                if h <= s.h_min_s {
                    return Err(IntegrationError::NonFinite { t_s: t });
                }
                h *= 0.25;
                seg.steps_rejected += 1;
                last_rejected = true;
                continue;
            }
            // Step-size factor from the fifth-root rule with safety 0.9, kept within [0.2, 10]
            // (no growth straight after a rejection).
            let grow = if last_rejected { 1.0 } else { 10.0 };
            let factor = (0.9 * err.powf(-0.2)).clamp(0.2, grow);
            if err > 1.0 {
                if h <= s.h_min_s {
                    return Err(IntegrationError::StepTooSmall { t_s: t });
                }
                h = (h * factor).max(s.h_min_s);
                seg.steps_rejected += 1;
                last_rejected = true;
                continue;
            }
            seg.steps_accepted += 1;
            last_rejected = false;
            let g_new = event(t_new, &y_new);
            if g_old > 0.0 && g_new <= 0.0 {
                let ydiff = y_new - y;
                let bspl = k1 * h - ydiff;
                let dense = DenseStep {
                    t0: t,
                    h,
                    r: [y, ydiff, bspl, ydiff - k7 * h - bspl, (k1 * D1 + k3 * D3 + k4 * D4 + k5 * D5 + k6 * D6 + k7 * D7) * h],
                };
                let t_event = crate::solve1d::root(|tt| Ok::<_, ()>(event(tt, &dense.at(tt))), t, t_new, 1e-10).unwrap_or(t_new);
                let y_event = if t_event == t_new { y_new } else { dense.at(t_event) };
                observer(t_event, &y_event);
                seg.t_s = t_event;
                seg.y = y_event;
                seg.stop = Stop::Event;
                seg.rhs_evaluations = evaluations;
                return Ok(seg);
            }
            observer(t_new, &y_new);
            t = t_new;
            y = y_new;
            k1 = k7;
            g_old = g_new;
            if last {
                seg.t_s = t;
                seg.y = y;
                seg.rhs_evaluations = evaluations;
                return Ok(seg);
            }
            h = (h * factor).min(s.h_max_s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::vector;

    fn oscillator(_t: f64, y: &State<2>) -> State<2> {
        vector![y[1], -y[0]]
    }

    fn solver(rtol: f64) -> Dopri5<2> {
        Dopri5::new(AdaptiveSettings { rtol, atol: rtol, ..Default::default() }, vector![1.0, 1.0])
    }

    #[test]
    fn meets_tolerance_on_harmonic_oscillator() {
        // Closed form cos t; over 10 periods the global error stays within ~100× the local tolerance.
        let t1 = 20.0 * std::f64::consts::PI;
        let seg = solver(1e-10).integrate(oscillator, 0.0, vector![1.0, 0.0], t1, |_, _| 1.0, |_, _| {}).unwrap();
        assert_eq!(seg.stop, Stop::EndTime);
        assert!((seg.y[0] - 1.0).abs() < 1e-8, "error {}", seg.y[0] - 1.0);
        assert!(seg.y[1].abs() < 1e-8);
    }

    #[test]
    fn global_error_shrinks_with_tolerance() {
        let t1 = 10.0;
        let err = |tol| {
            let seg = solver(tol).integrate(oscillator, 0.0, vector![1.0, 0.0], t1, |_, _| 1.0, |_, _| {}).unwrap();
            (seg.y[0] - t1.cos()).abs()
        };
        assert!(err(1e-10) < err(1e-7) / 50.0);
    }

    #[test]
    fn locates_event_on_dense_output() {
        // Free fall from 100 m at g = 9.81: ground at t = sqrt(2·100/9.81) exactly.
        let fall = |_t: f64, y: &State<2>| vector![y[1], -9.81];
        let s = Dopri5::new(AdaptiveSettings { h_max_s: 10.0, ..Default::default() }, vector![1.0, 1.0]);
        let seg = s.integrate(fall, 0.0, vector![100.0, 0.0], 100.0, |_, y| y[0], |_, _| {}).unwrap();
        assert_eq!(seg.stop, Stop::Event);
        let t_exact = (200.0f64 / 9.81).sqrt();
        assert!((seg.t_s - t_exact).abs() < 1e-9, "{} vs {}", seg.t_s, t_exact);
        assert!(seg.y[0].abs() < 1e-8);
    }

    #[test]
    fn reports_non_finite_state() {
        // y' = y² blows up at t = 1 from y(0) = 1.
        let s = Dopri5::new(AdaptiveSettings { h_min_s: 1e-9, ..Default::default() }, vector![1.0]);
        let r = s.integrate(|_t, y: &State<1>| vector![y[0] * y[0]], 0.0, vector![1.0], 2.0, |_, _| 1.0, |_, _| {});
        assert!(r.is_err(), "{r:?}");
    }
}
