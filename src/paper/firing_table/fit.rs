//! The fit of a design's drag form factor and effective specific impulse to a firing table:
//! weighted least squares over every observation, by Levenberg–Marquardt with finite-difference
//! Jacobians, and the answer with each value's 95 % interval and each point's residual.
//!
//! **The residuals** are relative, (predicted − observed)/observed: a range of 15 km and a time of
//! 50 s are then errors of the same kind, a fraction, and may be summed (the weight of an
//! observation is 1/observed²). Each range, time of flight and burn-out speed a point gives is one
//! observation.
//!
//! **The iteration** works on the parameters relative to the design's (x = θ/θ₀, starting at 1):
//! each step solves (JᵀJ + λ·diag JᵀJ)·δ = −Jᵀr, J by forward differences of 1e-4 in x (a range
//! moves by metres, the flights' error at the calibration's tolerance by under a millimetre). A step
//! that lowers the sum of squares is taken and λ divided by 10; one that does not, that leaves the
//! sane range, or whose rocket cannot fly a point, is refused and λ multiplied by 10. It has
//! converged when the Gauss–Newton step (λ = 0) from the current point moves neither parameter by
//! more than 1e-7 of itself, or when no step lowers the sum any more and that step is under 1e-4
//! (what is left is the flights' own error). It gives up after 40 Jacobians or 6000 flights
//! ([`MAX_FLIGHTS`]); a 10-point table takes 4–5 Jacobians and 120–150 flights.
//!
//! argmin, a dependency already, has Gauss–Newton but no Levenberg–Marquardt, and its Gauss–Newton
//! needs one of argmin-math's linear-algebra backends (vec, nalgebra or ndarray); tolplan builds
//! argmin with its scalar one only, for Brent's methods ([`crate::math::solve1d`]). With two
//! parameters the whole method is a 2 × 2 solve on nalgebra, written here, where a refused step (a
//! rocket that cannot fly a point) is simply a step not taken.
//!
//! **The interval**: at the optimum, the covariance s²·(JᵀJ)⁻¹ with s² = Σr²/(n − p), the residual
//! variance on n − p degrees of freedom (n observations, p = 2), and Student's t(0.975, n − p) on
//! each standard error. With n = p the residuals are zero by construction and s² cannot be
//! estimated: the answer says so and gives no interval.

use nalgebra::{DMatrix, DVector, Matrix2, Vector2};
use serde::Serialize;

use super::observe::{Predicted, calibration_options, fly_points};
use super::table::{FiringTable, PARAMETER_COUNT, Quantity};
use crate::error::{Shown, ValidationError};
use crate::flight::{Environment, FlightOptions};
use crate::rocket::{Rocket, RocketDesign};

/// The fitted parameters, by their fields in a design.
pub const PARAMETERS: [&str; PARAMETER_COUNT] = ["aerodynamics.drag_form_factor", "motor.specific_impulse_m_s"];
/// The sane range of the drag form factor (Cx0 = i·cx_law): beyond it the drag law is the wrong one.
pub const FORM_FACTOR_RANGE: (f64, f64) = (0.2, 5.0);
/// The sane range of the specific impulse, as a fraction of the design's: a motor off by more is
/// not the motor of the design.
pub const IMPULSE_RANGE: (f64, f64) = (0.5, 1.5);
/// Most Jacobians (outer iterations) before the fit gives up.
pub const MAX_ITERATIONS: usize = 40;
/// The relative finite-difference step of the Jacobian.
const DIFFERENCE_STEP: f64 = 1e-4;
/// Converged when the Gauss–Newton step moves no parameter by more than this fraction of itself.
const STEP_TOLERANCE: f64 = 1e-7;
/// Or, when no step lowers the sum of squares any more (the flights' own error is then what is
/// left), by more than this.
const STALLED_TOLERANCE: f64 = 1e-4;
/// Most flights a fit may fly (some 5–10 s of CPU here), so that a table no values fit is refused
/// within a request's time: 120–150 flights fit a 10-point table, and a 100-point one needs 1500.
pub const MAX_FLIGHTS: usize = 6000;
/// Largest damping tried before the fit gives up.
const MAX_LAMBDA: f64 = 1e12;
/// A fitted value this close (relatively) to an end of its sane range was stopped there.
const AT_THE_EDGE: f64 = 1e-4;

