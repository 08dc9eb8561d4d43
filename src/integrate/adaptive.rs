//! The adaptive step loop shared by the embedded Runge–Kutta pairs: error test, step-size control,
//! event location on the dense output, and the observer.

use super::{IntegrationError, Segment, State, Stop};

/// Settings of an adaptive solver. The error test per component `i` uses the scale
/// `atol·atol_scale_i + rtol·max(|y_i|, |y_new_i|)`, combined as an RMS norm.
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

/// A polynomial interpolant over one step, in the alternating form both DOPRI5 and DOP853 use:
/// `y(t0 + θh) = y0 + θ(F0 + (1−θ)(F1 + θ(F2 + (1−θ)(F3 + …))))`.
#[derive(Debug, Clone, Copy)]
pub struct Dense<const N: usize, const M: usize> {
    pub t0: f64,
    pub h: f64,
    pub y0: State<N>,
    pub f: [State<N>; M],
}

/// Something that gives the state at a time within a step.
pub trait Interpolate<const N: usize> {
    fn at(&self, t: f64) -> State<N>;
}

impl<const N: usize, const M: usize> Interpolate<N> for Dense<N, M> {
    fn at(&self, t: f64) -> State<N> {
        let th = (t - self.t0) / self.h;
        let mut acc = self.f[M - 1];
        for j in (0..M - 1).rev() {
            let w = if (j + 1) % 2 == 1 { 1.0 - th } else { th };
            acc = self.f[j] + acc * w;
        }
        self.y0 + acc * th
    }
}

/// One step of an embedded pair.
pub struct Step<const N: usize, S> {
    pub y_new: State<N>,
    /// f(t + h, y_new), the first stage of the next step.
    pub f_new: State<N>,
    /// Error estimate in the norm of the error test (≤ 1 accepts).
    pub error: f64,
    pub stages: S,
}

/// An embedded Runge–Kutta pair with a continuous extension.
pub trait EmbeddedPair<const N: usize> {
    /// Exponent of the step-size rule, −1/(q+1) with q the order of the error estimate.
    const ERROR_EXPONENT: f64;
    /// Right-hand-side evaluations per step (first-same-as-last: the first stage is reused).
    const EVALUATIONS: usize;
    /// Extra right-hand-side evaluations the interpolant needs.
    const DENSE_EVALUATIONS: usize;
    type Stages;
    type Interpolant: Interpolate<N>;

    /// A step of size `h` from `(t, y)` with `k1 = f(t, y)`; `scale(y, y_new)` gives the error-test
    /// scale of each component.
    fn step(
        f: &impl Fn(f64, &State<N>) -> State<N>,
        t: f64,
        y: &State<N>,
        k1: &State<N>,
        h: f64,
        scale: &impl Fn(&State<N>, &State<N>) -> State<N>,
    ) -> Step<N, Self::Stages>;

    /// The interpolant of an accepted step (may evaluate `f` for extra stages).
    fn interpolant(
        f: &impl Fn(f64, &State<N>) -> State<N>,
        t: f64,
        h: f64,
        y: &State<N>,
        step: &Step<N, Self::Stages>,
    ) -> Self::Interpolant;
}

/// An adaptive solver for a state of `N` components with the pair `P`.
#[derive(Debug, Clone, Copy)]
pub struct Adaptive<P, const N: usize> {
    settings: AdaptiveSettings,
    atol: State<N>,
    _pair: std::marker::PhantomData<P>,
}

impl<P: EmbeddedPair<N>, const N: usize> Adaptive<P, N> {
    /// `atol_scale` converts the scalar absolute tolerance to each component's units, so that a
    /// latitude in radians and an altitude in metres can share one tolerance in metres.
    pub fn new(settings: AdaptiveSettings, atol_scale: State<N>) -> Self {
        Self { settings, atol: atol_scale * settings.atol, _pair: std::marker::PhantomData }
    }

    pub fn settings(&self) -> &AdaptiveSettings {
        &self.settings
    }

    fn scale(&self, y0: &State<N>, y1: &State<N>) -> State<N> {
        State::<N>::from_fn(|i, _| self.atol[i] + self.settings.rtol * y0[i].abs().max(y1[i].abs()))
    }

    fn rms(v: &State<N>, sc: &State<N>) -> f64 {
        (v.component_div(sc).norm_squared() / N as f64).sqrt()
    }

