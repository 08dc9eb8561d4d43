//! The linear surface's honesty check: each input flown alone at ±σ and ±3σ of its worst level
//! (low quality, or the scenario's σ), the shifts against the linear prediction, and the variance
//! error that implies at each level.
//!
//! Along each axis (φ = 0° and 90° for a vector kind) the four flights give the odd part of the
//! response exactly as G·u + T·u³ and the even part as B·u² + Q·u⁴ (u = x/σ). A vector kind's
//! response is then cos φ·O_c(δ) + sin φ·O_s(δ) + e0(δ) + cos 2φ·e2(δ), with e0 and e2 the mean and
//! half-difference of the two axes' even parts: the harmonics an axisymmetric body has to this
//! order. Its covariance over φ uniform and u ~ N(μ, s²) is
//! E[½O_cO_cᵀ + ½O_sO_sᵀ + e0e0ᵀ + ½e2e2ᵀ] − E[e0]E[e0]ᵀ (the cross terms average out over φ); a
//! scalar's is E[ffᵀ] − E[f]E[f]ᵀ; the expectations are exact from the normal moments. The
//! linear surface's variance over this one, less 1, is the variance error stated per level.

use serde::{Deserialize, Serialize};

/// The odd and even parts of the response at ±a, (f(a) − f(−a))/2 and (f(a) + f(−a))/2 − f(0),
/// each [range, drift] in m.
pub(super) type Parts = ([f64; 2], [f64; 2]);

/// An input's parts at ±σ and ±3σ, per axis; and its levels (name, Cp, σ at the level over σ of
/// the check).
pub(super) struct Response {
    pub name: String,
    pub vector: bool,
    pub axes: Vec<(Parts, Parts)>,
    pub levels: Vec<(String, f64, f64)>,
}

/// The variance error of the linear terms at one level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LevelError {
    pub level: String,
    pub cp: f64,
    /// Linear over the fourth-order model, less 1.
    pub range_variance_error: f64,
    pub drift_variance_error: f64,
    /// The same error as a share of the total variance (range, drift) with every input at its
    /// worst level: (linear − model) of this input at this level over that total. What a term too
    /// small to matter is shown by (its own relative error can be −96 % of nothing); 0 in checks
    /// stored before it was kept.
    #[serde(default)]
    pub error_of_total: [f64; 2],
}

/// One input's check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearityCheck {
    pub name: String,
    /// rms |shift − linear prediction| / rms |linear prediction| over the flights at σ and at 3σ.
    pub shift_deviation: [f64; 2],
    pub levels: Vec<LevelError>,
    /// Its share of the range and drift variances with every input at its worst level.
    pub share_at_worst: [f64; 2],
    /// The kurtosis E[(x − E x)⁴]/Var² (3 for a normal response) of range and drift of the
    /// fourth-order model at the worst level: what a Monte Carlo run of this input alone needs to
    /// reach a stated precision in its variances (Var(s²)/σ⁴ ≈ (κ − 1)/n), see
    /// [`super::FALLBACK_PRECISION`]. 0 in checks stored before it was kept.
    #[serde(default)]
    pub model_kurtosis: [f64; 2],
    /// Whether its terms must come from a Monte Carlo run: in a variance it holds a share of at least
    /// [`super::NEGLIGIBLE_SHARE`] of, a variance error at the worst level beyond the tolerance, or a
    /// shift deviation beyond [`super::SHIFT_DEVIATION_BOUND`].
    pub falls_back: bool,
}

/// Coefficients of u⁰ … u⁴.
type Poly = [f64; 5];

/// E[uᵏ], k = 0 … `top`, for u ~ N(m, s²): E[uᵏ] = m·E[uᵏ⁻¹] + (k − 1)·s²·E[uᵏ⁻²] (up to 8 for
/// a variance of a degree-4 polynomial, 16 for its fourth moment).
fn moments(m: f64, s: f64, top: usize) -> Vec<f64> {
    let mut e = vec![0.0; top + 1];
    e[0] = 1.0;
    if top >= 1 {
        e[1] = m;
    }
    for k in 2..=top {
        e[k] = m * e[k - 1] + (k - 1) as f64 * s * s * e[k - 2];
    }
    e
}

