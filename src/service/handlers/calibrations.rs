//! `/api/rockets/{id}/calibrations`: a stored design fitted to the engineer's firing table, the
//! calibrated design stored as a new rocket ([`crate::planning::calibrations`]).
//!
//! The body and the answer are defined here, beside their one route, rather than among the shared
//! request and view types: they are this route's alone.

use axum::extract::{FromRequest, Request, State};
use axum::http::StatusCode;
use serde::{Deserialize, Serialize};

use super::ApiResult;
use crate::paper::firing_table::{FiringPoint, FiringTableFit};
use crate::planning::calibrations::{CalibrationRecord, FiringTableInput};
use crate::service::AppState;
use crate::service::json::ApiJson;

/// The JSON body: `{"points": [{"elevation_deg", "range_m", "time_of_flight_s"?, "burnout_speed_m_s"?}]}`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FiringTableBody {
    pub points: Vec<FiringPoint>,
}

/// The answer: the calibrated rocket's id and name, the rocket it came from, and the fit.
#[derive(Debug, Serialize)]
pub struct CalibrationView {
    pub rocket_id: i64,
    pub name: String,
    pub from_rocket_id: i64,
    pub fit: FiringTableFit,
}

impl From<CalibrationRecord> for CalibrationView {
    fn from(r: CalibrationRecord) -> Self {
        CalibrationView { rocket_id: r.rocket.id, name: r.rocket.design.name, from_rocket_id: r.from_rocket_id, fit: r.fit }
    }
}

/// Fits rocket `id` to the table (`text/csv`, or JSON points) and stores the calibrated design:
/// 201 with the fit, `Location` the new rocket. A bad table is 422 with its row and column (or
/// JSON path) as the field; a body that is not JSON of the shape, 400.
pub async fn create_calibration(
    State(s): State<AppState>,
    super::Id(id): super::Id,
    req: Request,
) -> ApiResult<super::Created<CalibrationView>> {
    let input = if super::is_csv(&req) {
        FiringTableInput::Csv(super::csv_text(req).await?)
    } else {
        FiringTableInput::Points(ApiJson::<FiringTableBody>::from_request(req, &()).await?.0.points)
    };
    let r = s.planner.calibrate_rocket(id, input).await?;
    Ok(super::created(StatusCode::CREATED, format!("/api/rockets/{}", r.rocket.id), r.into()))
}
