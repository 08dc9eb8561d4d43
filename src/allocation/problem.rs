//! The discrete allocation problem: steps with priced quality levels, and the dispersion area as a
//! function of the Cp chosen per step (docs/design.md, "Allocation").
//!
//! Var_range and Var_drift are posynomials in Cp (paper eq. (3): σ_i = s_i/Cp_i, and the surface's
//! variances are sums of c·σ_i² terms), and the area is `area_factor·√(Var_range·Var_drift)`.

use serde::Serialize;

/// One quality level on offer for a step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Level {
    pub name: String,
    pub cp: f64,
    /// Cost per rocket.
    pub cost: f64,
}

/// A manufacturing step and its levels (in the cost table's order).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Choice {
    pub name: String,
    pub levels: Vec<Level>,
}

/// One monomial of a variance: `coef_m2 · Π_j Cp_j^(−power_j)`. A constant term has no powers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Term {
    pub coef_m2: f64,
    /// (step index, power), power > 0.
    pub powers: Vec<(usize, f64)>,
}

impl Term {
    pub fn constant(coef_m2: f64) -> Self {
        Term { coef_m2, powers: Vec::new() }
    }

    /// `coef · Cp_step^(−2)`: one error's variance contribution, σ² ∝ Cp⁻² (eq. (3)).
    pub fn inverse_square(step: usize, coef_m2: f64) -> Self {
        Term { coef_m2, powers: vec![(step, 2.0)] }
    }

    pub fn value(&self, cp: &[f64]) -> f64 {
        self.powers.iter().fold(self.coef_m2, |v, &(j, p)| v * cp[j].powf(-p))
    }
}

/// Cheapest mix with `required_factor · area ≤ target_area_m2`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Problem {
    pub steps: Vec<Choice>,
    pub range_terms: Vec<Term>,
    pub drift_terms: Vec<Term>,
    /// area = area_factor · √(Var_range · Var_drift), m² per m².
    pub area_factor: f64,
    /// The constraint is on `required_factor · area` (1 for the point estimate; > 1 to make an
    /// upper confidence bound meet the target).
    pub required_factor: f64,
    pub target_area_m2: f64,
}

/// A mix: one level index per step.
pub type Mix = Vec<usize>;

impl Problem {
    pub fn cps(&self, mix: &[usize]) -> Vec<f64> {
        mix.iter().zip(&self.steps).map(|(&l, s)| s.levels[l].cp).collect()
    }

    pub fn cost(&self, mix: &[usize]) -> f64 {
        mix.iter().zip(&self.steps).map(|(&l, s)| s.levels[l].cost).sum()
    }

    /// (Var_range, Var_drift) at a Cp per step, m².
    pub fn variances_at(&self, cp: &[f64]) -> (f64, f64) {
        let sum = |terms: &[Term]| terms.iter().map(|t| t.value(cp)).sum::<f64>();
        (sum(&self.range_terms), sum(&self.drift_terms))
    }

    /// The predicted area at a Cp per step, m² (without the required factor).
    pub fn area_at(&self, cp: &[f64]) -> f64 {
        let (r, d) = self.variances_at(cp);
        self.area_factor * (r * d).sqrt()
    }

    pub fn area(&self, mix: &[usize]) -> f64 {
        self.area_at(&self.cps(mix))
    }

    /// Whether a predicted area meets the target (with the required factor).
    pub fn meets(&self, area_m2: f64) -> bool {
        self.required_factor * area_m2 <= self.target_area_m2
    }

    /// The problem with another target.
    pub fn with_target(&self, target_area_m2: f64) -> Problem {
        Problem { target_area_m2, ..self.clone() }
    }

    /// Number of mixes, saturating.
    pub fn mix_count(&self) -> u64 {
        self.steps.iter().fold(1u64, |n, s| n.saturating_mul(s.levels.len() as u64))
    }
}

/// Orders feasible mixes: cheaper first, then smaller area, then the lexicographically smaller
/// index vector, so that every search breaks ties the same way.
pub fn better(a: (f64, f64, &[usize]), b: (f64, f64, &[usize])) -> bool {
    (a.0, a.1, a.2).partial_cmp(&(b.0, b.1, b.2)) == Some(std::cmp::Ordering::Less)
}
