//! Control-variate estimates of the spread: the flown impacts with each rocket's linear prediction
//! ([`crate::dispersion::linear::LinearPredictor`]) as the control, whose exact mean and covariance
//! under the draws are known.
//!
//! The flown impact is the prediction plus what the response adds beyond linear, so the two
//! correlate as closely as the response is linear (ρ = 0.9999 on the tests' four 100 000-rocket runs), and the
//! prediction's known moments take most of the sampling error out of the flown ones: the variance
//! of an estimate shrinks by about 1 − ρ².
//!
//! **The estimator** (the regression estimator of Lavenberg and Welch, multivariate): with the
//! flown shifts (a, b) from the ideal impact and the predictions (r, d), the per-rocket vectors
//! W = (a, b, a², b², ab) and V = (r, d, r², d², rd), whose mean μ_V is known exactly,
//!
//!   m̂ = W̄ − B·(V̄ − μ_V),  B = S_WV·S_VV⁻¹,
//!
//! estimates E[W]. The variances and the covariance are σ²_r = m₃ − m₁² + Var(m̂₁) (the last term,
//! from the residual covariance, removes the bias of m̂₁²), σ²_d likewise, c = m₅ − m₁m₂ +
//! Cov(m̂₁, m̂₂). B is estimated, not assumed: an input the control explains badly (a nonlinear or
//! fallback characteristic) only lowers the regression's R².
//!
//! **The intervals** take the delete-one jackknife's variance of ln σ²_r, ln σ²_d, ln(σ_r σ_d)
//! and ρ (each rocket's sums taken out in turn, O(n) in all), with Student's t at n − p − 1
//! degrees of freedom (p = 5 controls). Not the residuals' variance S_ee/n with the normal-theory
//! loss factor (n − 2)/(n − p − 2): the residual of a² is cubic and quartic in a heavy-tailed tilt,
//! and that formula stated a log-area sd 27 % short of the actual one on the synthetic run of the
//! tests (coverage 81.5 %), where the jackknife's is 6 % over (coverage in the band).
//!
//! **Never worse than plain.** Where the controlled interval of the paper's area would come out
//! wider than the plain one of the same run (a control that explains nothing), the controlled
//! estimate is the plain one, flagged `control_used: false`.
//!
//! **The paper's area** is π·k(n)²·σ_r·σ_d at the run's own prediction factor k(n) (as the plain
//! area of the run is), so the two stand side by side; its interval is log-normal about it,
//! exp(sd² ± t·sd)·area, with sd the jackknife's of ½(ln σ²_r + ln σ²_d), centred for the log's
//! bias as [`super::intervals::log_area_sd`] is. Its coverage against 100 000-rocket runs is
//! measured in `tests/numerics/control_variate.rs` (docs/statistics.md, "Control variates").
//!
//! The jackknife costs a 5 × 5 Cholesky per rocket, once, when a run's last batch is committed
//! (the whole coverage test, 4 × 100 000 rockets controlled whole and in 4000 runs of 100, takes
//! 4 s on this machine).

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

use super::{Dispersion, prediction_factor, t_975};

/// The number of controls.
const P: usize = 5;

/// Fewest rockets for a controlled estimate: the regression of 5 controls needs n − p − 1 > 0
/// residual degrees of freedom with room to spare (t at 14 is 2.14 against 1.96).
pub const MIN_CONTROLLED_SAMPLES: usize = 20;

