//! The continuous relaxation as a conic programme for clarabel: the geometric programme in
//! y = ln Cp (docs/design.md, "Allocation"), with exponential cones.
//!
//! With R ≥ Var_range and D ≥ Var_drift of each condition (ln R = z_r, ln D = z_d), every limit's
//! necessary conditions are half-planes in (z_r, z_d) ([`super::problem::Measure::cuts`]): the area
//! `f·√(R·D) ≤ A*` is exactly z_r + z_d ≤ 2 ln(A*/f). Each variance bound is a posynomial one,
//! Σ_k exp(ln c_k − Σ_j p_kj y_j − z_r) ≤ 1: one exponential cone per monomial,
//! (ln c_k − Σ p y − z_r, 1, t_k) ∈ K_exp, with Σ t_k ≤ 1. Two short posynomials per condition
//! instead of the (n+1)² terms of the expanded product (docs/stack.md). The cost of a free step is an epigraph:
//! c ≥ each line of its lower hull, or τ ≥ exp(k y) for a [`CostCurve`].

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use super::curve::{CostCurve, Piece};
use super::problem::{Cut, Problem, Term};

/// How a free step's cost is bounded from below.
#[derive(Debug, Clone)]
pub enum StepCost {
    Hull(Vec<Piece>),
    Curve(CostCurve),
}

/// One step in a relaxation.
#[derive(Debug, Clone)]
pub enum StepSpec {
    /// Chosen: its Cp and cost are constants.
    Fixed { cp: f64, cost: f64 },
    /// Cp anywhere in [cp_lo, cp_hi], cost bounded by the model.
    Free { cp_lo: f64, cp_hi: f64, cost: StepCost },
}

/// The relaxation's answer.
#[derive(Debug, Clone)]
pub enum Relaxation {
    /// A lower bound on the cost of every point in the box that meets the target, and the
    /// optimiser's Cp per step.
    Bound {
        cost: f64,
        cp: Vec<f64>,
    },
    Infeasible,
    /// The solver stopped short (iteration limit, numerical trouble): no bound from it.
    Failed(SolverStatus),
}

/// Relative slack taken off the solver's objective before it is used as a bound: the interior
/// point method stops at a relative gap of 1e-8, so its objective may exceed the true optimum by
/// about that much.
const BOUND_SLACK: f64 = 1e-7;

struct Builder {
    rows_i: Vec<usize>,
    cols_j: Vec<usize>,
    vals: Vec<f64>,
    b: Vec<f64>,
    n_vars: usize,
}

impl Builder {
    fn var(&mut self) -> usize {
        self.n_vars += 1;
        self.n_vars - 1
    }
    /// Appends the row `Σ coef·x ≤ rhs` (or, in a cone block, the slack `rhs − Σ coef·x`).
    fn row(&mut self, coefs: &[(usize, f64)], rhs: f64) {
        let r = self.b.len();
        for &(j, v) in coefs {
            self.rows_i.push(r);
            self.cols_j.push(j);
            self.vals.push(v);
        }
        self.b.push(rhs);
    }
}

