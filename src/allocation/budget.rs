//! The dual plan: the mix of the best precision (the smallest worst ratio of the limits) among
//! those within a budget per rocket, with proof (docs/requirements.md, "Best precision for a
//! budget").
//!
//! The branch and bound answers "the cheapest mix of worst ratio at most t" with proof; the cost of
//! that answer only falls as t grows. So the best ratio within budget B is the least t whose
//! cheapest mix costs at most B: found by bisection in ln t between the smallest ratio any mix has
//! and the ratio of a mix within budget, then settled exactly: a search at t just below the
//! candidate's own ratio proves that every mix of smaller ratio costs more than B (its optimum, or
//! its lower bound, above B). There are finitely many mixes, so this ends, and the answer is exact,
//! not to a tolerance.

use serde::Serialize;

use super::plan::best_quality;
use super::problem::{Mix, Problem};
use super::search::{Found, Options, branch_and_bound};

/// What [`best_within`] proves.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BudgetOutcome {
    /// The mix of the smallest worst ratio within the budget (the cheapest of them on a tie);
    /// `None` when even the cheapest mix costs more.
    pub best: Option<Found>,
    /// The best of the others within the budget.
    pub runner_up: Option<Found>,
    /// Every mix within the budget has a worst ratio of at least this (the best's own when proved).
    pub lower_bound: f64,
    pub proved_optimal: bool,
    /// Branch-and-bound searches made.
    pub searches: usize,
}

/// The cheapest mix of all (on a tie in cost, the one of higher Cp).
pub fn cheapest(problem: &Problem) -> Mix {
    problem
        .steps
        .iter()
        .map(|s| {
            (0..s.levels.len())
                .min_by(|&a, &b| s.levels[a].cost.total_cmp(&s.levels[b].cost).then(s.levels[b].cp.total_cmp(&s.levels[a].cp)))
                .unwrap_or(0)
        })
        .collect()
}

/// Bisection steps in ln t before the exact settling (each halves the bracket; the settling then
/// walks only the mixes within 1e-6 of the answer).
const BISECTIONS: usize = 60;

/// The smallest worst ratio among mixes other than `exclude` costing at most `budget`: the mix,
/// whether it is proved, and the searches made.
fn min_ratio_within(problem: &Problem, budget: f64, exclude: Option<&Mix>, options: Options) -> (Option<Found>, bool, usize) {
    let mut searches = 0;
    // The cheapest mix of ratio ≤ t other than `exclude`, if it is within budget; and whether the
    // search proved that none other is.
    let mut probe = |t: f64| -> (Option<Found>, bool) {
        searches += 1;
        let scaled = problem.scaled(t);
        let out = branch_and_bound(&scaled, options);
        let proved = out.certificate.proved_optimal || out.certificate.lower_bound > budget;
        let found = [out.best, out.runner_up].into_iter().flatten().find(|f| Some(&f.mix) != exclude);
        match found {
            // The search's two cheapest: the first not excluded is the cheapest such mix.
            Some(f) if f.cost <= budget => (Some(Found { ratio: problem.ratio(&f.mix), ..f }), true),
            _ => (None, proved),
        }
    };
    let top = best_quality(problem);
    let mut lo = problem.ratio(&top);
    let start = cheapest(problem);
    let mut best = if Some(&start) != exclude && problem.cost(&start) <= budget {
        Some(Found { ratio: problem.ratio(&start), cost: problem.cost(&start), mix: start })
    } else {
        // With the cheapest excluded (or over budget), from a t every mix meets: the worst-quality
        // mix's ratio, since every measure rises as any Cp falls.
        let worst: Mix = problem
            .steps
            .iter()
            .map(|s| (0..s.levels.len()).min_by(|&a, &b| s.levels[a].cp.total_cmp(&s.levels[b].cp)).unwrap_or(0))
            .collect();
        probe((problem.ratio(&worst) * (1.0 + 1e-9)).max(f64::MIN_POSITIVE)).0
    };
    let Some(mut hi_mix) = best.take() else { return (None, true, searches) };
    let mut proved = true;
    for _ in 0..BISECTIONS {
        if hi_mix.ratio <= lo * (1.0 + 1e-6) {
            break;
        }
        let mid = (lo * hi_mix.ratio).sqrt();
        match probe(mid) {
            (Some(f), _) => hi_mix = f,
            (None, p) => {
                proved &= p;
                lo = mid;
            }
        }
    }
    // Settle: below the candidate's own ratio, nothing within budget (else take it and go on).
    loop {
        match probe(hi_mix.ratio * (1.0 - 1e-12)) {
            (Some(f), _) => hi_mix = f,
            (None, p) => {
                proved &= p;
                break;
            }
        }
    }
    // The cheapest of that ratio.
    if let (Some(f), _) = probe(hi_mix.ratio * (1.0 + 1e-12))
        && f.cost < hi_mix.cost
        && f.ratio <= hi_mix.ratio * (1.0 + 1e-12)
    {
        hi_mix = f;
    }
    (Some(hi_mix), proved, searches)
}

