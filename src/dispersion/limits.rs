//! The rocket flown once at each characteristic's specification limits, where a request enters: a
//! design whose ideal rocket flies but whose rocket with one error at a limit does not is refused
//! with that limit as the field (`characteristics[i].usl`) and the flight model's reason, rather than
//! failing later inside a Monte Carlo job, or being blamed on the ideal rocket's elevation.
//!
//! Each characteristic is flown alone at each limit, its error being the limit less the nominal (the
//! made value less the nominal, as a run draws it, paper eq. (3)–(5)), with every other error and
//! the scenario's other dispersions at zero, at the laid elevation:
//! - a scalar kind at x = USL − nominal and x = LSL − nominal: 2 flights;
//! - a vector kind with magnitude δ = USL and δ = LSL at the roll angles φ = 0° and φ = 90°: 4 flights
//!   (δ = LSL < 0 at φ is |LSL| at φ + 180°, so limits ± the same are flown at 0°, 90°, 180° and
//!   270°, the harmonics an axisymmetric body has, as in [`super::linear`]).
//!
//! The flights run on rayon's pool, every one of them, and the first failure in the design's order
//! (USL before LSL, φ = 0° before 90°) is the one reported, so the same design gets the same answer.
//!
//! Cost, measured in release on a 2-core machine shared with other builds (load 8): the reference
//! rocket's 16 flights take 29–34 ms, the eight-characteristic example's 24 flights 41–50 ms (the
//! launcher is laid anyway, 6 ms for the reference at 13.7 km). A 1000-rocket evaluation flies
//! 1000 such flights, the linear surface's derivatives and check 32 more for the reference.
//!
//! What it does not promise: a run draws errors beyond the limits too (a step at low quality, Cp
//! 0.8335, makes 1.2 % of its parts outside them), and all the errors at once, so a rocket that
//! flies at each limit may still fail in a run; it catches the limits the rocket cannot fly at even
//! with that error alone, while [`crate::rocket::Kind::max_abs_limit`] bounds every limit from above
//! whatever the rocket.

use std::sync::Arc;

use rayon::prelude::*;

use super::error::EvaluationError;
pub use super::error::{Failure, LimitFailure, Side};
use super::pipeline::Prepared;
use super::request::{EvaluationRequest, MIN_SAMPLES};
use crate::flight::{FlightOptions, Scenario};
use crate::quality::{Quality, QualityMix};
use crate::rocket::{ErrorValue, Imperfections, Misalignment, Rocket};

/// One flight at a limit: characteristic `k` at `side`, at `phi_deg` for a vector kind.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Point {
    k: usize,
    side: Side,
    phi_deg: Option<f64>,
}

/// The flights of `rocket`'s limits, in the order a failure is reported in (see the module doc).
fn points(rocket: &Rocket) -> Vec<Point> {
    let mut out = Vec::new();
    for (k, c) in rocket.characteristics.iter().enumerate() {
        for side in [Side::Upper, Side::Lower] {
            if c.kind.is_vector() {
                out.extend([0.0, 90.0].map(|phi| Point { k, side, phi_deg: Some(phi) }));
            } else {
                out.push(Point { k, side, phi_deg: None });
            }
        }
    }
    out
}

/// The rocket of `pt`'s one error.
fn imperfections(rocket: &Rocket, pt: Point) -> Imperfections {
    let c = &rocket.characteristics[pt.k];
    let limit = match pt.side {
        Side::Upper => c.usl,
        Side::Lower => c.lsl,
    };
    let x_si = (limit - c.nominal()) * c.unit.to_si();
    let error = match pt.phi_deg {
        Some(phi) => ErrorValue::Vector(Misalignment { delta_rad: x_si, phi_rad: phi.to_radians() }),
        None => ErrorValue::Scalar(x_si),
    };
    Imperfections::none().with(pt.k, error)
}

impl Prepared {
    /// Flies the rocket at each characteristic's limits (see the module doc), at the laid elevation:
    /// the number of flights, or the first limit it cannot fly at
    /// ([`EvaluationError::AtLimit`]).
    pub fn fly_limits(&self) -> Result<usize, EvaluationError> {
        let rocket = self.rocket();
        let pts = points(rocket);
        let mc = self.monte_carlo();
        let outcomes: Vec<Option<Failure>> = pts
            .par_iter()
            .map(|&pt| match mc.fly_perturbed(&imperfections(rocket, pt), [0.0; 4]) {
                Err(e) => Some(Failure::Flight(e)),
                Ok((range_m, drift_m, _)) if !(range_m.is_finite() && drift_m.is_finite()) => Some(Failure::NonFinite { range_m, drift_m }),
                Ok(_) => None,
            })
            .collect();
        match pts.iter().zip(outcomes).find_map(|(pt, f)| f.map(|f| (pt, f))) {
            None => Ok(pts.len()),
            Some((pt, failure)) => {
                let c = &rocket.characteristics[pt.k];
                Err(EvaluationError::AtLimit(Box::new(LimitFailure {
                    characteristic: pt.k,
                    name: c.name.clone(),
                    side: pt.side,
                    limit: if pt.side == Side::Upper { c.usl } else { c.lsl },
                    unit: c.unit,
                    phi_deg: pt.phi_deg,
                    failure,
                })))
            }
        }
    }
}

