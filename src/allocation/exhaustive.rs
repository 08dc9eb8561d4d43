//! Exhaustive enumeration: the oracle for the branch and bound in tests, and the trade-off curve
//! (every non-dominated mix) for problems small enough to enumerate.

use serde::Serialize;

use super::problem::{Mix, Problem, better};

/// The two best feasible mixes with their costs (cheapest first; fewer when fewer meet every
/// limit), by full enumeration.
pub fn best_two(problem: &Problem) -> Vec<(Mix, f64)> {
    let mut top: Vec<(Mix, f64, f64)> = Vec::with_capacity(3);
    for_each_mix(problem, |mix| {
        let ratio = problem.ratio(mix);
        if !Problem::meets_ratio(ratio) {
            return;
        }
        let cost = problem.cost(mix);
        let pos = top.iter().position(|(m, c, a)| better((cost, ratio, mix), (*c, *a, m))).unwrap_or(top.len());
        if pos < 2 {
            top.insert(pos, (mix.to_vec(), cost, ratio));
            top.truncate(2);
        }
    });
    top.into_iter().map(|(m, c, _)| (m, c)).collect()
}

/// Calls `f` on every mix, in lexicographic order of the level indices.
pub fn for_each_mix(problem: &Problem, mut f: impl FnMut(&[usize])) {
    let n = problem.steps.len();
    if problem.steps.iter().any(|s| s.levels.is_empty()) {
        return;
    }
    let mut mix = vec![0usize; n];
    loop {
        f(&mix);
        let mut i = n;
        loop {
            if i == 0 {
                return;
            }
            i -= 1;
            mix[i] += 1;
            if mix[i] < problem.steps[i].levels.len() {
                break;
            }
            mix[i] = 0;
        }
    }
}

/// A point of the trade-off curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TradeoffPoint {
    pub mix: Mix,
    pub cost: f64,
    /// The worst limit's measure over its maximum ([`Problem::ratio`]).
    pub ratio: f64,
}

/// Largest number of mixes the trade-off curve is enumerated for.
pub const TRADEOFF_MAX_MIXES: u64 = 1 << 20;

/// Every non-dominated mix (no other mix is as cheap and of smaller worst ratio, or cheaper and as
/// small), by increasing cost and decreasing worst ratio; `None` past [`TRADEOFF_MAX_MIXES`]. With
/// one limit the ratio is that measure over a constant, so this is the front of cost and measure.
pub fn tradeoff(problem: &Problem) -> Option<Vec<TradeoffPoint>> {
    if problem.mix_count() > TRADEOFF_MAX_MIXES {
        return None;
    }
    let mut all = Vec::new();
    for_each_mix(problem, |mix| all.push(TradeoffPoint { mix: mix.to_vec(), cost: problem.cost(mix), ratio: problem.ratio(mix) }));
    all.sort_by(|a, b| a.cost.total_cmp(&b.cost).then(a.ratio.total_cmp(&b.ratio)).then(a.mix.cmp(&b.mix)));
    let mut front: Vec<TradeoffPoint> = Vec::new();
    for p in all {
        if front.last().is_none_or(|last| p.ratio < last.ratio) {
            front.push(p);
        }
    }
    Some(front)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::allocation::synthetic::random_problem;

    #[test]
    fn enumeration_visits_every_mix_once() {
        let p = random_problem(3, 4, 4);
        let mut seen = std::collections::HashSet::new();
        for_each_mix(&p, |m| assert!(seen.insert(m.to_vec())));
        assert_eq!(seen.len() as u64, p.mix_count());
    }

    #[test]
    fn the_tradeoff_curve_is_non_dominated() {
        let p = random_problem(5, 4, 4);
        let front = tradeoff(&p).unwrap();
        assert!(front.windows(2).all(|w| w[0].cost <= w[1].cost && w[0].ratio > w[1].ratio));
        for_each_mix(&p, |m| {
            let (c, a) = (p.cost(m), p.ratio(m));
            // Every mix is matched or beaten by a point of the front.
            assert!(front.iter().any(|f| f.cost <= c && f.ratio <= a));
        });
    }
}
