//! Drift playbacks: one seeded drift scenario of a plan, executed
//! free-running and interlocked, as two version 2 traces on one clock with
//! both executions' Monte Carlo figures. For any layout and plan, a finished
//! job's best plan and each schedule of a robust job's front. Rebuilt
//! deterministically from the plan and the parameters; none is stored.

use axum::extract::State;
use axum::response::{IntoResponse, Response};
use serde::Deserialize;
use serde_json::Value;
use utoipa::{IntoParams, ToSchema};

use super::AppState;
use super::dto::InterlocksRequest;
use super::error::{ApiError, Problem};
use super::extract::{ApiJson, ApiPath, ApiQuery};
use super::layouts::request_layout;
use super::robust::schedule_plan;
use super::trace::{TraceFile, job_plan};
use crate::domain::export::drift::{DriftError, DriftFigures, DriftRequest, drift_playback};
use crate::domain::interlock::InterlockError;
use crate::domain::layout::Layout;
use crate::domain::optimizer::params::Distribution;
use crate::domain::plan::Plan;
use crate::domain::robust::monte_carlo::Perturbation;

/// Default drift seed.
const DEFAULT_SEED: u64 = 1;
/// Default amount: ±10 %.
const DEFAULT_PERTURBATION: f64 = 0.1;
/// Default Monte Carlo scenarios.
const DEFAULT_SAMPLES: usize = 500;

/// Which drift scenario to play.
#[derive(Debug, Clone, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct DriftQuery {
    /// The scenario played, from 0 (default 0).
    pub scenario: Option<u64>,
    /// The drift's seed (default 1).
    pub seed: Option<u64>,
    /// p for `uniform` (factors in [1 − p, 1 + p]), σ for `normal`; in [0, 1) (default 0.1).
    #[param(minimum = 0, exclusive_maximum = 1)]
    pub perturbation: Option<f64>,
    /// `uniform` (default) or `normal`.
    #[param(value_type = Option<Distribution>)]
    pub distribution: Option<String>,
    /// Scenarios 0.. of the Monte Carlo figures, 1 to 5000 (default 500).
    #[param(minimum = 1, maximum = 5000)]
    pub samples: Option<usize>,
}

impl DriftQuery {
    fn request(&self) -> Result<DriftRequest, ApiError> {
        let distribution = match self.distribution.as_deref() {
            None | Some("uniform") => Distribution::Uniform,
            Some("normal") => Distribution::Normal,
            Some(other) => {
                return Err(ApiError::invalid(
                    "?distribution",
                    format!("unknown distribution {other:?}: expected uniform or normal"),
                ));
            }
        };
        let request = DriftRequest {
            seed: self.seed.unwrap_or(DEFAULT_SEED),
            scenario: self.scenario.unwrap_or(0),
            perturbation: Perturbation { distribution, amount: self.perturbation.unwrap_or(DEFAULT_PERTURBATION) },
            samples: self.samples.unwrap_or(DEFAULT_SAMPLES),
        };
        request.validate().map_err(|e| match e {
            DriftError::Invalid { parameter, message } => ApiError::invalid(format!("?{parameter}"), message),
            other => ApiError::internal(&other),
        })?;
        Ok(request)
    }
}

/// Plays the scenario on the blocking pool. A plan whose nominal simulation
/// deadlocks is answered by `deadlocked`.
async fn drift_response(
    layout: Layout,
    plan: Plan,
    request: DriftRequest,
    deadlocked: fn(String) -> ApiError,
) -> Result<Response, ApiError> {
    let playback = tokio::task::spawn_blocking(move || drift_playback(&layout, &plan, request))
        .await
        .map_err(|e| ApiError::internal(&e))?
        .map_err(|e| match e {
            DriftError::Interlock(d @ InterlockError::Deadlock { .. }) => deadlocked(d.to_string()),
            DriftError::Invalid { parameter, message } => ApiError::invalid(format!("?{parameter}"), message),
            other => ApiError::internal(&other),
        })?;
    Ok(ApiJson(playback).into_response())
}

