//! The contours drawn about the impacts, and the share of the rockets inside each.
//!
//! - **The 95 % ellipse** is the ellipse of the impacts' covariance shape that holds 95 % of the
//!   rockets: {x : (x − x̄)ᵀ S⁻¹ (x − x̄) ≤ q}, area π·q·√det S, with q the empirical 0.95 quantile of
//!   the leave-one-out squared Mahalanobis distances (each impact's distance from the mean and
//!   covariance of the others), so that q is the radius for rockets not in the run: the in-sample
//!   distances are shorter, and their quantile left the ellipse 3.5 % small at n = 250 in a synthetic
//!   sample of the paper's error model. Normal theory takes q = χ²₂(0.95) = 5.99; the impacts' q is
//!   6.6–7.8, because a tilt at a uniform roll angle is a heavy-tailed error, and the normal ellipse
//!   holds 91–94 % of them (tests/numerics/statistics_coverage.rs).
//! - Its area's interval is that of q: ln(area) = ln q + ½ ln det S, and for an elliptical
//!   distribution an error in S moves q by the opposite of what it moves ½ ln det S, so to first
//!   order the area's relative error is q's. q's standard deviation comes from the spacing of the
//!   order statistics about it ([`log_sd_of_quantile`]), and since that spacing spans few order
//!   statistics (27 at n = 1000) the interval takes Student's t with that many degrees of freedom,
//!   not the normal quantile: with the normal one, the spread of the estimated sd alone (18 % at
//!   n = 1000) cost 0.6–1.8 points of coverage, as it did with a bootstrap's sd
//!   (tests/numerics/statistics_coverage.rs, docs/statistics.md). The share of further rockets inside it has
//!   the Beta interval of an order statistic's content ([`super::intervals::content_interval`]).
//! - **The paper's ellipse** (semi-axes the half-widths of the two 95 % prediction intervals, paper
//!   §5) holds the share of this run's impacts that it holds, with an interval from the same
//!   bootstrap (each replicate's share inside its own paper's ellipse): the ellipse is fitted to the
//!   sample, so the share varies far less than a binomial count, and Wilson's interval covered
//!   99.7–100 % (docs/statistics.md).

use rand::RngExt;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::intervals::content_interval;

/// The share of the rockets the 95 % ellipse holds.
pub const ELLIPSE_SHARE: f64 = 0.95;

/// Bootstrap resamples for the interval of the share inside the paper's ellipse: the standard
/// error of a bootstrap standard deviation is about 1/√(2B), 5 % of the interval's half-width at
/// 200.
pub const BOOTSTRAP_REPLICATES: u64 = 200;

/// The 95 % ellipse of a run (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ellipse95 {
    pub area_m2: f64,
    pub area_ci95_m2: [f64; 2],
    /// The standard deviation of ln(area) ([`log_sd_of_quantile`]).
    pub log_sd: f64,
    /// Its degrees of freedom: intervals take Student's t with these ([`t_quantile`]).
    pub log_sd_df: f64,
    /// q, the squared Mahalanobis radius that holds 95 % (χ²₂(0.95) = 5.99 for normal impacts).
    pub radius2: f64,
    /// 95 % interval of the share of further rockets inside this ellipse.
    pub share_ci95: [f64; 2],
    /// The share of the run's impacts inside the paper's ellipse and its 95 % interval.
    pub paper_share: f64,
    pub paper_share_ci95: [f64; 2],
}

/// A 2 × 2 covariance (n − 1 divisor) and mean of points.
#[derive(Debug, Clone, Copy)]
struct Shape {
    mean: [f64; 2],
    cov: [f64; 3],
}

impl Shape {
    fn of(points: impl Iterator<Item = (f64, f64)> + Clone) -> Self {
        let (mut n, mut sx, mut sy) = (0.0, 0.0, 0.0);
        for (x, y) in points.clone() {
            n += 1.0;
            sx += x;
            sy += y;
        }
        let mean = [sx / n, sy / n];
        let (mut xx, mut yy, mut xy) = (0.0, 0.0, 0.0);
        for (x, y) in points {
            let (dx, dy) = (x - mean[0], y - mean[1]);
            xx += dx * dx;
            yy += dy * dy;
            xy += dx * dy;
        }
        Shape { mean, cov: [xx / (n - 1.0), yy / (n - 1.0), xy / (n - 1.0)] }
    }

