//! `/api/surfaces`: a dispersion surface is fitted from four single-error evaluations and checked
//! against ten mixed plans; all fourteen run as ordinary evaluation jobs (and share their cache),
//! and the fit with its check is stored once they are done.

use axum::Json;
use axum::extract::{Path, State};
use axum::http::StatusCode;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::AppState;
use super::error::ApiError;
use super::evaluation_request::{EvaluationBody, MODEL_VERSION, default_samples, default_seed, sha256_hex};
use super::json::ApiJson;
use super::routes::{Submitted, design_of, submit};
use crate::dispersion::surface::{ADDITIVE_TOLERANCE, RunVariance, Surface, fit_checked, plan};
use crate::flight::Scenario;
use crate::paper::surface_check_plans;
use crate::quality::{MeanShifts, QualityMix};

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceBody {
    #[serde(default)]
    pub rocket_id: Option<i64>,
    #[serde(default)]
    pub scenario: Scenario,
    #[serde(default = "default_samples")]
    pub samples: u64,
    #[serde(default = "default_seed")]
    pub seed: u64,
}

/// The cache key: the rocket (as its full design), the scenario, samples, seed and model version.
/// The error models (Table 2's limits, δ normal and φ uniform, no mean shift) are fixed by the code,
/// so `MODEL_VERSION` covers them: a change to them is a new model version.
fn key(body: &SurfaceBody, design: &crate::rocket::RocketDesign) -> String {
    let canonical = json!({ "kind": "surface-1", "model_version": MODEL_VERSION, "design": design, "scenario": body.scenario, "samples": body.samples, "seed": body.seed });
    sha256_hex(&canonical.to_string())
}

/// Finds the surface for `body`, or stores it with its fourteen runs submitted as evaluations.
pub async fn ensure_surface(s: &AppState, body: &SurfaceBody) -> Result<i64, ApiError> {
    let design = design_of(s, body.rocket_id).await?;
    let k = key(body, &design);
    if let Some(existing) = s.store.surface_by_key(&k).await? {
        return Ok(existing.id);
    }
    let mut linked = Vec::new();
    for (role, mix) in plan(&surface_check_plans()) {
        let eval = EvaluationBody {
            rocket_id: body.rocket_id,
            scenario: body.scenario.clone(),
            mix,
            mean_shifts: MeanShifts::default(),
            samples: body.samples,
            seed: body.seed,
        };
        let id = match submit(s, &eval).await? {
            Submitted::Done(id) => id,
            Submitted::Pending { evaluation_id, .. } => evaluation_id,
        };
        linked.push((role.to_string(), id));
    }
    let request = serde_json::to_string(body).map_err(|e| ApiError::Internal(e.to_string()))?;
    Ok(s.store.create_surface(&k, &request, &linked).await?)
}

pub async fn create_surface(State(s): State<AppState>, ApiJson(body): ApiJson<SurfaceBody>) -> Result<(StatusCode, Json<Value>), ApiError> {
    let id = ensure_surface(&s, &body).await?;
    let v = surface_json(&s, id).await?;
    let status = if v["state"] == "done" { StatusCode::OK } else { StatusCode::ACCEPTED };
    Ok((status, Json(v)))
}

/// The fitted surface, once all its runs are done.
pub async fn fitted(s: &AppState, id: i64) -> Result<Option<Surface>, ApiError> {
    let v = surface_json(s, id).await?;
    if v["state"] != "done" {
        return Ok(None);
    }
    serde_json::from_value(v["result"]["surface"].clone()).map(Some).map_err(|e| ApiError::Internal(format!("stored surface {id}: {e}")))
}

pub async fn get_surface(State(s): State<AppState>, Path(id): Path<i64>) -> Result<Json<Value>, ApiError> {
    Ok(Json(surface_json(&s, id).await?))
}

