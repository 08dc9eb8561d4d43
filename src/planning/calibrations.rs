//! Calibrations of stored designs to the engineer's firing tables: the design's drag form factor
//! and specific impulse fitted to the table ([`crate::paper::firing_table`]), and the calibrated
//! design stored as a rocket of its own, named `<name> (calibrated)`, beside the one it came from.
//!
//! The calibrated design is a new stored rocket, not a new version of the old one: the store keeps
//! rockets by their content (the same design is one rocket), and evaluations, surfaces and goals
//! name a rocket by id, so the results of the design as it was keep meaning what they meant. The
//! same table posted again for the same design gives the same values and so the same rocket.
//!
//! The fit flies each point of the table 12–15 times (120–150 flights for 10 points, 0.1 s from the
//! command line here), off the async threads.

use super::Planner;
use super::error::PlanningResult;
use super::records::RocketRecord;
use crate::error::ValidationError;
use crate::paper::firing_table::{FiringPoint, FiringTable, FiringTableFit, calibrate};

/// A firing table as a request gives it.
#[derive(Debug, Clone)]
pub enum FiringTableInput {
    /// CSV text (`elevation_deg,range_m[,time_of_flight_s][,burnout_speed_m_s]`).
    Csv(String),
    /// The points of a JSON body.
    Points(Vec<FiringPoint>),
}

impl FiringTableInput {
    /// The table, checked: fields `row N, <column>` for a CSV, `points[i].<column>` for JSON.
    pub fn read(self) -> Result<FiringTable, ValidationError> {
        match self {
            FiringTableInput::Csv(text) => FiringTable::from_csv(&text),
            FiringTableInput::Points(points) => FiringTable::from_points(points),
        }
    }
}

/// A calibration: the design it started from, the fit, and the calibrated design as stored.
#[derive(Debug, Clone)]
pub struct CalibrationRecord {
    pub from_rocket_id: i64,
    pub fit: FiringTableFit,
    pub rocket: RocketRecord,
}

impl Planner {
    /// Fits stored rocket `id` to `input` and stores the calibrated design (or finds it stored).
    /// Refused with the field when the table breaks a rule or the fit does not hold
    /// ([`crate::paper::firing_table::fit::fit`]); nothing is stored then.
    pub async fn calibrate_rocket(&self, id: i64, input: FiringTableInput) -> PlanningResult<CalibrationRecord> {
        let from = self.rocket(id).await?;
        let table = input.read()?;
        let calibrated = tokio::task::spawn_blocking(move || calibrate(&from.design, &table)).await??;
        let rocket = self.create_rocket(calibrated.design).await?;
        Ok(CalibrationRecord { from_rocket_id: id, fit: calibrated.fit, rocket })
    }
}
