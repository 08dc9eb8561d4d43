//! A two-level factorial experiment over the errors' δ and φ, with a main-effects regression as in
//! the paper's Tables 5–6: coefficient estimates, standard errors, 95 % confidence intervals and
//! variance inflation factors.
//!
//! It stays in `dispersion` although only the paper's DOE (`paper::doe`) runs it today: it
//! knows nothing of rockets or of the paper (a design matrix and a response in, effects out), which
//! is generic statistics like [`super::stats`].

use nalgebra::DMatrix;
use serde::Serialize;

use super::stats::t_975;

/// One factor's estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Effect {
    pub factor: String,
    /// Half the change of the response from the low to the high level, m.
    pub coefficient: f64,
    pub standard_error: f64,
    pub ci95: [f64; 2],
    /// Variance inflation factor (1 for an orthogonal design); `None` for the intercept.
    pub vif: Option<f64>,
}

/// Least-squares main effects of a two-level design: `levels[run][factor]` is −1 or +1 and
/// `response[run]` the measured value. Returns the intercept first, then one effect per factor.
/// `None` if the design has no residual degrees of freedom or is singular.
pub fn main_effects(names: &[&str], levels: &[Vec<f64>], response: &[f64]) -> Option<Vec<Effect>> {
    let (n, k) = (response.len(), names.len());
    let p = k + 1;
    if n <= p || levels.len() != n {
        return None;
    }
    let x = DMatrix::from_fn(n, p, |i, j| if j == 0 { 1.0 } else { levels[i][j - 1] });
    let y = DMatrix::from_column_slice(n, 1, response);
    let xtx_inv = (x.transpose() * &x).try_inverse()?;
    let beta = &xtx_inv * x.transpose() * &y;
    let residual = &y - &x * &beta;
    let mse = residual.norm_squared() / (n - p) as f64;
    let t = t_975((n - p) as f64);
    // VIF_j = 1/(1 − R_j²), from the inverse correlation matrix of the factor columns.
    let cols = DMatrix::from_fn(n, k, |i, j| levels[i][j]);
    let means: Vec<f64> = (0..k).map(|j| cols.column(j).mean()).collect();
    let centred = DMatrix::from_fn(n, k, |i, j| cols[(i, j)] - means[j]);
    let cov = centred.transpose() * &centred;
    let sd: Vec<f64> = (0..k).map(|j| cov[(j, j)].sqrt()).collect();
    let corr = DMatrix::from_fn(k, k, |a, b| cov[(a, b)] / (sd[a] * sd[b]));
    let vif = corr.try_inverse()?;
    Some(
        (0..p)
            .map(|j| {
                let se = (mse * xtx_inv[(j, j)]).sqrt();
                let c = beta[j];
                Effect {
                    factor: if j == 0 { "intercept".into() } else { names[j - 1].into() },
                    coefficient: c,
                    standard_error: se,
                    ci95: [c - t * se, c + t * se],
                    vif: if j == 0 { None } else { Some(vif[(j - 1, j - 1)]) },
                }
            })
            .collect(),
    )
}

/// All 2^k runs of a full two-level factorial, factor 0 changing fastest.
pub fn full_factorial(k: usize) -> Vec<Vec<f64>> {
    (0..1usize << k).map(|run| (0..k).map(|j| if run >> j & 1 == 1 { 1.0 } else { -1.0 }).collect()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_linear_response_exactly() {
        // y = 10 + 2a − 3b + 0.5c on a 2³ design plus a small known non-linearity a·b·c.
        let design = full_factorial(3);
        let y: Vec<f64> = design.iter().map(|l| 10.0 + 2.0 * l[0] - 3.0 * l[1] + 0.5 * l[2] + 0.1 * l[0] * l[1] * l[2]).collect();
        let e = main_effects(&["a", "b", "c"], &design, &y).unwrap();
        for (effect, expected) in e.iter().zip([10.0, 2.0, -3.0, 0.5]) {
            assert!((effect.coefficient - expected).abs() < 1e-12, "{effect:?}");
        }
        // The a·b·c term is the only residual: SSE = 8 · 0.01, MSE = 0.08/4, SE = √(MSE/8) = 0.05.
        assert!((e[1].standard_error - 0.05).abs() < 1e-12);
        assert!((e[1].vif.unwrap() - 1.0).abs() < 1e-12);
    }
}