    /// Starting step of Hairer's `hinit`: a step whose explicit-Euler error would be near tolerance.
    fn initial_step(&self, f: &impl Fn(f64, &State<N>) -> State<N>, t0: f64, y0: &State<N>, f0: &State<N>, span: f64) -> f64 {
        let sc = self.scale(y0, y0);
        let d0 = Self::rms(y0, &sc);
        let d1 = Self::rms(f0, &sc);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        let h0 = h0.min(span);
        let f1 = f(t0 + h0, &(y0 + f0 * h0));
        let d2 = Self::rms(&(f1 - f0), &sc) / h0;
        let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(-P::ERROR_EXPONENT) };
        (100.0 * h0).min(h1).min(span).min(self.settings.h_max_s)
    }

    /// Integrates `dy/dt = f(t, y)` from `t0_s` until `t_end_s`, or until `event(t, y)` falls from a
    /// positive value to zero or below, whichever comes first: [`Adaptive::solve`] with one event
    /// and Hairer's starting step.
    pub fn integrate(
        &self,
        f: impl Fn(f64, &State<N>) -> State<N>,
        t0_s: f64,
        y0: State<N>,
        t_end_s: f64,
        event: impl Fn(f64, &State<N>) -> f64,
        mut observer: impl FnMut(f64, &State<N>),
    ) -> Result<Segment<N>, IntegrationError> {
        self.solve(f, Start { t_s: t0_s, y: y0, h_s: None }, t_end_s, |t, y| [event(t, y)], &mut observer)
    }

    /// Integrates `dy/dt = f(t, y)` from `start` until `t_end_s`, or until one of the `E` event
    /// functions falls from a positive value to zero or below, whichever comes first; the segment
    /// says which event ([`Stop::Event`]).
    ///
    /// The crossing is located on the step's dense output to 1e-10 s, and then the solver steps
    /// from the start of that step exactly to the crossing, so that no stage of the final step
    /// samples `f` beyond it. An event may thus mark where `f` is not smooth (a kink of a table):
    /// the caller resumes from the segment's end, and no step straddles the kink. `observer` sees
    /// the initial point and every accepted step's end point (including the final one), and, if it
    /// asks for them, samples on a uniform time grid from the dense output.
    pub fn solve<const E: usize>(
        &self,
        f: impl Fn(f64, &State<N>) -> State<N>,
        start: Start<N>,
        t_end_s: f64,
        events: impl Fn(f64, &State<N>) -> [f64; E],
        observer: &mut impl Observer<N>,
    ) -> Result<Segment<N>, IntegrationError> {
        let s = &self.settings;
        let sample_interval_s = observer.sample_interval_s();
        let mut t = start.t_s;
        let mut y = start.y;
        let mut k1 = f(t, &y);
        let mut g_old = events(t, &y);
        observer.step_end(t, &y);
        let mut seg = Segment { t_s: t, y, stop: Stop::EndTime, steps_accepted: 0, steps_rejected: 0, rhs_evaluations: 1, h_next_s: 0.0 };
        if t_end_s <= t {
            seg.h_next_s = start.h_s.unwrap_or(s.h_max_s);
            return Ok(seg);
        }
        let mut h = match start.h_s {
            Some(h) => h.min(s.h_max_s),
            None => {
                seg.rhs_evaluations += 1;
                self.initial_step(&f, t, &y, &k1, t_end_s - t)
            }
        };
        let scale = |a: &State<N>, b: &State<N>| self.scale(a, b);
        let mut last_rejected = false;
        loop {
            if seg.steps_accepted + seg.steps_rejected >= s.max_steps {
                return Err(IntegrationError::TooManySteps { t_s: t, max_steps: s.max_steps });
            }
            // The step the controller wants, kept for the next segment when this one is cut short.
            seg.h_next_s = h;
            let last = t + h >= t_end_s;
            if last {
                h = t_end_s - t;
            }
            let step = P::step(&f, t, &y, &k1, h, &scale);
            seg.rhs_evaluations += P::EVALUATIONS;
            let t_new = if last { t_end_s } else { t + h };
            if !step.error.is_finite() || !step.y_new.iter().all(|v| v.is_finite()) {
                if h <= s.h_min_s {
                    return Err(IntegrationError::NonFinite { t_s: t });
                }
                h *= 0.25;
                seg.steps_rejected += 1;
                last_rejected = true;
                continue;
            }
            // Step-size factor with safety 0.9, kept within [0.2, 10] (no growth straight after a
            // rejection).
            let grow = if last_rejected { 1.0 } else { 10.0 };
            let factor = (0.9 * step.error.powf(P::ERROR_EXPONENT)).clamp(0.2, grow);
            if step.error > 1.0 {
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
            let g_new = events(t_new, &step.y_new);
            let crossed = |i: &usize| g_old[*i] > 0.0 && g_new[*i] <= 0.0;
            if (0..E).any(|i| crossed(&i)) {
                let dense = P::interpolant(&f, t, h, &y, &step);
                seg.rhs_evaluations += P::DENSE_EVALUATIONS;
                let earliest = (0..E)
                    .filter(crossed)
                    .map(|i| {
                        let g = |tt: f64| Ok::<_, ()>(events(tt, &dense.at(tt))[i]);
                        (i, crate::math::solve1d::root(g, t, t_new, 1e-10).unwrap_or(t_new))
                    })
                    .min_by(|a, b| a.1.total_cmp(&b.1));
                if let Some((index, t_event)) = earliest {
                    let y_event = if t_event >= t_new {
                        step.y_new
                    } else {
                        // A fresh, shorter step to the crossing; it is a part of an accepted step,
                        // so its error is smaller, and the interpolant stands in only if it is not.
                        let to_event = P::step(&f, t, &y, &k1, t_event - t, &scale);
                        seg.rhs_evaluations += P::EVALUATIONS;
                        if to_event.error <= 1.0 && to_event.y_new.iter().all(|v| v.is_finite()) {
                            to_event.y_new
                        } else {
                            dense.at(t_event)
                        }
                    };
                    if let Some(dt) = sample_interval_s {
                        sample_grid(observer, &dense, dt, t, t_event);
                    }
                    observer.step_end(t_event, &y_event);
                    seg.t_s = t_event;
                    seg.y = y_event;
                    seg.stop = Stop::Event(index);
                    seg.h_next_s = (h * factor).min(s.h_max_s);
                    return Ok(seg);
                }
            }
            if let Some(dt) = sample_interval_s {
                let dense = P::interpolant(&f, t, h, &y, &step);
                seg.rhs_evaluations += P::DENSE_EVALUATIONS;
                sample_grid(observer, &dense, dt, t, t_new);
            }
            observer.step_end(t_new, &step.y_new);
            t = t_new;
            y = step.y_new;
            k1 = step.f_new;
            g_old = g_new;
            h = (h * factor).min(s.h_max_s);
            if last {
                seg.t_s = t;
                seg.y = y;
                seg.h_next_s = seg.h_next_s.max(h);
                return Ok(seg);
            }
        }
    }
}

