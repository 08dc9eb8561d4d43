//! Dispersion surfaces: the Monte Carlo runs a surface is fitted from (ordinary evaluations, shared
//! with the cache), submitted together with the surface in one transaction, and the fit, stored
//! once every run is done.

use super::Planner;
use super::commands::{Evaluate, FitSurface, in_design, in_request};
use super::error::{PlanningError, PlanningResult};
use super::records::{RunLink, StoredRequest, SurfaceDoc, SurfaceRecord, SurfaceResult, SurfaceState, decode, encode, surface_key};
use crate::dispersion::EvaluationResult;
use crate::dispersion::linear::{LinearOptions, LinearSurface, achieved_precision, build_linear};
use crate::dispersion::surface::{
    ADDITIVE_TOLERANCE, CheckedSurface, Method, RunRole, RunVariance, Surface, fit_from_runs, generic_checks, plan,
};
use crate::error::ValidationError;
use crate::quality::QualityMix;
use crate::rocket::Characteristic;
use crate::store::evaluations::NewEvaluation;
use crate::store::listing::RunCounts;

/// The mixed plans a surface of these characteristics is checked against: the paper's cases and two
/// custom mixes for the paper's four, [`generic_checks`] for any other product.
pub fn check_plans(list: &[Characteristic]) -> Vec<QualityMix> {
    let names: Vec<&str> = list.iter().map(|c| c.name.as_str()).collect();
    if names == crate::paper::PAPER_CHARACTERISTICS { crate::paper::surface_check_plans() } else { generic_checks(list) }
}

impl Planner {
    /// Finds the surface for `body`, or stores it with its runs submitted as evaluations, in one
    /// transaction (insert-or-get: identical concurrent requests get the one surface).
    pub async fn ensure_surface(&self, body: &FitSurface) -> PlanningResult<i64> {
        body.validate()?;
        let design = self.design_of(body.rocket_id).await?;
        let key = surface_key(body, &design);
        if let Some(existing) = self.store.surface_by_key(&key).await? {
            return Ok(existing.id);
        }
        let list = design.characteristics().into_owned();
        let spreads = !body.scenario.dispersions.is_none();
        let (linear, planned) = match body.method {
            Method::MonteCarlo => (None, plan(&list, spreads, &check_plans(&list))),
            Method::Linear => {
                // Some 49 flights for the reference rocket (16 of them at the limits): tens of
                // milliseconds, off the async threads.
                let rocket = std::sync::Arc::new(crate::rocket::Rocket::new(design.clone()).map_err(in_design)?);
                let (scenario, opts) = (body.scenario.clone(), crate::flight::FlightOptions::default());
                let lin = tokio::task::spawn_blocking(move || build_linear(rocket, &scenario, &opts, LinearOptions::default()))
                    .await?
                    .map_err(|e| {
                        PlanningError::Invalid(match e.as_validation() {
                            // A scenario's field, or a limit the rocket cannot fly at.
                            Some(v) => in_request(v),
                            // A perturbed flight failed (a design that tumbles at 3σ, say): the
                            // request cannot be served this way, and says which way can.
                            None => ValidationError::new(
                                "method",
                                format!("the linear surface cannot be built for this design ({e}); use \"monte_carlo\""),
                            ),
                        })
                    })?;
                let runs = lin.fallback_plan(spreads);
                (Some(lin), runs)
            }
        };
        // A linear surface's fallback runs are sized to their stated precision (at least the
        // request's rockets); a Monte Carlo surface's have the request's.
        let runs = planned
            .into_iter()
            .map(|(role, mix)| {
                let mut run = body.run(mix);
                if let Some(lin) = &linear {
                    run.samples = lin.fallback_samples(&role, body.samples);
                }
                Ok((role, StoredRequest::new(&run, design.clone())?))
            })
            .collect::<PlanningResult<Vec<_>>>()?;
        // The runs share the design and the scenario: one ideal flight checks them all (a linear
        // surface has flown it already).
        if let (None, Some((_, first))) = (&linear, runs.first()) {
            self.check_flies(first).await?;
        }
        let encoded = runs.iter().map(|(role, r)| Ok((role.clone(), r.key(), encode(r)?))).collect::<PlanningResult<Vec<_>>>()?;
        let new: Vec<(RunRole, NewEvaluation)> =
            encoded.iter().zip(&runs).map(|((role, key, text), (_, r))| (role.clone(), r.submission(key, text))).collect();
        let linear_json = linear.as_ref().map(encode).transpose()?;
        let id = self
            .store
            .ensure_surface(&key, &encode(&SurfaceDoc::from(body))?, linear_json.as_deref(), &new, self.max_queue())
            .await?
            .ok_or(PlanningError::QueueFull)?;
        self.jobs_queued.notify_waiters();
        Ok(id)
    }