/// What the fit says about the spin, which it does not fit.
pub const SPIN_NOT_FITTED: &str = "not fitted: a firing table of ranges, times and burn-out speeds carries no information on the spin (doubling the reference rocket's groove lead or its fin cant moves its ideal range by under 1 cm at 10–50°: the spin spreads the rounds, it does not lengthen them); the design's groove lead and fin cant are kept. The reference's groove lead is fitted to the paper's dispersion instead (tolplan calibrate --spin).";

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FittedParameter {
    /// Its field in a design.
    pub name: &'static str,
    /// The design's value, where the fit started.
    pub start: f64,
    pub value: f64,
    /// The standard error, none when it cannot be estimated (n = p).
    pub standard_error: Option<f64>,
    /// The 95 % interval [low, high], none when it cannot be estimated.
    pub interval_95: Option<[f64; 2]>,
    /// The range the fit must stay in.
    pub sane_range: [f64; 2],
}

/// One observation, observed and as the fitted design flies it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Residual {
    pub observed: f64,
    pub fitted: f64,
    /// observed − fitted, in the quantity's unit.
    pub difference: f64,
}

impl Residual {
    fn new(observed: f64, fitted: f64) -> Self {
        Self { observed, fitted, difference: observed - fitted }
    }
}

/// One point's residuals.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointResidual {
    /// Its place in the table (`row 4`, `points[2]`).
    pub row: String,
    pub elevation_deg: f64,
    pub range_m: Residual,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_of_flight_s: Option<Residual>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub burnout_speed_m_s: Option<Residual>,
}

/// Root-mean-square residuals: of the relative ones the fit minimised, and of each quantity in its
/// unit (none for a quantity the table does not give).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rms {
    pub relative: f64,
    pub range_m: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_of_flight_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub burnout_speed_m_s: Option<f64>,
}

/// The fit's answer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FiringTableFit {
    /// The drag form factor, then the specific impulse.
    pub parameters: Vec<FittedParameter>,
    /// The correlation of the two estimates, from (JᵀJ)⁻¹: near ±1, the table tells them apart
    /// poorly.
    pub correlation: f64,
    /// Why there are no intervals, when there are none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interval_note: Option<String>,
    /// n: every range, time and speed of the table.
    pub observations: usize,
    /// n − p.
    pub degrees_of_freedom: usize,
    pub points: Vec<PointResidual>,
    pub rms: Rms,
    /// Jacobians computed (outer iterations).
    pub iterations: usize,
    /// Flights flown, the Jacobians' included.
    pub flights: usize,
    /// Always true in an answer: a fit that does not converge is refused.
    pub converged: bool,
    /// The spin is not fitted, and why ([`SPIN_NOT_FITTED`]).
    pub spin: &'static str,
}

/// The fitted design's values, in [`PARAMETERS`]' order.
pub fn values(fit: &FiringTableFit) -> [f64; PARAMETER_COUNT] {
    [fit.parameters[0].value, fit.parameters[1].value]
}

/// `design` with the two parameters set to `theta`.
pub fn with_parameters(design: &RocketDesign, theta: [f64; PARAMETER_COUNT]) -> RocketDesign {
    let mut d = design.clone();
    *d.aerodynamics.drag_form_factor_mut() = theta[0];
    d.motor.specific_impulse_m_s = theta[1];
    d
}