/// The product of two polynomials in u (coefficients from u⁰).
fn multiply(p: &[f64], q: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; p.len() + q.len() - 1];
    for (i, a) in p.iter().enumerate() {
        for (j, b) in q.iter().enumerate() {
            out[i + j] += a * b;
        }
    }
    out
}

/// E[p(u)] from the moments `e` (at least as many as p has coefficients).
fn expect(p: &[f64], e: &[f64]) -> f64 {
    p.iter().zip(e).map(|(c, m)| c * m).sum()
}

fn mean_product(p: &Poly, q: &Poly, e: &[f64]) -> f64 {
    (0..5).flat_map(|i| (0..5).map(move |j| (i, j))).map(|(i, j)| p[i] * q[j] * e[i + j]).sum()
}

/// The odd polynomial G·u + T·u³ through the odd parts o1 at u = 1 and o3 at u = 3, and the even one
/// B·u² + Q·u⁴ through e1 and e3.
fn fit(o1: f64, o3: f64, e1: f64, e3: f64) -> (Poly, Poly) {
    let t = (o3 - 3.0 * o1) / 24.0;
    let q = (e3 - 9.0 * e1) / 72.0;
    ([0.0, o1 - t, 0.0, t, 0.0], [0.0, 0.0, e1 - q, 0.0, q])
}

fn add(p: &Poly, q: &Poly, w: f64) -> Poly {
    std::array::from_fn(|k| p[k] + w * q[k])
}

impl Response {
    /// Per component (range, drift): the odd and even polynomials of each axis.
    fn polys(&self) -> Vec<[(Poly, Poly); 2]> {
        self.axes.iter().map(|((o1, e1), (o3, e3))| std::array::from_fn(|c| fit(o1[c], o3[c], e1[c], e3[c]))).collect()
    }

    /// (Var_range, Var_drift) of the fourth-order model and of the linear terms at u ~ N(0, s²).
    fn variances(&self, s: f64) -> ([f64; 2], [f64; 2]) {
        let e = moments(0.0, s, 8);
        let p = self.polys();
        let mut model = [0.0; 2];
        let mut linear = [0.0; 2];
        for c in 0..2 {
            if self.vector {
                let (oc, ec) = &p[0][c];
                let (os, es) = &p[1][c];
                let e0 = add(ec, es, 1.0).map(|x| 0.5 * x);
                let e2 = add(ec, es, -1.0).map(|x| 0.5 * x);
                model[c] = 0.5 * mean_product(oc, oc, &e)
                    + 0.5 * mean_product(os, os, &e)
                    + mean_product(&e0, &e0, &e)
                    + 0.5 * mean_product(&e2, &e2, &e)
                    - expect(&e0, &e).powi(2);
                let (gc, gs) = (self.axes[0].0.0[c], self.axes[1].0.0[c]);
                linear[c] = 0.5 * e[2] * (gc * gc + gs * gs);
            } else {
                let (o, ev) = &p[0][c];
                let f = add(o, ev, 1.0);
                model[c] = mean_product(&f, &f, &e) - expect(&f, &e).powi(2);
                let g = self.axes[0].0.0[c];
                linear[c] = e[2] * g * g;
            }
        }
        (model, linear)
    }

