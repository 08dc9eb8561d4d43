//! The Monte Carlo runner: fly the imperfect rockets of samples `[start, end)` of a run on rayon,
//! with progress and cancellation. A run is a pure function of (rocket, scenario, elevation, error
//! spreads, seed, sample range, flight options): each sample has its own random stream
//! ([`crate::quality::draws`]) and results are returned in sample order, so the output is the same
//! at any thread count and a batch equals its slice of the whole run.

use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use rayon::prelude::*;
use serde::Serialize;

use crate::flight::{Environment, FlightError, FlightOptions, fly};
use crate::quality::{draws, imperfections};
use crate::rocket::{Imperfections, Rocket};

/// One Monte Carlo run's fixed inputs.
#[derive(Debug, Clone, Copy)]
pub struct MonteCarlo<'a> {
    pub rocket: &'a Rocket,
    pub env: &'a Environment,
    /// Launcher elevation, rad (laid for the ideal rocket).
    pub qe_rad: f64,
    /// σ of δ per step in `quality::STEPS` order, rad.
    pub sigmas_rad: [f64; 4],
    /// Mean shift of δ per step, rad.
    pub shifts_rad: [f64; 4],
    pub seed: u64,
    pub options: FlightOptions,
}

/// One sample's rocket and impact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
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

impl MonteCarlo<'_> {
    /// The imperfections of sample `i`.
    pub fn imperfections(&self, sample: u64) -> Imperfections {
        imperfections(&self.sigmas_rad, &self.shifts_rad, &draws(self.seed, sample))
    }

    /// Flies sample `i`.
    pub fn sample(&self, sample: u64) -> Result<ImpactSample, McError> {
        let imp = self.imperfections(sample);
        let f = fly(self.rocket, &imp, self.env, self.qe_rad, &self.options).map_err(|error| McError::Flight { sample, error })?;
        Ok(ImpactSample { sample, range_m: f.impact.range_m, drift_m: f.impact.drift_m, time_s: f.impact.time_s, imperfections: imp })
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
