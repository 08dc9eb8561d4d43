//! `/api/rockets`: stored designs, with the mass properties of the ideal rocket.

use axum::Json;
use axum::extract::State;
use axum::http::StatusCode;
use serde::Deserialize;
use serde_json::{Value, json};

use super::ApiResult;
use crate::planning::records::RocketRecord;
use crate::rocket::{Rocket, RocketDesign, reference_design};
use crate::service::AppState;
use crate::service::json::ApiJson;

fn mass_summary(design: &RocketDesign) -> Value {
    let Ok(rocket) = Rocket::new(design.clone()) else { return Value::Null };
    let m = rocket.ideal_at_ignition();
    json!({
        "mass_kg": m.mass_kg,
        "cg_from_nose_m": -m.cg_m.x,
        "ix_kg_m2": m.inertia_kg_m2[(0, 0)],
        "iy_kg_m2": m.inertia_kg_m2[(1, 1)],
        "iz_kg_m2": m.inertia_kg_m2[(2, 2)],
    })
}

fn render(r: &RocketRecord) -> Value {
    json!({ "id": r.id, "name": r.design.name, "created_at": r.created_at, "design": r.design, "mass_properties": mass_summary(&r.design) })
}

pub async fn reference_rocket() -> Json<Value> {
    let d = reference_design();
    Json(json!({ "id": null, "name": d.name, "design": d, "mass_properties": mass_summary(&d) }))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RocketBody {
    design: RocketDesign,
}

pub async fn create_rocket(State(s): State<AppState>, ApiJson(body): ApiJson<RocketBody>) -> ApiResult<super::Created> {
    let r = s.planner.create_rocket(body.design).await?;
    Ok(super::created(StatusCode::CREATED, format!("/api/rockets/{}", r.id), render(&r)))
}

pub async fn get_rocket(State(s): State<AppState>, super::Id(id): super::Id) -> ApiResult<Json<Value>> {
    Ok(Json(render(&s.planner.rocket(id).await?)))
}

pub async fn list_rockets(State(s): State<AppState>, q: super::ListQuery) -> ApiResult<Json<Value>> {
    super::list(&s, q, crate::planning::listing::Listing::Rockets, "rockets", |p, id| async move {
        let r = p.rocket(id).await?;
        Ok(json!({ "id": r.id, "name": r.design.name, "created_at": r.created_at }))
    })
    .await
}