/// Solves the relaxation of `problem` over the box `steps` (one spec per step).
pub fn relax(problem: &Problem, steps: &[StepSpec]) -> Relaxation {
    let mut bld = Builder { rows_i: vec![], cols_j: vec![], vals: vec![], b: vec![], n_vars: 0 };
    let mut fixed_cost = 0.0;
    // Variables: y per free step, then a cost variable per free step.
    let y: Vec<Option<usize>> = steps.iter().map(|s| matches!(s, StepSpec::Free { .. }).then(|| bld.var())).collect();
    let c: Vec<Option<usize>> = steps.iter().map(|s| matches!(s, StepSpec::Free { .. }).then(|| bld.var())).collect();
    let mut q = vec![0.0; bld.n_vars];
    let mut curve_cones: Vec<(usize, usize, f64)> = Vec::new(); // (y, τ, k)
    for (i, s) in steps.iter().enumerate() {
        match s {
            StepSpec::Fixed { cost, .. } => fixed_cost += cost,
            StepSpec::Free { cost: StepCost::Hull(_), .. } => q[c[i].unwrap_or(0)] = 1.0,
            StepSpec::Free { cost: StepCost::Curve(curve), .. } => {
                fixed_cost += curve.alpha;
                q[c[i].unwrap_or(0)] = curve.beta;
                curve_cones.push((y[i].unwrap_or(0), c[i].unwrap_or(0), curve.k));
            }
        }
    }
    let log_cp = |i: usize| match &steps[i] {
        StepSpec::Fixed { cp, .. } => Some(cp.ln()),
        StepSpec::Free { .. } => None,
    };
    // Each variance as (ln coefficient, free powers); fixed steps fold into the coefficient.
    let side = |terms: &[Term]| -> Vec<(f64, Vec<(usize, f64)>)> {
        let mut constant = 0.0;
        let mut out = Vec::new();
        for t in terms.iter().filter(|t| t.coef_m2 > 0.0) {
            let mut g = t.coef_m2.ln();
            let mut free = Vec::new();
            for &(j, p) in &t.powers {
                match log_cp(j) {
                    Some(ly) => g -= p * ly,
                    None => free.push((y[j].unwrap_or(0), p)),
                }
            }
            if free.is_empty() { constant += g.exp() } else { out.push((g, free)) }
        }
        if constant > 0.0 {
            out.push((constant.ln(), Vec::new()));
        }
        out
    };
    // Per condition the limits' cuts; a cut on a variance with no terms is dropped (that
    // variance is 0, and ln 0 = −∞ meets it). Each variance a cut needs gets z ≥ ln(variance) as
    // its epigraph: Σ_k t_k ≤ 1 over its monomials, one exponential cone each.
    let mut cuts: Vec<Vec<Cut>> = vec![Vec::new(); problem.conditions.len()];
    for l in &problem.limits {
        match l.measure.cuts(l.max) {
            Some(cs) => cuts[l.condition].extend(cs),
            None => return Relaxation::Infeasible,
        }
    }
    struct Epigraph {
        z: usize,
        monomials: Vec<(f64, Vec<(usize, f64)>)>,
        t: Vec<usize>,
    }
    let mut epigraphs: Vec<Epigraph> = Vec::new();
    let mut cut_rows: Vec<(Vec<(usize, f64)>, f64)> = Vec::new();
    for (condition, cuts) in problem.conditions.iter().zip(cuts) {
        let sides = [side(&condition.range_terms), side(&condition.drift_terms)];
        let kept: Vec<Cut> =
            cuts.into_iter().filter(|c| !((c.range > 0.0 && sides[0].is_empty()) || (c.drift > 0.0 && sides[1].is_empty()))).collect();
        let mut z = [None, None];
        for (k, monomials) in sides.into_iter().enumerate() {
            if kept.iter().any(|c| [c.range, c.drift][k] > 0.0) {
                let zk = bld.var();
                let t = monomials.iter().map(|_| bld.var()).collect();
                z[k] = Some(zk);
                epigraphs.push(Epigraph { z: zk, monomials, t });
            }
        }
        for c in kept {
            let coefs: Vec<(usize, f64)> =
                [(z[0], c.range), (z[1], c.drift)].into_iter().filter_map(|(v, a)| v.filter(|_| a != 0.0).map(|v| (v, a))).collect();
            cut_rows.push((coefs, c.rhs));
        }
    }
    q.resize(bld.n_vars, 0.0);

    // Linear rows (nonnegative cone): Σ coef·x ≤ rhs.
    for (i, s) in steps.iter().enumerate() {
        if let (StepSpec::Free { cp_lo, cp_hi, cost }, Some(yi), Some(ci)) = (s, y[i], c[i]) {
            bld.row(&[(yi, 1.0)], cp_hi.ln());
            bld.row(&[(yi, -1.0)], -cp_lo.ln());
            if let StepCost::Hull(pieces) = cost {
                for p in pieces {
                    bld.row(&[(yi, p.slope), (ci, -1.0)], -p.intercept);
                }
            }
        }
    }
    for e in &epigraphs {
        bld.row(&e.t.iter().map(|&t| (t, 1.0)).collect::<Vec<_>>(), 1.0);
    }
    for (coefs, rhs) in &cut_rows {
        bld.row(coefs, *rhs);
    }
    let n_linear = bld.b.len();
    // Exponential cones: slack (rhs − A x) = (x, y, z) with y·exp(x/y) ≤ z.
    let mut n_exp = 0;
    for e in &epigraphs {
        for ((g, free), &t) in e.monomials.iter().zip(&e.t) {
            let mut a: Vec<(usize, f64)> = free.clone();
            a.push((e.z, 1.0));
            bld.row(&a, *g);
            bld.row(&[], 1.0);
            bld.row(&[(t, -1.0)], 0.0);
            n_exp += 1;
        }
    }
    for &(yi, tau, k) in &curve_cones {
        bld.row(&[(yi, -k)], 0.0);
        bld.row(&[], 1.0);
        bld.row(&[(tau, -1.0)], 0.0);
        n_exp += 1;
    }
    let mut cones: Vec<SupportedConeT<f64>> = vec![SupportedConeT::NonnegativeConeT(n_linear)];
    cones.extend((0..n_exp).map(|_| SupportedConeT::ExponentialConeT()));

    if bld.n_vars == 0 {
        // Every step fixed and no area variables: the box is a single mix.
        return Relaxation::Bound { cost: fixed_cost, cp: cp_of(steps, &[]) };
    }
    let m = bld.b.len();
    let a = CscMatrix::new_from_triplets(m, bld.n_vars, bld.rows_i, bld.cols_j, bld.vals);
    let p = CscMatrix::zeros((bld.n_vars, bld.n_vars));
    let settings = DefaultSettings { verbose: false, ..DefaultSettings::default() };
    let Ok(mut solver) = DefaultSolver::new(&p, &q, &a, &bld.b, &cones, settings) else {
        return Relaxation::Failed(SolverStatus::NumericalError);
    };
    solver.solve();
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let obj = sol.obj_val.min(sol.obj_val_dual);
            let bound = fixed_cost + obj - BOUND_SLACK * (fixed_cost + obj).abs().max(1.0);
            Relaxation::Bound { cost: bound, cp: cp_of(steps, &sol.x) }
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Relaxation::Infeasible,
        other => Relaxation::Failed(other),
    }
}