    /// (Var, kurtosis E[(x − E x)⁴]/Var²) of range and drift of the fourth-order model at
    /// u ~ N(0, s²). A vector kind's response at roll angle φ is a polynomial of degree 4 in u whose
    /// coefficients are trigonometric polynomials of degree 2 in φ; its fourth power has degree 8
    /// in φ, so the mean over 32 equally spaced angles is the exact mean over φ uniform, and the
    /// mean over u is exact from the normal moments up to u¹⁶.
    fn fourth_moments(&self, s: f64) -> [(f64, f64); 2] {
        let e = moments(0.0, s, 16);
        let p = self.polys();
        std::array::from_fn(|c| {
            let curves: Vec<Vec<f64>> = if self.vector {
                let (oc, ec) = &p[0][c];
                let (os, es) = &p[1][c];
                let e0 = add(ec, es, 1.0).map(|x| 0.5 * x);
                let e2 = add(ec, es, -1.0).map(|x| 0.5 * x);
                (0..32)
                    .map(|j| {
                        let phi = std::f64::consts::TAU * j as f64 / 32.0;
                        let (sn, cs) = phi.sin_cos();
                        let c2 = (2.0 * phi).cos();
                        (0..5).map(|k| cs * oc[k] + sn * os[k] + e0[k] + c2 * e2[k]).collect()
                    })
                    .collect()
            } else {
                let (o, ev) = &p[0][c];
                vec![add(o, ev, 1.0).to_vec()]
            };
            let w = 1.0 / curves.len() as f64;
            let mean: f64 = curves.iter().map(|f| w * expect(f, &e)).sum();
            let (mut m2, mut m4) = (0.0, 0.0);
            for f in &curves {
                let mut d = f.clone();
                d[0] -= mean;
                let d2 = multiply(&d, &d);
                m2 += w * expect(&d2, &e);
                m4 += w * expect(&multiply(&d2, &d2), &e);
            }
            (m2, if m2 > 0.0 { m4 / (m2 * m2) } else { 3.0 })
        })
    }

    fn shift_deviation(&self) -> [f64; 2] {
        // At u = ±1 the linear prediction is ±o1 and the shift ±o1 + e1; at ±3, ±3·o1 and ±o3 + e3.
        let (mut d1, mut p1, mut d3, mut p3) = (0.0, 0.0, 0.0, 0.0);
        for ((o1, e1), (o3, e3)) in &self.axes {
            for c in 0..2 {
                d1 += e1[c] * e1[c];
                p1 += o1[c] * o1[c];
                d3 += (o3[c] - 3.0 * o1[c]).powi(2) + e3[c] * e3[c];
                p3 += 9.0 * o1[c] * o1[c];
            }
        }
        let ratio = |d: f64, p: f64| if p > 0.0 { (d / p).sqrt() } else { 0.0 };
        [ratio(d1, p1), ratio(d3, p3)]
    }
}

