//! One-dimensional root finding and maximisation (Brent's methods from argmin), for fallible
//! functions such as "range at this elevation".

use std::cell::RefCell;

use argmin::core::{CostFunction, Error, Executor, IterState, Solver, State, TerminationReason, TerminationStatus};
use argmin::solver::brent::{BrentOpt, BrentRoot};

/// Why a 1-D solve found nothing.
#[derive(Debug, Clone, PartialEq)]
pub enum Solve1dError<E> {
    /// The function itself failed at some argument.
    Function(E),
    /// No sign change in the bracket, or no convergence in the iteration limit.
    NoSolution,
}

struct Wrapped<'a, F, E> {
    f: F,
    error: &'a RefCell<Option<E>>,
    negate: bool,
}

impl<F: Fn(f64) -> Result<f64, E>, E> CostFunction for Wrapped<'_, F, E> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, x: &f64) -> Result<f64, Error> {
        match (self.f)(*x) {
            Ok(v) => Ok(if self.negate { -v } else { v }),
            Err(e) => {
                self.error.borrow_mut().get_or_insert(e);
                Err(Error::msg("function evaluation failed"))
            }
        }
    }
}

type Brent = IterState<f64, (), (), (), (), f64>;

/// Runs a Brent solver on `f` (negated when maximising) and returns its converged final state, or
/// the first error `f` returned.
fn run<E, F: Fn(f64) -> Result<f64, E>>(
    f: F,
    negate: bool,
    solver: impl for<'a> Solver<Wrapped<'a, F, E>, Brent>,
) -> Result<Brent, Solve1dError<E>> {
    let error = RefCell::new(None);
    let result = Executor::new(Wrapped { f, error: &error, negate }, solver).configure(|s| s.max_iters(200)).run();
    if let Some(e) = error.borrow_mut().take() {
        return Err(Solve1dError::Function(e));
    }
    let state = result.map_err(|_| Solve1dError::NoSolution)?.state().clone();
    match state.get_termination_status() {
        TerminationStatus::Terminated(TerminationReason::SolverConverged) => Ok(state),
        _ => Err(Solve1dError::NoSolution),
    }
}

/// The root of `f` in `[lo, hi]`, where f(lo) and f(hi) differ in sign, to `tol` in x.
pub fn root<E>(f: impl Fn(f64) -> Result<f64, E>, lo: f64, hi: f64, tol: f64) -> Result<f64, Solve1dError<E>> {
    run(f, false, BrentRoot::new(lo, hi, tol))?.param.ok_or(Solve1dError::NoSolution)
}

/// The maximum of a unimodal `f` on `[lo, hi]`: `(x, f(x))`, x to about `tol`.
pub fn maximize<E>(f: impl Fn(f64) -> Result<f64, E>, lo: f64, hi: f64, tol: f64) -> Result<(f64, f64), Solve1dError<E>> {
    let state = run(f, true, BrentOpt::new(lo, hi).set_tolerance(1e-10, tol))?;
    Ok((state.best_param.ok_or(Solve1dError::NoSolution)?, -state.best_cost))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_cubic_root() {
        let r = root(|x| Ok::<_, ()>(x * x * x - 2.0), 0.0, 2.0, 1e-12).unwrap();
        assert!((r - 2f64.cbrt()).abs() < 1e-11);
    }

    #[test]
    fn refuses_bracket_without_sign_change() {
        assert_eq!(root(|x| Ok::<_, ()>(x * x + 1.0), -1.0, 1.0, 1e-9), Err(Solve1dError::NoSolution));
    }

    #[test]
    fn passes_function_errors_through() {
        assert_eq!(root(|x| if x > 0.5 { Err("boom") } else { Ok(x - 0.7) }, 0.0, 1.0, 1e-9), Err(Solve1dError::Function("boom")));
    }

    #[test]
    fn maximizes_a_parabola() {
        let (x, fx) = maximize(|x| Ok::<_, ()>(3.0 - (x - 0.8) * (x - 0.8)), 0.0, 2.0, 1e-9).unwrap();
        assert!((x - 0.8).abs() < 1e-7 && (fx - 3.0).abs() < 1e-12);
    }
}