/// The least-squares problem: the table, the design it starts from, where it flies.
struct Problem<'a> {
    design: &'a RocketDesign,
    table: &'a FiringTable,
    env: Environment,
    opts: FlightOptions,
    start: [f64; PARAMETER_COUNT],
    /// The sane range of x = θ/θ₀.
    bounds: [(f64, f64); PARAMETER_COUNT],
    flights: std::cell::Cell<usize>,
}

/// Why a point of the parameter space could not be evaluated.
enum Unflyable {
    Design(ValidationError),
    Point(usize, crate::flight::FlightError),
    /// The fit has flown [`MAX_FLIGHTS`] flights.
    Budget,
}

impl Problem<'_> {
    fn theta(&self, x: &Vector2<f64>) -> [f64; PARAMETER_COUNT] {
        [self.start[0] * x[0], self.start[1] * x[1]]
    }

    fn inside(&self, x: &Vector2<f64>) -> bool {
        (0..PARAMETER_COUNT).all(|k| x[k] >= self.bounds[k].0 && x[k] <= self.bounds[k].1)
    }

    fn predict(&self, x: &Vector2<f64>) -> Result<Vec<Predicted>, Unflyable> {
        if self.flights.get() + self.table.points().len() > MAX_FLIGHTS {
            return Err(Unflyable::Budget);
        }
        let rocket = Rocket::new(with_parameters(self.design, self.theta(x))).map_err(Unflyable::Design)?;
        self.flights.set(self.flights.get() + self.table.points().len());
        fly_points(&rocket, &self.env, self.table.points(), &self.opts).map_err(|(i, e)| Unflyable::Point(i, e))
    }

    /// The relative residuals, (predicted − observed)/observed, point by point, each point's range,
    /// then its time, then its speed.
    fn residuals(&self, predicted: &[Predicted]) -> DVector<f64> {
        let mut r = Vec::with_capacity(self.table.observations());
        for (p, f) in self.table.points().iter().zip(predicted) {
            for q in Quantity::ALL {
                if let (Some(o), Some(m)) = (p.observed(q), model(f, q)) {
                    r.push((m - o) / o);
                }
            }
        }
        DVector::from_vec(r)
    }

    fn residuals_at(&self, x: &Vector2<f64>) -> Result<DVector<f64>, Unflyable> {
        Ok(self.residuals(&self.predict(x)?))
    }

    /// The residuals at `x` and the flights they came from.
    fn evaluate(&self, x: &Vector2<f64>) -> Result<(DVector<f64>, Vec<Predicted>), Unflyable> {
        let flown = self.predict(x)?;
        Ok((self.residuals(&flown), flown))
    }

    /// J by forward differences (backward where the forward point cannot be flown).
    fn jacobian(&self, x: &Vector2<f64>, r: &DVector<f64>) -> Result<DMatrix<f64>, Unflyable> {
        let mut j = DMatrix::zeros(r.len(), PARAMETER_COUNT);
        for k in 0..PARAMETER_COUNT {
            let mut step = Vector2::zeros();
            step[k] = DIFFERENCE_STEP;
            let column = match self.residuals_at(&(x + step)) {
                Ok(rk) => (rk - r) / DIFFERENCE_STEP,
                Err(Unflyable::Budget) => return Err(Unflyable::Budget),
                Err(_) => (r - self.residuals_at(&(x - step))?) / DIFFERENCE_STEP,
            };
            j.set_column(k, &column);
        }
        Ok(j)
    }
}

fn model(f: &Predicted, q: Quantity) -> Option<f64> {
    match q {
        Quantity::Range => Some(f.range_m),
        Quantity::TimeOfFlight => Some(f.time_of_flight_s),
        Quantity::BurnoutSpeed => f.burnout_speed_m_s,
    }
}

/// JᵀJ and Jᵀr.
fn normal_equations(j: &DMatrix<f64>, r: &DVector<f64>) -> (Matrix2<f64>, Vector2<f64>) {
    let a = j.transpose() * j;
    let g = j.transpose() * r;
    (Matrix2::new(a[(0, 0)], a[(0, 1)], a[(1, 0)], a[(1, 1)]), Vector2::new(g[0], g[1]))
}