/// The checks of every input, and the largest area error of the linear terms with every input at
/// its worst level (|ΔV_r/V_r + ΔV_d/V_d|/2, over the inputs that keep their linear terms).
pub(super) fn check(responses: &[Response], tolerance: f64) -> (Vec<LinearityCheck>, f64) {
    let worst: Vec<([f64; 2], [f64; 2])> = responses.iter().map(|r| r.variances(r.levels[0].2)).collect();
    let total: [f64; 2] = std::array::from_fn(|c| worst.iter().map(|(m, _)| m[c]).sum());
    let relative = |lin: f64, model: f64| if model > 0.0 { lin / model - 1.0 } else { 0.0 };
    let checks: Vec<LinearityCheck> = responses
        .iter()
        .zip(&worst)
        .map(|(r, (model, _))| {
            let levels: Vec<LevelError> = r
                .levels
                .iter()
                .map(|(name, cp, s)| {
                    let (m, l) = r.variances(*s);
                    LevelError {
                        level: name.clone(),
                        cp: *cp,
                        range_variance_error: relative(l[0], m[0]),
                        drift_variance_error: relative(l[1], m[1]),
                        error_of_total: std::array::from_fn(|c| if total[c] > 0.0 { (l[c] - m[c]) / total[c] } else { 0.0 }),
                    }
                })
                .collect();
            let share: [f64; 2] = std::array::from_fn(|c| if total[c] > 0.0 { model[c] / total[c] } else { 0.0 });
            let at_worst = [levels[0].range_variance_error, levels[0].drift_variance_error];
            let shift_deviation = r.shift_deviation();
            let curved = (0..2).any(|k| shift_deviation[k] > super::SHIFT_DEVIATION_BOUND[k]);
            let falls_back = (0..2).any(|c| share[c] >= super::NEGLIGIBLE_SHARE && (at_worst[c].abs() > tolerance || curved));
            let fourth = r.fourth_moments(r.levels[0].2);
            LinearityCheck {
                name: r.name.clone(),
                shift_deviation,
                levels,
                share_at_worst: share,
                model_kurtosis: fourth.map(|(_, k)| k),
                falls_back,
            }
        })
        .collect();
    let mut delta = [0.0; 2];
    for ((model, linear), c) in worst.iter().zip(&checks) {
        if !c.falls_back {
            for k in 0..2 {
                delta[k] += linear[k] - model[k];
            }
        }
    }
    let rel: [f64; 2] = std::array::from_fn(|c| if total[c] > 0.0 { delta[c] / total[c] } else { 0.0 });
    (checks, (0.5 * (rel[0] + rel[1])).abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_moments_are_the_closed_forms() {
        let e = moments(0.0, 2.0, 8);
        assert_eq!(e, [1.0, 0.0, 4.0, 0.0, 48.0, 0.0, 960.0, 0.0, 26880.0]);
        let e = moments(1.5, 0.5, 8);
        // E[u²] = μ² + σ², E[u³] = μ³ + 3μσ², E[u⁴] = μ⁴ + 6μ²σ² + 3σ⁴.
        assert!((e[2] - 2.5).abs() < 1e-14 && (e[3] - (3.375 + 1.125)).abs() < 1e-14);
        assert!((e[4] - (5.0625 + 3.375 + 0.1875)).abs() < 1e-13);
    }

    fn scalar(f: impl Fn(f64) -> [f64; 2]) -> Response {
        let parts = |a: f64| {
            let (p, m) = (f(a), f(-a));
            (std::array::from_fn(|c| 0.5 * (p[c] - m[c])), std::array::from_fn(|c| 0.5 * (p[c] + m[c])))
        };
        Response {
            name: "x".into(),
            vector: false,
            axes: vec![(parts(1.0), parts(3.0))],
            levels: vec![("LQ".into(), 1.0, 1.0), ("HQ".into(), 2.0, 0.5)],
        }
    }

    #[test]
    fn a_linear_response_has_no_error_and_a_curved_one_its_exact_error() {
        let (checks, area) = check(&[scalar(|x| [40.0 * x, -3.0 * x])], 0.05);
        assert!(checks[0].levels.iter().all(|l| l.range_variance_error.abs() < 1e-14 && l.drift_variance_error.abs() < 1e-14));
        assert_eq!(checks[0].shift_deviation, [0.0, 0.0]);
        assert!(area < 1e-14 && !checks[0].falls_back);
        // f = 40u + 2u² + 0.5u³ at u ~ N(0, 1): Var = 40² + 2·40·0.5·3 + 2²·2 + 0.5²·15 = 1731.75; the
        // linear terms use the secant G + T = 40.5: 1640.25, so the error is −5.28 %, past 5 %.
        let (checks, _) = check(&[scalar(|x| [40.0 * x + 2.0 * x * x + 0.5 * x.powi(3), 0.0])], 0.05);
        let e = checks[0].levels[0].range_variance_error;
        assert!((e - (1640.25 / 1731.75 - 1.0)).abs() < 1e-12, "{e}");
        assert!(checks[0].falls_back);
        // Its own variance, however small the input's share, is what `levels` states.
        assert_eq!(checks[0].levels[0].drift_variance_error, 0.0);
    }

    #[test]
    fn a_curved_response_falls_back_even_when_its_variance_error_is_nil() {
        // f = 35u − 10u³: the secant 25 gives Var 625, and so does the cubic (35² − 6·35·10 + 15·10²),
        // so the variance error is 0; but at 3σ the shift is −165 against the linear 75.
        let (checks, _) = check(&[scalar(|x| [35.0 * x - 10.0 * x.powi(3), 0.0])], 0.05);
        assert!(checks[0].levels[0].range_variance_error.abs() < 1e-12, "{:?}", checks[0].levels);
        assert!(checks[0].shift_deviation[1] > 3.0 && checks[0].falls_back, "{:?}", checks[0]);
    }

    #[test]
    fn a_small_inputs_error_does_not_ask_for_a_fallback() {
        let big = scalar(|x| [400.0 * x, 100.0 * x]);
        let small = scalar(|x| [1.0 * x + 0.5 * x * x, 0.0]);
        let (checks, _) = check(&[big, small], 0.05);
        assert!(checks[1].levels[0].range_variance_error.abs() > 0.05);
        assert!(checks[1].share_at_worst[0] < NEGLIGIBLE && !checks[1].falls_back);
    }

    /// The fourth-order model's kurtosis against closed forms: a linear scalar is normal (3); a
    /// linear vector kind, δ·cos(φ − θ)·g with δ normal and φ uniform, has
    /// E[r⁴]/E[r²]² = 3·(3/8)/(1/2)² = 4.5; a quadratic scalar u + a·u² has Var = 1 + 2a² and
    /// fourth central moment 3 + 60a² + 60a⁴ (u ~ N(0, 1)). The variance is the model's.
    #[test]
    fn the_models_kurtosis_is_the_closed_forms() {
        let (checks, _) = check(&[scalar(|x| [40.0 * x, -3.0 * x])], 0.05);
        assert!((checks[0].model_kurtosis[0] - 3.0).abs() < 1e-12, "{:?}", checks[0].model_kurtosis);
        let a: f64 = 0.3;
        let r = scalar(|x| [x + a * x * x, 0.0]);
        let [(v, k), _] = r.fourth_moments(1.0);
        assert!((v - (1.0 + 2.0 * a * a)).abs() < 1e-12 && (v - r.variances(1.0).0[0]).abs() < 1e-12);
        let m4 = 3.0 + 60.0 * a * a + 60.0 * a.powi(4);
        assert!((k - m4 / (v * v)).abs() < 1e-12, "{k}");
        let parts = |g: [f64; 2], a: f64| -> Parts { ([g[0] * a, g[1] * a], [0.0, 0.0]) };
        let vector = Response {
            name: "v".into(),
            vector: true,
            axes: vec![(parts([30.0, 10.0], 1.0), parts([30.0, 10.0], 3.0)), (parts([-8.0, 25.0], 1.0), parts([-8.0, 25.0], 3.0))],
            levels: vec![("LQ".into(), 1.0, 1.0)],
        };
        for (var, kurt) in vector.fourth_moments(1.0) {
            assert!(var > 0.0 && (kurt - 4.5).abs() < 1e-9, "{kurt}");
        }
    }

    #[test]
    fn a_small_inputs_error_is_stated_against_the_total() {
        let big = scalar(|x| [400.0 * x, 100.0 * x]);
        let small = scalar(|x| [1.0 * x + 0.5 * x * x, 0.0]);
        let (checks, _) = check(&[big, small], 0.05);
        let l = &checks[1].levels[0];
        // Its own error is large, its error of the total tiny: linear 1 against 1 + 2·0.25 = 1.5.
        let total = 160_000.0 + 1.5;
        assert!((l.error_of_total[0] - (1.0 - 1.5) / total).abs() < 1e-12, "{l:?}");
        assert!((l.range_variance_error - (1.0 / 1.5 - 1.0)).abs() < 1e-12);
    }

    const NEGLIGIBLE: f64 = super::super::NEGLIGIBLE_SHARE;
}