    fn det(&self) -> f64 {
        self.cov[0] * self.cov[1] - self.cov[2] * self.cov[2]
    }

    /// (x − x̄)ᵀ S⁻¹ (x − x̄).
    fn distance2(&self, x: f64, y: f64, det: f64) -> f64 {
        mahalanobis2(self.cov, det, x - self.mean[0], y - self.mean[1])
    }
}

/// dᵀ Σ⁻¹ d for Σ = [a, c; c, b] given as [a, b, c] with its determinant `det`.
pub fn mahalanobis2(cov: [f64; 3], det: f64, dx: f64, dy: f64) -> f64 {
    (cov[1] * dx * dx - 2.0 * cov[2] * dx * dy + cov[0] * dy * dy) / det
}

/// The leave-one-out squared distance from the in-sample one d² (S with the n − 1 divisor): the
/// distance of a point from the mean and covariance of the other n − 1,
/// (n/(n − 1))²·(n − 2)/(n − 1)·d²/(1 − n·d²/(n − 1)²) (the rank-one update of S⁻¹).
fn leave_one_out(d2: f64, n: f64) -> f64 {
    let denominator = 1.0 - n * d2 / ((n - 1.0) * (n - 1.0));
    if denominator <= 0.0 {
        return f64::INFINITY;
    }
    (n / (n - 1.0)).powi(2) * (n - 2.0) / (n - 1.0) * d2 / denominator
}

/// The `p` quantile of `v` (the linear interpolation of numpy's default, type 7); sorts `v`, which
/// its callers go on to use sorted ([`sorted_quantile`] on it).
pub fn quantile(v: &mut [f64], p: f64) -> f64 {
    v.sort_unstable_by(f64::total_cmp);
    sorted_quantile(v, p)
}

/// The 95 % ellipse of points of shape `shape`: its area, q, and ln q's standard deviation with
/// its degrees of freedom.
struct Fitted {
    area: f64,
    q: f64,
    log_sd: f64,
    df: f64,
}

/// The 95 % ellipse of the points `at(i)`, i < n, of shape `shape`; None when it has no area.
fn fit(shape: &Shape, n: usize, at: impl Fn(usize) -> (f64, f64) + Copy) -> Option<Fitted> {
    let det = shape.det();
    if det.is_nan() || det <= 0.0 {
        return None;
    }
    let nf = n as f64;
    let mut d2: Vec<f64> = (0..n)
        .map(|i| {
            let (x, y) = at(i);
            leave_one_out(shape.distance2(x, y, det), nf)
        })
        .collect();
    let q = quantile(&mut d2, ELLIPSE_SHARE);
    // A handful of impacts can leave a point that the others cannot place (its leave-one-out
    // distance is infinite): no area then.
    let area = std::f64::consts::PI * q * det.sqrt();
    if !(area.is_finite() && area > 0.0) {
        return None;
    }
    let (log_sd, df) = log_sd_of_quantile(&d2, ELLIPSE_SHARE);
    Some(Fitted { area, q, log_sd, df })
}

/// The 95 % ellipse's area of `points` (range, drift), m², with its 95 % interval at the normal
/// quantile `z`, as [`ellipse95`] states them (without the paper's ellipse's share, which needs a
/// bootstrap); `None` where the points give no area. For the 95 % ellipse as an impact statistic
/// ([`super::impact`]).
pub fn ellipse95_area(points: &[[f64; 2]], z: f64) -> Option<super::empirical::Estimate> {
    let shape = Shape::of(points.iter().map(|p| (p[0], p[1])));
    let Fitted { area, log_sd, df, .. } = fit(&shape, points.len(), |i| (points[i][0], points[i][1]))?;
    let t = t_quantile(z, df);
    Some(super::empirical::Estimate { value: area, ci95: [area * (-t * log_sd).exp(), area * (t * log_sd).exp()] })
}