/// The best precision within `budget`: the mix of the smallest worst ratio, the runner-up and the
/// proof.
pub fn best_within(problem: &Problem, budget: f64, options: Options) -> BudgetOutcome {
    let (best, proved, mut searches) = min_ratio_within(problem, budget, None, options);
    let Some(best) = best else {
        return BudgetOutcome { best: None, runner_up: None, lower_bound: f64::INFINITY, proved_optimal: proved, searches };
    };
    let (runner_up, _, more) = min_ratio_within(problem, budget, Some(&best.mix), options);
    searches += more;
    BudgetOutcome { lower_bound: best.ratio, runner_up, best: Some(best), proved_optimal: proved, searches }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::allocation::exhaustive::for_each_mix;
    use crate::allocation::synthetic::random_problem;

    /// The enumeration's answer: the smallest ratio within budget, the cheapest on a tie.
    fn enumerate(p: &Problem, budget: f64, exclude: Option<&Mix>) -> Option<(Mix, f64, f64)> {
        let mut best: Option<(Mix, f64, f64)> = None;
        for_each_mix(p, |m| {
            let (c, r) = (p.cost(m), p.ratio(m));
            if c > budget || Some(&m.to_vec()) == exclude {
                return;
            }
            if best.as_ref().is_none_or(|(bm, bc, br)| (r, c, m) < (*br, *bc, bm.as_slice())) {
                best = Some((m.to_vec(), c, r));
            }
        });
        best
    }

    #[test]
    fn the_best_within_a_budget_is_the_enumerations() {
        for seed in 0..40 {
            let p = random_problem(seed, 4, 4);
            let costs: Vec<f64> = {
                let mut c = Vec::new();
                for_each_mix(&p, |m| c.push(p.cost(m)));
                c.sort_by(f64::total_cmp);
                c
            };
            for q in [0.0, 0.1, 0.5, 0.9, 1.0] {
                let budget = costs[((costs.len() - 1) as f64 * q) as usize];
                let out = best_within(&p, budget, Options::default());
                let want = enumerate(&p, budget, None);
                assert!(out.proved_optimal, "seed {seed} q {q}");
                match (&out.best, &want) {
                    (Some(f), Some((m, c, r))) => {
                        assert!((f.ratio - r).abs() <= 1e-12 * r, "seed {seed} q {q}: ratio {} vs {r}", f.ratio);
                        assert!((f.cost - c).abs() <= 1e-9 * c.abs().max(1.0) || &f.mix == m, "seed {seed} q {q}");
                        assert!(f.cost <= budget);
                        let second = enumerate(&p, budget, Some(&f.mix));
                        assert_eq!(
                            out.runner_up.as_ref().map(|r| (r.ratio * 1e9).round()),
                            second.map(|s| (s.2 * 1e9).round()),
                            "seed {seed} q {q}"
                        );
                    }
                    (None, None) => {}
                    other => panic!("seed {seed} q {q}: {other:?}"),
                }
            }
            // Below the cheapest mix's cost: nothing.
            assert!(best_within(&p, costs[0] * 0.999 - 1e-9, Options::default()).best.is_none());
        }
    }
}
