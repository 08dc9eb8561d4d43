//! Issue 26, item 3: the branch and bound against enumeration on random problems with 2–3
//! conditions and mixed requirement kinds (areas, σ and probable errors, CEP, disk and box
//! probabilities with a bias), and the dual plan (best precision within a budget) against the
//! enumeration's best. The kinds other than areas and σ are relaxed by necessary cuts only
//! (src/allocation/problem.rs), so this is the test that the proof is still a proof.

use proptest::prelude::*;
use tolplan::allocation::budget::best_within;
use tolplan::allocation::exhaustive::{best_two, for_each_mix};
use tolplan::allocation::search::{Options, branch_and_bound};
use tolplan::allocation::{Choice, Level, Limit, Measure, Problem, Term, Variances};

/// One random measure (kind 0–6) with its shape parameters.
fn measure(kind: u8, shape: f64, spread: f64) -> Measure {
    match kind {
        0 => Measure::Area { factor: 3.9 },
        1 => Measure::RangeSd { factor: 0.6745 * spread },
        2 => Measure::DriftSd { factor: spread },
        3 => Measure::Cep { spread },
        4 => Measure::CircleMiss { radius_m: 20.0 + 60.0 * shape, spread },
        _ => Measure::BoxMiss { half_m: [30.0 + 80.0 * shape, 15.0 + 40.0 * shape], bias_m: [10.0 * shape, -4.0 * shape], spread },
    }
}

fn problem() -> impl Strategy<Value = Problem> {
    (1usize..=4, 2usize..=3)
        .prop_flat_map(|(n, conditions)| {
            (
                prop::collection::vec(prop::collection::vec((0.4f64..2.5, 0.0f64..500.0), 1..=4), n),
                // Per condition: a range and a drift coefficient per step, and a constant.
                prop::collection::vec((prop::collection::vec((0.0f64..2000.0, 0.0f64..800.0), n), 0.0f64..60.0), conditions),
                // 1–4 limits: condition, kind, shape, spread, where between the best and worst mix.
                prop::collection::vec((0usize..3, 0u8..6, 0.0f64..1.0, 0.9f64..1.2, 0.0f64..1.1), 1..=4),
            )
        })
        .prop_map(|(steps, conditions, limits)| {
            let steps: Vec<Choice> = steps
                .into_iter()
                .enumerate()
                .map(|(i, ls)| Choice {
                    name: format!("s{i}"),
                    levels: ls.into_iter().enumerate().map(|(l, (cp, cost))| Level { name: format!("L{l}"), cp, cost }).collect(),
                })
                .collect();
            let conditions: Vec<Variances> = conditions
                .into_iter()
                .map(|(coefs, base)| Variances {
                    range_terms: coefs
                        .iter()
                        .enumerate()
                        .map(|(i, c)| Term::inverse_square(i, c.0))
                        .chain([Term::constant(base)])
                        .collect(),
                    drift_terms: coefs
                        .iter()
                        .enumerate()
                        .map(|(i, c)| Term::inverse_square(i, c.1))
                        .chain([Term::constant(0.3 * base)])
                        .collect(),
                })
                .collect();
            let n_conditions = conditions.len();
            let mut p = Problem { steps, conditions, limits: Vec::new() };
            let best: Vec<f64> = p.steps.iter().map(|s| s.levels.iter().map(|l| l.cp).fold(0.0, f64::max)).collect();
            let worst: Vec<f64> = p.steps.iter().map(|s| s.levels.iter().map(|l| l.cp).fold(f64::INFINITY, f64::min)).collect();
            for (c, kind, shape, spread, where_) in limits {
                let condition = c % n_conditions;
                let measure = measure(kind, shape, spread);
                let (r0, d0) = p.conditions[condition].at(&best);
                let (r1, d1) = p.conditions[condition].at(&worst);
                let (lo, hi) = (measure.value(r0, d0), measure.value(r1, d1));
                // From just below the best (no mix meets it) to above the worst (every mix does).
                let mut max = lo * 0.97 + (hi - lo) * where_;
                if matches!(measure, Measure::CircleMiss { .. } | Measure::BoxMiss { .. }) {
                    max = max.clamp(1e-6, 0.999);
                }
                if max > 0.0 {
                    p.limits.push(Limit { condition, measure, max });
                }
            }
            p
        })
}

proptest! {
    // A fixed seed: the same 200 cases on every run.
    #![proptest_config(ProptestConfig {
        cases: 200,
        rng_seed: proptest::test_runner::RngSeed::Fixed(20261226),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn mixed_requirements_across_conditions_agree_with_enumeration(p in problem()) {
        let out = branch_and_bound(&p, Options::default());
        let top = best_two(&p);
        prop_assert!(out.certificate.proved_optimal);
        match (&out.best, top.first()) {
            (None, None) => {}
            (Some(f), Some((mix, cost))) => {
                prop_assert!((f.cost - cost).abs() <= 1e-9 * cost.abs().max(1.0), "cost {} vs {}", f.cost, cost);
                let tied = top.get(1).is_some_and(|s| (s.1 - cost).abs() <= 1e-9 * cost.abs().max(1.0));
                prop_assert!(tied || &f.mix == mix, "mix {:?} vs {:?}", f.mix, mix);
                prop_assert!(Problem::meets_ratio(p.ratio(&f.mix)));
                prop_assert!(out.certificate.lower_bound <= f.cost * (1.0 + 1e-12));
                prop_assert_eq!(out.runner_up.is_some(), top.len() > 1);
                if let (Some(r), Some(s)) = (&out.runner_up, top.get(1)) {
                    prop_assert!((r.cost - s.1).abs() <= 1e-9 * s.1.abs().max(1.0));
                }
            }
            (f, b) => prop_assert!(false, "branch and bound {:?}, enumeration {:?}", f, b),
        }
    }

    #[test]
    fn the_best_precision_within_a_budget_is_the_enumerations(p in problem(), q in 0.0f64..1.0) {
        let mut costs = Vec::new();
        for_each_mix(&p, |m| costs.push(p.cost(m)));
        costs.sort_by(f64::total_cmp);
        let budget = costs[((costs.len() - 1) as f64 * q) as usize];
        let out = best_within(&p, budget, Options::default());
        let mut want: Option<f64> = None;
        for_each_mix(&p, |m| if p.cost(m) <= budget { want = Some(want.map_or(p.ratio(m), |w: f64| w.min(p.ratio(m)))) });
        prop_assert!(out.proved_optimal);
        let got = out.best.as_ref().map(|f| f.ratio);
        prop_assert!(got.is_some() && want.is_some());
        let (got, want) = (got.unwrap(), want.unwrap());
        prop_assert!((got - want).abs() <= 1e-12 * want.max(1e-300), "ratio {} vs {}", got, want);
        prop_assert!(out.best.unwrap().cost <= budget);
    }
}