/// Calls `observer.sample` at every multiple of `dt_s` strictly inside (t0, t1).
fn sample_grid<const N: usize>(observer: &mut impl Observer<N>, dense: &impl Interpolate<N>, dt_s: f64, t0: f64, t1: f64) {
    let mut k = (t0 / dt_s).floor() + 1.0;
    while k * dt_s < t1 {
        let t = k * dt_s;
        if t > t0 {
            observer.sample(t, &dense.at(t));
        }
        k += 1.0;
    }
}

/// What an integration reports as it goes. A closure `FnMut(t, &y)` is an observer of step ends.
pub trait Observer<const N: usize> {
    /// The initial point, each accepted step's end point, and the final (located) point.
    fn step_end(&mut self, t: f64, y: &State<N>);
    /// A grid spacing, s, if the observer also wants samples between step ends.
    fn sample_interval_s(&self) -> Option<f64> {
        None
    }
    /// The state at a multiple of [`Observer::sample_interval_s`] inside a step, from its dense
    /// output (which costs DOP853 three more evaluations per step).
    fn sample(&mut self, _t: f64, _y: &State<N>) {}
}

impl<const N: usize, F: FnMut(f64, &State<N>)> Observer<N> for F {
    fn step_end(&mut self, t: f64, y: &State<N>) {
        self(t, y)
    }
}

/// Where an integration starts: the time, the state, and the first step size, if it is known
/// (a resumed integration continues with the step its last segment proposed); otherwise the solver
/// picks one.
#[derive(Debug, Clone, Copy)]
pub struct Start<const N: usize> {
    pub t_s: f64,
    pub y: State<N>,
    pub h_s: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::super::{Dop853, Dopri5};
    use super::*;
    use nalgebra::vector;

