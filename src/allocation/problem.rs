//! The discrete allocation problem: steps with priced quality levels, one or more conditions
//! (scenarios), each with its variances as functions of the Cp chosen per step, and limits on
//! measures of those variances that must all hold (docs/design.md, "Allocation";
//! docs/requirements.md).
//!
//! Var_range and Var_drift of a condition are posynomials in Cp (paper eq. (3): σ_i = s_i/Cp_i,
//! and the surface's variances are sums of c·σ_i² terms). Every measure rises with each variance,
//! so every limit is met more easily as any Cp rises; the search relies on that.

use serde::Serialize;

use crate::dispersion::stats::normal2d::{
    CEP_PER_SD_CIRCULAR, PE_PER_SD, axis_sd_for, box_probability, cep, disk_probability, normal_quantile,
};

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

/// One condition's variances as posynomials in Cp, m².
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Variances {
    pub range_terms: Vec<Term>,
    pub drift_terms: Vec<Term>,
}

impl Variances {
    /// (Var_range, Var_drift) at a Cp per step, m².
    pub fn at(&self, cp: &[f64]) -> (f64, f64) {
        let sum = |terms: &[Term]| terms.iter().map(|t| t.value(cp)).sum::<f64>();
        (sum(&self.range_terms), sum(&self.drift_terms))
    }
}

/// What a limit bounds: a function of one condition's variances (R, D), rising in each. The
/// probabilities are a normal's with independent axes and standard deviations `spread`·√R and
/// `spread`·√D: `spread` carries what the impacts' own shape changes (1 for normal impacts; the
/// goal layer settles it from the surface's model of the impacts).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Measure {
    /// factor·√(R·D), m²: the paper's area (factor π·k²) or the 95 % ellipse's (π·q).
    Area { factor: f64 },
    /// factor·√R, m: σ (factor 1) or the probable error (0.6745 for normal impacts).
    RangeSd { factor: f64 },
    /// factor·√D, m.
    DriftSd { factor: f64 },
    /// The circular error probable about the mean point of impact, m.
    Cep { spread: f64 },
    /// The probability of landing outside the disk of `radius_m` about the mean point (which the
    /// model puts on the aim point).
    CircleMiss { radius_m: f64, spread: f64 },
    /// The probability of landing outside the box ±`half_m` (range, drift) about the aim point,
    /// the mean point `bias_m` off it (inside the box: the probability then rises as either σ
    /// falls).
    BoxMiss { half_m: [f64; 2], bias_m: [f64; 2], spread: f64 },
}

/// A necessary condition of a limit as a half-plane in (z_r, z_d) = (ln R, ln D):
/// `range·z_r + drift·z_d ≤ rhs`, with range and drift 0 or 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cut {
    pub range: f64,
    pub drift: f64,
    pub rhs: f64,
}

impl Measure {
    /// The measure at variances (R, D).
    pub fn value(&self, r: f64, d: f64) -> f64 {
        let sd = |s: f64| [s * r.sqrt(), s * d.sqrt()];
        match *self {
            Measure::Area { factor } => factor * (r * d).sqrt(),
            Measure::RangeSd { factor } => factor * r.sqrt(),
            Measure::DriftSd { factor } => factor * d.sqrt(),
            Measure::Cep { spread } => {
                let [a, b] = sd(spread);
                cep(a, b)
            }
            Measure::CircleMiss { radius_m, spread } => {
                let [a, b] = sd(spread);
                1.0 - disk_probability(radius_m, a, b)
            }
            Measure::BoxMiss { half_m, bias_m, spread } => 1.0 - box_probability(half_m, bias_m, sd(spread)),
        }
    }