/// The control-variate estimates of a run, beside its plain ones.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ControlledDispersion {
    pub n: usize,
    /// Whether the control was used: false where it would have widened the area's interval, and
    /// then every number below is the plain one.
    pub control_used: bool,
    /// The correlation of the flown range (drift) with its linear prediction.
    pub rho: [f64; 2],
    pub range_sd_m: f64,
    pub range_sd_ci95_m: [f64; 2],
    pub drift_sd_m: f64,
    pub drift_sd_ci95_m: [f64; 2],
    pub correlation: f64,
    pub correlation_ci95: [f64; 2],
    /// The paper's area at the run's prediction factor, m², and its 95 % interval.
    pub area_m2: f64,
    pub area_ci95_m2: [f64; 2],
    /// The standard deviation of ln(`area_m2`).
    pub area_log_sd: f64,
    /// Var(ln area) controlled over plain: the share of the plain run's sampling variance left.
    pub area_variance_ratio: f64,
    /// The plain rockets that would give the same interval of the area: n / that ratio.
    pub equivalent_samples: f64,
}

/// The controlled estimates of a run: flown impacts `range_m`, `drift_m` (one per rocket), their
/// predicted shifts `predicted` from `ideal` (range, drift) in the same order, and the predictions'
/// exact `mean_m` and `covariance_m2` ([Var r, Var d, Cov]); `plain` is the run's own plain
/// statistics. `None` below [`MIN_CONTROLLED_SAMPLES`], for unequal lengths, or when the
/// regression is singular (a prediction with no spread): then there is no controlled estimate.
pub fn controlled(
    range_m: &[f64],
    drift_m: &[f64],
    predicted: &[[f64; 2]],
    ideal: [f64; 2],
    mean_m: [f64; 2],
    covariance_m2: [f64; 3],
    plain: &Dispersion,
) -> Option<ControlledDispersion> {
    let n = range_m.len();
    if n < MIN_CONTROLLED_SAMPLES || drift_m.len() != n || predicted.len() != n || plain.n != n {
        return None;
    }
    let nf = n as f64;
    let w_of = |i: usize| {
        let (a, b) = (range_m[i] - ideal[0], drift_m[i] - ideal[1]);
        V::from([a, b, a * a, b * b, a * b])
    };
    let v_of = |i: usize| {
        let [r, d] = predicted[i];
        V::from([r, d, r * r, d * d, r * d])
    };
    let [mr, md] = mean_m;
    let mu_v = V::from([mr, md, covariance_m2[0] + mr * mr, covariance_m2[1] + md * md, covariance_m2[2] + mr * md]);
    let mut sums = Sums::default();
    for i in 0..n {
        sums.add(&w_of(i), &v_of(i), 1.0);
    }
    let full = sums.estimate(&mu_v)?;
    // The delete-one jackknife of each estimate (see the module doc): each sample's sums taken out
    // in turn, O(n) in all.
    let mut leave_out = Vec::with_capacity(n);
    for i in 0..n {
        let mut s = sums.clone();
        s.add(&w_of(i), &v_of(i), -1.0);
        leave_out.push(s.estimate(&mu_v)?.logs());
    }
    let var_j = |k: usize| {
        let mean = leave_out.iter().map(|t| t[k]).sum::<f64>() / nf;
        (nf - 1.0) / nf * leave_out.iter().map(|t| (t[k] - mean).powi(2)).sum::<f64>()
    };
    let [var_ln_r, var_ln_d, var_ln_area, var_rho] = [0, 1, 2, 3].map(var_j);
    let rho = sums.correlations();
    let ratio = var_ln_area / (plain.area_log_sd * plain.area_log_sd);
    if !(ratio.is_finite() && ratio < 1.0) {
        return Some(from_plain(plain, rho));
    }
    let t = t_975(nf - 1.0 - P as f64);
    let k = prediction_factor(n);
    let area_m2 = std::f64::consts::PI * k * k * (full.var_r * full.var_d).sqrt();
    let sd = var_ln_area.sqrt();
    let sd_interval = |v: f64, var_ln: f64| [(0.5 * (v.ln() - t * var_ln.sqrt())).exp(), (0.5 * (v.ln() + t * var_ln.sqrt())).exp()];
    let rho_rd = full.rho();
    let half = t * var_rho.sqrt();
    Some(ControlledDispersion {
        n,
        control_used: true,
        rho,
        range_sd_m: full.var_r.sqrt(),
        range_sd_ci95_m: sd_interval(full.var_r, var_ln_r),
        drift_sd_m: full.var_d.sqrt(),
        drift_sd_ci95_m: sd_interval(full.var_d, var_ln_d),
        correlation: rho_rd,
        correlation_ci95: [(rho_rd - half).max(-1.0), (rho_rd + half).min(1.0)],
        area_m2,
        area_ci95_m2: super::intervals::log_interval(area_m2, sd, sd * sd, t),
        area_log_sd: sd,
        area_variance_ratio: ratio,
        equivalent_samples: nf / ratio,
    })
}

