//! `/api/imports`: files in other tools' formats read into ours, answered and never stored. A
//! thrust curve (RASP `.eng` or CSV) comes back summed and as a design's profile, and, with a
//! stored design, as the motor block to paste into it.

use axum::Json;
use axum::extract::rejection::QueryRejection;
use axum::extract::{Query, Request, State};
use axum::http::header;

use super::ApiResult;
use crate::error::ValidationError;
use crate::rocket::Rocket;
use crate::rocket::import::{self, ThrustImport};
use crate::service::AppState;
use crate::service::api::requests::ThrustImportQuery;
use crate::service::api::views::{ThrustImportRocketView, ThrustImportView};
use crate::service::error::ApiError;

/// The name a CSV's curve gets without `?name=`.
const CSV_DEFAULT_NAME: &str = "thrust curve";

/// Whether the body is declared as text: `text/plain` or `text/csv`, with any parameters.
fn is_text(req: &Request) -> bool {
    req.headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<mime::Mime>().ok())
        .is_some_and(|m| m.type_() == mime::TEXT && (m.subtype() == mime::PLAIN || m.subtype() == mime::CSV))
}

/// The body as text: UTF-8, within the body limit (413 beyond it).
async fn text_body(req: Request) -> Result<String, ApiError> {
    super::body_text(req, "the file must be UTF-8 text").await
}

/// The curve in the body, in the query's format.
fn read_curve(q: &ThrustImportQuery, text: &str) -> Result<ThrustImport, ValidationError> {
    match q.format.as_deref() {
        Some("eng") => {
            if q.name.is_some() {
                return Err(ValidationError::new("name", "a .eng file names its motor in its header: give ?name= with a CSV only"));
            }
            import::eng::parse(text)
        }
        Some("csv") => {
            let name = q.name.as_deref().unwrap_or(CSV_DEFAULT_NAME);
            if name.trim().is_empty() {
                return Err(ValidationError::new("name", "must not be blank"));
            }
            import::thrust_csv::parse(text, name)
        }
        Some(other) => Err(ValidationError::new(
            "format",
            format!("must be eng (RASP) or csv (time_s,thrust_n) (got {:?})", other.chars().take(40).collect::<String>()),
        )),
        None => Err(ValidationError::new("format", "give the file's format: ?format=eng (RASP) or ?format=csv (time_s,thrust_n)")),
    }
}

/// `POST /api/imports/thrust-curve?format=eng|csv[&rocket_id=N][&name=...]`: the file as the body
/// (`text/plain` or `text/csv`). Refused with the line and the rule (`line 7, time_s`), or, with a
/// rocket, the propellant masses that disagree (`propellant_mass_kg`). Pure: it stores nothing.
pub async fn import_thrust_curve(
    State(s): State<AppState>,
    q: Result<Query<ThrustImportQuery>, QueryRejection>,
    req: Request,
) -> ApiResult<Json<ThrustImportView>> {
    let Query(q) = q.map_err(|e| ApiError::BadRequest { field: None, message: format!("query: {}", e.body_text()) })?;
    if !is_text(&req) {
        return Err(ApiError::BadRequest {
            field: Some("Content-Type".into()),
            message: "the body must be the file as text (Content-Type: text/plain or text/csv)".into(),
        });
    }
    let text = text_body(req).await?;
    let curve = read_curve(&q, &text)?;
    let rocket = match q.rocket_id {
        None => None,
        Some(id) => {
            let design = s.planner.design_of(Some(id)).await?;
            let applied = Rocket::new(import::apply_to(&design, &curve)?)?;
            Some(ThrustImportRocketView {
                rocket_id: id,
                motor: applied.design.motor,
                propellant: import::propellant_masses(&design, &curve),
            })
        }
    };
    Ok(Json(ThrustImportView { import: curve, rocket }))
}

/// `POST /api/imports/rocketpy`: a RocketPy-style rocket description (JSON) made into a design,
/// built with every check a stored design gets (so the answer can be posted to /api/rockets as
/// it is), and what the import could not match. Nothing is stored.
pub async fn import_rocketpy(
    State(s): State<AppState>,
    crate::service::json::ApiJson(body): crate::service::json::ApiJson<import::rocketpy::RocketPyRocket>,
) -> ApiResult<Json<import::rocketpy::RocketPyImport>> {
    let imported = body.to_design().map_err(ApiError::Invalid)?;
    s.planner.preview_rocket(imported.design.clone()).await?;
    Ok(Json(imported))
}
