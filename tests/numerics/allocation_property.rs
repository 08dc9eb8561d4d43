//! The allocation against its oracle: for random cost tables and targets, the branch and bound
//! picks the mix exhaustive enumeration picks, never costs less than the continuous bound, and
//! always meets the target by the surface's prediction.

use proptest::prelude::*;
use tolplan::allocation::plan::{continuous, solve};
use tolplan::allocation::search::{Options, branch_and_bound};
use tolplan::allocation::synthetic::{extreme_ratios, fixed_size};
use tolplan::allocation::{Choice, Level, Problem, Term, Variances, exhaustive};

fn level() -> impl Strategy<Value = (f64, f64)> {
    (0.4f64..2.5, 0.0f64..500.0)
}

fn problem() -> impl Strategy<Value = Problem> {
    (1usize..=5)
        .prop_flat_map(|n| {
            (
                prop::collection::vec(prop::collection::vec(level(), 1..=4), n),
                prop::collection::vec(0.0f64..2000.0, n),
                prop::collection::vec(0.0f64..1000.0, n),
                0.0f64..100.0,
                0.0f64..1.2,
            )
        })
        .prop_map(|(steps, a, b, base, where_)| {
            let steps: Vec<Choice> = steps
                .into_iter()
                .enumerate()
                .map(|(i, ls)| Choice {
                    name: format!("s{i}"),
                    levels: ls.into_iter().enumerate().map(|(l, (cp, cost))| Level { name: format!("L{l}"), cp, cost }).collect(),
                })
                .collect();
            let mut range_terms: Vec<Term> = a.iter().enumerate().map(|(i, &c)| Term::inverse_square(i, c)).collect();
            range_terms.push(Term::constant(base));
            let drift_terms = b.iter().enumerate().map(|(i, &c)| Term::inverse_square(i, c)).collect();
            let p = Problem::single_area(steps, Variances { range_terms, drift_terms }, 3.855, 1.0, 1.0);
            // Targets from a little below the smallest area (infeasible) to above the largest.
            let (lo, hi) = extreme_ratios(&p);
            p.scaled(lo * 0.95 + (hi - lo) * where_)
        })
}

proptest! {
    // A fixed seed: the same 256 cases on every run (and no regression files written).
    #![proptest_config(ProptestConfig {
        cases: 256,
        rng_seed: proptest::test_runner::RngSeed::Fixed(20261213),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn branch_and_bound_agrees_with_enumeration(p in problem()) {
        let out = branch_and_bound(&p, Options::default());
        let top = exhaustive::best_two(&p);
        let (best, second) = (top.first(), top.get(1));
        prop_assert!(out.certificate.proved_optimal);
        match (&out.best, &best) {
            (None, None) => {}
            (Some(f), Some((mix, cost))) => {
                prop_assert!((f.cost - cost).abs() <= 1e-9 * cost.abs().max(1.0), "cost {} vs {}", f.cost, cost);
                // The same mix, unless the optimum is tied in cost.
                let tied = second.as_ref().is_some_and(|s| (s.1 - cost).abs() <= 1e-9 * cost.abs().max(1.0));
                prop_assert!(tied || &f.mix == mix, "mix {:?} vs {:?}", f.mix, mix);
                prop_assert!(Problem::meets_ratio(p.ratio(&f.mix)));
                prop_assert!((f.ratio - p.ratio(&f.mix)).abs() <= 1e-12 * f.ratio);
                if let Some(c) = continuous(&p).cost {
                    prop_assert!(f.cost >= c - 1e-9 * c.abs().max(1.0), "cost {} below the continuous bound {}", f.cost, c);
                }
                prop_assert!(out.certificate.lower_bound <= f.cost);
                // The runner-up is the enumeration's too.
                prop_assert_eq!(out.runner_up.is_some(), second.is_some());
                if let (Some(r), Some(s)) = (&out.runner_up, &second) {
                    prop_assert!((r.cost - s.1).abs() <= 1e-9 * s.1.abs().max(1.0));
                }
            }
            (f, b) => prop_assert!(false, "branch and bound {:?}, enumeration {:?}", f, b),
        }
    }

    #[test]
    fn a_plan_for_an_unreachable_target_says_so(p in problem()) {
        let plan = solve(&p, Options::default());
        let (lo, _) = extreme_ratios(&p);
        prop_assert_eq!(plan.feasible, Problem::meets_ratio(lo));
        prop_assert!((plan.smallest_ratio - lo).abs() <= 1e-12 * lo.max(1.0));
    }
}

/// A larger space than the property test's, still small enough to enumerate (5⁸ = 390 625 mixes).
#[test]
fn eight_steps_of_five_levels_match_enumeration() {
    for seed in 0..3 {
        let p = fixed_size(seed, 8, 5);
        let out = branch_and_bound(&p, Options::default());
        let top = exhaustive::best_two(&p);
        let (f, (mix, _)) = (out.best.unwrap(), &top[0]);
        assert_eq!(&f.mix, mix, "seed {seed}");
        assert!(out.certificate.proved_optimal);
    }
}

/// The benchmark's 12 × 5 problem is solved to proven optimality.
#[test]
fn twelve_steps_of_five_levels_are_proved_optimal() {
    let p = fixed_size(1, 12, 5);
    let out = branch_and_bound(&p, Options::default());
    assert!(out.certificate.proved_optimal && out.certificate.gap == 0.0);
    let f = out.best.unwrap();
    assert!(Problem::meets_ratio(f.ratio));
    let c = continuous(&p).cost.unwrap();
    assert!(f.cost >= c);
}