/// The plain estimates in the controlled form (the control was not used).
fn from_plain(d: &Dispersion, rho: [f64; 2]) -> ControlledDispersion {
    ControlledDispersion {
        n: d.n,
        control_used: false,
        rho,
        range_sd_m: d.range.sd_m,
        range_sd_ci95_m: d.range.sd_ci95_m,
        drift_sd_m: d.drift.sd_m,
        drift_sd_ci95_m: d.drift.sd_ci95_m,
        correlation: d.correlation,
        // Fisher's z: the plain run states no interval of its correlation.
        correlation_ci95: {
            let (z, h) = (d.correlation.clamp(-0.999_999, 0.999_999).atanh(), super::Z_975 / ((d.n as f64 - 3.0).max(1.0)).sqrt());
            [(z - h).tanh(), (z + h).tanh()]
        },
        area_m2: d.area_m2,
        area_ci95_m2: d.area_ci95_m2,
        area_log_sd: d.area_log_sd,
        area_variance_ratio: 1.0,
        equivalent_samples: d.n as f64,
    }
}

type V = SVector<f64, P>;
type M = SMatrix<f64, P, P>;

/// The raw sums the regression is made of: adding or taking out one rocket is O(p²).
#[derive(Debug, Clone, Default)]
struct Sums {
    n: f64,
    w: V,
    v: V,
    ww: M,
    wv: M,
    vv: M,
}

/// The controlled variances and covariance of one set of rockets.
#[derive(Debug, Clone, Copy)]
struct Spread {
    var_r: f64,
    var_d: f64,
    cov: f64,
}

impl Spread {
    fn rho(&self) -> f64 {
        (self.cov / (self.var_r * self.var_d).sqrt()).clamp(-1.0, 1.0)
    }

    /// (ln σ²_r, ln σ²_d, ln(σ_r σ_d), ρ): what the jackknife takes the spread of.
    fn logs(&self) -> [f64; 4] {
        let (lr, ld) = (self.var_r.ln(), self.var_d.ln());
        [lr, ld, 0.5 * (lr + ld), self.rho()]
    }
}

impl Sums {
    fn add(&mut self, w: &V, v: &V, sign: f64) {
        self.n += sign;
        self.w += w * sign;
        self.v += v * sign;
        self.ww += w * w.transpose() * sign;
        self.wv += w * v.transpose() * sign;
        self.vv += v * v.transpose() * sign;
    }

    /// The centred sums of squares and products (S_WW, S_WV, S_VV, not yet divided).
    fn centred(&self) -> (V, V, M, M, M) {
        let (wb, vb) = (self.w / self.n, self.v / self.n);
        (wb, vb, self.ww - wb * wb.transpose() * self.n, self.wv - wb * vb.transpose() * self.n, self.vv - vb * vb.transpose() * self.n)
    }

    /// The correlation of the flown range and drift with their predictions.
    fn correlations(&self) -> [f64; 2] {
        let (_, _, ww, wv, vv) = self.centred();
        [0, 1].map(|k| {
            let denom = (ww[(k, k)] * vv[(k, k)]).sqrt();
            if denom > 0.0 { (wv[(k, k)] / denom).clamp(-1.0, 1.0) } else { 0.0 }
        })
    }