/// Fits `design`'s drag form factor and specific impulse to `table` (see the module's
/// documentation). Refused, with the field, when the design cannot fly a point at its own values,
/// when the table cannot tell the two apart, when the fit does not converge, or when it leaves the
/// sane range.
pub fn fit(design: &RocketDesign, table: &FiringTable) -> Result<FiringTableFit, ValidationError> {
    let env = Environment::new(&crate::paper::calibration::calibration_scenario())?;
    let start = [design.aerodynamics.drag_form_factor(), design.motor.specific_impulse_m_s];
    let bounds = [(FORM_FACTOR_RANGE.0 / start[0], FORM_FACTOR_RANGE.1 / start[0]), IMPULSE_RANGE];
    let problem = Problem { design, table, env, opts: calibration_options(), start, bounds, flights: Default::default() };
    let whole = table.whole();
    // A point that cannot be flown, at the design's own values or where the fit has gone.
    let unflyable = |e: Unflyable, x: &Vector2<f64>| {
        let theta = problem.theta(x);
        match e {
            Unflyable::Design(v) => v,
            Unflyable::Point(i, e) => ValidationError::new(
                table.field(i, "elevation_deg"),
                format!(
                    "the design cannot be flown at {}° with drag form factor {:.4} and specific impulse {:.1} m/s{}: {e}",
                    Shown(table.points()[i].elevation_deg),
                    theta[0],
                    theta[1],
                    if *x == Vector2::new(1.0, 1.0) { " (its own)" } else { " (where the fit had gone)" }
                ),
            ),
            Unflyable::Budget => not_converged(whole, &format!("within its {MAX_FLIGHTS} flights")),
        }
    };
    let mut x = Vector2::new(1.0, 1.0);
    if !problem.inside(&x) {
        return Err(ValidationError::new(
            PARAMETERS[0],
            format!(
                "the design's own drag form factor {} is outside the sane range {}–{}: a fit cannot start there",
                Shown(start[0]),
                FORM_FACTOR_RANGE.0,
                FORM_FACTOR_RANGE.1
            ),
        ));
    }
    let (mut r, mut flown) = problem.evaluate(&x).map_err(|e| unflyable(e, &x))?;
    within_reach(table, &flown)?;
    let mut cost = r.norm_squared();
    let (mut lambda, mut iterations, mut converged) = (1e-3, 0, false);
    let mut left: Option<(usize, f64)> = None;
    let mut j = problem.jacobian(&x, &r).map_err(|e| unflyable(e, &x))?;
    while iterations < MAX_ITERATIONS {
        iterations += 1;
        let (a, g) = normal_equations(&j, &r);
        separable(&a, whole)?;
        let gauss_newton = a.lu().solve(&-g).unwrap_or_else(Vector2::zeros);
        if gauss_newton.amax() <= STEP_TOLERANCE * x.amax() {
            converged = true;
            break;
        }
        let mut taken = false;
        while lambda <= MAX_LAMBDA {
            let damped = a + Matrix2::from_diagonal(&a.diagonal()) * lambda;
            let Some(step) = damped.lu().solve(&-g) else { break };
            let trial = x + step;
            if !problem.inside(&trial) {
                left = (0..PARAMETER_COUNT)
                    .find(|k| !(problem.bounds[*k].0..=problem.bounds[*k].1).contains(&trial[*k]))
                    .map(|k| (k, trial[k]));
                lambda *= 10.0;
                continue;
            }
            match problem.evaluate(&trial) {
                Ok((rt, ft)) if rt.norm_squared() < cost => {
                    cost = rt.norm_squared();
                    (x, r, flown) = (trial, rt, ft);
                    lambda = (lambda / 10.0).max(1e-12);
                    taken = true;
                    break;
                }
                Err(Unflyable::Budget) => return Err(unflyable(Unflyable::Budget, &x)),
                // Worse, or a rocket that cannot fly a point: a step not taken.
                _ => lambda *= 10.0,
            }
        }
        if !taken {
            // No step lowers the sum of squares: at the resolution of the flights, this is the
            // optimum if the Gauss–Newton step is tiny; otherwise the fit is stuck.
            converged = gauss_newton.amax() <= STALLED_TOLERANCE * x.amax();
            break;
        }
        j = problem.jacobian(&x, &r).map_err(|e| unflyable(e, &x))?;
    }
    let theta = problem.theta(&x);
    if let Some(k) = (0..PARAMETER_COUNT).find(|k| {
        let (lo, hi) = problem.bounds[*k];
        (x[*k] - lo).abs() <= AT_THE_EDGE * lo || (hi - x[*k]).abs() <= AT_THE_EDGE * hi
    }) {
        return Err(left_the_range(&problem, k, theta[k], true));
    }
    if !converged {
        if let Some((k, xk)) = left {
            return Err(left_the_range(&problem, k, problem.start[k] * xk, false));
        }
        return Err(not_converged(
            whole,
            &format!("in {iterations} iterations (rms relative residual {:.2e})", (cost / r.len() as f64).sqrt()),
        ));
    }
    Ok(answer(&problem, &x, &r, &flown, &j, iterations))
}

