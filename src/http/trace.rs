//! Trace downloads: a finished job's best plan, or any plan, rendered as
//! the native JSON, Chrome trace events or CSV. Traces are regenerated
//! deterministically from the plan and the job's own layout copy; none is
//! stored as a file and no request names a path.
//!
//! Each format is its own documented operation (`…/trace.json`,
//! `…/trace.chrome.json`, `…/trace.csv`), because generated clients read
//! one media type per response. The older `…/trace?format=` routes stay as
//! undocumented aliases for the viewer and existing scripts.

use axum::extract::State;
use axum::http::header;
use axum::response::{IntoResponse, Response};
use serde::Deserialize;
use serde_json::Value;

use super::AppState;
use super::error::{ApiError, Problem};
use super::extract::{ApiPath, ApiQuery};
use crate::db::jobs::JobStatus;
pub use crate::domain::export::chrome::ChromeTrace;
use crate::domain::export::{TraceFormat, render_trace};
use crate::domain::layout::Layout;
use crate::domain::plan::Plan;
use crate::domain::start_state::{Residual, StartState};

/// The native trace file, as `weldpath simulate --trace` writes it (schema `TraceFile`).
pub use crate::domain::export::viewer::ViewerTrace as TraceFile;

/// `?format=` of the undocumented alias routes: the trace format.
#[derive(Debug, Clone, Deserialize)]
pub struct TraceQuery {
    /// `json` (default), `chrome` or `csv`.
    pub format: Option<String>,
}

/// Parses a trace format named in a query parameter.
pub fn parse_format(value: Option<&str>, parameter: &str) -> Result<TraceFormat, ApiError> {
    match value {
        None => Ok(TraceFormat::Json),
        Some(s) => s.parse().map_err(|e: String| ApiError::invalid(format!("?{parameter}"), e)),
    }
}

/// Renders `plan`'s trace on the blocking pool and answers with its content type.
pub async fn trace_response(
    layout: Layout,
    plan: Plan,
    lambda: f64,
    format: TraceFormat,
) -> Result<Response, ApiError> {
    let body = tokio::task::spawn_blocking(move || render_trace(&layout, &plan, lambda, format))
        .await
        .map_err(|e| ApiError::internal(&e))?
        .map_err(|e| ApiError::internal(&e))?;
    Ok(([(header::CONTENT_TYPE, format.content_type())], body).into_response())
}

/// The layout and best plan of a finished job, with its λ.
pub async fn job_plan(state: &AppState, id: &str) -> Result<(Layout, Value, f64), ApiError> {
    let job = state.db.job(id).await?.ok_or_else(|| ApiError::not_found("job", id))?;
    if !job.status.is_finished() {
        return Err(ApiError::conflict(format!(
            "the job is {}; its trace exists once it finishes",
            job.status.as_str()
        )));
    }
    let result = state.db.result(id).await?.ok_or_else(|| match job.status {
        JobStatus::Failed => ApiError::conflict("the job failed; it has no plan"),
        _ => ApiError::conflict("the job was cancelled before it started; it has no plan"),
    })?;
    Ok((stored_layout(state, id).await?, result, job.parameters.lambda))
}

/// The layout a job's plans are of: its own copy of its layout, read within
/// the service's layout limits, or for a re-planning job the residual layout
/// of its start state (its plans sequence the remaining welds from `t0`).
pub async fn stored_layout(state: &AppState, id: &str) -> Result<Layout, ApiError> {
    let (layout, residual) = stored_problem(state, id).await?;
    Ok(residual.map_or(layout, |r| r.layout))
}

/// A job's own copy of its layout and, for a re-planning job, the residual
/// problem of its start state.
pub async fn stored_problem(state: &AppState, id: &str) -> Result<(Layout, Option<Residual>), ApiError> {
    let doc = state.db.job_layout(id).await?.ok_or_else(|| ApiError::not_found("job", id))?;
    let layout = Layout::from_value_within(&doc, &state.limits.layout).map_err(|e| ApiError::internal(&e))?;
    let residual = match state.db.job_start_state(id).await?.flatten() {
        Some(doc) => Some(
            StartState::from_value(&doc)
                .and_then(|s| s.residual(&layout))
                .map_err(|e| ApiError::internal(&format!("stored start state is invalid: {e}")))?,
        ),
        None => None,
    };
    Ok((layout, residual))
}

/// The trace of a finished job's best plan in `format`.
async fn job_trace_in(state: &AppState, id: &str, format: TraceFormat) -> Result<Response, ApiError> {
    let (layout, result, lambda) = job_plan(state, id).await?;
    let plan_doc = result.get("plan").cloned().unwrap_or(Value::Null);
    let plan = Plan::from_value(&layout, &plan_doc).map_err(|e| ApiError::internal(&e))?;
    trace_response(layout, plan, lambda, format).await
}

/// `GET /v1/jobs/{id}/trace?format=`: the undocumented alias of the three trace operations.
pub async fn job_trace(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
    ApiQuery(query): ApiQuery<TraceQuery>,
) -> Result<Response, ApiError> {
    let format = parse_format(query.format.as_deref(), "format")?;
    job_trace_in(&state, &id, format).await
}

/// The native trace of a finished job's best plan (for a robust job, its
/// fastest deadlock-free schedule; `/schedules/{n}/trace.json` serves the others).
#[utoipa::path(
    get, path = "/v1/jobs/{id}/trace.json", tag = "jobs",
    params(("id" = String, Path, description = "The job's id.")),
    responses(
        (status = 200, description = "The native trace, as `weldpath simulate --trace` writes it.", body = TraceFile),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished, or has no plan.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_trace_json(State(state): State<AppState>, ApiPath(id): ApiPath<String>) -> Result<Response, ApiError> {
    job_trace_in(&state, &id, TraceFormat::Json).await
}

/// The Chrome trace of a finished job's best plan, for Perfetto or chrome://tracing.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/trace.chrome.json", tag = "jobs",
    params(("id" = String, Path, description = "The job's id.")),
    responses(
        (status = 200, description = "The trace in the Chrome Trace Event Format.", body = ChromeTrace),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished, or has no plan.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_trace_chrome(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
) -> Result<Response, ApiError> {
    job_trace_in(&state, &id, TraceFormat::Chrome).await
}

/// The motions of a finished job's best plan as CSV.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/trace.csv", tag = "jobs",
    params(("id" = String, Path, description = "The job's id.")),
    responses(
        (status = 200, description = CSV_DESCRIPTION, body = String, content_type = "text/csv"),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished, or has no plan.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_trace_csv(State(state): State<AppState>, ApiPath(id): ApiPath<String>) -> Result<Response, ApiError> {
    job_trace_in(&state, &id, TraceFormat::Csv).await
}

/// The description of every CSV trace answer.
pub const CSV_DESCRIPTION: &str = "One row per motion, after the header \
`robot,weld,kind,start,end,from_x,from_y,to_x,to_y,wait_before,waited_for,deadlock`; \
`waited_for` lists robot ids separated by `;`, `weld` is empty for `return`.";