/// Cp per step from the solver's y (the first variables, in free-step order).
fn cp_of(steps: &[StepSpec], x: &[f64]) -> Vec<f64> {
    let mut next = 0;
    steps
        .iter()
        .map(|s| match s {
            StepSpec::Fixed { cp, .. } => *cp,
            StepSpec::Free { cp_lo, cp_hi, .. } => {
                next += 1;
                x.get(next - 1).map_or(*cp_lo, |y| y.exp().clamp(*cp_lo, *cp_hi))
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::allocation::problem::{Choice, Level, Variances};

    /// Two steps with Var_r = a/Cp1² + b/Cp2², Var_d = same, cost = Cp1 + Cp2 (linear in Cp:
    /// a curve with α = 0, β = 1, k = 1). With a = b and symmetric bounds the optimum is
    /// Cp1 = Cp2 = Cp*, area = f·(2a/Cp*²) = A*, so Cp* = √(2 a f / A*), cost 2 Cp*.
    #[test]
    fn a_symmetric_gp_has_its_closed_form_optimum() {
        let a = 100.0;
        let level = |cp: f64| Level { name: String::new(), cp, cost: cp };
        let problem = Problem::single_area(
            vec![
                Choice { name: "a".into(), levels: vec![level(0.5), level(3.0)] },
                Choice { name: "b".into(), levels: vec![level(0.5), level(3.0)] },
            ],
            Variances {
                range_terms: vec![Term::inverse_square(0, a), Term::inverse_square(1, a)],
                drift_terms: vec![Term::inverse_square(0, a), Term::inverse_square(1, a)],
            },
            3.0,
            1.0,
            300.0,
        );
        let curve = CostCurve { alpha: 0.0, beta: 1.0, k: 1.0 };
        let spec = StepSpec::Free { cp_lo: 0.5, cp_hi: 3.0, cost: StepCost::Curve(curve) };
        let Relaxation::Bound { cost, cp } = relax(&problem, &[spec.clone(), spec.clone()]) else { panic!("not solved") };
        let cp_star = (2.0 * a * 3.0 / 300.0f64).sqrt();
        // The solver's tolerance is 1e-8 relative; the bound slack 1e-7.
        assert!((cost - 2.0 * cp_star).abs() < 1e-6, "{cost} vs {}", 2.0 * cp_star);
        assert!(cp.iter().all(|c| (c - cp_star).abs() < 1e-4), "{cp:?}");
        // The hull of the two levels is the same line in y only at the ends; it lies above the
        // curve in between (cost linear in Cp is convex in y), so its bound is higher.
        let hull = StepSpec::Free {
            cp_lo: 0.5,
            cp_hi: 3.0,
            cost: StepCost::Hull(super::super::curve::lower_hull(&problem.steps[0].levels.iter().collect::<Vec<_>>())),
        };
        let Relaxation::Bound { cost: hull_cost, .. } = relax(&problem, &[hull.clone(), hull]) else { panic!() };
        assert!(hull_cost > cost);
        // A target below the best area is infeasible.
        let tight = problem.scaled(0.5 * problem.ratio_at(&[3.0, 3.0]));
        assert!(matches!(relax(&tight, &[spec.clone(), spec]), Relaxation::Infeasible));
    }
}
