//! The one evaluation pipeline: validate the request, lay the launcher for the ideal rocket, fly
//! the imperfect ones (in any batches), and summarise their impacts. The CLI's [`super::evaluate`],
//! the service's job worker, the paper's DOE and the spin calibration all run it.

use std::ops::Range;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};

use super::error::EvaluationError;
use super::request::EvaluationRequest;
use super::runner::{ErrorDraw, ImpactSample, MonteCarlo, OtherDraws, run};
use super::stats::{Dispersion, dispersion};
use crate::flight::{Aim, AimError, Environment, FlightOptions, Impact, OTHER_DISPERSIONS, fly, qe_for_range};
use crate::quality::{CharacteristicReport, QualityMix, draw_key};
use crate::rocket::{Imperfections, Rocket};

/// The elevation that lays the launcher for the scenario's aim, rad.
pub fn lay(rocket: &Rocket, env: &Environment, aim: Aim, opts: &FlightOptions) -> Result<f64, AimError> {
    match aim {
        Aim::QeDeg(q) => Ok(q.to_radians()),
        Aim::RangeM(r) => qe_for_range(rocket, env, r, opts),
    }
}

/// Everything a Monte Carlo run needs, prepared once: the validated request, its environment, the
/// laid elevation and the ideal rocket's impact there. Cheap to clone and to send to another
/// thread, so that a worker can fly a long run in batches.
#[derive(Debug, Clone)]
pub struct Prepared {
    rocket: Arc<Rocket>,
    env: Environment,
    request: EvaluationRequest,
    qe_rad: f64,
    ideal: Impact,
    options: FlightOptions,
    errors: Vec<ErrorDraw>,
    other: OtherDraws,
    report: Vec<CharacteristicReport>,
}

/// The stored summary of an evaluation: what was run and the statistics of its impacts, without
/// the impacts themselves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvaluationResult {
    pub mix: QualityMix,
    pub samples: u64,
    pub seed: u64,
    pub qe_deg: f64,
    /// Where the ideal rocket lands at that elevation.
    pub ideal: Impact,
    pub dispersion: Dispersion,
    /// What the mix made of each characteristic: σ, Cp, Cpk, mean and parts out of specification.
    #[serde(default)]
    pub characteristics: Vec<CharacteristicReport>,
    /// The control-variate estimates beside the plain ones in `dispersion`, with each rocket's
    /// linear prediction as the control (`crate::dispersion::linear::LinearPredictor::control`);
    /// absent where the run had none (results stored before, or too few rockets).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controlled: Option<super::stats::control::ControlledDispersion>,
    /// The controlled estimates of the impact statistics the run was asked for (a requirement
    /// sheet's PE, CEP, disk and box: [`super::stats::impact`]); none where it was asked for none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub controlled_statistics: Vec<super::stats::impact::ControlledStatistic>,
}

impl Prepared {
    /// Validates `request`, lays the launcher (solving the elevation for a target range, or taking
    /// the given one) and flies the ideal rocket there.
    pub fn new(rocket: Arc<Rocket>, request: EvaluationRequest, options: FlightOptions) -> Result<Self, EvaluationError> {
        let (errors, report) = Self::draws(&rocket, &request)?;
        let d = &request.scenario.dispersions;
        let si = [1e-3, 1e-3, 1.0, std::f64::consts::PI / 180.0, 0.01];
        let sigmas = d.sigmas();
        let other = OtherDraws {
            draws: std::array::from_fn(|k| (draw_key(request.seed, OTHER_DISPERSIONS[k].0), sigmas[k] * si[k])),
            wind: request.scenario.wind,
        };
        let env = Environment::new(&request.scenario)?;
        let aim = request.scenario.aim;
        let qe_rad = lay(&rocket, &env, aim, &options)?;
        let ideal = fly(&rocket, &Imperfections::none(), &env, qe_rad, &options)
            .map_err(|e| match aim {
                // The elevation was the caller's.
                Aim::QeDeg(_) => EvaluationError::Flight(e),
                // The aiming chose it (and has just flown there).
                Aim::RangeM(_) => EvaluationError::Aim(AimError::Flight(e)),
            })?
            .impact;
        Ok(Self { rocket, env, request, qe_rad, ideal, options, errors, other, report })
    }