/// The `p` quantile of sorted `v` (type 7).
fn sorted_quantile(v: &[f64], p: f64) -> f64 {
    let top = v.len() - 1;
    let h = (top as f64 * p.clamp(0.0, 1.0)).min(top as f64);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(top);
    v[lo] + (h - lo as f64) * (v[hi] - v[lo])
}

/// The standard deviation of ln q̂ for the `p` quantile of sorted `v`, and its degrees of freedom.
/// Var(q̂) = p(1 − p)/(n·f(q)²), with 1/f(q) from the spacing of the quantiles at p ± w, w =
/// z·√(p(1 − p)/n) (z = 1.96: the ranks that bound the quantile's distribution-free 95 % interval),
/// so sd(ln q̂) = (ln q_{p+w} − ln q_{p−w})/(2z). That spacing is a sum of m = 2wn spacings of
/// adjacent order statistics, nearly independent with a common scale near q, so it has a relative
/// standard deviation of about 1/√m (measured over 2000 resamples at n = 1000: 0.18 against
/// 1/√27 = 0.19), that of a sample standard deviation with m/2 degrees of freedom. The degrees of
/// freedom returned are m, not m/2: a choice measured on the coverage fixtures, where m/2
/// over-covered at n = 250 (96.8–97.7 %; the spacing there reaches into the tail's curvature and
/// overstates the sd by 5–8 %) and m gave 94.0–96.6 % at n = 250 and 1000 (docs/statistics.md).
pub fn log_sd_of_quantile(sorted: &[f64], p: f64) -> (f64, f64) {
    let n = sorted.len() as f64;
    let w = super::Z_975 * (p * (1.0 - p) / n).sqrt();
    let (lo, hi) = (sorted_quantile(sorted, p - w), sorted_quantile(sorted, p + w));
    if !(lo > 0.0 && hi.is_finite()) {
        return (0.0, 0.0);
    }
    ((hi.ln() - lo.ln()) / (2.0 * super::Z_975), (2.0 * w * n).max(1.0))
}

/// The quantile of Student's t with `df` degrees of freedom at the level the normal quantile `z`
/// has (Φ(z)): the same interval's width with an estimated sd. The normal quantile when `df` is 0
/// (a result stored before the degrees of freedom were kept).
pub fn t_quantile(z: f64, df: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    if df <= 0.0 {
        return z;
    }
    StudentsT::new(0.0, 1.0, df).map_or(z, |t| t.inverse_cdf(normal_cdf(z)))
}

/// The share of the points `at(i)`, i < n, inside their own paper's ellipse: semi-axes `k` times
/// each coordinate's standard deviation (k the prediction factor), about their mean. A point on the
/// boundary is inside; with no spread every point is at the centre, inside.
fn paper_share_of(shape: &Shape, n: usize, k: f64, at: impl Fn(usize) -> (f64, f64) + Copy) -> f64 {
    let (a2, b2) = (k * k * shape.cov[0], k * k * shape.cov[1]);
    if !(a2 > 0.0 && b2 > 0.0) {
        return 1.0;
    }
    let inside = (0..n)
        .filter(|&i| {
            let (x, y) = at(i);
            (x - shape.mean[0]).powi(2) / a2 + (y - shape.mean[1]).powi(2) / b2 <= 1.0
        })
        .count();
    inside as f64 / n as f64
}

/// The standard deviation of `v` (n − 1), 0 for fewer than two values.
fn sd_of(v: &[f64]) -> f64 {
    if v.len() < 2 {
        return 0.0;
    }
    let m = v.len() as f64;
    let mean = v.iter().sum::<f64>() / m;
    (v.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / (m - 1.0)).sqrt()
}