    /// The surface as stored: its fit, or how many of its runs are done. A read: it writes nothing
    /// (the fit is stored by [`Self::fit_surface`], in the duty pass or the request that made it).
    pub async fn surface(&self, id: i64) -> PlanningResult<SurfaceRecord> {
        let row = self.store.surface(id).await?.ok_or_else(|| PlanningError::NotFound(format!("no surface {id}")))?;
        let runs = match row.result_json {
            Some(_) => RunCounts { done: 0, total: 0 },
            None => {
                let runs = self.store.surface_runs(id).await?;
                RunCounts { done: runs.iter().filter(|r| r.result_json.is_some()).count() as i64, total: runs.len() as i64 }
            }
        };
        SurfaceRecord::decode(&row, runs)
    }

    /// The surface, fitted and stored first if every run is done and it has no fit yet.
    pub async fn fit_surface(&self, id: i64) -> PlanningResult<SurfaceRecord> {
        let record = self.surface(id).await?;
        if matches!(record.state, SurfaceState::Done(_)) {
            return Ok(record);
        }
        Ok(SurfaceRecord { state: self.fit(id).await?, ..record })
    }

    /// Fits every stored surface that has no fit yet and whose runs are all done (the duty pass,
    /// after a job finished); how many it fitted. One that fails is logged and tried again next time.
    pub async fn fit_finished_surfaces(&self) -> PlanningResult<usize> {
        let mut fitted = 0;
        for id in self.store.unfitted_surfaces().await? {
            match self.fit(id).await {
                Ok(SurfaceState::Done(_)) => fitted += 1,
                Ok(SurfaceState::Computing { .. }) => {}
                Err(e) => tracing::warn!(surface = id, error = %e, "cannot fit the surface; left for the next pass"),
            }
        }
        Ok(fitted)
    }

    /// The fitted surface as stored, `None` until it is fitted (its variances scaled by the
    /// planner's test hook, [`Planner::with_surface_scale`], 1 unless a test sets it). A read.
    pub async fn fitted(&self, id: i64) -> PlanningResult<Option<Surface>> {
        Ok(self.scaled_fit(self.surface(id).await?.state))
    }

    /// As [`Self::fitted`], fitting the surface first if its runs are all done (for the solver).
    pub(crate) async fn fitted_now(&self, id: i64) -> PlanningResult<Option<Surface>> {
        Ok(self.scaled_fit(self.fit_surface(id).await?.state))
    }

    fn scaled_fit(&self, state: SurfaceState) -> Option<Surface> {
        match state {
            SurfaceState::Done(result) => Some(result.fit.surface.scaled(self.surface_scale, self.surface_scale)),
            SurfaceState::Computing { .. } => None,
        }
    }

    /// Fits the surface if every run is done, and stores the fit (once, see the store). A linear
    /// surface's fallback run whose 95 % intervals are still wider than its stated precision is
    /// first extended: a run of the same request with more rockets (the same seed, so the old
    /// run's impacts are its first ones) is submitted and takes the role's place in one
    /// transaction, and the surface stays computing until that run is done. The extension is a
    /// pure function of the finished run, and its evaluation is insert-or-get by its key, so two
    /// readers fitting at once submit one run, and a crash before the commit leaves the old run in
    /// place to be extended at the next read; the finished extension gives the surface's goals their
    /// duty to be solved as any last run does.
    async fn fit(&self, id: i64) -> PlanningResult<SurfaceState> {
        loop {
            if let Some(state) = self.try_fit(id).await? {
                return Ok(state);
            }
        }
    }

