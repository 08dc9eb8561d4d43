//! Cost–tolerance models under a step's priced levels, in y = ln Cp.
//!
//! Two under-estimators, each below every one of the table's points, so that a relaxation built on
//! either bounds the discrete problem from below:
//! - [`CostCurve`], the classic reciprocal-power cost–tolerance model c(Cp) = α + β·Cpᵏ (tolerance
//!   T ∝ 1/Cp, so c = α + β'·T⁻ᵏ), convex in y for β ≥ 0; it is what the continuous optimum uses.
//! - [`lower_hull`], the lower convex envelope of the points (y_l, c_l): the largest convex function
//!   below them, so at least as tight as any fitted convex curve, and tighter still on a sub-range of
//!   levels. Branch and bound uses it.

use serde::{Deserialize, Serialize};

use super::problem::Level;

/// c(Cp) = alpha + beta·Cp^k.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CostCurve {
    pub alpha: f64,
    pub beta: f64,
    pub k: f64,
}

/// The exponents tried by [`CostCurve::fit`]: 0.1 to 10, log-spaced.
const K_GRID: usize = 81;

impl CostCurve {
    pub fn cost(&self, cp: f64) -> f64 {
        self.alpha + self.beta * cp.powf(self.k)
    }

    /// The curve under every level (c(cp_l) ≤ cost_l) that is tightest in the sum Σ_l c(cp_l).
    ///
    /// For a fixed k the fit is a linear programme in (α, β ≥ 0) with two unknowns, whose optimum
    /// lies on a vertex: β = 0 with α = min cost, or two constraints active. All vertices are
    /// enumerated ([`tightest_for`]) — exact, and a few flops for the handful of levels a step has,
    /// where a general LP solver would add nothing. k is searched on a log grid over [0.1, 10] and
    /// refined by Brent's method around the best grid point.
    pub fn fit(levels: &[Level]) -> CostCurve {
        let log_k = |g: usize| -1.0 + 2.0 * g as f64 / (K_GRID - 1) as f64;
        let (g_best, mut best) = (0..K_GRID)
            .map(|g| (g, tightest_for(levels, 10f64.powf(log_k(g)))))
            .fold((0, tightest_for(levels, 1.0)), |a, b| if b.1.1 > a.1.1 { b } else { a });
        let (lo, hi) = (log_k(g_best.saturating_sub(1)), log_k((g_best + 1).min(K_GRID - 1)));
        let refined = crate::math::solve1d::maximize(|lk| Ok::<_, ()>(tightest_for(levels, 10f64.powf(lk)).1), lo, hi, 1e-9);
        if let Ok((lk, _)) = refined {
            let r = tightest_for(levels, 10f64.powf(lk));
            if r.1 > best.1 {
                best = r;
            }
        }
        // Move α down by any rounding excess, so that the curve is under the points exactly.
        let mut c = best.0;
        let excess = levels.iter().map(|l| c.cost(l.cp) - l.cost).fold(0.0, f64::max);
        c.alpha -= excess;
        c
    }
}

/// For one exponent k: the (α, β ≥ 0) under every point with the largest Σ_l c(cp_l), and that sum.
fn tightest_for(levels: &[Level], k: f64) -> (CostCurve, f64) {
    let min_cost = levels.iter().map(|l| l.cost).fold(f64::INFINITY, f64::min);
    let mut best = (CostCurve { alpha: min_cost, beta: 0.0, k }, min_cost * levels.len() as f64);
    let x: Vec<f64> = levels.iter().map(|l| l.cp.powf(k)).collect();
    for a in 0..levels.len() {
        for b in a + 1..levels.len() {
            let dx = x[b] - x[a];
            if dx.abs() < 1e-12 * x[a].max(x[b]) {
                continue;
            }
            let beta = (levels[b].cost - levels[a].cost) / dx;
            if beta <= 0.0 {
                continue;
            }
            let alpha = levels[a].cost - beta * x[a];
            // Under every point, up to rounding (removed at the end of `fit`).
            if !levels.iter().zip(&x).all(|(l, xi)| alpha + beta * xi <= l.cost + 1e-12 * l.cost.abs().max(1.0)) {
                continue;
            }
            let sum: f64 = x.iter().map(|xi| alpha + beta * xi).sum();
            if sum > best.1 {
                best = (CostCurve { alpha, beta, k }, sum);
            }
        }
    }
    best
}