    /// What [`Self::new`] checks of `request` beyond its design and scenario, without a flight: the
    /// request's own rules, and its mix against the design's characteristics (each named once,
    /// each quality and centring possible). A request that passes this, on a design and scenario
    /// that [`Self::new`] and [`Self::fly_limits`] passed before, passes them too.
    pub fn check_mix(rocket: &Rocket, request: &EvaluationRequest) -> Result<(), EvaluationError> {
        Self::draws(rocket, request).map(|_| ())
    }

    fn draws(rocket: &Rocket, request: &EvaluationRequest) -> Result<(Vec<ErrorDraw>, Vec<CharacteristicReport>), EvaluationError> {
        request.validate()?;
        let errors = ErrorDraw::of(rocket, &request.mix, request.seed)?;
        let report = request.mix.report(&rocket.characteristics)?;
        Ok((errors, report))
    }

    /// The launcher's elevation, rad.
    pub fn qe_rad(&self) -> f64 {
        self.qe_rad
    }

    /// Where the ideal rocket lands at [`Self::qe_rad`].
    pub fn ideal(&self) -> Impact {
        self.ideal
    }

    pub fn request(&self) -> &EvaluationRequest {
        &self.request
    }

    /// The run's fixed inputs, for [`super::runner`].
    pub fn monte_carlo(&self) -> MonteCarlo<'_> {
        MonteCarlo {
            rocket: &self.rocket,
            env: &self.env,
            qe_rad: self.qe_rad,
            errors: &self.errors,
            other: &self.other,
            options: self.options,
        }
    }

    pub fn rocket(&self) -> &Rocket {
        &self.rocket
    }

    /// Flies samples `samples` of the run, in sample order (see [`super::runner::run`]): any batch
    /// `[a, b)` is that slice of the whole run `[0, request.samples)`.
    pub fn run(
        &self,
        samples: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
        cancel: &AtomicBool,
    ) -> Result<Vec<ImpactSample>, EvaluationError> {
        Ok(run(&self.monte_carlo(), samples, progress, cancel)?)
    }

    /// One flight with the given errors at the laid elevation (the paper's DOE).
    pub fn fly(&self, imperfections: &Imperfections) -> Result<Impact, EvaluationError> {
        Ok(fly(&self.rocket, imperfections, &self.env, self.qe_rad, &self.options).map_err(EvaluationError::Perturbed)?.impact)
    }

    /// The summary of the whole run from its impacts' ranges and drifts, m (e.g. read back from a
    /// store): there must be one per sample.
    pub fn result(&self, range_m: &[f64], drift_m: &[f64]) -> Result<EvaluationResult, EvaluationError> {
        let expected = self.request.samples;
        if range_m.len() as u64 != expected {
            return Err(EvaluationError::SampleCount { expected, got: range_m.len() });
        }
        self.prefix_result(range_m, drift_m)
    }

    /// The summary of the run's first `range_m.len()` rockets (at most its samples), as the run of
    /// that many would state it: for a run that stops early ([`super::sequential`]).
    pub fn prefix_result(&self, range_m: &[f64], drift_m: &[f64]) -> Result<EvaluationResult, EvaluationError> {
        let most = self.request.samples;
        if range_m.len() as u64 > most {
            return Err(EvaluationError::SampleCount { expected: most, got: range_m.len() });
        }
        Ok(EvaluationResult {
            mix: self.request.mix.clone(),
            samples: range_m.len() as u64,
            seed: self.request.seed,
            qe_deg: self.qe_rad.to_degrees(),
            ideal: self.ideal,
            dispersion: dispersion(range_m, drift_m)?,
            characteristics: self.report.clone(),
            controlled: None,
            controlled_statistics: Vec::new(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dispersion::evaluate;
    use crate::flight::{FlightError, Scenario};
    use crate::quality::Quality;
    use crate::rocket::reference_design;

    fn request(aim: Aim, samples: u64) -> EvaluationRequest {
        EvaluationRequest {
            scenario: Scenario { aim, ..Scenario::default() },
            mix: QualityMix::uniform(&crate::rocket::reference_design().characteristics, Quality::Standard),
            samples,
            seed: 5,
        }
    }

    #[test]
    fn a_prepared_run_can_be_shared_and_sent_to_workers() {
        fn shareable<T: Send + Sync + Clone + 'static>() {}
        shareable::<Prepared>();
    }

    #[test]
    fn batches_give_the_whole_run_and_its_summary() {
        let rocket = Arc::new(Rocket::reference());
        let req = request(Aim::RangeM(13_700.0), 16);
        let p = Prepared::new(rocket.clone(), req.clone(), FlightOptions::default()).unwrap();
        let never = AtomicBool::new(false);
        let whole = p.run(0..16, &|_| {}, &never).unwrap();
        let mut batches = p.run(0..5, &|_| {}, &never).unwrap();
        batches.extend(p.clone().run(5..16, &|_| {}, &never).unwrap());
        assert_eq!(batches, whole);
        let range: Vec<f64> = whole.iter().map(|s| s.range_m).collect();
        let drift: Vec<f64> = whole.iter().map(|s| s.drift_m).collect();
        let result = p.result(&range, &drift).unwrap();
        let direct = evaluate(&rocket, &req, &FlightOptions::default(), &|_| {}, &never).unwrap();
        assert_eq!(result, direct.result);
        assert!((result.ideal.range_m - 13_700.0).abs() < 0.01);
        assert_eq!(result.qe_deg, p.qe_rad().to_degrees());
        assert_eq!(
            p.result(&range[1..], &drift[1..]).unwrap_err(),
            EvaluationError::SampleCount { expected: 16, got: 15 },
            "a partial run has no summary"
        );
    }

    #[test]
    fn a_stored_result_reads_back_equal() {
        let rocket = Rocket::reference();
        let e = evaluate(&rocket, &request(Aim::QeDeg(20.0), 8), &FlightOptions::default(), &|_| {}, &AtomicBool::new(false)).unwrap();
        let text = serde_json::to_string(&e.result).unwrap();
        let back: EvaluationResult = serde_json::from_str(&text).unwrap();
        assert_eq!(back, e.result);
    }

    #[test]
    fn an_ideal_flight_failure_is_its_own_error() {
        // Too little impulse to lift the rocket out of a raised tube.
        let mut design = reference_design();
        design.motor.specific_impulse_m_s = 10.0;
        let rocket = Arc::new(Rocket::new(design).unwrap());
        let at_qe = Prepared::new(rocket.clone(), request(Aim::QeDeg(45.0), 8), FlightOptions::default()).unwrap_err();
        assert_eq!(at_qe, EvaluationError::Flight(FlightError::StuckInTube));
        assert_eq!(at_qe.as_validation().unwrap().field, "aim.qe_deg");
        // With a target range the failure is the aiming's, not the caller's.
        let at_range = Prepared::new(rocket, request(Aim::RangeM(13_700.0), 8), FlightOptions::default()).unwrap_err();
        assert!(matches!(at_range, EvaluationError::Aim(AimError::Flight(_))), "{at_range:?}");
        assert_eq!(at_range.as_validation(), None);
    }

    #[test]
    fn an_invalid_request_is_refused_before_any_flight() {
        let e = Prepared::new(Arc::new(Rocket::reference()), request(Aim::RangeM(13_700.0), 2), FlightOptions::default()).unwrap_err();
        assert_eq!(e.as_validation().unwrap().field, "samples");
    }
}