/// The 95 % ellipse of impacts `(x, y)` (at least four), with its interval at the normal
/// quantile `z`, and the share inside the paper's ellipse of prediction factor `k`.
pub fn ellipse95(x: &[f64], y: &[f64], k: f64, z: f64) -> Ellipse95 {
    let n = x.len();
    let shape = Shape::of(x.iter().copied().zip(y.iter().copied()));
    let paper_share = paper_share_of(&shape, n, k, |i| (x[i], y[i]));
    // Each replicate draws its n indices from its own stream, so the result is the same at any
    // thread count.
    let shares: Vec<f64> = (0..BOOTSTRAP_REPLICATES)
        .into_par_iter()
        .map(|b| {
            let mut rng = ChaCha8Rng::seed_from_u64(0x746f_6c70_6c61_6e42);
            rng.set_stream(b);
            let idx: Vec<usize> = (0..n).map(|_| rng.random_range(0..n)).collect();
            let at = |i: usize| (x[idx[i]], y[idx[i]]);
            paper_share_of(&Shape::of((0..n).map(at)), n, k, at)
        })
        .collect();
    let share_sd = sd_of(&shares);
    let paper_share_ci95 = [(paper_share - z * share_sd).max(0.0), (paper_share + z * share_sd).min(1.0)];
    let Some(Fitted { area, q, log_sd, df }) = fit(&shape, n, |i| (x[i], y[i])) else {
        return Ellipse95 {
            area_m2: 0.0,
            area_ci95_m2: [0.0; 2],
            log_sd: 0.0,
            log_sd_df: 0.0,
            radius2: 0.0,
            share_ci95: [1.0; 2],
            paper_share,
            paper_share_ci95,
        };
    };
    let t = t_quantile(z, df);
    // The k-th order statistic that the 0.95 quantile is (rounded to the nearer).
    let order = ((n - 1) as f64 * ELLIPSE_SHARE).round() as usize + 1;
    Ellipse95 {
        area_m2: area,
        area_ci95_m2: [area * (-t * log_sd).exp(), area * (t * log_sd).exp()],
        log_sd,
        log_sd_df: df,
        radius2: q,
        share_ci95: content_interval(order, n, 1.0 - 2.0 * (1.0 - normal_cdf(z))),
        paper_share,
        paper_share_ci95,
    }
}