fn variance(mix: QualityMix, result: &Value) -> Option<RunVariance> {
    let d = &result["dispersion"];
    Some(RunVariance {
        mix,
        n: d["n"].as_u64()? as usize,
        range_var_m2: d["range"]["sd_m"].as_f64()?.powi(2),
        drift_var_m2: d["drift"]["sd_m"].as_f64()?.powi(2),
        area_m2: d["area_m2"].as_f64()?,
    })
}

/// The surface as the API shows it; fits and stores it the first time all its runs are done.
pub(crate) async fn surface_json(s: &AppState, id: i64) -> Result<Value, ApiError> {
    let row = s.store.surface(id).await?.ok_or_else(|| ApiError::NotFound(format!("no surface {id}")))?;
    let request: Value = serde_json::from_str(&row.request_json).map_err(|e| ApiError::Internal(e.to_string()))?;
    if let Some(result) = &row.result_json {
        let result: Value = serde_json::from_str(result).map_err(|e| ApiError::Internal(e.to_string()))?;
        let n = result["evaluations"].as_array().map_or(0, Vec::len);
        return Ok(
            json!({ "id": id, "state": "done", "created_at": row.created_at, "request": request, "runs_done": n, "runs_total": n, "result": result }),
        );
    }
    let linked = s.store.surface_runs(id).await?;
    let mixes = plan(&surface_check_plans());
    let mut done = Vec::new();
    for (role, evaluation) in &linked {
        let e =
            s.store.evaluation(*evaluation).await?.ok_or_else(|| ApiError::Internal(format!("surface run {role} lost its evaluation")))?;
        if let Some(r) = e.result_json {
            let r: Value = serde_json::from_str(&r).map_err(|e| ApiError::Internal(e.to_string()))?;
            let mix = mixes
                .iter()
                .find(|(name, _)| name.to_string() == *role)
                .map(|m| m.1)
                .ok_or_else(|| ApiError::Internal(format!("unknown run {role}")))?;
            done.push((
                role.clone(),
                *evaluation,
                variance(mix, &r).ok_or_else(|| ApiError::Internal("result without dispersion".into()))?,
            ));
        }
    }
    if done.len() < linked.len() {
        return Ok(
            json!({ "id": id, "state": "computing", "created_at": row.created_at, "request": request, "runs_done": done.len(), "runs_total": linked.len(), "result": null }),
        );
    }
    let single = |step: &str| done.iter().find(|(r, _, _)| r == &format!("single:{step}")).map(|d| d.2);
    let singles: [RunVariance; 4] = [single("warhead"), single("warhead_chamber"), single("propellant"), single("nozzle")]
        .map(|v| v.ok_or_else(|| ApiError::Internal("a single-error run is missing".into())))
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?
        .try_into()
        .map_err(|_| ApiError::Internal("four single-error runs".into()))?;
    // The reference scenario has no dispersion besides the manufacturing errors: the baseline is zero.
    let checks_in: Vec<RunVariance> = done.iter().filter(|(r, _, _)| r.starts_with("check:")).map(|d| d.2).collect();
    let fitted = fit_checked(&singles, (0.0, 0.0), &checks_in);
    let result = json!({
        "surface": fitted.surface,
        "checks": fitted.checks,
        "max_abs_residual": fitted.max_abs_residual,
        "additive_max_abs_residual": fitted.additive_max_abs_residual,
        "pairs_fitted": fitted.pairs_fitted,
        "additive_within_tolerance": fitted.additive_max_abs_residual <= ADDITIVE_TOLERANCE,
        "tolerance": ADDITIVE_TOLERANCE,
        "evaluations": done.iter().map(|(r, e, _)| json!({ "role": r, "evaluation_id": e })).collect::<Vec<_>>(),
    });
    s.store.set_surface_result(id, &result.to_string()).await?;
    let n = done.len();
    Ok(
        json!({ "id": id, "state": "done", "created_at": row.created_at, "request": request, "runs_done": n, "runs_total": n, "result": result }),
    )
}
