//! The Monte Carlo runner: fly the imperfect rockets of samples `[start, end)` of a run on rayon,
//! with progress and cancellation. A run is a pure function of (rocket, scenario, elevation, error
//! models, seed, sample range, flight options): each sample draws from its own random streams, one
//! per characteristic and other dispersion ([`crate::quality::draws`]), and results are returned in
//! sample order, so the output is the same at any thread count and a batch equals its slice of the
//! whole run.

use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use rayon::prelude::*;
use serde::Serialize;

use crate::flight::{Environment, FlightError, FlightOptions, Wind, fly};
use crate::quality::{DrawKey, StandardDraws, draws};
use crate::rocket::{ErrorValue, Imperfections, Misalignment, Rocket};

/// How one characteristic's error is drawn in a run, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorDraw {
    pub key: DrawKey,
    pub sigma_si: f64,
    pub mean_si: f64,
    /// A magnitude at a uniform roll angle (else a signed scalar).
    pub vector: bool,
}

impl ErrorDraw {
    /// How each characteristic of `rocket` is drawn at the qualities of `mix` in run `seed`.
    pub fn of(rocket: &Rocket, mix: &crate::quality::QualityMix, seed: u64) -> Result<Vec<ErrorDraw>, crate::error::ValidationError> {
        let list = &rocket.characteristics;
        Ok(list
            .iter()
            .zip(mix.error_models(list)?)
            .map(|(c, m)| ErrorDraw {
                key: crate::quality::draw_key(seed, &c.name),
                sigma_si: m.sigma_si,
                mean_si: m.error_mean_si,
                vector: c.kind.is_vector(),
            })
            .collect())
    }

    /// Sample `i`'s error: δ = μ + σ·z at φ = 2π·u (eq. (4)–(5)), or x = μ + σ·z. A perfect
    /// characteristic draws nothing and is no error.
    pub fn value(&self, sample: u64) -> ErrorValue {
        if self.is_perfect() {
            return if self.vector { ErrorValue::Vector(Misalignment::default()) } else { ErrorValue::Scalar(0.0) };
        }
        self.value_of(draws(&self.key, sample))
    }

    /// Whether the characteristic has no error at this mix (σ and μ zero): it uses no random number.
    pub fn is_perfect(&self) -> bool {
        self.sigma_si == 0.0 && self.mean_si == 0.0
    }

    /// The error that standard draws `d` give, as [`Self::value`] makes it of a sample's own
    /// stream: so a sampling other than the run's streams (the quasi-Monte Carlo experiment of
    /// tests/numerics/qmc.rs) turns its numbers into errors by the same formula.
    pub fn value_of(&self, d: StandardDraws) -> ErrorValue {
        let x = self.mean_si + self.sigma_si * d.z;
        if self.vector {
            ErrorValue::Vector(Misalignment { delta_rad: x, phi_rad: std::f64::consts::TAU * d.u })
        } else {
            ErrorValue::Scalar(x)
        }
    }
}

/// The scenario's other dispersions as a run draws them (σ in SI: rad, m/s, rad, fraction; a zero σ
/// draws nothing), with the scenario's wind they spread about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OtherDraws {
    /// (key, σ) of elevation, azimuth, wind speed, wind direction and impulse, in that order.
    pub draws: [(DrawKey, f64); 5],
    pub wind: Wind,
}

impl OtherDraws {
    /// No other dispersion, about the scenario's `wind`.
    pub fn none(wind: Wind) -> Self {
        Self { draws: [([0; 32], 0.0); 5], wind }
    }

    /// Sample `sample`'s draw of the `k`-th other dispersion, in SI.
    pub fn z(&self, k: usize, sample: u64) -> f64 {
        let (key, sigma) = &self.draws[k];
        if *sigma == 0.0 { 0.0 } else { sigma * draws(key, sample).z }
    }
}

