//! The exact discrete optimum by branch and bound on the conic relaxation ([`super::conic`]).
//!
//! A node is a box: for each step an interval of its levels sorted by Cp. Its bound is the
//! relaxation over the box with each free step's cost under the lower convex hull of the box's
//! levels (tighter as the intervals shrink), or, when the box's cheapest mix already meets every
//! limit, that mix's cost exactly. The relaxation holds each limit by necessary conditions only
//! (exact for areas and σ, enclosures for the CEP and the probabilities): a mix is kept only when
//! it meets the limits themselves, and a box of one mix is settled by them, so the proof is exact
//! for every kind. Rounding the relaxed Cp up to the next level gives a mix that meets the cuts
//! (every measure falls as any Cp rises), which supplies incumbents early. The search
//! keeps the two best mixes, so that the runner-up is proved as well as the optimum: a node is
//! dropped only when its bound is no better than the second-best cost found.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use serde::{Deserialize, Serialize};

use super::conic::{Relaxation, StepCost, StepSpec, relax};
use super::curve::lower_hull;
use super::problem::{Mix, Problem, better};

/// A mix that meets every limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Found {
    pub mix: Mix,
    pub cost: f64,
    /// Its worst limit's measure over its maximum ([`Problem::ratio`]).
    pub ratio: f64,
}

/// What the search proved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Certificate {
    pub method: String,
    /// No mix that meets the target costs less than this; +∞ (written as null) when no mix meets it.
    #[serde(deserialize_with = "super::json::f64_or_infinity")]
    pub lower_bound: f64,
    /// (cost − lower_bound)/cost of the best mix; 0 when proved; +∞ (written as null) with no mix.
    #[serde(deserialize_with = "super::json::f64_or_infinity")]
    pub gap: f64,
    pub proved_optimal: bool,
    /// The relaxation's bound at the root.
    pub root_bound: Option<f64>,
    pub nodes_explored: usize,
    pub relaxations_solved: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    pub best: Option<Found>,
    pub runner_up: Option<Found>,
    pub certificate: Certificate,
}

#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Stop after this many nodes (the answer then carries its gap).
    pub max_nodes: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options { max_nodes: 200_000 }
    }
}

pub const METHOD: &str = "best-first branch and bound; bounds from the clarabel exponential-cone relaxation with costs under the lower convex hull of each step's levels in ln Cp";

/// Levels of a step by increasing Cp (then cost, then table order).
fn sorted_levels(problem: &Problem) -> Vec<Vec<usize>> {
    problem
        .steps
        .iter()
        .map(|s| {
            let mut idx: Vec<usize> = (0..s.levels.len()).collect();
            idx.sort_by(|&a, &b| {
                let (la, lb) = (&s.levels[a], &s.levels[b]);
                la.cp.total_cmp(&lb.cp).then(la.cost.total_cmp(&lb.cost)).then(a.cmp(&b))
            });
            idx
        })
        .collect()
}

struct Node {
    bound: f64,
    /// Per step, [lo, hi] positions in the sorted levels.
    intervals: Vec<(usize, usize)>,
    /// The relaxation's Cp per step, to branch on.
    relaxed_cp: Option<Vec<f64>>,
}

impl PartialEq for Node {
    fn eq(&self, o: &Self) -> bool {
        self.bound == o.bound
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Node {
    /// The heap pops the lowest bound first.
    fn cmp(&self, o: &Self) -> Ordering {
        o.bound.total_cmp(&self.bound)
    }
}

struct Search<'a> {
    problem: &'a Problem,
    sorted: Vec<Vec<usize>>,
    top: Vec<Found>,
    heap: BinaryHeap<Node>,
    nodes: usize,
    relaxations: usize,
}

impl Search<'_> {
    fn mix_at(&self, intervals: &[(usize, usize)], pick: impl Fn(usize, (usize, usize)) -> usize) -> Mix {
        intervals.iter().enumerate().map(|(i, &iv)| self.sorted[i][pick(i, iv)]).collect()
    }

    /// Nodes whose bound is at or above this cannot hold one of the two best mixes.
    fn threshold(&self) -> f64 {
        if self.top.len() == 2 { self.top[1].cost } else { f64::INFINITY }
    }

