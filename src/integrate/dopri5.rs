//! Dormand–Prince 5(4) (Dormand & Prince 1980; Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4–5),
//! with the fourth-order continuous extension of Hairer's DOPRI5.
//!
//! The Butcher tableau is written as exact rationals. Local extrapolation: the fifth-order solution
//! is propagated and the embedded fourth-order one gives the error estimate.

use super::State;
use super::adaptive::{Dense, EmbeddedPair, Step};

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

/// The Dormand–Prince 5(4) pair.
#[derive(Debug, Clone, Copy)]
pub struct Dopri5;

impl<const N: usize> EmbeddedPair<N> for Dopri5 {
    const ERROR_EXPONENT: f64 = -0.2;
    const EVALUATIONS: usize = 6;
    const DENSE_EVALUATIONS: usize = 0;
    /// k1, k3, k4, k5, k6, k7 (k2 has zero weight in b and in the interpolant).
    type Stages = [State<N>; 6];
    type Interpolant = Dense<N, 4>;

    #[inline]
    fn step(
        f: &impl Fn(f64, &State<N>) -> State<N>,
        t: f64,
        y: &State<N>,
        k1: &State<N>,
        h: f64,
        scale: &impl Fn(&State<N>, &State<N>) -> State<N>,
    ) -> Step<N, Self::Stages> {
        let k1 = *k1;
        let k2 = f(t + C2 * h, &(y + k1 * (A21 * h)));
        let k3 = f(t + C3 * h, &(y + (k1 * A31 + k2 * A32) * h));
        let k4 = f(t + C4 * h, &(y + (k1 * A41 + k2 * A42 + k3 * A43) * h));
        let k5 = f(t + C5 * h, &(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h));
        let k6 = f(t + h, &(y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h));
        let y_new = y + (k1 * B1 + k3 * B3 + k4 * B4 + k5 * B5 + k6 * B6) * h;
        let k7 = f(t + h, &y_new);
        let err = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
        let error = (err.component_div(&scale(y, &y_new)).norm_squared() / N as f64).sqrt();
        Step { y_new, f_new: k7, error, stages: [k1, k3, k4, k5, k6, k7] }
    }

    fn interpolant(
        _f: &impl Fn(f64, &State<N>) -> State<N>,
        t: f64,
        h: f64,
        y: &State<N>,
        step: &Step<N, Self::Stages>,
    ) -> Self::Interpolant {
        let [k1, k3, k4, k5, k6, k7] = step.stages;
        let ydiff = step.y_new - y;
        let bspl = k1 * h - ydiff;
        Dense { t0: t, h, y0: *y, f: [ydiff, bspl, ydiff - k7 * h - bspl, (k1 * D1 + k3 * D3 + k4 * D4 + k5 * D5 + k6 * D6 + k7 * D7) * h] }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Adaptive, AdaptiveSettings, Stop};
    use super::*;
    use nalgebra::vector;

    fn oscillator(_t: f64, y: &State<2>) -> State<2> {
        vector![y[1], -y[0]]
    }

    fn solver(rtol: f64) -> Adaptive<Dopri5, 2> {
        Adaptive::new(AdaptiveSettings { rtol, atol: rtol, ..Default::default() }, vector![1.0, 1.0])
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
        let t1: f64 = 10.0;
        let err = |tol| {
            let seg = solver(tol).integrate(oscillator, 0.0, vector![1.0, 0.0], t1, |_, _| 1.0, |_, _| {}).unwrap();
            (seg.y[0] - t1.cos()).abs()
        };
        assert!(err(1e-10) < err(1e-7) / 50.0);
    }

    #[test]
    fn dense_output_is_fourth_order_accurate_inside_a_step() {
        // One large step of the oscillator: the interpolant at mid-step against cos t.
        let scale = |_: &State<2>, _: &State<2>| vector![1.0, 1.0];
        let y0 = vector![1.0, 0.0];
        for h in [0.2, 0.1] {
            let step = <Dopri5 as EmbeddedPair<2>>::step(&oscillator, 0.0, &y0, &oscillator(0.0, &y0), h, &scale);
            let dense = <Dopri5 as EmbeddedPair<2>>::interpolant(&oscillator, 0.0, h, &y0, &step);
            use super::super::adaptive::Interpolate;
            let err = (dense.at(h / 2.0)[0] - (h / 2.0).cos()).abs();
            assert!(err < 1e-3 * h.powi(5), "h = {h}: {err}");
        }
    }

    #[test]
    fn locates_event_on_dense_output() {
        // Free fall from 100 m at g = 9.81: ground at t = sqrt(2·100/9.81) exactly.
        let fall = |_t: f64, y: &State<2>| vector![y[1], -9.81];
        let s = Adaptive::<Dopri5, 2>::new(AdaptiveSettings { h_max_s: 10.0, ..Default::default() }, vector![1.0, 1.0]);
        let seg = s.integrate(fall, 0.0, vector![100.0, 0.0], 100.0, |_, y| y[0], |_, _| {}).unwrap();
        assert_eq!(seg.stop, Stop::Event(0));
        let t_exact = (200.0f64 / 9.81).sqrt();
        assert!((seg.t_s - t_exact).abs() < 1e-9, "{} vs {}", seg.t_s, t_exact);
        assert!(seg.y[0].abs() < 1e-8);
    }

    #[test]
    fn reports_non_finite_state() {
        // y' = y² blows up at t = 1 from y(0) = 1.
        let s = Adaptive::<Dopri5, 1>::new(AdaptiveSettings { h_min_s: 1e-9, ..Default::default() }, vector![1.0]);
        let r = s.integrate(|_t, y: &State<1>| vector![y[0] * y[0]], 0.0, vector![1.0], 2.0, |_, _| 1.0, |_, _| {});
        assert!(r.is_err(), "{r:?}");
    }
}
