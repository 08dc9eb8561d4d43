//! A solved allocation, with everything a plan says besides the mix: the runner-up, what one level
//! up is worth per step, the continuous optimum, the answer for a target no mix meets, and the
//! trade-off curve.

use serde::{Deserialize, Serialize};

use super::conic::{Relaxation, StepCost, StepSpec, relax};
use super::curve::CostCurve;
use super::exhaustive::{TradeoffPoint, tradeoff};
use super::problem::{Mix, Problem};
use super::search::{Certificate, Found, Options, branch_and_bound};

/// One level up on one step, from the chosen mix.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Marginal {
    pub step: usize,
    /// The next level by Cp, or `None` at the top.
    pub to_level: Option<usize>,
    pub extra_cost: Option<f64>,
}

/// How the continuous relaxation ended. On the wire and in stored solutions it is the string it
/// always was: `solved`, `infeasible` or `solver stopped: <the solver's status>`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(into = "String", from = "String")]
pub enum ContinuousStatus {
    Solved,
    Infeasible,
    /// The solver stopped short of an answer, with its own status.
    SolverStopped(String),
}

impl From<ContinuousStatus> for String {
    fn from(s: ContinuousStatus) -> String {
        match s {
            ContinuousStatus::Solved => "solved".into(),
            ContinuousStatus::Infeasible => "infeasible".into(),
            ContinuousStatus::SolverStopped(why) => format!("solver stopped: {why}"),
        }
    }
}

impl From<String> for ContinuousStatus {
    /// Any other string read back is a solver's stop (tolerant: a stored solution always reads).
    fn from(s: String) -> ContinuousStatus {
        match s.as_str() {
            "solved" => ContinuousStatus::Solved,
            "infeasible" => ContinuousStatus::Infeasible,
            _ => ContinuousStatus::SolverStopped(s.strip_prefix("solver stopped: ").unwrap_or(&s).to_string()),
        }
    }
}

/// The continuous optimum: Cp free within each step's range, cost on the fitted curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Continuous {
    pub curves: Vec<CostCurve>,
    /// `None` when the relaxation is infeasible or the solver failed (then `status` says which).
    pub cp: Option<Vec<f64>>,
    /// A lower bound on the cost of every mix that meets the limits.
    pub cost: Option<f64>,
    pub status: ContinuousStatus,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    pub feasible: bool,
    /// The cheapest mix that meets every limit; for limits no mix meets, the cheapest mix of the
    /// smallest worst ratio (and `feasible` is false).
    pub best: Option<Found>,
    pub runner_up: Option<Found>,
    /// runner-up cost − best cost.
    pub margin: Option<f64>,
    pub certificate: Certificate,
    pub marginals: Vec<Marginal>,
    pub continuous: Continuous,
    /// The smallest worst ratio any mix reaches (every step at its best Cp).
    pub smallest_ratio: f64,
    pub tradeoff: Option<Vec<TradeoffPoint>>,
}

/// The continuous geometric programme with a fitted cost–tolerance curve per step.
pub fn continuous(problem: &Problem) -> Continuous {
    let curves: Vec<CostCurve> = problem.steps.iter().map(|s| CostCurve::fit(&s.levels)).collect();
    let specs: Vec<StepSpec> = problem
        .steps
        .iter()
        .zip(&curves)
        .map(|(s, c)| {
            let lo = s.levels.iter().map(|l| l.cp).fold(f64::INFINITY, f64::min);
            let hi = s.levels.iter().map(|l| l.cp).fold(0.0, f64::max);
            if hi > lo {
                StepSpec::Free { cp_lo: lo, cp_hi: hi, cost: StepCost::Curve(*c) }
            } else {
                StepSpec::Fixed { cp: lo, cost: c.cost(lo) }
            }
        })
        .collect();
    match relax(problem, &specs) {
        Relaxation::Bound { cost, cp } => Continuous { curves, cp: Some(cp), cost: Some(cost), status: ContinuousStatus::Solved },
        Relaxation::Infeasible => Continuous { curves, cp: None, cost: None, status: ContinuousStatus::Infeasible },
        Relaxation::Failed(s) => Continuous { curves, cp: None, cost: None, status: ContinuousStatus::SolverStopped(format!("{s:?}")) },
    }
}

/// The mix of every step at its highest Cp (the cheapest such level on a tie): the smallest
/// measures.
pub fn best_quality(problem: &Problem) -> Mix {
    problem
        .steps
        .iter()
        .map(|s| {
            (0..s.levels.len())
                .max_by(|&a, &b| s.levels[a].cp.total_cmp(&s.levels[b].cp).then(s.levels[b].cost.total_cmp(&s.levels[a].cost)))
                .unwrap_or(0)
        })
        .collect()
}

fn marginals(problem: &Problem, mix: &[usize]) -> Vec<Marginal> {
    let cost = problem.cost(mix);
    (0..mix.len())
        .map(|i| {
            let levels = &problem.steps[i].levels;
            let here = levels[mix[i]].cp;
            let up = (0..levels.len())
                .filter(|&l| levels[l].cp > here)
                .min_by(|&a, &b| levels[a].cp.total_cmp(&levels[b].cp).then(levels[a].cost.total_cmp(&levels[b].cost)));
            let Some(up) = up else { return Marginal { step: i, to_level: None, extra_cost: None } };
            let mut m = mix.to_vec();
            m[i] = up;
            Marginal { step: i, to_level: Some(up), extra_cost: Some(problem.cost(&m) - cost) }
        })
        .collect()
}

