//! The contours drawn about the impacts, and the share of the rockets inside each.
//!
//! - **The 95 % ellipse** is the ellipse of the impacts' covariance shape that holds 95 % of the
//!   rockets: {x : (x − x̄)ᵀ S⁻¹ (x − x̄) ≤ q}, area π·q·√det S, with q the empirical 0.95 quantile of
//!   the leave-one-out squared Mahalanobis distances (each impact's distance from the mean and
//!   covariance of the others), so that q is the radius for rockets not in the run: the in-sample
//!   distances are shorter, and their quantile left the ellipse 3.5 % small at n = 250 in a synthetic
//!   sample of the paper's error model. Normal theory takes q = χ²₂(0.95) = 5.99; the impacts' q is
//!   6.6–7.8, because a tilt at a uniform roll angle is a heavy-tailed error, and the normal ellipse
//!   holds 91–94 % of them (tests/statistics_coverage.rs).
//! - Its area's interval comes from a bootstrap of that construction (B = [`BOOTSTRAP_REPLICATES`]
//!   resamples, ChaCha8 on fixed streams, so it is deterministic given the impacts), as
//!   area·exp(±z·sd) of the replicates' ln(area). The share of further rockets inside it has the
//!   Beta interval of an order statistic's content ([`super::intervals::content_interval`]).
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

/// Bootstrap resamples for the 95 % ellipse's area interval: the standard error of a bootstrap
/// standard deviation is about 1/√(2B), 5 % of the interval's half-width at 200.
pub const BOOTSTRAP_REPLICATES: u64 = 200;

/// The 95 % ellipse of a run (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ellipse95 {
    pub area_m2: f64,
    pub area_ci95_m2: [f64; 2],
    /// The standard deviation of ln(area) (the bootstrap's).
    pub log_sd: f64,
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

/// The `p` quantile of `v` (the linear interpolation of numpy's default, type 7); reorders `v`.
pub fn quantile(v: &mut [f64], p: f64) -> f64 {
    let h = (v.len() - 1) as f64 * p;
    let lo = h.floor() as usize;
    let (_, at, above) = v.select_nth_unstable_by(lo, f64::total_cmp);
    let a = *at;
    match above.iter().copied().min_by(f64::total_cmp) {
        Some(b) => a + (h - lo as f64) * (b - a),
        None => a,
    }
}

/// What one set of points gives: (area, q) of its 95 % ellipse (None when it has no area), and
/// the share of the points inside their own paper's ellipse.
struct PointSet {
    ellipse: Option<(f64, f64)>,
    paper_share: f64,
}

/// The statistics of the points `at(i)`, i < n, with the paper's ellipse at prediction factor `k`.
fn point_set(n: usize, k: f64, at: impl Fn(usize) -> (f64, f64) + Copy) -> PointSet {
    let shape = Shape::of((0..n).map(at));
    PointSet { ellipse: area_of(&shape, n, at), paper_share: paper_share_of(&shape, n, k, at) }
}

/// (area, q) of the 95 % ellipse of the points `at(i)`, i < n, of shape `shape`.
fn area_of(shape: &Shape, n: usize, at: impl Fn(usize) -> (f64, f64) + Copy) -> Option<(f64, f64)> {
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
    // A resample of a handful of impacts can leave a point that the others cannot place (its
    // leave-one-out distance is infinite): no area then.
    let area = std::f64::consts::PI * q * det.sqrt();
    (area.is_finite() && area > 0.0).then_some((area, q))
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
    let whole = point_set(n, k, |i| (x[i], y[i]));
    let paper_share = whole.paper_share;
    // Each replicate draws its n indices from its own stream, so the result is the same at any
    // thread count.
    let replicates: Vec<PointSet> = (0..BOOTSTRAP_REPLICATES)
        .into_par_iter()
        .map(|b| {
            let mut rng = ChaCha8Rng::seed_from_u64(0x746f_6c70_6c61_6e42);
            rng.set_stream(b);
            let idx: Vec<usize> = (0..n).map(|_| rng.random_range(0..n)).collect();
            point_set(n, k, |i| (x[idx[i]], y[idx[i]]))
        })
        .collect();
    let shares: Vec<f64> = replicates.iter().map(|r| r.paper_share).collect();
    let share_sd = sd_of(&shares);
    let paper_share_ci95 = [(paper_share - z * share_sd).max(0.0), (paper_share + z * share_sd).min(1.0)];
    let Some((area, q)) = whole.ellipse else {
        return Ellipse95 {
            area_m2: 0.0,
            area_ci95_m2: [0.0; 2],
            log_sd: 0.0,
            radius2: 0.0,
            share_ci95: [1.0; 2],
            paper_share,
            paper_share_ci95,
        };
    };
    let logs: Vec<f64> = replicates.iter().filter_map(|r| r.ellipse).map(|(a, _)| a.ln()).collect();
    let log_sd = sd_of(&logs);
    // The k-th order statistic that the 0.95 quantile is (rounded to the nearer).
    let order = ((n - 1) as f64 * ELLIPSE_SHARE).round() as usize + 1;
    Ellipse95 {
        area_m2: area,
        area_ci95_m2: [area * (-z * log_sd).exp(), area * (z * log_sd).exp()],
        log_sd,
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
