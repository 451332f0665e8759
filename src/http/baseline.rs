//! The baseline a job is compared with, playable like its result: the
//! warm-start plan when the job was given one, else the naive plan of its
//! layout (as the solver chose it). Regenerated deterministically, never stored.

use axum::extract::State;
use axum::response::Response;

use super::AppState;
use super::error::{ApiError, Problem};
use super::extract::{ApiPath, ApiQuery};
use super::trace::{CSV_DESCRIPTION, ChromeTrace, TraceFile, TraceQuery, parse_format, stored_problem, trace_response};
use crate::domain::export::TraceFormat;
use crate::domain::naive::naive_plan;
use crate::domain::plan::Plan;
use crate::domain::start_state::replan_warm_start;

/// The trace of a job's baseline plan in `format`.
async fn baseline_trace_in(state: &AppState, id: &str, format: TraceFormat) -> Result<Response, ApiError> {
    let job = state.db.job(id).await?.ok_or_else(|| ApiError::not_found("job", id))?;
    let (layout, residual) = stored_problem(state, id).await?;
    let warm = state.db.job_warm_start_plan(id).await?.ok_or_else(|| ApiError::not_found("job", id))?;
    let (layout, plan) = match residual {
        // A re-plan's baseline is the greedy continuation of its current plan.
        Some(residual) => {
            let current = match warm {
                Some(doc) => residual.read_plan(&layout, &doc).map_err(|e| ApiError::internal(&e))?,
                None => naive_plan(&residual.layout),
            };
            let plan = replan_warm_start(&residual, &current).map_err(|e| ApiError::internal(&e))?;
            (residual.layout, plan)
        }
        None => {
            let plan = match warm {
                Some(doc) => Plan::from_value(&layout, &doc).map_err(|e| ApiError::internal(&e))?,
                None => naive_plan(&layout),
            };
            (layout, plan)
        }
    };
    trace_response(layout, plan, job.parameters.lambda, format).await
}

/// `GET /v1/jobs/{id}/baseline/trace?format=`: the undocumented alias of the three baseline trace operations.
pub async fn job_baseline_trace(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
    ApiQuery(query): ApiQuery<TraceQuery>,
) -> Result<Response, ApiError> {
    let format = parse_format(query.format.as_deref(), "format")?;
    baseline_trace_in(&state, &id, format).await
}

/// The native trace of a job's baseline plan (the warm-start plan, else the naive plan).
#[utoipa::path(
    get, path = "/v1/jobs/{id}/baseline/trace.json", tag = "jobs",
    params(("id" = String, Path, description = "The job's id.")),
    responses(
        (status = 200, description = "The baseline's native trace.", body = TraceFile),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_baseline_trace_json(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
) -> Result<Response, ApiError> {
    baseline_trace_in(&state, &id, TraceFormat::Json).await
}

/// The Chrome trace of a job's baseline plan.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/baseline/trace.chrome.json", tag = "jobs",
    params(("id" = String, Path, description = "The job's id.")),
    responses(
        (status = 200, description = "The baseline's trace in the Chrome Trace Event Format.", body = ChromeTrace),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_baseline_trace_chrome(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
) -> Result<Response, ApiError> {
    baseline_trace_in(&state, &id, TraceFormat::Chrome).await
}

/// The motions of a job's baseline plan as CSV.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/baseline/trace.csv", tag = "jobs",
    params(("id" = String, Path, description = "The job's id.")),
    responses(
        (status = 200, description = CSV_DESCRIPTION, body = String, content_type = "text/csv"),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_baseline_trace_csv(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
) -> Result<Response, ApiError> {
    baseline_trace_in(&state, &id, TraceFormat::Csv).await
}
