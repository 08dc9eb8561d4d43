//! What tolplan predicts at a point of a firing table: the ideal rocket (no manufacturing error)
//! flown from the launcher at the point's elevation in the calibration's scenario
//! ([`crate::paper::calibration::calibration_scenario`]), and read off as a firing table reads a
//! round: the range along the line of fire and the time from ignition at the impact, and the speed
//! at the end of the burn.
//!
//! The speed at burn-out is read from the flight's step ends: the flight ends an integration
//! segment at the burn's end ([`crate::flight::fly`]), so a step ends exactly there. It is not the
//! flight's maximum speed, which the thrust's tail-off puts a little before it (0.14 m/s faster at
//! 30° for the reference rocket).

use rayon::prelude::*;

use super::table::FiringPoint;
use crate::error::ValidationError;
use crate::flight::{Environment, FlightError, FlightOptions, TrajectoryPoint, fly};
use crate::rocket::{Imperfections, Rocket, RocketDesign};

/// The integration accuracy of a calibration's flights, as the reference calibration's: the
/// finite differences of the fit's Jacobian move a range by metres, which the solver's error at
/// this tolerance (under a millimetre) does not blur.
pub fn calibration_options() -> FlightOptions {
    FlightOptions { rtol: 1e-8, atol: 1e-7, ..FlightOptions::default() }
}

/// One point as flown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Predicted {
    pub range_m: f64,
    pub time_of_flight_s: f64,
    /// Only when asked for (it keeps the flight's step ends).
    pub burnout_speed_m_s: Option<f64>,
}

/// Flies the ideal `rocket` at `elevation_deg`; the burn-out speed only if `burnout`.
pub fn fly_point(
    rocket: &Rocket,
    env: &Environment,
    elevation_deg: f64,
    burnout: bool,
    opts: &FlightOptions,
) -> Result<Predicted, FlightError> {
    let opts = FlightOptions { record_history: burnout, history_interval_s: None, ..*opts };
    let f = fly(rocket, &Imperfections::none(), env, elevation_deg.to_radians(), &opts)?;
    Ok(Predicted {
        range_m: f.impact.range_m,
        time_of_flight_s: f.impact.time_s,
        burnout_speed_m_s: burnout.then(|| speed_at(&f.history, rocket.thrust.burn_time_s)),
    })
}

/// Flies every point of `points` (in parallel): the first failure by its point's index.
pub fn fly_points(
    rocket: &Rocket,
    env: &Environment,
    points: &[FiringPoint],
    opts: &FlightOptions,
) -> Result<Vec<Predicted>, (usize, FlightError)> {
    points
        .par_iter()
        .enumerate()
        .map(|(i, p)| fly_point(rocket, env, p.elevation_deg, p.burnout_speed_m_s.is_some(), opts).map_err(|e| (i, e)))
        .collect()
}

/// The speed at `t_s` from the rows of a flight's history: the row there, or the line between the
/// rows around it.
fn speed_at(history: &[TrajectoryPoint], t_s: f64) -> f64 {
    let i = history.partition_point(|p| p.time_s < t_s);
    match (i.checked_sub(1).map(|k| &history[k]), history.get(i)) {
        (_, Some(b)) if b.time_s == t_s => b.speed_m_s,
        (Some(a), Some(b)) => a.speed_m_s + (b.speed_m_s - a.speed_m_s) * (t_s - a.time_s) / (b.time_s - a.time_s),
        (Some(a), None) => a.speed_m_s,
        (None, Some(b)) => b.speed_m_s,
        (None, None) => f64::NAN,
    }
}

/// The firing table `design` flies at `elevations_deg`, with every column: how tolplan makes a
/// table to test a calibration on (and the example table, from the calibrated reference).
pub fn predict_table(design: &RocketDesign, elevations_deg: &[f64]) -> Result<Vec<FiringPoint>, ValidationError> {
    let rocket = Rocket::new(design.clone())?;
    let env = Environment::new(&crate::paper::calibration::calibration_scenario())?;
    let asked: Vec<FiringPoint> = elevations_deg
        .iter()
        .map(|&e| FiringPoint { elevation_deg: e, range_m: 1.0, time_of_flight_s: None, burnout_speed_m_s: Some(1.0) })
        .collect();
    let flown = fly_points(&rocket, &env, &asked, &calibration_options()).map_err(|(i, e)| {
        ValidationError::new(format!("elevations_deg[{i}]"), format!("the rocket cannot be flown at {}°: {e}", elevations_deg[i]))
    })?;
    Ok(asked
        .iter()
        .zip(flown)
        .map(|(a, f)| FiringPoint {
            elevation_deg: a.elevation_deg,
            range_m: f.range_m,
            time_of_flight_s: Some(f.time_of_flight_s),
            burnout_speed_m_s: f.burnout_speed_m_s,
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_burnout_speed_is_read_at_the_burns_end() {
        let rocket = Rocket::reference();
        let env = Environment::new(&crate::paper::calibration::calibration_scenario()).unwrap();
        let opts = calibration_options();
        let p = fly_point(&rocket, &env, 30.0, true, &opts).unwrap();
        let history = fly(
            &rocket,
            &Imperfections::none(),
            &env,
            30f64.to_radians(),
            &FlightOptions { record_history: true, history_interval_s: None, ..opts },
        )
        .unwrap()
        .history;
        // A step ends at the burn's end exactly.
        let at = history.iter().find(|r| r.time_s == rocket.thrust.burn_time_s).expect("a row at burn-out");
        assert_eq!(p.burnout_speed_m_s, Some(at.speed_m_s));
        // The thrust's tail-off puts the top speed a little before burn-out: faster, by under 1 %.
        let max = fly(&rocket, &Imperfections::none(), &env, 30f64.to_radians(), &opts).unwrap().max_speed_m_s;
        let v = p.burnout_speed_m_s.unwrap();
        assert!(max >= v && max - v < 0.01 * v, "max {max} m/s, at burn-out {v} m/s");
        // Without the burn-out speed, the same range and time.
        let q = fly_point(&rocket, &env, 30.0, false, &opts).unwrap();
        assert_eq!((q.range_m, q.time_of_flight_s, q.burnout_speed_m_s), (p.range_m, p.time_of_flight_s, None));
    }

    #[test]
    fn speeds_between_rows_are_interpolated() {
        let row = |t: f64, v: f64| TrajectoryPoint {
            time_s: t,
            range_m: 0.0,
            drift_m: 0.0,
            altitude_m: 0.0,
            u_m_s: v,
            v_m_s: 0.0,
            w_m_s: 0.0,
            speed_m_s: v,
            alpha_deg: 0.0,
            beta_deg: 0.0,
            p_rad_s: 0.0,
            q_rad_s: 0.0,
            r_rad_s: 0.0,
            mass_kg: 1.0,
            thrust_n: 0.0,
            mach: 0.0,
        };
        let h = [row(1.0, 100.0), row(2.0, 200.0)];
        assert_eq!(speed_at(&h, 1.25), 125.0);
        assert_eq!(speed_at(&h, 2.0), 200.0);
        assert_eq!(speed_at(&h, 3.0), 200.0);
    }
}
