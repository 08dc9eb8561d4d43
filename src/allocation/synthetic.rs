//! Synthetic allocation problems, for property tests and benchmarks: random levels, costs and
//! variance coefficients of the same shape as a rocket's (one Cp⁻² term per step, now and then a
//! constant and a pair term).

use rand::{Rng, RngExt, SeedableRng};

use super::problem::{Choice, Level, Problem, Term, Variances};

/// A random problem: `n` steps with 1..=`max_levels` levels of random Cp and cost, a variance
/// term per step (and sometimes a pair term and a constant), and a target between the best and
/// the worst area.
pub fn random_problem(seed: u64, n: usize, max_levels: usize) -> Problem {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    generate(&mut rng, n, |r| r.random_range(1..=max_levels))
}

/// A random problem of `n` steps with exactly `levels` levels each (the 12 × 5 benchmark).
pub fn fixed_size(seed: u64, n: usize, levels: usize) -> Problem {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    let p = generate(&mut rng, n, |_| levels);
    // A target in the middle of the range (geometric mean of the best and worst areas), where
    // neither the cheapest nor the dearest mix is the answer.
    let (lo, hi) = extreme_ratios(&p);
    p.scaled((lo * hi).sqrt())
}

/// The smallest and largest worst ratio any mix gives (all steps at their best / worst Cp).
pub fn extreme_ratios(p: &Problem) -> (f64, f64) {
    let best: Vec<f64> = p.steps.iter().map(|s| s.levels.iter().map(|l| l.cp).fold(0.0, f64::max)).collect();
    let worst: Vec<f64> = p.steps.iter().map(|s| s.levels.iter().map(|l| l.cp).fold(f64::INFINITY, f64::min)).collect();
    (p.ratio_at(&best), p.ratio_at(&worst))
}

fn generate<R: Rng>(rng: &mut R, n: usize, count: impl Fn(&mut R) -> usize) -> Problem {
    let steps: Vec<Choice> = (0..n)
        .map(|i| {
            let count = count(rng);
            Choice {
                name: format!("s{i}"),
                levels: (0..count)
                    .map(|l| {
                        let cp = rng.random_range(0.5..2.5);
                        // Mostly dearer with Cp, with noise so some levels are dominated.
                        let cost = (10.0 * cp * cp + rng.random_range(0.0..20.0)) * rng.random_range(0.5..2.0);
                        Level { name: format!("L{l}"), cp, cost }
                    })
                    .collect(),
            }
        })
        .collect();
    let mut range_terms: Vec<Term> = (0..n).map(|i| Term::inverse_square(i, rng.random_range(0.0..1000.0))).collect();
    let mut drift_terms: Vec<Term> = (0..n).map(|i| Term::inverse_square(i, rng.random_range(0.0..500.0))).collect();
    if rng.random_bool(0.5) {
        range_terms.push(Term::constant(rng.random_range(0.0..50.0)));
    }
    if n >= 2 && rng.random_bool(0.3) {
        drift_terms.push(Term { coef_m2: rng.random_range(0.0..100.0), powers: vec![(0, 1.0), (1, 1.0)] });
    }
    let p = Problem::single_area(steps, Variances { range_terms, drift_terms }, 3.85, 1.0, 1.0);
    let (lo, hi) = extreme_ratios(&p);
    // Now and then a target no mix meets.
    p.scaled(lo * rng.random_range(0.9..1.0) + (hi - lo) * rng.random_range(0.0..1.0))
}