/// One Monte Carlo run's fixed inputs.
#[derive(Debug, Clone, Copy)]
pub struct MonteCarlo<'a> {
    pub rocket: &'a Rocket,
    pub env: &'a Environment,
    /// Launcher elevation, rad (laid for the ideal rocket).
    pub qe_rad: f64,
    /// One per characteristic of the rocket, in its order.
    pub errors: &'a [ErrorDraw],
    pub other: &'a OtherDraws,
    pub options: FlightOptions,
}

/// One sample's rocket and impact.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImpactSample {
    pub sample: u64,
    pub range_m: f64,
    pub drift_m: f64,
    pub time_s: f64,
    #[serde(skip)]
    pub imperfections: Imperfections,
}

#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum McError {
    #[error("sample {sample}: {error}")]
    Flight { sample: u64, error: FlightError },
    #[error("the run was cancelled")]
    Cancelled,
}

/// The manufacturing errors of sample `i` (no other dispersion).
pub fn imperfections(errors: &[ErrorDraw], sample: u64) -> Imperfections {
    Imperfections { errors: errors.iter().map(|e| e.value(sample)).collect(), impulse_fraction: 0.0 }
}

impl MonteCarlo<'_> {
    /// The imperfections of sample `i`.
    pub fn imperfections(&self, sample: u64) -> Imperfections {
        Imperfections { impulse_fraction: self.other.z(4, sample), ..imperfections(self.errors, sample) }
    }

    /// Flies sample `i`: its rocket, and its launcher and wind when the scenario spreads them.
    pub fn sample(&self, sample: u64) -> Result<ImpactSample, McError> {
        let imp = self.imperfections(sample);
        let launch = std::array::from_fn(|k| self.other.z(k, sample));
        let (range_m, drift_m, time_s) = self.fly_perturbed(&imp, launch).map_err(|error| McError::Flight { sample, error })?;
        Ok(ImpactSample { sample, range_m, drift_m, time_s, imperfections: imp })
    }

    /// Flies `imp` with the launcher and wind moved by `launch` = (elevation rad, azimuth rad, wind
    /// speed m/s, wind direction rad) from the scenario's: (range m, drift m, time s) in the frame of
    /// the firing azimuth, whatever azimuth the launcher had. One sample of a run, or one
    /// perturbed flight of the linear surface ([`super::linear`]).
    pub fn fly_perturbed(&self, imp: &Imperfections, launch: [f64; 4]) -> Result<(f64, f64, f64), FlightError> {
        let [d_qe, d_az, d_speed, d_from] = launch;
        let env = if d_az == 0.0 && d_speed == 0.0 && d_from == 0.0 {
            *self.env
        } else {
            let w = self.other.wind;
            let wind = Wind { speed_m_s: (w.speed_m_s + d_speed).max(0.0), from_deg: w.from_deg + d_from.to_degrees() };
            Environment { azimuth_rad: self.env.azimuth_rad + d_az, ..self.env.with_wind(wind) }
        };
        let f = fly(self.rocket, imp, &env, self.qe_rad + d_qe, &self.options)?;
        // Turned back from the launcher's azimuth to the firing azimuth (clockwise positive).
        let (s, c) = d_az.sin_cos();
        Ok((f.impact.range_m * c - f.impact.drift_m * s, f.impact.range_m * s + f.impact.drift_m * c, f.impact.time_s))
    }
}

/// Flies samples `samples` in parallel (rayon's global pool), in sample order. `progress` is called
/// with the number of samples done after each one; setting `cancel` stops the run at the next sample.
pub fn run(
    mc: &MonteCarlo,
    samples: Range<u64>,
    progress: &(dyn Fn(u64) + Sync),
    cancel: &AtomicBool,
) -> Result<Vec<ImpactSample>, McError> {
    let done = AtomicU64::new(0);
    samples
        .into_par_iter()
        .map(|i| {
            if cancel.load(Ordering::Relaxed) {
                return Err(McError::Cancelled);
            }
            let s = mc.sample(i)?;
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            Ok(s)
        })
        .collect()
}