/// The answer to a stored plan with a deadlock: it has no interlocked execution.
fn stored_plan_deadlocks(message: String) -> ApiError {
    ApiError::conflict(format!("the plan deadlocks in its nominal simulation, so it has no interlocks: {message}"))
}

/// One drift scenario played both ways, as `GET /v1/jobs/{id}/drift` answers.
#[derive(ToSchema)]
#[allow(dead_code)]
pub struct DriftFile {
    /// Always `weldpath-drift`.
    format: String,
    /// Always 1.
    version: u32,
    /// The drift's seed.
    seed: u64,
    /// The scenario played.
    scenario: u64,
    /// `uniform` or `normal`.
    distribution: String,
    /// p for uniform, σ for normal.
    perturbation: f64,
    /// The free-running execution of the scenario (the simulator): `execution: free`, deadlocks as they happen, no interlocks.
    free: TraceFile,
    /// The interlocked execution of the scenario: `execution: interlocked`, no deadlocks, its waits `interlock_wait` events, its `interlocks` in its times (`held` marks the one that held each wait).
    interlocked: TraceFile,
    /// Both executions over scenarios `0..samples` of the same seed.
    figures: DriftFigures,
}

/// A drift scenario of any plan.
#[utoipa::path(
    post, path = "/v1/drift", tag = "interlocks", request_body = InterlocksRequest, params(DriftQuery),
    responses(
        (status = 200, description = "The scenario executed free-running and interlocked, with both executions' Monte Carlo figures.", body = DriftFile),
        (status = 400, description = "Malformed JSON.", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large.", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not `application/json`.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid layout or plan, a parameter malformed or out of range, or a plan whose nominal simulation deadlocks (the message names the first deadlock).", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn drift(
    State(state): State<AppState>,
    ApiQuery(query): ApiQuery<DriftQuery>,
    ApiJson(request): ApiJson<InterlocksRequest>,
) -> Result<Response, ApiError> {
    let drift = query.request()?;
    let layout = request_layout(&state, request.layout_id.as_deref(), request.layout.as_ref()).await?;
    let plan = Plan::from_value(&layout, &request.plan).map_err(|p| ApiError::problems("/plan", p))?;
    drift_response(layout, plan, drift, |m| ApiError::invalid("/plan", m)).await
}

/// A drift scenario of a finished job's best plan (for a robust job, its fastest deadlock-free schedule).
#[utoipa::path(
    get, path = "/v1/jobs/{id}/drift", tag = "interlocks",
    params(("id" = String, Path, description = "The job's id."), DriftQuery),
    responses(
        (status = 200, description = "The scenario executed both ways, as for `POST /v1/drift`.", body = DriftFile),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished, has no plan, or its plan deadlocks.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "A parameter malformed or out of range.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_drift(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
    ApiQuery(query): ApiQuery<DriftQuery>,
) -> Result<Response, ApiError> {
    let drift = query.request()?;
    let (layout, result, _) = job_plan(&state, &id).await?;
    let plan_doc = result.get("plan").cloned().unwrap_or(Value::Null);
    let plan = Plan::from_value(&layout, &plan_doc).map_err(|e| ApiError::internal(&e))?;
    drift_response(layout, plan, drift, stored_plan_deadlocks).await
}

/// A drift scenario of schedule `n` of a finished robust job's front.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/schedules/{n}/drift", tag = "interlocks",
    params(("id" = String, Path, description = "The job's id."),
        ("n" = u64, Path, description = "The schedule's number in the front, from 0."), DriftQuery),
    responses(
        (status = 200, description = "The scenario executed both ways, as for `POST /v1/drift`.", body = DriftFile),
        (status = 404, description = "No such job, or no schedule `n` in its front.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished, is not robust, or the schedule deadlocks.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "A parameter malformed or out of range.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_schedule_drift(
    State(state): State<AppState>,
    ApiPath((id, n)): ApiPath<(String, String)>,
    ApiQuery(query): ApiQuery<DriftQuery>,
) -> Result<Response, ApiError> {
    let drift = query.request()?;
    let (_, layout, plan) = schedule_plan(&state, &id, &n).await?;
    drift_response(layout, plan, drift, stored_plan_deadlocks).await
}