/// Lays the launcher for the ideal `rocket` in `scenario` and flies it at its limits
/// ([`Prepared::fly_limits`]), for a caller with no [`Prepared`] run of its own (a Monte Carlo
/// surface, before its runs).
pub fn fly_limits(rocket: Arc<Rocket>, scenario: &Scenario, opts: &FlightOptions) -> Result<usize, EvaluationError> {
    let perfect = QualityMix::uniform(&rocket.characteristics, Quality::Perfect);
    let request = EvaluationRequest { scenario: scenario.clone(), mix: perfect, samples: MIN_SAMPLES, seed: 1 };
    Prepared::new(rocket, request, *opts)?.fly_limits()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rocket::Unit;

    #[test]
    fn vector_kinds_fly_four_points_and_scalars_two_in_the_reported_order() {
        let rocket = Rocket::reference();
        let pts = points(&rocket);
        assert_eq!(pts.len(), 4 * rocket.characteristics.len());
        assert_eq!(pts[0], Point { k: 0, side: Side::Upper, phi_deg: Some(0.0) });
        assert_eq!(pts[3], Point { k: 0, side: Side::Lower, phi_deg: Some(90.0) });
        // The nozzle's upper limit at φ = 90°: the thrust axis tilted by 0.1146° towards n(90°).
        let imp = imperfections(&rocket, Point { k: 3, side: Side::Upper, phi_deg: Some(90.0) });
        let m = imp.error(3).unwrap().vector();
        assert!((m.delta_rad - 0.1146f64.to_radians()).abs() < 1e-15 && (m.phi_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((0..3).all(|k| imp.error(k).is_none()), "the other errors are zero");
    }

    fn impulse(lsl: f64, usl: f64) -> crate::rocket::Characteristic {
        let mut c = crate::rocket::reference_design().characteristics[3].clone();
        (c.name, c.label, c.kind, c.unit) = ("impulse".into(), "total impulse".into(), crate::rocket::Kind::Impulse, Unit::Percent);
        (c.lsl, c.usl) = (lsl, usl);
        c
    }

    fn at_qe(qe_deg: f64) -> Scenario {
        Scenario { aim: crate::flight::Aim::QeDeg(qe_deg), ..Scenario::default() }
    }

    /// The bounds leave room: the reference rocket with every limit at its kind's bound (and an
    /// impulse at ±20 %) flies at each, low, middle and high. Its parts do not fit there (the
    /// grain would pass through the case: `rocket::fit`), so the fit check is left out: this is
    /// the flight's test.
    #[test]
    fn the_reference_rocket_flies_at_every_kinds_bound() {
        let mut d = crate::rocket::reference_design();
        for c in &mut d.characteristics {
            (c.lsl, c.usl) = (-c.kind.max_abs_limit(), c.kind.max_abs_limit());
        }
        d.characteristics.push(impulse(-20.0, 20.0));
        let rocket = Arc::new(Rocket::without_fit_check(d).unwrap());
        for qe in [5.0, 45.0, 70.0] {
            assert_eq!(fly_limits(rocket.clone(), &at_qe(qe), &FlightOptions::default()), Ok(18), "QE {qe}°");
        }
    }

    /// A limit within its bound that the rocket cannot fly at: a motor that lifts the rocket out of
    /// a tube laid at 32° (thrust 0.8 of its weight at ignition), and not with 15 % less impulse.
    #[test]
    fn a_limit_the_rocket_cannot_fly_at_names_the_limit_and_the_reason() {
        let mut d = crate::rocket::reference_design();
        d.motor.specific_impulse_m_s = 40.0;
        d.characteristics.push(impulse(-15.0, 15.0));
        let rocket = Arc::new(Rocket::new(d).unwrap());
        let e = fly_limits(rocket, &at_qe(32.0), &FlightOptions::default()).unwrap_err();
        let v = e.as_validation().unwrap();
        assert_eq!(v.field, "characteristics[4].lsl");
        assert!(v.rule.contains("\"impulse\"'s error at its lower limit (-15 percent)") && v.rule.contains("launch tube"), "{v}");
        assert_eq!(e.to_string(), v.to_string(), "its message names the field");
    }

    #[test]
    fn a_scalar_error_is_the_limit_less_the_nominal() {
        let mut d = crate::rocket::reference_design();
        d.characteristics.push(crate::rocket::Characteristic { nominal: Some(0.5), ..impulse(-1.0, 3.0) });
        let rocket = Rocket::new(d).unwrap();
        let pts = points(&rocket);
        assert_eq!(pts.len(), 4 * 4 + 2);
        let at = |side| imperfections(&rocket, Point { k: 4, side, phi_deg: None }).error(4).unwrap().scalar();
        assert!((at(Side::Upper) - 0.025).abs() < 1e-15 && (at(Side::Lower) + 0.015).abs() < 1e-15);
    }
}