    fn offer(&mut self, mix: Mix) {
        let ratio = self.problem.ratio(&mix);
        if !Problem::meets_ratio(ratio) || self.top.iter().any(|f| f.mix == mix) {
            return;
        }
        let cost = self.problem.cost(&mix);
        let pos = self.top.iter().position(|f| better((cost, ratio, &mix), (f.cost, f.ratio, &f.mix))).unwrap_or(self.top.len());
        if pos < 2 {
            self.top.insert(pos, Found { mix, cost, ratio });
            self.top.truncate(2);
        }
    }

    /// Bounds a box and queues it (or drops it).
    fn visit(&mut self, intervals: Vec<(usize, usize)>) {
        self.nodes += 1;
        let p = self.problem;
        let levels = |i: usize, (lo, hi): (usize, usize)| self.sorted[i][lo..=hi].iter().map(move |&l| &p.steps[i].levels[l]);
        // The box's cheapest mix: if it meets the target it is the box's best.
        let cheapest = self.mix_at(&intervals, |i, (lo, hi)| {
            (lo..=hi)
                .min_by(|&a, &b| p.steps[i].levels[self.sorted[i][a]].cost.total_cmp(&p.steps[i].levels[self.sorted[i][b]].cost))
                .unwrap_or(lo)
        });
        let cheapest_cost = p.cost(&cheapest);
        if cheapest_cost >= self.threshold() {
            return;
        }
        if Problem::meets_ratio(p.ratio(&cheapest)) {
            self.offer(cheapest.clone());
            // The rest of the box, as disjoint boxes without that mix.
            let pos: Vec<usize> =
                cheapest.iter().enumerate().map(|(i, l)| self.sorted[i].iter().position(|x| x == l).unwrap_or(0)).collect();
            for d in 0..intervals.len() {
                let (lo, hi) = intervals[d];
                // Below and above the mix's level on step d; the steps before d at the mix's levels.
                let parts = [(pos[d] > lo).then(|| (lo, pos[d] - 1)), (pos[d] < hi).then(|| (pos[d] + 1, hi))];
                for part in parts.into_iter().flatten() {
                    let mut sub = intervals.clone();
                    sub[..d].iter_mut().zip(&pos[..d]).for_each(|(iv, &q)| *iv = (q, q));
                    sub[d] = part;
                    self.visit(sub);
                }
            }
            return;
        }
        // Every measure is smallest at the top of every interval.
        let best_quality = self.mix_at(&intervals, |_, (_, hi)| hi);
        if !Problem::meets_ratio(p.ratio(&best_quality)) {
            return;
        }
        if intervals.iter().all(|(lo, hi)| lo == hi) {
            return; // a single mix that does not meet the limits
        }
        let specs: Vec<StepSpec> = intervals
            .iter()
            .enumerate()
            .map(|(i, &(lo, hi))| {
                if lo == hi {
                    let l = &p.steps[i].levels[self.sorted[i][lo]];
                    StepSpec::Fixed { cp: l.cp, cost: l.cost }
                } else {
                    let ls: Vec<_> = levels(i, (lo, hi)).collect();
                    StepSpec::Free { cp_lo: ls[0].cp, cp_hi: ls[ls.len() - 1].cp, cost: StepCost::Hull(lower_hull(&ls)) }
                }
            })
            .collect();
        self.relaxations += 1;
        let (bound, relaxed_cp) = match relax(p, &specs) {
            Relaxation::Bound { cost, cp } => {
                // Round every Cp up to a level: every measure can only fall, so the mix meets the
                // relaxation's cuts; `offer` checks it against the limits themselves.
                let rounded = self.mix_at(&intervals, |i, (lo, hi)| {
                    (lo..=hi).find(|&k| p.steps[i].levels[self.sorted[i][k]].cp >= cp[i] * (1.0 - 1e-9)).unwrap_or(hi)
                });
                self.offer(rounded);
                (cost.max(cheapest_cost), Some(cp))
            }
            // Infeasible cannot be right here (the best-quality mix meets the limits, so their
            // necessary cuts); like a failure, it leaves the trivial bound.
            Relaxation::Infeasible | Relaxation::Failed(_) => (cheapest_cost, None),
        };
        if bound < self.threshold() {
            self.heap.push(Node { bound, intervals, relaxed_cp });
        }
    }

