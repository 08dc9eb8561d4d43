//! Nonnegative least squares, for the surface's pair terms (their coefficients must stay ≥ 0 so
//! that the variances remain posynomials in Cp).

/// min ‖A x − b‖² over x ≥ 0, as a quadratic programme for clarabel (columns scaled to unit norm
/// for conditioning). A column of zeros gets 0; a failed solve gives all zeros (the additive model).
pub(super) fn nonnegative_least_squares(a: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
    let n = a.first().map_or(0, Vec::len);
    let norm: Vec<f64> = (0..n).map(|j| a.iter().map(|r| r[j] * r[j]).sum::<f64>().sqrt()).collect();
    let col = |r: &[f64], j: usize| if norm[j] > 0.0 { r[j] / norm[j] } else { 0.0 };
    let (mut pi, mut pj, mut pv) = (vec![], vec![], vec![]);
    for i in 0..n {
        for j in i..n {
            pi.push(i);
            pj.push(j);
            pv.push(a.iter().map(|r| col(r, i) * col(r, j)).sum::<f64>());
        }
    }
    let p = CscMatrix::new_from_triplets(n, n, pi, pj, pv);
    let q: Vec<f64> = (0..n).map(|j| -a.iter().zip(b).map(|(r, bi)| col(r, j) * bi).sum::<f64>()).collect();
    let con = CscMatrix::new_from_triplets(n, n, (0..n).collect(), (0..n).collect(), vec![-1.0; n]);
    let settings = DefaultSettings { verbose: false, ..DefaultSettings::default() };
    let Ok(mut solver) = DefaultSolver::new(&p, &q, &con, &vec![0.0; n], &[SupportedConeT::NonnegativeConeT(n)], settings) else {
        return vec![0.0; n];
    };
    solver.solve();
    if !matches!(solver.solution.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return vec![0.0; n];
    }
    solver.solution.x.iter().zip(&norm).map(|(x, nj)| if *nj > 0.0 { x.max(0.0) / nj } else { 0.0 }).collect()
}