    /// The regression estimate (see the module doc); `None` when S_VV is singular or a variance
    /// comes out non-positive.
    fn estimate(&self, mu_v: &V) -> Option<Spread> {
        let n = self.n;
        let (w_bar, v_bar, s_ww, s_wv, s_vv) = self.centred();
        // Scaled to unit diagonal before the solve: the entries span m² to m⁴.
        let scale = V::from_fn(|k, _| s_vv[(k, k)].sqrt());
        if scale.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return None;
        }
        let unit = M::from_fn(|i, j| s_vv[(i, j)] / (scale[i] * scale[j]));
        let inv_unit = unit.cholesky()?.inverse();
        let inv_vv = M::from_fn(|i, j| inv_unit[(i, j)] / (scale[i] * scale[j]));
        let b = s_wv * inv_vv;
        let m = w_bar - b * (v_bar - mu_v);
        // Cov(m̂₁, m̂₂) from the residuals, for the bias of m̂₁² (and m̂₁m̂₂).
        let s_ee = (s_ww - b * s_wv.transpose()) / (n - 1.0 - P as f64);
        let loss = (n - 2.0) / (n - P as f64 - 2.0);
        let c = |i: usize, j: usize| s_ee[(i, j)] * loss / n;
        let spread = Spread { var_r: m[2] - m[0] * m[0] + c(0, 0), var_d: m[3] - m[1] * m[1] + c(1, 1), cov: m[4] - m[0] * m[1] + c(0, 1) };
        (spread.var_r > 0.0 && spread.var_d > 0.0).then_some(spread)
    }
}

#[cfg(test)]
mod tests {
    use rand::rngs::ChaCha8Rng;
    use rand::{RngExt, SeedableRng};
    use rand_distr::StandardNormal;

    use super::*;
    use crate::dispersion::dispersion;

    /// A synthetic run: predictions of a tilt-like heavy-tailed shift (δ·cos φ, δ·sin φ scaled)
    /// with a known covariance, and flown impacts equal to them plus a small quadratic term and
    /// noise (the nonlinear part).
    fn run(n: usize, seed: u64, noise: f64) -> (Vec<f64>, Vec<f64>, Vec<[f64; 2]>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (mut r, mut d, mut p) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..n {
            let delta: f64 = rng.sample(StandardNormal);
            let (s, c) = (std::f64::consts::TAU * rng.random::<f64>()).sin_cos();
            let pred = [100.0 * delta * c, 40.0 * delta * s];
            let e: [f64; 2] = [rng.sample(StandardNormal), rng.sample(StandardNormal)];
            r.push(13_700.0 + pred[0] + 0.002 * pred[0] * pred[0] + noise * e[0]);
            d.push(5.0 + pred[1] + noise * e[1]);
            p.push(pred);
        }
        (r, d, p)
    }

    /// The prediction's exact moments: δ ~ N(0, 1) at a uniform angle gives Var = a²/2.
    const MEAN: [f64; 2] = [0.0; 2];
    const COV: [f64; 3] = [0.5 * 100.0 * 100.0, 0.5 * 40.0 * 40.0, 0.0];

    #[test]
    fn a_close_control_narrows_the_area_interval() {
        let (r, d, p) = run(200, 3, 2.0);
        let plain = dispersion(&r, &d).unwrap();
        let c = controlled(&r, &d, &p, [13_700.0, 5.0], MEAN, COV, &plain).unwrap();
        assert!(c.control_used);
        // The range's quadratic term leaves ρ at 0.97 (a stronger nonlinearity than the reference
        // rocket's): 1 − ρ² = 0.06 of the range variance's sampling error, the drift's less.
        assert!(c.rho.iter().all(|&x| x > 0.96), "{c:?}");
        assert!(c.area_variance_ratio < 0.25, "{c:?}");
        assert!((c.area_variance_ratio - (c.area_log_sd / plain.area_log_sd).powi(2)).abs() < 1e-12);
        assert!((c.equivalent_samples - 200.0 / c.area_variance_ratio).abs() < 1e-9);
        assert!(c.area_ci95_m2[0] < c.area_m2 && c.area_m2 < c.area_ci95_m2[1]);
        assert!(c.range_sd_ci95_m[0] < c.range_sd_m && c.range_sd_m < c.range_sd_ci95_m[1]);
    }