    /// Splits a box in two on the step whose relaxed Cp lies deepest between two levels (or, with no
    /// relaxed point, the widest interval at its middle).
    fn branch(&mut self, node: Node) {
        let p = self.problem;
        let free: Vec<usize> = (0..node.intervals.len()).filter(|&i| node.intervals[i].0 < node.intervals[i].1).collect();
        let cp_at = |i: usize, k: usize| p.steps[i].levels[self.sorted[i][k]].cp;
        let split = |i: usize, cp: f64| {
            let (lo, hi) = node.intervals[i];
            // Levels with Cp ≤ the relaxed Cp go left; both sides keep at least one level.
            let below = (lo..=hi).filter(|&k| cp_at(i, k) <= cp).count();
            lo + below.clamp(1, hi - lo) - 1
        };
        let choice = node.relaxed_cp.as_ref().and_then(|cp| {
            free.iter()
                .map(|&i| {
                    let (lo, hi) = node.intervals[i];
                    let y = cp[i].ln();
                    let below = (lo..=hi).rev().find(|&k| cp_at(i, k).ln() <= y).unwrap_or(lo);
                    let above = (lo..=hi).find(|&k| cp_at(i, k).ln() >= y).unwrap_or(hi);
                    let (ya, yb) = (cp_at(i, below).ln(), cp_at(i, above).ln());
                    let frac = if yb > ya { ((y - ya) / (yb - ya)).min((yb - y) / (yb - ya)) } else { 0.0 };
                    (i, frac)
                })
                .filter(|&(_, f)| f > 1e-6)
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(i, _)| (i, split(i, cp[i])))
        });
        let (i, mid) = choice.unwrap_or_else(|| {
            let &i = free.iter().max_by_key(|&&i| node.intervals[i].1 - node.intervals[i].0).unwrap_or(&0);
            let (lo, hi) = node.intervals[i];
            (i, lo + (hi - lo - 1) / 2)
        });
        let (lo, hi) = node.intervals[i];
        for part in [(lo, mid), (mid + 1, hi)] {
            let mut sub = node.intervals.clone();
            sub[i] = part;
            self.visit(sub);
        }
    }
}

/// The cheapest mix that meets the target, and the runner-up, with the proof.
pub fn branch_and_bound(problem: &Problem, options: Options) -> Outcome {
    let sorted = sorted_levels(problem);
    let mut s = Search { problem, sorted, top: Vec::new(), heap: BinaryHeap::new(), nodes: 0, relaxations: 0 };
    if problem.steps.iter().all(|st| !st.levels.is_empty()) {
        let root: Vec<(usize, usize)> = problem.steps.iter().map(|st| (0, st.levels.len() - 1)).collect();
        s.visit(root);
    }
    let root_bound = s.heap.peek().map(|n| n.bound).or(s.top.first().map(|f| f.cost));
    let mut open_bound = f64::INFINITY;
    while let Some(node) = s.heap.pop() {
        if node.bound >= s.threshold() {
            break;
        }
        if s.nodes >= options.max_nodes {
            open_bound = node.bound;
            break;
        }
        s.branch(node);
    }
    let best = s.top.first().cloned();
    let (lower_bound, gap) = match &best {
        Some(b) => {
            let lb = b.cost.min(open_bound);
            (lb, (b.cost - lb) / b.cost.abs().max(f64::MIN_POSITIVE))
        }
        None => (open_bound, f64::INFINITY),
    };
    Outcome {
        runner_up: s.top.get(1).cloned(),
        certificate: Certificate {
            method: METHOD.to_string(),
            lower_bound,
            gap,
            proved_optimal: open_bound.is_infinite(),
            root_bound,
            nodes_explored: s.nodes,
            relaxations_solved: s.relaxations,
        },
        best,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::allocation::exhaustive;
    use crate::allocation::synthetic::random_problem;

    #[test]
    fn matches_enumeration_on_a_few_problems() {
        for seed in 0..30 {
            let p = random_problem(seed, 4, 4);
            let out = branch_and_bound(&p, Options::default());
            let top = exhaustive::best_two(&p);
            let (best, second) = (top.first(), top.get(1));
            assert_eq!(out.best.as_ref().map(|f| &f.mix), best.as_ref().map(|b| &b.0), "seed {seed}");
            assert_eq!(out.runner_up.as_ref().map(|f| &f.mix), second.as_ref().map(|b| &b.0), "seed {seed}");
            assert!(out.certificate.proved_optimal);
        }
    }
}