    /// Half-planes in (ln R, ln D) that every (R, D) with `value ≤ max` lies in: exact for the
    /// area and the σ; for the CEP and the disk, the circular normal of the same determinant (of
    /// all normals of one det Σ it puts the most in a disk about its mean: its density is the
    /// symmetric decreasing rearrangement of theirs, Hardy–Littlewood) and the strip that holds the
    /// disk (one axis alone); for the box, each axis alone (the other's probability is at most 1).
    /// `None` when no (R, D) meets it. The search evaluates [`Self::value`] on every mix it keeps,
    /// so these need only be necessary.
    pub fn cuts(&self, max: f64) -> Option<Vec<Cut>> {
        let cut = |range: f64, drift: f64, rhs: f64| Cut { range, drift, rhs };
        let sd_cut = |range: f64, drift: f64, sd_max: f64| (sd_max > 0.0).then(|| cut(range, drift, 2.0 * sd_max.ln()));
        if max <= 0.0 {
            return None;
        }
        Some(match *self {
            Measure::Area { factor } => vec![cut(1.0, 1.0, 2.0 * (max / factor).ln())],
            Measure::RangeSd { factor } => vec![sd_cut(1.0, 0.0, max / factor)?],
            Measure::DriftSd { factor } => vec![sd_cut(0.0, 1.0, max / factor)?],
            Measure::Cep { spread } => {
                // CEP ≤ r: the circular normal's √(2 ln 2)·σ and one axis's 0.6745·σ are at most r.
                let geo = max / (CEP_PER_SD_CIRCULAR * spread);
                let axis = max / (PE_PER_SD * spread);
                vec![cut(1.0, 1.0, 4.0 * geo.ln()), sd_cut(1.0, 0.0, axis)?, sd_cut(0.0, 1.0, axis)?]
            }
            Measure::CircleMiss { radius_m, spread } => {
                if max >= 1.0 {
                    return Some(Vec::new());
                }
                // 1 − exp(−ρ²/2σ²) ≥ 1 − m for the circular σ² = s²√(RD); 2Φ(ρ/σ) − 1 ≥ 1 − m per axis.
                let geo2 = radius_m * radius_m / (2.0 * spread * spread * (1.0 / max).ln());
                let axis = radius_m / (spread * normal_quantile(1.0 - 0.5 * max));
                vec![cut(1.0, 1.0, 2.0 * geo2.ln()), sd_cut(1.0, 0.0, axis)?, sd_cut(0.0, 1.0, axis)?]
            }
            Measure::BoxMiss { half_m, bias_m, spread } => {
                if max >= 1.0 {
                    return Some(Vec::new());
                }
                let p = 1.0 - max;
                vec![
                    sd_cut(1.0, 0.0, axis_sd_for(half_m[0], bias_m[0], p) / spread)?,
                    sd_cut(0.0, 1.0, axis_sd_for(half_m[1], bias_m[1], p) / spread)?,
                ]
            }
        })
    }
}

/// `measure` of condition `condition` at most `max`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Limit {
    pub condition: usize,
    pub measure: Measure,
    pub max: f64,
}

/// The cheapest mix that meets every limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Problem {
    pub steps: Vec<Choice>,
    pub conditions: Vec<Variances>,
    pub limits: Vec<Limit>,
}

/// A mix: one level index per step.
pub type Mix = Vec<usize>;

impl Problem {
    /// One condition and one area limit: `required_factor · area_factor · √(Var_range·Var_drift)
    /// ≤ target_area_m2` (the required factor is 1 for the point estimate, > 1 to make an upper
    /// confidence bound meet the target).
    pub fn single_area(steps: Vec<Choice>, variances: Variances, area_factor: f64, required_factor: f64, target_area_m2: f64) -> Problem {
        Problem {
            steps,
            conditions: vec![variances],
            limits: vec![Limit { condition: 0, measure: Measure::Area { factor: area_factor * required_factor }, max: target_area_m2 }],
        }
    }

    pub fn cps(&self, mix: &[usize]) -> Vec<f64> {
        mix.iter().zip(&self.steps).map(|(&l, s)| s.levels[l].cp).collect()
    }

    pub fn cost(&self, mix: &[usize]) -> f64 {
        mix.iter().zip(&self.steps).map(|(&l, s)| s.levels[l].cost).sum()
    }