/// How far apart an observation and the design's own flight may be before the fit starts. Over the
/// sane range the reference's range at 10–50° moves from 0.26 to 4.9 times its own, its time of
/// flight from 0.48 to 2.0 times (the corners flown with `tolplan firing-table`), so a factor of 10
/// is another unit (kilometres, minutes) or another rocket, refused at once with its row rather than
/// after a fit that runs to the edge.
const MAX_START_RATIO: f64 = 10.0;

fn within_reach(table: &FiringTable, flown: &[Predicted]) -> Result<(), ValidationError> {
    for (i, (p, f)) in table.points().iter().zip(flown).enumerate() {
        for q in Quantity::ALL {
            let (Some(o), Some(m)) = (p.observed(q), model(f, q)) else { continue };
            if !(m / o <= MAX_START_RATIO && o / m <= MAX_START_RATIO) {
                return Err(ValidationError::new(
                    table.field(i, q.column()),
                    format!(
                        "{} {} where the design flies {:.1} {} at {}°: more than a factor of {MAX_START_RATIO} apart, which no drag or impulse in the sane range makes up; is it in other units, or of another rocket?",
                        Shown(o),
                        q.unit(),
                        m,
                        q.unit(),
                        Shown(p.elevation_deg)
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn not_converged(whole: &str, how: &str) -> ValidationError {
    ValidationError::new(
        whole,
        format!(
            "the fit did not converge {how}: the design cannot be made to fly this table by its drag and impulse alone; check the table's rows and units, and the design"
        ),
    )
}

/// The fit ran into the edge of parameter `k`'s sane range (`stopped`), or tried to leave it.
fn left_the_range(problem: &Problem, k: usize, value: f64, stopped: bool) -> ValidationError {
    let [lo, hi] = sane_range(problem, k);
    let how = if stopped { "ran to the end of" } else { "would take it beyond" };
    ValidationError::new(
        PARAMETERS[k],
        format!(
            "the fit {how} its sane range, to {value:.4} (the range is {}–{}, from the design's {}): the table and the design disagree by more than a calibration of drag and impulse should fix; check the table's units and rows, and the design",
            Shown(lo),
            Shown(hi),
            Shown(problem.start[k])
        ),
    )
}

fn sane_range(problem: &Problem, k: usize) -> [f64; 2] {
    [problem.start[k] * problem.bounds[k].0, problem.start[k] * problem.bounds[k].1]
}

/// Refuses a table whose observations move with the two parameters in proportion (JᵀJ singular).
fn separable(a: &Matrix2<f64>, whole: &str) -> Result<(), ValidationError> {
    let scale = a[(0, 0)] * a[(1, 1)];
    let correlation = if scale > 0.0 { a[(0, 1)] / scale.sqrt() } else { 1.0 };
    if scale > 0.0 && a.determinant() > 1e-12 * scale {
        Ok(())
    } else {
        Err(ValidationError::new(
            whole,
            format!(
                "cannot separate the drag from the impulse: its observations change with them in proportion (correlation {correlation:.9}); give ranges over a wider span of elevations, or times of flight"
            ),
        ))
    }
}

fn answer(
    problem: &Problem,
    x: &Vector2<f64>,
    r: &DVector<f64>,
    flown: &[Predicted],
    j: &DMatrix<f64>,
    iterations: usize,
) -> FiringTableFit {
    let (n, p) = (r.len(), PARAMETER_COUNT);
    let dof = n - p;
    let (a, _) = normal_equations(j, r);
    let inverse = a.try_inverse().unwrap_or_else(|| Matrix2::repeat(f64::NAN));
    let correlation = inverse[(0, 1)] / (inverse[(0, 0)] * inverse[(1, 1)]).sqrt();
    let theta = problem.theta(x);
    let (t, s2) = if dof > 0 {
        use statrs::distribution::{ContinuousCDF, StudentsT};
        let t = StudentsT::new(0.0, 1.0, dof as f64).map_or(f64::NAN, |d| d.inverse_cdf(0.975));
        (t, r.norm_squared() / dof as f64)
    } else {
        (f64::NAN, f64::NAN)
    };
    let parameters = (0..p)
        .map(|k| {
            let se = (dof > 0).then(|| problem.start[k] * (s2 * inverse[(k, k)]).sqrt());
            FittedParameter {
                name: PARAMETERS[k],
                start: problem.start[k],
                value: theta[k],
                standard_error: se,
                interval_95: se.map(|se| [theta[k] - t * se, theta[k] + t * se]),
                sane_range: sane_range(problem, k),
            }
        })
        .collect();
    let interval_note = (dof == 0).then(|| {
        format!(
            "{n} observations for {p} parameters: the fit passes through every one, so the residual variance, and with it the intervals, cannot be estimated; give more points"
        )
    });
    // The residuals in units, with the sums of their squares by quantity.
    let mut squares = [(0.0, 0usize); 3];
    let points = problem
        .table
        .points()
        .iter()
        .zip(flown)
        .enumerate()
        .map(|(i, (pt, f))| {
            let mut residual = |q: Quantity| {
                let res = Residual::new(pt.observed(q)?, model(f, q)?);
                let s = &mut squares[q as usize];
                (s.0, s.1) = (s.0 + res.difference.powi(2), s.1 + 1);
                Some(res)
            };
            PointResidual {
                row: problem.table.row(i),
                elevation_deg: pt.elevation_deg,
                range_m: residual(Quantity::Range).unwrap_or(Residual::new(pt.range_m, f.range_m)),
                time_of_flight_s: residual(Quantity::TimeOfFlight),
                burnout_speed_m_s: residual(Quantity::BurnoutSpeed),
            }
        })
        .collect();
    let rms = |k: usize| (squares[k].1 > 0).then(|| (squares[k].0 / squares[k].1 as f64).sqrt());
    FiringTableFit {
        parameters,
        correlation,
        interval_note,
        observations: n,
        degrees_of_freedom: dof,
        points,
        rms: Rms {
            relative: (r.norm_squared() / n as f64).sqrt(),
            range_m: rms(0).unwrap_or(f64::NAN),
            time_of_flight_s: rms(1),
            burnout_speed_m_s: rms(2),
        },
        iterations,
        flights: problem.flights.get(),
        converged: true,
        spin: SPIN_NOT_FITTED,
    }
}