fn normal_cdf(z: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    Normal::standard().cdf(z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_distr::{Distribution, StandardNormal};

    /// On an evenly spaced sample of U(0, 1) (v_i = (i + ½)/n) the quantile function is the
    /// identity, so the spacing estimate is the delta method's closed form sd(ln q̂) =
    /// √(p(1 − p)/n)/p to O(w²), with m = 2wn degrees of freedom.
    #[test]
    fn the_quantiles_log_sd_is_the_closed_form_on_a_uniform_sample() {
        let n = 4000;
        let v: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) / n as f64).collect();
        let (sd, df) = log_sd_of_quantile(&v, 0.95);
        let want = (0.95f64 * 0.05 / n as f64).sqrt() / 0.95;
        assert!((sd / want - 1.0).abs() < 2e-3, "{sd} vs {want}");
        assert!((df - 2.0 * 1.959_963_984_540_054 * (0.95f64 * 0.05 * n as f64).sqrt()).abs() < 1e-9, "{df}");
    }

    /// Student's t at the normal quantile's level: t(0.95; 10) = 1.812461 and t(0.975; 27) =
    /// 2.051831 (tables); the normal quantile itself with no degrees of freedom, nearly it with many.
    #[test]
    fn t_quantiles_are_the_tables() {
        assert!((t_quantile(1.644_853_626_951_472, 10.0) - 1.812_461).abs() < 1e-5);
        assert!((t_quantile(1.959_963_984_540_054, 27.0) - 2.051_831).abs() < 1e-5);
        assert_eq!(t_quantile(1.96, 0.0), 1.96);
        // Many degrees of freedom: z·(1 + (z² + 1)/(4ν)) to O(1/ν²), 1.96 + 2.37e-4 at ν = 10⁴.
        let t = t_quantile(1.96, 1e4);
        assert!((t - 1.96 * (1.0 + (1.96f64.powi(2) + 1.0) / 4e4)).abs() < 1e-5, "{t}");
    }

    #[test]
    fn the_leave_one_out_distance_is_the_distance_from_the_others() {
        let (x, y): (Vec<f64>, Vec<f64>) = (0..30).map(|i| ((i as f64 * 1.7).sin() * 3.0, (i as f64 * 0.9).cos() + 0.1 * i as f64)).unzip();
        let all = Shape::of(x.iter().copied().zip(y.iter().copied()));
        for i in [0usize, 7, 29] {
            let others = Shape::of((0..30).filter(|&j| j != i).map(|j| (x[j], y[j])));
            let direct = others.distance2(x[i], y[i], others.det());
            let updated = leave_one_out(all.distance2(x[i], y[i], all.det()), 30.0);
            assert!((direct / updated - 1.0).abs() < 1e-12, "{i}: {direct} vs {updated}");
        }
    }

    #[test]
    fn normal_impacts_give_the_chi_square_radius() {
        // 20 000 correlated normal points: q → χ²₂(0.95) = 5.991; its standard error here is about
        // 0.7 %, so 3 % is a loose bound that a wrong radius (the in-sample one is not, at this n)
        // or a wrong covariance would miss.
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (x, y): (Vec<f64>, Vec<f64>) = (0..20_000)
            .map(|_| {
                let (a, b): (f64, f64) = (StandardNormal.sample(&mut rng), StandardNormal.sample(&mut rng));
                (100.0 * a, 30.0 * a + 50.0 * b)
            })
            .unzip();
        let e = ellipse95(&x, &y, 2.0, 1.96);
        assert!((e.radius2 / 5.991_464_547 - 1.0).abs() < 0.03, "{e:?}");
        assert!(e.area_ci95_m2[0] < e.area_m2 && e.area_m2 < e.area_ci95_m2[1]);
        // Deterministic: the same impacts give the same interval.
        assert_eq!(ellipse95(&x, &y, 2.0, 1.96), e);
    }

    #[test]
    fn a_tilt_at_a_uniform_roll_angle_needs_a_wider_radius() {
        // δ ~ N(0, 1) at φ uniform, isotropic: d² = 2δ², so q = 2·χ²₁(0.95) = 7.683.
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let (x, y): (Vec<f64>, Vec<f64>) = (0..20_000)
            .map(|_| {
                let d: f64 = StandardNormal.sample(&mut rng);
                let phi = std::f64::consts::TAU * rng.random::<f64>();
                (d * phi.cos(), d * phi.sin())
            })
            .unzip();
        let e = ellipse95(&x, &y, 2.0, 1.96);
        assert!((e.radius2 / 7.682_9 - 1.0).abs() < 0.03, "{e:?}");
    }

    #[test]
    fn the_quantile_interpolates_as_numpy_does() {
        // numpy.quantile([1, 2, 3, 4, 10], 0.95) = 8.8.
        assert!((quantile(&mut [10.0, 2.0, 4.0, 1.0, 3.0], 0.95) - 8.8).abs() < 1e-12);
        assert_eq!(quantile(&mut [5.0], 0.95), 5.0);
    }

    #[test]
    fn the_paper_share_counts_the_boundary() {
        // Four points about the mean (0.5, 0.25): sd 0.5774 and 0.5; at k = 1 two of them lie inside.
        let (x, y) = ([0.0, 1.0, 1.0, 0.0], [0.0, 0.0, 1.0, 0.0]);
        let at = |i: usize| (x[i], y[i]);
        let share = paper_share_of(&Shape::of((0..4).map(at)), 4, 1.0, at);
        let inside = (0..4).filter(|&i| (x[i] - 0.5f64).powi(2) / (1.0 / 3.0) + (y[i] - 0.25f64).powi(2) / 0.25 <= 1.0).count();
        assert_eq!(share, inside as f64 / 4.0);
        let still = |_| (2.0, 3.0);
        assert_eq!(paper_share_of(&Shape::of((0..4).map(still)), 4, 1.0, still), 1.0);
    }
}