    /// An observer that looks at nothing.
    fn ignore<const N: usize>(_: f64, _: &State<N>) {}

    /// y' = 1 below y = 1 and 3 above: a jump in f, so a kink in y, at t = 1.
    fn jump(_t: f64, y: &State<1>) -> State<1> {
        vector![if y[0] < 1.0 { 1.0 } else { 3.0 }]
    }

    fn settings() -> AdaptiveSettings {
        AdaptiveSettings { rtol: 1e-8, atol: 1e-8, h_max_s: 0.7, ..Default::default() }
    }

    #[test]
    fn an_event_is_reached_by_a_step_that_stays_before_it() {
        // The accepted step from below 1 to beyond it samples f = 3 in some stages, so its
        // interpolant is only as good as the tolerance near t = 1 (the crossing is located to
        // about 1e-8); the step to the located crossing samples f = 1 only and lands on the line
        // y = t to rounding.
        let s = Adaptive::<Dop853, 1>::new(settings(), vector![1.0]);
        let start = Start { t_s: 0.0, y: vector![0.0], h_s: Some(0.7) };
        let seg = s.solve(jump, start, 5.0, |_, y| [1.0 - y[0]], &mut ignore).unwrap();
        assert_eq!(seg.stop, Stop::Event(0));
        assert!((seg.t_s - 1.0).abs() < 1e-7, "t {}", seg.t_s);
        assert!((seg.y[0] - seg.t_s).abs() < 1e-13, "y {} at t {}", seg.y[0], seg.t_s);
        // Resumed, y reaches 1 at t = 1 and then climbs at 3: y(2) = 4, to the tolerance.
        let on = s.solve(jump, Start { t_s: seg.t_s, y: seg.y, h_s: Some(seg.h_next_s) }, 2.0, |_, _| [1.0], &mut ignore).unwrap();
        assert!((on.y[0] - 4.0).abs() < 1e-6, "{}", on.y[0]);
    }

    #[test]
    fn the_earliest_of_several_events_ends_the_segment() {
        // The oscillator y = cos t: y[0] falls through 0.5 at π/3 and through 0 at π/2.
        let osc = |_t: f64, y: &State<2>| vector![y[1], -y[0]];
        let s = Adaptive::<Dopri5, 2>::new(AdaptiveSettings { rtol: 1e-10, atol: 1e-10, ..Default::default() }, vector![1.0, 1.0]);
        let start = Start { t_s: 0.0, y: vector![1.0, 0.0], h_s: None };
        let seg = s.solve(osc, start, 10.0, |_, y| [y[0], y[0] - 0.5], &mut ignore).unwrap();
        assert_eq!(seg.stop, Stop::Event(1));
        assert!((seg.t_s - std::f64::consts::FRAC_PI_3).abs() < 1e-9);
        assert!((seg.y[0] - 0.5).abs() < 1e-9);
    }

    #[test]
    fn a_resumed_segment_keeps_the_step_size() {
        // Cutting an integration in two at an end time and resuming with the proposed step costs
        // no more than the uncut run plus the restart's one evaluation and its final short step.
        let osc = |_t: f64, y: &State<2>| vector![y[1], -y[0]];
        let s = Adaptive::<Dop853, 2>::new(AdaptiveSettings { rtol: 1e-9, atol: 1e-9, ..Default::default() }, vector![1.0, 1.0]);
        let whole = s.integrate(osc, 0.0, vector![1.0, 0.0], 20.0, |_, _| 1.0, |_, _| {}).unwrap();
        let a = s.integrate(osc, 0.0, vector![1.0, 0.0], 10.0, |_, _| 1.0, |_, _| {}).unwrap();
        let b = s.solve(osc, Start { t_s: a.t_s, y: a.y, h_s: Some(a.h_next_s) }, 20.0, |_, _| [1.0], &mut ignore).unwrap();
        assert!(
            a.steps_accepted + b.steps_accepted <= whole.steps_accepted + 2,
            "{} + {} vs {}",
            a.steps_accepted,
            b.steps_accepted,
            whole.steps_accepted
        );
        assert!((b.y[0] - 20f64.cos()).abs() < 1e-7);
    }
}