/// A line c ≥ slope·y + intercept in y = ln Cp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    pub slope: f64,
    pub intercept: f64,
}

/// The lower convex envelope of (ln cp, cost) over `levels`, as the lines through its consecutive
/// vertices (one flat line when all levels share one Cp). On [min ln cp, max ln cp] the envelope
/// is the maximum of these lines.
pub fn lower_hull(levels: &[&Level]) -> Vec<Piece> {
    let mut pts: Vec<(f64, f64)> = levels.iter().map(|l| (l.cp.ln(), l.cost)).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    // Of equal y keep the cheapest (the first after the sort).
    pts.dedup_by(|b, a| b.0 == a.0);
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(pts.len());
    for p in pts {
        while hull.len() >= 2 {
            let (o, a) = (hull[hull.len() - 2], hull[hull.len() - 1]);
            // Pop `a` unless o → a → p turns left (counter-clockwise).
            if (a.0 - o.0) * (p.1 - o.1) - (a.1 - o.1) * (p.0 - o.0) <= 0.0 {
                hull.pop();
            } else {
                break;
            }
        }
        hull.push(p);
    }
    if hull.len() == 1 {
        return vec![Piece { slope: 0.0, intercept: hull[0].1 }];
    }
    hull.windows(2)
        .map(|w| {
            let slope = (w[1].1 - w[0].1) / (w[1].0 - w[0].0);
            Piece { slope, intercept: w[0].1 - slope * w[0].0 }
        })
        .collect()
}

/// The envelope's value at y.
pub fn hull_value(pieces: &[Piece], y: f64) -> f64 {
    pieces.iter().map(|p| p.slope * y + p.intercept).fold(f64::NEG_INFINITY, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn levels(points: &[(f64, f64)]) -> Vec<Level> {
        points.iter().map(|&(cp, cost)| Level { name: String::new(), cp, cost }).collect()
    }

    #[test]
    fn a_curve_through_the_points_is_recovered() {
        // Points exactly on 5 + 20·Cp²: the tightest fit passes through all three.
        let l = levels(&[
            (0.8335, 5.0 + 20.0 * 0.8335f64.powi(2)),
            (1.165, 5.0 + 20.0 * 1.165f64.powi(2)),
            (1.835, 5.0 + 20.0 * 1.835f64.powi(2)),
        ]);
        let c = CostCurve::fit(&l);
        for p in &l {
            assert!((c.cost(p.cp) - p.cost).abs() < 1e-6 * p.cost, "{c:?}");
        }
        assert!((c.k - 2.0).abs() < 1e-6, "{c:?}");
    }

    #[test]
    fn the_curve_stays_under_every_point() {
        let l = levels(&[(0.8335, 40.0), (1.165, 95.0), (1.835, 260.0), (1.4, 300.0), (1.0, 20.0)]);
        let c = CostCurve::fit(&l);
        assert!(c.beta >= 0.0);
        assert!(l.iter().all(|p| c.cost(p.cp) <= p.cost), "{c:?}");
        // Tighter than the flat bound.
        assert!(c.beta > 0.0);
    }

    #[test]
    fn the_hull_is_convex_under_the_points_and_touches_the_vertices() {
        let l = levels(&[(0.8, 40.0), (1.0, 80.0), (1.2, 60.0), (1.8, 260.0), (1.8, 200.0)]);
        let refs: Vec<&Level> = l.iter().collect();
        let h = lower_hull(&refs);
        for p in &l {
            assert!(hull_value(&h, p.cp.ln()) <= p.cost + 1e-9);
        }
        // (1.0, 80) lies above the chord from (0.8, 40) to (1.2, 60); the others are vertices.
        for (cp, cost) in [(0.8, 40.0), (1.2, 60.0), (1.8, 200.0)] {
            assert!((hull_value(&h, f64::ln(cp)) - cost).abs() < 1e-9);
        }
        assert!(hull_value(&h, 1.0f64.ln()) < 80.0);
        // Slopes increase: convex.
        assert!(h.windows(2).all(|w| w[0].slope <= w[1].slope));
        // Any convex curve under the points is under the hull.
        let c = CostCurve::fit(&l);
        for i in 0..=100 {
            let y = 0.8f64.ln() + (1.8f64.ln() - 0.8f64.ln()) * i as f64 / 100.0;
            assert!(c.cost(y.exp()) <= hull_value(&h, y) + 1e-9);
        }
    }
}