/// Solves a problem and writes its plan.
pub fn solve(problem: &Problem, options: Options) -> Plan {
    let smallest = problem.ratio(&best_quality(problem));
    let mut outcome = branch_and_bound(problem, options);
    let feasible = outcome.best.is_some();
    if !feasible {
        // The cheapest mix of the smallest worst ratio: the same search with every limit there.
        let floor = problem.scaled(smallest * (1.0 + 1e-12));
        let fallback = branch_and_bound(&floor, options);
        // Its ratio on this problem's limits, not the floor's.
        outcome.best = fallback.best.map(|f| Found { ratio: problem.ratio(&f.mix), ..f });
        outcome.runner_up = None;
    }
    let marginals = outcome.best.as_ref().map(|b| marginals(problem, &b.mix)).unwrap_or_default();
    let margin = match (&outcome.best, &outcome.runner_up) {
        (Some(b), Some(r)) => Some(r.cost - b.cost),
        _ => None,
    };
    Plan {
        feasible,
        best: outcome.best,
        runner_up: outcome.runner_up,
        margin,
        certificate: outcome.certificate,
        marginals,
        continuous: continuous(problem),
        smallest_ratio: smallest,
        tradeoff: tradeoff(problem),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::allocation::synthetic::random_problem;

    #[test]
    fn the_continuous_status_keeps_its_strings_on_the_wire() {
        use ContinuousStatus::*;
        for (status, text) in
            [(Solved, "solved"), (Infeasible, "infeasible"), (SolverStopped("MaxIterations".into()), "solver stopped: MaxIterations")]
        {
            assert_eq!(serde_json::to_value(&status).unwrap(), text);
            assert_eq!(serde_json::from_value::<ContinuousStatus>(text.into()).unwrap(), status);
        }
    }

    #[test]
    fn an_unreachable_target_gets_the_smallest_area_and_its_cost() {
        let p = random_problem(11, 4, 3);
        let p = p.scaled(0.5 * p.ratio(&best_quality(&p)));
        let smallest = p.ratio(&best_quality(&p));
        let plan = solve(&p, Options::default());
        assert!(!plan.feasible);
        let b = plan.best.unwrap();
        assert!((b.ratio - smallest).abs() <= 1e-9 * smallest);
        // No mix of that ratio is cheaper.
        crate::allocation::exhaustive::for_each_mix(&p, |m| {
            if p.ratio(m) <= smallest * (1.0 + 1e-12) {
                assert!(p.cost(m) >= b.cost - 1e-9);
            }
        });
        assert_eq!(plan.continuous.status, ContinuousStatus::Infeasible);
    }

    #[test]
    fn marginals_price_one_level_up() {
        let p = random_problem(12, 4, 3);
        let plan = solve(&p, Options::default());
        let b = plan.best.unwrap();
        for m in &plan.marginals {
            if let (Some(up), Some(extra)) = (m.to_level, m.extra_cost) {
                let l = &p.steps[m.step].levels;
                assert!(l[up].cp > l[b.mix[m.step]].cp);
                assert!((extra - (l[up].cost - l[b.mix[m.step]].cost)).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn a_single_step_with_a_single_level_is_solved() {
        use crate::allocation::problem::{Choice, Level, Term, Variances};
        let problem = |target_area_m2| {
            Problem::single_area(
                vec![Choice { name: "nozzle".into(), levels: vec![Level { name: "LQ".into(), cp: 0.8335, cost: 40.0 }] }],
                Variances { range_terms: vec![Term::inverse_square(0, 500.0)], drift_terms: vec![Term::inverse_square(0, 200.0)] },
                3.85,
                1.0,
                target_area_m2,
            )
        };
        let met = solve(&problem(1e6), Options::default());
        assert!(met.feasible && met.certificate.proved_optimal);
        assert_eq!(met.best.as_ref().map(|b| (b.mix.clone(), b.cost)), Some((vec![0], 40.0)));
        assert!(met.runner_up.is_none() && met.marginals[0].to_level.is_none());
        assert_eq!(met.continuous.status, ContinuousStatus::Solved);
        let missed = solve(&problem(1.0), Options::default());
        assert!(!missed.feasible);
        assert_eq!(missed.best.map(|b| b.mix), Some(vec![0]));
    }

    #[test]
    fn one_step_with_one_level_among_others_is_solved() {
        for seed in 0..20 {
            let mut p = random_problem(seed, 4, 4);
            p.steps[2].levels.truncate(1);
            let plan = solve(&p, Options::default());
            let top = crate::allocation::exhaustive::best_two(&p);
            assert_eq!(plan.feasible, !top.is_empty(), "seed {seed}");
            if plan.feasible {
                assert_eq!(plan.best.map(|b| b.mix), top.first().map(|t| t.0.clone()), "seed {seed}");
            }
        }
    }
}