    #[test]
    fn a_control_that_explains_nothing_leaves_the_plain_estimate() {
        // Predictions of another run: independent of these impacts.
        let (r, d, _) = run(200, 3, 2.0);
        let (_, _, p) = run(200, 4, 2.0);
        let plain = dispersion(&r, &d).unwrap();
        let c = controlled(&r, &d, &p, [13_700.0, 5.0], MEAN, COV, &plain).unwrap();
        assert!(!c.control_used, "{c:?}");
        assert_eq!((c.area_m2, c.area_ci95_m2, c.range_sd_m), (plain.area_m2, plain.area_ci95_m2, plain.range.sd_m));
        assert!(c.rho[0].abs() < 0.3, "{c:?}");
    }

    #[test]
    fn too_few_or_mismatched_rockets_have_no_controlled_estimate() {
        let (r, d, p) = run(19, 5, 1.0);
        let plain = dispersion(&r, &d).unwrap();
        assert!(controlled(&r, &d, &p, [13_700.0, 5.0], MEAN, COV, &plain).is_none());
        let (r, d, p) = run(50, 5, 1.0);
        let plain = dispersion(&r, &d).unwrap();
        assert!(controlled(&r, &d, &p[..49], [13_700.0, 5.0], MEAN, COV, &plain).is_none());
        // A prediction with no spread: singular.
        let flat = vec![[0.0, 0.0]; 50];
        assert!(controlled(&r, &d, &flat, [13_700.0, 5.0], MEAN, COV, &plain).is_none());
    }

    /// The interval's coverage on the synthetic run, where the truth is known in closed form:
    /// Var range = a² /2 + 0.002²·Var(x²) + noise², with x = 100 δ cos φ (E x⁴ = 3·100⁴·3/8).
    #[test]
    fn the_controlled_area_interval_covers_the_synthetic_truth() {
        let noise: f64 = 2.0;
        let var_x = 0.5 * 100f64.powi(2);
        let e_x4 = 3.0 * 100f64.powi(4) * 3.0 / 8.0;
        let var_r = var_x + 0.002f64.powi(2) * (e_x4 - var_x * var_x) + noise * noise;
        let var_d = 0.5 * 40f64.powi(2) + noise * noise;
        let (mut covered, seeds) = (0, 400);
        let (mut logs, mut sds) = (Vec::new(), Vec::new());
        for seed in 0..seeds {
            let (r, d, p) = run(100, 1000 + seed, noise);
            let plain = dispersion(&r, &d).unwrap();
            let c = controlled(&r, &d, &p, [13_700.0, 5.0], MEAN, COV, &plain).unwrap();
            let k = prediction_factor(100);
            let truth = std::f64::consts::PI * k * k * (var_r * var_d).sqrt();
            covered += usize::from(c.area_ci95_m2[0] <= truth && truth <= c.area_ci95_m2[1]);
            logs.push((c.area_m2 / truth).ln());
            sds.push(c.area_log_sd);
        }
        let mean = logs.iter().sum::<f64>() / logs.len() as f64;
        let sd = (logs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (logs.len() - 1) as f64).sqrt();
        eprintln!("bias {mean:.4}, empirical sd {sd:.4}, stated sd mean {:.4}", sds.iter().sum::<f64>() / sds.len() as f64);
        // 95 % ± 3 standard errors of a count of 400 (1.1 %).
        let share = covered as f64 / seeds as f64;
        assert!((0.917..=0.983).contains(&share), "covered {share}");
    }
}
