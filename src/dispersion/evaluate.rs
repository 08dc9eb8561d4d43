//! Evaluating a quality mix in one call: the whole [`Prepared`] run and its summary, with every
//! impact.

use std::ops::Deref;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use serde::Serialize;

use super::error::EvaluationError;
use super::pipeline::{EvaluationResult, Prepared};
use super::request::EvaluationRequest;
use super::runner::ImpactSample;
use crate::flight::FlightOptions;
use crate::rocket::Rocket;

/// The answer: the summary of the run and every impact. Serialises as one flat object (the
/// summary's fields, then `impacts`), and reads as its summary (`e.dispersion`) through `Deref`.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    #[serde(flatten)]
    pub result: EvaluationResult,
    pub impacts: Vec<ImpactSample>,
}

impl Deref for Evaluation {
    type Target = EvaluationResult;
    fn deref(&self) -> &EvaluationResult {
        &self.result
    }
}

/// Evaluates `req` for `rocket`, with `progress(samples done)` and cancellation.
pub fn evaluate(
    rocket: &Rocket,
    req: &EvaluationRequest,
    opts: &FlightOptions,
    progress: &(dyn Fn(u64) + Sync),
    cancel: &AtomicBool,
) -> Result<Evaluation, EvaluationError> {
    let prepared = Prepared::new(Arc::new(rocket.clone()), req.clone(), *opts)?;
    let impacts = prepared.run(0..req.samples, progress, cancel)?;
    let range: Vec<f64> = impacts.iter().map(|s| s.range_m).collect();
    let drift: Vec<f64> = impacts.iter().map(|s| s.drift_m).collect();
    Ok(Evaluation { result: prepared.result(&range, &drift)?, impacts })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flight::Scenario;
    use crate::quality::{Quality, QualityMix};

    #[test]
    fn an_evaluation_prints_as_one_flat_object() {
        let req = EvaluationRequest {
            scenario: Scenario::default(),
            mix: QualityMix::uniform(&crate::rocket::reference_design().characteristics, Quality::Low),
            samples: 6,
            seed: 2,
        };
        let e = evaluate(&Rocket::reference(), &req, &FlightOptions::default(), &|_| {}, &AtomicBool::new(false)).unwrap();
        let text = serde_json::to_string(&e).unwrap();
        let keys: Vec<String> =
            serde_json::from_str::<serde_json::Map<String, serde_json::Value>>(&text).unwrap().keys().cloned().collect();
        let mut expected = ["characteristics", "dispersion", "ideal", "impacts", "mix", "qe_deg", "samples", "seed"];
        expected.sort();
        assert_eq!(keys, expected);
        // The order is the summary's fields, then the impacts.
        assert!(text.starts_with(r#"{"mix":"#) && text.contains(r#","impacts":[{"sample":0,"#), "{text}");
        assert_eq!(e.dispersion, e.result.dispersion);
        let summary: EvaluationResult = serde_json::from_str(&text).unwrap();
        assert_eq!(summary, e.result);
    }
}
