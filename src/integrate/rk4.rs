//! Classical fixed-step fourth-order Runge–Kutta, for convergence checks of the adaptive solver.

use super::State;

/// Integrates `dy/dt = f(t, y)` from `t0_s` to `t1_s` in `steps` equal RK4 steps and returns `y(t1)`.
pub fn rk4<const N: usize>(f: impl Fn(f64, &State<N>) -> State<N>, t0_s: f64, y0: State<N>, t1_s: f64, steps: usize) -> State<N> {
    let h = (t1_s - t0_s) / steps.max(1) as f64;
    let mut y = y0;
    for i in 0..steps.max(1) {
        let t = t0_s + i as f64 * h;
        let k1 = f(t, &y);
        let k2 = f(t + 0.5 * h, &(y + k1 * (0.5 * h)));
        let k3 = f(t + 0.5 * h, &(y + k2 * (0.5 * h)));
        let k4 = f(t + h, &(y + k3 * h));
        y += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::vector;

    /// Harmonic oscillator y'' = -y; closed form y = cos t.
    fn oscillator(_t: f64, y: &State<2>) -> State<2> {
        vector![y[1], -y[0]]
    }

    #[test]
    fn converges_at_fourth_order() {
        let t1: f64 = 10.0;
        let exact = t1.cos();
        let err = |n| (rk4(oscillator, 0.0, vector![1.0, 0.0], t1, n)[0] - exact).abs();
        // Halving the step divides the error by 2^4 = 16 in the asymptotic range; allow 14..18
        // because the leading term is only asymptotically dominant.
        for n in [100, 200, 400] {
            let ratio = err(n) / err(2 * n);
            assert!((14.0..18.0).contains(&ratio), "n = {n}: error ratio {ratio}");
        }
    }
}