    /// Each limit's measure at a Cp per step.
    pub fn values_at(&self, cp: &[f64]) -> Vec<f64> {
        let variances: Vec<(f64, f64)> = self.conditions.iter().map(|c| c.at(cp)).collect();
        self.limits
            .iter()
            .map(|l| {
                let (r, d) = variances[l.condition];
                l.measure.value(r, d)
            })
            .collect()
    }

    /// The worst limit's measure over its maximum at a Cp per step: every limit holds when it is at
    /// most 1 (0 with no limits).
    pub fn ratio_at(&self, cp: &[f64]) -> f64 {
        self.values_at(cp).iter().zip(&self.limits).map(|(v, l)| v / l.max).fold(0.0, f64::max)
    }

    pub fn ratio(&self, mix: &[usize]) -> f64 {
        self.ratio_at(&self.cps(mix))
    }

    /// Whether a worst ratio meets every limit.
    pub fn meets_ratio(ratio: f64) -> bool {
        ratio <= 1.0
    }

    /// The problem with every limit's maximum times `scale`: its mixes are those of worst ratio at
    /// most `scale` here.
    pub fn scaled(&self, scale: f64) -> Problem {
        let mut p = self.clone();
        p.limits.iter_mut().for_each(|l| l.max *= scale);
        p
    }

    /// Number of mixes, saturating.
    pub fn mix_count(&self) -> u64 {
        self.steps.iter().fold(1u64, |n, s| n.saturating_mul(s.levels.len() as u64))
    }
}

/// Orders feasible mixes: cheaper first, then the smaller worst ratio, then the lexicographically
/// smaller index vector, so that every search breaks ties the same way.
pub fn better(a: (f64, f64, &[usize]), b: (f64, f64, &[usize])) -> bool {
    (a.0, a.1, a.2).partial_cmp(&(b.0, b.1, b.2)) == Some(std::cmp::Ordering::Less)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every cut holds at points that meet the limit (sampled over a grid of variances), and a
    /// cut is tight where the enclosure is exact.
    #[test]
    fn the_cuts_hold_wherever_the_limit_does() {
        let measures = [
            (Measure::Area { factor: 3.9 }, 6_000.0),
            (Measure::RangeSd { factor: PE_PER_SD }, 40.0),
            (Measure::Cep { spread: 1.0 }, 50.0),
            (Measure::Cep { spread: 1.1 }, 50.0),
            (Measure::CircleMiss { radius_m: 80.0, spread: 1.0 }, 0.1),
            (Measure::BoxMiss { half_m: [120.0, 60.0], bias_m: [20.0, -5.0], spread: 1.05 }, 0.2),
        ];
        for (m, max) in measures {
            let cuts = m.cuts(max).unwrap();
            let mut met = 0;
            for i in 0..80 {
                for j in 0..80 {
                    let (r, d) = ((1.0 + 0.12 * i as f64).exp(), (1.0 + 0.12 * j as f64).exp());
                    if m.value(r, d) <= max {
                        met += 1;
                        for c in &cuts {
                            assert!(c.range * r.ln() + c.drift * d.ln() <= c.rhs + 1e-9, "{m:?} at ({r}, {d}): {c:?}");
                        }
                    }
                }
            }
            assert!(met > 50, "{m:?}: the grid barely meets it");
        }
        // The CEP's geometric cut is exact for a circular normal: CEP = 1.1774 σ.
        let c = Measure::Cep { spread: 1.0 }.cuts(50.0).unwrap()[0];
        let sd = 50.0 / CEP_PER_SD_CIRCULAR;
        assert!((2.0 * (sd * sd).ln() - c.rhs).abs() < 1e-12);
    }

    #[test]
    fn a_scaled_problem_holds_the_mixes_of_that_ratio() {
        let p = crate::allocation::synthetic::random_problem(4, 4, 3);
        let half = p.scaled(0.5);
        crate::allocation::exhaustive::for_each_mix(&p, |m| {
            let r = p.ratio(m);
            if (r - 0.5).abs() > 1e-12 {
                assert_eq!(Problem::meets_ratio(half.ratio(m)), r <= 0.5);
            }
        });
    }
}