    /// One attempt of [`Self::fit`]: `None` when an extension was submitted and found already done
    /// (a cached run), so that the fit is tried again at once.
    async fn try_fit(&self, id: i64) -> PlanningResult<Option<SurfaceState>> {
        let rows = self.store.surface_runs(id).await?;
        let runs_total = rows.len();
        // Counted before anything is decoded: the duty pass asks this of every unfitted surface.
        let runs_done = rows.iter().filter(|r| r.result_json.is_some()).count();
        if runs_done < runs_total {
            return Ok(Some(SurfaceState::Computing { runs_done, runs_total }));
        }
        let mut done = Vec::with_capacity(runs_total);
        for r in &rows {
            let result: EvaluationResult = decode(r.result_json.as_deref().unwrap_or_default(), "evaluation result")?;
            done.push((r.role.clone(), r.evaluation_id, result));
        }
        let row = self.store.surface(id).await?.ok_or_else(|| PlanningError::NotFound(format!("no surface {id}")))?;
        let request = SurfaceRecord::decode_request(&row)?;
        let mut linear: Option<LinearSurface> = row.linear_json.as_deref().map(|t| decode(t, "linear surface")).transpose()?;
        let design = self.design_of(request.rocket_id).await?;
        if let Some(lin) = linear.as_mut() {
            // Each fallback run against its stated precision: extended where it is not met yet.
            let mut extensions = Vec::new();
            for term in lin.fallback_terms.iter_mut() {
                let Some((_, evaluation_id, result)) = done.iter().find(|(role, _, _)| role == &term.role) else { continue };
                let achieved = achieved_precision(result);
                match term.extension(result.samples, achieved) {
                    Some(samples) => {
                        let run = Evaluate { samples, ..request.run(result.mix.clone()) };
                        let stored = StoredRequest::new(&run, design.clone())?;
                        extensions.push((term.role.clone(), *evaluation_id, stored));
                    }
                    None => *term = term.done(result.samples, achieved),
                }
            }
            if !extensions.is_empty() {
                let mut pending = 0;
                for (role, old, stored) in &extensions {
                    let (key, text) = (stored.key(), encode(stored)?);
                    let new = stored.submission(&key, &text);
                    if self.store.extend_surface_run(id, role, *old, new).await? {
                        pending += 1;
                    }
                }
                self.jobs_queued.notify_waiters();
                if pending == 0 {
                    return Ok(None);
                }
                return Ok(Some(SurfaceState::Computing { runs_done: runs_total - pending, runs_total }));
            }
        }
        let variances: Vec<(RunRole, RunVariance)> = done.iter().map(|(role, _, r)| (role.clone(), RunVariance::of(r))).collect();
        let list = design.characteristics().into_owned();
        let lin = linear.clone();
        let fit = tokio::task::spawn_blocking(move || match &lin {
            None => fit_from_runs(&list, &variances),
            Some(lin) => lin.with_monte_carlo(&variances).map(|surface| CheckedSurface {
                surface,
                checks: Vec::new(),
                max_abs_residual: 0.0,
                additive_max_abs_residual: 0.0,
                pairs_fitted: false,
            }),
        })
        .await?
        .map_err(|e| PlanningError::Internal(format!("surface {id}: {e}")))?;
        let result = SurfaceResult {
            linear,
            additive_within_tolerance: fit.additive_max_abs_residual <= ADDITIVE_TOLERANCE,
            tolerance: ADDITIVE_TOLERANCE,
            fit,
            evaluations: done.into_iter().map(|(role, evaluation_id, _)| RunLink { role, evaluation_id }).collect(),
        };
        self.store.set_surface_result(id, &encode(&result)?).await?;
        Ok(Some(SurfaceState::Done(Box::new(result))))
    }
}

/// A mix's prediction on a fitted surface, with its measured entries looked up and, when it has
/// any (or a target), the area's uncertainty from the measurements and the surface, and whether
/// the lot meets the target.
#[derive(Debug, Clone)]
pub struct Prediction {
    pub surface: Surface,
    pub mix: crate::quality::QualityMix,
    pub measured: std::collections::BTreeMap<String, super::measurements::MeasuredSource>,
    pub uncertainty: Option<crate::capability::propagate::AreaUncertainty>,
}

impl Planner {
    /// The prediction of `mix` on surface `id` (which must be fitted: a conflict otherwise).
    pub async fn predict(
        &self,
        id: i64,
        mix: &crate::capability::mix::RequestMix,
        target_area_m2: Option<f64>,
    ) -> PlanningResult<Prediction> {
        let record = self.surface(id).await?;
        let surface = self.fitted(id).await?.ok_or_else(|| PlanningError::Conflict(format!("surface {id} is still being computed")))?;
        if let Some(t) = target_area_m2
            && !(t.is_finite() && t > 0.0)
        {
            return Err(crate::error::ValidationError::new(
                "target_area_m2",
                format!("must be a finite number > 0 (got {})", crate::error::Shown(t)),
            )
            .into());
        }
        let resolved = self.resolve_mix(mix, record.request.rocket_id, &surface.characteristics).await?;
        resolved.mix.validate()?;
        // Every name one of the design's, every quality one it can have.
        resolved.mix.error_models(&surface.characteristics)?;
        let uncertainty = (!resolved.measured.is_empty() || target_area_m2.is_some())
            .then(|| crate::capability::propagate::propagate(&surface, &resolved.mix, &resolved.qualities(), target_area_m2));
        Ok(Prediction { surface, mix: resolved.mix, measured: resolved.measured, uncertainty })
    }
}
